"""PPO and SAC on MRQuarterCar-v0 with Stable-Baselines3: configs, run folders, checkpoints, resume.

Hyperparameter files follow rl-baselines3-zoo: a YAML mapping keyed by env id (with an optional
``default`` block underneath it), holding ``n_timesteps``, ``policy``, ``policy_kwargs``, the
algorithm's keyword arguments (schedules as ``lin_<value>``), and this project's keys ``n_envs``,
``normalize``, ``env_config`` (the env settings), ``eval_freq``, ``eval_episodes``, ``checkpoint_freq``,
``frame_stack`` (the policy sees its last k observations, SB3's ``VecFrameStack`` over the normalised ones;
``policies.TrainedPolicy`` stacks them the same way when it acts), ``running_rms`` (each reading's running
RMS over the last τ seconds as extra inputs, ``sensor_history``; the quarter-car tasks, not the residual search).
"""

from __future__ import annotations

import copy
import inspect
import json
import math
import os
import platform
import shutil
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from mr_suspension_env.checks import is_number
from mr_suspension_env.tasks import TASKS

from .base import load_yaml
from .config_files import config_file

ENV_ID = "MRQuarterCar-v0"  # the default task
VEHICLE_TASKS = ("MRHalfCar-v0", "MRFullCar-v0")  # the multi-corner cars (mr_suspension_env.vehicles)
ENV_IDS = (*TASKS, *VEHICLE_TASKS)  # the tasks a config file may have a section for
# tqc, crossq: sb3-contrib's off-policy algorithms (TQC: distributional critics with the top quantiles
# dropped; CrossQ: batch-normalised critics without target networks). dagger: imitation of the preview
# MPC (``imitation``), a PPO policy.
# residual: a network added to a tuned classic law's command, searched by CMA-ES (``residual``).
# recurrentppo: sb3-contrib's PPO with an LSTM in the actor and the critic (policy MlpLstmPolicy): the
# policy carries its own memory of the observations, the recurrent lever of the learned-controller study.
ALGOS = ("ppo", "sac", "tqc", "crossq", "dagger", "residual", "recurrentppo")
RECURRENT_ALGOS = ("recurrentppo",)
PROJECT_KEYS = {"n_timesteps", "policy", "n_envs", "normalize", "env_config", "eval_freq", "eval_episodes",
                "checkpoint_freq", "action_low", "frame_stack", "running_rms"}
# Validation roads: training-sampler roads drawn with this seed. The evaluation suite uses independent
# per-seed ISO 8608 profiles (a different generator), and tuning uses seed 7: the sets are disjoint.
VALIDATION_SEED = 424242
CHECKPOINT = "checkpoint.zip"
CHECKPOINT_BUFFER = "checkpoint_replay_buffer.pkl"
CHECKPOINT_NORMALIZE = "checkpoint_vecnormalize.pkl"
# The statistics best_model.zip was validated with (vecnormalize.pkl holds the final model's): the
# statistics move on after the best validation, and the best model is only reproduced with its own.
BEST_NORMALIZE = "best_vecnormalize.pkl"


class ConfigError(ValueError):
    """A bad hyperparameter file: the message names the file and the key."""


def _algo_class(algo: str):
    from sb3_contrib import TQC, CrossQ, RecurrentPPO
    from stable_baselines3 import PPO, SAC

    if algo not in ALGOS:
        raise ConfigError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    from .residual import ResidualModel

    # DAgger fits a PPO policy: PPO's loaders load it; a residual search saves a numpy model of its own
    return {"ppo": PPO, "sac": SAC, "tqc": TQC, "crossq": CrossQ, "dagger": PPO, "residual": ResidualModel,
            "recurrentppo": RecurrentPPO}[algo]


def policy_name(algo: str) -> str:
    """The SB3 policy an algorithm's configs must name (and the default when they name none)."""
    return "MlpLstmPolicy" if algo in RECURRENT_ALGOS else "MlpPolicy"


def default_config_path(algo: str) -> Path:
    return config_file(f"{algo}.yml")


def check_env_id(env_id: str) -> None:
    if env_id not in ENV_IDS:
        raise ConfigError(f"unknown env id {env_id!r}; choose one of {', '.join(ENV_IDS)}")


def model_of(env_id: str) -> str:
    """The quarter car ("v0" / "v1") of a quarter-car env id of :data:`ENV_IDS`."""
    check_env_id(env_id)
    if env_id in VEHICLE_TASKS:
        raise ConfigError(f"{env_id} is a multi-corner task, not a quarter car")
    return TASKS[env_id][0]


def load_hyperparameters(algo: str, path: str | Path | None = None, env_id: str = ENV_ID) -> dict[str, Any]:
    """The resolved hyperparameters for ``algo`` on ``env_id`` from a zoo-style YAML file, validated."""
    _algo_class(algo)
    check_env_id(env_id)
    path = Path(path) if path else default_config_path(algo)
    data = load_yaml(path, ConfigError)
    if not isinstance(data, dict) or env_id not in data:
        raise ConfigError(f"{path} must be a mapping keyed by the env id {env_id!r}")
    unknown_ids = set(data) - {*ENV_IDS, "default"}
    if unknown_ids:
        raise ConfigError(f"{path}: unknown top-level key(s) {sorted(unknown_ids)}; expected env ids "
                          f"({', '.join(ENV_IDS)}) and 'default'")
    hp = {**(data.get("default") or {}), **(data[env_id] or {})}
    check_hyperparameters(algo, hp, str(path), env_id)
    return hp


def check_hyperparameters(algo: str, hp: Mapping[str, Any], source: str, env_id: str = ENV_ID) -> None:
    """Raise :class:`ConfigError` naming ``source`` and the key for anything ``train`` would reject."""
    if algo == "dagger":
        from .imitation import DAGGER_KEYS, check_dagger

        check_dagger(hp, source)
        allowed = set(DAGGER_KEYS)
    elif algo == "residual":
        from .residual import RESIDUAL_KEYS, check_residual

        check_residual(hp, source, env_id)
        allowed = set(RESIDUAL_KEYS)
    else:
        allowed = set(inspect.signature(_algo_class(algo).__init__).parameters) - {
            "self", "env", "verbose", "seed", "device", "tensorboard_log", "_init_setup_model"}
    for key in hp:
        if key not in allowed | PROJECT_KEYS:
            raise ConfigError(
                f"{source}: unknown key {key!r} for {algo}; known: {', '.join(sorted(allowed | PROJECT_KEYS))}"
            )
    norm = hp.get("normalize", False)
    if isinstance(norm, dict):
        bad = set(norm) - {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "epsilon"}
        if bad:
            raise ConfigError(f"{source}: normalize has unknown key(s) {sorted(bad)}")
    elif not isinstance(norm, bool):
        raise ConfigError(f"{source}: normalize must be true, false or a mapping of VecNormalize options, got {norm!r}")
    if "policy" in hp and hp["policy"] != policy_name(algo):
        raise ConfigError(f"{source}: policy must be {policy_name(algo)!r} for {algo}, got {hp['policy']!r}")
    for key, value in hp.items():
        kind = VALUE_KINDS.get(key)
        if kind is not None and not _value_ok(kind, value):
            raise ConfigError(f"{source}: {key} must be {KIND_TEXT[kind]}, got {value!r}")
    if "n_timesteps" not in hp:
        raise ConfigError(f"{source}: n_timesteps is required")
    if "action_low" in hp and hp["action_low"] is not None and not hp["action_low"] < 0:
        raise ConfigError(f"{source}: action_low must be below the damper's 0 V, got {hp['action_low']!r}")
    if hp.get("running_rms") is not None:
        from .sensor_history import check_running_rms

        if env_id in VEHICLE_TASKS:  # (the residual search has refused the key above)
            raise ConfigError(f"{source}: running_rms is for the quarter-car tasks' SB3 and DAgger runs, not {env_id}")
        try:
            check_running_rms(hp["running_rms"], source)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    if "env_config" in hp:
        try:
            check_env_config(env_id, hp["env_config"])
        except ValueError as exc:
            raise ConfigError(f"{source}: env_config: {exc}") from None


def check_env_config(env_id: str, env_config: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` naming the field for an env_config that ``env_id``'s env would reject."""
    check_env_id(env_id)
    if env_id in VEHICLE_TASKS:
        vector_env_class(env_id)(1, config=dict(env_config))
        return
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    merge_config(task_config(env_id), env_config)


# The value each known key must have (SB3 checks few of them, some only deep inside learn()).
VALUE_KINDS = {
    "n_timesteps": "count", "n_envs": "count", "eval_freq": "count", "eval_episodes": "count",
    "checkpoint_freq": "count", "frame_stack": "count", "epochs": "count", "n_steps": "count", "batch_size": "count",
    "n_epochs": "count",
    "buffer_size": "count", "learning_starts": "count_or_zero", "gradient_steps": "gradient_steps",
    "target_update_interval": "count",
    "gamma": "unit", "gae_lambda": "unit", "tau": "unit", "learning_rate": "rate", "clip_range": "rate",
    "ent_coef": "ent_coef", "vf_coef": "non_negative", "max_grad_norm": "rate", "action_low": "number",
    "normalize_advantage": "bool", "use_sde": "bool",
}
KIND_TEXT = {
    "count": "a positive integer", "count_or_zero": "a non-negative integer",
    "gradient_steps": "a positive integer or -1", "unit": "a number in (0, 1]",
    "rate": "a positive number or a schedule 'lin_<positive number>'", "non_negative": "a non-negative number",
    "ent_coef": "a non-negative number, 'auto' or 'auto_<initial value>'", "number": "a finite number",
    "bool": "true or false",
}


def _value_ok(kind: str, value: Any) -> bool:
    if kind in ("count", "count_or_zero", "gradient_steps"):
        if not (is_number(value) and float(value).is_integer()):
            return False
        return value >= 1 or (kind == "count_or_zero" and value == 0) or (kind == "gradient_steps" and value == -1)
    if kind == "unit":
        return is_number(value) and 0 < value <= 1
    if kind == "rate":
        if isinstance(value, str) and value.startswith("lin_"):
            try:
                value = float(value[4:])
            except ValueError:
                return False
        return is_number(value) and value > 0
    if kind == "non_negative":
        return is_number(value) and value >= 0
    if kind == "ent_coef":
        if isinstance(value, str) and value.startswith("auto"):
            rest = value[4:]
            if not rest:
                return True
            try:
                return rest.startswith("_") and float(rest[1:]) > 0 and math.isfinite(float(rest[1:]))
            except ValueError:
                return False
        return is_number(value) and value >= 0
    if kind == "number":
        return value is None or is_number(value)
    return isinstance(value, bool)


def _schedule(value: Any) -> Any:
    """``lin_3e-4`` → a linear schedule from 3e-4 to 0 (the zoo convention)."""
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress_remaining: progress_remaining * start
    return value


def _package_versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    import mr_suspension_env

    return {"python": platform.python_version(), "numpy": np.__version__, "torch": torch.__version__,
            "gymnasium": gymnasium.__version__, "stable_baselines3": stable_baselines3.__version__,
            "mr_suspension_env": mr_suspension_env.__version__}


def _make_vec(n: int, env_config: Mapping[str, Any], fixed_seed: int | None = None, action_low: float | None = None,
              env_id: str = ENV_ID):
    from mr_suspension_env.sb3_vec_env import SB3VecEnv

    venv = vector_env_class(env_id)(n, config=dict(env_config))  # episodes as long as the config says
    return SB3VecEnv(venv, reset_seed=fixed_seed, action_low=action_low)


def vector_env_class(env_id: str):
    """The native vector env of a task of :data:`ENV_IDS` (its registered ``vector_entry_point``)."""
    import gymnasium
    from gymnasium.envs.registration import load_env_creator

    check_env_id(env_id)
    return load_env_creator(gymnasium.spec(env_id).vector_entry_point)


def _atomic_save(save, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    save(tmp)
    # SB3 appends its own suffix (.zip, .pkl) to a path that lacks it
    produced = tmp if tmp.exists() else next(tmp.parent.glob(tmp.name + ".*"))
    os.replace(produced, path)


def make_checkpoint_callback(run_dir: Path, every: int):
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

    class AtomicCheckpoint(BaseCallback):
        """Every ``every`` steps: model (and SAC's replay buffer, VecNormalize statistics), each
        written to a temporary file and renamed, so a kill never leaves a half-written checkpoint."""

        def __init__(self) -> None:
            super().__init__()
            self._last = 0

        def _on_step(self) -> bool:
            if self.num_timesteps - self._last >= every:
                self._last = self.num_timesteps
                save_checkpoint(self.model, run_dir)
            return True

    def save_checkpoint(model, folder: Path) -> None:
        if isinstance(model, OffPolicyAlgorithm):
            _atomic_save(model.save_replay_buffer, folder / CHECKPOINT_BUFFER)
        normalize = model.get_vec_normalize_env()
        if normalize is not None:
            _atomic_save(normalize.save, folder / CHECKPOINT_NORMALIZE)
        _atomic_save(model.save, folder / CHECKPOINT)  # last: its presence means the set is complete

    return AtomicCheckpoint(), save_checkpoint



def _load_normalize(path: Path, venv):
    from stable_baselines3.common.vec_env import VecNormalize

    try:
        return VecNormalize.load(str(path), venv)
    except Exception as exc:  # a truncated or foreign pickle raises many kinds of errors
        raise ConfigError(f"--resume: cannot load {path} ({type(exc).__name__}: {exc})") from None


def _load_checkpoint(cls, run: Path, venv):
    path = run / CHECKPOINT
    try:
        model = cls.load(str(path), env=venv, device="cpu")
    except Exception as exc:  # a corrupt zip raises many kinds of errors
        raise ConfigError(f"--resume: cannot load {path} ({type(exc).__name__}: {exc})") from None
    buffer = run / CHECKPOINT_BUFFER
    if buffer.exists() and hasattr(model, "load_replay_buffer"):
        try:
            model.load_replay_buffer(str(buffer))
        except Exception as exc:
            raise ConfigError(f"--resume: cannot load {buffer} ({type(exc).__name__}: {exc})") from None
    return model


def _restore_validation_history(eval_cb, run: Path, best: float | None) -> None:
    """Carry the validations made before an interruption into ``eval_cb``: its evaluations.npz keeps
    the whole history, and the best return so far (``best`` from the run record, or the history's)
    stays the bar a new best_model.zip must beat."""
    path = run / "evaluations" / "evaluations.npz"
    if path.exists():
        try:
            with np.load(path) as data:
                eval_cb.evaluations_timesteps = [int(t) for t in data["timesteps"]]
                eval_cb.evaluations_results = [list(r) for r in data["results"]]
                eval_cb.evaluations_length = [list(r) for r in data["ep_lengths"]]
        except Exception as exc:
            raise ConfigError(f"--resume: cannot read {path} ({type(exc).__name__}: {exc})") from None
        means = [float(np.mean(r)) for r in eval_cb.evaluations_results]
        best = max([*means, *([best] if best is not None else [])], default=None)
    if best is not None and (run / "best_model.zip").exists():
        eval_cb.best_mean_reward = float(best)

@dataclass
class RunSetup:
    """What the set-up phase decides: the folder, the resolved hyperparameters and the seed."""

    algo: str
    run: Path
    hp: dict[str, Any]
    seed: int
    resume: bool
    config_source: str | None  # the hyperparameter file, for run_info.json (None: given as a mapping)
    previous_best: float | None = None  # a resumed run's best validation return so far (its run_info.json)
    env_id: str = ENV_ID  # the task trained on

    @property
    def n_envs(self) -> int:
        return int(self.hp.get("n_envs", 1))

    @property
    def eval_episodes(self) -> int:
        return int(self.hp.get("eval_episodes", 16))

    @property
    def frame_stack(self) -> int:
        return int(self.hp.get("frame_stack", 1))

    @property
    def normalize(self) -> tuple[bool, dict[str, Any]]:
        """Whether to normalise, and VecNormalize's keywords (zoo style: true, false or a mapping)."""
        value = self.hp.get("normalize", False)
        return (True, dict(value)) if isinstance(value, Mapping) else (bool(value), {})


def setup_run(algo: str, *, config_path: str | Path | None = None, timesteps: int | None = None, seed: int = 0,
              n_envs: int | None = None, run_dir: str | Path | None = None, resume: str | Path | None = None,
              force: bool = False, hyperparameters: Mapping[str, Any] | None = None,
              env_id: str = ENV_ID) -> RunSetup:
    """Phase 1: resolve the hyperparameters and the run folder (a resumed run's come from its record);
    creates the folder of a new run, replacing a non-empty one only with ``force``."""
    _algo_class(algo)
    if resume is not None:
        run = Path(resume)
        if not ((run / "run_info.json").exists() and (run / CHECKPOINT).exists()):
            raise FileNotFoundError(f"--resume {run}: no checkpoint there (need run_info.json and {CHECKPOINT})")
        try:
            info = json.loads((run / "run_info.json").read_text())
            missing = [k for k in ("algo", "seed", "hyperparameters") if k not in info]
            if missing:
                raise KeyError(", ".join(missing))
        except (ValueError, KeyError, TypeError) as exc:
            raise ConfigError(f"--resume {run}: run_info.json is unreadable ({type(exc).__name__}: {exc})") from None
        if info["algo"] != algo:
            raise ConfigError(f"--resume {run} holds a {info['algo']} run, not {algo}")
        hp = copy.deepcopy(info["hyperparameters"])
        if timesteps is not None:  # resume towards a new total
            hp["n_timesteps"] = int(timesteps)
        return RunSetup(algo, run, hp, int(info["seed"]), True, info.get("config_file"),
                        info.get("best_validation_return"), info.get("env_id", ENV_ID))
    if hyperparameters is not None:
        check_hyperparameters(algo, hyperparameters, "hyperparameters", env_id)
        hp = copy.deepcopy(dict(hyperparameters))
    else:
        hp = load_hyperparameters(algo, config_path, env_id)
    if timesteps is not None:
        hp["n_timesteps"] = int(timesteps)
    if n_envs is not None:
        hp["n_envs"] = int(n_envs)
    run = Path(run_dir) if run_dir else Path("runs") / f"{algo}_seed{seed}"
    if run.exists() and any(run.iterdir()):
        if not force:
            raise FileExistsError(f"run folder {run} exists and is not empty; pass --force to replace it")
        shutil.rmtree(run)
    run.mkdir(parents=True, exist_ok=True)
    source = None if hyperparameters is not None else str(config_path or default_config_path(algo))
    return RunSetup(algo, run, hp, seed, False, source, env_id=env_id)


def open_envs(setup: RunSetup, opened: list[Any]):
    """Phase 2: the training and validation envs (monitored, normalised as configured); each is
    appended to ``opened`` as soon as it exists, so the caller can close it on every path."""
    from stable_baselines3.common.monitor import ResultsWriter
    from stable_baselines3.common.vec_env import VecFrameStack, VecMonitor, VecNormalize

    from .sensor_history import history_vec_env, run_running_rms

    hp, run = setup.hp, setup.run
    env_config, action_low = hp.get("env_config", {}), hp.get("action_low")
    train_env = VecMonitor(_make_vec(setup.n_envs, env_config, action_low=action_low, env_id=setup.env_id))
    opened.append(train_env)
    history = run_running_rms(hp, env_config, setup.env_id)
    # append to the monitor file on resume: the episodes before the interruption stay in it
    fresh_monitor = not setup.resume or not (run / "monitor.csv").exists()
    train_env.results_writer = ResultsWriter(str(run / "monitor.csv"), header={"t_start": train_env.t_start},
                                             override_existing=fresh_monitor)
    eval_env = VecMonitor(_make_vec(setup.eval_episodes, env_config, VALIDATION_SEED, action_low, setup.env_id))
    opened.append(eval_env)
    if history is not None:  # under the normalisation: it sees the features as the policy will
        train_env = history_vec_env(train_env, history)
        eval_env = history_vec_env(eval_env, run_running_rms(hp, env_config, setup.env_id))
    normalize, normalize_kwargs = setup.normalize
    if normalize:
        if setup.resume and (run / CHECKPOINT_NORMALIZE).exists():
            train_env = _load_normalize(run / CHECKPOINT_NORMALIZE, train_env)
        else:
            train_env = VecNormalize(train_env, gamma=hp.get("gamma", 0.99), **normalize_kwargs)
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False)  # wrapped as train_env
    if setup.frame_stack > 1:  # outermost: the stack holds normalised observations, as TrainedPolicy's does
        train_env, eval_env = VecFrameStack(train_env, setup.frame_stack), VecFrameStack(eval_env, setup.frame_stack)
    train_env.seed(setup.seed)
    return train_env, eval_env


def build_model(setup: RunSetup, train_env, verbose: int = 0):
    """Phase 3: the algorithm, from the checkpoint on resume; a new run also writes its record
    (config.yml, run_info.json with the resolved hyperparameters and package versions)."""
    cls = _algo_class(setup.algo)
    if setup.resume:
        return _load_checkpoint(cls, setup.run, train_env)
    hp, run = setup.hp, setup.run
    kwargs = {k: _schedule(v) for k, v in hp.items() if k not in PROJECT_KEYS}
    try:
        model = cls(hp.get("policy", policy_name(setup.algo)), train_env, seed=setup.seed, device="cpu",
                    verbose=verbose, tensorboard_log=str(run / "tensorboard"), **kwargs)
    except (AssertionError, TypeError, ValueError) as exc:  # SB3 checks some values only here
        raise ConfigError(f"{setup.algo} rejected the hyperparameters: {exc}") from None
    write_record(setup)
    return model


def write_record(setup: RunSetup) -> None:
    """A new run's record: config.yml and run_info.json (resolved hyperparameters, package versions)."""
    record = {"algo": setup.algo, "env_id": setup.env_id, "seed": setup.seed, "hyperparameters": setup.hp,
              "config_file": setup.config_source,
              "packages": _package_versions(),
              "validation": {"seed": VALIDATION_SEED, "episodes": setup.eval_episodes}}
    (setup.run / "config.yml").write_text(yaml.safe_dump({setup.env_id: setup.hp}, sort_keys=False))
    (setup.run / "run_info.json").write_text(json.dumps(record, indent=2))


def _logged(after_eval: Callable[[int, float], bool] | None,
            log: Callable[[str], None]) -> Callable[[int, float], bool]:
    """``after_eval`` that first logs the validation (an SB3 run's progress line, as DAgger's rounds)."""

    def hook(steps: int, value: float) -> bool:
        log(f"{steps} steps: validation return {value:.1f}")
        return True if after_eval is None else after_eval(steps, value)

    return hook


def make_eval_callback(setup: RunSetup, eval_env, after_eval: Callable[[int, float], bool] | None):
    """The validation callback (best_model.zip, evaluations.npz); on resume it carries the history and
    the best return so far. ``after_eval`` may stop training after a validation by returning False."""
    from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

    hook = None
    if after_eval is not None:

        class AfterEval(BaseCallback):
            def _on_step(self) -> bool:
                return bool(after_eval(self.num_timesteps, float(self.parent.last_mean_reward)))

        hook = AfterEval()

    class SaveBestNormalize(BaseCallback):
        def _on_step(self) -> bool:
            norm = self.model.get_vec_normalize_env()
            if norm is not None:
                _atomic_save(norm.save, setup.run / BEST_NORMALIZE)
            return True

    eval_freq = int(setup.hp.get("eval_freq", 10000))
    eval_cb = EvalCallback(eval_env, n_eval_episodes=setup.eval_episodes, eval_freq=max(1, eval_freq // setup.n_envs),
                           best_model_save_path=str(setup.run), log_path=str(setup.run / "evaluations"),
                           deterministic=True, callback_on_new_best=SaveBestNormalize(),
                           callback_after_eval=hook, verbose=0)
    if setup.resume:
        _restore_validation_history(eval_cb, setup.run, setup.previous_best)
    return eval_cb


class InterruptFlag:
    """Ctrl-C (SIGINT) as a flag a training loop reads at its next step, generation or round.

    While it is installed (:meth:`install` or ``with``, only from the main thread), the first SIGINT only
    sets :attr:`requested` and puts back the previous handler, so a second Ctrl-C interrupts at once. Why
    not the default KeyboardInterrupt: Python raises it at whatever Python code runs next, and when that is
    a finaliser run by the garbage collector (``ZipFile.__del__`` after a checkpoint, say) the exception is
    printed as "ignored" and lost, and training goes on; a flag cannot be lost.
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous = None

    def _handler(self, signum, frame) -> None:
        import signal

        self.requested = True
        signal.signal(signal.SIGINT, self._previous)

    def install(self) -> None:
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)

    def uninstall(self) -> None:
        import signal

        if self._previous is not None and signal.getsignal(signal.SIGINT) == self._handler:
            signal.signal(signal.SIGINT, self._previous)

    def __enter__(self) -> InterruptFlag:
        self.install()
        return self

    def __exit__(self, *exc: object) -> None:
        self.uninstall()


def make_interrupt_callback():
    """A callback that ends ``learn()`` at the next environment step after a Ctrl-C (an
    :class:`InterruptFlag` behind SB3's callback interface)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class StopOnInterrupt(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.flag = InterruptFlag()
            self.install, self.uninstall = self.flag.install, self.flag.uninstall

        @property
        def requested(self) -> bool:
            return self.flag.requested

        def _on_step(self) -> bool:
            return not self.flag.requested

    return StopOnInterrupt()


def learn(setup: RunSetup, model, eval_cb, progress_bar: bool = True) -> bool:
    """Phase 4: train to the budget with checkpoints and validation; returns whether Ctrl-C stopped it
    (the checkpoint is written either way)."""
    from stable_baselines3.common.callbacks import CallbackList

    checkpoint_cb, save_checkpoint = make_checkpoint_callback(setup.run, int(setup.hp.get("checkpoint_freq", 20000)))
    stop_cb = make_interrupt_callback()
    remaining = int(setup.hp["n_timesteps"]) - model.num_timesteps
    interrupted = False
    stop_cb.install()
    try:
        if remaining > 0:
            model.learn(remaining, callback=CallbackList([checkpoint_cb, eval_cb, stop_cb]), progress_bar=progress_bar,
                        reset_num_timesteps=not setup.resume, tb_log_name=setup.algo)
    except KeyboardInterrupt:  # a second Ctrl-C, or one outside the steps (in an update, say)
        interrupted = True
    finally:
        stop_cb.uninstall()
    save_checkpoint(model, setup.run)
    return interrupted or stop_cb.requested


def save_results(setup: RunSetup, model, eval_cb, train_env, eval_env, interrupted: bool,
                 elapsed: float) -> dict[str, Any]:
    """Phase 5: the final and best models, VecNormalize statistics and the run summary."""
    run = setup.run
    normalize, _ = setup.normalize
    stopped_early = model.num_timesteps < int(setup.hp["n_timesteps"]) and not interrupted
    if not interrupted and not np.isfinite(eval_cb.best_mean_reward):  # a budget below eval_freq: validate once
        from stable_baselines3.common.evaluation import evaluate_policy
        from stable_baselines3.common.vec_env import sync_envs_normalization

        if normalize:
            sync_envs_normalization(train_env, eval_env)
        eval_cb.best_mean_reward, _ = evaluate_policy(model, eval_env, n_eval_episodes=setup.eval_episodes)
        _atomic_save(model.save, run / "best_model.zip")
        if normalize:
            _atomic_save(model.get_vec_normalize_env().save, run / BEST_NORMALIZE)
    if not interrupted:
        _atomic_save(model.save, run / "final_model.zip")
        if normalize:
            _atomic_save(model.get_vec_normalize_env().save, run / "vecnormalize.pkl")
    summary = json.loads((run / "run_info.json").read_text())
    best = float(eval_cb.best_mean_reward) if eval_cb.best_mean_reward > -np.inf else None
    if setup.resume:  # wall time over all sessions of the run
        elapsed += float(summary.get("wall_seconds") or 0.0)
    summary.update({"num_timesteps": int(model.num_timesteps), "wall_seconds": elapsed, "interrupted": interrupted,
                    "stopped_early": stopped_early, "best_validation_return": best})
    (run / "run_info.json").write_text(json.dumps(summary, indent=2))
    return summary


def train(
    algo: str,
    *,
    config_path: str | Path | None = None,
    timesteps: int | None = None,
    seed: int = 0,
    n_envs: int | None = None,
    run_dir: str | Path | None = None,
    resume: str | Path | None = None,
    force: bool = False,
    progress_bar: bool = True,
    verbose: int = 0,
    hyperparameters: Mapping[str, Any] | None = None,
    after_eval: Callable[[int, float], bool] | None = None,
    env_id: str = ENV_ID,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Train (or resume) one agent; returns the run summary also written to ``run_info.json``.

    The phases: :func:`setup_run`, :func:`open_envs`, :func:`build_model`, :func:`learn`,
    :func:`save_results`. ``hyperparameters`` (already resolved, as ``load_hyperparameters`` returns
    them) replace the config file; ``after_eval(num_timesteps, mean_validation_return)`` runs after
    every validation and stops training by returning False (the sweep's pruning); the summary then
    says ``"stopped_early": true``. ``env_id``: the task (its section of the config file); a resumed
    run keeps its own. ``log``: where a line goes after each validation (a DAgger round, a residual
    generation, an SB3 evaluation); without it DAgger and residual runs print theirs with the progress
    bar or ``verbose``, SB3 runs show the bar.
    """
    import torch

    torch.set_num_threads(1)  # 2 cores: one for torch, one for the env's physics kernel
    setup = setup_run(algo, config_path=config_path, timesteps=timesteps, seed=seed, n_envs=n_envs, run_dir=run_dir,
                      resume=resume, force=force, hyperparameters=hyperparameters, env_id=env_id)
    if algo in ("dagger", "residual"):  # trained by their own loops, not SB3's learn()
        from .imitation import run_dagger
        from .residual import run_residual

        try:
            summary = (run_dagger if algo == "dagger" else run_residual)(
                setup, log=log or (print if progress_bar or verbose else None))
        except BaseException:
            if not setup.resume and not any((setup.run / n).exists() for n in ("best_model.zip", "best_model.npz")):
                shutil.rmtree(setup.run, ignore_errors=True)  # nothing trained yet: leave no folder behind
            raise
        summary["run_dir"] = str(setup.run)
        return summary
    # Every env, monitor file and TensorBoard writer opened here is closed in the ``finally`` below, on
    # every path (done, pruned, Ctrl-C, an exception): a leaked monitor.csv handle made a later test fail.
    opened: list[Any] = []
    model = None
    started = False  # whether learning began: a new run that fails before that leaves no folder behind
    try:
        train_env, eval_env = open_envs(setup, opened)
        model = build_model(setup, train_env, verbose)
        eval_cb = make_eval_callback(setup, eval_env, after_eval if log is None else _logged(after_eval, log))
        started = True
        start = time.perf_counter()
        interrupted = learn(setup, model, eval_cb, progress_bar)
        summary = save_results(setup, model, eval_cb, train_env, eval_env, interrupted, time.perf_counter() - start)
    except BaseException:
        if not setup.resume and not started:
            shutil.rmtree(setup.run, ignore_errors=True)
        raise
    finally:
        if model is not None and getattr(model, "_logger", None) is not None:
            model.logger.close()  # the TensorBoard event file
        for env in opened:
            env.close()
    summary["run_dir"] = str(setup.run)
    return summary
