import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def train_cli(*args, timeout=600):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), "--no-progress", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)  # fmt: skip


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_smoke_run_writes_a_loadable_model_and_the_run_record(algo, tmp_path):
    from stable_baselines3 import PPO, SAC

    run = tmp_path / algo
    res = train_cli("--algo", algo, "--timesteps", "300", "--n-envs", "2", "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    assert f"{algo}: " in res.stdout and "steps in" in res.stdout
    for name in ("final_model.zip", "checkpoint.zip", "vecnormalize.pkl", "config.yml", "run_info.json", "monitor.csv"):
        assert (run / name).exists(), name
    assert any((run / "tensorboard").rglob("events.out.tfevents.*"))
    info = json.loads((run / "run_info.json").read_text())
    assert info["seed"] == 0 and info["num_timesteps"] >= 300 and "stable_baselines3" in info["packages"]
    model = {"ppo": PPO, "sac": SAC}[algo].load(run / "final_model.zip")
    assert model.observation_space.shape == (6,)


def test_resume_continues_the_step_count_with_the_replay_buffer(tmp_path):
    from stable_baselines3 import SAC

    run = tmp_path / "sac"
    assert train_cli("--algo", "sac", "--timesteps", "400", "--n-envs", "2", "--run-dir", str(run)).returncode == 0
    first = json.loads((run / "run_info.json").read_text())["num_timesteps"]
    res = train_cli("--algo", "sac", "--resume", str(run), "--timesteps", "800")
    assert res.returncode == 0, res.stderr
    info = json.loads((run / "run_info.json").read_text())
    assert first >= 400 and info["num_timesteps"] >= 800
    model = SAC.load(run / "checkpoint.zip")
    model.load_replay_buffer(run / "checkpoint_replay_buffer.pkl")
    assert model.replay_buffer.size() * 2 >= 800  # 2 envs per slot: the buffer kept the first run's data


def test_bad_inputs_fail_fast_with_a_clear_message(tmp_path):
    res = train_cli("--algo", "dqn")
    assert res.returncode == 2 and "unknown algorithm 'dqn'" in res.stderr
    bad = tmp_path / "bad.yml"
    bad.write_text("MRQuarterCar-v0:\n  n_timesteps: 100\n  learning_rat: 0.1\n")
    res = train_cli("--algo", "ppo", "--config", str(bad), "--run-dir", str(tmp_path / "x"))
    assert res.returncode == 2 and "'learning_rat'" in res.stderr
    bad.write_text("MRQuarterCar-v0:\n  n_timesteps: 100\n  env_config: {reward: {wieghts: {}}}\n")
    res = train_cli("--algo", "ppo", "--config", str(bad), "--run-dir", str(tmp_path / "x"))
    assert res.returncode == 2 and "reward.wieghts" in res.stderr
    assert not (tmp_path / "x").exists()  # nothing half-made


def test_an_existing_run_folder_is_not_clobbered(tmp_path):
    run = tmp_path / "keep"
    run.mkdir()
    (run / "final_model.zip").write_text("precious")
    res = train_cli("--algo", "ppo", "--timesteps", "100", "--run-dir", str(run))
    assert res.returncode == 2 and "--force" in res.stderr
    assert (run / "final_model.zip").read_text() == "precious"
