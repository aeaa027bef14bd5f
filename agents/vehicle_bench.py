"""Tune and benchmark the classic laws on the multi-corner tasks (``MRHalfCar-v0``, ``MRFullCar-v0``).

Tuning (``tune``): each law's parameters by ``tuning.grid_search`` (the quarter car's grids, modal
skyhook's below) on the mean episode return over ``episodes`` training-sampler roads drawn with
``seed`` (common random numbers), written to ``configs/vehicle_baselines.yml`` under the env id.
Benchmark (``evaluate``): every law, tuned, on the task's own suite: the ISO scenarios and the bump of
``configs/eval.yml`` with its seeds (the full car's ISO roads as two-track roads of that seed), ranked
by return, with ISO 2631-1 comfort (heave Wk, pitch and roll We), travel, tire load and time airborne.

Run: ``python -m agents.vehicle_bench tune --env MRHalfCar-v0`` then
``python -m agents.vehicle_bench evaluate --env MRHalfCar-v0 --out docs/results/half_car.md``.
"""

from __future__ import annotations

import argparse
import datetime
import math
import shlex
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env import metrics
from mr_suspension_env.vector_env import step_values
from mr_suspension_env.vehicles.config import ROTATION_FACTORS
from mr_suspension_env.vehicles.vector_env import MRFullCarVectorEnv, MRHalfCarVectorEnv

from .config_files import config_file
from .report import _ci95
from .suite import ISO_PREFIX, load_suite
from .tuning import GRIDS, _clamp, grid_search
from .vehicle_laws import make_vehicle_controller

VECTOR_ENVS = {"MRHalfCar-v0": MRHalfCarVectorEnv, "MRFullCar-v0": MRFullCarVectorEnv}
VEHICLE_BASELINES_FILE = config_file("vehicle_baselines.yml")
MODAL_GRID = [0.0, 1.0, 2.0, 4.0, 8.0]  # V·s/m, each mode's skyhook gain
# The laws benchmarked: the reference points, the quarter car's laws per corner, modal skyhook.
LAWS = ("passive", "mr-0V", "mr-2V", "constant", "skyhook", "skyhook_continuous", "groundhook", "hybrid", "add",
        "sh_add", "modal_skyhook")
TUNED = tuple(law for law in LAWS if law not in ("passive", "mr-0V", "mr-2V"))


def _venv(env_id: str, n: int, config: Mapping[str, Any] | None = None):
    if env_id not in VECTOR_ENVS:
        raise ValueError(f"unknown multi-corner task {env_id!r}; choose one of {', '.join(VECTOR_ENVS)}")
    return VECTOR_ENVS[env_id](n, config=dict(config or {}))


def policy_for(env_id: str, name: str, params: Mapping[str, float] | None = None) -> Any:
    """A law by name, or a trained run folder (``train.py --env-id <task>``) as a policy."""
    probe = _venv(env_id, 1)
    if Path(name).is_dir():
        from .policies import TrainedPolicy

        info_env = _run_env_id(Path(name))
        if info_env != env_id:
            raise ValueError(f"{name} was trained on {info_env}, not {env_id}")
        return TrainedPolicy(Path(name), probe.single_observation_space.shape[0])
    return make_vehicle_controller(name, probe, params)


def _run_env_id(run: Path) -> str | None:
    import json

    try:
        return json.loads((run / "run_info.json").read_text()).get("env_id")
    except (OSError, ValueError) as exc:
        raise ValueError(f"{run}: not a run folder (run_info.json unreadable: {exc})") from None


def run(env_id: str, name: str, params: Mapping[str, float] | None, n: int, seed: int | None = None,
        roads: Sequence[Any] | None = None, record: bool = False) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """One episode per car of law (or run folder) ``name``: the returns and, with ``record``, the info
    histories (cars × steps [× corners])."""
    law = policy_for(env_id, name, params)
    venv = _venv(env_id, n, {"damper": law.damper})
    obs, _ = venv.reset(seed=seed, options={"roads": list(roads)} if roads is not None else None)
    if hasattr(law, "begin_episodes"):
        law.begin_episodes(venv)
    steps = venv.max_episode_steps
    returns = np.zeros(n)
    keys = [f"{d}_a" for d in venv.batch.vehicle.params.body_dofs] + ["sws", "dtl", "airborne"]
    history: dict[str, list[np.ndarray]] = {k: [] for k in keys} if record else {}
    for _ in range(steps):
        action, _ = law.predict(obs)
        obs, reward, _, _, info = venv.step(action)
        returns += reward
        for k in history:  # the last step's values are the episode's (its autoreset comes after)
            history[k].append(np.array(step_values(info, k), dtype=float))
    return returns, {k: np.stack(v, axis=1) for k, v in history.items()}


# --- tuning ----------------------------------------------------------------------------------------------
def grid_for(name: str, body_dofs: Sequence[str]) -> dict[str, list[float]]:
    if name == "modal_skyhook":
        return {f"g_{d}": MODAL_GRID for d in body_dofs}
    return GRIDS[name]


def _clamp_gains(name: str, param: str, value: float) -> float:
    """Modal skyhook's gains are ≥ 0 and unbounded above; the quarter-car laws keep their ranges."""
    return float(f"{max(value, 0.0):.6g}") if param.startswith("g_") else _clamp(name, param, value)


def tune(env_id: str, episodes: int = 16, seed: int = 7, names: Sequence[str] = TUNED) -> dict[str, Any]:
    """{law: {params, objective}} and the reference laws' objectives, on the tuning roads."""
    body_dofs = _venv(env_id, 1).batch.vehicle.params.body_dofs
    out: dict[str, Any] = {}
    for name in names:
        cache: dict[tuple, float] = {}

        def score(params: Mapping[str, float], name=name, cache=cache) -> float:
            key = tuple(sorted(params.items()))
            if key not in cache:
                cache[key] = float(np.mean(run(env_id, name, params, episodes, seed)[0]))
            return cache[key]

        best = grid_search(name, grid_for(name, body_dofs), score, _clamp_gains)
        out[name] = {"params": best, "objective": score(best), "evaluations": len(cache)}
        print(f"  {name}: {best} → {score(best):.1f} ({len(cache)} evaluations)", file=sys.stderr)
    refs = {name: float(np.mean(run(env_id, name, None, episodes, seed)[0])) for name in ("passive", "mr-0V", "mr-2V")}
    return {"controllers": out, "reference_objectives": refs}


def write_tuned(env_id: str, result: Mapping[str, Any], episodes: int, seed: int, command: str,
                path: Path = VEHICLE_BASELINES_FILE) -> None:
    """Write (or replace) ``env_id``'s section of the tuned-values file; other tasks' sections stay."""
    data = yaml.safe_load(path.read_text()) if path.is_file() else {}
    data = data or {}
    data[env_id] = {"tuning": {"episodes": episodes, "seed": seed, "objective": "mean episode return, default reward",
                               "command": command, "date": datetime.date.today().isoformat(),
                               "reference_objectives": result["reference_objectives"]},
                    "controllers": result["controllers"]}
    header = ("# Tuned parameters of the classic laws on the multi-corner tasks, one section per env id,\n"
              "# written by `python -m agents.vehicle_bench tune` (each section's tuning.command made it).\n"
              "# Edit by re-running.\n")
    path.write_text(header + yaml.safe_dump(data, sort_keys=False))


def tuned_params(env_id: str, path: Path = VEHICLE_BASELINES_FILE) -> dict[str, dict[str, float]]:
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found; write it with `python -m agents.vehicle_bench tune --env {env_id}`")
    data = yaml.safe_load(path.read_text()) or {}
    if env_id not in data:
        raise ValueError(f"{path} holds no values tuned on {env_id}; run `python -m agents.vehicle_bench tune "
                         f"--env {env_id}`")
    return {k: dict(v["params"]) for k, v in data[env_id]["controllers"].items()}


# --- the benchmark ---------------------------------------------------------------------------------------
def suite_roads(env_id: str) -> list[tuple[str, int, Any]]:
    """(scenario, seed, road spec) of the task's suite: ``configs/eval.yml``'s ISO scenarios and bump
    (the paper's harmonic and step are time-only roads with no wheelbase delay, left out); the full
    car's ISO roads are two-track roads of the seed."""
    suite = load_suite()
    out = []
    for name, seed, spec in suite.road_specs([n for n in suite.scenarios if n.startswith(ISO_PREFIX) or n == "bump"]):
        spec = dict(spec)
        if spec["type"] == "iso8608":
            spec.setdefault("duration", suite.duration)
            if env_id == "MRFullCar-v0":
                spec = {"type": "two-track", "road_class": spec["road_class"], "speed": spec["speed"], "seed": seed,
                        "duration": suite.duration}
        out.append((name, seed, spec))
    return out


def episode_metrics(history: Mapping[str, np.ndarray], static_loads: np.ndarray, fs: float) -> dict[str, np.ndarray]:
    """Per episode: heave a_w (Wk), pitch/roll a_w (We), their root-sum-square a_v with ISO 2631-1's
    rotational factors, the worst corner's SWS and DTL RMS (DTL over static), time airborne (%)."""
    n = history["sws"].shape[0]
    out: dict[str, np.ndarray] = {}
    total = np.zeros(n)
    for key in [k for k in history if k.endswith("_a")]:
        dof = key[:-2]
        kind = "wk" if dof == "heave" else "we"
        aw = np.array([metrics.rms(metrics.weight(history[key][i], fs, kind)) for i in range(n)])
        out[f"{dof}_aw"] = aw
        total += (aw * ROTATION_FACTORS.get(dof, 1.0)) ** 2
    out["a_v"] = np.sqrt(total)
    out["sws_rms"] = np.sqrt(np.mean(history["sws"] ** 2, axis=1)).max(axis=1)
    out["dtl_rms"] = (np.sqrt(np.mean(history["dtl"] ** 2, axis=1)) / static_loads).max(axis=1)
    out["airborne_pct"] = 100.0 * history["airborne"].mean(axis=(1, 2))
    return out


def members(name: str) -> list[str]:
    """A seed set's run folders (``train.py --seeds``), else [name]."""
    from .multi_seed import member_dir, read_manifest

    manifest = read_manifest(Path(name)) if Path(name).is_dir() else None
    return [str(member_dir(Path(name), int(s))) for s in manifest["seeds"]] if manifest else [name]


def evaluate(env_id: str, params: Mapping[str, Mapping[str, float]], laws: Sequence[str] = LAWS) -> dict[str, Any]:
    """Every law (or run folder, or seed set) on the task's suite: per law, per scenario the mean return
    over the evaluation seeds, and the ISO scenarios' mean metrics; a seed set's figures are means over
    its training seeds, ``seed_iso_means`` each seed's ISO mean return."""
    specs = suite_roads(env_id)
    probe = _venv(env_id, 1)
    roads = [probe.batch.road_from_spec(spec) for _, _, spec in specs]
    static = probe.batch.vehicle.static_tire_loads
    fs = probe.config["control_frequency"]
    scenarios = sorted({s for s, _, _ in specs}, key=[s for s, _, _ in specs].index)
    iso = np.array([s.startswith(ISO_PREFIX) for s, _, _ in specs])
    results = {}
    for law in laws:
        per_member = []
        for member in members(law):
            returns, history = run(env_id, member, params.get(law), len(roads), roads=roads, record=True)
            m = episode_metrics(history, static, fs)
            per_member.append(({s: float(np.mean([r for (name, _, _), r in zip(specs, returns, strict=True)
                                                  if name == s])) for s in scenarios},
                               {k: float(v[iso].mean()) for k, v in m.items()}))
        per_scenario = {s: float(np.mean([p[0][s] for p in per_member])) for s in scenarios}
        metrics_mean = {k: float(np.mean([p[1][k] for p in per_member])) for k in per_member[0][1]}
        seed_iso = [float(np.mean([p[0][s] for s in scenarios if s.startswith(ISO_PREFIX)])) for p in per_member]
        results[law] = {"scenarios": per_scenario, "iso_metrics": metrics_mean, "seed_iso_means": seed_iso}
        print(f"  {law}: ISO mean {np.mean(seed_iso):.1f}", file=sys.stderr)
    return {"scenarios": scenarios, "laws": results}


def markdown(env_id: str, result: Mapping[str, Any], params: Mapping[str, Mapping[str, float]], command: str) -> str:
    """The benchmark table: laws by ISO mean return (best first), their mean rank over the ISO
    scenarios, the bump, and the ISO scenarios' comfort, travel, tire-load and airborne figures."""
    laws, scenarios = result["laws"], result["scenarios"]
    iso = [s for s in scenarios if s.startswith(ISO_PREFIX)]
    ranks = {law: 0.0 for law in laws}
    for s in iso:
        for rank, law in enumerate(sorted(laws, key=lambda k: -laws[k]["scenarios"][s]), start=1):
            ranks[law] += rank / len(iso)
    mean = {law: np.mean([laws[law]["scenarios"][s] for s in iso]) for law in laws}
    order = sorted(laws, key=lambda k: -mean[k])
    rotations = [k for k in next(iter(laws.values()))["iso_metrics"] if k.endswith("_aw") and k != "heave_aw"]
    head = ["law (tuned parameters)", "ISO mean return", "return vs passive", "mean rank", "bump return",
            "heave a_w m/s²"]
    head += [f"{k[:-3]} a_w rad/s²" for k in rotations] + ["a_v m/s²", "SWS RMS mm", "DTL RMS / static", "airborne %"]
    lines = [f"_Made by `{command}` on {datetime.date.today().isoformat()}._", "",
             f"{env_id}: {len(iso)} ISO scenarios × {len(load_suite().seeds)} seeds and the bump of configs/eval.yml "
             "(metrics: the ISO episodes' means; SWS and DTL: the worst corner).", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for law in order:
        m = laws[law]["iso_metrics"]
        shown = ", ".join(f"{k}={v:.3g}" for k, v in params.get(law, {}).items())
        rel = 100.0 * (mean[law] / mean["passive"] - 1.0) if "passive" in mean else math.nan
        seeds = laws[law].get("seed_iso_means", [])
        value = f"{mean[law]:.0f}" + (f" ± {_ci95(np.array(seeds)):.0f} ({len(seeds)} seeds)" if len(seeds) > 1 else "")
        label = _run_label(law) if Path(law).is_dir() else law
        row = [label + (f" ({shown})" if shown else ""), value, f"{-rel:+.1f} %", f"{ranks[law]:.2f}",
               f"{laws[law]['scenarios'].get('bump', math.nan):.0f}", f"{m['heave_aw']:.3f}"]
        row += [f"{m[k]:.3f}" for k in rotations]
        row += [f"{m['a_v']:.3f}", f"{1000 * m['sws_rms']:.1f}", f"{m['dtl_rms']:.3f}", f"{m['airborne_pct']:.2f}"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def _run_label(folder: str) -> str:
    """"PPO `runs/x` (2 M steps)" for a run folder or seed set (its first member's record); a residual
    search names its law and, where not all of them, its inputs ("residual on hybrid, own-corner inputs")."""
    import json

    info = json.loads((Path(members(folder)[0]) / "run_info.json").read_text())
    steps = info.get("num_timesteps") or info["hyperparameters"].get("n_timesteps", 0)
    algo, hp = info["algo"], info["hyperparameters"]
    name = algo.upper()
    if algo == "residual":
        inputs = hp.get("inputs", "all")
        name = f"residual on {hp.get('law', 'hybrid')}"
        if inputs != "all":
            name += f", {inputs.replace('_', '-')} inputs"
    return f"{name} `{folder}` ({steps / 1e6:.3g} M steps)"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    t = sub.add_parser("tune", help="tune every law on the task's training roads")
    t.add_argument("--env", required=True, choices=list(VECTOR_ENVS))
    t.add_argument("--episodes", type=int, default=16)
    t.add_argument("--seed", type=int, default=7)
    t.add_argument("--out", type=Path, default=VEHICLE_BASELINES_FILE)
    t.add_argument("--force", action="store_true", help="replace the task's section if the file holds one")
    e = sub.add_parser("evaluate", help="benchmark every law, tuned, on the task's suite")
    e.add_argument("--env", required=True, choices=list(VECTOR_ENVS))
    e.add_argument("--params", type=Path, default=VEHICLE_BASELINES_FILE)
    e.add_argument("--policies", nargs="*", default=[], metavar="RUN",
                   help="trained run folders or seed sets (train.py --env-id <task>) to rank beside the laws")
    e.add_argument("--out", type=Path, help="write the table as Markdown here")
    e.add_argument("--force", action="store_true", help="replace an existing --out file")
    args = parser.parse_args(argv)
    command = "python -m agents.vehicle_bench " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
    try:
        _main(parser, args, command)
    except (FileNotFoundError, ValueError, yaml.YAMLError) as exc:  # bad input: one line, no traceback
        print(f"vehicle_bench: error: {exc}", file=sys.stderr)
        sys.exit(2)


def _main(parser: argparse.ArgumentParser, args: argparse.Namespace, command: str) -> None:
    from mr_suspension_env.outputs import check_output_files, check_section_free

    if args.command == "tune":
        if args.episodes < 1:
            parser.error(f"--episodes must be at least 1, got {args.episodes}")
        check_section_free(args.out, lambda data: args.env in data, args.env, args.force)
        result = tune(args.env, args.episodes, args.seed)
        write_tuned(args.env, result, args.episodes, args.seed, command, args.out)
        print(f"wrote {args.out}")
        return
    for run_dir in args.policies:
        if not Path(run_dir).is_dir():
            parser.error(f"--policies: {run_dir} is not a run folder")
    if args.out:
        check_output_files([args.out], args.force)  # an existing table is replaced only with --force
    params = tuned_params(args.env, args.params)
    table = markdown(args.env, evaluate(args.env, params, (*LAWS, *args.policies)), params, command)
    print(table)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(table)


if __name__ == "__main__":
    main()
