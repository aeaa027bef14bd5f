"""The benchmark: every policy on one suite of roads, metrics per episode, report and plots.

Every policy runs through the native vector env (one car per scenario × seed), with the env's default
reward, so all see the same physics; the metrics come from ``mr_suspension_env.metrics``.
"""

from __future__ import annotations

import csv
import json
import math
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mr_suspension_env.batch import road_from_spec
from mr_suspension_env.config import default_config, merge_config
from mr_suspension_env.metrics import episode_metrics
from mr_suspension_env.outputs import staged_folder
from mr_suspension_env.params import VehicleParams
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

from .base import load_yaml
from .baselines import baseline_names, env_config_for, make_controller
from .config_files import config_file
from .rollout import run_episodes

DEFAULT_SUITE = config_file("eval.yml")
CHANNELS = ("a_body", "sws", "dtl", "damper_force", "damper_velocity", "voltage")
ISO_PREFIX = "iso-"


SUITE_KEYS = {"scenarios", "seeds", "duration"}


class EvaluationError(ValueError):
    """Bad input to the benchmark (unknown policy or scenario, unusable model file): named in the message."""


# --- suite ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Suite:
    scenarios: dict[str, dict[str, Any]]
    seeds: tuple[int, ...]
    duration: float

    def road_specs(self, names: Sequence[str] | None = None) -> list[tuple[str, int, dict[str, Any]]]:
        """(scenario, seed, road spec) per episode; ISO roads take the seed as their profile seed."""
        out = []
        for name in names or list(self.scenarios):
            for seed in self.seeds:
                spec = dict(self.scenarios[name])
                if spec["type"] == "iso8608":
                    spec["seed"] = seed
                out.append((name, seed, spec))
        return out


def load_suite(path: str | Path = DEFAULT_SUITE, scenarios: Sequence[str] | None = None,
               seeds: int | None = None) -> Suite:
    path = Path(path)
    data = load_yaml(path, EvaluationError)
    for key in ("scenarios", "seeds"):
        if not isinstance(data, dict) or key not in data:
            raise EvaluationError(f"{path}: missing key {key!r}")
    unknown = set(data) - SUITE_KEYS
    if unknown:
        raise EvaluationError(f"{path}: unknown key(s) {sorted(unknown)}; known: {', '.join(sorted(SUITE_KEYS))}")
    duration = data.get("duration", 10.0)
    if not (isinstance(duration, (int, float)) and not isinstance(duration, bool) and math.isfinite(duration)
            and duration > 0):
        raise EvaluationError(f"{path}: duration must be a positive number of seconds, got {duration!r}")
    if not (isinstance(data["seeds"], list) and data["seeds"]
            and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in data["seeds"])):
        raise EvaluationError(f"{path}: seeds must be a non-empty list of non-negative integers, got {data['seeds']!r}")
    if len(set(data["seeds"])) != len(data["seeds"]):
        raise EvaluationError(f"{path}: seeds has duplicates: {data['seeds']!r}")
    all_scenarios = data["scenarios"]
    if not isinstance(all_scenarios, dict) or not all_scenarios:
        raise EvaluationError(f"{path}: scenarios must map names to road specs, got {all_scenarios!r}")
    for name, spec in all_scenarios.items():
        if not isinstance(spec, dict) or "type" not in spec:
            raise EvaluationError(f"{path}: scenario {name!r} needs a road 'type'")
        try:  # build it once, so a typo fails here and not after minutes of running other policies
            road_from_spec({**spec, **({"seed": data["seeds"][0]} if spec["type"] == "iso8608" else {})},
                           float(duration))
        except ValueError as exc:
            raise EvaluationError(f"{path}: scenario {name!r}: {exc}") from None
    chosen = list(scenarios) if scenarios else list(all_scenarios)
    for name in chosen:
        if name not in all_scenarios:
            raise EvaluationError(f"unknown scenario {name!r}; the suite has: {', '.join(all_scenarios)}")
    seed_list = tuple(int(s) for s in data["seeds"])
    if seeds is not None:
        if seeds < 1 or seeds > len(seed_list):
            raise EvaluationError(f"--seeds must be between 1 and {len(seed_list)}, got {seeds}")
        seed_list = seed_list[:seeds]
    return Suite({k: all_scenarios[k] for k in chosen}, seed_list, float(duration))


# --- policies ------------------------------------------------------------------------------------------
class TrainedPolicy:
    """An SB3 model from a run folder (best_model.zip, else final_model.zip) with its VecNormalize
    observation statistics, behind the same ``predict`` as the baselines."""

    damper = "mr"

    def __init__(self, run_dir: Path, observation_dim: int) -> None:
        from stable_baselines3 import PPO, SAC

        self.run_dir = run_dir
        info_path = run_dir / "run_info.json"
        try:
            info = json.loads(info_path.read_text())
            algo = info["algo"]
        except (OSError, ValueError, KeyError) as exc:
            raise EvaluationError(f"{run_dir}: not a run folder (run_info.json unreadable: {exc})") from None
        model_path = next((run_dir / n for n in ("best_model.zip", "final_model.zip") if (run_dir / n).exists()), None)
        if model_path is None:
            raise EvaluationError(f"{run_dir}: no best_model.zip or final_model.zip")
        try:
            self.model = {"ppo": PPO, "sac": SAC}[algo].load(model_path, device="cpu")
        except Exception as exc:  # a corrupt zip raises many kinds of errors
            raise EvaluationError(f"{model_path}: cannot load the model ({type(exc).__name__}: {exc})") from None
        shape = self.model.observation_space.shape
        if shape != (observation_dim,):
            raise EvaluationError(f"{model_path}: trained for observations of shape {shape}, but the evaluation env "
                                  f"gives ({observation_dim},)")
        self.normalizer = None
        norm = run_dir / "vecnormalize.pkl"
        if not norm.exists():
            norm = run_dir / "checkpoint_vecnormalize.pkl"
        if info["hyperparameters"].get("normalize") and norm.exists():
            try:
                with norm.open("rb") as fh:
                    self.normalizer = pickle.load(fh)
            except Exception as exc:
                raise EvaluationError(f"{norm}: cannot load the normalisation statistics ({exc})") from None
        self.name = f"{algo}:{run_dir.name}"
        self.observation_config: dict[str, Any] = {}

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = self.normalizer.normalize_obs(observation) if self.normalizer is not None else observation
        return self.model.predict(obs, deterministic=True)


@dataclass(frozen=True)
class SeedSet:
    """The runs of one config over several training seeds (``train.py --seeds``): one policy in the
    report, its interval taken across the training seeds."""

    members: tuple[tuple[int, TrainedPolicy], ...]


def _seed_set(folder: Path, obs_dim: int) -> tuple[str, SeedSet] | None:
    """(label, set) when ``folder`` holds a seed set, else None."""
    from .multi_seed import member_dir, read_manifest

    try:
        manifest = read_manifest(folder)
    except ValueError as exc:
        raise EvaluationError(str(exc)) from None
    if manifest is None:
        return None
    members = []
    for seed in manifest["seeds"]:
        run = member_dir(folder, int(seed))
        if not any((run / n).exists() for n in ("best_model.zip", "final_model.zip")):
            raise EvaluationError(f"seed set {folder}: seed {seed} has no trained model in {run}")
        members.append((int(seed), TrainedPolicy(run, obs_dim)))
    return f"{manifest['algo']}:{folder.name}", SeedSet(tuple(members))


def newest_runs(root: Path = Path("runs")) -> list[Path]:
    """The newest run folder of each algorithm under ``root`` that holds a model."""
    best: dict[str, tuple[float, Path]] = {}
    for info in root.glob("*/run_info.json"):
        run = info.parent
        if not any((run / n).exists() for n in ("best_model.zip", "final_model.zip")):
            continue
        try:
            algo = json.loads(info.read_text())["algo"]
        except (ValueError, KeyError):
            continue
        mtime = info.stat().st_mtime
        if algo not in best or mtime > best[algo][0]:
            best[algo] = (mtime, run)
    return [run for _, run in sorted(best.values())]


def resolve_policies(names: Sequence[str] | None) -> list[tuple[str, Any, dict[str, Any]]]:
    """(label, policy, env config) for each name: a baseline name, a run folder or a seed-set folder."""
    if not names:
        names = [*baseline_names(), *(str(p) for p in newest_runs())]
    repeated = sorted({n for n in names if list(names).count(n) > 1})
    if repeated:  # two rows of one policy would be merged into one in every table
        raise EvaluationError(f"policy given twice: {', '.join(repeated)}")
    out = []
    for name in names:
        if name in baseline_names():
            c = make_controller(name)
            out.append((name, c, env_config_for(c)))
        elif Path(name).is_dir():
            obs_dim = MRQuarterCarVectorEnv(1).single_observation_space.shape[0]
            found = _seed_set(Path(name), obs_dim)
            if found is not None:
                out.append((found[0], found[1], {}))
                continue
            p = TrainedPolicy(Path(name), obs_dim)
            out.append((p.name, p, {}))
        elif name.endswith(".zip") or "/" in name:
            raise EvaluationError(f"policy {name!r}: no such run folder (give the folder that holds the model)")
        else:
            raise EvaluationError(f"unknown policy {name!r}; baselines: {', '.join(baseline_names())}, or a run folder")
    return out


# --- running -------------------------------------------------------------------------------------------
def run_policy(policy: Any, env_config: Mapping[str, Any], suite: Suite) -> tuple[list[dict[str, Any]], dict]:
    """Episodes of one policy on every scenario × seed: metric rows and the time histories."""
    episodes = suite.road_specs()
    n = len(episodes)
    cfg = merge_config(default_config(), {**env_config, "episode_duration": suite.duration})
    returns, hist = run_episodes(policy, cfg, n, 0, None, [spec for _, _, spec in episodes], CHANNELS)
    fs = float(cfg["control_frequency"])  # the policy's env, not the default one
    load = VehicleParams(**cfg["vehicle"]).static_tire_load
    rows = []
    for i, (scenario, seed, _) in enumerate(episodes):
        m = episode_metrics(hist["a_body"][i], hist["sws"][i], hist["dtl"][i], hist["voltage"][i],
                            hist["damper_force"][i], hist["damper_velocity"][i], fs, load)
        rows.append({"scenario": scenario, "seed": seed, "return": float(returns[i]), **m})
    return rows, {"episodes": episodes, "control_frequency": fs, **hist}


def constant_voltage_curve(suite: Suite, voltages: Sequence[float] = tuple(np.linspace(0, 2, 9))) -> list[dict]:
    """Mean a_w and RMS DTL ratio over the ISO scenarios along the constant-voltage family."""
    iso = Suite({k: v for k, v in suite.scenarios.items() if k.startswith(ISO_PREFIX)}, suite.seeds, suite.duration)
    curve = []
    for v in voltages:
        c = make_controller("constant", voltage=float(v))
        rows, _ = run_policy(c, env_config_for(c), iso)
        curve.append({"voltage": float(v), "acc_aw": float(np.mean([r["acc_aw"] for r in rows])),
                      "dtl_rms_ratio": float(np.mean([r["dtl_rms_ratio"] for r in rows]))})
    return curve


# --- report --------------------------------------------------------------------------------------------
REPORT_METRICS = (("return", "return", True), ("acc_aw", "a_w (m/s²)", False), ("acc_rms", "RMS a_B (m/s²)", False),
                  ("sws_rms", "RMS SWS (m)", False), ("dtl_rms_ratio", "RMS DTL/load", False),
                  ("acc_vdv", "VDV (m/s^1.75)", False))


def _ci95(values: np.ndarray) -> float:
    """Half-width of the 95 % t-interval of the mean (0 for one value)."""
    from scipy import stats

    if len(values) < 2:
        return 0.0
    spread = float(np.std(values, ddof=1))
    if spread <= 1e-9 * max(1.0, float(np.max(np.abs(values)))):  # deterministic roads: identical episodes
        return 0.0
    return float(stats.t.ppf(0.975, len(values) - 1) * spread / math.sqrt(len(values)))


def summarise(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, tuple[float, float]]]:
    """(policy, scenario) → metric → (mean, 95 % half-width). For a seed set each training seed's
    mean over the evaluation seeds is one sample: the interval is across training seeds."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["policy"], r["scenario"]), []).append(r)
    out = {}
    for key, rs in groups.items():
        out[key] = {m: (float(np.mean(v)), _ci95(v)) for m in (m for m, _, _ in REPORT_METRICS)
                    for v in [_samples(rs, m)]}
    return out


def _samples(rows: list[dict[str, Any]], metric: str) -> np.ndarray:
    if rows[0].get("train_seed") is None:
        return np.array([r[metric] for r in rows])
    by_seed: dict[int, list[float]] = {}
    for r in rows:
        by_seed.setdefault(r["train_seed"], []).append(r[metric])
    return np.array([np.mean(v) for v in by_seed.values()])


def seed_set_lines(rows: list[dict[str, Any]], scenarios: list[str]) -> list[str]:
    """The report section on seed sets: each training seed's means, then mean, standard deviation and
    95 % interval across seeds (over the ISO scenarios when the suite has them, else all)."""
    sets = list(dict.fromkeys(r["policy"] for r in rows if r.get("train_seed") is not None))
    if not sets:
        return []
    iso = [sc for sc in scenarios if sc.startswith(ISO_PREFIX)] or scenarios
    over = "the ISO 8608 scenarios" if iso != scenarios else "all scenarios"
    lines = ["## Across training seeds", "", f"Each training seed's mean over {over} and the evaluation seeds; below, "
             "the mean, standard deviation and 95 % t-interval across the training seeds.", ""]
    for p in sets:
        lines += [f"### {p}", "", "| training seed | " + " | ".join(label for _, label, _ in REPORT_METRICS) + " |",
                  "|---|" + "---|" * len(REPORT_METRICS)]
        mine = [r for r in rows if r["policy"] == p and r["scenario"] in iso]
        seeds = sorted({r["train_seed"] for r in mine})
        per_seed = {m: [float(np.mean([r[m] for r in mine if r["train_seed"] == s])) for s in seeds]
                    for m, _, _ in REPORT_METRICS}
        for i, seed in enumerate(seeds):
            lines.append(f"| {seed} | " + " | ".join(f"{per_seed[m][i]:.4g}" for m, _, _ in REPORT_METRICS) + " |")
        spread = []
        for m, _, _ in REPORT_METRICS:
            v = np.array(per_seed[m])
            sd = float(np.std(v, ddof=1)) if len(v) > 1 else 0.0
            spread.append(f"{np.mean(v):.4g} ± {_ci95(v):.2g} (sd {sd:.2g})")
        lines += [f"| **mean of {len(seeds)}** | " + " | ".join(spread) + " |", ""]
    return lines


def write_report(rows: list[dict[str, Any]], policies: list[str], scenarios: list[str], path: Path,
                 command: str) -> None:
    s = summarise(rows)
    lines = ["# MRQuarterCar-v0 benchmark", "", f"Command: `{command}`", "",
             "Mean ± 95 % interval over the evaluation seeds (for a seed set: across its training seeds); in "
             "brackets the change against the passive car (for the return, + is better; for the costs, − is "
             "better); best per column in **bold** (highest return, lowest cost).", ""]
    for sc in scenarios:
        lines += [f"## {sc}", "", "| policy | " + " | ".join(label for _, label, _ in REPORT_METRICS) + " |",
                  "|---|" + "---|" * len(REPORT_METRICS)]
        best = {}
        for m, _, higher in REPORT_METRICS:
            vals = {p: s[(p, sc)][m][0] for p in policies}
            best[m] = (max if higher else min)(vals, key=vals.get)
        for p in policies:
            cells = []
            for m, _, _ in REPORT_METRICS:
                mean, ci = s[(p, sc)][m]
                cell = f"{mean:.4g} ± {ci:.2g}"
                if "passive" in policies and p != "passive":
                    ref = s[("passive", sc)][m][0]
                    if ref != 0:
                        cell += f" ({100 * (mean - ref) / abs(ref):+.0f} %)"
                cells.append(f"**{cell}**" if best[m] == p else cell)
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += seed_set_lines(rows, scenarios)
    iso = [sc for sc in scenarios if sc.startswith(ISO_PREFIX)]
    if iso:
        lines += ["## Ranking over the ISO 8608 scenarios", "",
                  "Mean rank by return over the ISO scenarios (1 = best), and mean return.", "",
                  "| rank | policy | mean rank | mean return |", "|---|---|---|---|"]
        ranks = {p: [] for p in policies}
        for sc in iso:
            order = sorted(policies, key=lambda p: -s[(p, sc)]["return"][0])
            for r, p in enumerate(order, 1):
                ranks[p].append(r)
        mean_return = {p: np.mean([s[(p, sc)]["return"][0] for sc in iso]) for p in policies}
        for i, p in enumerate(sorted(policies, key=lambda p: (np.mean(ranks[p]), -mean_return[p])), 1):
            lines.append(f"| {i} | {p} | {np.mean(ranks[p]):.2f} | {mean_return[p]:.1f} |")
        lines.append("")
    path.write_text("\n".join(lines))


def write_plots(histories: dict[str, dict], rows: list[dict[str, Any]], curve: list[dict], out: Path) -> None:
    from mr_suspension_env.plots import pyplot, save_figure

    plt = pyplot()
    for scenario, fname, title in (("paper-harmonic", "time_harmonic.png", "Harmonic road 0.1 m, 1 Hz (cf. Fig. 18)"),
                                   ("paper-step", "time_step.png", "Step 0.1 m (cf. Fig. 20)")):
        fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        drawn = False
        for label, h in histories.items():
            idx = [i for i, (sc, _, _) in enumerate(h["episodes"]) if sc == scenario]
            if not idx:
                continue
            i = idx[0]
            t = np.arange(1, h["a_body"].shape[1] + 1) / h["control_frequency"]
            for ax, key, name in zip(axes, ("a_body", "sws", "dtl", "voltage"),
                                     ("a_B (m/s²)", "SWS (m)", "DTL (N)", "command (V)"), strict=True):
                ax.plot(t, h[key][i], lw=0.9, label=label)
                ax.set_ylabel(name)
            drawn = True
        if drawn:
            axes[0].legend(fontsize=7, ncol=3)
            axes[0].set_title(title)
            axes[-1].set_xlabel("time (s)")
            for ax in axes:
                ax.grid(alpha=0.3)
            save_figure(fig, out / fname)
        else:
            plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 6))
    for label, h in histories.items():
        idx = [i for i, (sc, _, _) in enumerate(h["episodes"]) if sc == "paper-harmonic"]
        if idx:
            late = slice(round(3.0 * h["control_frequency"]), None)  # after the first 3 s: the periodic part
            ax.plot(h["damper_velocity"][idx[0], late], h["damper_force"][idx[0], late], lw=0.8, label=label)
    ax.set_xlabel("damper velocity (m/s)")
    ax.set_ylabel("damping force (N)")
    ax.set_title("Force vs velocity on the harmonic road, after 3 s (cf. Fig. 19)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out / "force_velocity.png")
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    for metric, label, _ in REPORT_METRICS:
        fig, ax = plt.subplots(figsize=(max(6, 0.6 * len(policies)), 4))
        means = [np.mean([r[metric] for r in rows if r["policy"] == p]) for p in policies]
        ax.bar(range(len(policies)), means, color="tab:blue")
        ax.set_xticks(range(len(policies)), policies, rotation=45, ha="right", fontsize=8)
        ax.set_ylabel(label)
        ax.set_title(f"{label}, mean over all scenarios and seeds")
        ax.grid(alpha=0.3, axis="y")
        save_figure(fig, out / f"bar_{metric}.png")
    fig, ax = plt.subplots(figsize=(8, 6))
    ax.plot([c["dtl_rms_ratio"] for c in curve], [c["acc_aw"] for c in curve], "k.-", label="constant voltage 0–2 V")
    for c in curve[:: max(1, len(curve) // 4)]:
        ax.annotate(f"{c['voltage']:g} V", (c["dtl_rms_ratio"], c["acc_aw"]), fontsize=7)
    iso_rows = [r for r in rows if r["scenario"].startswith(ISO_PREFIX)]
    colours = plt.get_cmap("tab20").colors
    for k, p in enumerate(policies):
        pr = [r for r in iso_rows if r["policy"] == p]
        if pr:
            ax.plot(np.mean([r["dtl_rms_ratio"] for r in pr]), np.mean([r["acc_aw"] for r in pr]), "osD^v<>"[k % 7],
                    color=colours[k % len(colours)], label=p)
    ax.set_xlabel("RMS DTL / static load (road holding: lower is better)")
    ax.set_ylabel("a_w, ISO 2631-1 (comfort: lower is better) (m/s²)")
    ax.set_title("Comfort vs road holding, mean over the ISO 8608 scenarios")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out / "tradeoff.png")


def evaluate(policies: Sequence[str] | None, suite_path: str | Path, seeds: int | None, out_dir: str | Path,
             scenarios: Sequence[str] | None = None, force: bool = False, command: str = "evaluate.py",
             progress: bool = True) -> Path:
    """Run the benchmark and write the outputs into ``out_dir``: built in a temporary folder beside it
    and moved into place at the end, so a failed run never leaves a partial report looking complete."""
    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not force)):  # before minutes of running
        raise FileExistsError(f"output folder {out} exists and is not empty; pass --force to replace it")
    suite = load_suite(suite_path, scenarios, seeds)
    resolved = resolve_policies(policies)
    labels = [label for label, _, _ in resolved]
    clash = sorted({x for x in labels if labels.count(x) > 1})
    if clash:
        raise EvaluationError(f"two policies share the label {', '.join(clash)} (run folders of one name?)")
    from tqdm import tqdm

    rows: list[dict[str, Any]] = []
    histories = {}
    for label, policy, cfg in tqdm(resolved, desc="policies", disable=not progress):
        if isinstance(policy, SeedSet):
            for k, (seed, member) in enumerate(policy.members):
                r, h = run_policy(member, cfg, suite)
                rows += [{"policy": label, **x, "train_seed": seed} for x in r]
                if k == 0:  # the time-history plots show the first seed
                    histories[f"{label} (seed {seed})"] = h
        else:
            r, h = run_policy(policy, cfg, suite)
            rows += [{"policy": label, **x, "train_seed": None} for x in r]
            histories[label] = h
    curve = constant_voltage_curve(suite) if any(s.startswith(ISO_PREFIX) for s in suite.scenarios) else []
    with staged_folder(out, force) as tmp:
        columns = ["policy", "scenario", "seed", "return"] + [k for k in rows[0] if k not in
                                                               ("policy", "scenario", "seed", "return")]
        with (tmp / "metrics.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            w.writerows(rows)
        (tmp / "metrics.json").write_text(json.dumps({"rows": rows, "constant_voltage_curve": curve}, indent=1))
        labels = [label for label, _, _ in resolved]
        write_report(rows, labels, list(suite.scenarios), tmp / "report.md", command)
        write_plots(histories, rows, curve, tmp)
    return out
