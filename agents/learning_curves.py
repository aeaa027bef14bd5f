"""Learning curves of seed sets: validation return against env steps, mean ± 95 % interval across the
training seeds, with the passive car, the best constant voltage and the tuned hybrid law on the same
validation roads as horizontal lines."""

from __future__ import annotations

import datetime as dt
import json
import shlex
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .multi_seed import member_dir, read_manifest
from .report import _ci95

REFERENCES = (("passive", "passive"), ("constant", "best constant (tuned)"), ("hybrid", "hybrid (tuned)"))


def members(folder: Path) -> list[Path]:
    """The run folders of a seed set (train.py --seeds), or a single run folder as a set of one."""
    manifest = read_manifest(folder)
    if manifest is not None:
        return [member_dir(folder, int(s)) for s in manifest["seeds"]]
    if (folder / "run_info.json").is_file():
        return [folder]
    raise ValueError(f"{folder}: neither a seed set (seeds.json) nor a run folder (run_info.json)")


def seed_set_curve(set_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """(env steps, returns (seeds, evaluations)): each member's mean validation return at each
    evaluation (evaluations/evaluations.npz, as SB3's EvalCallback and DAgger write it), over the
    evaluations every member has. A single run folder is a set of one."""
    curves = []
    for run in members(set_dir):
        path = run / "evaluations" / "evaluations.npz"
        if not path.exists():
            raise ValueError(f"{path}: missing ({run.name} has no validation history)")
        data = np.load(path)
        curves.append((np.asarray(data["timesteps"]), np.asarray(data["results"]).mean(axis=1)))
    n = min(len(t) for t, _ in curves)
    steps = curves[0][0][:n]
    return steps, np.array([r[:n] for _, r in curves])


def reference_returns(set_dir: Path) -> dict[str, float]:
    """The reference laws' mean return on a seed set's (or a run's) validation roads, with its env settings."""
    info = json.loads((members(set_dir)[0] / "run_info.json").read_text())
    return validation_returns_of_laws(info, [name for name, _ in REFERENCES])


def validation_returns_of_laws(info: Mapping, names: Sequence[str]) -> dict[str, float]:
    """Each named baseline's mean return on the validation roads of the run whose run_info.json is
    ``info``: its car, its ``env_config``, its validation episodes (tuned values of that car)."""
    from mr_suspension_env.config import model_overrides

    from .baselines import env_config_for, make_controller
    from .rollout import episode_returns
    from .training import ENV_ID, VALIDATION_SEED, model_of

    model = model_of(info.get("env_id", ENV_ID))
    base = {**model_overrides(model), **info["hyperparameters"].get("env_config", {})}
    out = {}
    for name in names:
        c = make_controller(name, model=model)
        out[name] = float(episode_returns(c, env_config_for(c, base), info["validation"]["episodes"],
                                          VALIDATION_SEED).mean())
    return out


def plot_learning_curves(sets: Mapping[str, Path], path: Path, references: Mapping[str, float] | None = None,
                         title: str = "Validation return during training") -> None:
    """One line per seed set (label → folder), its 95 % interval across seeds shaded; ``references``
    (``reference_returns`` of the first set unless given) as horizontal lines. Log steps axis: DAgger's
    budget is tens of thousands of steps, PPO's millions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if references is None:
        references = reference_returns(next(iter(sets.values())))
    crowded = len(sets) > 3  # many curves: the legend goes beside the axes, not over the curves
    fig, ax = plt.subplots(figsize=(11.5, 5.0) if crowded else (7.5, 4.5))
    for label, folder in sets.items():
        steps, returns = seed_set_curve(Path(folder))
        keep = steps > 0  # a log axis has no 0 (the residual search validates its start, the law itself)
        steps, returns = steps[keep], returns[:, keep]
        mean = returns.mean(axis=0)
        half = np.array([_ci95(returns[:, j]) for j in range(returns.shape[1])])
        seeds = f"{len(returns)} seed{'s' if len(returns) > 1 else ''}"
        line, = ax.plot(steps, mean, marker="o", ms=3, label=f"{label} ({seeds})")
        ax.fill_between(steps, mean - half, mean + half, color=line.get_color(), alpha=0.25)
    for (name, text), style in zip(REFERENCES, (":", "--", "-."), strict=True):
        if name in references:
            ax.axhline(references[name], ls=style, color="k", lw=1, label=f"{text}: {references[name]:.0f}")
    ax.set_xscale("log")
    ax.set_xlabel("env steps (PPO: steps trained; DAgger: steps labelled by the expert; residual: steps of all "
                  "candidates)")
    ax.set_ylabel("mean validation return (16 roads)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if crowded:
        ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    else:
        ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def curve_table(sets: Mapping[str, Path], references: Mapping[str, float]) -> str:
    """Markdown: per seed set (or single run), its best validation return per seed (run_info) and their
    mean ± 95 % interval (none for one seed), the steps and wall time, and the change against the hybrid
    law on the same roads."""
    lines = ["| seed set | task | seeds | steps per seed | wall time per seed | best validation return, mean ± 95 % "
             "| per seed | vs hybrid |", "|---|---|---|---|---|---|---|---|"]
    for label, folder in sets.items():
        infos = [json.loads((run / "run_info.json").read_text()) for run in members(Path(folder))]
        best = np.array([i["best_validation_return"] for i in infos])
        hybrid = references["hybrid"]
        steps = np.mean([i["num_timesteps"] for i in infos])
        lines.append(f"| {label} | {infos[0].get('env_id')} | {len(best)} | {steps:.3g} "
                     f"| {np.mean([i['wall_seconds'] for i in infos]) / 60:.1f} min | **{best.mean():.0f}"
                     f"{f' ± {_ci95(best):.0f}' if len(best) > 1 else ''}** | {' / '.join(f'{b:.0f}' for b in best)} | "
                     f"{100 * (best.mean() - hybrid) / abs(hybrid):+.1f} % |")
    refs = ", ".join(f"{text} {references[name]:.0f}" for name, text in REFERENCES if name in references)
    return "\n".join(lines) + f"\n\nOn the same validation roads: {refs}.\n"


def main(argv: Sequence[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m agents.learning_curves", description=__doc__.splitlines()[0])
    p.add_argument("sets", nargs="+", metavar="LABEL=FOLDER", help="seed sets (train.py --seeds) or run folders "
                   "to plot; the first one's validation roads and env settings give the reference laws' lines")
    p.add_argument("--out", required=True, help="the PNG to write")
    p.add_argument("--table", help="also write the Markdown table of best validation returns here")
    argv_used = list(sys.argv[1:] if argv is None else argv)
    args = p.parse_args(argv_used)
    sets = {}
    for item in args.sets:
        label, sep, folder = item.partition("=")
        if not sep or not Path(folder).is_dir():
            p.error(f"give each seed set as LABEL=FOLDER with an existing folder, got {item!r}")
        sets[label] = Path(folder)
    try:
        refs = reference_returns(next(iter(sets.values())))
        plot_learning_curves(sets, Path(args.out), refs)
        if args.table:  # stamped as README's measured tables are (tests/test_readme.py)
            command = shlex.join([".venv/bin/python", "-m", "agents.learning_curves", *argv_used])
            stamp = f"_Made by `{command}` on {dt.date.today().isoformat()}_\n\n"
            Path(args.table).write_text(stamp + curve_table(sets, refs))
    except ValueError as exc:
        p.error(str(exc))
    print(f"learning curves of {', '.join(sets)} → {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
