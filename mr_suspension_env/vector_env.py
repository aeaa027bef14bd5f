"""Native vector version of ``MRQuarterCar-v0``: all cars advance in one kernel call.

``gym.make_vec("MRQuarterCar-v0", num_envs=N, vectorization_mode="vector_entry_point",
config={...})``. Autoreset is ``SAME_STEP``, in Gymnasium's vector layout (what its
``SyncVectorEnv`` returns in that mode): when a car's episode ends, the step returns its next
episode's first observation and its reset info, with the last observation in ``info["final_obs"]``
(an object array, ``None`` for the cars that go on) and the last info in ``info["final_info"]`` (a
dict of arrays over the cars, zero for the others, each with its mask ``_key``; masks
``_final_obs``, ``_final_info``). Car i seeded with s behaves as the single env reset with s (same
road draws, same physics), except for sensor noise, which the vector env draws from one batch
generator: bit for bit below ``kernel.PARALLEL_MIN_CARS`` cars, to rounding (≈1e-13 of a channel's
peak) above it, where the cars are stepped by the SIMD kernel. ``autoreset_mode=AutoresetMode.NEXT_STEP``
resets an ended car at its next step instead (that step's action is ignored, its reward 0), as
Gymnasium's own vector envs do by default; ``DISABLED`` leaves resets to ``reset(options={"reset_mask":
...})``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from numba import njit

from . import kernel
from .batch import CarBatch, build_sampler, road_from_spec
from .config import episode_steps, merge_config
from .contract import INFO_CHANNELS
from .fast_box import FastBox
from .simulate import SimulationDiverged
from .tasks import task_config


def reset_arguments(seed: int | Sequence[int | None] | None, options: dict[str, Any] | None, n: int,
                    road_specs: list[Any]) -> tuple[np.ndarray, list[Any], list[int | None] | None]:
    """A vector env's reset arguments checked: (the cars to reset, each car's road spec from now on,
    one seed per car or None). ``seed``: an int (car i gets seed + i) or one per car; ``options``:
    ``reset_mask``, ``road`` (every car's), ``roads`` (one per car); anything else is named."""
    options = dict(options or {})
    mask = np.asarray(options.pop("reset_mask", np.ones(n, dtype=np.bool_)), dtype=np.bool_)
    if mask.shape != (n,):
        raise ValueError(f"reset_mask must have shape ({n},), got {mask.shape}")
    if "road" in options:
        road_specs = [options.pop("road")] * n
    if "roads" in options:
        road_specs = list(options.pop("roads"))
        if len(road_specs) != n:
            raise ValueError(f"options['roads'] must hold {n} roads, got {len(road_specs)}")
    if options:
        raise ValueError(f"unknown reset options {sorted(options)}; known: road, roads, reset_mask")
    seeds = None
    if seed is not None:
        seeds = [seed + i for i in range(n)] if isinstance(seed, (int, np.integer)) else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed must be an int or {n} seeds, got {len(seeds)}")
    return mask, road_specs, seeds


class MRQuarterCarVectorEnv(VectorEnv):
    """``num_envs`` quarter cars with one configuration; see :class:`~mr_suspension_env.env.MRQuarterCarEnv`."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"], "render_fps": 50}  # noqa: RUF012
    ENV_ID = "MRQuarterCar-v0"  # the task: its car and defaults are tasks.TASKS[ENV_ID]

    def __init__(
        self,
        num_envs: int = 1,
        config: dict[str, Any] | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
    ) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.autoreset_mode = autoreset_mode_of(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        if max_episode_steps is not None and not (
            isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1
        ):
            raise ValueError(f"max_episode_steps must be a positive integer or None (the config's episode length), "
                             f"got {max_episode_steps!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.config = merge_config(task_config(self.ENV_ID), config)
        # None: the config's episode length (episode_duration × control_frequency), as the single env
        self.max_episode_steps = episode_steps(self.config) if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = render_mode
        self._batch = CarBatch(self.config, self.num_envs)
        self._sampler = build_sampler(self.config)
        car = self._batch.car
        self.v_max = float(car.v_max)
        self.single_action_space = FastBox(np.float32(car.v_min), np.float32(self.v_max), (1,), np.float32)
        self.action_space = FastBox(np.float32(car.v_min), np.float32(self.v_max), (self.num_envs, 1), np.float32)
        self.single_observation_space = spaces.Box(self._batch.obs_low, self._batch.obs_high, dtype=np.float32)
        self.observation_space = spaces.Box(
            np.tile(self._batch.obs_low, (self.num_envs, 1)),
            np.tile(self._batch.obs_high, (self.num_envs, 1)),
            dtype=np.float32,
        )
        self.observation_names = self._batch.obs_names
        self._rngs: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._noise_rng = seeding.np_random()[0]
        self._road_specs: list[Any] = [self.config["road"]] * self.num_envs
        self._all = np.ones(self.num_envs, dtype=np.bool_)
        self._info_cols = np.array([kernel.OUTPUT_INDEX[c] for c in INFO_CHANNELS])
        self._masks = {"_" + k: self._all for k in (*INFO_CHANNELS, "voltage", "time", "reward_terms")}
        self._term_masks = {"_" + t: self._all for t in self._batch.term_names}
        self._renderer = None
        self._commands = np.zeros(self.num_envs)  # the clipped voltages of the current step
        self._ended = np.zeros(self.num_envs, dtype=np.bool_)  # NEXT_STEP: cars to reset at the next step

    @property
    def batch(self) -> CarBatch:
        """The cars themselves (state, road buffer, filter state): for planners granted the full state,
        such as ``agents.mpc.PreviewMPC``; policies that act on observations never need it."""
        return self._batch

    # --- reset ---------------------------------------------------------------------------------------
    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset all cars (or those in ``options["reset_mask"]``). ``seed``: an int (car i gets seed + i) or
        one seed per car. ``options["road"]``: a road for every car; ``options["roads"]``: one per car."""
        mask, self._road_specs, seeds = reset_arguments(seed, options, self.num_envs, self._road_specs)
        if seeds is not None:
            for i in np.nonzero(mask)[0]:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
            self._noise_rng = seeding.np_random(seeds[0])[0]
        idx = np.nonzero(mask)[0]
        self._reset_cars(idx)
        self._ended[idx] = False
        volts = np.ascontiguousarray(self._batch.channel("voltage_filtered"))  # a reset's info: U, as the single env's
        return self._batch.observations(self._noise_rng), self._step_info(volts)

    def _reset_cars(self, idx: np.ndarray) -> None:
        duration = self.config["episode_duration"]
        roads = [
            self._sampler.sample(self._rngs[i]) if self._road_specs[i] is None
            else road_from_spec(self._road_specs[i], duration)
            for i in idx
        ]
        self._batch.reset_cars(idx, roads, float(self.config["initial_voltage"]))

    # --- step ----------------------------------------------------------------------------------------
    def step(self, actions):
        b = self._batch
        a = actions if isinstance(actions, np.ndarray) and actions.dtype.kind == "f" else _numeric_actions(actions)
        if a.shape not in ((self.num_envs,), (self.num_envs, 1)):
            raise ValueError(f"actions must have shape ({self.num_envs}, 1) or ({self.num_envs},), got {a.shape}")
        i = _clip_commands(a.reshape(self.num_envs), b.car.v_min, self.v_max, self._commands)
        if i >= 0:
            raise ValueError(f"actions must be finite; car {i} got {float(a.reshape(-1)[i])!r}")
        bad = b.step(self._commands)
        if bad.size:
            raise SimulationDiverged(b.divergence_message(int(bad[0])))
        rewards = b.reward.copy()
        if self.config["terminate_on_bump_stop"]:
            terminated = np.abs(b.channel("sws")) > self.config["reward"]["sws_limit"]
        else:
            terminated = np.zeros(self.num_envs, dtype=np.bool_)
        truncated = (b.steps >= self.max_episode_steps) & ~terminated
        volts = b._volts[:, 0]  # as applied (zero for the passive car)
        obs = b.observations(self._noise_rng)
        restart, self._ended = autoreset_cars(self.autoreset_mode, self._ended, rewards, terminated, truncated)
        final = None
        if self.autoreset_mode == AutoresetMode.SAME_STEP and restart.any():
            final = final_entries(obs, self._step_info(volts), restart)
        if restart.any():
            idx = np.nonzero(restart)[0]
            self._reset_cars(idx)
            obs[idx] = b.observations(self._noise_rng)[idx]
            # a new episode's info is its reset's, as the single env's: the voltage there is the filtered one
            volts = np.where(restart, b.channel("voltage_filtered"), volts)
        info = self._step_info(volts)
        if final is not None:
            info.update(final)
        return obs, rewards, terminated, truncated, info

    def _step_info(self, volts: np.ndarray) -> dict[str, Any]:
        b = self._batch
        # one fresh array; the entries are its rows
        rows = np.empty((len(INFO_CHANNELS) + 2 + len(b.term_names), self.num_envs))
        _gather_info(b.record, self._info_cols, volts, b.steps, b.dt, b.terms, rows)
        info: dict[str, Any] = dict(zip(INFO_CHANNELS, rows, strict=False))
        k = len(INFO_CHANNELS)
        info["voltage"] = rows[k]
        info["time"] = rows[k + 1]
        info["reward_terms"] = dict(zip(b.term_names, rows[k + 2 :], strict=True))
        info["reward_terms"].update(self._term_masks)
        info.update(self._masks)
        return info

    def render(self):
        """rgb_array of car 0."""
        if self.render_mode is None:
            return None
        from .rendering import CarRenderer

        if self._renderer is None:
            self._renderer = CarRenderer(self._batch.car, "rgb_array")
        b = self._batch
        return self._renderer.draw(
            b.record[0, 0], b.road_buf[0, b.offsets[0]], float(b._volts[0, 0]), float(b.steps[0] * b.dt)
        )

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def autoreset_mode_of(mode: AutoresetMode | str) -> AutoresetMode:
    """A vector env's ``autoreset_mode`` argument checked: an ``AutoresetMode`` or its value."""
    try:
        return AutoresetMode(mode)
    except ValueError:
        names = ", ".join(f"AutoresetMode.{m.name} ({m.value!r})" for m in AutoresetMode)
        raise ValueError(f"autoreset_mode must be one of {names}, got {mode!r}") from None


def autoreset_cars(mode: AutoresetMode, ended: np.ndarray, rewards: np.ndarray, terminated: np.ndarray,
                   truncated: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the cars to restart now, the cars to restart at the next step) after a step, by autoreset ``mode``:
    ``SAME_STEP`` those that ended now; ``NEXT_STEP`` those that ended at the last step (``ended``), whose
    step just taken is dropped in place (reward 0, not terminated, not truncated); ``DISABLED`` none."""
    if mode == AutoresetMode.SAME_STEP:
        return terminated | truncated, ended
    if mode == AutoresetMode.NEXT_STEP:
        rewards[ended] = 0.0  # ended itself is returned as the restarts: the new ended is a fresh array
        terminated[ended] = truncated[ended] = False
        return ended, terminated | truncated
    return np.zeros_like(ended), ended  # DISABLED: the caller resets


def final_entries(obs: np.ndarray, info: dict[str, Any], done: np.ndarray) -> dict[str, Any]:
    """The info entries of a ``SAME_STEP`` autoreset for the cars ``done``, laid out as Gymnasium's
    ``SyncVectorEnv`` lays them out: ``final_obs`` an object array holding the ending cars' observations
    (``None`` for the others), ``final_info`` the step's ``info`` as a dict of arrays over the cars, zero
    for the cars that go on, each array with its mask ``_key`` (nested dicts, the reward terms, the same
    way), and the masks ``_final_obs``, ``_final_info``."""
    final_obs = np.full(done.size, None, dtype=object)
    for i in np.nonzero(done)[0]:
        final_obs[i] = obs[i].copy()
    return {"final_obs": final_obs, "_final_obs": done.copy(),
            "final_info": _masked(info, done), "_final_info": done.copy()}


def step_values(info: dict[str, Any], *key: str) -> np.ndarray:
    """Every car's value of ``info[key…]`` at the step just taken (``step_values(info, "sws")``,
    ``step_values(info, "reward_terms", "acc")``): where an episode ended, its last one from
    ``final_info``, not the next episode's start that ``info`` then holds."""
    now, final = info, info.get("final_info")
    for k in key:
        now, final = now[k], None if final is None else final[k]
    if final is None:
        return np.asarray(now)
    ended = info["_final_info"]
    return np.where(ended.reshape(ended.shape + (1,) * (np.ndim(now) - 1)), final, now)


def _masked(info: dict[str, Any], done: np.ndarray) -> dict[str, Any]:
    """``info`` without its masks, each array zero where ``done`` is not, each with the mask ``done``."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        if isinstance(value, dict):
            out[key] = _masked(value, done)
        else:
            value = np.asarray(value)
            keep = done.reshape(done.shape + (1,) * (value.ndim - 1))
            out[key] = np.where(keep, value, np.zeros((), dtype=value.dtype))
        out["_" + key] = done.copy()
    return out


def _numeric_actions(actions) -> np.ndarray:
    arr = np.asarray(actions)
    if arr.dtype.kind not in "iuf":  # booleans, strings, objects: an action is volts
        raise ValueError(f"actions must be numbers (volts), got dtype {arr.dtype}: {actions!r}")
    return arr.astype(float)


@njit(cache=True, error_model="numpy")
def _clip_commands(actions, v_min, v_max, out):
    """out = actions clipped to [v_min, v_max] (as np.clip); the index of the first non-finite action,
    or −1. One pass, no temporary arrays: this runs every step."""
    for i in range(actions.size):
        a = float(actions[i])
        if not math.isfinite(a):
            return i
        out[i] = min(max(a, v_min), v_max)
    return -1


@njit(cache=True, error_model="numpy")
def _gather_info(record, cols, volts, steps, dt, terms, rows):
    """The step's info arrays, one per row of ``rows``: the record channels ``cols``, the applied
    voltage, the time and the reward terms."""
    # Row by row: the rows lie 8·num_envs bytes apart, so writing all of them car by car maps every store
    # of a car to one cache set, and past a dozen rows they evict each other (4x slower at 13 rows).
    k = cols.size
    n = record.shape[0]
    for c in range(k):
        col = cols[c]
        for i in range(n):
            rows[c, i] = record[i, 0, col]
    for i in range(n):
        rows[k, i] = volts[i]
        rows[k + 1, i] = steps[i] * dt
    for t in range(terms.shape[1]):
        for i in range(n):
            rows[k + 2 + t, i] = terms[i, t]


class MRQuarterCarV1VectorEnv(MRQuarterCarVectorEnv):
    """``num_envs`` cars of ``MRQuarterCar-v1``; see :class:`~mr_suspension_env.env.MRQuarterCarV1Env`."""

    ENV_ID = "MRQuarterCar-v1"


class MRQuarterCarPreviewVectorEnv(MRQuarterCarVectorEnv):
    """``num_envs`` cars of ``MRQuarterCarPreview-v0``; see :class:`~mr_suspension_env.env.MRQuarterCarPreviewEnv`."""

    ENV_ID = "MRQuarterCarPreview-v0"


class MRQuarterCarPreviewV1VectorEnv(MRQuarterCarV1VectorEnv):
    """``num_envs`` cars of ``MRQuarterCarPreview-v1``; see :class:`~mr_suspension_env.env.MRQuarterCarPreviewV1Env`."""

    ENV_ID = "MRQuarterCarPreview-v1"
