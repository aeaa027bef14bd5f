"""Command line of ``mr-suspension oracle``: the clairvoyant optimum of one benchmark episode."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from mr_suspension_env.quarter_car import MODELS
from mr_suspension_env.simulate import SimulationDiverged

from .evaluate_cli import _env_config
from .oracle import DEFAULT_STARTS, START_NAMES, OracleError, default_cache_dir, solve_scenario
from .suite import DEFAULT_SUITE, EvaluationError, load_suite


def main(argv: Sequence[str] | None = None, prog: str = "mr-suspension oracle") -> int:
    p = argparse.ArgumentParser(prog=prog, description="The best open-loop commands of one benchmark episode, "
                                "knowing the whole road (an upper bound for every controller; not causal).")
    p.add_argument("--scenario", required=True, help="a scenario of the suite, e.g. iso-C-20")
    p.add_argument("--seed", type=int, help="evaluation seed (default: the suite's first)")
    p.add_argument("--suite", default=str(DEFAULT_SUITE), help="suite YAML (default configs/eval.yml)")
    p.add_argument("--model", choices=MODELS, default="v0", help="MRQuarterCar-v0 (default) or -v1")
    p.add_argument("--env-config", help="env settings, a YAML/JSON mapping or a file holding one")
    p.add_argument("--starts", nargs="+", default=list(DEFAULT_STARTS), choices=START_NAMES,
                   help=f"start sequences (default: {' '.join(DEFAULT_STARTS)})")
    p.add_argument("--maxiter", type=int, default=2000, help="L-BFGS-B iterations per start (default 2000)")
    p.add_argument("--cache", default=str(default_cache_dir()), help="cache folder ('none': no cache)")
    p.add_argument("--out", help="write the result (return, commands, starts) to this JSON file (must not exist)")
    args = p.parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        if args.out and Path(args.out).exists():
            raise EvaluationError(f"--out {args.out} exists; choose another name or remove it")
        suite = load_suite(args.suite, [args.scenario])
        seeds = suite.seeds if args.seed is None else (args.seed,)
        if args.seed is not None and args.seed < 0:
            raise EvaluationError(f"--seed must be a non-negative integer, got {args.seed}")
        (_, seed, spec), *_ = type(suite)(suite.scenarios, seeds, suite.duration).road_specs([args.scenario])
        cache = None if args.cache.lower() == "none" else args.cache
        res, hit = solve_scenario(spec, _env_config(args.env_config), args.model, suite.duration, args.starts,
                                  args.maxiter, cache)
    except (EvaluationError, OracleError) as exc:
        print(f"oracle: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # an unwritable cache folder, a vanished suite file
        print(f"oracle: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"oracle: simulation failed: {exc}", file=sys.stderr)
        return 1
    how = "cached" if hit else f"{res.seconds:.1f} s of optimisation, {res.iterations} iterations"
    print(f"{args.scenario} seed {seed} (MRQuarterCar-{args.model}): oracle return {res.ret:.6g} from the "
          f"{res.start} start ({how})")
    for name, r in res.reached.items():
        print(f"  from {name}: {r:.6g}")
    if args.out:
        Path(args.out).write_text(json.dumps({"scenario": args.scenario, "seed": seed, "model": args.model,
                                              "road": spec, "return": res.ret, "start": res.start,
                                              "reached": res.reached, "volts": res.volts.tolist()}, indent=1))
        print(f"wrote {args.out}")
    return 0
