"""The benchmark: every policy on one suite of roads, metrics per episode, then the report and plots.

Every policy runs through the native vector env (one car per scenario × seed), with the env's default
reward, so all see the same physics; the metrics come from ``mr_suspension_env.metrics``. The parts:
``suite`` (the roads), ``policies`` (names to policies), this module (running), ``report`` and
``report_plots`` (the outputs).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mr_suspension_env.config import default_config, merge_config
from mr_suspension_env.metrics import episode_metrics
from mr_suspension_env.outputs import check_output_folder, staged_folder
from mr_suspension_env.params import MRDamperParams, VehicleParams

from .baselines import env_config_for, make_controller
from .policies import ORACLE_NAME, SeedSet, TrainedPolicy, newest_runs, resolve_policies
from .report import GAP_METRIC, REPORT_METRICS, summarise, write_report
from .report_plots import write_plots
from .rollout import run_episodes
from .suite import DEFAULT_SUITE, ISO_PREFIX, EvaluationError, Suite, load_suite

__all__ = ["DEFAULT_SUITE", "REPORT_METRICS", "EvaluationError", "SeedSet", "Suite", "TrainedPolicy",
           "add_gap_closed", "constant_voltage_curve", "evaluate", "load_suite", "newest_runs", "oracle_commands",
           "resolve_policies", "run_policy", "summarise"]

CHANNELS = ("a_body", "sws", "dtl", "damper_force", "sws_rate", "voltage", "airborne", "stop_force")


def run_policy(policy: Any, env_config: Mapping[str, Any], suite: Suite,
               model: str = "v0") -> tuple[list[dict[str, Any]], dict]:
    """Episodes of one policy on every scenario × seed of ``MRQuarterCar-<model>``: metric rows and the
    time histories."""
    episodes = suite.road_specs()
    n = len(episodes)
    cfg = merge_config(default_config(model), {**env_config, "episode_duration": suite.duration})
    returns, hist = run_episodes(policy, cfg, n, 0, None, [spec for _, _, spec in episodes], CHANNELS)
    fs = float(cfg["control_frequency"])  # the policy's env, not the default one
    load = VehicleParams(**cfg["vehicle"]).static_tire_load
    rows = []
    for i, (scenario, seed, _) in enumerate(episodes):
        m = episode_metrics(hist["a_body"][i], hist["sws"][i], hist["dtl"][i], hist["voltage"][i],
                            hist["damper_force"][i], hist["sws_rate"][i], fs, load,
                            airborne=hist["airborne"][i], stop_force=hist["stop_force"][i])
        rows.append({"scenario": scenario, "seed": seed, "return": float(returns[i]), **m})
    return rows, {"episodes": episodes, "control_frequency": fs, **hist}


def constant_voltage_curve(suite: Suite, env_config: Mapping[str, Any] | None = None, points: int = 9,
                           model: str = "v0") -> list[dict]:
    """Mean a_w and RMS DTL ratio over the ISO scenarios along the constant-command family, over the
    damper's command range (Table 1's: 0–2 V)."""
    iso = Suite({k: v for k, v in suite.scenarios.items() if k.startswith(ISO_PREFIX)}, suite.seeds, suite.duration)
    damper = MRDamperParams(**merge_config(default_config(model), env_config)["mr_damper"])
    curve = []
    for v in np.linspace(damper.v_min, damper.v_max, points):
        c = make_controller("constant", voltage=float(v), v_max=damper.v_max)
        rows, _ = run_policy(c, env_config_for(c, env_config), iso, model)
        curve.append({"voltage": float(v), "acc_aw": float(np.mean([r["acc_aw"] for r in rows])),
                      "dtl_rms_ratio": float(np.mean([r["dtl_rms_ratio"] for r in rows]))})
    return curve


def oracle_commands(suite: Suite, env_config: Mapping[str, Any], model: str, cache_dir: str | Path | None,
                    workers: int = 1, progress: bool = False) -> tuple[np.ndarray, list[Any]]:
    """The oracle's commands (episodes × steps) for every episode of ``suite.road_specs()`` and its
    results, solved ``workers`` at a time (processes) or read from ``cache_dir``. Not replayed here:
    :func:`evaluate` replays them all through :func:`run_policy` and compares."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    from tqdm import tqdm

    from .oracle import solve_scenario

    specs = [spec for _, _, spec in suite.road_specs()]
    # a road without a seed (harmonic, step, bump) is the same episode under every evaluation seed: once
    unique = list({json.dumps(spec, sort_keys=True): spec for spec in specs}.values())
    args = [(spec, dict(env_config), model, suite.duration) for spec in unique]
    kw = {"cache_dir": cache_dir, "replay": False}
    bar = tqdm(total=len(unique), desc="oracle", disable=not progress)
    solved = []
    if workers > 1 and len(unique) > 1:
        # spawn: numba's thread pool does not survive a fork
        with ProcessPoolExecutor(min(workers, len(unique)), mp_context=get_context("spawn")) as pool:
            for f in [pool.submit(solve_scenario, *a, **kw) for a in args]:
                solved.append(f.result()[0])
                bar.update()
    else:
        for a in args:
            solved.append(solve_scenario(*a, **kw)[0])
            bar.update()
    bar.close()
    by_spec = {json.dumps(spec, sort_keys=True): r for spec, r in zip(unique, solved, strict=True)}
    results = [by_spec[json.dumps(spec, sort_keys=True)] for spec in specs]
    return np.array([r.volts for r in results]), results


def add_gap_closed(rows: list[dict[str, Any]]) -> None:
    """Give every row its share of the passive-to-oracle gap on its episode, (R − R_passive)/(R_oracle −
    R_passive), when the rows hold both (nan where the oracle gains nothing over passive)."""
    passive = {(r["scenario"], r["seed"]): r["return"] for r in rows if r["policy"] == "passive"}
    oracle = {(r["scenario"], r["seed"]): r["return"] for r in rows if r["policy"] == ORACLE_NAME}
    if not passive or not oracle:
        return
    for r in rows:
        key = (r["scenario"], r["seed"])
        span = oracle[key] - passive[key]
        r[GAP_METRIC[0]] = (r["return"] - passive[key]) / span if span > 0 else float("nan")


def evaluate(policies: Sequence[str] | None, suite_path: str | Path, seeds: int | None, out_dir: str | Path,
             scenarios: Sequence[str] | None = None, force: bool = False, command: str = "evaluate.py",
             progress: bool = True, env_config: Mapping[str, Any] | None = None, model: str = "v0",
             mpc: Mapping[str, Any] | None = None, oracle_cache: str | Path | None = "default",
             workers: int = 1) -> Path:
    """Run the benchmark and write the outputs into ``out_dir``: built in a temporary folder beside it
    and moved into place at the end, so a failed run never leaves a partial report looking complete.
    ``env_config`` (validated first) is the base of every policy's env, e.g. ``{"mr_damper": "measured"}``;
    ``model``: the car, ``MRQuarterCar-<model>``'s (the baselines take that model's tuned values).
    ``mpc``: the preview MPC's settings; ``oracle_cache``: where the oracle's optima are kept ("default":
    ``oracle.default_cache_dir()``, None: nowhere), ``workers``: processes solving them. With the
    oracle, the passive car runs too (the gap closed needs both)."""
    out = Path(out_dir)
    check_output_folder(out, force)  # before minutes of running
    try:
        cfg = merge_config(default_config(model), env_config)
    except ValueError as exc:
        raise EvaluationError(f"--env-config: {exc}") from None
    if cfg["terminate_on_bump_stop"]:  # an ended car's env starts its episode again: whole episodes only
        raise EvaluationError("--env-config: terminate_on_bump_stop ends episodes early; the benchmark compares "
                              "whole episodes (its metrics report the time past the stroke limit instead)")
    suite = load_suite(suite_path, scenarios, seeds)
    if policies and ORACLE_NAME in policies and "passive" not in policies:
        policies = ["passive", *policies]
    resolved = resolve_policies(policies, env_config, model, mpc)
    if oracle_cache == "default":
        from .oracle import default_cache_dir

        oracle_cache = default_cache_dir()
    labels = [label for label, _, _ in resolved]
    clash = sorted({x for x in labels if labels.count(x) > 1})
    if clash:
        raise EvaluationError(f"two policies share the label {', '.join(clash)} (run folders of one name?)")
    from tqdm import tqdm

    rows: list[dict[str, Any]] = []
    histories = {}
    costs: dict[str, float] = {}
    for label, policy, cfg in tqdm(resolved, desc="policies", disable=not progress):
        if label == ORACLE_NAME:
            from .oracle import OpenLoopPolicy

            volts, solved = oracle_commands(suite, cfg, model, oracle_cache, workers, progress)
            r, h = run_policy(OpenLoopPolicy(volts), cfg, suite, model)
            for x, res in zip(r, solved, strict=True):  # the replay must give what the optimum claims
                if not np.isclose(x["return"], res.ret, rtol=1e-9, atol=1e-9):
                    raise RuntimeError(f"oracle on {x['scenario']} seed {x['seed']}: replay gives {x['return']!r}, "
                                       f"the optimum claimed {res.ret!r} (a stale cache entry in {oracle_cache}?)")
            rows += [{"policy": label, **x, "train_seed": None} for x in r]
            histories[label] = h
        elif isinstance(policy, SeedSet):
            for k, (seed, member) in enumerate(policy.members):
                r, h = run_policy(member, cfg, suite, model)
                rows += [{"policy": label, **x, "train_seed": seed} for x in r]
                if k == 0:  # the time-history plots show the first seed
                    histories[f"{label} (seed {seed})"] = h
        else:
            r, h = run_policy(policy, cfg, suite, model)
            rows += [{"policy": label, **x, "train_seed": None} for x in r]
            histories[label] = h
            if hasattr(policy, "ms_per_step"):  # a planner: what a step of it costs
                costs[label] = policy.ms_per_step
    add_gap_closed(rows)
    has_iso = any(s.startswith(ISO_PREFIX) for s in suite.scenarios)
    curve = constant_voltage_curve(suite, env_config, model=model) if has_iso else []
    with staged_folder(out, force) as tmp:
        columns = ["policy", "scenario", "seed", "return"] + [k for k in rows[0] if k not in
                                                               ("policy", "scenario", "seed", "return")]
        with (tmp / "metrics.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            w.writerows(rows)
        (tmp / "metrics.json").write_text(json.dumps({"rows": rows, "constant_voltage_curve": curve,
                                                      "planning_ms_per_step": costs}, indent=1))
        labels = [label for label, _, _ in resolved]
        write_report(rows, labels, list(suite.scenarios), tmp / "report.md", command, f"MRQuarterCar-{model}", costs)
        write_plots(histories, rows, curve, tmp)
    return out
