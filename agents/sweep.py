"""Hyperparameter sweeps with Optuna on a relational database (the rl-baselines3-zoo convention).

Any number of worker processes, on any number of machines, join one study by its storage URL; the
database hands out trials, so two workers never run the same trial. Workers send a heartbeat: a
worker killed mid-trial leaves its trial RUNNING only until another worker sees the heartbeat go
stale, marks it FAIL and queues its parameters again (``RetryHeartbeatStaleTrialCallback``, once).

Search spaces are YAML files in ``configs/`` (``search_<algo>.yml``); a trial trains the algorithm's
config with the search file's ``trial`` keys replaced (a shorter budget) and the sampled ``params``
set, reports every validation return to Optuna (so the pruner can stop it), and scores its best one.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import os
import socket
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from optuna.samplers import BaseSampler

from .base import load_yaml
from .config_files import config_file
from .training import ENV_ID, check_hyperparameters, load_hyperparameters, train

SAMPLERS = ("tpe", "random")
PRUNERS = ("median", "none")
BEST_CONFIG = "best_config.yml"
TRIALS_CSV = "trials.csv"
SEARCH_KEYS = {"trial", "tpe", "median_pruner", "params"}
SPEC_KEYS = {"low", "high", "log", "type", "schedule", "choices"}


class SweepError(ValueError):
    """Bad sweep input (search space, storage URL, study mismatch): named in the message."""


# --- search space --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Param:
    name: str  # dotted: policy_kwargs.net_arch sets hp["policy_kwargs"]["net_arch"]
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    schedule: str | None = None
    choices: tuple[Any, ...] | None = None

    def sample(self, trial) -> Any:
        if self.choices is not None:
            # Optuna's categorical choices must be scalars; lists (net_arch) travel as their JSON text
            labels = [c if c is None or isinstance(c, (bool, int, float, str)) else json.dumps(c)
                      for c in self.choices]
            label = trial.suggest_categorical(self.name, labels)
            return self.choices[labels.index(label)]
        if self.integer:
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.name, float(self.low), float(self.high), log=self.log)

    def value(self, sampled: Any) -> Any:
        """What goes into the hyperparameters: ``lin_<v>`` for a linear schedule."""
        return f"lin_{sampled!r}" if self.schedule == "lin" else sampled

    def decode(self, stored: Any) -> Any:
        """The choice (or number) behind a value Optuna stored."""
        if self.choices is not None:
            for c in self.choices:
                if c == stored or (not isinstance(c, (bool, int, float, str)) and json.dumps(c) == stored):
                    return c
        return stored


@dataclass(frozen=True)
class SearchSpace:
    path: str
    params: tuple[Param, ...]
    trial: dict[str, Any] = field(default_factory=dict)
    tpe: dict[str, Any] = field(default_factory=dict)
    median_pruner: dict[str, Any] = field(default_factory=dict)

    def describe(self) -> str:
        """A canonical text of the space: workers joining one study must agree on it."""
        return json.dumps({"params": [p.__dict__ for p in self.params], "trial": self.trial}, sort_keys=True,
                          default=list)


def default_search_path(algo: str) -> Path:
    return config_file(f"search_{algo}.yml")


def _param(name: str, spec: Any, where: str) -> Param:
    if not isinstance(spec, Mapping):
        raise SweepError(f"{where}: must be a mapping like {{low: 0.1, high: 1}} or {{choices: [...]}}, got {spec!r}")
    unknown = set(spec) - SPEC_KEYS
    if unknown:
        raise SweepError(f"{where}: unknown key(s) {sorted(unknown)}; known: {', '.join(sorted(SPEC_KEYS))}")
    if "choices" in spec:
        if set(spec) - {"choices"}:
            raise SweepError(f"{where}: 'choices' cannot be combined with {sorted(set(spec) - {'choices'})}")
        choices = spec["choices"]
        if not isinstance(choices, list) or not choices:
            raise SweepError(f"{where}.choices must be a non-empty list, got {choices!r}")
        return Param(name, choices=tuple(choices))
    if "low" not in spec or "high" not in spec:
        raise SweepError(f"{where}: needs 'low' and 'high' (or 'choices')")
    low, high = spec["low"], spec["high"]
    for key, v in (("low", low), ("high", high)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise SweepError(f"{where}.{key} must be a finite number, got {v!r}")
    if not low < high:
        raise SweepError(f"{where}: low ({low}) must be below high ({high})")
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise SweepError(f"{where}.log must be true or false, got {log!r}")
    if log and low <= 0:
        raise SweepError(f"{where}: a log range needs low > 0, got {low}")
    kind = spec.get("type", "float")
    if kind not in ("float", "int"):
        raise SweepError(f"{where}.type must be 'float' or 'int', got {kind!r}")
    schedule = spec.get("schedule")
    if schedule not in (None, "lin"):
        raise SweepError(f"{where}.schedule must be 'lin' (linear decay), got {schedule!r}")
    return Param(name, float(low), float(high), log, kind == "int", schedule)


def load_search_space(algo: str, path: str | Path | None = None) -> SearchSpace:
    """The search space for ``algo``, validated: each key named where it goes wrong."""
    path = Path(path) if path else default_search_path(algo)
    data = load_yaml(path, SweepError)
    if not isinstance(data, Mapping) or set(data) != {ENV_ID}:
        raise SweepError(f"{path} must be a mapping with the single key {ENV_ID!r}")
    body = data[ENV_ID] or {}
    unknown = set(body) - SEARCH_KEYS
    if unknown:
        raise SweepError(f"{path}: unknown key(s) {sorted(unknown)}; known: {', '.join(sorted(SEARCH_KEYS))}")
    params_spec = body.get("params")
    if not isinstance(params_spec, Mapping) or not params_spec:
        raise SweepError(f"{path}: 'params' must map hyperparameter names to ranges")
    params = tuple(_param(str(k), v, f"{path}: params.{k}") for k, v in params_spec.items())
    blocks = {}
    for key, allowed in (("trial", None), ("tpe", {"n_startup_trials"}),
                         ("median_pruner", {"n_startup_trials", "n_warmup_steps", "interval_steps"})):
        block = body.get(key) or {}
        if not isinstance(block, Mapping):
            raise SweepError(f"{path}: {key} must be a mapping, got {block!r}")
        if allowed is not None:
            bad = set(block) - allowed
            if bad:
                raise SweepError(f"{path}: {key} has unknown key(s) {sorted(bad)}; known: {', '.join(sorted(allowed))}")
            for k, v in block.items():
                if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                    raise SweepError(f"{path}: {key}.{k} must be a non-negative integer, got {v!r}")
        blocks[key] = dict(block)
    return SearchSpace(str(path), params, blocks["trial"], blocks["tpe"], blocks["median_pruner"])


def apply_params(hp: Mapping[str, Any], params: tuple[Param, ...], values: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``hp`` with each parameter's value set (dotted names into nested mappings)."""
    out = copy.deepcopy(dict(hp))
    for p in params:
        *parents, leaf = p.name.split(".")
        node = out
        for key in parents:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise SweepError(f"params.{p.name}: {key!r} is not a mapping in the base config")
        node[leaf] = p.value(values[p.name])
    return out


def trial_hyperparameters(algo: str, base: Mapping[str, Any], space: SearchSpace,
                          values: Mapping[str, Any]) -> dict[str, Any]:
    """What one trial trains with: base config, the search file's ``trial`` keys, the sampled values."""
    hp = apply_params({**base, **space.trial}, space.params, values)
    check_hyperparameters(algo, hp, f"{space.path} (a trial's hyperparameters)")
    return hp


# --- Optuna plumbing -----------------------------------------------------------------------------------
def _redact(url: str) -> str:
    try:
        from sqlalchemy.engine import make_url

        return make_url(url).render_as_string(hide_password=True)
    except Exception:
        return url


def open_storage(url: str, heartbeat: int = 60):
    """An Optuna ``RDBStorage`` on ``url`` (any SQLAlchemy URL), connected now so a bad URL fails here."""
    import warnings

    import optuna
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback

    if heartbeat < 1:
        raise SweepError(f"--heartbeat must be at least 1 second, got {heartbeat}")
    if url.startswith("sqlite"):
        engine_kwargs = {"connect_args": {"timeout": 60}}  # wait for another worker's write lock
    elif url.startswith("postgresql"):
        engine_kwargs = {"connect_args": {"connect_timeout": 10}}  # fail fast on an unreachable host
    else:
        engine_kwargs = {}
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # the heartbeat is what makes a killed worker's trial recoverable; Optuna still labels it experimental
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    for attempt in range(6):
        try:
            return RDBStorage(url, engine_kwargs=engine_kwargs, heartbeat_interval=heartbeat,
                              grace_period=2 * heartbeat,
                              heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=1))
        except Exception as exc:  # SQLAlchemy raises ArgumentError, OperationalError, NoSuchModuleError, ...
            # Workers starting together on a new database race to create Optuna's tables; the loser
            # sees a duplicate table or version row and finds the schema complete a moment later.
            text = str(exc)
            raced = any(s in text for s in ("already exists", "UNIQUE constraint", "duplicate key"))
            if not raced or attempt == 5:
                raise _storage_error(url, exc) from None
            time.sleep(0.2 * (attempt + 1))
    raise AssertionError("unreachable")


def _storage_error(url: str, exc: Exception) -> SweepError:
    reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    hint = ""
    if isinstance(exc, ImportError):
        hint = " (for PostgreSQL: pip install -e '.[postgres]')"
    return SweepError(f"--storage {_redact(url)}: cannot open the study database: {type(exc).__name__}: "
                      f"{reason}{hint}")


def make_sampler(kind: str, seed: int, space: SearchSpace):
    import optuna

    if kind == "random":
        return TrialSeededSampler(lambda s: optuna.samplers.RandomSampler(seed=s), seed)
    if kind == "tpe":
        startup = space.tpe.get("n_startup_trials", 5)
        return TrialSeededSampler(lambda s: optuna.samplers.TPESampler(n_startup_trials=startup, seed=s,
                                                                      multivariate=True), seed)
    raise SweepError(f"--sampler must be one of {', '.join(SAMPLERS)}, got {kind!r}")


def make_pruner(kind: str, space: SearchSpace):
    import optuna

    if kind == "median":
        return optuna.pruners.MedianPruner(**space.median_pruner)
    if kind == "none":
        return optuna.pruners.NopPruner()
    raise SweepError(f"--pruner must be one of {', '.join(PRUNERS)}, got {kind!r}")


def _trial_seed(seed: int, number: int) -> int:
    return int(np.random.SeedSequence([seed, number]).generate_state(1)[0])


class TrialSeededSampler(BaseSampler):
    """Wraps a sampler so each trial draws from a generator seeded by (seed, trial number).

    Two workers started with the same ``--seed`` would otherwise draw the same parameters; trial
    numbers are unique in a study, so here every trial draws its own. A fresh inner sampler per trial
    loses nothing: TPE reads the history from the storage each time. A single worker's sweep is
    reproducible for a given seed.
    """

    def __init__(self, factory, seed: int) -> None:
        self._factory = factory
        self._seed = int(seed)
        self._inner = factory(seed)

    def before_trial(self, study, trial) -> None:
        self._inner = self._factory(_trial_seed(self._seed, trial.number))
        self._inner.before_trial(study, trial)

    def infer_relative_search_space(self, study, trial):
        return self._inner.infer_relative_search_space(study, trial)

    def sample_relative(self, study, trial, search_space):
        return self._inner.sample_relative(study, trial, search_space)

    def sample_independent(self, study, trial, param_name, param_distribution):
        return self._inner.sample_independent(study, trial, param_name, param_distribution)

    def after_trial(self, study, trial, state, values) -> None:
        self._inner.after_trial(study, trial, state, values)

    def reseed_rng(self) -> None:
        self._inner.reseed_rng()


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # one per worker: two may write at once
    tmp.write_text(text)
    os.replace(tmp, path)


def write_results(study, algo: str, base: Mapping[str, Any], space: SearchSpace, out: Path) -> Path | None:
    """Into ``out``: ``trials.csv`` (every trial) and ``best_config.yml`` (the base config with the best trial's
    parameters, full budget, ready for ``train.py --config``). Returns the config path, None if no
    trial completed yet."""
    from optuna.storages import RetryHeartbeatStaleTrialCallback
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    names = [p.name for p in space.params]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["number", "state", "value", "last_step", "worker", "retry_of", *names])
    for t in trials:
        last = max(t.intermediate_values) if t.intermediate_values else ""
        retry_of = RetryHeartbeatStaleTrialCallback.retried_trial_number(t)
        w.writerow([t.number, t.state.name, "" if t.value is None else t.value, last, t.user_attrs.get("worker", ""),
                    "" if retry_of is None else retry_of, *(t.params.get(n, "") for n in names)])
    _atomic_write(out / TRIALS_CSV, buf.getvalue())
    if not any(t.state == TrialState.COMPLETE for t in trials):
        return None
    best = study.best_trial
    values = {p.name: p.decode(best.params[p.name]) for p in space.params}
    hp = apply_params(base, space.params, values)
    header = (f"# Best trial of Optuna study {study.study_name!r}: trial {best.number}, validation return "
              f"{best.value:.1f} on a {space.trial.get('n_timesteps', base['n_timesteps'])}-step budget.\n"
              f"# The base config's budget is kept. Train it: python train.py --algo {algo} --config "
              f"{out / BEST_CONFIG}\n")
    path = out / BEST_CONFIG
    _atomic_write(path, header + yaml.safe_dump({ENV_ID: hp}, sort_keys=False))
    return path


@dataclass(frozen=True)
class SweepSetup:
    """What a worker needs, checked before anything is created (phase 1 of :func:`sweep`)."""

    algo: str
    n_trials: int
    base: dict[str, Any]
    space: SearchSpace
    sampler: Any
    pruner: Any
    seed: int
    run: Path
    study_name: str
    storage: str | None  # None: a SQLite file in the run folder


def setup_sweep(algo: str, n_trials: int, *, storage: str | None, study_name: str | None, sampler: str, pruner: str,
                seed: int, run_dir: str | Path | None, config_path: str | Path | None,
                search_path: str | Path | None, n_envs: int | None, timesteps: int | None) -> SweepSetup:
    """Load and check the base config and the search space; build the sampler and the pruner."""
    if n_trials < 1:
        raise SweepError(f"--n-trials must be positive, got {n_trials}")
    base = load_hyperparameters(algo, config_path)
    space = load_search_space(algo, search_path)
    # --timesteps and --n-envs shape the trials only; the written config keeps the base config's values
    overrides = {k: int(v) for k, v in (("n_timesteps", timesteps), ("n_envs", n_envs)) if v is not None}
    if overrides:
        space = SearchSpace(space.path, space.params, {**space.trial, **overrides}, space.tpe, space.median_pruner)
    # every parameter at its first choice / low end must give a config train() accepts
    trial_hyperparameters(algo, base, space, {p.name: p.choices[0] if p.choices else p.low for p in space.params})
    return SweepSetup(algo, n_trials, base, space, make_sampler(sampler, seed, space), make_pruner(pruner, space), seed,
                      Path(run_dir) if run_dir else Path("runs") / f"sweep_{algo}", study_name or f"{algo}-sweep",
                      storage)


def open_study(setup: SweepSetup, heartbeat: int):
    """(study, storage, its URL): joined or created; a study started with another algorithm, base config or
    search space is refused. The caller disposes the storage's engine."""
    import optuna

    if setup.storage is None:
        setup.run.mkdir(parents=True, exist_ok=True)
        url = f"sqlite:///{(setup.run / 'study.db').resolve()}"
        storage = open_storage(url, heartbeat)
    else:
        url = setup.storage
        storage = open_storage(url, heartbeat)  # before anything is created
        setup.run.mkdir(parents=True, exist_ok=True)
    try:
        study = optuna.create_study(storage=storage, sampler=setup.sampler, pruner=setup.pruner,
                                    study_name=setup.study_name, direction="maximize", load_if_exists=True)
        # workers joining one study must train the same thing: same algorithm, base config and search space
        identity = {"algo": setup.algo, "base_config": json.dumps(setup.base, sort_keys=True, default=str),
                    "search_space": setup.space.describe()}
        for key, value in identity.items():
            stored = study.user_attrs.get(key)
            if stored is None:
                study.set_user_attr(key, value)
            elif stored != value:
                raise SweepError(f"study {setup.study_name!r} in {_redact(url)} was started with a different {key} "
                                 f"({stored[:200]}); use another --study-name")
    except BaseException:
        storage.engine.dispose()
        raise
    return study, storage, url


def make_objective(setup: SweepSetup, trials_dir: Path, worker: str):
    """Optuna's objective: one ``train`` run per trial in ``trials_dir/trial_NNNN``, every validation
    return reported (the pruner may stop it), the best one its score."""
    import optuna

    def objective(trial) -> float:
        values = {p.name: p.sample(trial) for p in setup.space.params}
        hp = trial_hyperparameters(setup.algo, setup.base, setup.space, values)
        folder = trials_dir / f"trial_{trial.number:04d}"
        trial.set_user_attr("worker", worker)
        trial.set_user_attr("run_dir", str(folder.resolve()))
        pruned = []

        def after_eval(step: int, mean_return: float) -> bool:
            trial.report(mean_return, step)
            if trial.should_prune():
                pruned.append(step)
                return False
            return True

        s = train(setup.algo, seed=setup.seed, run_dir=folder, progress_bar=False, hyperparameters=hp,
                  after_eval=after_eval)
        if s["interrupted"]:
            raise KeyboardInterrupt
        if pruned:
            raise optuna.TrialPruned(f"pruned at step {pruned[0]}")
        if s["best_validation_return"] is None:
            raise RuntimeError(f"trial {trial.number} produced no validation return")
        return s["best_validation_return"]

    return objective


def run_trials(study, setup: SweepSetup, objective, url: str, worker: str, log) -> None:
    """Run trials until the study holds ``n_trials`` finished ones (counting trials under way)."""
    from optuna.study import MaxTrialsCallback
    from optuna.trial import TrialState

    before = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))
    log(f"study {setup.study_name!r} on {_redact(url)}: {before} finished trial(s), target {setup.n_trials}; "
        f"worker {worker}")
    if before < setup.n_trials:  # a trial that diverges or raises fails alone; the sweep goes on
        counted = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.RUNNING)
        study.optimize(objective, n_trials=setup.n_trials - before,
                       callbacks=[MaxTrialsCallback(setup.n_trials, states=counted)],
                       catch=(ValueError, RuntimeError, FloatingPointError))


def summarise(study, setup: SweepSetup, trials_dir: Path, url: str, worker: str) -> dict[str, Any]:
    """Write ``trials.csv`` and ``best_config.yml`` from the whole study; the worker's summary."""
    import optuna

    optuna.storages.fail_stale_trials(study)  # a killed worker's trial, if its heartbeat went stale meanwhile
    config = write_results(study, setup.algo, setup.base, setup.space, trials_dir)
    states: dict[str, int] = {}
    for t in study.get_trials(deepcopy=False):
        states[t.state.name] = states.get(t.state.name, 0) + 1
    summary: dict[str, Any] = {"study": setup.study_name, "storage": _redact(url), "worker": worker, "states": states,
                               "best_config": str(config) if config else None, "run_dir": str(trials_dir)}
    if config is not None:
        summary.update(best_trial=study.best_trial.number, best_value=study.best_value)
    return summary


def sweep(
    algo: str,
    n_trials: int,
    *,
    storage: str | None = None,
    study_name: str | None = None,
    sampler: str = "tpe",
    pruner: str = "median",
    seed: int = 0,
    run_dir: str | Path | None = None,
    config_path: str | Path | None = None,
    search_path: str | Path | None = None,
    heartbeat: int = 60,
    n_envs: int | None = None,
    timesteps: int | None = None,
    log=print,
) -> dict[str, Any]:
    """Join (or create) the study and run trials until it holds ``n_trials`` finished (complete or
    pruned) ones; returns a summary. Every trial trains with the same ``seed``, so trials differ by
    their hyperparameters only. Phases: :func:`setup_sweep`, :func:`open_study`, :func:`run_trials`
    (on :func:`make_objective`), :func:`summarise`."""
    setup = setup_sweep(algo, n_trials, storage=storage, study_name=study_name, sampler=sampler, pruner=pruner,
                        seed=seed, run_dir=run_dir, config_path=config_path, search_path=search_path, n_envs=n_envs,
                        timesteps=timesteps)
    study, the_storage, url = open_study(setup, heartbeat)
    try:  # the database engine's connections are closed on every path (a finished sweep, an error, Ctrl-C)
        trials_dir = setup.run / setup.study_name
        trials_dir.mkdir(exist_ok=True)
        worker = f"{socket.gethostname()}:{os.getpid()}"
        run_trials(study, setup, make_objective(setup, trials_dir, worker), url, worker, log)
        return summarise(study, setup, trials_dir, url, worker)
    finally:
        the_storage.engine.dispose()
