"""N quarter cars stepped together: the shared engine of the single and the vector environment.

Holds the states, each car's road sampled ahead at the kernel's half-substep grid, the optional Wk
filter state, and turns kernel records into observations, reward terms and info. Both environments
are thin: they validate actions, seed, and keep Gymnasium's bookkeeping.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numba import njit

from . import contract, kernel
from .config import episode_steps
from .metrics import wk_sos
from .params import ChassisLimits, MRDamperParams, PassiveDamperParams, VehicleParams
from .quarter_car import QuarterCar
from .roads import PAPER_ROADS, Road, RoadSampler, fill_samples, make_road
from .simulate import SimulationDiverged

_K = kernel.OUTPUT_INDEX

BUFFER_STEPS = 20_000  # control steps of road held ahead per car; longer episodes refill the buffer
PRE_ROLL_CHUNK = 100  # control steps of a pre-roll simulated per kernel call (bounds its memory)
PRESET_ROADS = {f"paper-{name}": road for name, road in PAPER_ROADS.items()}  # frozen: safe to share


def road_from_spec(spec: Road | str | Mapping[str, Any], episode_duration: float) -> Road:
    """A road from a :class:`Road`, a preset name (``paper-harmonic``, ``paper-step``) or a dict
    ``{"type": "iso8608", "road_class": "C", "speed": 20, "seed": 1, ...}`` (fields of that road type;
    ``duration`` defaults to the episode's for the types that take one)."""
    if isinstance(spec, Road):
        return spec
    if isinstance(spec, str):
        if spec not in PRESET_ROADS:
            raise ValueError(f"unknown road preset {spec!r}; choose one of {', '.join(PRESET_ROADS)}, or give a dict")
        return PRESET_ROADS[spec]
    if not isinstance(spec, Mapping) or "type" not in spec:
        raise ValueError(f"a road spec must be a Road, a preset name or a dict with a 'type', got {spec!r}")
    fields = {k: v for k, v in spec.items() if k != "type"}
    if spec["type"] in ("iso8608", "sweep"):
        fields.setdefault("duration", episode_duration)
    return make_road(spec["type"], **fields)


def build_car(cfg: Mapping[str, Any]) -> QuarterCar:
    return QuarterCar(
        vehicle=VehicleParams(**cfg["vehicle"]),
        damper=cfg["damper"],
        mr=MRDamperParams(**cfg["mr_damper"]),
        passive=PassiveDamperParams(**cfg["passive_damper"]),
        limits=ChassisLimits(**cfg["limits"]),
        split_reversals=cfg["split_reversals"],
        refine_transits=cfg["refine_transits"],
    )


def build_sampler(cfg: Mapping[str, Any]) -> RoadSampler:
    rs = cfg["road_sampler"]
    return RoadSampler(
        classes=tuple(rs["classes"]),
        class_weights=None if rs["class_weights"] is None else tuple(rs["class_weights"]),
        speed_range=tuple(rs["speed_range"]),
        duration=cfg["episode_duration"],
        bump_probability=rs["bump_probability"],
        bump_height_range=tuple(rs["bump_height_range"]),
        bump_length_range=tuple(rs["bump_length_range"]),
    )


class CarBatch:
    """``n`` cars with one configuration (a validated config dict, see ``config.default_config``)."""

    def __init__(self, cfg: Mapping[str, Any], n: int) -> None:
        self.cfg = cfg
        self.n = n
        self.car = build_car(cfg)
        self.params = self.car.packed
        self.active = self.car.damper == "mr"  # whether the command reaches the damper
        self.dt = 1.0 / cfg["control_frequency"]
        self.m = int(cfg["substeps"])
        self.h = self.dt / self.m
        self.static_load = self.car.vehicle.static_tire_load
        self.preview = int(cfg["observation"]["preview_steps"])
        self.pre_roll_steps = round(cfg["pre_roll"] * cfg["control_frequency"])
        # Road buffer: one episode (plus the preview) ahead; refilled in place if an episode runs longer.
        # (at most BUFFER_STEPS control steps, so a long or finely sampled episode cannot take unbounded memory)
        self.chunk_steps = min(episode_steps(cfg), BUFFER_STEPS)
        self.buf_len = 2 * self.m * (self.chunk_steps + self.preview) + 1
        self.road_buf = np.zeros((n, self.buf_len))
        self.buf_t0 = np.zeros(n)  # time of each row's first sample
        self.offsets = np.zeros(n, dtype=np.int64)
        self.steps = np.zeros(n, dtype=np.int64)
        self.roads: list[Road | None] = [None] * n
        self.states = np.zeros((n, kernel.N_STATE))
        # The kernel's record, plus one column for the Wk-weighted body acceleration (WEIGHTED_ACC)
        self.record = np.zeros((n, 1, kernel.N_OUT + 1))
        self._volts = np.zeros((n, 1))
        self._bad = np.zeros(n, dtype=np.int64)
        rw = cfg["reward"]
        terms = contract.REWARD_TERMS
        self.term_names = tuple(t.name for t in terms)
        self.weights = np.array([rw["weights"][t.name] for t in terms])
        self.scales = np.array([self.static_load if t.normaliser == "static_tire_load" else rw[t.normaliser]
                                for t in terms])
        self.wk = rw["acc_weighting"] == "wk"
        self.a_weighted = self.record[:, 0, WEIGHTED_ACC]  # a view: the reward terms read it like a channel
        if self.wk:
            from scipy.signal import sosfilt  # only a Wk reward needs scipy.signal (~1 s to import)

            self._sosfilt = sosfilt
            self.sos = wk_sos(cfg["control_frequency"])
            self.wk_zi = np.zeros((self.sos.shape[0], n, 2))
        # Each term's record column (under Wk weighting, the body acceleration's is the weighted one).
        term_cols = np.array([WEIGHTED_ACC if self.wk and t.source == "a_body" else _K[t.source] for t in terms])
        self._reward_layout = (term_cols, self.weights, self.scales)
        self._build_observation_layout()
        self.obs = np.zeros((n, self.obs_low.size), dtype=np.float32)
        self.terms = np.zeros((n, len(terms)))
        self.reward = np.zeros(n)
        self._refill_due = np.zeros(n, dtype=np.bool_)

    # --- observation layout ------------------------------------------------------------------------
    def _build_observation_layout(self) -> None:
        """Names, units and bounds of the observation entries (``contract.OBSERVATION_CHANNELS``), the
        record columns they read and where the road entries go."""
        obs_cfg = self.cfg["observation"]
        channels = contract.observation_channels(obs_cfg)
        car = self.car
        bounds = [contract.channel_bounds(c, car) for c in channels]
        previews = [f"road_preview_{k}" for k in range(1, self.preview + 1)]
        self.obs_names = tuple(c.name for c in channels) + tuple(previews)
        self.obs_units = tuple(c.unit for c in channels) + ("m",) * self.preview
        self.obs_low = np.array([lo for lo, _ in bounds] + [-contract.PREVIEW_BOUND] * self.preview, dtype=np.float32)
        self.obs_high = np.array([hi for _, hi in bounds] + [contract.PREVIEW_BOUND] * self.preview, dtype=np.float32)
        # The record columns of the entries copied from it, then whether the road now follows, then the
        # number of previews (the contract keeps the road channels after the record channels).
        cols = np.array([_K[c.source] for c in channels if c.source != "road"], dtype=np.int64)
        self._obs_layout = (cols, any(c.source == "road" for c in channels), self.preview)
        self._noise_cols = np.array([self.obs_names.index(name) for name in contract.sensor_channels()])
        noise = obs_cfg["noise_std"]
        self.noise_std = None if noise is None or not any(noise) else np.array(noise, dtype=float)

    # --- episodes ----------------------------------------------------------------------------------
    def reset_cars(self, idx: Sequence[int] | np.ndarray, roads: Sequence[Road], voltage: float) -> None:
        """Start cars ``idx`` on their new roads with U = ``voltage``: at rest at equilibrium, or, with a
        ``pre_roll``, where driving the road's last ``pre_roll`` seconds before t = 0 left them."""
        v0 = voltage if self.car.damper == "mr" else 0.0
        idx = np.asarray(idx, dtype=np.int64)
        for i, road in zip(idx, roads, strict=True):
            self.roads[i] = road
        fill_samples(roads, idx, 0.5 * self.h, self.road_buf)  # the sampler's roads in one parallel call
        self.buf_t0[idx] = 0.0
        self.offsets[idx] = 0
        self.steps[idx] = 0
        if self.pre_roll_steps:
            self._pre_roll(idx, roads, v0)
        else:
            self.states[idx] = self.car.initial_state(v0)
            if self.wk:
                self.wk_zi[:, idx, :] = 0.0
                self.a_weighted[idx] = 0.0
        self._refill_due[idx] = False
        fresh = kernel.observe(self.states[idx], self.road_buf[idx, :3], self.h, self.params,
                               np.empty((idx.size, kernel.N_OUT)))
        self.record[idx, 0, : kernel.N_OUT] = fresh
        _observe_into(self.record, self.road_buf, self.offsets, idx, self._obs_layout, 2 * self.m, self.obs)
        self.terms[idx] = 0.0
        self.reward[idx] = 0.0

    def _pre_roll(self, idx: np.ndarray, roads: Sequence[Road], v0: float) -> None:
        """Drive cars ``idx`` over the ``pre_roll`` seconds of their roads before t = 0 with the command
        held at ``v0``, from rest at equilibrium on the road's height there; their states (and the Wk
        filter's) at t = 0 become the episode's start, so it begins in the road's steady state instead
        of at rest on a moving road."""
        k, m, h = idx.size, self.m, self.h
        states = np.tile(self.car.initial_state(v0), (k, 1))
        zi = np.zeros((self.sos.shape[0], k, 2)) if self.wk else None
        rows = np.arange(k)
        done, n_steps = 0, self.pre_roll_steps
        xr = volts = rec = None
        while done < n_steps:
            c = min(PRE_ROLL_CHUNK, n_steps - done)
            if rec is None or rec.shape[1] != c:
                xr, volts, rec = np.empty((k, 2 * m * c + 1)), np.full((k, c), v0), np.empty((k, c, kernel.N_OUT))
            fill_samples(roads, rows, 0.5 * h, xr, (done - n_steps) * self.dt)
            if done == 0:
                states[:, 0] = states[:, 2] = states[:, 4] = xr[:, 0]  # at rest on the road where it starts
            _, bad = kernel.rollout(states, volts, xr, h, m, self.params, out=rec)
            if (bad >= 0).any():
                j = int(np.argmax(bad >= 0))
                raise SimulationDiverged(
                    f"car {int(idx[j])}: state became non-finite in the pre-roll before t = 0 on {roads[j]!r}; last "
                    f"finite state [x_B, v_B, x_W, v_W, y, z, U] = {states[j].tolist()}")
            if zi is not None:
                filtered, zi = self._sosfilt(self.sos, rec[:, :, _K["a_body"]], axis=1, zi=zi)
            done += c
        self.states[idx] = states
        if zi is not None:
            self.wk_zi[:, idx, :] = zi
            self.a_weighted[idx] = filtered[:, -1]

    def _refill(self, i: int) -> None:
        """Move car i's road window forward: the episode outlived its buffer."""
        t0 = self.buf_t0[i] + self.offsets[i] * 0.5 * self.h
        self.road_buf[i] = self.roads[i].samples(t0, 0.5 * self.h, self.buf_len)  # type: ignore[union-attr]
        self.buf_t0[i] = t0
        self.offsets[i] = 0
        self._refill_due[i] = False

    def step(self, volts: np.ndarray) -> np.ndarray:
        """Advance every car one control step with commands ``volts`` (n,).

        Fills :attr:`obs`, :attr:`terms` and :attr:`reward`; returns the indices of cars whose state went
        non-finite (their state is left at the start of the step).
        """
        if self._refill_due.any():
            for i in np.nonzero(self._refill_due)[0]:
                self._refill(int(i))
        self._volts[:, 0] = volts if self.active else 0.0  # the passive car ignores the command
        kernel.step_unchecked(self.states, self._volts, self.road_buf, self.offsets, self.h, self.m, self.params,
                              self.record, self._bad)
        if self.wk:
            a = self.record[:, 0, _K["a_body"]]
            out, self.wk_zi = self._sosfilt(self.sos, a[:, None], axis=1, zi=self.wk_zi)
            self.a_weighted[:] = out[:, 0]
        n_bad = _finish_step(self.record, self._bad, self.steps,
                             (self.road_buf, self.offsets, 2 * self.m, self.preview, self.buf_len), self._obs_layout,
                             self._reward_layout, (self.obs, self.terms, self.reward), self._refill_due)
        return np.nonzero(self._bad >= 0)[0] if n_bad else _NO_CARS

    def divergence_message(self, i: int) -> str:
        """Why car ``i`` was flagged by :meth:`step`, with what a user needs to find the cause."""
        if self._bad[i] == NONFINITE_OUTPUT:
            return (f"car {i}: the observation or reward became non-finite at t={self.steps[i] * self.dt:.6g} s "
                    f"(observation {self.obs[i].tolist()}, reward {float(self.reward[i])!r}) while the state stayed "
                    f"finite; check the reward scales and weights (reward.a_ref, reward.weights) and the road's size")
        return (f"car {i}: state became non-finite at t={self.steps[i] * self.dt:.6g} s on {self.roads[i]!r}; last "
                f"finite state [x_B, v_B, x_W, v_W, y, z, U] = {self.states[i].tolist()}")

    def observations(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """(n, obs_dim) float32 observations of the current records (with sensor noise if configured)."""
        if self.noise_std is None or rng is None:
            return self.obs.copy()
        noisy = self.obs.copy()
        k = self._noise_cols.size
        noisy[:, self._noise_cols] += (rng.normal(0.0, 1.0, (self.n, k)) * self.noise_std).astype(np.float32)
        return noisy

    def channel(self, name: str) -> np.ndarray:
        """One kernel output channel of every car, (n,)."""
        return self.record[:, 0, _K[name]]


_NO_CARS = np.zeros(0, dtype=np.int64)
# The code a car's entry in ``step``'s bad list gets when its state is finite but its observation or
# reward is not (kernel divergence codes are substep indices, far below it).
NONFINITE_OUTPUT = np.iinfo(np.int64).max
WEIGHTED_ACC = kernel.N_OUT  # CarBatch.record's column past the kernel's: the Wk-weighted body acceleration


@njit(cache=True, error_model="numpy")
def _observe_into(record, road_buf, offsets, idx, layout, two_m, obs):
    """Observation rows ``idx`` from the records and the road buffer; ``layout`` = (record columns of
    the first entries, whether the road now follows, the number of previews) from
    ``CarBatch._build_observation_layout``."""
    cols, road_now, preview = layout
    for i in idx:
        c = 0
        for col in cols:
            obs[i, c] = record[i, 0, col]
            c += 1
        if road_now:
            obs[i, c] = road_buf[i, offsets[i]]
            c += 1
        for k in range(1, preview + 1):
            obs[i, c] = road_buf[i, offsets[i] + two_m * k]
            c += 1


@njit(cache=True, error_model="numpy")
def _finish_step(record, bad, steps, road, obs_layout, reward_layout, out, refill_due):
    """After a kernel step: move each car's road window on, write observations, reward terms
    (weight·(column/scale)²) and rewards, and flag the cars whose next step (with its preview) would run
    past the road buffer. road = (buffer, offsets, 2·substeps, preview steps, buffer length);
    reward_layout = (each term's record column, weights, scales); out = (obs, terms, reward).
    Returns the number of non-finite cars."""
    road_buf, offsets, two_m, preview, buf_len = road
    term_cols, weights, scales = reward_layout
    obs, terms, reward = out
    n = record.shape[0]
    n_bad = 0
    need = two_m * (1 + preview) + 1
    for i in range(n):
        if bad[i] >= 0:
            n_bad += 1
            continue
        offsets[i] += two_m
        steps[i] += 1
        refill_due[i] = offsets[i] + need > buf_len
        total = 0.0
        for t in range(term_cols.size):
            x = record[i, 0, term_cols[t]] / scales[t]
            x2 = x * x
            terms[i, t] = x2
            total += weights[t] * x2
        reward[i] = -total
    _observe_into(record, road_buf, offsets, np.arange(n), obs_layout, two_m, obs)
    # A finite float64 state can still give an observation beyond float32 or a reward beyond float64
    # (huge scales or weights): nothing non-finite may leave the env, so such a car is flagged too.
    for i in range(n):
        total = reward[i]  # non-finite iff one of its terms is (float32 entries cannot overflow a float64 sum)
        for c in range(obs.shape[1]):
            total += obs[i, c]
        if not math.isfinite(total) and bad[i] < 0:
            bad[i] = NONFINITE_OUTPUT
            n_bad += 1
    return n_bad
