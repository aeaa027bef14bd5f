"""The benchmark's figures: time histories (cf. Figs. 18/20), force–velocity loops, bars, trade-off plot."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .report import ORACLE, report_metrics
from .suite import ISO_PREFIX


def write_plots(histories: dict[str, dict], rows: list[dict[str, Any]], curve: list[dict], out: Path) -> None:
    from mr_suspension_env.plots import pyplot, save_figure

    plt = pyplot()
    for scenario, fname, title in (("paper-harmonic", "time_harmonic.png", "Harmonic road 0.1 m, 1 Hz (cf. Fig. 18)"),
                                   ("paper-step", "time_step.png", "Step 0.1 m (cf. Fig. 20)")):
        fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        drawn = False
        for label, h in histories.items():
            idx = [i for i, (sc, _, _) in enumerate(h["episodes"]) if sc == scenario]
            if not idx:
                continue
            i = idx[0]
            t = np.arange(1, h["a_body"].shape[1] + 1) / h["control_frequency"]
            for ax, key, name in zip(axes, ("a_body", "sws", "dtl", "voltage"),
                                     ("a_B (m/s²)", "SWS (m)", "DTL (N)", "command (V)"), strict=True):
                ax.plot(t, h[key][i], lw=0.9, label=label)
                ax.set_ylabel(name)
            drawn = True
        if drawn:
            axes[0].legend(fontsize=7, ncol=3)
            axes[0].set_title(title)
            axes[-1].set_xlabel("time (s)")
            for ax in axes:
                ax.grid(alpha=0.3)
            save_figure(fig, out / fname)
        else:
            plt.close(fig)
    harmonic = {label: [i for i, (sc, _, _) in enumerate(h["episodes"]) if sc == "paper-harmonic"]
                for label, h in histories.items()}
    if any(harmonic.values()):  # a suite or --scenarios without the harmonic road has no loop to draw
        fig, ax = plt.subplots(figsize=(8, 6))
        for label, h in histories.items():
            if harmonic[label]:
                i = harmonic[label][0]
                late = slice(round(3.0 * h["control_frequency"]), None)  # after the first 3 s: the periodic part
                ax.plot(h["sws_rate"][i, late], h["damper_force"][i, late], lw=0.8, label=label)
        ax.set_xlabel("damper velocity (m/s)")
        ax.set_ylabel("damping force (N)")
        ax.set_title("Force vs velocity on the harmonic road, after 3 s (cf. Fig. 19)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        save_figure(fig, out / "force_velocity.png")
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    for metric, label, _ in report_metrics(rows):
        fig, ax = plt.subplots(figsize=(max(6, 0.6 * len(policies)), 4))
        means = [np.mean([r[metric] for r in rows if r["policy"] == p]) for p in policies]
        ax.bar(range(len(policies)), means, color="tab:blue")
        ax.set_xticks(range(len(policies)), policies, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.set_title(f"{label}, mean over all scenarios and seeds")
        ax.grid(alpha=0.3, axis="y")
        save_figure(fig, out / f"bar_{metric}.png")
    fig, ax = plt.subplots(figsize=(8, 6))
    ax.plot([c["dtl_rms_ratio"] for c in curve], [c["acc_aw"] for c in curve], "k.-", label="constant voltage 0–2 V")
    for c in curve[:: max(1, len(curve) // 4)]:
        ax.annotate(f"{c['voltage']:g} V", (c["dtl_rms_ratio"], c["acc_aw"]), fontsize=7)
    iso_rows = [r for r in rows if r["scenario"].startswith(ISO_PREFIX)]
    colours = plt.get_cmap("tab20").colors
    for k, p in enumerate(policies):
        pr = [r for r in iso_rows if r["policy"] == p]
        if pr:
            marker = "*" if p == ORACLE else "osD^v<>"[k % 7]  # the bound stands out
            ax.plot(np.mean([r["dtl_rms_ratio"] for r in pr]), np.mean([r["acc_aw"] for r in pr]), marker,
                    color="k" if p == ORACLE else colours[k % len(colours)], ms=12 if p == ORACLE else 6, label=p)
    ax.set_xlabel("RMS DTL / static load (road holding: lower is better)")
    ax.set_ylabel("a_w, ISO 2631-1 (comfort: lower is better) (m/s²)")
    ax.set_title("Comfort vs road holding, mean over the ISO 8608 scenarios")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out / "tradeoff.png")
