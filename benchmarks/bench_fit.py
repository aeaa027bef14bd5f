"""Time to fit each model to one measured record (the shipped 10 mm, 1 Hz, 1 A test), median of repeats;
then the modified Bouc-Wen model with n free (its z integrated, not mapped) beside n = 2.

Run: ``.venv/bin/python benchmarks/bench_fit.py [--repeats 3]``
"""

from __future__ import annotations

import argparse
import statistics
import time

from mr_suspension_env.identify import DATA_DIR, FITTABLE, fit, load_sine_test


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rec = load_sine_test(DATA_DIR / "10mm1Hz1A.txt")
    fit("modified_bouc_wen", [rec], starts=1, max_nfev=2)  # JIT warm-up
    print(f"one record ({rec.t.size} samples), 3 seeded starts per fit")
    for name in FITTABLE:
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            result = fit(name, [rec], seed=0)
            times.append(time.perf_counter() - t0)
        print(f"  {name:28s} {statistics.median(times):6.2f} s   NRMSE {result.nrmse[0]:.4f}")
    fit("modified_bouc_wen", [rec], starts=1, max_nfev=2, free_n=True)  # JIT warm-up of the general map
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        result = fit("modified_bouc_wen", [rec], seed=0, free_n=True)
        times.append(time.perf_counter() - t0)
    label = f"modified_bouc_wen, n free ({result.params['n']:.2f})"
    print(f"  {label:28s} {statistics.median(times):6.2f} s   NRMSE {result.nrmse[0]:.4f}")


if __name__ == "__main__":
    main()
