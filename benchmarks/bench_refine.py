"""The refined split (``QuarterCar(refine_transits=True)``): what it buys in accuracy and what it costs,
measured side by side in one run.

1. Accuracy: every 10 ms sample of a_B, SWS, DTL and the damper force against scipy's Radau (rtol 1e-9) on
   the issue's hard case (an ISO class E road at 30 m/s, a random 100 Hz 0/2 V command, 3 s, the default
   5 ms substep), as the worst error in % of the channel's peak: v0 in one-piece substeps, v0 and v1
   split at kinks, v0 and v1 with the refined split.
2. Cost: one control step (two 5 ms substeps) of 1024 v1 cars on the training roads (the vector env's, 20
   steps in), random commands, through the kernel alone (all threads): the split and the refined split,
   each on the block path (SIMD, the env's) and one car at a time. Medians of repeats, interleaved.

Run: ``.venv/bin/python benchmarks/bench_refine.py [--repeats N] [--out FILE.md]`` (README's table:
``--out docs/results/bench_refine.md``, then ``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import shlex
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env import ISO8608Road, QuarterCar, simulate
from mr_suspension_env.kernel import step_unchecked
from mr_suspension_env.kernel.layout import P_ZSPLIT, ZSPLIT_REFINED
from mr_suspension_env.kernel.one_car import rollout_cars_parallel
from mr_suspension_env.params import V1_LIMITS

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.reference import radau_outputs  # the suite's Radau reference

N = 1024
STEPS = 20  # kernel calls per measurement
CHANNELS = ("a_body", "sws", "dtl", "damper_force")
CARS = {
    "v0, one-piece substeps (the paper's car)": QuarterCar(),
    "v0, split at kinks": QuarterCar(split_reversals=True),
    "v0, refined split": QuarterCar(split_reversals=True, refine_transits=True),
    "v1, split at kinks (its default)": QuarterCar(limits=V1_LIMITS, split_reversals=True),
    "v1, refined split": QuarterCar(limits=V1_LIMITS, split_reversals=True, refine_transits=True),
}


def accuracy_rows() -> list[str]:
    road = ISO8608Road("E", speed=30.0, duration=3.0, seed=7)
    volts = np.random.default_rng(3).choice([0.0, 2.0], size=300)
    rows = []
    for name, car in CARS.items():
        ref = radau_outputs(car, road, volts, 0.01, 0.01, rtol=1e-9, atol=1e-12)
        ours = simulate(road, car, volts, 3.0, 0.01)
        errs = [100 * np.abs(getattr(ours, c) - ref[c]).max() / np.abs(ref[c]).max() for c in CHANNELS]
        rows.append(f"| {name} | " + " | ".join(f"{e:.2f} %" for e in errs) + f" | **{max(errs):.2f} %** |")
    return rows


def _kernel_cases(rng: np.random.Generator):
    env = gym.make_vec("MRQuarterCar-v1", num_envs=N, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    for _ in range(STEPS):
        env.step((2.0 * rng.random((N, 1))).astype(np.float32))
    b = env.batch
    refined = b.params.copy()
    refined[P_ZSPLIT] = ZSPLIT_REFINED
    refined.setflags(write=False)
    volts = 2.0 * rng.random((N, 1))
    out, bad = np.empty((N, 1, b.record.shape[-1])), np.empty(N, np.int64)

    def case(step, params):
        def run() -> float:
            states, offsets = b.states.copy(), b.offsets.copy()
            t = time.perf_counter()
            for _ in range(STEPS):
                step(states, volts, b.road_buf, offsets, b.h, b.m, params, out, bad)
                offsets += 2 * b.m
            return (time.perf_counter() - t) / STEPS
        return run

    return {"v1, split at kinks, blocks (the env's path)": case(step_unchecked, b.params),
            "v1, split at kinks, one car at a time": case(rollout_cars_parallel, b.params),
            "v1, refined split, blocks (the env's path)": case(step_unchecked, refined),
            "v1, refined split, one car at a time": case(rollout_cars_parallel, refined)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--out", help="also write the tables as Markdown (with the command and date) to this file")
    args = parser.parse_args()
    acc = ["| car | a_B | SWS | DTL | damper force | worst |", "|---|---|---|---|---|---|", *accuracy_rows()]
    print("\n".join(acc))
    cases = _kernel_cases(np.random.default_rng(0))
    for run in cases.values():  # warm-up: compile, caches
        run()
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(args.repeats):  # interleaved: a slow spell slows every case of one repeat
        for name, run in cases.items():
            times[name].append(run())
    med = {name: statistics.median(t) for name, t in times.items()}
    base = med["v1, split at kinks, blocks (the env's path)"]
    cost = [f"| kernel, one control step of {N} v1 cars (medians of {args.repeats}, interleaved) | time | "
            "× split, blocks |", "|---|---|---|"]
    cost += [f"| {name} | {1e3 * t:.3f} ms | {t / base:.2f} |" for name, t in med.items()]
    print("\n".join(cost))
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/bench_refine.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        text = (stamp(command.strip()) + "Every 10 ms sample against Radau on the rough bang-bang case, worst "
                "|error| in % of the channel's peak:\n\n" + "\n".join(acc) + "\n\n" + "\n".join(cost) + "\n")
        Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
