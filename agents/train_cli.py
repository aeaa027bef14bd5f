"""Command line of ``train.py`` and ``mr-suspension train``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .training import ALGOS, ConfigError, train


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", required=True, help=f"one of {', '.join(ALGOS)}")
    p.add_argument("--config", help="zoo-style hyperparameter YAML (default configs/<algo>.yml)")
    p.add_argument("--timesteps", type=int, help="override n_timesteps")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-envs", type=int, help="override n_envs")
    p.add_argument("--run-dir", help="run folder (default runs/<algo>_seed<seed>)")
    p.add_argument("--resume", help="continue the run in this folder from its last checkpoint")
    p.add_argument("--force", action="store_true", help="replace an existing run folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    if args.algo not in ALGOS:
        print(f"train: error: unknown algorithm {args.algo!r}; choose one of {', '.join(ALGOS)}", file=sys.stderr)
        return 2
    for flag in ("timesteps", "n_envs"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            print(f"train: error: --{flag.replace('_', '-')} must be positive, got {value}", file=sys.stderr)
            return 2
    try:
        s = train(args.algo, args.config, args.timesteps, args.seed, args.n_envs, args.run_dir, args.resume,
                  args.force, progress_bar=not args.no_progress)  # fmt: skip
    except (ConfigError, FileExistsError, FileNotFoundError, ValueError) as exc:
        print(f"train: error: {exc}", file=sys.stderr)
        return 2
    best = s["best_validation_return"]
    state = "interrupted, checkpoint saved" if s["interrupted"] else "done"
    print(
        f"{args.algo}: {s['num_timesteps']} steps in {s['wall_seconds'] / 60:.1f} min ({state}); best validation "
        f"return {best if best is None else round(best, 1)} over {s['validation']['episodes']} roads → {s['run_dir']}"
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="train.py", description="Train PPO or SAC on MRQuarterCar-v0.")
    add_arguments(p)
    return run(p.parse_args(argv))
