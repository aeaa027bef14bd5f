"""The clairvoyant optimum of a benchmark scenario: the open-loop command sequence that maximises the
episode return, knowing the whole road.

It is an upper bound for every controller of the env on that road (up to the local optimum the
solver finds: the problem is not convex, so it is the best of several starts), not a controller: it
is not causal, it knows the road's future and the car's state exactly. ``evaluate.py --policies
oracle`` adds it to the benchmark, and every policy's "gap closed" = (R − R_passive)/(R_oracle −
R_passive) says how much of what the damper can do on that road the policy gets.

Method: direct shooting over the K commands with bounded L-BFGS-B (scipy), on the exact gradient of
the return through the kernel's own discrete steps (``kernel.tangent``: forward-mode Jacobians of each
control interval and an adjoint pass). The return is the env's: −Σ_k Σ_terms w·(channel/scale)², with
the Wk filter's adjoint (the time-reversed filter) where the body acceleration is weighted. Starts (default):
0 V, the command history of the best tuned classic law on that road and that of the preview MPC
(``mpc``), which already comes within a fraction of a percent; the best result is replayed through
the vector env, which must give the return it claims.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import optimize, signal

from mr_suspension_env import contract
from mr_suspension_env.batch import CarBatch, road_from_spec
from mr_suspension_env.config import default_config, episode_steps, merge_config
from mr_suspension_env.kernel.tangent import CHANNELS, N_CHANNELS, N_DIR, adjoint, rollout_jacobians
from mr_suspension_env.quarter_car import MODELS
from mr_suspension_env.simulate import SimulationDiverged
from mr_suspension_env.threads import one_blas_thread

# The column of ``tangent.rollout_jacobians``' channels each reward source reads.
_CHANNEL = {name: i for i, name in enumerate(CHANNELS)}
START_NAMES = ("zero", "max", "best-law", "mpc")
DEFAULT_STARTS = ("zero", "best-law", "mpc")
CACHE_VERSION = 1


class OracleError(ValueError):
    """A scenario or setting the oracle cannot take, named in the message."""


class ReturnModel:
    """The env's return over a horizon of K control steps as a function of the K commands, with its
    exact gradient, for one config (a merged env config of ``MRQuarterCar-v0`` or ``-v1``)."""

    def __init__(self, cfg: Mapping[str, Any]) -> None:
        if cfg["damper"] != "mr":
            raise OracleError("the passive car ignores the command: there is nothing to optimise (its return is "
                              "its own)")
        if cfg["terminate_on_bump_stop"]:
            raise OracleError("config 'terminate_on_bump_stop' ends episodes early; the oracle needs whole episodes "
                              "(set it to false)")
        batch = CarBatch(cfg, 1)
        if batch.car.refine_transits:
            raise OracleError("config 'refine_transits': the oracle's gradients (kernel.tangent) do not follow the "
                              "refined split yet (set it to false)")
        self.cfg = cfg
        self.params, self.h, self.m, self.dt = batch.params, batch.h, batch.m, batch.dt
        self.v_min, self.v_max = float(batch.car.v_min), float(batch.car.v_max)
        self.weights, self.scales = batch.weights, batch.scales
        self.cols = np.array([_CHANNEL[t.source] for t in contract.REWARD_TERMS])
        self.sos = batch.sos if batch.wk else None
        self._k = -1

    def _buffers(self, k: int) -> None:
        if k != self._k:
            self._k = k
            self.states = np.empty((k + 1, 7))
            self.channels = np.empty((k, N_CHANNELS))
            self.jac_state = np.empty((k, 7, N_DIR))
            self.jac_channels = np.empty((k, N_CHANNELS, N_DIR))
            self.grad = np.empty(k)

    def road_samples(self, road: Any, steps: int, t0: float = 0.0) -> np.ndarray:
        """The road at the kernel's half-substep grid over ``steps`` control steps from t0."""
        return road.samples(t0, 0.5 * self.h, 2 * self.m * steps + 1)

    def term_channels(self, channels: np.ndarray, zi: np.ndarray | None) -> np.ndarray:
        """(K, n_terms) the channel each reward term squares (a_B Wk-filtered from the filter state zi when
        the config weights it), from the kernel channels (K, 3)."""
        x = channels[:, self.cols].copy()
        if self.sos is not None:
            a = self.cols == _CHANNEL["a_body"]
            x[:, a] = signal.sosfilt(self.sos, channels[:, 0], zi=zi)[0][:, None]
        return x

    def value_and_gradient(self, state: np.ndarray, road: np.ndarray, volts: np.ndarray,
                           zi: np.ndarray | None = None) -> tuple[float, np.ndarray]:
        """The return of ``volts`` (K,) from ``state`` (7,) on ``road`` (2·m·K + 1 samples) and its
        gradient (K,); zi: the Wk filter's state at the start (zeros when None). Commands outside the
        damper's range are clipped, as the env clips them (their gradient is then 0)."""
        raw = np.asarray(volts, dtype=float)
        if not np.isfinite(raw).all():
            i = int(np.argmin(np.isfinite(raw)))
            raise OracleError(f"commands must be finite volts; command {i} is {float(raw[i])!r}")
        volts = np.clip(raw, self.v_min, self.v_max)
        k = volts.size
        self._buffers(k)
        if self.sos is not None and zi is None:
            zi = np.zeros((self.sos.shape[0], 2))
        bad = rollout_jacobians(np.asarray(state, dtype=float), volts, road, self.h, self.m, self.params,
                                self.states, self.channels, self.jac_state, self.jac_channels)
        if bad >= 0:
            raise SimulationDiverged(f"the car's state became non-finite at control step {bad} under the commands "
                                     f"{volts[max(0, bad - 3): bad + 1].tolist()} (V, the last few)")
        x = self.term_channels(self.channels, zi)
        ret = -float(np.sum(self.weights * (x / self.scales) ** 2))
        dx = -2.0 * self.weights * x / self.scales**2  # d(return)/d(term's channel)
        g = np.zeros((k, N_CHANNELS))
        for t, c in enumerate(self.cols):
            if self.sos is not None and c == _CHANNEL["a_body"]:
                # the adjoint of a causal linear filter from a fixed state: the filter run backwards in time
                g[:, c] += signal.sosfilt(self.sos, dx[::-1, t])[::-1]
            else:
                g[:, c] += dx[:, t]
        adjoint(self.jac_state, self.jac_channels, g, self.grad)
        return ret, np.where(raw == volts, self.grad, 0.0)

    def ascend(self, state: np.ndarray, road: np.ndarray, x0: np.ndarray, zi: np.ndarray | None,
               options: Mapping[str, Any]) -> optimize.OptimizeResult:
        """One bounded L-BFGS-B run (scipy ``options``) on the return from the commands x0."""
        return self.ascend_objective(lambda v: self.value_and_gradient(state, road, v, zi), x0, options)

    def ascend_objective(self, objective: Callable[[np.ndarray], tuple[float, np.ndarray]], x0: np.ndarray,
                         options: Mapping[str, Any]) -> optimize.OptimizeResult:
        """One bounded L-BFGS-B run (scipy ``options``) maximising ``objective(v)`` = (return, gradient)
        over commands v in the damper's range from x0, scaled by x0's value so that the solver's
        tolerances see a number of order 1 (``ascend``'s one road, or the MPC's mean over road futures)."""
        r0, _ = objective(x0)
        scale = max(abs(r0), 1e-12)

        def fun(v):
            r, g = objective(v)
            return -r / scale, -g / scale

        with one_blas_thread():  # L-BFGS-B's small updates: see mr_suspension_env.threads
            return optimize.minimize(fun, x0, jac=True, method="L-BFGS-B",
                                     bounds=[(self.v_min, self.v_max)] * x0.size, options=dict(options))

    def maximise(self, state: np.ndarray, road: np.ndarray, starts: Mapping[str, np.ndarray],
                 zi: np.ndarray | None = None, maxiter: int = 2000, tol: float = 1e-10) -> OptimumResult:
        """The best of bounded L-BFGS-B runs from each start sequence (name → (K,) commands)."""
        best = None
        reached = {}
        t0 = time.perf_counter()
        iterations = 0
        for name, x0 in starts.items():
            x0 = np.clip(np.asarray(x0, dtype=float), self.v_min, self.v_max)
            res = self.ascend(state, road, x0, zi, {"maxiter": maxiter, "maxfun": 2 * maxiter, "ftol": tol,
                                                    "gtol": 1e-9})
            iterations += int(res.nit)
            r, _ = self.value_and_gradient(state, road, res.x, zi)
            reached[name] = r
            if best is None or r > best[0]:
                best = (r, res.x.copy(), name)
        assert best is not None, "no start given"
        return OptimumResult(best[1], best[0], best[2], reached, iterations, time.perf_counter() - t0)


@dataclass
class OptimumResult:
    """The commands found, their return, the start they came from, the return reached from every start,
    the solver's iterations over all starts and the seconds taken."""

    volts: np.ndarray
    ret: float
    start: str
    reached: dict[str, float]
    iterations: int
    seconds: float
    replayed: float | None = field(default=None)


def scenario_config(env_config: Mapping[str, Any] | None, model: str, duration: float) -> dict[str, Any]:
    """The merged env config of a benchmark episode (``evaluation.run_policy``'s)."""
    if model not in MODELS:
        raise OracleError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    try:
        return merge_config(default_config(model), {**dict(env_config or {}), "damper": "mr",
                                                    "episode_duration": float(duration)})
    except ValueError as exc:
        raise OracleError(f"env config: {exc}") from None


def episode_start(cfg: Mapping[str, Any], road: Any) -> tuple[np.ndarray, np.ndarray | None]:
    """The car's state and Wk filter state at t = 0 of an episode on ``road``, as the env resets it
    (after its pre-roll, for v1)."""
    batch = CarBatch(cfg, 1)
    batch.reset_cars([0], [road], float(cfg["initial_voltage"]))
    return batch.states[0].copy(), (batch.wk_zi[:, 0, :].copy() if batch.wk else None)


def best_law_commands(cfg: Mapping[str, Any], road_spec: Mapping[str, Any], model: str,
                      v_max: float) -> tuple[str, np.ndarray]:
    """(name, command history) of the tuned classic law with the highest return on this road."""
    from .baselines import baseline_names, env_config_for, make_controller
    from .rollout import run_episodes

    best = None
    road = road_from_spec(road_spec, cfg["episode_duration"])
    for name in baseline_names():
        c = make_controller(name, v_max=v_max, model=model)
        if c.damper != "mr":
            continue
        run_cfg = merge_config(cfg, env_config_for(c, {}))
        ret, hist = run_episodes(c, run_cfg, 1, 0, roads=[road], record=("voltage",))
        if best is None or ret[0] > best[0]:
            best = (float(ret[0]), name, hist["voltage"][0])
    assert best is not None
    return best[1], best[2]


def mpc_commands(cfg: Mapping[str, Any], road: Any) -> np.ndarray:
    """The command history of the preview MPC (``mpc.PreviewMPC`` at its defaults) on this road: a start
    near the optimum, because its windows already see most of what matters (0.5 s ahead)."""
    from .mpc import PreviewMPC
    from .rollout import run_episodes

    return run_episodes(PreviewMPC(), cfg, 1, 0, roads=[road], record=("voltage",))[1]["voltage"][0]


def hashed_files() -> list[Path]:
    """What an optimum depends on besides its key: the physics (the kernel, the car, its damper and data,
    the roads, the env's reward and config), this module and the MPC and tuned laws it starts from (not
    the no-preview MPC's road futures, ``road_futures.py``, which it never uses)."""
    import mr_suspension_env

    from .baselines import BASELINES_FILE

    root = Path(mr_suspension_env.__file__).parent
    here = Path(__file__).parent
    files = [*root.glob("kernel/*.py"), *root.glob("dampers/*.py"), *root.glob("data/*.json")]
    files += [root / f"{m}.py" for m in ("batch", "roads", "config", "quarter_car", "params", "contract", "metrics")]
    files += [here / "oracle.py", here / "mpc.py", here / "baselines.py", Path(BASELINES_FILE)]
    return sorted(f for f in files if f.is_file())


def _code_hash() -> str:
    """Hash of :func:`hashed_files`: a cached optimum is stale when any of them changes; a change
    elsewhere (a CLI, the road futures) keeps it."""
    h = hashlib.sha256()
    for path in hashed_files():
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def default_cache_dir() -> Path:
    """``$MR_SUSPENSION_CACHE/oracle``, else ``~/.cache/mr-suspension-env/oracle``."""
    root = os.environ.get("MR_SUSPENSION_CACHE")
    return Path(root) / "oracle" if root else Path.home() / ".cache" / "mr-suspension-env" / "oracle"


def cache_key(cfg: Mapping[str, Any], road_spec: Mapping[str, Any], model: str, options: Mapping[str, Any]) -> str:
    payload = json.dumps({"version": CACHE_VERSION, "env_id": f"MRQuarterCar-{model}", "config": cfg, "road": road_spec,
                          "options": options, "code": _code_hash()}, sort_keys=True, default=repr)
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


def solve_scenario(road_spec: Mapping[str, Any], env_config: Mapping[str, Any] | None = None, model: str = "v0",
                   duration: float = 10.0, starts: Sequence[str] = DEFAULT_STARTS, maxiter: int = 2000,
                   cache_dir: str | Path | None = None, replay: bool = True) -> tuple[OptimumResult, bool]:
    """The oracle of one episode (road spec with its seed, env config, model), and whether it came from
    the cache. ``cache_dir``: where optima are kept by scenario, env id and config hash (None: no cache)."""
    unknown = [s for s in starts if s not in START_NAMES]
    if unknown or not starts:
        raise OracleError(f"unknown oracle start(s) {unknown}; choose from {', '.join(START_NAMES)}")
    if not isinstance(maxiter, int) or maxiter < 1:
        raise OracleError(f"maxiter must be a positive integer, got {maxiter!r}")
    cfg = scenario_config(env_config, model, duration)
    try:
        road = road_from_spec(road_spec, cfg["episode_duration"])
    except ValueError as exc:
        raise OracleError(f"road {dict(road_spec)!r}: {exc}") from None
    options = {"starts": list(starts), "maxiter": maxiter}
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"{cache_key(cfg, road_spec, model, options)}.json"
        hit = _read_cache(path)
        if hit is not None:
            return hit, True
    rm = ReturnModel(cfg)
    state, zi = episode_start(cfg, road)
    k = episode_steps(cfg)
    samples = rm.road_samples(road, k)
    x0 = {"zero": np.full(k, rm.v_min), "max": np.full(k, rm.v_max)}
    law = None
    if "best-law" in starts:
        law, x0["best-law"] = best_law_commands(cfg, road_spec, model, rm.v_max)
    if "mpc" in starts:
        x0["mpc"] = mpc_commands(cfg, road)
    result = rm.maximise(state, samples, {s: x0[s] for s in starts}, zi, maxiter)
    if law is not None and result.start == "best-law":
        result.start = f"best-law ({law})"
    if replay:
        result.replayed = float(replay_returns(cfg, [road], result.volts[None, :])[0])
        if not math.isclose(result.replayed, result.ret, rel_tol=1e-9, abs_tol=1e-9):
            raise RuntimeError(f"oracle replay mismatch on {dict(road_spec)!r}: claimed {result.ret!r}, the env gives "
                               f"{result.replayed!r}")
    if path is not None:
        _write_cache(path, result, {"env_id": f"MRQuarterCar-{model}", "road": dict(road_spec), "options": options})
    return result, False


def _read_cache(path: Path) -> OptimumResult | None:
    if not path.is_file():
        return None
    try:
        d = json.loads(path.read_text())
        return OptimumResult(np.array(d["volts"], dtype=float), float(d["return"]), str(d["start"]),
                             {k: float(v) for k, v in d["reached"].items()}, int(d["iterations"]),
                             float(d["seconds"]), d.get("replayed"))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        warnings.warn(f"oracle cache entry {path} is unreadable ({exc}); computing it again", stacklevel=3)
        return None


def _write_cache(path: Path, r: OptimumResult, about: Mapping[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(json.dumps({**about, "return": r.ret, "start": r.start, "reached": r.reached,
                               "iterations": r.iterations, "seconds": r.seconds, "replayed": r.replayed,
                               "volts": r.volts.tolist()}))
    os.replace(tmp, path)  # atomic: a concurrent reader sees the old entry or the whole new one


class OpenLoopPolicy:
    """Plays fixed command sequences, one row per car of the vector env (``rollout.run_episodes``
    calls :meth:`begin_episodes` after its reset)."""

    name = "open-loop"
    damper = "mr"
    observation_config: Mapping[str, Any] = {}

    def __init__(self, volts: np.ndarray) -> None:
        self.volts = np.asarray(volts, dtype=float)
        self.k = 0

    def begin_episodes(self, venv: Any) -> None:
        if venv.num_envs != self.volts.shape[0]:
            raise ValueError(f"open-loop policy holds {self.volts.shape[0]} sequences for {venv.num_envs} cars")
        self.k = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if self.k >= self.volts.shape[1]:
            raise ValueError(f"open-loop sequences hold {self.volts.shape[1]} steps; the episode ran longer")
        a = self.volts[:, self.k]
        self.k += 1
        return a, None


def replay_returns(cfg: Mapping[str, Any], roads: Sequence[Any], volts: np.ndarray) -> np.ndarray:
    """Each sequence's return through the vector env on its road."""
    from .rollout import run_episodes

    return run_episodes(OpenLoopPolicy(volts), cfg, len(roads), 0, roads=list(roads))[0]
