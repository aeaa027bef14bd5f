"""Command line of ``train.py`` and ``mr-suspension train``: one run, a seed set, or a sweep."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .training import ALGOS, ENV_ID, ENV_IDS, ConfigError, train


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", required=True, help=f"one of {', '.join(ALGOS)}")
    p.add_argument("--config", help="zoo-style hyperparameter YAML (default configs/<algo>.yml)")
    p.add_argument("--timesteps", type=int, help="override n_timesteps (with --sweep: each trial's budget)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--env-id", default=ENV_ID, choices=ENV_IDS, help=f"the task, its section of the config "
                   f"(default {ENV_ID}, the only one of --sweep; --resume keeps the run's own)")
    p.add_argument("--n-envs", type=int, help="override n_envs")
    p.add_argument("--run-dir", help="run folder (default runs/<algo>_seed<seed>, runs/<algo>_seeds with --seeds, "
                   "runs/sweep_<algo> with --sweep)")
    p.add_argument("--resume", help="continue the run in this folder from its last checkpoint")
    p.add_argument("--force", action="store_true", help="replace an existing run folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("several seeds")
    g.add_argument("--seeds", type=int, nargs="+", metavar="S", help="train once per seed, each in <run-dir>/seed_<S>")
    g.add_argument("--workers", type=int, default=1, help="seeds trained at once, one process each (default 1)")
    g = p.add_argument_group("hyperparameter sweep (Optuna)")
    g.add_argument("--sweep", action="store_true", help="run trials of an Optuna study instead of one training run")
    g.add_argument("--n-trials", type=int, default=20, help="stop when the study holds this many finished trials")
    g.add_argument("--storage", help="SQLAlchemy URL of the study database, shared by every worker (default: "
                   "sqlite:///<run-dir>/study.db); e.g. postgresql://user:password@host:5432/optuna")
    g.add_argument("--study-name", help="default <algo>-sweep")
    g.add_argument("--sampler", default="tpe", help="tpe (default) or random")
    g.add_argument("--pruner", default="median", help="median (default) or none")
    g.add_argument("--search", help="search-space YAML (default configs/search_<algo>.yml)")
    g.add_argument("--heartbeat", type=int, default=60, help="seconds between a worker's heartbeats; a trial "
                   "silent for twice this is marked failed and retried (default 60)")


NOT_RESUMABLE = ("dagger", "residual")  # trained by loops of their own, without SB3's checkpoints


def _error(message: str) -> int:
    print(f"train: error: {message}", file=sys.stderr)
    return 2


def _check(args: argparse.Namespace) -> str | None:
    if args.algo not in ALGOS:
        return f"unknown algorithm {args.algo!r}; choose one of {', '.join(ALGOS)}"
    for flag in ("timesteps", "n_envs"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            return f"--{flag.replace('_', '-')} must be positive, got {value}"
    if args.sweep and (args.seeds or args.resume):
        return "--sweep cannot be combined with " + ("--seeds" if args.seeds else "--resume")
    if args.seeds and args.resume:
        return "--seeds cannot be combined with --resume (resume each seed's folder on its own)"
    if args.env_id != ENV_ID and args.sweep:
        return f"--env-id {args.env_id}: sweeps train on {ENV_ID} only (so far)"
    if args.algo in ("dagger", "residual") and args.sweep:
        return f"--sweep tunes ppo or sac; {args.algo} has no search space"
    if args.workers < 1:
        return f"--workers must be positive, got {args.workers}"
    if args.workers > 1 and not args.seeds:
        return "--workers needs --seeds (for a sweep, start one train.py --sweep per worker)"
    if not args.sweep:
        given = [f for f in ("storage", "study_name", "search") if getattr(args, f) is not None]
        if given:
            return f"--{given[0].replace('_', '-')} needs --sweep"
    return None


def _run_sweep(args: argparse.Namespace) -> int:
    from .sweep import SweepError, sweep

    try:
        s = sweep(args.algo, args.n_trials, storage=args.storage, study_name=args.study_name, sampler=args.sampler,
                  pruner=args.pruner, seed=args.seed, run_dir=args.run_dir, config_path=args.config,
                  search_path=args.search, heartbeat=args.heartbeat, n_envs=args.n_envs, timesteps=args.timesteps)
    except (SweepError, ConfigError, FileExistsError) as exc:
        return _error(str(exc))
    except KeyboardInterrupt:
        print("train: sweep interrupted; the study keeps its finished trials (the one under way is marked failed)",
              file=sys.stderr)
        return 130
    states = ", ".join(f"{n} {k.lower()}" for k, n in sorted(s["states"].items()))
    if s["best_config"]:
        print(f"study {s['study']}: {states}; best trial {s['best_trial']} (validation return "
              f"{s['best_value']:.1f}) → {s['best_config']}")
    else:
        print(f"study {s['study']}: {states}; no trial completed yet, so no best config")
    return 0


def _run_seeds(args: argparse.Namespace) -> int:
    from .multi_seed import train_seeds

    try:
        s = train_seeds(args.algo, args.seeds, workers=args.workers, config_path=args.config, timesteps=args.timesteps,
                        n_envs=args.n_envs, set_dir=args.run_dir, force=args.force, env_id=args.env_id)
    except (ConfigError, FileExistsError, ValueError) as exc:
        return _error(str(exc))
    except KeyboardInterrupt:  # in the parent of --workers K processes, which stop at their next step
        print("train: interrupted", file=sys.stderr)
        return 130
    print(f"{len(s['results'])} of {len(args.seeds)} seeds trained → {s['set_dir']} (evaluate.py --policies "
          f"{s['set_dir']} reports their spread)")
    if s["interrupted"]:
        print("train: interrupted", file=sys.stderr)
        return 130
    return 1 if s["errors"] else 0


def run(args: argparse.Namespace) -> int:
    problem = _check(args)
    if problem:
        return _error(problem)
    if args.sweep:
        return _run_sweep(args)
    if args.seeds:
        return _run_seeds(args)
    try:
        s = train(args.algo, config_path=args.config, timesteps=args.timesteps, seed=args.seed, n_envs=args.n_envs,
                  run_dir=args.run_dir, resume=args.resume, force=args.force, progress_bar=not args.no_progress,
                  env_id=args.env_id)
    except (ConfigError, FileExistsError, FileNotFoundError, ValueError) as exc:
        return _error(str(exc))
    except OSError as exc:  # an unwritable run folder, a full disk
        return _error(f"{exc.filename or ''}: {exc.strerror or exc}")
    except KeyboardInterrupt:  # a second Ctrl-C, or one before training began
        print("train: interrupted", file=sys.stderr)
        return 130
    best = s["best_validation_return"]
    resumable = args.algo not in NOT_RESUMABLE
    state = ("interrupted, checkpoint saved" if resumable else "interrupted") if s["interrupted"] else "done"
    print(
        f"{args.algo}: {s['num_timesteps']} steps in {s['wall_seconds'] / 60:.1f} min ({state}); best validation "
        f"return {best if best is None else round(best, 1)} over {s['validation']['episodes']} roads → {s['run_dir']}"
    )
    if s["interrupted"]:  # the shell's code for Ctrl-C, so scripts see the run did not finish
        if resumable:
            print(f"train: interrupted; continue with --resume {s['run_dir']}", file=sys.stderr)
        else:
            print(f"train: interrupted; the best model so far is in {s['run_dir']} ({args.algo} runs cannot be "
                  "resumed: train again for the whole budget)", file=sys.stderr)
        return 130
    return 0


def main(argv: Sequence[str] | None = None, prog: str = "train.py") -> int:
    p = argparse.ArgumentParser(prog=prog, description="Train PPO, SAC or DAgger (imitation of the preview MPC) on "
                                "a task (MRQuarterCar-v0 by default).")
    add_arguments(p)
    return run(p.parse_args(argv))
