"""README's measured tables, from the main job's outputs: ``collect`` writes them into docs/ (each with
the date and the command that made it), ``splice`` puts docs/ into README.md between its markers, and
``check`` (run by the test suite) fails when README.md and docs/ disagree.

    .venv/bin/python scripts/results.py collect   # after bash scripts/run.sh: out/, runs/ -> docs/
    .venv/bin/python scripts/results.py learned   # after bash scripts/learned.sh alone: its tables
    .venv/bin/python scripts/results.py tuning    # after mr-suspension tune-baselines: its table
    .venv/bin/python scripts/results.py splice    # docs/ -> README.md
    .venv/bin/python scripts/results.py check

A block is ``<!-- results: docs/PATH.md -->`` … ``<!-- /results -->``, in README.md or in one of the
longer write-ups it links to (:data:`DOCUMENTS`); its body is that file (the path from the repository's root).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
# the documents whose blocks are spliced: README and the write-ups it links to for the whole study
DOCUMENTS = (README, *(ROOT / "docs" / f"{name}.md" for name in (
    "learned_controllers", "identification", "quarter_car_v1", "env_speed", "vehicles")))
BLOCK = re.compile(r"(<!-- results: (?P<path>\S+) -->\n)(?P<body>.*?)(<!-- /results -->)", re.S)
MAIN_JOB = "bash scripts/run.sh"


def _stamp(what: str) -> str:
    return f"_Made by `{MAIN_JOB}` on {dt.date.today().isoformat()} ({what})._\n\n"


def _ranking(report: str) -> str:
    """The ISO ranking table of an evaluate.py report."""
    section = report.split("## Ranking over the ISO 8608 scenarios", 1)[1].split("\n## ", 1)[0]
    return "\n".join(line for line in section.splitlines() if line.startswith("|")) + "\n"


def _training_table(runs: Path) -> str:
    from agents.baselines import tuned_values
    from agents.learning_curves import validation_returns_of_laws
    from agents.training import ENV_ID, model_of

    rows, refs = [], {}
    for run_name in ("ppo_seed0", "sac_seed0", "ppo_v1_seed0"):
        info = json.loads((runs / run_name / "run_info.json").read_text())
        model = model_of(info.get("env_id", ENV_ID))
        if model not in refs:  # the baselines on the same validation roads, with the run's env and config
            refs[model] = validation_returns_of_laws(info, ("passive", "constant", "mr-0V", "hybrid"))
        ref = refs[model]
        rows.append(f"| {info['algo'].upper()} `{info['config_file'] and Path(info['config_file']).name}` on {model} | "
                    f"{info['num_timesteps'] / 1e6:.2f} M | {info['wall_seconds'] / 60:.1f} min | "
                    f"**{info['best_validation_return']:.0f}** | {ref['passive']:.0f} | {ref['constant']:.0f} | "
                    f"{ref['mr-0V']:.0f} | {ref['hybrid']:.0f} |")
    volts = tuned_values()["constant"]["voltage"]
    head = (f"| run | steps | wall time | best validation return | passive | constant ({volts:.2g} V, tuned) | mr-0V "
            "| hybrid |\n|---|---|---|---|---|---|---|---|\n")
    return head + "\n".join(rows) + "\n"


def tuning_table() -> str:
    """The tuned laws' objectives from configs/baselines.yml (what `tune-baselines` measured), a row per
    model that has a section."""
    import yaml

    from agents.baselines import BASELINES_FILE, tuning_section
    from mr_suspension_env.quarter_car import MODELS

    data = yaml.safe_load(BASELINES_FILE.read_text())
    rows, header, stamps = [], None, []
    for model in MODELS:
        section = tuning_section(data, model)
        if section is None:
            continue
        t = section["tuning"]
        scores = {**t["reference_objectives"], **{k: v["objective"] for k, v in section["controllers"].items()}}
        volts = section["controllers"]["constant"]["params"]["voltage"]
        best = max(scores, key=scores.get)
        cells = [f"**{scores[k]:.0f}**" if k == best else f"{scores[k]:.0f}" for k in scores]
        header = header or ["model", *(("constant" if k == "constant" else k) for k in scores)]
        rows.append(f"| {model} (constant {volts:.2g} V) | " + " | ".join(cells) + " |")
        flag = "" if model == "v0" else f" --model {model}"
        stamps.append(f"`mr-suspension tune-baselines{flag} --episodes {t['episodes']} --seed {t['seed']}` on "
                      f"{t.get('date', 'an unrecorded date')}")
    return (f"_Made by {' and '.join(stamps)} (configs/baselines.yml)._\n\n"
            "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n" + "\n".join(rows) + "\n")


def _iso_summary(metrics: Path) -> dict[str, dict[str, float]]:
    """Per policy of an evaluate.py run, over the ISO scenarios: mean return, mean rank by return, and
    the mean airborne and on-stops shares."""
    rows = [r for r in json.loads(metrics.read_text())["rows"] if r["scenario"].startswith("iso-")]
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))

    def mean(p: str, key: str, sc: str | None = None) -> float:
        vals = [r[key] for r in rows if r["policy"] == p and (sc is None or r["scenario"] == sc)]
        return sum(vals) / len(vals)

    ranks: dict[str, list[int]] = {p: [] for p in policies}
    for sc in scenarios:
        for k, p in enumerate(sorted(policies, key=lambda p: -mean(p, "return", sc)), 1):
            ranks[p].append(k)
    return {p: {"return": mean(p, "return"), "rank": sum(ranks[p]) / len(ranks[p]),
                "airborne": mean(p, "airborne_share"), "stops": mean(p, "stops_share")} for p in policies}


def _headroom(metrics: Path) -> str:
    """Per ISO scenario: the returns of passive, the best tuned law, the best learned policy, the preview
    MPC and the oracle, and the share of the passive-to-oracle gap each closes (means over the seeds)."""
    rows = [r for r in json.loads(metrics.read_text())["rows"] if r["scenario"].startswith("iso-")]
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))

    def mean(p: str, key: str, sc: str | None = None) -> float:
        vals = [r[key] for r in rows if r["policy"] == p and (sc is None or r["scenario"] == sc)]
        return sum(vals) / len(vals)

    policies = list(dict.fromkeys(r["policy"] for r in rows))
    laws = [p for p in policies if p not in ("passive", "oracle") and not p.startswith("mpc") and ":" not in p]
    learned = [p for p in policies if ":" in p]
    mpc = next(p for p in policies if p.startswith("mpc"))
    law = max(laws, key=lambda p: mean(p, "return"))
    agent = max(learned, key=lambda p: mean(p, "return"))
    cols = [("passive", "passive"), (f"best tuned law ({law})", law), (f"best learned ({agent})", agent),
            (f"preview MPC ({mpc})", mpc), ("oracle", "oracle")]
    lines = ["| scenario | " + " | ".join(f"{c} return" for c, _ in cols) + " | gap closed: law | learned | MPC |",
             "|---|" + "---|" * (len(cols) + 3)]
    for sc in [*scenarios, None]:
        cells = [f"{mean(p, 'return', sc):.0f}" for _, p in cols]
        gaps = [f"{100 * mean(p, 'gap_closed', sc):.1f} %" for p in (law, agent, mpc)]
        name = sc or "**mean of the ISO scenarios**"
        lines.append(f"| {name} | " + " | ".join(cells + gaps) + " |")
    return ("Return per ISO scenario (mean over the 3 evaluation seeds; higher is better) and the share of the "
            "passive-to-oracle gap closed, (R − R_passive)/(R_oracle − R_passive).\n\n" + "\n".join(lines) + "\n")


def _model_comparison(out: Path) -> str:
    """Every policy of the main benchmark on MRQuarterCar-v0 beside -v1 (the same suite and policies)."""
    v0, v1 = _iso_summary(out / "benchmark" / "metrics.json"), _iso_summary(out / "benchmark_v1" / "metrics.json")
    order = sorted(v1, key=lambda p: (v1[p]["rank"], -v1[p]["return"]))
    lines = ["| policy | v0 mean return | v1 mean return | v0 mean rank | v1 mean rank | v0 tire pulls (% of time) | "
             "v1 airborne (% of time) | v1 on the stops (% of time) |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {p} | {v0[p]['return']:.0f} | {v1[p]['return']:.0f} | {v0[p]['rank']:.2f} | {v1[p]['rank']:.2f} | "
              f"{100 * v0[p]['airborne']:.2f} | {100 * v1[p]['airborne']:.2f} | {100 * v1[p]['stops']:.2f} |"
              for p in order if p in v0]
    return ("Over the 9 ISO scenarios of the evaluation suite (higher return and lower rank are better), rows in "
            "v1's ranking order. v0's two-sided tire cannot leave the road: its column is the time it pulls the "
            "wheel down harder than the static load, a state v1 replaces by flight.\n\n" + "\n".join(lines) + "\n")


def _damper_comparison(out: Path) -> str:
    """Passive, lowest and highest constant command and the hybrid law on Table 1's and the measured damper."""
    table1 = {p: v["return"] for p, v in _iso_summary(out / "benchmark" / "metrics.json").items()}
    measured = {p: v["return"] for p, v in _iso_summary(out / "benchmark_measured" / "metrics.json").items()}
    rows = [("passive", "passive", "passive"), ("lowest command", "mr-0V", "mr-0V"),
            ("highest command", "mr-2V", "mr-max"), ("hybrid (tuned on Table 1)", "hybrid", "hybrid")]
    lines = ["| policy | Table 1 damper (0–2 V) | measured damper (0–1 A) |", "|---|---|---|"]
    lines += [f"| {label} | {table1[a]:.0f} | {measured[b]:.0f} |" for label, a, b in rows]
    return "Mean return over the 9 ISO scenarios (higher is better).\n\n" + "\n".join(lines) + "\n"


def _headline(report: str) -> str:
    """The headline section of an evaluate.py report (table and verdict), without its title."""
    section = report.split("## Headline: the best learned policy against the best classic law", 1)[1]
    return section.split("\n## ", 1)[0].strip() + "\n"


def _learned(out: Path, runs: Path) -> None:
    """The learned-controller study of scripts/learned.sh: training across seeds with its learning
    curves, and the headline of each benchmark."""
    from agents.learning_curves import curve_table, plot_learning_curves, reference_returns

    docs = ROOT / "docs" / "results"
    sets = {"PPO (sensors)": runs / "ppo_seeds", "CMA-ES residual on the hybrid law (sensors)": runs / "residual_seeds",
            "DAgger on the preview MPC (sensors + preview)": runs / "dagger_preview_seeds"}
    refs = reference_returns(sets["PPO (sensors)"])
    plot_learning_curves(sets, docs / "learning_curves.png", refs)
    note = ("`train.py --algo ppo|residual --seeds 0 1 2 3 4` and `train.py --algo dagger --env-id "
            "MRQuarterCarPreview-v0 --seeds 0 1 2 3 4` (scripts/learned.sh); validation returns on the 16 validation "
            "roads")
    v1 = {"CMA-ES residual on the hybrid law (sensors), v1": runs / "residual_v1_seeds",
          "DAgger on the preview MPC, v1": runs / "dagger_preview_v1_seeds"}
    (docs / "learned_training.md").write_text(_stamp(note + "; v1: `--env-id MRQuarterCar-v1` (residual) and "
                                                     "`--env-id MRQuarterCarPreview-v1` (DAgger)")
                                              + "MRQuarterCar-v0's car:\n\n" + curve_table(sets, refs)
                                              + "\nMRQuarterCar-v1's car:\n\n"
                                              + curve_table(v1, reference_returns(v1[next(iter(v1))])))
    parts = [("The evaluation suite, MRQuarterCar-v0's car", "learned", "report_learned.md"),
             ("Roads the suite never shows (`configs/eval_unseen.yml`), v0's car", "learned_unseen", None),
             ("The evaluation suite, MRQuarterCar-v1's car", "learned_v1", "report_learned_v1.md"),
             ("Sensors only (no preview): the evaluation suite, v0's car", "learned_sensors", None),
             ("Sensors only (no preview): roads the suite never shows, v0's car", "learned_sensors_unseen", None),
             ("Sensors only (no preview): the evaluation suite, v1's car", "learned_sensors_v1", None)]
    text = ""
    for title, folder, copy in parts:
        report = (out / folder / "report.md").read_text()
        where = f" (full report: docs/benchmark/{copy})" if copy else ""
        text += f"**{title}**{where}\n\n" + _headline(report) + "\n"
        if copy:
            (ROOT / "docs" / "benchmark" / copy).write_text(report)
    note = ("`evaluate.py ... --out out/learned`, `evaluate.py --suite configs/eval_unseen.yml ... --out "
            "out/learned_unseen`, `evaluate.py --model v1 ... --out out/learned_v1` and the same without the preview "
            "learners, `--out out/learned_sensors`, `out/learned_sensors_unseen` and `out/learned_sensors_v1` "
            "(scripts/learned.sh)")
    (docs / "learned.md").write_text(_stamp(note) + text.rstrip("\n") + "\n")


def collect(out: Path, runs: Path) -> None:
    docs = ROOT / "docs"
    (docs / "results").mkdir(parents=True, exist_ok=True)
    section4 = (out / "paper" / "section4_table.md").read_text()
    (docs / "results" / "section4.md").write_text(_stamp("`mr-suspension paper --out out/paper`") + section4)
    measured = (out / "paper_measured" / "section4_table.md").read_text()
    note = "`mr-suspension paper --mr-damper measured --out out/paper_measured`"
    (docs / "results" / "section4_measured.md").write_text(_stamp(note) + measured)
    report = (out / "benchmark" / "report.md").read_text()
    bench = docs / "benchmark"
    bench.mkdir(exist_ok=True)
    (bench / "report.md").write_text(report)
    for png in ("tradeoff.png", "time_step.png"):
        shutil.copyfile(out / "benchmark" / png, bench / png)
    ranking_note = "`evaluate.py ... --out out/benchmark`; full report: docs/benchmark/report.md"
    (docs / "results" / "ranking.md").write_text(_stamp(ranking_note) + _ranking(report))
    training_note = ("`train.py --algo ppo|sac [--env-id MRQuarterCar-v1] --seed 0`; validation returns on the 16 "
                     "validation roads")
    (docs / "results" / "training.md").write_text(_stamp(training_note) + _training_table(runs))
    (docs / "results" / "tuning.md").write_text(tuning_table())
    measured_note = ("`evaluate.py --policies passive mr-0V mr-max hybrid --env-config '{mr_damper: measured}'` "
                     "beside the main benchmark's rows")
    (docs / "results" / "benchmark_measured.md").write_text(_stamp(measured_note) + _damper_comparison(out))
    v1_note = "`evaluate.py ... --out out/benchmark` beside `evaluate.py ... --model v1 --out out/benchmark_v1`"
    (docs / "results" / "benchmark_v1.md").write_text(_stamp(v1_note) + _model_comparison(out))
    v1_report = (out / "benchmark_v1" / "report.md").read_text()
    (bench / "report_v1.md").write_text(v1_report)
    for name, folder in (("headroom", "benchmark"), ("headroom_v1", "benchmark_v1")):
        model = "-v1" if name.endswith("v1") else ""
        note = f"`evaluate.py{' --model v1' if model else ''} ... mpc oracle --out out/{folder}`"
        (docs / "results" / f"{name}.md").write_text(_stamp(note) + _headroom(out / folder / "metrics.json"))
    _learned(out, runs)


def spliced(readme: str) -> str:
    def body(m: re.Match) -> str:
        path = ROOT / m["path"]
        if not path.is_file():
            raise SystemExit(f"results: README block names {m['path']}, which does not exist")
        return m.group(1) + path.read_text().rstrip("\n") + "\n" + m.group(4)

    return BLOCK.sub(body, readme)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/results.py", description=__doc__.splitlines()[0])
    p.add_argument("command", choices=("collect", "learned", "tuning", "splice", "check"),
                   help="collect: the main job's tables (and tuning); learned: those of scripts/learned.sh alone; "
                   "tuning: the table of configs/baselines.yml")
    p.add_argument("--out", default=str(ROOT / "out"), help="the main job's out/ folder")
    p.add_argument("--runs", default=str(ROOT / "runs"), help="the main job's runs/ folder")
    args = p.parse_args(argv)
    if args.command in ("collect", "learned", "tuning"):
        sys.path.insert(0, str(ROOT))
        if args.command == "collect":
            collect(Path(args.out), Path(args.runs))
        elif args.command == "learned":
            _learned(Path(args.out), Path(args.runs))
        else:
            (ROOT / "docs" / "results" / "tuning.md").write_text(tuning_table())
        args.command = "splice"
    stale = []
    for doc in DOCUMENTS:
        text = doc.read_text()
        new = spliced(text)
        if args.command == "check":
            if new != text:
                stale.append(doc.relative_to(ROOT).as_posix())
            continue
        doc.write_text(new)
        print(f"spliced {len(BLOCK.findall(text))} tables into {doc}")
    if stale:
        print(f"results: the tables of {', '.join(stale)} differ from docs/; run `python scripts/results.py splice`",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
