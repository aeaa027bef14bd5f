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
the next, and with 8 of them the hedge beats 32 random ones.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from mr_suspension_env.roads import BANK_POINTS, BANK_SPACING, CompositeRoad, ISO8608BankRoad, ISO8608Road
from mr_suspension_env.threads import one_blas_thread

from .oracle import OracleError, ReturnModel

# the road ahead as it is; the present height held (no preview); sampled futures (no preview)
ROAD_MODELS = ("preview", "hold", "scenarios")
# how the futures are drawn: random windows of other roads, or the principal shapes of their increments
FUTURES = ("sampled", "principal")
COVARIANCE_WINDOWS = 512  # windows of other roads that estimate the increments' covariance ("principal")


class RoadFutures:
    """Futures of an ISO 8608 road as a controller without preview may imagine them: roads of its class,
    speed and waviness with other seeds (drawn from ``rng``; for a road of the training sampler's bank,
    other stretches of the bank; of a road with a bump on it, its ISO part), read in random windows, each window's
    increments added to the present height, and taken away again for a mirrored future (antithetic
    pairs: a Gaussian road's increments are symmetric, and the pairs' mean is the held road, so few
    futures already centre on the least-squares forecast). A stationary road's increments do not
    depend on where they start, so these have the road's own statistics without its realisation.

    ``kind="principal"``: instead of random windows, the same futures every step, in mirrored pairs
    ±√(K·λ_k)·φ_k about the present height, for the K = ⌈count/2⌉ leading eigenpairs (λ_k, φ_k) of the
    covariance of the increments over the horizon (estimated once from ``COVARIANCE_WINDOWS`` windows of
    those roads): the pairs' mean and covariance are those of the road's increments in the K leading
    directions (a sigma-point set; on ISO 8608 roads 4 directions hold ~96 % of the variance over a
    25-step horizon), without the sampling noise a few random windows carry from one plan to the next."""

    def __init__(self, road: Any, count: int, rng: np.random.Generator, kind: str = "sampled") -> None:
        if kind not in FUTURES:
            raise OracleError(f"mpc futures must be one of {', '.join(FUTURES)}, got {kind!r}")
        iso = road
        if isinstance(road, CompositeRoad):  # a training road: ISO 8608 with a bump no forecast foresees
            parts = [p for p in road.parts if isinstance(p, (ISO8608Road, ISO8608BankRoad))]
            iso = parts[0] if len(parts) == 1 else road
        if not isinstance(iso, (ISO8608Road, ISO8608BankRoad)):
            raise OracleError(f"mpc road 'scenarios' samples futures from an ISO 8608 road's statistics, not from "
                              f"{road!r}; give it ISO 8608 roads only (evaluate.py: --scenarios iso-B-10 …)")
        self.road, self.rng, self.count, self.kind = road, rng, count, kind
        # the increments' second moment over the longest window asked for so far ((n, dt), M), and the
        # shapes of each window length from it: a shorter window's moment is its leading block (the same
        # windows, cut short), so the horizon's last steps cost no new windows
        self._moment: tuple[tuple[int, float], np.ndarray] | None = None
        self._shapes: dict[tuple[int, float], np.ndarray] = {}
        self.pairs = (count + 1) // 2
        self.roads: list[ISO8608Road] = []
        self.bank: ISO8608BankRoad | None = None
        if isinstance(iso, ISO8608BankRoad):  # another stretch of the shared bank per future (cheap)
            self.bank = iso
        else:
            seeds = [int(s) for s in rng.integers(0, 2**31, 2 * self.pairs) if int(s) != iso.seed][: self.pairs]
            self.roads = [dataclasses.replace(iso, seed=s) for s in seeds]

    def _window(self, k: int, n: int, dt: float) -> np.ndarray:
        if self.bank is not None:
            r = dataclasses.replace(self.bank, offset=self.rng.random() * BANK_POINTS * BANK_SPACING)
            return r.samples(0.0, dt, n)
        r = self.roads[k]
        return r.samples(self.rng.uniform(0.0, max(r.duration - (n - 1) * dt, 0.0)), dt, n)

    def _principal(self, n: int, dt: float) -> np.ndarray:
        """(K, n): √(K·λ_k)·φ_k for the K leading eigenpairs of the increments' second moment over n
        samples: the leading n × n block of the moment over the longest window (estimated once, from
        ``COVARIANCE_WINDOWS`` windows; again only for a longer window or another dt)."""
        if (n, dt) in self._shapes:
            return self._shapes[n, dt]
        if self._moment is None or self._moment[0][1] != dt or self._moment[0][0] < n:
            x = np.stack([self._window(j % self.pairs, n, dt) for j in range(COVARIANCE_WINDOWS)])
            x -= x[:, :1]
            self._moment = ((n, dt), x.T @ x / COVARIANCE_WINDOWS)  # mean zero: the futures come in mirrored pairs
            self._shapes = {}
        with one_blas_thread():
            lam, phi = np.linalg.eigh(self._moment[1][:n, :n])
        k = self.pairs
        # An increment's first sample is 0, so a short window (the horizon's last steps) has at most n − 1
        # directions; the pairs then cycle over them, each direction's amplitude shared so it keeps its
        # variance. With as many directions as pairs: one pair each, √(K·λ_k).
        dirs = max(1, min(k, n - 1))
        use = np.arange(k) % dirs
        share = k / np.bincount(use, minlength=dirs)[use]
        lead = np.clip(lam[::-1][:dirs], 0.0, None)[use]
        self._shapes[n, dt] = np.sqrt(share * lead)[:, None] * phi[:, ::-1][:, :dirs].T[use]
        return self._shapes[n, dt]

    def sample(self, present: float, n: int, dt: float) -> np.ndarray:
        """(count, n) heights at dt intervals, each future from ``present``; rows 2j and 2j + 1 mirror
        each other about it."""
        out = np.empty((2 * self.pairs, n))
        shapes = self._principal(n, dt) if self.kind == "principal" else None
        for k in range(self.pairs):
            if shapes is None:
                x = self._window(k, n, dt)
                x -= x[0]
            else:
                x = shapes[k]
            out[2 * k] = present + x
            out[2 * k + 1] = present - x
        return out[: self.count]


class PreviewMPC:
    """Receding-horizon preview control over ``horizon`` steps, re-planned every ``replan`` steps with at
    most ``maxiter`` L-BFGS-B iterations per plan, over the road ahead (``road="preview"``), the present
    road height held (``"hold"``: no preview) or ``scenarios`` sampled road futures (``"scenarios"``:
    no preview, re-planned every step, ``recourse`` as in the module's docstring, the futures drawn from
    ``seed`` as random windows, or ``futures="principal"``: the road increments' leading shapes,
    :class:`RoadFutures`). Call :meth:`begin_episodes` with the vector env (``rollout.run_episodes`` does) before
    :meth:`predict`."""

    damper = "mr"
    observation_config: Mapping[str, Any] = {}

    def __init__(self, horizon: int = 50, replan: int = 1, maxiter: int = 20, road: str = "preview",
                 scenarios: int = 8, recourse: bool = False, seed: int = 0, futures: str = "sampled") -> None:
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
        self.horizon, self.replan, self.maxiter, self.road = int(horizon), int(replan), int(maxiter), road
        self.scenarios, self.recourse, self.seed, self.kind = int(scenarios), bool(recourse), int(seed), futures
        suffix = {"preview": "", "hold": "-hold",
                  "scenarios": f"-scenarios{self.scenarios}" + ("-tree" if self.recourse else "")
                  + ("-principal" if futures == "principal" else "")}[road]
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

    def _futures(self, i: int, road: np.ndarray) -> np.ndarray:
        """Sampled futures of car i's road over the horizon ``road`` (from its present height road[0])."""
        own = self.venv.batch.roads[i]
        if i not in self.futures or self.futures[i].road is not own:
            self.futures[i] = RoadFutures(own, self.scenarios, self.rng, self.kind)
        return self.futures[i].sample(float(road[0]), road.size, 0.5 * self.venv.batch.h)

    def _ascend_futures(self, state: np.ndarray, futures: np.ndarray, x0: np.ndarray,
                        zi: np.ndarray | None) -> np.ndarray:
        """The plan (h,) maximising the mean return over the futures: its first command common to all,
        then each future's own tail (``recourse``) or one tail for all; the tails' mean is returned."""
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
        return np.concatenate((x[:1], x[1:].reshape(tails, h - 1).mean(axis=0)))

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
            x = self._ascend_futures(state, self._futures(i, road), x0, zi)
        else:
            x = self.model.ascend(state, road, x0, zi, self._options).x
        self.plans[i, :h] = x
        self.plans[i, h:] = x[-1]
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
