"""Where a vector env step's time goes: the quarter car's native vector env (v0 and v1) at 1024 cars,
part by part, beside CartPole's native vector env, measured in one run.

Each env is stepped as ``benchmarks/bench_env.py`` steps it (``action_space.sample()``, autoresets
included: every car's episode ends at the same step, so resets come every 1000 steps for all cars at
once) with a timer around the random actions themselves and around each part of the package's step:
the physics kernel (``kernel.step_unchecked``), the observations, rewards and flags after it (``batch._finish_step``),
the resets (drawing the new roads, ``RoadSampler.sample``; filling their buffers; v1's pre-roll,
``CarBatch._pre_roll``, of which its kernel calls are counted apart), and the rest (action checks,
info dicts, Python). Per step means in µs over whole episodes (resets amortised); medians over repeats.

CartPole's step is the budget: a ratio of 0.5 (issue 15's target) leaves 2× its step for everything.

Run: ``.venv/bin/python benchmarks/bench_vector_step.py [--episodes N] [--repeats N] [--out FILE.md]``.
"""

from __future__ import annotations

import argparse
import shlex
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env import batch as batch_module
from mr_suspension_env import kernel, roads

PARTS = ("action_sampling", "kernel", "finish_step", "road_sampling", "reset_rest", "pre_roll_kernel", "pre_roll_rest",
         "rest")


class _Timers:
    """Wall time spent inside wrapped functions, by part (a part entered from inside another is
    subtracted from the outer one, so the parts add up to the total)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.stack: list[str] = []

    def wrap(self, part: str | Callable[[], str], fn: Callable) -> Callable:
        def timed(*args, **kwargs):
            name = part() if callable(part) else part
            self.stack.append(name)
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t0
                self.stack.pop()
                self.seconds[name] += dt
                if self.stack:
                    self.seconds[self.stack[-1]] -= dt

        return timed


def _instrumented(timers: _Timers):
    """Patch the package's step parts with timers; returns a function that undoes it."""
    saved = [(kernel, "step_unchecked"), (kernel, "rollout"), (batch_module, "_finish_step"),
             (roads.RoadSampler, "sample"), (batch_module.CarBatch, "reset_cars"),
             (batch_module.CarBatch, "_pre_roll")]
    originals = [getattr(owner, name) for owner, name in saved]
    kernel.step_unchecked = timers.wrap("kernel", originals[0])
    kernel.rollout = timers.wrap(lambda: "pre_roll_kernel" if timers.stack[-1:] == ["pre_roll_rest"] else "kernel",
                                 originals[1])
    batch_module._finish_step = timers.wrap("finish_step", originals[2])
    roads.RoadSampler.sample = timers.wrap("road_sampling", originals[3])
    batch_module.CarBatch.reset_cars = timers.wrap("reset_rest", originals[4])
    batch_module.CarBatch._pre_roll = timers.wrap("pre_roll_rest", originals[5])

    def undo() -> None:
        for (owner, name), fn in zip(saved, originals, strict=True):
            setattr(owner, name, fn)

    return undo


def _steps_per_second(venv, steps: int) -> float:
    venv.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        venv.step(venv.action_space.sample())
    return steps / (time.perf_counter() - t0)


def _breakdown(env_id: str, n: int, steps: int) -> dict[str, float]:
    """µs per step of each part and of the whole step over ``steps`` steps of ``n`` cars."""
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    for _ in range(50):  # warm-up: compiled kernels, first reset
        venv.step(venv.action_space.sample())
    timers = _Timers()
    undo = _instrumented(timers)
    try:
        venv.reset(seed=1)
        timers.seconds.clear()
        t0 = time.perf_counter()
        for _ in range(steps):
            s0 = time.perf_counter()
            action = venv.action_space.sample()
            s1 = time.perf_counter()
            timers.stack.append("rest")
            venv.step(action)
            timers.stack.pop()
            timers.seconds["rest"] += time.perf_counter() - s1
            timers.seconds["action_sampling"] += s1 - s0
        total = time.perf_counter() - t0
    finally:
        undo()
        venv.close()
    out = {p: 1e6 * timers.seconds.get(p, 0.0) / steps for p in PARTS}
    out["total"] = 1e6 * total / steps
    out["unaccounted"] = out["total"] - sum(out[p] for p in PARTS)  # the timers themselves, the loop
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--episodes", type=int, default=2, help="whole episodes (1000 steps each) per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", help="also write the table as Markdown (with the command and date) here")
    args = parser.parse_args(argv)
    if args.num_envs < 1 or args.episodes < 1 or args.repeats < 1:
        parser.error(f"--num-envs, --episodes and --repeats must be ≥ 1, got {args.num_envs}, {args.episodes}, "
                     f"{args.repeats}")
    steps = 1000 * args.episodes
    ids = ("MRQuarterCar-v0", "MRQuarterCar-v1")
    runs: dict[str, list[dict[str, float]]] = {i: [] for i in ids}
    cart: list[float] = []
    cart_env = gym.make_vec("CartPole-v1", num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    _steps_per_second(cart_env, 200)
    for _ in range(args.repeats):  # alternated, so a slow spell of the shared machine hits every column
        for env_id in ids:
            runs[env_id].append(_breakdown(env_id, args.num_envs, steps))
        cart.append(1e6 / _steps_per_second(cart_env, steps))
    med = {i: {k: statistics.median(r[k] for r in runs[i]) for k in (*PARTS, "unaccounted", "total")} for i in ids}
    cart_us = statistics.median(cart)
    labels = {"action_sampling": "the benchmark's random actions (`action_space.sample()`)",
              "kernel": "physics kernel (`kernel.step_unchecked`)",
              "finish_step": "observations, rewards, flags (`batch._finish_step`)",
              "road_sampling": "resets: drawing the new roads (`RoadSampler.sample`)",
              "reset_rest": "resets: road buffers, start states, first observations",
              "pre_roll_kernel": "resets: the pre-roll's kernel calls",
              "pre_roll_rest": "resets: the pre-roll's road samples and the rest of it",
              "rest": "the rest: action checks, info dicts, Python",
              "unaccounted": "the timers themselves and the loop",
              "total": "**whole step**"}
    rows = [f"| {labels[k]} | {med[ids[0]][k]:.1f} | {med[ids[1]][k]:.1f} |" for k in (*PARTS, "unaccounted", "total")]
    rows.append(f"| ratio to CartPole's vector step ({cart_us:.1f} µs) | **{cart_us / med[ids[0]]['total']:.2f}** | "
                f"**{cart_us / med[ids[1]]['total']:.2f}** |")
    budget = 2.0 * cart_us
    rows.append(f"| budget at the 0.5 target: 2 × CartPole's step = {budget:.1f} µs; the kernel and the pre-roll's "
                f"kernel alone | "
                f"{med[ids[0]]['kernel'] + med[ids[0]]['pre_roll_kernel']:.1f} | "
                f"{med[ids[1]]['kernel'] + med[ids[1]]['pre_roll_kernel']:.1f} |")
    head = (f"| part of a step of {args.num_envs} cars (µs per step, resets amortised; medians of {args.repeats} "
            f"× {steps} steps, alternated with CartPole's) | MRQuarterCar-v0 | MRQuarterCar-v1 |\n|---|---|---|\n")
    table = head + "\n".join(rows) + "\n"
    print(table)
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/bench_vector_step.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        Path(args.out).write_text(stamp(command.strip()) + table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
