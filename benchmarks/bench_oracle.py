"""The oracle's cost, measured side by side in one run (medians over repeats), on the evaluation suite's
class C road at 20 m/s (seed 9001, the full 10 s episode, 1000 commands), MRQuarterCar-v0 and -v1.

1. One gradient of the return with respect to the 1000 commands: exact (``kernel.tangent`` forward-mode
   Jacobians and the adjoint pass) against central finite differences computed as 2001 cars of one
   batch rollout (each command perturbed up and down; the kernel's parallel block path).
2. One whole oracle solve (``agents.oracle.solve_scenario`` at its defaults, no cache): its seconds and
   the return reached from each start; and the preview MPC's planning cost per control step.

Run: ``.venv/bin/python benchmarks/bench_oracle.py [--repeats N] [--out FILE.md]`` (README's "Headroom"
section: ``--out docs/results/bench_oracle.md``, then ``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import shlex
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench_integrator import _median_time  # benchmarks/ is on the path when run as a script

from agents.mpc import PreviewMPC
from agents.oracle import ReturnModel, episode_start, scenario_config, solve_scenario
from agents.rollout import run_episodes
from mr_suspension_env import kernel
from mr_suspension_env.batch import road_from_spec

SPEC = {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 9001}
COLS = [kernel.OUTPUT_INDEX[c] for c in ("a_body", "sws", "dtl")]


def _fd_gradient(rm: ReturnModel, state: np.ndarray, road: np.ndarray, volts: np.ndarray, e: float = 1e-6):
    """Central differences of the return, all 2·K perturbed sequences as one batch of cars."""
    k = volts.size
    v = np.repeat(volts[None, :], 2 * k, axis=0)
    v[np.arange(k), np.arange(k)] += e
    v[k + np.arange(k), np.arange(k)] -= e
    states = np.repeat(state[None, :], 2 * k, axis=0)
    out, _ = kernel.rollout(states, v, np.repeat(road[None, :], 2 * k, axis=0), rm.h, rm.m, rm.params)
    x = out[:, :, COLS][:, :, rm.cols]
    ret = -np.sum(rm.weights * (x / rm.scales) ** 2, axis=(1, 2))
    return (ret[:k] - ret[k:]) / (2 * e)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", help="write the README table (Markdown) here")
    args = p.parse_args(argv)
    rows = []
    for model in ("v0", "v1"):
        cfg = scenario_config(None, model, 10.0)
        rm = ReturnModel(cfg)
        road = road_from_spec(SPEC, 10.0)
        state, zi = episode_start(cfg, road)
        samples = rm.road_samples(road, 1000)
        volts = np.random.default_rng(0).uniform(0.2, 1.8, 1000)
        problem = (state, samples, volts)
        exact = _median_time(lambda rm=rm, p=problem, zi=zi: rm.value_and_gradient(*p, zi), args.repeats)
        fd = _median_time(lambda rm=rm, p=problem: _fd_gradient(rm, *p), max(1, args.repeats // 2))
        g = rm.value_and_gradient(state, samples, volts, zi)[1]
        agree = float(np.max(np.abs(_fd_gradient(rm, state, samples, volts) - g)) / np.max(np.abs(g)))
        print(f"{model}: gradient exact {exact * 1e3:.2f} ms, finite differences {fd * 1e3:.0f} ms "
              f"({fd / exact:.0f}x); max difference {agree:.1e} of the largest entry")
        t0 = time.perf_counter()
        res, _ = solve_scenario(SPEC, None, model, 10.0)
        solve = time.perf_counter() - t0
        mpc = PreviewMPC()
        ret_mpc = run_episodes(mpc, cfg, 1, 0, roads=[road])[0][0]
        starts = ", ".join(f"{k} {v:.0f}" for k, v in res.reached.items())
        print(f"    oracle solve {solve:.1f} s (optimisation {res.seconds:.1f} s, {res.iterations} iterations): "
              f"{res.ret:.1f} from the {res.start} start ({starts}); MPC {ret_mpc:.1f}, {mpc.ms_per_step:.1f} ms/step")
        rows.append(f"| MRQuarterCar-{model} | {exact * 1e3:.1f} ms | {fd * 1e3:.0f} ms | {fd / exact:.0f}× | "
                    f"{solve:.0f} s | {res.ret:.0f} ({starts}) | {ret_mpc:.0f} | {mpc.ms_per_step:.1f} ms |")
    if args.out:
        cmd = "benchmarks/bench_oracle.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        Path(args.out).write_text(
            f"_Made by `.venv/bin/python {cmd.strip()}` on {dt.date.today().isoformat()} (medians over {args.repeats} "
            "repeats, this 2-core machine)._"
            "\n\n| env | exact gradient (1000 commands) | finite differences (2000 cars, one batch) | ratio | "
            "oracle solve (defaults, no cache) | oracle return (from each start) | preview MPC return | "
            "MPC cost per step |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
