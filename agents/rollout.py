"""Run any policy (baseline or SB3 model) for whole episodes on the native vector env."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mr_suspension_env.vector_env import MRQuarterCarVectorEnv


def episode_returns(
    policy: Any,
    config: Mapping[str, Any] | None,
    n_episodes: int,
    seed: int,
    max_steps: int = 1000,
    roads: Sequence[Any] | None = None,
) -> np.ndarray:
    """Undiscounted return of each of ``n_episodes`` episodes (car i reset with seed + i, or on
    ``roads[i]``), one car per episode, all in one vector env; ``policy.predict`` on the batch."""
    venv = MRQuarterCarVectorEnv(n_episodes, config=dict(config or {}), max_episode_steps=max_steps)
    options = {"roads": list(roads)} if roads is not None else None
    obs, _ = venv.reset(seed=seed, options=options)
    returns = np.zeros(n_episodes)
    alive = np.ones(n_episodes, dtype=bool)
    for _ in range(max_steps):
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, _ = venv.step(action)
        returns += np.where(alive, reward, 0.0)
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    return returns
