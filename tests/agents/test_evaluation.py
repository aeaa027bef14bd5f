"""evaluate.py: the fixed suite, every policy kind, the report and its bad inputs."""

import csv
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def evaluate_cli(*args):
    return subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--no-progress", *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("eval") / "out"
    res = evaluate_cli("--policies", "passive", "skyhook", "--scenarios", "iso-C-20", "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def test_the_force_velocity_loop_is_drawn_where_the_harmonic_road_was_run(tmp_path):
    res = evaluate_cli("--policies", "passive", "--scenarios", "paper-harmonic", "--out", str(tmp_path / "o"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "o" / "force_velocity.png").is_file() and "Warning" not in res.stderr


def test_writes_every_file_with_the_right_columns(small_run):
    from mr_suspension_env import metrics

    for name in ("metrics.csv", "metrics.json", "report.md", "tradeoff.png", "bar_acc_aw.png"):
        assert (small_run / name).exists(), name
    assert not (small_run / "force_velocity.png").exists()  # no harmonic road in the run: no loop to draw
    rows = list(csv.DictReader(io.StringIO((small_run / "metrics.csv").read_text())))
    assert len(rows) == 2 * 3  # policies × seeds
    fs, load = 100.0, 2707.0
    expected = set(metrics.episode_metrics(np.ones(10), np.ones(10), np.ones(10), np.ones(10), np.ones(10),
                                           np.ones(10), fs, load))
    assert list(rows[0])[:4] == ["policy", "scenario", "seed", "return"] and expected <= set(rows[0])
    data = json.loads((small_run / "metrics.json").read_text())
    assert len(data["rows"]) == 6 and len(data["constant_voltage_curve"]) == 9


def test_report_numbers_equal_the_csv(small_run):
    rows = list(csv.DictReader(io.StringIO((small_run / "metrics.csv").read_text())))
    report = (small_run / "report.md").read_text()
    for policy in ("passive", "skyhook"):
        line = next(ln for ln in report.splitlines() if ln.startswith(f"| {policy} |"))
        mean_return = float(re.sub(r"[*]", "", line.split("|")[2]).split("±")[0])
        csv_mean = np.mean([float(r["return"]) for r in rows if r["policy"] == policy])
        assert mean_return == pytest.approx(csv_mean, rel=1e-3)
        aw = float(re.sub(r"[*]", "", line.split("|")[3]).split("±")[0])
        assert aw == pytest.approx(np.mean([float(r["acc_aw"]) for r in rows if r["policy"] == policy]), rel=1e-3)


def test_unknown_policy_or_scenario_is_named_and_leaves_nothing(tmp_path):
    out = tmp_path / "o"
    res = evaluate_cli("--policies", "passive", "lqg", "--out", str(out))
    assert res.returncode == 2 and "'lqg'" in res.stderr and not out.exists()
    res = evaluate_cli("--policies", "passive", "--scenarios", "moon", "--out", str(out))
    assert res.returncode == 2 and "'moon'" in res.stderr and not out.exists()
    # episodes cut short would mix into the next episode's samples: refused, naming the setting
    res = evaluate_cli("--policies", "passive", "--env-config", "{terminate_on_bump_stop: true}", "--out", str(out))
    assert res.returncode == 2 and "terminate_on_bump_stop" in res.stderr and not out.exists()


def _fake_run(folder: Path, preview: int = 0, corrupt: bool = False, recorded: bool = False) -> Path:
    """A run folder with an untrained PPO for observations with ``preview`` road samples; ``recorded``:
    its run_info says so (``env_config.observation``), as train.py writes it."""
    from stable_baselines3 import PPO

    from mr_suspension_env.sb3_vec_env import SB3VecEnv

    folder.mkdir(parents=True)
    hp = {"normalize": False, **({"env_config": {"observation": {"preview_steps": preview}}} if recorded else {})}
    (folder / "run_info.json").write_text(json.dumps({"algo": "ppo", "hyperparameters": hp}))
    if corrupt:
        (folder / "best_model.zip").write_bytes(b"not a zip at all")
    else:
        env = SB3VecEnv.make(1, config={"observation": {"preview_steps": preview}})
        PPO("MlpPolicy", env, n_steps=16, batch_size=16).save(folder / "best_model.zip")
    return folder


def test_bad_model_files_are_named(tmp_path):
    corrupt = _fake_run(tmp_path / "corrupt", corrupt=True)
    res = evaluate_cli("--policies", "passive", str(corrupt), "--scenarios", "paper-step", "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "cannot load the model" in res.stderr and not (tmp_path / "o").exists()
    other = _fake_run(tmp_path / "other", preview=3)
    res = evaluate_cli("--policies", str(other), "--scenarios", "paper-step", "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "(9,)" in res.stderr and "(6,)" in res.stderr
    res = evaluate_cli("--policies", str(tmp_path / "missing"), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "missing" in res.stderr


def test_a_trained_model_is_evaluated_like_a_baseline(tmp_path):
    run = _fake_run(tmp_path / "ok")
    out = tmp_path / "o"
    res = evaluate_cli(
        "--policies", "passive", str(run), "--scenarios", "paper-step", "--seeds", "1", "--out", str(out)
    )
    assert res.returncode == 0, res.stderr
    rows = csv.DictReader(io.StringIO((out / "metrics.csv").read_text()))
    assert {r["policy"] for r in rows} == {"passive", "ppo:ok"}


def test_a_run_is_evaluated_with_the_observation_it_was_trained_on(tmp_path):
    run = _fake_run(tmp_path / "preview", preview=3, recorded=True)
    out = tmp_path / "o"
    res = evaluate_cli("--policies", "passive", str(run), "--scenarios", "paper-step", "--seeds", "1",
                       "--out", str(out))
    assert res.returncode == 0, res.stderr
    rows = csv.DictReader(io.StringIO((out / "metrics.csv").read_text()))
    assert {r["policy"] for r in rows} == {"passive", "ppo:preview"}


def test_existing_output_is_not_replaced_without_force(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "report.md").write_text("precious")
    res = evaluate_cli("--policies", "passive", "--scenarios", "paper-step", "--out", str(out))
    assert res.returncode == 2 and "--force" in res.stderr and (out / "report.md").read_text() == "precious"


def test_the_benchmark_runs_on_v1_with_v1s_tuned_laws(tmp_path):
    # --model v1: the v1 car (its tire leaves the road on the paper's step; v0's only pulls), the laws
    # with their v1 values, the airborne and on-stops shares in every row, and the env id in the report.
    import yaml

    from agents.baselines import BASELINES_FILE

    outs = {}
    for model in ("v0", "v1"):
        outs[model] = out = tmp_path / model
        res = evaluate_cli("--model", model, "--policies", "passive", "mr-2V", "skyhook", "--scenarios", "paper-step",
                           "iso-C-20", "--seeds", "1", "--out", str(out))
        assert res.returncode == 0, res.stderr
        assert f"# MRQuarterCar-{model} benchmark" in (out / "report.md").read_text()
    rows = {m: {(r["policy"], r["scenario"]): r for r in json.loads((outs[m] / "metrics.json").read_text())["rows"]}
            for m in outs}
    step = ("mr-2V", "paper-step")
    assert rows["v1"][step]["airborne_share"] > 0 and rows["v1"][step]["stops_share"] == 0.0
    assert rows["v0"][step]["stops_share"] == 0.0  # no stops in the paper's car
    assert rows["v1"][step]["return"] != rows["v0"][step]["return"]
    tuned = yaml.safe_load(BASELINES_FILE.read_text())
    assert tuned["v1"]["controllers"]["skyhook"]["params"] != {} and "airborne (share)" in (
        outs["v1"] / "report.md").read_text()
    res = evaluate_cli("--model", "v2", "--policies", "passive", "--out", str(tmp_path / "bad"))
    assert res.returncode == 2 and "v2" in res.stderr and not (tmp_path / "bad").exists()


@pytest.mark.parametrize("model", ["v0", "v1"])
def test_an_episodes_history_is_its_own_steps_to_the_last(model):
    """The metrics' time histories hold the episode's own samples t = dt … T, the last one too: the vector
    env's autoreset puts the next episode's start in that step's info, its last sample in final_info."""
    import gymnasium as gym

    from agents.baselines import make_controller
    from agents.rollout import run_episodes
    from mr_suspension_env.config import default_config, merge_config

    cfg = merge_config(default_config(model), {"episode_duration": 0.3})
    law = make_controller("hybrid", model=model)
    channels = ("dtl", "sws", "voltage", "stop_force")
    _, hist = run_episodes(law, cfg, 1, 0, roads=["paper-step"], record=channels)
    env = gym.make(f"MRQuarterCar-{model}", config=cfg)
    obs, _ = env.reset(options={"road": "paper-step"})
    steps = hist["dtl"].shape[1]
    for k in range(steps):
        obs, _, _, truncated, info = env.step(law.predict(obs)[0])
        for c in channels:
            assert hist[c][0, k] == info[c], (c, k)
    assert truncated and steps == 30
