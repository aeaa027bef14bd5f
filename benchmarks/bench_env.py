"""Environment throughput against CartPole-v1, measured side by side in one run (medians of repeats).

1. ``gym.make("MRQuarterCar-v0")`` vs ``gym.make("CartPole-v1")`` with
   ``gymnasium.utils.performance.benchmark_step`` (random actions, resets included).
2. The native vector env with 1024 cars vs CartPole's native vector env with 1024 envs, with
   ``benchmark_vector_step`` (autoresets included).

Run: ``.venv/bin/python benchmarks/bench_env.py [--seconds S] [--repeats N]``
"""

from __future__ import annotations

import argparse
import statistics

import gymnasium as gym
from gymnasium.utils.performance import benchmark_step, benchmark_vector_step

import mr_suspension_env  # noqa: F401  (registers MRQuarterCar-v0)


def _median(fn, repeats: int) -> float:
    return statistics.median(fn() for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=int, default=3, help="duration of each measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--num-envs", type=int, default=1024)
    args = parser.parse_args()

    ours = gym.make("MRQuarterCar-v0")
    cart = gym.make("CartPole-v1")
    benchmark_step(ours, target_duration=1, seed=0)  # warm-up: JIT caches, road bank
    o = _median(lambda: benchmark_step(ours, target_duration=args.seconds, seed=0), args.repeats)
    c = _median(lambda: benchmark_step(cart, target_duration=args.seconds, seed=0), args.repeats)
    print(f"1. single env:  MRQuarterCar-v0 {o:,.0f} steps/s, CartPole-v1 {c:,.0f} steps/s, ratio {o / c:.2f}")

    n = args.num_envs
    vo = gym.make_vec("MRQuarterCar-v0", num_envs=n, vectorization_mode="vector_entry_point")
    vc = gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")
    benchmark_vector_step(vo, target_duration=1, seed=0)
    o = _median(lambda: benchmark_vector_step(vo, target_duration=args.seconds, seed=0), args.repeats)
    c = _median(lambda: benchmark_vector_step(vc, target_duration=args.seconds, seed=0), args.repeats)
    print(f"2. vector env ({n}): MRQuarterCar-v0 {o:,.0f} steps/s, CartPole-v1 {c:,.0f} steps/s, ratio {o / c:.2f}")


if __name__ == "__main__":
    main()
