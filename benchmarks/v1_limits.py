"""What MRQuarterCar-v1's limits change, on the training-road distribution, v0 and v1 side by side.

For the passive car and constant 0 V and 2 V over the same training-road episodes (one per car, 10 s
each): the share of time the tire is off the road (v1) or pulling, in tension beyond the static load,
a state no real car has (v0's two-sided tire: its ``airborne`` flag), the share of time past the stops'
±0.08 m (v1: on the stops; v0: travel the car does not have), the largest travel, and the mean
return per episode.

Run: ``.venv/bin/python benchmarks/v1_limits.py [--cars 128] [--seed 12345] [--out FILE.md]`` (README's
table: ``--out docs/results/v1_limits.md``, then ``scripts/results.py splice``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np

from mr_suspension_env.params import SWS_LIMIT
from mr_suspension_env.vector_env import MRQuarterCarV1VectorEnv, MRQuarterCarVectorEnv, step_values


def run(env_cls, cars: int, seed: int, damper: str, volts: float) -> dict[str, float]:
    venv = env_cls(cars, config={"damper": damper})
    venv.reset(seed=seed)
    steps = venv.max_episode_steps
    airborne = past = 0.0
    travel = ret = 0.0
    for _ in range(steps):
        _, reward, _, _, info = venv.step(np.full((cars, 1), volts, np.float32))
        sws = step_values(info, "sws")  # the last step's: info then holds the autoreset's start
        airborne += step_values(info, "airborne").mean()
        past += (np.abs(sws) > SWS_LIMIT).mean()
        travel = max(travel, float(np.abs(sws).max()))
        ret += reward.mean()
    venv.close()
    return {"airborne": airborne / steps, "past": past / steps, "travel": travel, "return": ret}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cars", type=int, default=128, help="episodes (one per car, 10 s each)")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--out", help="also write the table as Markdown (with the command and date) to this file")
    args = parser.parse_args()
    rows = []
    for label, damper, volts in (("passive", "passive", 0.0), ("MR 0 V", "mr", 0.0), ("MR 2 V", "mr", 2.0)):
        v0 = run(MRQuarterCarVectorEnv, args.cars, args.seed, damper, volts)
        v1 = run(MRQuarterCarV1VectorEnv, args.cars, args.seed, damper, volts)
        for version, r in (("v0", v0), ("v1", v1)):
            print(f"{label:8s} {version}: tire pulling or lifted {100 * r['airborne']:.2f} %, past ±{SWS_LIMIT} m "
                  f"{100 * r['past']:.2f} %, travel {1e3 * r['travel']:.0f} mm, return {r['return']:.0f}")
        rows.append(f"| {label} | {100 * v0['airborne']:.2f} % / {100 * v1['airborne']:.2f} % | "
                    f"{100 * v0['past']:.2f} % / {100 * v1['past']:.2f} % | {1e3 * v0['travel']:.0f} / "
                    f"{1e3 * v1['travel']:.0f} mm | {v0['return']:.0f} / {v1['return']:.0f} |")
    if args.out:
        from mr_suspension_env.outputs import stamp

        command = "python benchmarks/v1_limits.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        head = (f"| policy, {args.cars} training-road episodes (v0 / v1) | tire pulling (v0) / airborne (v1) | "
                f"time past ±{SWS_LIMIT:g} m (v1: on the stops) | largest travel | mean return |\n"
                "|---|---|---|---|---|\n")
        Path(args.out).write_text(stamp(command.strip()) + head + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
