"""Mean reward terms of the passive car and constant voltages on the training-road distribution.

The default reward weights (``config.DEFAULT_REWARD_WEIGHTS``) were chosen from this table so that
the passive car's three weighted terms are about equal and the best constant voltage is neither 0 V
nor 2 V. Run: ``.venv/bin/python benchmarks/reward_terms.py [--cars 128] [--seed 12345] [--out FILE.md]``
(README's table: ``--out docs/results/reward_terms.md``, then ``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np

from mr_suspension_env.config import DEFAULT_REWARD_WEIGHTS
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cars", type=int, default=128, help="episodes (one per car, 10 s each)")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--out", help="also write the table as Markdown (with the command and date) to this file")
    args = parser.parse_args()
    w = np.array([DEFAULT_REWARD_WEIGHTS[k] for k in ("acc", "sws", "dtl")])
    print(f"weights acc/sws/dtl = {w.tolist()}; {args.cars} training-road episodes of 10 s, seed {args.seed}")
    print(f"{'policy':>8} | mean (a/a_ref)² | mean (SWS/lim)² | mean (DTL/load)² | weighted sum per step")
    cases = [("passive", {"damper": "passive"}, 0.0)] + [(f"{v:g} V", {}, v) for v in (0.0, 0.25, 0.5, 0.75, 1.0, 2.0)]
    rows = []
    for name, cfg, v in cases:
        venv = MRQuarterCarVectorEnv(args.cars, config=cfg)
        venv.reset(seed=args.seed)
        steps = venv.max_episode_steps
        total = np.zeros(3)
        for _ in range(steps):
            info = venv.step(np.full((args.cars, 1), v))[4]
            t = info["reward_terms"]
            total += [t["acc"].mean(), t["sws"].mean(), t["dtl"].mean()]
        mean = total / steps
        print(f"{name:>8} | {mean[0]:15.4f} | {mean[1]:15.4f} | {mean[2]:16.4f} | {w @ mean:8.3f}")
        label = "passive" if name == "passive" else f"MR {name}"
        rows.append(f"| {label} | {mean[0]:.3g} | {mean[1]:.3g} | {mean[2]:.3g} | {w @ mean:.2f} |")
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/reward_terms.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        head = (f"| policy on training roads ({args.cars} episodes) | mean (a_B/a_ref)² | mean (SWS/0.08 m)² | "
                "mean (DTL/load)² | weighted cost per step |\n|---|---|---|---|---|\n")
        Path(args.out).write_text(stamp(command.strip()) + head + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
