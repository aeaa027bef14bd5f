"""Ranking the models on records (with leave-one-motion-out cross-validation) and overlay plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .along_record import FITTABLE, model_force, nrmse
from .fitting import fit
from .records import Record


def rank_models(records: list[Record], models: list[str] | None = None, seed: int = 0) -> dict[str, dict]:
    """Every model fitted to each record alone (in-sample NRMSE), and leave-one-motion-out: fitted to
    the other records, predicting the held-out one (cross-validated NRMSE)."""
    out = {}
    for name in models or list(FITTABLE):
        own = {r.name: fit(name, [r], seed=seed) for r in records}
        cv = {}
        if len(records) > 1:
            for r in records:
                rest = [q for q in records if q is not r]
                cv[r.name] = nrmse(fit(name, rest, seed=seed).model, [r])[0]
        out[name] = {"fits": own, "nrmse": {k: v.nrmse[0] for k, v in own.items()}, "cv_nrmse": cv}
    return out


def plot_fit(model, records: list[Record], path, title: str) -> None:
    """Measured and predicted loops, force against displacement and against velocity."""
    from ..plots import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(len(records), 2, figsize=(11, 3.2 * len(records)), squeeze=False)
    for row, r in zip(axes, records, strict=True):
        f = model_force(model, r)
        row[0].plot(1e3 * r.x, r.force, "k", lw=0.8, label="measured")
        row[0].plot(1e3 * r.x, f, "tab:red", lw=0.8, label="model")
        row[1].plot(r.v, r.force, "k", lw=0.8)
        row[1].plot(r.v, f, "tab:red", lw=0.8)
        row[0].set_ylabel(f"{r.name}\nforce (N)")
        for ax in row:
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    axes[-1][0].set_xlabel("displacement (mm)")
    axes[-1][1].set_xlabel("velocity (m/s)")
    fig.suptitle(title)
    save_figure(fig, path)


def write_ranking(ranking: dict[str, dict], records: list[Record], out: Path, header: str = "") -> str:
    """``ranking.md`` (NRMSE per record, mean, mean cross-validated; best first) and one overlay plot per
    model in ``out``; returns the Markdown."""
    names = [r.name for r in records]
    lines = ["| model | " + " | ".join(names) + " | mean | mean cross-validated |", "|---|" + "---|" * (len(names) + 2)]
    for model, res in sorted(ranking.items(), key=lambda kv: np.mean(list(kv[1]["nrmse"].values()))):
        e = res["nrmse"]
        cv = res["cv_nrmse"]
        cv_mean = f"{np.mean(list(cv.values())):.4f}" if cv else "–"
        lines.append(
            f"| {model} | "
            + " | ".join(f"{e[n]:.4f}" for n in names)
            + f" | {np.mean(list(e.values())):.4f} | {cv_mean} |"
        )
        fit1 = res["fits"][names[0]]
        plot_fit(
            fit1.model, [records[0]], out / f"{model}.png", f"{model} on {names[0]}: NRMSE {fit1.nrmse[0]:.3f}"
        )
    text = header + ("NRMSE = RMS(model − measured)/RMS(measured); each model fitted to each record alone; "
                     "cross-validated: fitted to the other records, predicting this one.\n\n") + "\n".join(lines) + "\n"
    (out / "ranking.md").write_text(text)
    return text
