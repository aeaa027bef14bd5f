"""Native vector versions of ``MRHalfCar-v0`` and ``MRFullCar-v0``: all cars advance in one kernel
call.

``gym.make_vec("MRFullCar-v0", num_envs=N, vectorization_mode="vector_entry_point", config={...})``.
Autoreset is ``SAME_STEP`` in Gymnasium's vector layout, as the quarter car's: a finished car's step
returns its next episode's first observation and info, with the last observation in
``info["final_obs"]`` (an object array, ``None`` for the cars that go on) and the last info in
``info["final_info"]`` (a dict of arrays over the cars with a mask ``_key`` each; masks
``_final_obs``, ``_final_info``). Car i seeded with s draws the roads of the single env reset with
s, and steps through the same kernel (bit for bit below ``kernel.PARALLEL_MIN_CARS`` cars; from
there on, blocks of cars in SIMD form on all cores, ``blocks``: the passive car bit for bit, the MR
car to rounding, ≤ 1e-11 of a channel's peak in tests/vehicles/test_blocks.py).
``autoreset_mode`` NEXT_STEP and DISABLED as the quarter car's. ``mr_suspension_env.sb3_vec_env.SB3VecEnv``
wraps it for SB3.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from ..fast_box import FastBox
from ..simulate import SimulationDiverged
from ..vector_env import autoreset_cars, autoreset_mode_of, final_entries, reset_arguments
from .batch import VehicleBatch, check_actions, clip_voltages
from .config import merge_vehicle_config, vehicle_defaults
from .params import FullCarParams, HalfCarParams


class MRHalfCarVectorEnv(VectorEnv):
    """``num_envs`` half cars with one configuration; see :class:`~mr_suspension_env.vehicles.env.MRHalfCarEnv`."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}  # noqa: RUF012
    ENV_ID = "MRHalfCar-v0"
    PARAMS: type[HalfCarParams] | type[FullCarParams] = HalfCarParams

    def __init__(self, num_envs: int = 1, config: dict[str, Any] | None = None, render_mode: str | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.autoreset_mode = autoreset_mode_of(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        if render_mode is not None:
            raise ValueError(f"{self.ENV_ID} has no render modes yet, got render_mode={render_mode!r}")
        self.render_mode = None
        self.num_envs = int(num_envs)
        self.config = merge_vehicle_config(vehicle_defaults(self.PARAMS), config, self.PARAMS)
        self.batch = b = VehicleBatch(self.config, self.PARAMS, self.num_envs)
        self.max_episode_steps = b.max_steps
        v = b.vehicle
        nc = v.n_corners
        self.single_action_space = FastBox(np.float32(v.v_min), np.float32(v.v_max), (nc,), np.float32)
        self.action_space = FastBox(np.float32(v.v_min), np.float32(v.v_max), (self.num_envs, nc), np.float32)
        self.single_observation_space = spaces.Box(b.obs_low, b.obs_high, dtype=np.float32)
        self.observation_space = spaces.Box(np.tile(b.obs_low, (self.num_envs, 1)),
                                            np.tile(b.obs_high, (self.num_envs, 1)), dtype=np.float32)
        self.observation_names = b.obs_names
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._road_specs: list[Any] = [self.config["road"]] * self.num_envs
        self._all = np.ones(self.num_envs, dtype=np.bool_)
        self._ended = np.zeros(self.num_envs, dtype=np.bool_)  # NEXT_STEP: cars to reset at the next step

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset all cars (or ``options["reset_mask"]``'s). ``seed``: an int (car i gets seed + i) or one per
        car. ``options["road"]``: a road for every car; ``options["roads"]``: one per car."""
        mask, self._road_specs, seeds = reset_arguments(seed, options, self.num_envs, self._road_specs)
        if seeds is not None:
            for i in np.nonzero(mask)[0]:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        idx = np.nonzero(mask)[0]
        self._reset_cars(idx)
        self._ended[idx] = False
        return self.batch.observations(), self._infos()

    def _reset_cars(self, idx: np.ndarray) -> None:
        b = self.batch
        roads = [b.draw_road(self._rngs[i]) if self._road_specs[i] is None else b.road_from_spec(self._road_specs[i])
                 for i in idx]
        b.reset_cars(idx, roads)

    def step(self, actions):
        b = self.batch
        v = b.vehicle
        volts = clip_voltages(check_actions(actions, (self.num_envs, v.n_corners)), v.v_min, v.v_max)
        bad = b.step(volts)
        if bad.size:
            raise SimulationDiverged(f"{self.ENV_ID}: car {int(bad[0])}'s state became non-finite")
        rewards = b.reward.copy()
        truncated = b.steps >= b.max_steps
        terminated = np.zeros(self.num_envs, dtype=np.bool_)
        restart, self._ended = autoreset_cars(self.autoreset_mode, self._ended, rewards, terminated, truncated)
        final = None
        if self.autoreset_mode == AutoresetMode.SAME_STEP and restart.any():
            final = final_entries(b.observations(), self._infos(), restart)
        if restart.any():
            self._reset_cars(np.nonzero(restart)[0])
        infos = self._infos()
        if final is not None:
            infos.update(final)
        return b.observations(), rewards, terminated, truncated, infos

    def _infos(self) -> dict[str, Any]:
        """The info of every car as arrays (gymnasium's vector convention: a key, a mask)."""
        b = self.batch
        rec = b.record[:, 0, :]
        info: dict[str, Any] = {"time": b.steps * b.dt}
        for key, col in b.info_body:
            info[key] = rec[:, col].copy()
        for key, cols in b.info_corner:
            info[key] = rec[:, cols]
        info["voltage"] = b.volts[:, 0, :].copy()
        info["reward_terms"] = {k: b.terms[:, j].copy() for j, k in enumerate(b.term_names)}
        info["reward_terms"].update({"_" + k: self._all for k in b.term_names})
        for key in list(info):
            info["_" + key] = self._all
        return info


class MRFullCarVectorEnv(MRHalfCarVectorEnv):
    """``num_envs`` full cars; see :class:`~mr_suspension_env.vehicles.env.MRFullCarEnv`."""

    ENV_ID = "MRFullCar-v0"
    PARAMS = FullCarParams
