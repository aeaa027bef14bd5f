"""The multi-corner kernel against the quarter car's, measured side by side in one run (medians of repeats).

One control step (two 5 ms substeps) of 1024 cars on a rough road (the vector env's training roads, 20
steps in), random commands, through each kernel entry point alone (no env, no Python around it):

1. ``MRQuarterCar-v0``'s kernel (``kernel.step_unchecked``, SIMD blocks): the cost of one corner;
2. the full car's block path (``vehicles.kernel.rollout`` from 64 cars on) with and without the kink
   split, and the half car's;
3. the full car's one-car-at-a-time path (``vehicles.kernel.rollout_serial``) on one thread, beside the
   block path on one thread: what the SIMD form buys per core.

The floor it prints: four quarter-car corners per full car, i.e. 4 × (1) — what a full car's kernel
cannot go below without making the quarter car's faster — and the vector-env throughput that floor
allows against CartPole's vector env (``benchmark_vector_step``, 1024 envs, in the same run).

Run: ``.venv/bin/python benchmarks/bench_vehicle_kernel.py [--repeats N] [--out FILE.md]`` (README's
table: ``--out docs/results/bench_vehicle_kernel.md``, then ``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import shlex
import statistics
import sys
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numba
import numpy as np
from gymnasium.utils.performance import benchmark_vector_step

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env.kernel import step_unchecked
from mr_suspension_env.kernel.layout import P_ZSPLIT
from mr_suspension_env.vehicles import kernel as vkernel

N = 1024
STEPS = 20  # kernel calls per measurement


def _quarter_car(rng: np.random.Generator):
    with warnings.catch_warnings():  # v0's "a newer version exists" notice
        warnings.simplefilter("ignore")
        env = gym.make_vec("MRQuarterCar-v0", num_envs=N, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    for _ in range(STEPS):
        env.step((2.0 * rng.random((N, 1))).astype(np.float32))
    b = env.batch
    volts = 2.0 * rng.random((N, 1))
    out, bad = np.empty((N, 1, b.record.shape[-1])), np.empty(N, np.int64)

    def run() -> float:
        states, offsets = b.states.copy(), b.offsets.copy()
        t = time.perf_counter()
        for _ in range(STEPS):
            step_unchecked(states, volts, b.road_buf, offsets, b.h, b.m, b.params, out, bad)
            offsets += 2 * b.m
        return (time.perf_counter() - t) / STEPS
    return run


def _multi_corner(env_id: str, rng: np.random.Generator, split: bool, serial: bool = False):
    env = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    b = env.batch
    v = b.vehicle
    for _ in range(STEPS):
        env.step((2.0 * rng.random((N, v.n_corners))).astype(np.float32))
    p = v.packed
    if not split:
        p = p.copy()
        p[:, P_ZSPLIT] = 0.0
        p.setflags(write=False)
    volts = 2.0 * rng.random((N, 1, v.n_corners))
    out, bad = np.empty((N, 1, b.record.shape[-1])), np.empty(N, np.int64)
    step = vkernel.rollout_serial if serial else vkernel.rollout

    def run() -> float:
        states, offsets = b.states.copy(), b.offsets.copy()
        t = time.perf_counter()
        for _ in range(STEPS):
            step(states, volts, b.road, offsets, b.h, b.m, v.geometry, v.inv_inertia, p, out, bad)
            offsets += 2 * b.m
        return (time.perf_counter() - t) / STEPS
    return run


def _one_thread(run):
    def wrapped() -> float:
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            return run()
        finally:
            numba.set_num_threads(threads)
    return wrapped


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--out", help="also write the table as Markdown (with the command and date) to this file")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    cases = {
        "quarter car v0 (one corner)": _quarter_car(rng),
        "full car, kink split": _multi_corner("MRFullCar-v0", rng, True),
        "full car, no split": _multi_corner("MRFullCar-v0", rng, False),
        "half car, kink split": _multi_corner("MRHalfCar-v0", rng, True),
        "full car, kink split, blocks, 1 thread": _one_thread(_multi_corner("MRFullCar-v0", rng, True)),
        "full car, kink split, one car at a time, 1 thread": _multi_corner("MRFullCar-v0", rng, True, serial=True),
    }
    cart = gym.make_vec("CartPole-v1", num_envs=N, vectorization_mode="vector_entry_point")
    for run in cases.values():  # warm-up: compile, caches
        run()
    benchmark_vector_step(cart, target_duration=1, seed=0)
    times: dict[str, list[float]] = {name: [] for name in cases}
    carts = []
    for _ in range(args.repeats):  # interleaved: a slow spell slows every case of one repeat
        for name, run in cases.items():
            times[name].append(run())
        carts.append(benchmark_vector_step(cart, target_duration=1, seed=0))
    med = {name: statistics.median(t) for name, t in times.items()}
    quarter = med["quarter car v0 (one corner)"]
    cart_rate = statistics.median(carts)
    rows = [f"| {name} | {1e3 * t:.3f} ms | {t / quarter:.1f} |" for name, t in med.items()]
    floor = 4 * quarter
    rows.append(f"| floor: four quarter-car corners | {1e3 * floor:.3f} ms | 4.0 |")
    print("\n".join(rows))
    split = N / med["full car, kink split"]
    summary = (f"\nThe floor allows at most {N / floor / 1e6:.2f}·10⁶ full-car steps/s = "
               f"**{N / floor / cart_rate:.2f}×** CartPole's vector env ({cart_rate / 1e6:.2f}·10⁶ steps/s, same run), "
               f"before resets and Python; the full car's kernel with the split allows "
               f"{split / 1e6:.2f}·10⁶ = {split / cart_rate:.3f}×.\n")
    print(summary)
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/bench_vehicle_kernel.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        head = (f"| kernel, one control step of {N} cars (two 5 ms substeps; medians of {args.repeats}, interleaved) "
                "| time | × quarter car |\n|---|---|---|\n")
        Path(args.out).write_text(stamp(command.strip()) + head + "\n".join(rows) + "\n" + summary)


if __name__ == "__main__":
    main()
