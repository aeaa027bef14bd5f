"""BLAS on one thread for the planners' and fits' solver calls, measured side by side in one run.

numpy's and scipy's OpenBLAS use a thread per core even for the package's tiny linear algebra; on a
busy machine the caller then waits on descheduled helper threads (``mr_suspension_env.threads``).
Each repeat times the same work twice, back to back: with BLAS as loaded (``threads.BLAS_THREADS =
None``, what the package did before) and inside ``one_blas_thread`` (its default), and checks that both
give the same result:

1. the no-preview MPC the sensors-only students imitate (``PreviewMPC(horizon=25, road="scenarios",
   futures="principal")``, 8 futures, L-BFGS-B every step), ms per control step over the first second
   of the suite's class C road at 20 m/s (seed 9001);
2. the preview MPC the oracle starts from (``PreviewMPC()``: 50 steps of preview), the same episode;
3. a modified Bouc-Wen fit (``identify.fit``) to two shipped 1 A records.

``--load K`` runs K busy processes beside the measurement: a machine shared with a training run, as the
DAgger experts and sweeps run. Medians over ``--repeats``.

Run: ``.venv/bin/python benchmarks/bench_planner.py [--repeats N] [--load K] [--out FILE.md]`` (README:
``--out docs/results/bench_planner.md``, then ``--load 1 --out docs/results/bench_planner_busy.md``, then
``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import multiprocessing as mp
import os
import shlex
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from threadpoolctl import ThreadpoolController

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.mpc import PreviewMPC
from agents.oracle import scenario_config
from agents.rollout import run_episodes
from mr_suspension_env import threads
from mr_suspension_env.batch import road_from_spec
from mr_suspension_env.identify import fitting
from mr_suspension_env.identify.records import load_sine_test, shipped_records

SPEC = {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 9001}
DURATION = 1.0  # s of the episode planned over (100 control steps)


def _planner(**kwargs):
    """(ms per control step, the episode's return) of a fresh PreviewMPC(**kwargs) over the episode."""
    cfg = scenario_config(None, "v0", DURATION)
    mpc = PreviewMPC(**kwargs)
    ret = run_episodes(mpc, cfg, 1, 0, roads=[road_from_spec(SPEC, DURATION)])[0]
    return mpc.ms_per_step, float(ret[0])


def _fit():
    """(seconds, the fitted parameters) of a modified Bouc-Wen fit to two 1 A records."""
    records = [load_sine_test(p) for p in shipped_records() if p.stem in ("10mm1Hz1A", "5mm3Hz1A")]
    t0 = time.perf_counter()
    params = fitting.fit("modified_bouc_wen", records).params
    return time.perf_counter() - t0, params


WORK = (
    ("no-preview MPC, 8 principal-shape futures, H = 25 (the students' expert)", "ms a step",
     lambda: _planner(horizon=25, road="scenarios", futures="principal")),
    ("preview MPC, H = 50 (the oracle's start)", "ms a step", lambda: _planner()),
    ("modified Bouc-Wen fit, two 1 A records", "s", _fit),
)


def _same(a, b) -> str:
    """Whether two results agree: bit for bit, else their largest relative difference."""
    x = np.array(list(a.values()) if isinstance(a, dict) else [a], dtype=float)
    y = np.array(list(b.values()) if isinstance(b, dict) else [b], dtype=float)
    if np.array_equal(x, y):
        return "bit for bit"
    return f"to {np.max(np.abs(x - y) / np.maximum(np.abs(x), 1e-300)):.0e} relative"


def _busy(stop) -> None:
    while not stop.is_set():
        sum(range(10_000))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--load", type=int, default=0, help="busy processes beside the measurement")
    p.add_argument("--out", help="write the README table (Markdown) here")
    args = p.parse_args(argv)
    if args.repeats < 1 or args.load < 0:
        p.error(f"--repeats must be positive and --load non-negative, got {args.repeats} and {args.load}")
    loaded = ThreadpoolController().select(user_api="blas").info()
    n_loaded = max((lib["num_threads"] for lib in loaded), default=1)
    stop = mp.Event()
    workers = [mp.Process(target=_busy, args=(stop,), daemon=True) for _ in range(args.load)]
    for w in workers:
        w.start()
    rows = []
    try:
        for label, unit, work in WORK:
            work()  # warm-up: JIT caches, the road's futures
            before, after, same = [], [], []
            for _ in range(args.repeats):
                threads.BLAS_THREADS = None
                t_before, r_before = work()
                threads.BLAS_THREADS = 1
                t_after, r_after = work()
                before.append(t_before)
                after.append(t_after)
                same.append(_same(r_before, r_after))
            b, a = statistics.median(before), statistics.median(after)
            print(f"{label}: {b:.3g} → {a:.3g} {unit}, ×{b / a:.2f}; results {', '.join(set(same))}",
                  flush=True)
            agree = ", ".join(sorted(set(same)))
            rows.append(f"| {label} | {b:.3g} {unit} | {a:.3g} {unit} | **{b / a:.2f}** | {agree} |")
    finally:
        stop.set()
        for w in workers:
            w.join()
    if args.out:
        cmd = "benchmarks/bench_planner.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        Path(args.out).write_text(
            f"_Made by `.venv/bin/python {cmd.strip()}` on {dt.date.today().isoformat()}, {os.cpu_count()} cores, "
            f"{args.load} busy process(es) beside; medians of {args.repeats} repeats, each timing both back to "
            "back._\n\n"
            f"| solver work | BLAS as loaded ({n_loaded} threads) | one BLAS thread | speed-up | same result |\n"
            "|---|---|---|---|---|\n" + "\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
