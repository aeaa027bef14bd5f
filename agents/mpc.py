"""Preview MPC: a receding-horizon controller that sees the road H control steps ahead.

At every re-planning step it maximises the env's own return over the next H steps (``oracle``'s exact
gradient and bounded L-BFGS-B, warm-started from its previous plan shifted on) and applies the plan's
first commands until it re-plans. It is a realistic "preview" reference, above what a causal
controller without preview can do and below the clairvoyant oracle: it knows the road only H steps
(H·dt·speed metres) ahead, as a preview sensor would, but it is granted the car's full state, the
damper's internal y, z and U included (an ideal observer), and the env's reward as its cost.

The road it sees is the env's own buffer over the horizon at the kernel's half-substep grid: the
same information as the ``preview_steps`` observation, at the resolution the physics uses. Near the
episode's end its horizon is what is left of the road buffer.

``road="hold"`` takes the preview away: the plan assumes the road stays at its present height over the
horizon. On an ISO 8608 road (height spectrum ∝ n⁻², a random walk over the standard's band) the present
height is the least-squares forecast of every later one, so this is the MPC of a controller without
preview that still has the ideal observer: a near-causal reference for what sensors-only control can
reach, not a bound proved (a stochastic optimum could hedge where this plans on one forecast).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from .oracle import OracleError, ReturnModel

ROAD_MODELS = ("preview", "hold")  # the road ahead as it is; the present height held (no preview)


class PreviewMPC:
    """Receding-horizon preview control over ``horizon`` steps, re-planned every ``replan`` steps with at
    most ``maxiter`` L-BFGS-B iterations per plan, over the road ahead (``road="preview"``) or the present
    road height held (``"hold"``: no preview). Call :meth:`begin_episodes` with the vector env
    (``rollout.run_episodes`` does) before :meth:`predict`."""

    damper = "mr"
    observation_config: Mapping[str, Any] = {}

    def __init__(self, horizon: int = 50, replan: int = 1, maxiter: int = 20, road: str = "preview") -> None:
        for name, value in (("horizon", horizon), ("replan", replan), ("maxiter", maxiter)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise OracleError(f"mpc {name} must be a positive integer, got {value!r}")
        if replan > horizon:
            raise OracleError(f"mpc replan ({replan}) must not exceed the horizon ({horizon} steps)")
        if road not in ROAD_MODELS:
            raise OracleError(f"mpc road must be one of {', '.join(ROAD_MODELS)}, got {road!r}")
        self.horizon, self.replan, self.maxiter, self.road = int(horizon), int(replan), int(maxiter), road
        self.name = (f"mpc-H{self.horizon}" + (f"-every{self.replan}" if self.replan > 1 else "")
                     + ("-hold" if road == "hold" else ""))
        self.venv = None
        self.seconds = 0.0  # planning time, over all cars and steps
        self.car_steps = 0

    def begin_episodes(self, venv: Any) -> None:
        self.venv = venv
        self.model = ReturnModel(venv.config)
        n = venv.num_envs
        self.plans = np.full((n, self.horizon), float(venv.config["initial_voltage"]))
        self.age = np.full(n, self.replan)  # steps since each car's last plan: plan at the first step

    def _plan(self, i: int) -> None:
        b = self.venv.batch
        m2 = 2 * b.m
        off = int(b.offsets[i])
        h = min(self.horizon, (b.buf_len - 1 - off) // m2)
        if h < 1:
            raise RuntimeError(f"car {i}: no road left in the buffer to plan over")
        road = b.road_buf[i, off: off + m2 * h + 1]
        if self.road == "hold":
            road = np.full_like(road, road[0])
        zi = b.wk_zi[:, i, :] if b.wk else None
        state = b.states[i]
        lo, hi = self.model.v_min, self.model.v_max
        # the previous plan shifted on by the steps it was used, its last command held
        x0 = np.clip(np.concatenate([self.plans[i, self.age[i]:], np.full(self.age[i], self.plans[i, -1])])[:h], lo, hi)
        res = self.model.ascend(state, road, x0, zi, {"maxiter": self.maxiter, "ftol": 1e-10, "gtol": 1e-8})
        self.plans[i, :h] = res.x
        self.plans[i, h:] = res.x[-1]
        self.age[i] = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if self.venv is None:
            raise RuntimeError("PreviewMPC needs the env: call begin_episodes(venv) after its reset")
        t0 = time.perf_counter()
        n = self.venv.num_envs
        steps = self.venv.batch.steps
        out = np.empty(n)
        for i in range(n):
            if steps[i] == 0 and self.age[i] != self.replan:  # a fresh episode: forget the old plan
                self.plans[i] = float(self.venv.config["initial_voltage"])
                self.age[i] = self.replan
            if self.age[i] >= self.replan:
                self._plan(i)
            out[i] = self.plans[i, self.age[i]]
            self.age[i] += 1
        self.seconds += time.perf_counter() - t0
        self.car_steps += n
        return out, None

    @property
    def ms_per_step(self) -> float:
        """Planning time per car and control step so far, ms."""
        return 1e3 * self.seconds / max(self.car_steps, 1)
