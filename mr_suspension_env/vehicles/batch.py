"""``n`` multi-corner cars of one configuration: their states, roads, observations and reward terms.

The single env is a batch of one and the vector env a batch of ``num_envs``: both step through
:meth:`VehicleBatch.step`, so they cannot drift apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numba import njit

from ..batch import BUFFER_STEPS, build_sampler, road_from_spec
from ..config import episode_steps
from ..contract import STOP_BOUND_G, TRAVEL_BOUND
from ..params import GRAVITY
from ..roads import CompositeRoad, ISO8608BankRoad, Road, fill_samples
from . import kernel
from .config import ROTATION_FACTORS, build_vehicle
from .params import FullCarParams, HalfCarParams
from .roads import TrackBankRoad, TwoTrackISO8608Road
from .simulate import CornerRoads

# Sensor entries per corner (what a car measures there), with their symmetric bounds: the quarter car's
# envelopes (contract.OBSERVATION_CHANNELS), "travel" and "voltage" as there.
SENSORS = (("a_body", 2000.0), ("sws", "travel"), ("sws_rate", 200.0), ("v_body", 100.0), ("a_wheel", 20000.0),
           ("voltage_filtered", "voltage"))
INFO_CORNER = ("sws", "dtl", "damper_force", "stop_force", "airborne", "voltage_filtered")  # per-corner info
_NO_CARS = np.zeros(0, dtype=np.int64)
TIME_ROAD_SPEED = 20.0  # m/s: the rear's delay for a road given in time only (the sampler's mean speed)


class VehicleBatch:
    """``n`` cars of the task ``params_class`` (``HalfCarParams`` or ``FullCarParams``) and config ``cfg``."""

    def __init__(self, cfg: Mapping[str, Any], params_class: type[HalfCarParams] | type[FullCarParams],
                 n: int) -> None:
        self.cfg, self.n = cfg, n
        self.vehicle = v = build_vehicle(cfg, params_class)
        self.sampler = build_sampler(cfg)
        self.dt = 1.0 / cfg["control_frequency"]
        self.m = int(cfg["substeps"])
        self.h = self.dt / self.m
        self.max_steps = episode_steps(cfg)
        self.active = cfg["damper"] == "mr"
        nc = v.n_corners
        names, low, high = [], [], []
        for name, bound in SENSORS:
            for corner, share in zip(v.params.corner_names, v.corners, strict=True):
                names.append(f"{name}_{corner}")
                if bound == "voltage":
                    lo, hi = v.v_min, v.v_max
                elif bound == "travel":
                    hi = (v.limits.stop_stroke + math.sqrt(STOP_BOUND_G * GRAVITY * share.vehicle.body_mass
                                                           / v.limits.stop_stiffness)
                          if v.limits.has_stops else TRAVEL_BOUND)
                    lo = -hi
                else:
                    lo, hi = -bound, bound
                low.append(lo)
                high.append(hi)
        self.obs_names = tuple(names)
        self.obs_low, self.obs_high = np.array(low, np.float32), np.array(high, np.float32)
        out_names = v.output_names()
        self.col = {name: i for i, name in enumerate(out_names)}
        self._obs_cols = np.array([out_names.index(name) for name in names])
        self.record = np.zeros((n, 1, len(out_names)))
        self.volts = np.full((n, 1, nc), float(cfg["initial_voltage"]))
        self.offsets = np.zeros(n, dtype=np.int64)
        # Road buffer: one episode ahead, at most the quarter car's BUFFER_STEPS control steps (a long episode
        # cannot take unbounded memory); a car that outruns it, in a long episode or stepped on past its end
        # (a single env not reset), gets the next window of its road (``_refill``), never samples past it.
        self.road = np.zeros((n, nc, 2 * self.m * min(self.max_steps, BUFFER_STEPS) + 1))
        self.buf_t0 = np.zeros(n)  # time of each car's first buffered sample
        self.states = np.zeros((n, v.n_state))
        self.steps = np.zeros(n, dtype=np.int64)
        self._bad = np.empty(n, dtype=np.int64)  # the kernel's per-car divergence report
        self.roads: list[CornerRoads | None] = [None] * n
        r = cfg["reward"]
        self.weights = dict(r["weights"])
        a_ref, sws_limit = float(r["a_ref"]), float(r["sws_limit"])
        corners = v.params.corner_names
        # every term is weight·(record column × scale)², the corner terms averaged over the corners
        scales = {"heave": ([self.col["heave_a"]], np.array([1.0 / a_ref])),
                  "sws": ([self.col[f"sws_{c}"] for c in corners], np.full(nc, 1.0 / sws_limit)),
                  "dtl": ([self.col[f"dtl_{c}"] for c in corners], 1.0 / v.static_tire_loads)}
        for dof in v.params.body_dofs[1:]:
            scales[dof] = ([self.col[f"{dof}_a"]], np.array([ROTATION_FACTORS[dof] / a_ref]))
        # info entries: each body DOF's acceleration, and these per corner (record columns, computed once)
        self.info_body = tuple((f"{d}_a", self.col[f"{d}_a"]) for d in v.params.body_dofs)
        self.info_corner = tuple((key, np.array([self.col[f"{key}_{c}"] for c in corners]))
                                 for key in INFO_CORNER)
        self.term_names = tuple(self.weights)
        self.terms = np.zeros((n, len(self.term_names)))
        self.reward = np.zeros(n)
        # the terms' layout for _reward: each term's record columns and scales, flat, and where each starts
        cols = [scales[k][0] for k in self.term_names]
        self._term_cols = np.array([c for group in cols for c in group], dtype=np.int64)
        self._term_scales = np.concatenate([scales[k][1] for k in self.term_names]).astype(float)
        self._term_starts = np.cumsum([0] + [len(g) for g in cols]).astype(np.int64)
        self._term_weights = np.array([self.weights[k] for k in self.term_names])

    # --- roads ---------------------------------------------------------------------------------------
    def draw_road(self, rng: np.random.Generator) -> Road | tuple[Road, ...]:
        """A training road: the quarter car's sampler's draw (class, speed, bump); for a car with two
        wheel tracks, the two paths of the two-track bank at the draw's stretch (a bump across both)."""
        drawn = self.sampler.sample(rng)
        if len(self.vehicle.params.corner_names) == 2:
            return drawn
        parts = drawn.parts if isinstance(drawn, CompositeRoad) else (drawn,)
        base, extra = parts[0], parts[1:]
        assert isinstance(base, ISO8608BankRoad)
        tracks = (TrackBankRoad(base.road_class, base.speed, base.offset, base.waviness, side, self.track_width)
                  for side in (0, 1))
        return tuple(CompositeRoad((t, *extra)) if extra else t for t in tracks)

    @property
    def track_width(self) -> float:
        """The two wheel paths' distance (m): the mean of the axles' tracks (the rear wheels run in the
        front wheels' paths)."""
        p = self.vehicle.params
        return 0.5 * (p.front_track + p.rear_track) if isinstance(p, FullCarParams) else 0.0

    def road_from_spec(self, spec: Any) -> Road | tuple[Road, ...]:
        """A road from a config or reset spec: a ``Road`` or road spec (every track the same), a pair of
        roads (left, right), a ``TwoTrackISO8608Road`` or ``{"type": "two-track", ...}`` (its fields)."""
        if isinstance(spec, TwoTrackISO8608Road):
            return spec.tracks
        if isinstance(spec, (tuple, list)):
            return tuple(spec)
        if isinstance(spec, Mapping) and spec.get("type") == "two-track":
            # a half car has no track width of its own: the generated pair keeps its default then
            own = {"track_width": self.track_width} if self.track_width else {}
            fields = {"duration": self.cfg["episode_duration"], **own,
                      **{k: val for k, val in spec.items() if k != "type"}}
            try:
                return TwoTrackISO8608Road(**fields).tracks
            except TypeError as exc:
                raise ValueError(f"two-track road: {exc}") from None
        return road_from_spec(spec, self.cfg["episode_duration"])

    # --- episodes ------------------------------------------------------------------------------------
    def reset_cars(self, idx: Sequence[int], roads: Sequence[Road | tuple[Road, ...]]) -> None:
        """Start cars ``idx`` on ``roads``: at rest in static equilibrium on the heights under their wheels."""
        u0 = float(self.cfg["initial_voltage"])
        nc, length = self.road.shape[1:]
        every, rows, starts = [], [], []
        for i, road in zip(idx, roads, strict=True):
            corner_roads = CornerRoads.for_vehicle(self.vehicle, road, default_speed=TIME_ROAD_SPEED)
            self.roads[i] = corner_roads
            tracks, t0 = corner_roads.corner_roads(0.0)
            every += tracks
            starts += t0
            rows += range(i * nc, (i + 1) * nc)
        # every corner of every car in one call (CornerRoads.fill's bits): the sampler's bank roads in parallel
        flat = self.road.view()
        flat.shape = (self.n * nc, length)  # a view of the buffer (setting the shape never copies)
        fill_samples(every, rows, 0.5 * self.h, flat, starts)
        for i in idx:
            self.buf_t0[i] = 0.0
            self.states[i] = self.vehicle.initial_state(u0, self.road[i, :, 0])
            self.volts[i] = u0
            self.steps[i] = 0
            self.offsets[i] = 0
            self.record[i] = 0.0  # at rest: no accelerations or rates; the travel and filter as they are
            self._rest_record(i, u0)
        self.terms[idx] = 0.0
        self.reward[idx] = 0.0

    def _rest_record(self, i: int, u0: float) -> None:
        v, rec, state = self.vehicle, self.record[i, 0], self.states[i]
        nb = v.n_body
        for c, name in enumerate(v.params.corner_names):
            rec[self.col[f"voltage_filtered_{name}"]] = u0
            rec[self.col[f"sws_{name}"]] = v.geometry[c] @ state[:nb] - state[2 * nb + c]

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Advance every car one control step under ``commands`` (n × corners, already checked and
        clipped); updates the record, the reward terms and the reward. Returns the diverged cars."""
        if self.offsets.max() + 2 * self.m >= self.road.shape[2]:  # one test, the cars only when needed
            for i in np.nonzero(self.offsets + 2 * self.m >= self.road.shape[2])[0]:
                self._refill(int(i))
        if self.active:
            self.volts[:, 0, :] = commands
        diverged = kernel.rollout(self.states, self.volts, self.road, self.offsets, self.h, self.m,
                                  self.vehicle.geometry, self.vehicle.inv_inertia, self.vehicle.packed, self.record,
                                  self._bad)
        self.steps += 1
        self.offsets += 2 * self.m
        _reward(self.record, self._term_cols, self._term_scales, self._term_starts, self._term_weights, self.terms,
                self.reward)
        return np.flatnonzero(self._bad >= 0) if diverged else _NO_CARS

    def _refill(self, i: int) -> None:
        """Move car i's road window on: its episode outlived the buffer."""
        t0 = self.buf_t0[i] + self.offsets[i] * 0.5 * self.h
        self.roads[i].fill(self.road[i], t0, 0.5 * self.h)  # type: ignore[union-attr]
        self.buf_t0[i] = t0
        self.offsets[i] = 0

    def observations(self) -> np.ndarray:
        return self.record[:, 0, self._obs_cols].astype(np.float32)

    def info(self, i: int) -> dict[str, Any]:
        """Car i's info: time, body accelerations, per-corner travel, tire load change, damper and stop
        forces, airborne flags, filtered and commanded voltages, the reward terms."""
        rec = self.record[i, 0]
        info: dict[str, Any] = {"time": float(self.steps[i] * self.dt)}
        for key, col in self.info_body:
            info[key] = float(rec[col])
        for key, cols in self.info_corner:
            info[key] = rec[cols]
        info["voltage"] = self.volts[i, 0].copy()
        info["reward_terms"] = dict(zip(self.term_names, self.terms[i].tolist(), strict=True))
        return info


@njit(cache=True, error_model="numpy")
def _reward(record, cols, scales, starts, weights, terms, reward):
    """Each car's reward terms (the mean over a term's columns of (value × scale)²) and reward
    (−Σ weight·term), summed per car in a fixed order: the same bits in a batch of any size."""
    for i in range(record.shape[0]):
        total = 0.0
        for j in range(starts.size - 1):
            acc = 0.0
            for k in range(starts[j], starts[j + 1]):
                v = record[i, 0, cols[k]] * scales[k]
                acc += v * v
            terms[i, j] = acc / (starts[j + 1] - starts[j])
            total -= weights[j] * terms[i, j]
        reward[i] = total


def check_actions(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """The voltages of an action of ``shape``; a non-finite or misshapen one raises naming it."""
    try:
        arr = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"action must be an array of voltages of shape {shape}, got {action!r}") from None
    if arr.shape != shape:
        raise ValueError(f"action must have shape {shape} (one voltage per damper), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"action must be finite, got {float(arr[tuple(bad)])!r} at index {tuple(int(k) for k in bad)}")
    return arr


def clip_voltages(volts: np.ndarray, v_min: float, v_max: float) -> np.ndarray:
    """``np.clip(volts, v_min, v_max)`` (the same numbers for finite volts) by its two ufuncs: np.clip's
    wrappers cost ~3 µs, a tenth of the single env's step."""
    return np.minimum(np.maximum(volts, v_min), v_max)
