"""Run any policy (baseline or SB3 model) for whole episodes on the native vector env."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mr_suspension_env.vector_env import MRQuarterCarVectorEnv


def run_episodes(
    policy: Any,
    config: Mapping[str, Any] | None,
    n_episodes: int,
    seed: int,
    max_steps: int | None = None,
    roads: Sequence[Any] | None = None,
    record: Sequence[str] = (),
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Run ``n_episodes`` episodes (car i reset with seed + i, or on ``roads[i]``), one car per episode,
    all in one vector env, ``policy.predict`` on the batch. ``max_steps``: the config's episode length
    unless given. A policy with a ``begin_episodes(venv)`` method is handed the env after its reset
    (``oracle.OpenLoopPolicy``, ``mpc.PreviewMPC``). Returns each episode's undiscounted return and, for
    each info channel in ``record``, its (n_episodes, steps) history."""
    venv = MRQuarterCarVectorEnv(n_episodes, config=dict(config or {}), max_episode_steps=max_steps)
    max_steps = venv.max_episode_steps
    options = {"roads": list(roads)} if roads is not None else None
    obs, _ = venv.reset(seed=seed, options=options)
    if hasattr(policy, "begin_episodes"):  # open-loop sequences and planners that read the env's state
        policy.begin_episodes(venv)
    returns = np.zeros(n_episodes)
    history = {c: np.zeros((n_episodes, max_steps)) for c in record}
    alive = np.ones(n_episodes, dtype=bool)
    for k in range(max_steps):
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = venv.step(action)
        returns += np.where(alive, reward, 0.0)
        for c in record:
            history[c][:, k] = info[c]
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    venv.close()
    return returns, history


def episode_returns(
    policy: Any,
    config: Mapping[str, Any] | None,
    n_episodes: int,
    seed: int,
    max_steps: int | None = None,
    roads: Sequence[Any] | None = None,
) -> np.ndarray:
    """Undiscounted return of each episode of :func:`run_episodes`."""
    return run_episodes(policy, config, n_episodes, seed, max_steps, roads)[0]
