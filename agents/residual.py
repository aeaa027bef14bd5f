"""A residual policy on top of a tuned classic law, searched by CMA-ES: ``train.py --algo residual``.

v = clip(v_law(o) + W₂·tanh(W₁·ô + b₁) + b₂, 0, v_max): the law's command (the tuned hybrid
skyhook–groundhook law by default, its parameters frozen into the model; or, on the quarter car, a
trained policy, ``law: models/dagger_MRQuarterCar-v0``, a run folder the model refers to by its path)
plus a one-hidden-layer tanh
network of the observation ô, standardised by its mean and spread under the law on 128 training roads
(``NORMALISATION_SEED``). On the multi-corner tasks (``MRHalfCar-v0``, ``MRFullCar-v0``) the law is a
vehicle law of ``vehicle_laws`` with its values from ``configs/vehicle_baselines.yml`` (per-corner hybrid by
default), and the network reads every corner's sensors and adds one output per damper (W₂: dampers ×
hidden), so it can couple what the per-corner law keeps apart — the front wheel's motion is the rear's
road a wheelbase later. The weights are searched by CMA-ES (``cma``, Hansen's implementation) on the
episode return itself — no value function, no discount, no gradient noise: each generation's candidates
drive the same training-sampler roads (common random numbers; new roads every generation, from
``imitation.round_seed``, far from the validation and tuning seeds), so their ranking is not the roads'.
The search starts at a zero residual (the law itself, with random hidden features). Every ``eval_freq``
env steps the search mean is validated on train.py's validation roads; the best one is kept.

A run folder holds ``best_model.npz`` / ``final_model.npz`` (:class:`ResidualModel`: the weights, the
standardisation, the law with its parameters), ``evaluations/evaluations.npz`` in SB3's layout,
``config.yml`` and ``run_info.json``, so ``evaluate.py``, ``make_controller`` and ``agents.shipping`` load
it like any run. Budget: ``n_timesteps`` env steps, in whole generations of population × roads episodes.
"""

from __future__ import annotations

import copy
import json
import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .training import VALIDATION_SEED, ConfigError, InterruptFlag, RunSetup, model_of, vector_env_class, write_record

RESIDUAL_KEYS = {"n_timesteps", "policy", "population", "roads", "sigma", "law", "policy_kwargs", "eval_freq",
                 "eval_episodes", "env_config", "normalize", "n_envs", "checkpoint_freq", "inputs"}
INPUTS = ("all", "own_corner")  # what each damper's correction reads (ResidualModel)
NORMALISATION_SEED = 555  # the roads the observation statistics come from (not a training, tuning or validation seed)


def check_residual(hp: Mapping[str, Any], source: str, env_id: str | None = None) -> None:
    """Raise :class:`ConfigError` naming ``source`` and the key for a bad residual section (for the task
    ``env_id``: a multi-corner task takes its own laws)."""
    from .baselines import baseline_names
    from .training import VEHICLE_TASKS
    from .vehicle_laws import vehicle_law_names

    for key in hp:
        if key not in RESIDUAL_KEYS:
            raise ConfigError(f"{source}: unknown key {key!r} for residual; known: {', '.join(sorted(RESIDUAL_KEYS))}")
    for key in ("population", "roads"):
        value = hp.get(key, 2)
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 2):
            raise ConfigError(f"{source}: {key} must be an integer ≥ 2, got {value!r}")
    sigma = hp.get("sigma", 0.1)
    if not (isinstance(sigma, (int, float)) and not isinstance(sigma, bool) and math.isfinite(sigma) and sigma > 0):
        raise ConfigError(f"{source}: sigma must be a positive number (CMA-ES's initial step), got {sigma!r}")
    law = hp.get("law", "hybrid")
    laws = vehicle_law_names() if env_id in VEHICLE_TASKS else baseline_names()
    if is_run_folder(law) and env_id not in VEHICLE_TASKS:
        check_policy_law(law, env_id, source)
    elif law not in laws or law == "passive":
        raise ConfigError(f"{source}: law must be one of the MR baselines ({', '.join(laws)}; not "
                          f"passive){'' if env_id in VEHICLE_TASKS else ' or a trained run folder'}, got {law!r}")
    arch = dict(hp.get("policy_kwargs", {})).get("net_arch", [8])
    if not (isinstance(arch, list) and len(arch) == 1 and isinstance(arch[0], int) and arch[0] >= 1):
        raise ConfigError(f"{source}: policy_kwargs.net_arch must be one hidden layer, e.g. [8], got {arch!r}")
    if hp.get("normalize", False) is not False:
        raise ConfigError(f"{source}: normalize must be false for residual (the model standardises its input itself)")
    inputs = hp.get("inputs", "all")
    if inputs not in INPUTS or (inputs == "own_corner" and env_id not in VEHICLE_TASKS):
        raise ConfigError(f"{source}: inputs must be one of {', '.join(INPUTS)} (own_corner: each damper's correction "
                          f"from its own corner's sensors, a multi-corner task only), got {inputs!r}")


def is_run_folder(law: Any) -> bool:
    """Whether a residual's ``law`` names a trained run folder rather than a baseline."""
    from .baselines import baseline_names

    return isinstance(law, str) and law not in baseline_names() and Path(law, "run_info.json").is_file()


def check_policy_law(folder: str, env_id: str | None, source: str) -> None:
    """Raise :class:`ConfigError` unless the run ``folder`` is a quarter-car policy for ``env_id``'s car
    that acts on the default observation (what the residual's env gives it)."""
    from .policies import load_trained
    from .training import ENV_ID

    try:
        policy = load_trained(folder)
        trained_on = json.loads(Path(folder, "run_info.json").read_text())["env_id"]
        car = model_of(trained_on)
    except Exception as exc:  # EvaluationError, a vehicle run, an unreadable record
        raise ConfigError(f"{source}: law {folder!r}: not a quarter-car policy ({exc})") from None
    if policy.observation_config:
        raise ConfigError(f"{source}: law {folder!r} acts on another observation ({policy.observation_config}); a "
                          f"residual's law acts on the default one")
    if car != model_of(env_id or ENV_ID):
        raise ConfigError(f"{source}: law {folder!r} was trained on {trained_on}, another car than "
                          f"{env_id or ENV_ID}'s")


class ResidualModel:
    """The residual policy: ``predict(obs (N, D))`` → volts (N, A), A dampers; :meth:`act` runs P weight
    vectors at once on observations (P, R, D). ``theta`` holds W₁ (hidden × D, row-major), b₁, W₂ (A ×
    hidden, row-major), b₂ (A) — for the quarter car (A = 1) the layout of the models shipped before the
    multi-corner tasks. ``vehicle``: the multi-corner task's env id and env config the law is built for
    (None: the quarter car). ``inputs="own_corner"`` (multi-corner tasks; the ablation of the coupling):
    each damper's correction is a network of its own, ``hidden`` units on its own corner's six sensors
    alone; ``theta`` then holds W₁ (A × hidden × 6), b₁ (A × hidden), w₂ (A × hidden), b₂ (A)."""

    def __init__(self, law: str, law_values: Mapping[str, float], mean: np.ndarray, std: np.ndarray, hidden: int,
                 v_max: float, theta: np.ndarray | None = None,
                 vehicle: Mapping[str, Any] | None = None, inputs: str = "all") -> None:
        from gymnasium import spaces

        self.law_name, self.law_values = law, {k: float(v) for k, v in law_values.items()}
        self.vehicle = None if vehicle is None else {"env_id": str(vehicle["env_id"]),
                                                     "env_config": dict(vehicle.get("env_config") or {})}
        if inputs not in INPUTS or (inputs == "own_corner" and self.vehicle is None):
            raise ValueError(f"inputs must be one of {', '.join(INPUTS)} (own_corner: a multi-corner task only), "
                             f"got {inputs!r}")
        self.inputs = inputs
        self.law, self.actions, self._cols = self._make_law(v_max)
        self.mean, self.std = np.asarray(mean, dtype=np.float64), np.asarray(std, dtype=np.float64)
        self.hidden, self.v_max, self.dim = int(hidden), float(v_max), len(self.mean)
        h, a = self.hidden, self.actions
        # W₁'s size: the entries the search starts random (the hidden features)
        self.w1_size = h * self.dim if inputs == "all" else a * h * self._cols.shape[1]
        self.size = self.w1_size + h + a * (h + 1) if inputs == "all" else self.w1_size + 2 * a * h + a
        self._set_theta(np.zeros(self.size) if theta is None else theta)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.dim,), np.float32)

    def _make_law(self, v_max: float) -> tuple[Any, int, np.ndarray | None]:
        """The law, the number of dampers it drives, and each damper's corner's sensor columns."""
        if self.vehicle is None and is_run_folder(self.law_name):
            from .policies import load_trained

            return load_trained(self.law_name), 1, None
        if self.vehicle is None:
            from .baselines import make_controller

            return make_controller(self.law_name, v_max=v_max, tuned=False, **self.law_values), 1, None
        from .training import vector_env_class
        from .vehicle_laws import corner_columns, make_vehicle_controller

        probe = vector_env_class(self.vehicle["env_id"])(1, config=self.vehicle["env_config"])
        try:
            return (make_vehicle_controller(self.law_name, probe, self.law_values),
                    int(probe.single_action_space.shape[0]),
                    corner_columns(probe.observation_names, probe.batch.vehicle.params.corner_names))
        finally:
            probe.close()

    def _own_corner_weights(self, thetas: np.ndarray) -> tuple[np.ndarray, ...]:
        p, (a, k), h = len(thetas), self._cols.shape, self.hidden
        i = self.w1_size
        return (thetas[:, :i].reshape(p, a, h, k), thetas[:, i:i + a * h].reshape(p, a, h),
                thetas[:, i + a * h:i + 2 * a * h].reshape(p, a, h), thetas[:, i + 2 * a * h:])

    def act(self, thetas: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """Volts (P, R, A) of the P weight vectors ``thetas`` on their observations (P, R, D)."""
        p, r, d = obs.shape
        h, a, i = self.hidden, self.actions, self.hidden * d
        base = np.reshape(self.law.predict(obs.reshape(p * r, d))[0], (p, r, a))
        x = np.clip((obs - self.mean) / self.std, -10.0, 10.0)  # as VecNormalize clips
        if self.inputs == "own_corner":
            w1, b1, w2, b2 = self._own_corner_weights(thetas)
            hid = np.tanh(np.einsum("pahk,prak->prah", w1, x[:, :, self._cols]) + b1[:, None])
            return np.clip(base + np.einsum("pah,prah->pra", w2, hid) + b2[:, None, :], 0.0, self.v_max)
        w1, b1 = thetas[:, :i].reshape(p, h, d), thetas[:, i:i + h]
        w2, b2 = thetas[:, i + h:i + h + a * h].reshape(p, a, h), thetas[:, i + h + a * h:]
        hid = np.tanh(np.einsum("phd,prd->prh", w1, x) + b1[:, None, :])
        return np.clip(base + np.einsum("pah,prh->pra", w2, hid) + b2[:, None, :], 0.0, self.v_max)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float64)
        return self.act(self.theta[None], obs[None])[0].astype(np.float32), None

    def input_sensitivity(self, obs: np.ndarray) -> np.ndarray:
        """Mean |∂(network output a)/∂(standardised input d)| over the observations ``obs`` (N, D): (A, D),
        how much each damper's correction leans on each sensor (the law and the final clip left out)."""
        h, a, i = self.hidden, self.actions, self.hidden * self.dim
        x = np.clip((np.asarray(obs, dtype=np.float64) - self.mean) / self.std, -10.0, 10.0)
        if self.inputs == "own_corner":  # zero on the other corners' sensors
            w1, b1, w2, _ = (v[0] for v in self._own_corner_weights(self.theta[None]))
            slope = 1.0 - np.tanh(np.einsum("ahk,nak->nah", w1, x[:, self._cols]) + b1) ** 2
            out = np.zeros((a, self.dim))
            for c in range(a):
                out[c, self._cols[c]] = np.abs(np.einsum("h,nh,hk->nk", w2[c], slope[:, c], w1[c])).mean(axis=0)
            return out
        w1, b1 = self.theta[:i].reshape(h, self.dim), self.theta[i:i + h]
        w2 = self.theta[i + h:i + h + a * h].reshape(a, h)
        slope = 1.0 - np.tanh(x @ w1.T + b1) ** 2  # tanh' per sample and hidden unit
        return np.abs(np.einsum("ah,nh,hd->nad", w2, slope, w1)).mean(axis=0)

    def _set_theta(self, theta: np.ndarray) -> None:
        self.theta = np.asarray(theta, dtype=np.float64)
        if self.theta.shape != (self.size,):
            raise ValueError(f"theta must hold {self.size} weights, got shape {self.theta.shape}")

    def with_theta(self, theta: np.ndarray) -> ResidualModel:
        """The same model with other weights (the law, a stateless controller, shared: no env is built)."""
        clone = copy.copy(self)
        clone._set_theta(theta)
        return clone

    def save(self, path: str | Path) -> None:
        meta = {"law": self.law_name, "law_values": self.law_values, "hidden": self.hidden, "v_max": self.v_max}
        if self.vehicle is not None:
            meta["vehicle"] = self.vehicle
        if self.inputs != "all":
            meta["inputs"] = self.inputs
        with open(path, "wb") as fh:  # a file object: np.savez would append .npz to a temporary name
            np.savez(fh, theta=self.theta, mean=self.mean, std=self.std, meta=np.array(json.dumps(meta)))

    @classmethod
    def load(cls, path: str | Path, device: str = "cpu") -> ResidualModel:
        """``device`` is accepted for the SB3 loaders' signature (the model is numpy)."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            return cls(meta["law"], meta["law_values"], data["mean"], data["std"], meta["hidden"], meta["v_max"],
                       data["theta"], meta.get("vehicle"), meta.get("inputs", "all"))


def tuned_law(name: str, env_id: str, venv: Any) -> Any:
    """The law ``name`` with its tuned values for ``env_id`` (``configs/baselines.yml``, or
    ``configs/vehicle_baselines.yml`` for a multi-corner task), on ``venv``'s damper range."""
    from .training import VEHICLE_TASKS

    if env_id in VEHICLE_TASKS:
        from .vehicle_bench import TUNED, tuned_params
        from .vehicle_laws import make_vehicle_controller

        tuned = tuned_params(env_id)
        if name in TUNED and name not in tuned:  # never the untuned defaults in silence
            raise ConfigError(f"law {name!r} has no values tuned on {env_id} in configs/vehicle_baselines.yml; "
                              f"tuned there: {', '.join(sorted(tuned))}")
        return make_vehicle_controller(name, venv, tuned.get(name))
    from .baselines import make_controller

    if is_run_folder(name):
        return make_controller(name)
    return make_controller(name, v_max=float(venv.single_action_space.high[0]), model=model_of(env_id))


def observation_statistics(law: Any, cfg: Mapping[str, Any], env_id: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean and spread of the observation under ``law`` on 128 training roads (``NORMALISATION_SEED``)."""
    venv = vector_env_class(env_id)(128, config=dict(cfg))
    try:
        obs, _ = venv.reset(seed=NORMALISATION_SEED)
        seen = []
        for _ in range(venv.max_episode_steps):
            seen.append(obs.copy())
            obs, *_ = venv.step(np.reshape(law.predict(obs)[0], venv.action_space.shape).astype(np.float32))
    finally:
        venv.close()
    x = np.concatenate(seen).astype(np.float64)
    return x.mean(0), np.sqrt(x.var(0) + 1e-8)


def run_residual(setup: RunSetup, log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Search a residual policy for a run set up by ``training.setup_run``; returns the run summary."""
    import cma

    from .imitation import round_seed
    from .rollout import episode_returns
    from .training import VEHICLE_TASKS, _atomic_save

    if setup.resume:
        raise ConfigError(f"--resume {setup.run}: residual searches are not resumable (run it again)")
    hp, run, env_id = setup.hp, setup.run, setup.env_id
    vehicle = env_id in VEHICLE_TASKS
    if vehicle:  # the vehicle env merges its config itself
        cfg = dict(hp.get("env_config", {}))
    else:
        from mr_suspension_env.config import merge_config
        from mr_suspension_env.tasks import task_config

        cfg = merge_config(task_config(env_id), hp.get("env_config", {}))
    population, roads = int(hp.get("population", 32)), int(hp.get("roads", 16))
    venv = vector_env_class(env_id)(population * roads, config=dict(cfg))  # every candidate's cars at once
    v_max = float(venv.single_action_space.high[0])  # the damper's range (Table 1's, or a fitted damper's)
    try:  # the search's env is closed on every path
        steps = venv.max_episode_steps
        per_generation = population * roads * steps
        generations = max(1, math.ceil(int(hp["n_timesteps"]) / per_generation))
        every = max(1, round(int(hp.get("eval_freq", 20 * per_generation)) / per_generation))
        law_name = hp.get("law", "hybrid")
        law = tuned_law(law_name, env_id, venv)
        hidden = int(dict(hp.get("policy_kwargs", {})).get("net_arch", [8])[0])
        named = (law_name, {}) if is_run_folder(law_name) else (law.name, law.values)  # a policy: by its folder
        model = ResidualModel(*named, *observation_statistics(law, cfg, env_id), hidden, v_max,
                              vehicle={"env_id": env_id, "env_config": cfg} if vehicle else None,
                              inputs=hp.get("inputs", "all"))
        write_record(setup)
        rng = np.random.default_rng(setup.seed)
        x0 = np.zeros(model.size)
        x0[: model.w1_size] = rng.normal(0.0, 0.5, model.w1_size)  # features on, output off: the law
        es = cma.CMAEvolutionStrategy(x0, float(hp.get("sigma", 0.1)),
                                      {"popsize": population, "seed": setup.seed + 1, "verbose": -9})

        def validate(theta: np.ndarray) -> np.ndarray:
            return episode_returns(model.with_theta(theta), cfg, setup.eval_episodes, VALIDATION_SEED, env_id=env_id)

        start = time.perf_counter()
        done = 0  # generations finished
        with InterruptFlag() as stop:  # Ctrl-C: stop after the generation under way
            results = [validate(x0)]
            marks, best, best_theta = [0], float(np.mean(results[0])), x0.copy()
            for g in range(1, generations + 1):
                if stop.requested:
                    break
                thetas = np.array(es.ask())
                base = round_seed(setup.seed, g)
                obs, _ = venv.reset(seed=[base + r for _ in range(population) for r in range(roads)])
                total = np.zeros(population * roads)
                for _ in range(steps):
                    act = model.act(thetas, obs.reshape(population, roads, -1))  # (population, roads, dampers)
                    obs, reward, *_ = venv.step(act.reshape(venv.action_space.shape).astype(np.float32))
                    total += reward
                es.tell(list(thetas), list(-total.reshape(population, roads).mean(1)))
                done = g
                # validated every `every` generations, at the last, and at the last one finished when interrupted
                if g % every == 0 or g == generations or stop.requested:
                    returns = validate(es.mean)
                    results.append(returns)
                    marks.append(g * per_generation)
                    value = float(np.mean(returns))
                    if value > best:
                        best, best_theta = value, es.mean.copy()
                    if log is not None:
                        log(f"residual generation {g}/{generations}: validation return {value:.1f} "
                            f"(sigma {es.sigma:.3f})")
    finally:
        venv.close()
    _atomic_save(model.with_theta(best_theta).save, run / "best_model.npz")
    _atomic_save(model.with_theta(es.mean.copy()).save, run / "final_model.npz")
    (run / "evaluations").mkdir(exist_ok=True)
    np.savez(run / "evaluations" / "evaluations.npz", timesteps=np.array(marks), results=np.array(results),
             ep_lengths=np.full((len(results), setup.eval_episodes), steps))
    summary = json.loads((run / "run_info.json").read_text())
    summary.update({"num_timesteps": done * per_generation, "generations": done,
                    "wall_seconds": time.perf_counter() - start, "interrupted": done < generations,
                    "stopped_early": False, "best_validation_return": best,
                    "law_validation_return": float(np.mean(results[0]))})
    (run / "run_info.json").write_text(json.dumps(summary, indent=2))
    return summary

