"""Stable-Baselines3 ``VecEnv`` over the native vector env: SB3 trains on all cars in one kernel call.

SB3's conventions: ``reset()`` returns observations only (seeds set by ``seed()`` apply to the next
reset), ``step_wait`` returns ``dones = terminated | truncated`` and one info dict per env, where a
finished env carries ``terminal_observation`` and ``TimeLimit.truncated``; the returned observation is
already the next episode's first (our env's ``SAME_STEP`` autoreset is exactly this).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from .vector_env import MRQuarterCarVectorEnv


class SB3VecEnv(VecEnv):
    """``reset_seed``: reseed every reset with it (car i gets reset_seed + i): a fixed episode set, as a
    validation env needs; otherwise seeds come from ``seed()`` once, as in SB3.

    ``action_low`` (V, below the damper's v_min) widens the action box the agent sees: the env clips
    commands below v_min to v_min, so a whole part of the agent's range means "off". A squashed
    (tanh) policy such as SAC's cannot reach the bound of its box, and "off" is where a good
    semi-active law spends most of its time."""

    def __init__(self, venv: MRQuarterCarVectorEnv, reset_seed: int | None = None,
                 action_low: float | None = None) -> None:
        from gymnasium import spaces
        from gymnasium.vector import AutoresetMode

        if venv.autoreset_mode != AutoresetMode.SAME_STEP:  # SB3 reads an ending step's last observation from it
            raise ValueError(f"SB3VecEnv needs a vector env with autoreset_mode SAME_STEP, got {venv.autoreset_mode}")
        self.venv = venv
        self.reset_seed = reset_seed
        action_space = venv.single_action_space
        if action_low is not None:
            if not (np.isfinite(action_low) and action_low < action_space.low[0]):
                raise ValueError(f"action_low must be finite and below {action_space.low[0]} V, got {action_low!r}")
            action_space = spaces.Box(np.float32(action_low), action_space.high[0], action_space.shape, np.float32)
        super().__init__(venv.num_envs, venv.single_observation_space, action_space)
        self._actions: np.ndarray | None = None

    @classmethod
    def make(cls, num_envs: int, config: dict[str, Any] | None = None, max_episode_steps: int | None = None,
             reset_seed: int | None = None, action_low: float | None = None) -> SB3VecEnv:
        venv = MRQuarterCarVectorEnv(num_envs, config=config, max_episode_steps=max_episode_steps)
        return cls(venv, reset_seed, action_low)

    def reset(self) -> np.ndarray:
        if self.reset_seed is not None:
            seeds = [self.reset_seed + i for i in range(self.num_envs)]
        else:
            seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = self._options[0] if self._options and self._options[0] else None
        obs, _ = self.venv.reset(seed=seeds, options=options)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final_obs = info["final_obs"]
            # the ending cars' last info (a dict of arrays over the cars), as SB3's one dict per env
            final = {k: v for k, v in info["final_info"].items() if not k.startswith("_") and k != "reward_terms"}
            for i in np.nonzero(dones)[0]:
                infos[i] = {
                    "terminal_observation": final_obs[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    **{k: v[i] for k, v in final.items()},
                }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def _indices(self, indices: VecEnvIndices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Iterable[np.ndarray | None]:
        return [self.venv.render()] + [None] * (self.num_envs - 1)
