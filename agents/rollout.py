"""Run any policy (baseline or SB3 model) for whole episodes on the native vector env."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mr_suspension_env.vector_env import MRQuarterCarVectorEnv, step_values


def run_episodes(
    policy: Any,
    config: Mapping[str, Any] | None,
    n_episodes: int,
    seed: int,
    max_steps: int | None = None,
    roads: Sequence[Any] | None = None,
    record: Sequence[str] = (),
    env_id: str | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Run ``n_episodes`` episodes (car i reset with seed + i, or on ``roads[i]``), one car per episode,
    all in one vector env, ``policy.predict`` on the batch. ``max_steps``: the config's episode length
    unless given. A policy with a ``begin_episodes(venv)`` method is handed the env after its reset
    (``oracle.OpenLoopPolicy``, ``mpc.PreviewMPC``). ``env_id``: a multi-corner task (``MRHalfCar-v0``,
    ``MRFullCar-v0``) runs on its own vector env, ``config`` its env config (episodes as long as it says);
    else the quarter car's. Returns each episode's undiscounted return and, for each info channel in
    ``record``, its (n_episodes, steps) history."""
    venv = _vector_env(env_id, n_episodes, dict(config or {}), max_steps)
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
        for c in record:  # an ending episode's last sample, not the next one's start
            history[c][:, k] = step_values(info, c)
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    venv.close()
    return returns, history


def _vector_env(env_id: str | None, n: int, config: dict[str, Any], max_steps: int | None):
    from .training import VEHICLE_TASKS, vector_env_class

    if env_id in VEHICLE_TASKS:
        if max_steps is not None:
            raise ValueError(f"max_steps is not taken for {env_id}: its config's episode_duration sets the length")
        return vector_env_class(env_id)(n, config=config)
    return MRQuarterCarVectorEnv(n, config=config, max_episode_steps=max_steps)


def episode_returns(
    policy: Any,
    config: Mapping[str, Any] | None,
    n_episodes: int,
    seed: int,
    max_steps: int | None = None,
    roads: Sequence[Any] | None = None,
    env_id: str | None = None,
) -> np.ndarray:
    """Undiscounted return of each episode of :func:`run_episodes`."""
    return run_episodes(policy, config, n_episodes, seed, max_steps, roads, env_id=env_id)[0]
