"""Mean reward terms of the passive car and constant voltages on the training-road distribution.

The default reward weights (``contract.REWARD_TERMS``) were chosen from this table so that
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

from mr_suspension_env.contract import REWARD_TERMS
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv, step_values


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cars", type=int, default=128, help="episodes (one per car, 10 s each)")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--out", help="also write the table as Markdown (with the command and date) to this file")
    args = parser.parse_args()
    names = [t.name for t in REWARD_TERMS]
    w = np.array([t.default_weight for t in REWARD_TERMS])
    print(f"weights {'/'.join(names)} = {w.tolist()}; {args.cars} training-road episodes of 10 s, seed {args.seed}")
    print(f"{'policy':>8} | " + " | ".join(f"{t.formula:>22}" for t in REWARD_TERMS) + " | weighted sum per step")
    cases = [("passive", {"damper": "passive"}, 0.0)] + [(f"{v:g} V", {}, v) for v in (0.0, 0.25, 0.5, 0.75, 1.0, 2.0)]
    rows = []
    for name, cfg, v in cases:
        venv = MRQuarterCarVectorEnv(args.cars, config=cfg)
        venv.reset(seed=args.seed)
        steps = venv.max_episode_steps
        total = np.zeros(len(names))
        for _ in range(steps):
            info = venv.step(np.full((args.cars, 1), v))[4]
            total += [step_values(info, "reward_terms", k).mean() for k in names]  # the last step's too
        mean = total / steps
        print(f"{name:>8} | " + " | ".join(f"{x:22.4f}" for x in mean) + f" | {w @ mean:8.3f}")
        label = "passive" if name == "passive" else f"MR {name}"
        rows.append(f"| {label} | " + " | ".join(f"{x:.3g}" for x in mean) + f" | {w @ mean:.2f} |")
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/reward_terms.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        head = (f"| policy on training roads ({args.cars} episodes) | "
                + " | ".join(f"mean {t.formula}" for t in REWARD_TERMS)
                + " | weighted cost per step |\n|---|" + "---|" * (len(names) + 1) + "\n")
        Path(args.out).write_text(stamp(command.strip()) + head + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
