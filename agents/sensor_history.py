"""The sensors' recent history as extra policy inputs: each reading's running RMS over the last τ seconds.

A road's class and the car's speed hold for a whole episode, and a planner that knows them hedges
differently on a smooth and on a rough road; the six sensor readings of one step do not tell them apart
(a frame stack of the last 80 ms neither, README "A history of the sensors"). The RMS of each reading
over the last second does: it is the road's roughness as the car feels it. ``running_rms: [τ₁, ...]`` in
a run's config (seconds) appends, for each τ, log(RMS) of every observation entry over an exponential
window of time constant τ,

    m_k = a·m_(k−1) + (1 − a)·o_k²,  w_k = a·w_(k−1) + (1 − a),  a = e^(−dt/τ),  feature = ln(√(m_k/w_k) + ε),

from the episode's first step (w corrects the window's start, so the first feature is ln|o₀|); the log
makes one order of magnitude of roughness one step of input, whatever the class. The policy is still
causal and sensors-only: it reads nothing the sensors did not give. Training (``training.open_envs``:
:class:`HistoryVecEnv` under the normalisation; DAgger's collection and fit) and acting
(``policies.TrainedPolicy``) compute the features by the same :class:`RunningRMS`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

EPS = 1e-6  # in the reading's own unit, so that a reading that stays at 0 (U at 0 V) gives a finite feature
KEY = "running_rms"


def check_running_rms(value: Any, source: str) -> list[float]:
    """The time constants of a ``running_rms`` entry; ValueError naming ``source`` for a bad one."""
    ok = isinstance(value, (list, tuple)) and len(value) > 0
    if ok:
        ok = all(isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t) and t > 0 for t in value)
    if not ok:
        raise ValueError(f"{source}: {KEY} must be a non-empty list of time constants in seconds (positive "
                         f"numbers), got {value!r}")
    return [float(t) for t in value]


class RunningRMS:
    """The features of ``running_rms: taus`` for a batch of cars at control period ``dt`` (s).

    Call it with each step's observations (n, D) in order; it returns (n, D·(1 + len(taus))), the
    observations then their log-RMS per τ. :meth:`reset` starts every car's window afresh (new
    episodes), :meth:`reset_rows` some of them; a change of batch size starts all afresh."""

    def __init__(self, taus: Sequence[float], dt: float) -> None:
        self.taus = check_running_rms(list(taus), "RunningRMS")
        self.decay = np.array([math.exp(-dt / t) for t in self.taus])
        self._m: np.ndarray | None = None  # (n, len(taus), D) running mean squares, unnormalised
        self._w: np.ndarray | None = None  # (n, len(taus)) their weights

    def width(self, d: int) -> int:
        """The feature vector's length for D observation entries."""
        return d * (1 + len(self.taus))

    def reset(self) -> None:
        self._m = self._w = None

    def reset_rows(self, rows: np.ndarray) -> None:
        if self._m is not None:
            self._m[rows] = 0.0
            self._w[rows] = 0.0

    def _advance(self, m: np.ndarray, w: np.ndarray, o: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(m, w) one step on with readings o (n, D), and the features of o."""
        a = self.decay[None, :, None]
        m = a * m + (1.0 - a) * o.astype(np.float64)[:, None, :] ** 2
        w = self.decay[None, :] * w + (1.0 - self.decay[None, :])
        rms = np.sqrt(m / w[:, :, None])
        return m, w, np.concatenate([o, np.log(rms + EPS).reshape(len(o), -1).astype(np.float32)], axis=1)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        o = obs[None] if obs.ndim == 1 else obs
        n, d = o.shape
        if self._m is None or self._m.shape != (n, len(self.taus), d):
            self._m = np.zeros((n, len(self.taus), d))
            self._w = np.zeros((n, len(self.taus)))
        self._m, self._w, out = self._advance(self._m, self._w, o)
        return out[0] if obs.ndim == 1 else out

    def peek(self, row: int, obs: np.ndarray) -> np.ndarray:
        """Car ``row``'s features for the readings ``obs`` (D,), as the next call would give them, without
        moving any window (a finished episode's terminal observation)."""
        o = np.asarray(obs, dtype=np.float32)[None]
        if self._m is None:
            m, w = np.zeros((1, len(self.taus), o.shape[1])), np.zeros((1, len(self.taus)))
        else:
            m, w = self._m[row: row + 1], self._w[row: row + 1]
        return self._advance(m, w, o)[2][0]


def run_running_rms(hp: Any, env_config: Any, env_id: str) -> RunningRMS | None:
    """The :class:`RunningRMS` of a run's hyperparameters (None without ``running_rms``), at its env's
    control period."""
    if not hp.get(KEY):
        return None
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    cfg = merge_config(task_config(env_id), env_config or {})
    return RunningRMS(hp[KEY], 1.0 / float(cfg["control_frequency"]))


def history_vec_env(venv: Any, rms: RunningRMS) -> Any:
    """:class:`HistoryVecEnv` over an SB3 ``VecEnv`` (built here so that importing this module needs no SB3)."""
    from gymnasium import spaces
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class HistoryVecEnv(VecEnvWrapper):
        """An SB3 VecEnv whose observations carry :class:`RunningRMS` features; a finished car's window
        starts afresh with its next episode (its terminal observation gets the old window's features)."""

        def __init__(self) -> None:
            low, high = venv.observation_space.low, venv.observation_space.high
            d = low.size
            k = len(rms.taus)
            # ln(RMS + ε) of a reading bounded by ±b lies in [ln ε, ln(b + ε)]
            f_low = np.full(d * k, math.log(EPS), dtype=np.float32)
            f_high = np.tile(np.log(np.maximum(np.abs(low), np.abs(high)) + EPS), k).astype(np.float32)
            space = spaces.Box(np.concatenate([low, f_low]), np.concatenate([high, f_high]), dtype=np.float32)
            super().__init__(venv, observation_space=space)

        def reset(self):
            rms.reset()
            return rms(self.venv.reset())

        def step_wait(self):
            obs, reward, done, infos = self.venv.step_wait()
            if done.any():
                rows = np.nonzero(done)[0]
                for i in rows:  # the finished episode's last observation, with that episode's window
                    last = infos[i].get("terminal_observation")
                    if last is not None:
                        infos[i]["terminal_observation"] = rms.peek(int(i), last)
                rms.reset_rows(rows)
            return rms(obs), reward, done, infos

    return HistoryVecEnv()
