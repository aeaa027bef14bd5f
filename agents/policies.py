"""The benchmark's policies by name: baselines, trained run folders (with their VecNormalize
statistics) and seed sets, each behind the baselines' ``predict``."""

from __future__ import annotations

import json
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mr_suspension_env.config import default_config, merge_config
from mr_suspension_env.params import MRDamperParams
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

from .baselines import baseline_names, env_config_for, make_controller
from .report import ORACLE
from .sensor_history import run_running_rms
from .suite import EvaluationError

# A run's model files, best first: SB3 zips, or a residual search's numpy models (``agents.residual``).
MODEL_FILES = ("best_model.zip", "final_model.zip", "best_model.npz", "final_model.npz")


def has_model(run: Path) -> bool:
    return any((run / n).exists() for n in MODEL_FILES)


class TrainedPolicy:
    """A trained model from a run folder (best_model.zip, else final_model.zip; a residual search's
    .npz) with its VecNormalize observation statistics, behind the same ``predict`` as the baselines.
    A run trained with ``frame_stack: k`` acts on its last k normalised observations, stacked as SB3's ``VecFrameStack``
    stacks them (zeros before the first); :meth:`begin_episodes` (``rollout.run_episodes`` calls it)
    clears the stack for new episodes, as does a change of batch size. A run trained with ``running_rms``
    gets its readings' running RMS (``sensor_history.RunningRMS``) beside them, its windows cleared the same
    way. A recurrent model (``recurrentppo``) carries its LSTM state from one ``predict`` to the next the
    same way: cleared by :meth:`begin_episodes` or a change of batch size."""

    damper = "mr"

    def __init__(self, run_dir: Path, observation_dim: int) -> None:
        from .training import ALGOS, BEST_NORMALIZE, CHECKPOINT_NORMALIZE, RECURRENT_ALGOS, _algo_class

        self.run_dir = run_dir
        info_path = run_dir / "run_info.json"
        try:
            info = json.loads(info_path.read_text())
            algo = info["algo"]
        except (OSError, ValueError, KeyError) as exc:
            raise EvaluationError(f"{run_dir}: not a run folder (run_info.json unreadable: {exc})") from None
        model_path = next((run_dir / n for n in MODEL_FILES if (run_dir / n).exists()), None)
        if model_path is None:
            raise EvaluationError(f"{run_dir}: no trained model ({', '.join(MODEL_FILES)})")
        if algo not in ALGOS:
            raise EvaluationError(f"{info_path}: unknown algo {algo!r} (one of {', '.join(ALGOS)})")
        try:
            self.model = _algo_class(algo).load(model_path, device="cpu")
        except Exception as exc:  # a corrupt zip raises many kinds of errors
            raise EvaluationError(f"{model_path}: cannot load the model ({type(exc).__name__}: {exc})") from None
        hp = info["hyperparameters"]
        self.frame_stack = int(hp.get("frame_stack", 1))
        self._stack: np.ndarray | None = None
        self.recurrent = algo in RECURRENT_ALGOS
        self._memory: tuple[Any, int] | None = None  # a recurrent model's LSTM state and its batch size
        try:
            self.history = run_running_rms(hp, hp.get("env_config"), info.get("env_id", "MRQuarterCar-v0"))
        except (ValueError, KeyError) as exc:
            raise EvaluationError(f"{info_path}: bad running_rms ({exc})") from None
        width = observation_dim if self.history is None else self.history.width(observation_dim)
        shape = self.model.observation_space.shape
        if shape != (width * self.frame_stack,):
            stacked = f" × {self.frame_stack} stacked" if self.frame_stack > 1 else ""
            rms = "" if self.history is None else f" with their running RMS over {self.history.taus} s"
            raise EvaluationError(f"{model_path}: trained for observations of shape {shape}, but the evaluation env "
                                  f"gives ({observation_dim},){rms}{stacked}")
        self.normalizer = None
        # the statistics the loaded model was validated with: best_model.zip's own where saved (runs since
        # 2026-12-14), else the final ones (an older run's best model then scores slightly off its record)
        names = ([BEST_NORMALIZE] if model_path.name == "best_model.zip" else []) + ["vecnormalize.pkl",
                                                                                     CHECKPOINT_NORMALIZE]
        norm = next((run_dir / n for n in names if (run_dir / n).exists()), run_dir / "vecnormalize.pkl")
        if info["hyperparameters"].get("normalize") and norm.exists():
            try:
                with norm.open("rb") as fh:
                    self.normalizer = pickle.load(fh)
            except Exception as exc:
                raise EvaluationError(f"{norm}: cannot load the normalisation statistics ({exc})") from None
        self.name = f"{algo}:{run_dir.name}"
        self.observation_config: dict[str, Any] = {}

    def begin_episodes(self, venv=None) -> None:
        """New episodes start: the observation history (``frame_stack``, ``running_rms``, a recurrent model's
        state) is cleared."""
        self._stack = None
        self._memory = None
        if self.history is not None:
            self.history.reset()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if self.history is not None:
            observation = self.history(observation)
        obs = self.normalizer.normalize_obs(observation) if self.normalizer is not None else observation
        if self.frame_stack > 1:
            self._stack = push_frame(self._stack, obs, self.frame_stack)
            obs = self._stack
        if self.recurrent:
            batch = np.shape(obs)[0] if np.ndim(obs) > 1 else 1
            fresh = self._memory is None or self._memory[1] != batch
            starts = np.full(batch, fresh)
            action, lstm = self.model.predict(obs, state=None if fresh else self._memory[0], episode_start=starts,
                                              deterministic=True)
            self._memory = (lstm, batch)
            return action, None
        return self.model.predict(obs, deterministic=True)


def push_frame(stack: np.ndarray | None, obs: Any, k: int) -> np.ndarray:
    """The stack of the last ``k`` (normalised) observations after ``obs``, laid out as SB3's
    ``VecFrameStack`` lays them (oldest first, zeros before the first): ``stack`` moved on by one, or a
    fresh one when it is None or of another batch size."""
    obs = np.asarray(obs, dtype=np.float32)
    width = obs.shape[-1]
    if stack is None or stack.shape != (*obs.shape[:-1], width * k):
        stack = np.zeros((*obs.shape[:-1], width * k), dtype=np.float32)
    stack = np.roll(stack, -width, axis=-1)  # the oldest observation out, as VecFrameStack
    stack[..., -width:] = obs
    return stack


@dataclass(frozen=True)
class SeedSet:
    """The runs of one config over several training seeds (``train.py --seeds``): one policy in the
    report, its interval taken across the training seeds."""

    members: tuple[tuple[int, TrainedPolicy], ...]


def _run_observation(folder: Path) -> dict[str, Any]:
    """The observation settings a run (or a seed set's first member) was trained with: its task's
    (``MRQuarterCarPreview-v0``: the road preview) under its ``env_config.observation`` (empty for the
    default observation or an unreadable run, which :class:`TrainedPolicy` then reports)."""
    from mr_suspension_env.tasks import TASKS

    from .multi_seed import member_dir, read_manifest

    try:
        manifest = read_manifest(folder)
        run = member_dir(folder, int(manifest["seeds"][0])) if manifest else folder
        info = json.loads((run / "run_info.json").read_text())
        obs = info["hyperparameters"].get("env_config", {}).get("observation", {})
        task = TASKS.get(info.get("env_id"), ("v0", {}))[1].get("observation", {})
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return {}
    return {**task, **obs} if isinstance(obs, dict) else dict(task)


def load_trained(folder: str | Path) -> TrainedPolicy:
    """A run folder (e.g. ``models/<name>``) as a controller: its model with its normalisation, and as
    ``observation_config`` the observation it was trained on (what the env must give it). A half- or
    full-car run acts on its task's observation (``vehicle_bench.policy_for`` runs it there)."""
    folder = Path(folder)
    vehicle = _vehicle_task(folder)
    if vehicle is not None:
        from .vehicle_bench import policy_for

        return policy_for(vehicle, str(folder))
    obs = _run_observation(folder)
    try:
        dim = MRQuarterCarVectorEnv(1, config={"observation": obs}).single_observation_space.shape[0]
    except ValueError as exc:
        raise EvaluationError(f"{folder}: its env_config.observation does not fit the env: {exc}") from None
    policy = TrainedPolicy(folder, dim)
    policy.observation_config = obs
    return policy


def _vehicle_task(folder: Path) -> str | None:
    """The multi-corner task a run folder was trained on, else None."""
    from .training import VEHICLE_TASKS

    try:
        env_id = json.loads((folder / "run_info.json").read_text()).get("env_id")
    except (OSError, ValueError, AttributeError):
        return None
    return env_id if env_id in VEHICLE_TASKS else None


def _seed_set(folder: Path, obs_dim: int) -> tuple[str, SeedSet] | None:
    """(label, set) when ``folder`` holds a seed set, else None."""
    from .multi_seed import member_dir, read_manifest

    try:
        manifest = read_manifest(folder)
    except ValueError as exc:
        raise EvaluationError(str(exc)) from None
    if manifest is None:
        return None
    members = []
    for seed in manifest["seeds"]:
        run = member_dir(folder, int(seed))
        if not has_model(run):
            raise EvaluationError(f"seed set {folder}: seed {seed} has no trained model in {run}")
        members.append((int(seed), TrainedPolicy(run, obs_dim)))
    return f"{manifest['algo']}:{folder.name}", SeedSet(tuple(members))


def newest_runs(root: Path = Path("runs")) -> list[Path]:
    """The newest run folder of each algorithm under ``root`` that holds a model."""
    best: dict[str, tuple[float, Path]] = {}
    for info in root.glob("*/run_info.json"):
        run = info.parent
        if not has_model(run):
            continue
        try:
            algo = json.loads(info.read_text())["algo"]
        except (ValueError, KeyError):
            continue
        mtime = info.stat().st_mtime
        if algo not in best or mtime > best[algo][0]:
            best[algo] = (mtime, run)
    return [run for _, run in sorted(best.values())]


ORACLE_NAME = ORACLE  # the clairvoyant optimum (``oracle``): computed per episode by ``evaluation``
MPC_NAME = "mpc"  # the preview MPC (``mpc.PreviewMPC``)


def resolve_policies(names: Sequence[str] | None, env_config: Mapping[str, Any] | None = None,
                     model: str = "v0", mpc: Mapping[str, Any] | None = None) -> list[tuple[str, Any, dict[str, Any]]]:
    """(label, policy, env config) for each name: a baseline name, ``mpc``, ``oracle`` (its policy
    entry is None: ``evaluation`` solves it per episode), a run folder or a seed-set folder.
    ``env_config`` (e.g. another damper) is the base of every policy's env config; the baselines then
    command over that damper's range, with the tuned values of ``model`` (``configs/baselines.yml``);
    ``mpc``: the MPC's settings (``mpc.PreviewMPC``'s arguments: horizon, replan, maxiter, road, …)."""
    base = dict(env_config or {})
    v_max = float(merge_config(default_config(), base)["mr_damper"].get("v_max", MRDamperParams.v_max))
    if not names:
        names = [*baseline_names(), *(str(p) for p in newest_runs())]
    repeated = sorted({n for n in names if list(names).count(n) > 1})
    if repeated:  # two rows of one policy would be merged into one in every table
        raise EvaluationError(f"policy given twice: {', '.join(repeated)}")
    out = []
    for name in names:
        if name == ORACLE_NAME:
            out.append((ORACLE_NAME, None, {**base, "damper": "mr"}))
        elif name == MPC_NAME:
            from .mpc import PreviewMPC
            from .oracle import OracleError

            try:
                p = PreviewMPC(**dict(mpc or {}))
            except (OracleError, TypeError) as exc:
                raise EvaluationError(f"policy mpc: {exc}") from None
            out.append((p.name, p, {**base, "damper": "mr"}))
        elif name in baseline_names():
            c = make_controller(name, v_max=v_max, model=model)
            out.append((name, c, env_config_for(c, base)))
        elif Path(name).is_dir():
            # the benchmark's env with the observation the run was trained on (preview, full state, …)
            cfg = {**base, "observation": {**base.get("observation", {}), **_run_observation(Path(name))}}
            try:
                obs_dim = MRQuarterCarVectorEnv(1, config=cfg).single_observation_space.shape[0]
            except ValueError as exc:
                raise EvaluationError(f"{name}: its env_config.observation does not fit the env: {exc}") from None
            found = _seed_set(Path(name), obs_dim)
            if found is not None:
                out.append((found[0], found[1], cfg))
                continue
            p = TrainedPolicy(Path(name), obs_dim)
            out.append((p.name, p, cfg))
        elif name.endswith(".zip") or "/" in name:
            raise EvaluationError(f"policy {name!r}: no such run folder (give the folder that holds the model)")
        else:
            raise EvaluationError(f"unknown policy {name!r}; baselines: {', '.join(baseline_names())}, {MPC_NAME}, "
                                  f"{ORACLE_NAME}, or a run folder")
    return out
