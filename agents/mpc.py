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
preview that still has the ideal observer. It plans on one forecast as if it were certain, so it
is not the best such a controller can do: a plan that hedges over the road's possible futures does
better.

``road="scenarios"`` is that hedge: no preview either, but the plan weighs ``scenarios`` sampled road
futures instead of one forecast (:class:`RoadFutures`: the increments of other roads of the episode's
class and speed, added to the present height; the controller knows the class and speed, not the
road). The
plan maximises the mean return over the futures and is re-planned every step: one plan for all of
them (``recourse=False``, the default: open loop under uncertainty, closed by the re-planning), or a
two-stage scenario tree (``recourse=True``): one first command for all futures (the one applied; it
cannot depend on which future comes), then a tail of commands per future. The tree's tails each know
their future, so it plans as if it will adapt perfectly and does worse than one plan for all
(``benchmarks/mpc_horizon.py``). ``futures="principal"`` draws the futures as the leading shapes of the
road's increments instead of random windows (:class:`RoadFutures`): no sampling noise from one plan to
the next, and with 8 of them the hedge beats 32 random ones. ``futures="conditioned"`` conditions those
shapes and their centre on the road the car has just driven (its last 100 ms, from the car's own road:
causal information, which a controller without preview reads from its wheel; :class:`RoadFutures`), on
the kernel's grid or, with ``past_stride=4``, at the control steps only.

``label_costs=True`` also records, at every plan, what a different first command would cost the plan:
:attr:`slopes` and :attr:`curvatures`, the slope and curvature of the planned (mean) return in the first
command with the rest of the plan held, from the return's exact gradient at the planned first command ±
``LABEL_COST_STEP`` (one-sided at a bound). The commands are unchanged; DAgger's cost-weighted loss reads
them (``agents.imitation``, ``loss: cost``).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from .oracle import OracleError, ReturnModel
from .road_futures import FUTURES, PAST_SAMPLES, RoadFutures

# the road ahead as it is; the present height held (no preview); sampled futures (no preview)
ROAD_MODELS = ("preview", "hold", "scenarios")
LABEL_COST_STEP = 0.05  # V: the first command's step either side of the plan's for its slope and curvature


class PreviewMPC:
    """Receding-horizon preview control over ``horizon`` steps, re-planned every ``replan`` steps with at
    most ``maxiter`` L-BFGS-B iterations per plan, over the road ahead (``road="preview"``), the present
    road height held (``"hold"``: no preview) or ``scenarios`` sampled road futures (``"scenarios"``:
    no preview, re-planned every step, ``recourse`` as in the module's docstring, the futures drawn from
    ``seed`` as random windows, or ``futures="principal"``: the road increments' leading shapes,
    ``"conditioned"``: those given the road's last 100 ms, :class:`RoadFutures`). Call
    :meth:`begin_episodes` with the vector env (``rollout.run_episodes`` does) before :meth:`predict`."""

    damper = "mr"
    observation_config: Mapping[str, Any] = {}

    def __init__(self, horizon: int = 50, replan: int = 1, maxiter: int = 20, road: str = "preview",
                 scenarios: int = 8, recourse: bool = False, seed: int = 0, futures: str = "sampled",
                 label_costs: bool = False, past_stride: int = 1) -> None:
        for name, value in (("horizon", horizon), ("replan", replan), ("maxiter", maxiter),
                            ("scenarios", scenarios)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise OracleError(f"mpc {name} must be a positive integer, got {value!r}")
        if replan > horizon:
            raise OracleError(f"mpc replan ({replan}) must not exceed the horizon ({horizon} steps)")
        if road not in ROAD_MODELS:
            raise OracleError(f"mpc road must be one of {', '.join(ROAD_MODELS)}, got {road!r}")
        if road == "scenarios" and replan != 1:  # only the first command is common to all futures
            raise OracleError(f"mpc road 'scenarios' re-plans every step (replan 1), got replan {replan}")
        if recourse and road != "scenarios":  # a tail per future needs futures
            raise OracleError(f"mpc recourse (a tail per road future, --mpc-tree) needs road 'scenarios', got road "
                              f"{road!r}")
        if futures not in FUTURES:
            raise OracleError(f"mpc futures must be one of {', '.join(FUTURES)}, got {futures!r}")
        if futures != "sampled" and road != "scenarios":
            raise OracleError(f"mpc futures {futures!r} shape the road futures of road 'scenarios', got road {road!r}")
        if label_costs and (recourse or replan != 1):  # a cost for every label: a plan at every step, one tail
            raise OracleError(f"mpc label costs need a plan every step (replan 1) and one tail for all futures (no "
                              f"recourse), got replan {replan}, recourse {recourse}")
        if past_stride != 1 and futures != "conditioned":
            raise OracleError(f"mpc past_stride thins the past of futures 'conditioned', got futures {futures!r}")
        RoadFutures.check_stride(past_stride)
        self.label_costs, self.past_stride = bool(label_costs), int(past_stride)
        self.horizon, self.replan, self.maxiter, self.road = int(horizon), int(replan), int(maxiter), road
        self.scenarios, self.recourse, self.seed, self.kind = int(scenarios), bool(recourse), int(seed), futures
        suffix = {"preview": "", "hold": "-hold",
                  "scenarios": f"-scenarios{self.scenarios}" + ("-tree" if self.recourse else "")
                  + ("" if futures == "sampled" else f"-{futures}")
                  + (f"{past_stride}" if past_stride != 1 else "")}[road]
        self.name = f"mpc-H{self.horizon}" + (f"-every{self.replan}" if self.replan > 1 else "") + suffix
        self._options = {"maxiter": self.maxiter, "ftol": 1e-10, "gtol": 1e-8}  # each plan's L-BFGS-B run
        self.venv = None
        self.seconds = 0.0  # planning time, over all cars and steps
        self.car_steps = 0

    def begin_episodes(self, venv: Any) -> None:
        self.venv = venv
        self.model = ReturnModel(venv.config)
        n = venv.num_envs
        self.plans = np.full((n, self.horizon), float(venv.config["initial_voltage"]))
        self.age = np.full(n, self.replan)  # steps since each car's last plan: plan at the first step
        self.rng = np.random.default_rng(self.seed)
        self.futures: dict[int, RoadFutures] = {}  # car → the sampler of its road's futures
        self.slopes = np.zeros(n)  # label_costs: each car's last plan's slope and curvature in its first command
        self.curvatures = np.zeros(n)

    def _futures(self, i: int, road: np.ndarray) -> np.ndarray:
        """Sampled futures of car i's road over the horizon ``road`` (from its present height road[0])."""
        own = self.venv.batch.roads[i]
        if i not in self.futures or self.futures[i].road is not own:
            self.futures[i] = RoadFutures(own, self.scenarios, self.rng, self.kind, self.past_stride)
        dt = 0.5 * self.venv.batch.h
        past = None
        if self.kind == "conditioned":  # the road's last heights before now, on the buffer's grid (in an
            # episode's first 100 ms they reach before t = 0: v1's pre-roll drove them, v0's car stood there)
            b = self.venv.batch
            now = float(b.buf_t0[i]) + int(b.offsets[i]) * dt
            past = own.samples(now - PAST_SAMPLES * dt, dt, PAST_SAMPLES)
        return self.futures[i].sample(float(road[0]), road.size, dt, past)

    def _ascend_futures(self, state: np.ndarray, futures: np.ndarray, x0: np.ndarray,
                        zi: np.ndarray | None) -> tuple[np.ndarray, Any]:
        """The plan (h,) maximising the mean return over the futures: its first command common to all,
        then each future's own tail (``recourse``) or one tail for all; the tails' mean is returned, with
        the objective it maximised."""
        s, h = futures.shape[0], x0.size
        tails = s if self.recourse else 1

        def mean_return(v):  # v: the first command, then the tails of h − 1 commands
            total, grad = 0.0, np.zeros_like(v)
            for k in range(s):
                j = 1 + (k % tails) * (h - 1)
                r, g = self.model.value_and_gradient(state, futures[k], np.concatenate((v[:1], v[j: j + h - 1])), zi)
                total += r
                grad[0] += g[0]
                grad[j: j + h - 1] += g[1:]
            return total / s, grad / s

        v0 = np.concatenate((x0[:1], np.tile(x0[1:], tails)))
        x = self.model.ascend_objective(mean_return, v0, self._options).x
        return np.concatenate((x[:1], x[1:].reshape(tails, h - 1).mean(axis=0))), mean_return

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
        if self.road == "scenarios":
            x, objective = self._ascend_futures(state, self._futures(i, road), x0, zi)
        else:
            x = self.model.ascend(state, road, x0, zi, self._options).x
            objective = lambda v: self.model.value_and_gradient(state, road, v, zi)  # noqa: E731
        if self.label_costs:
            self.slopes[i], self.curvatures[i] = self._first_command_cost(objective, x)
        self.plans[i, :h] = x
        self.plans[i, h:] = x[-1]
        self.age[i] = 0

    def _first_command_cost(self, objective, x: np.ndarray) -> tuple[float, float]:
        """(slope, curvature) of ``objective``'s value in the plan x's first command, the rest held: the
        mean and the difference quotient of its exact gradient there at ± ``LABEL_COST_STEP``, kept inside
        the damper's range."""
        lo = max(x[0] - LABEL_COST_STEP, self.model.v_min)
        hi = min(x[0] + LABEL_COST_STEP, self.model.v_max)
        ends = []
        for a in (lo, hi):
            v = x.copy()
            v[0] = a
            ends.append(objective(v)[1][0])
        return 0.5 * (ends[0] + ends[1]), (ends[1] - ends[0]) / (hi - lo)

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
