"""Mean reward terms of the passive car and constant voltages on the training-road distribution.

The default reward weights (``config.DEFAULT_REWARD_WEIGHTS``) were chosen from this table so that
the passive car's three weighted terms are about equal and the best constant voltage is neither 0 V
nor 2 V. Run: ``.venv/bin/python benchmarks/reward_terms.py [--cars 128] [--seed 12345]``
"""

from __future__ import annotations

import argparse

import numpy as np

from mr_suspension_env.config import DEFAULT_REWARD_WEIGHTS
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cars", type=int, default=128, help="episodes (one per car, 10 s each)")
    parser.add_argument("--seed", type=int, default=12345)
    args = parser.parse_args()
    w = np.array([DEFAULT_REWARD_WEIGHTS[k] for k in ("acc", "sws", "dtl")])
    print(f"weights acc/sws/dtl = {w.tolist()}; {args.cars} training-road episodes of 1000 steps, seed {args.seed}")
    print(f"{'policy':>8} | mean (a/a_ref)² | mean (SWS/lim)² | mean (DTL/load)² | weighted sum per step")
    cases = [("passive", {"damper": "passive"}, 0.0)] + [(f"{v:g} V", {}, v) for v in (0.0, 0.25, 0.5, 0.75, 1.0, 2.0)]
    for name, cfg, v in cases:
        venv = MRQuarterCarVectorEnv(args.cars, config=cfg, max_episode_steps=1000)
        venv.reset(seed=args.seed)
        total = np.zeros(3)
        for _ in range(1000):
            info = venv.step(np.full((args.cars, 1), v))[4]
            t = info["reward_terms"]
            total += [t["acc"].mean(), t["sws"].mean(), t["dtl"].mean()]
        mean = total / 1000
        print(f"{name:>8} | {mean[0]:15.4f} | {mean[1]:15.4f} | {mean[2]:16.4f} | {w @ mean:8.3f}")


if __name__ == "__main__":
    main()
