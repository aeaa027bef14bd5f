"""Trained agents that ship with the package: ``models/<name>/``, each a run folder that ``evaluate.py
--policies models/<name>`` and ``make_controller("models/<name>")`` load.

``python -m agents.shipping RUN_OR_SEED_SET --name NAME`` copies a run's best model (a seed set's best
member by validation return) with the VecNormalize statistics it was validated with, its config and
its run_info.json, to which it adds ``shipped``: where it came from and the validation return the
shipped copy gives, measured by loading it as the benchmark does (it must equal the run's recorded
best validation return). The optimiser's state is dropped from the model file (it only matters for
training on, and is twice the policy's size). ``models/best_<env id>`` links to the best model of each
task, and ``models/README.md`` lists them all.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .multi_seed import member_dir, read_manifest
from .training import BEST_NORMALIZE, ENV_ID, VALIDATION_SEED, VEHICLE_TASKS, _algo_class

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
FILES = ("best_model.zip", BEST_NORMALIZE, "config.yml", "run_info.json")
RESIDUAL_FILES = ("best_model.npz", "config.yml", "run_info.json")  # agents.residual: no VecNormalize


class ShippingError(ValueError):
    """A run that cannot be shipped as it is (named in the message)."""


def best_member(folder: Path) -> Path:
    """The run itself, or the seed set's member with the highest best validation return."""
    manifest = read_manifest(folder)
    if manifest is None:
        return folder
    best, best_run = -np.inf, None
    for seed in manifest["seeds"]:
        run = member_dir(folder, int(seed))
        value = json.loads((run / "run_info.json").read_text()).get("best_validation_return")
        if value is not None and value > best:
            best, best_run = value, run
    if best_run is None:
        raise ShippingError(f"{folder}: no member has a validation return")
    return best_run


def validation_return(run: Path) -> float:
    """The mean return of the run's model on its validation roads, loaded as ``evaluate.py`` loads it."""
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    from .policies import TrainedPolicy, resolve_policies
    from .rollout import episode_returns
    from .training import vector_env_class

    info = json.loads((run / "run_info.json").read_text())
    env_id = info.get("env_id", ENV_ID)
    if env_id in VEHICLE_TASKS:  # loaded as the multi-corner benchmark (agents.vehicle_bench) loads a run
        cfg = dict(info["hyperparameters"].get("env_config", {}))
        probe = vector_env_class(env_id)(1, config=cfg)
        policy = TrainedPolicy(run, probe.single_observation_space.shape[0])
        probe.close()
        return float(episode_returns(policy, cfg, info["validation"]["episodes"], VALIDATION_SEED,
                                     env_id=env_id).mean())
    (_, policy, cfg), = resolve_policies([str(run)])
    full = merge_config(task_config(env_id), {**info["hyperparameters"].get("env_config", {}), **cfg})
    return float(episode_returns(policy, full, info["validation"]["episodes"], VALIDATION_SEED).mean())


def ship(source: Path, name: str, models: Path = MODELS_DIR, force: bool = False,
         suite: Mapping[str, float] | None = None) -> Path:
    """Copy the best model of ``source`` (a run or a seed set) to ``models/<name>``; ``suite``: the
    benchmark's figures for it (mean ISO return, gap closed) to record beside the validation return."""
    run = best_member(Path(source))
    info = json.loads((run / "run_info.json").read_text())
    residual = info.get("algo") == "residual"  # a numpy model that standardises its input itself
    files = RESIDUAL_FILES if residual else FILES
    missing = [f for f in files if not (run / f).exists()]
    if missing:
        raise ShippingError(f"{run}: cannot ship without {', '.join(missing)} (runs trained before "
                            f"best_vecnormalize.pkl was saved must be trained again)")
    if not residual and not info.get("hyperparameters", {}).get("normalize"):
        raise ShippingError(f"{run}: a run without observation normalisation is not shipped (none is trained so)")
    dest = models / name
    if dest.exists() and not force:
        raise ShippingError(f"{dest} exists; pass --force to replace it")
    models.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=models))
    try:
        if residual:
            shutil.copyfile(run / files[0], tmp / files[0])
        else:
            model = _algo_class(info["algo"]).load(run / "best_model.zip", device="cpu")
            for holder in (model.policy, getattr(model.policy, "actor", None), getattr(model.policy, "critic", None)):
                if holder is not None and hasattr(holder, "optimizer"):  # a fresh one: no moment estimates
                    holder.optimizer = type(holder.optimizer)(holder.parameters(), **holder.optimizer.defaults)
            model.save(tmp / "best_model.zip")
        for f in files[1:]:
            shutil.copyfile(run / f, tmp / f)
        measured = validation_return(tmp)
        recorded = float(info["best_validation_return"])
        if not np.isclose(measured, recorded, rtol=1e-6):
            raise ShippingError(f"{run}: the shipped copy gives validation return {measured:.6g}, the run recorded "
                                f"{recorded:.6g}")
        info["shipped"] = {"from": str(run), "validation_return": measured, **({"suite": dict(suite)} if suite else {})}
        (tmp / "run_info.json").write_text(json.dumps(info, indent=2))
        if dest.exists():
            shutil.rmtree(dest)
        os.replace(tmp, dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    link_best(models)
    write_index(models)
    return dest


def _shipped(models: Path) -> list[tuple[str, dict[str, Any]]]:
    out = []
    for info_path in sorted(models.glob("*/run_info.json")):
        if info_path.parent.is_symlink():
            continue
        out.append((info_path.parent.name, json.loads(info_path.read_text())))
    return out


def link_best(models: Path) -> None:
    """``models/best_<env id>`` → the shipped model of that task with the highest validation return."""
    best: dict[str, tuple[float, str]] = {}
    for name, info in _shipped(models):
        env_id, value = info.get("env_id", ENV_ID), info["shipped"]["validation_return"]
        if env_id not in best or value > best[env_id][0]:
            best[env_id] = (value, name)
    for env_id, (_, name) in best.items():
        link = models / f"best_{env_id}"
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to(name)  # relative: the repository can move


def write_index(models: Path) -> None:
    lines = ["# Trained agents", "",
             "Each folder is a run folder: `evaluate.py --policies models/<name>` benchmarks it and",
             "`make_controller(\"models/<name>\")` loads it as a controller. Validation return: the mean return on",
             "the 16 validation roads of `train.py` (seed 424242), as the shipped copy gives it (tested:",
             "`tests/agents/test_shipped_models.py`); suite: the mean over the benchmark's 9 ISO scenarios and the",
             "mean share of the passive-to-oracle gap closed there (`scripts/learned.sh`; for the half and full car",
             "the mean over their own suite's 9 ISO scenarios, `agents.vehicle_bench`, which has no oracle).",
             "`best_<env id>` links to the best model of each task. Made by `python -m agents.shipping RUN --name",
             "NAME`.", "",
             "| name | algorithm | env id | training seed | steps | validation return | suite return | gap closed |",
             "|---|---|---|---|---|---|---|---|"]
    for name, info in _shipped(models):
        suite = info["shipped"].get("suite", {})
        ret = f"{suite['return']:.0f}" if "return" in suite else "–"
        gap = f"{100 * suite['gap_closed']:.1f} %" if "gap_closed" in suite else "–"
        lines.append(f"| `{name}` | {info['algo']} | {info.get('env_id', ENV_ID)} | {info['seed']} | "
                     f"{info['num_timesteps']} | {info['shipped']['validation_return']:.1f} | {ret} | {gap} |")
    links = sorted(p.name for p in models.glob("best_*") if p.is_symlink())
    lines += ["", "Links: " + ", ".join(f"`{p}` → `{os.readlink(models / p)}`" for p in links) + "."]
    (models / "README.md").write_text("\n".join(lines) + "\n")


def main(argv: Sequence[str] | None = None) -> int:
    import argparse
    import sys

    p = argparse.ArgumentParser(prog="python -m agents.shipping", description=__doc__.splitlines()[0])
    p.add_argument("source", help="a run folder or a seed set (its best member is shipped)")
    p.add_argument("--name", required=True, help="the folder under models/")
    p.add_argument("--models", default=str(MODELS_DIR), help="the models folder (default: the repository's)")
    p.add_argument("--metrics", help="an evaluate.py metrics.json holding the source's rows (its label), for the "
                   "suite columns (a half- or full-car run is benchmarked on its task's suite without it)")
    p.add_argument("--label", help="the source's label in --metrics (default: the one row label naming it)")
    p.add_argument("--force", action="store_true", help="replace models/<name>")
    args = p.parse_args(argv)
    if not Path(args.source).is_dir():
        p.error(f"{args.source}: no such run folder")
    try:
        suite = None
        best = best_member(Path(args.source))
        info = json.loads((best / "run_info.json").read_text())
        if args.metrics:
            suite = _suite_figures(Path(args.metrics), args.label or Path(args.source).name, info["seed"])
        elif info.get("env_id") in VEHICLE_TASKS:
            suite = _vehicle_suite_figures(best, info["env_id"])
        dest = ship(Path(args.source), args.name, Path(args.models), args.force, suite)
    except (ShippingError, OSError) as exc:
        print(f"shipping: error: {exc}", file=sys.stderr)
        return 2
    info = json.loads((dest / "run_info.json").read_text())
    print(f"{info['shipped']['from']} → {dest} (validation return {info['shipped']['validation_return']:.1f})")
    return 0


def _vehicle_suite_figures(run: Path, env_id: str) -> dict[str, float]:
    """A multi-corner run's mean return over its task's ISO scenarios (``agents.vehicle_bench``; no oracle
    there, so no gap closed)."""
    from .suite import ISO_PREFIX
    from .vehicle_bench import evaluate

    result = evaluate(env_id, {}, (str(run),))
    scenarios = result["laws"][str(run)]["scenarios"]
    return {"return": float(np.mean([v for s, v in scenarios.items() if s.startswith(ISO_PREFIX)]))}


def _suite_figures(metrics: Path, label: str, seed: int) -> dict[str, float]:
    """Mean return and gap closed over the ISO scenarios of the rows whose policy label ends with ``label``
    (of training seed ``seed`` where the rows are a seed set's)."""
    from .suite import ISO_PREFIX

    try:
        rows = json.loads(metrics.read_text())["rows"]
    except (OSError, ValueError, KeyError) as exc:
        raise ShippingError(f"--metrics {metrics}: not an evaluate.py metrics.json ({exc})") from None
    mine = [r for r in rows if r["policy"].split(":")[-1] == label and r["scenario"].startswith(ISO_PREFIX)
            and r.get("train_seed") in (None, seed)]
    if not mine:
        raise ShippingError(f"--metrics {metrics}: no ISO rows of a policy labelled …{label}")
    out = {"return": float(np.mean([r["return"] for r in mine]))}
    if "gap_closed" in mine[0]:
        out["gap_closed"] = float(np.mean([r["gap_closed"] for r in mine]))
    return out


if __name__ == "__main__":
    raise SystemExit(main())
