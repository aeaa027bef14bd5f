"""What road preview is worth: the preview MPC's share of the passive-to-oracle gap against its horizon.

On the 9 ISO scenarios of the evaluation suite (its first evaluation seed, full 10 s episodes), the
preview MPC (``agents.mpc.PreviewMPC``, re-planning every step) at horizons of 5, 10, 25 and 50 control
steps (0.05–0.5 s of road ahead), and the same MPC at 25 steps with no preview (what a controller
without preview could reach with an ideal observer): planning on the present road height held
(``road="hold"``, the least-squares forecast of a random-walk road) or on 8 or 16 sampled futures of
the road (``road="scenarios"``, one plan for all, or a tail per future); beside the passive car, the tuned hybrid
law and the oracle (read from the oracle cache when the main job has filled it, else solved here).
Prints and writes the mean return, its change against the law's, the mean gap closed,
(R − R_passive)/(R_oracle − R_passive), and the planning cost per step (about 45 minutes here, most of it
the sampled futures' rows).

``--policies`` adds rows for other controllers on the same episodes (a baseline name, a run folder, or a
seed set: one row per training seed), so a learner can be set beside the planner it imitates; ``--no-mpc``
leaves out the MPC rows (minutes instead of the better part of an hour); ``--planners`` adds no-preview
planners over sampled futures with other settings, each ``futures=N[,horizon=H][,maxiter=M][,draw=D]``
(how far the causal planner goes with more futures, a longer horizon, more iterations per plan, or its
futures drawn as the road increments' principal shapes, ``draw=principal``, instead of random windows,
or those shapes given the road just driven, ``draw=conditioned``).

Run: ``.venv/bin/python benchmarks/mpc_horizon.py [--model v0|v1] [--policies NAME ...] [--no-mpc] [--out
FILE.md]`` (README: ``--out docs/results/mpc_horizon.md``; the learners beside their experts: ``--no-mpc
--policies runs/dagger_no_preview_seeds runs/dagger_no_preview16_seeds --out
docs/results/students_vs_experts.md``; the hedge with principal-shape futures: ``--no-mpc --planners
futures=8,draw=principal futures=16,draw=principal --out docs/results/planner_reach.md``; then
``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import shlex
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.baselines import env_config_for, make_controller
from agents.mpc import FUTURES, PreviewMPC
from agents.multi_seed import member_dir, read_manifest
from agents.oracle import default_cache_dir, scenario_config, solve_scenario
from agents.rollout import run_episodes
from agents.suite import ISO_PREFIX, load_suite
from mr_suspension_env.batch import road_from_spec
from mr_suspension_env.config import merge_config

HORIZONS = (5, 10, 25, 50)
HOLD_HORIZON = 25  # the horizon of the MPCs without preview
# What a controller without preview but with an ideal observer could reach: one forecast (the present
# height held), or sampled futures of the road (``mpc.RoadFutures``), planned for with one plan for all
# (open loop) or a tail per future (a two-stage scenario tree).
NO_PREVIEW = (
    ("present road height held", {"road": "hold"}),
    ("8 sampled road futures, one plan for all", {"road": "scenarios", "scenarios": 8}),
    ("16 sampled road futures, one plan for all", {"road": "scenarios", "scenarios": 16}),
    ("8 sampled road futures, a tail per future", {"road": "scenarios", "scenarios": 8, "recourse": True}),
)


def _extra_policies(names: list[str], model: str) -> list[tuple[str, object]]:
    """(row label, controller) for ``--policies``: a seed set gives one row per training seed."""
    out = []
    for name in names:
        manifest = read_manifest(Path(name)) if Path(name).is_dir() else None
        if manifest is None:
            out.append((f"`{name}`", make_controller(name, model=model)))
            continue
        for seed in manifest["seeds"]:
            run = member_dir(Path(name), int(seed))
            out.append((f"`{run}`", make_controller(str(run), model=model)))
    return out


PLANNER_KEYS = ("futures", "horizon", "maxiter", "stride")


def planner_spec(text: str) -> dict[str, int | str]:
    """``futures=N[,horizon=H][,maxiter=M][,draw=D][,stride=S]`` → those settings (horizon ``HOLD_HORIZON``,
    maxiter 20, draw "sampled" and stride 1 (draw=conditioned's past_stride) by default); an unknown key or a
    bad value is an argparse error naming it."""
    spec: dict[str, int | str] = {"horizon": HOLD_HORIZON, "maxiter": 20, "draw": "sampled", "stride": 1}
    for part in text.split(","):
        key, _, value = part.partition("=")
        if key == "draw" and value in FUTURES:
            spec[key] = value
            continue
        if key not in PLANNER_KEYS or not value.isdigit() or int(value) < 1:
            raise argparse.ArgumentTypeError(f"{part!r} in {text!r}: give {', '.join(k + '=N' for k in PLANNER_KEYS)} "
                                             f"with N a positive integer, or draw={'|'.join(FUTURES)}; e.g. "
                                             "futures=32,horizon=40")
        spec[key] = int(value)
    if "futures" not in spec:
        raise argparse.ArgumentTypeError(f"{text!r}: a planner needs futures=N")
    if spec["stride"] != 1 and spec["draw"] != "conditioned":
        raise argparse.ArgumentTypeError(f"{text!r}: stride=S thins the past of draw=conditioned only")
    return spec


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", choices=("v0", "v1"), default="v0")
    p.add_argument("--policies", nargs="*", default=[],
                   help="more rows: baseline names, run folders or seed sets (one row per training seed)")
    p.add_argument("--no-mpc", action="store_true", help="leave out the MPC rows")
    p.add_argument("--planners", nargs="*", type=planner_spec, default=[],
                   metavar="futures=N[,horizon=H][,maxiter=M][,draw=D]",
                   help="more no-preview planners over N road futures (one plan for all), drawn as random windows "
                        "(draw=sampled), the road increments' principal shapes (draw=principal) or those given the "
                        "road's last 100 ms (draw=conditioned)")
    p.add_argument("--out", help="write the README table (Markdown) here")
    args = p.parse_args(argv)
    suite = load_suite(seeds=1)
    episodes = [(n, s, spec) for n, s, spec in suite.road_specs() if n.startswith(ISO_PREFIX)]
    cfg = scenario_config(None, args.model, suite.duration)
    roads = [road_from_spec(spec, suite.duration) for _, _, spec in episodes]
    n = len(roads)

    def returns(policy, run_cfg):
        return run_episodes(policy, run_cfg, n, 0, roads=roads)[0]

    passive = make_controller("passive", model=args.model)
    r_passive = returns(passive, merge_config(cfg, env_config_for(passive, {})))
    hybrid = make_controller("hybrid", model=args.model)
    r_hybrid = returns(hybrid, cfg)
    r_oracle = np.array([solve_scenario(spec, None, args.model, suite.duration, cache_dir=default_cache_dir())[0].ret
                         for _, _, spec in episodes])

    def gap(r):
        return float(np.mean((r - r_passive) / (r_oracle - r_passive)))

    def vs_law(r):  # the change of the mean return against the law's, as issue 17's goal measures it
        return 100 * (np.mean(r) - np.mean(r_hybrid)) / abs(np.mean(r_hybrid))

    def row(label, horizon, r, planning):
        print(f"{label}, H={horizon}: {np.mean(r):.0f}, gap closed {100 * gap(r):.1f} %, {vs_law(r):+.1f} % vs the "
              f"law, {planning}", flush=True)
        return (f"| {label} | {horizon} | {np.mean(r):.0f} | {vs_law(r):+.1f} % | {100 * gap(r):.1f} % | "
                f"{planning} |")

    print(f"passive {np.mean(r_passive):.0f}, oracle {np.mean(r_oracle):.0f}")
    rows = [row("tuned hybrid law (no preview)", "–", r_hybrid, "–")]
    for label, policy in _extra_policies(args.policies, args.model):
        rows.append(row(label, "–", returns(policy, cfg), "–"))
    for label, kwargs in () if args.no_mpc else NO_PREVIEW:
        mpc = PreviewMPC(horizon=HOLD_HORIZON, **kwargs)
        rows.append(row(f"MPC, no preview: {label}", HOLD_HORIZON, returns(mpc, cfg), f"{mpc.ms_per_step:.1f} ms"))
    for spec in args.planners:
        mpc = PreviewMPC(horizon=spec["horizon"], maxiter=spec["maxiter"], road="scenarios", scenarios=spec["futures"],
                         futures=spec["draw"], past_stride=spec["stride"])
        drawn = {"sampled": "sampled", "principal": "principal-shape",
                 "conditioned": "principal-shape, conditioned on the road's last 100 ms"
                 + (f" (every {spec['stride']}th sample)," if spec["stride"] != 1 else " (every 2.5 ms sample),")
                 }[spec["draw"]]
        label = (f"MPC, no preview: {spec['futures']} {drawn} road futures, one plan for all, "
                 f"{spec['maxiter']} iterations a plan")
        rows.append(row(label, spec["horizon"], returns(mpc, cfg), f"{mpc.ms_per_step:.1f} ms"))
    for h in () if args.no_mpc else HORIZONS:
        mpc = PreviewMPC(horizon=h)
        rows.append(row("preview MPC", f"{h} ({h / cfg['control_frequency']:.2f} s)", returns(mpc, cfg),
                        f"{mpc.ms_per_step:.1f} ms"))
    rows.append(row("oracle (the whole road)", "–", r_oracle, "–"))
    if args.out:
        cmd = "benchmarks/mpc_horizon.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        Path(args.out).write_text(
            f"_Made by `.venv/bin/python {cmd.strip()}` on {dt.date.today().isoformat()}, MRQuarterCar-{args.model}: "
            f"the 9 ISO scenarios, seed "
            f"{suite.seeds[0]}; passive mean return {np.mean(r_passive):.0f}._\n\n"
            "| policy | horizon (steps) | mean return | vs the law | mean gap closed | planning per step |\n"
            "|---|---|---|---|---|---|\n"
            + "\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
