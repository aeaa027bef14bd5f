"""Which corners' sensors a half- or full-car residual model leans on: per damper, the share of its
correction's mean |∂output/∂input| (``ResidualModel.input_sensitivity``, standardised inputs) that falls
on each corner's six sensors, over episodes driven by the model on training-sampler roads.

    .venv/bin/python scripts/residual_inputs.py models/best_MRHalfCar-v0 [--cars 64 --seed 9000]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main(argv: list[str] | None = None) -> int:
    from agents.policies import TrainedPolicy
    from agents.training import VEHICLE_TASKS, vector_env_class
    from agents.vehicle_laws import corner_columns

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path, help="a residual run folder of MRHalfCar-v0 or MRFullCar-v0 (e.g. models/...)")
    p.add_argument("--cars", type=int, default=64, help="episodes (one per car)")
    p.add_argument("--seed", type=int, default=9000, help="the first car's road seed")
    args = p.parse_args(argv)
    try:
        info = json.loads((args.run / "run_info.json").read_text())
    except (OSError, ValueError) as exc:
        p.error(f"{args.run}: not a run folder ({exc})")
    if info.get("algo") != "residual" or info.get("env_id") not in VEHICLE_TASKS:
        p.error(f"{args.run}: not a residual run of {' or '.join(VEHICLE_TASKS)}")
    if args.cars < 1:
        p.error(f"--cars must be at least 1, got {args.cars}")
    venv = vector_env_class(info["env_id"])(args.cars, config=info["hyperparameters"].get("env_config", {}))
    policy = TrainedPolicy(args.run, venv.single_observation_space.shape[0])
    obs, _ = venv.reset(seed=args.seed)
    seen = []
    for _ in range(venv.max_episode_steps):
        seen.append(obs.copy())
        obs, *_ = venv.step(policy.predict(obs)[0])
    venv.close()
    sens = policy.model.input_sensitivity(np.concatenate(seen))
    corners = venv.batch.vehicle.params.corner_names
    cols = dict(zip(corners, corner_columns(venv.observation_names, corners), strict=True))
    print(f"{args.run} on {info['env_id']}, {args.cars} episodes from seed {args.seed}: share of each damper's "
          "input sensitivity by corner")
    print("| damper | " + " | ".join(corners) + " |")
    print("|---|" + "---|" * len(corners))
    for a, c in enumerate(corners):
        total = sens[a].sum()  # zero for a model whose output weights are zero (the law itself)
        shares = [f"{100.0 * sens[a, cols[k]].sum() / total:.1f} %" if total > 0 else "–" for k in corners]
        print(f"| {c} | " + " | ".join(shares) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
