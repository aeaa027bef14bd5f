"""Command line of ``evaluate.py`` and ``mr-suspension evaluate``."""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path

from mr_suspension_env.quarter_car import MODELS

from .evaluation import DEFAULT_SUITE, EvaluationError, evaluate
from .road_futures import FUTURES


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policies", nargs="*", help="baseline names, run folders and/or seed-set folders (default: "
                   "all baselines and the newest run of each algorithm under runs/)")
    p.add_argument("--suite", default=str(DEFAULT_SUITE), help="suite YAML (default configs/eval.yml)")
    p.add_argument("--scenarios", nargs="*", help="subset of the suite's scenarios")
    p.add_argument("--seeds", type=int, help="use the first N evaluation seeds of the suite")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--env-config", help="env settings for every policy, a YAML/JSON mapping or a file holding one, "
                   "e.g. '{mr_damper: measured}' (the fitted real damper)")
    p.add_argument("--model", choices=MODELS, default="v0", help="the car: v0 (MRQuarterCar-v0, the paper's; "
                   "default) or v1 (MRQuarterCar-v1: tire lift-off, stops, a pre-roll start)")
    p.add_argument("--mpc-horizon", type=int, default=50, help="the preview MPC's horizon in control steps "
                   "(policy 'mpc'; default 50 = 0.5 s at 100 Hz)")
    p.add_argument("--mpc-replan", type=int, default=1, help="the preview MPC re-plans every N steps (default 1)")
    p.add_argument("--mpc-maxiter", type=int, default=20, help="L-BFGS-B iterations per MPC plan (default 20)")
    p.add_argument("--mpc-road", choices=("preview", "hold", "scenarios"), default="preview", help="the road the "
                   "MPC plans over: the road ahead (default), its present height held (no preview; row "
                   "mpc-H<n>-hold) or sampled futures of an ISO 8608 road (no preview; row mpc-H<n>-scenarios<N>)")
    p.add_argument("--mpc-scenarios", type=int, default=8, help="with --mpc-road scenarios: the futures planned "
                   "over (default 8)")
    p.add_argument("--mpc-tree", action="store_true", help="with --mpc-road scenarios: a tail of commands per "
                   "future after one first command, instead of one plan for all")
    p.add_argument("--mpc-futures", choices=FUTURES, default="sampled", help="with --mpc-road scenarios: the "
                   "futures as random windows of other roads (default), the road increments' principal shapes "
                   "(row mpc-H<n>-scenarios<N>-principal) or those given the road's last 100 ms "
                   "(conditioned; row ...-conditioned)")
    p.add_argument("--mpc-past-stride", type=int, default=1, help="with --mpc-futures conditioned: condition on "
                   "every N-th road height of the last 100 ms only (4: the control steps'; row ...-conditioned4)")
    p.add_argument("--oracle-cache", default="default", help="folder of the oracle's cached optima (policy "
                   "'oracle'; default $MR_SUSPENSION_CACHE/oracle or ~/.cache/mr-suspension-env/oracle); "
                   "'none': no cache")
    p.add_argument("--workers", type=int, default=1, help="processes solving the oracle's episodes (default 1)")
    p.add_argument("--force", action="store_true", help="replace an existing output folder")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--env-id", choices=("MRHalfCar-v0", "MRFullCar-v0"), help="benchmark on a multi-corner task "
                   "instead (agents.vehicle_bench: its laws, tuned in configs/vehicle_baselines.yml, and the run "
                   "folders or seed sets in --policies, on the task's own suite); writes OUT/report.md")


def _env_config(text: str | None) -> dict | None:
    """``--env-config``: a file holding a YAML mapping, or the mapping itself."""
    import yaml

    if text is None:
        return None
    path = Path(text)
    try:
        data = yaml.safe_load(path.read_text() if path.is_file() else text)
    except yaml.YAMLError as exc:
        raise EvaluationError(f"--env-config is not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise EvaluationError(f"--env-config must be a mapping of env settings, got {data!r}")
    return data


def run(args: argparse.Namespace, command: str | None = None) -> int:
    """``command``: the command line to record in the report (default: this process's)."""
    command = command or "evaluate.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    if args.env_id is not None:
        return _run_vehicle(args, command)
    try:
        env_config = _env_config(args.env_config)
        if args.workers < 1:
            raise EvaluationError(f"--workers must be a positive integer, got {args.workers}")
        mpc = {"horizon": args.mpc_horizon, "replan": args.mpc_replan, "maxiter": args.mpc_maxiter,
               "road": args.mpc_road, "scenarios": args.mpc_scenarios, "recourse": args.mpc_tree,
               "futures": args.mpc_futures, "past_stride": args.mpc_past_stride}
        cache = None if args.oracle_cache.lower() == "none" else args.oracle_cache
        out = evaluate(args.policies, args.suite, args.seeds, args.out, args.scenarios, args.force, command,
                       progress=not args.no_progress, env_config=env_config, model=args.model, mpc=mpc,
                       oracle_cache=cache, workers=args.workers)
    except (EvaluationError, FileExistsError, ValueError) as exc:
        print(f"evaluate: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # an unwritable output folder, a vanished file
        print(f"evaluate: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}/report.md, metrics.csv, metrics.json and plots")
    return 0


def _run_vehicle(args: argparse.Namespace, command: str) -> int:
    """``--env-id MRHalfCar-v0|MRFullCar-v0``: the multi-corner benchmark (``agents.vehicle_bench``)."""
    from mr_suspension_env.outputs import OutputError, staged_folder

    from . import vehicle_bench

    names = args.policies or list(vehicle_bench.LAWS)
    try:
        params = vehicle_bench.tuned_params(args.env_id)
        for name in names:
            vehicle_bench.policy_for(args.env_id, name, params.get(name))  # a bad name fails before any work
        result = vehicle_bench.evaluate(args.env_id, params, names)
        with staged_folder(args.out, args.force) as tmp:
            (tmp / "report.md").write_text(vehicle_bench.markdown(args.env_id, result, params, command))
    except (EvaluationError, FileNotFoundError, OutputError, ValueError) as exc:
        print(f"evaluate: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}/report.md")
    return 0


def main(argv: Sequence[str] | None = None, prog: str = "evaluate.py") -> int:
    p = argparse.ArgumentParser(prog=prog, description="Benchmark policies on MRQuarterCar-v0 (or -v1: --model).")
    add_arguments(p)
    argv = list(sys.argv[1:] if argv is None else argv)
    return run(p.parse_args(argv), " ".join([prog, *(shlex.quote(a) for a in argv)]))
