"""The benchmark's Markdown report: means with 95 % intervals, change against passive, ranking, seed sets."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .suite import ISO_PREFIX

REPORT_METRICS = (("return", "return", True), ("acc_aw", "a_w (m/s²)", False), ("acc_rms", "RMS a_B (m/s²)", False),
                  ("sws_rms", "RMS SWS (m)", False), ("dtl_rms_ratio", "RMS DTL/load", False),
                  ("acc_vdv", "VDV (m/s^1.75)", False), ("airborne_share", "airborne (share)", False),
                  ("stops_share", "on stops (share)", False))
ORACLE = "oracle"  # the clairvoyant bound's label (``agents.oracle``)
# With the oracle and the passive car in a benchmark: (R − R_passive)/(R_oracle − R_passive) per episode.
GAP_METRIC = ("gap_closed", "gap closed", True)


def report_metrics(rows: list[dict[str, Any]]) -> tuple[tuple[str, str, bool], ...]:
    """The report's metrics for these rows: :data:`REPORT_METRICS`, with "gap closed" after the return
    when the rows carry it (``evaluation.add_gap_closed``)."""
    if rows and GAP_METRIC[0] in rows[0]:
        return (REPORT_METRICS[0], GAP_METRIC, *REPORT_METRICS[1:])
    return REPORT_METRICS


def _ci95(values: np.ndarray) -> float:
    """Half-width of the 95 % t-interval of the mean (0 for one value)."""
    from scipy import stats

    if len(values) < 2:
        return 0.0
    spread = float(np.std(values, ddof=1))
    if spread <= 1e-9 * max(1.0, float(np.max(np.abs(values)))):  # deterministic roads: identical episodes
        return 0.0
    return float(stats.t.ppf(0.975, len(values) - 1) * spread / math.sqrt(len(values)))


def summarise(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, tuple[float, float]]]:
    """(policy, scenario) → metric → (mean, 95 % half-width). For a seed set each training seed's
    mean over the evaluation seeds is one sample: the interval is across training seeds."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["policy"], r["scenario"]), []).append(r)
    out = {}
    metrics = [m for m, _, _ in report_metrics(rows)]
    for key, rs in groups.items():
        out[key] = {m: (float(np.mean(v)), _ci95(v)) for m in metrics for v in [_samples(rs, m)]}
    return out


def _samples(rows: list[dict[str, Any]], metric: str) -> np.ndarray:
    if rows[0].get("train_seed") is None:
        return np.array([r[metric] for r in rows])
    by_seed: dict[int, list[float]] = {}
    for r in rows:
        by_seed.setdefault(r["train_seed"], []).append(r[metric])
    return np.array([np.mean(v) for v in by_seed.values()])


def seed_set_lines(rows: list[dict[str, Any]], scenarios: list[str]) -> list[str]:
    """The report section on seed sets: each training seed's means, then mean, standard deviation and
    95 % interval across seeds (over the ISO scenarios when the suite has them, else all)."""
    sets = list(dict.fromkeys(r["policy"] for r in rows if r.get("train_seed") is not None))
    if not sets:
        return []
    iso = [sc for sc in scenarios if sc.startswith(ISO_PREFIX)] or scenarios
    over = "the ISO 8608 scenarios" if iso != scenarios else "all scenarios"
    metrics = report_metrics(rows)
    lines = ["## Across training seeds", "", f"Each training seed's mean over {over} and the evaluation seeds; below, "
             "the mean, standard deviation and 95 % t-interval across the training seeds.", ""]
    for p in sets:
        lines += [f"### {p}", "", "| training seed | " + " | ".join(label for _, label, _ in metrics) + " |",
                  "|---|" + "---|" * len(metrics)]
        mine = [r for r in rows if r["policy"] == p and r["scenario"] in iso]
        seeds = sorted({r["train_seed"] for r in mine})
        per_seed = {m: [float(np.mean([r[m] for r in mine if r["train_seed"] == s])) for s in seeds]
                    for m, _, _ in metrics}
        for i, seed in enumerate(seeds):
            lines.append(f"| {seed} | " + " | ".join(f"{per_seed[m][i]:.4g}" for m, _, _ in metrics) + " |")
        spread = []
        for m, _, _ in metrics:
            v = np.array(per_seed[m])
            sd = float(np.std(v, ddof=1)) if len(v) > 1 else 0.0
            spread.append(f"{np.mean(v):.4g} ± {_ci95(v):.2g} (sd {sd:.2g})")
        lines += [f"| **mean of {len(seeds)}** | " + " | ".join(spread) + " |", ""]
    return lines


def _is_learned(label: str) -> bool:
    return ":" in label  # trained runs and seed sets are labelled <algo>:<folder>


def _is_law(label: str) -> bool:
    return not _is_learned(label) and label != ORACLE and not label.startswith("mpc")


def headline_lines(rows: list[dict[str, Any]], policies: list[str], scenarios: list[str]) -> list[str]:
    """The best learned policy against the best classic law (both by mean return over the ISO scenarios),
    per scenario; for a seed set the interval is across its training seeds, and the ISO mean's change
    against the law is given with that interval (a tie is excluded when it does not reach 0)."""
    iso = [sc for sc in scenarios if sc.startswith(ISO_PREFIX)]
    learned = [p for p in policies if _is_learned(p)]
    laws = [p for p in policies if _is_law(p)]
    if not (iso and learned and laws):
        return []
    s = summarise(rows)

    def iso_mean(p: str) -> float:
        return float(np.mean([s[(p, sc)]["return"][0] for sc in iso]))

    best_learned, best_law = max(learned, key=iso_mean), max(laws, key=iso_mean)
    law_mean = iso_mean(best_law)
    lines = ["## Headline: the best learned policy against the best classic law", "",
             f"`{best_learned}` (the best learned policy by mean ISO return) against `{best_law}` (the best classic "
             "law of this benchmark). Mean return ± 95 % interval: for a seed set across its training seeds, "
             "otherwise over the evaluation seeds.", "",
             f"| scenario | {best_law} | {best_learned} | change |", "|---|---|---|---|"]
    for sc in scenarios:
        (lm, lc), (m, c) = s[(best_law, sc)]["return"], s[(best_learned, sc)]["return"]
        lines.append(f"| {sc} | {lm:.0f} ± {lc:.0f} | {m:.0f} ± {c:.0f} | {100 * (m - lm) / abs(lm):+.1f} % |")
    mine = [r for r in rows if r["policy"] == best_learned and r["scenario"] in iso]
    if mine and mine[0].get("train_seed") is not None:
        per_seed = np.array([np.mean([r["return"] for r in mine if r["train_seed"] == t])
                             for t in sorted({r["train_seed"] for r in mine})])
    else:
        per_seed = np.array([iso_mean(best_learned)])
    change = 100 * (per_seed - law_mean) / abs(law_mean)
    half = _ci95(change)
    lines.append(f"| **ISO mean** | {law_mean:.0f} | {per_seed.mean():.0f} ± {_ci95(per_seed):.0f} | "
                 f"**{change.mean():+.1f} ± {half:.1f} %** |")
    verdict = ("better than the law, the interval excluding a tie" if change.mean() - half > 0 else
               "worse than the law, the interval excluding a tie" if change.mean() + half < 0 else
               "level with the law within the interval")
    seeds = f"{len(per_seed)} training seeds" if len(per_seed) > 1 else "one training run (no interval)"
    lines += ["", f"Over the ISO scenarios, {seeds}: {verdict}."]
    if ORACLE in policies:
        share = 100 * (per_seed - law_mean) / (iso_mean(ORACLE) - law_mean)
        lines[-1] += (f" Of the gap between the law and the oracle ({law_mean:.0f} to {iso_mean(ORACLE):.0f}) it "
                      f"closes **{share.mean():.1f} ± {_ci95(share):.1f} %**.")
    return [*lines, ""]


def write_report(rows: list[dict[str, Any]], policies: list[str], scenarios: list[str], path: Path,
                 command: str, env_id: str = "MRQuarterCar-v0", costs: dict[str, float] | None = None) -> None:
    """The report; ``costs``: planning time per car and control step (ms) of the planners (the MPC)."""
    s = summarise(rows)
    metrics = report_metrics(rows)
    lines = [f"# {env_id} benchmark", "", f"Command: `{command}`", "",
             "Mean ± 95 % interval over the evaluation seeds (for a seed set: across its training seeds); in "
             "brackets the change against the passive car (for the return, + is better; for the costs, − is "
             "better); best per column in **bold** (highest return, lowest cost). Airborne: the share of the "
             "samples with the tire off the road (in v0, whose tire is two-sided, where it pulls the wheel "
             "down harder than the static load); on stops: with the suspension on its stops (v1)."
             + (" Gap closed: (R − R_passive)/(R_oracle − R_passive) per episode, the share of what the damper "
                "can do on that road (the oracle: the best open-loop commands knowing the whole road, a bound "
                "that is not causal, shown but not ranked in bold)." if GAP_METRIC in metrics else ""), ""]
    lines += headline_lines(rows, policies, scenarios)
    for sc in scenarios:
        lines += [f"## {sc}", "", "| policy | " + " | ".join(label for _, label, _ in metrics) + " |",
                  "|---|" + "---|" * len(metrics)]
        best = {}
        ranked = [p for p in policies if p != ORACLE] or policies  # the oracle is a bound, not a contender
        for m, _, higher in metrics:
            vals = {p: s[(p, sc)][m][0] for p in ranked}
            best[m] = (max if higher else min)(vals, key=vals.get)
        for p in policies:
            cells = []
            for m, _, _ in metrics:
                mean, ci = s[(p, sc)][m]
                cell = f"{mean:.4g} ± {ci:.2g}"
                if m == GAP_METRIC[0]:
                    cell = f"{100 * mean:.1f} ± {100 * ci:.1f} %"
                elif "passive" in policies and p != "passive":
                    ref = s[("passive", sc)][m][0]
                    if ref != 0:
                        cell += f" ({100 * (mean - ref) / abs(ref):+.0f} %)"
                cells.append(f"**{cell}**" if best[m] == p else cell)
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += seed_set_lines(rows, scenarios)
    iso = [sc for sc in scenarios if sc.startswith(ISO_PREFIX)]
    gap = GAP_METRIC in metrics
    if iso:
        lines += ["## Ranking over the ISO 8608 scenarios", "",
                  "Mean rank by return over the ISO scenarios (1 = best), and mean return"
                  + (", and the mean share of the passive-to-oracle gap closed" if gap else "") + ".", "",
                  "| rank | policy | mean rank | mean return |" + (" mean gap closed |" if gap else ""),
                  "|---|---|---|---|" + ("---|" if gap else "")]
        ranks = {p: [] for p in policies}
        for sc in iso:
            order = sorted(policies, key=lambda p: -s[(p, sc)]["return"][0])
            for r, p in enumerate(order, 1):
                ranks[p].append(r)
        mean_return = {p: np.mean([s[(p, sc)]["return"][0] for sc in iso]) for p in policies}
        for i, p in enumerate(sorted(policies, key=lambda p: (np.mean(ranks[p]), -mean_return[p])), 1):
            row = f"| {i} | {p} | {np.mean(ranks[p]):.2f} | {mean_return[p]:.1f} |"
            if gap:
                row += f" {100 * np.mean([s[(p, sc)][GAP_METRIC[0]][0] for sc in iso]):.1f} % |"
            lines.append(row)
        lines.append("")
    if costs:
        lines += ["## Planning cost", "", "Wall time of each planner's decisions per car and control step (this "
                  "machine, one process).", "", "| policy | ms per step |", "|---|---|"]
        lines += [f"| {p} | {ms:.2f} |" for p, ms in costs.items()] + [""]
    path.write_text("\n".join(lines))
