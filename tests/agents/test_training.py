"""train.py: runs, resume, Ctrl-C, configs, and bad flags and files."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.training import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def train_cli(*args, timeout=600):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), "--no-progress", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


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


@pytest.mark.parametrize("algo", ["tqc", "crossq"])
def test_the_contrib_algorithms_learn_from_their_shipped_configs(algo, tmp_path):
    """configs/tqc.yml and crossq.yml as shipped, with a budget past learning_starts: the critics and
    the actor are updated, and the run folder loads as the benchmark loads it."""
    from agents.policies import TrainedPolicy
    from agents.training import load_hyperparameters, train

    hp = {**load_hyperparameters(algo), "n_timesteps": 400, "n_envs": 2, "learning_starts": 100, "eval_freq": 200,
          "eval_episodes": 2}
    summary = train(algo, hyperparameters=hp, run_dir=tmp_path / algo, progress_bar=False)
    assert summary["num_timesteps"] >= 400 and summary["best_validation_return"] < 0
    policy = TrainedPolicy(tmp_path / algo, 6)
    assert policy.model._n_updates > 0
    action, _ = policy.predict(np.zeros((3, 6), np.float32))
    assert action.shape == (3, 1) and np.all((action >= 0) & (action <= 2))  # SB3's rescaling onto the box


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


def _tiny_ppo(**extra):
    from agents.training import load_hyperparameters

    return {**load_hyperparameters("ppo"), "n_timesteps": 1024, "n_envs": 2, "n_steps": 64, "batch_size": 64,
            "n_epochs": 1, "eval_freq": 128, "eval_episodes": 2, "checkpoint_freq": 128,
            "policy_kwargs": {"net_arch": [8]}, "env_config": {"episode_duration": 1.0}, **extra}


def _monitor_rows(run):
    lines = (run / "monitor.csv").read_text().splitlines()
    return [line for line in lines[2:] if line]  # after the JSON line and the column names


def test_resume_after_an_interruption_loses_no_history_and_keeps_the_best_model(tmp_path):
    import numpy as np

    from agents.training import train

    run = tmp_path / "run"
    evals = []

    def stop_at_third(step, mean_return):
        evals.append(mean_return)
        if len(evals) == 3:
            raise KeyboardInterrupt
        return True

    first = train("ppo", hyperparameters=_tiny_ppo(), run_dir=run, progress_bar=False, after_eval=stop_at_third)
    assert first["interrupted"] and first["best_validation_return"] == max(evals)
    before_rows = _monitor_rows(run)
    best_before = (run / "best_model.zip").read_bytes()
    with np.load(run / "evaluations" / "evaluations.npz") as data:
        k = len(data["timesteps"])
    assert k == 3 and before_rows

    second = train("ppo", resume=run, progress_bar=False)
    assert not second["interrupted"] and second["num_timesteps"] >= 1024
    with np.load(run / "evaluations" / "evaluations.npz") as data:
        steps, means = data["timesteps"], data["results"].mean(axis=1)
    assert len(steps) > k and np.all(np.diff(steps) > 0)  # the first part is still there, then the rest
    assert np.allclose(means[:k], evals)
    assert second["best_validation_return"] == max(means)  # the best over the whole run, not the resumed part
    beaten = max(means[k:]) > max(means[:k])
    assert ((run / "best_model.zip").read_bytes() != best_before) == beaten  # replaced only by a better one
    after_rows = _monitor_rows(run)
    assert after_rows[: len(before_rows)] == before_rows and len(after_rows) > len(before_rows)
    assert json.loads((run / "run_info.json").read_text())["best_validation_return"] == max(means)


CTRL_C = """
import os, signal, sys
from agents import train_cli, training

real = training._atomic_save
pressed = []


def nop():
    pass


class Finaliser:  # a SIGINT that Python handles inside a __del__, as the garbage collector runs them
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
        nop()  # a Python call: the pending signal is handled here, inside the finaliser


def atomic_save(save, path):  # the user presses Ctrl-C once, right after the first checkpoint
    real(save, path)
    if path.name == training.CHECKPOINT and not pressed:
        pressed.append(path)
        if sys.argv[1] == "finaliser":
            Finaliser()
        else:
            os.kill(os.getpid(), signal.SIGINT)


training._atomic_save = atomic_save
sys.exit(train_cli.main(sys.argv[2:]))
"""


@pytest.mark.parametrize("where", ["step", "finaliser"])
def test_ctrl_c_saves_a_checkpoint_and_exits_130(tmp_path, where):
    """Ctrl-C stops training at the next step, saves a checkpoint and exits 130; also when Python handles
    the signal inside a finaliser, where a KeyboardInterrupt would be printed as ignored and lost (the
    run then trained on to its budget: a test of this ran into its timeout once in a full-suite run)."""
    import yaml

    run = tmp_path / "run"
    (tmp_path / "ppo.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": _tiny_ppo(n_timesteps=10**7)}))
    res = subprocess.run([sys.executable, "-c", CTRL_C, where, "--no-progress", "--algo", "ppo", "--config",
                          str(tmp_path / "ppo.yml"), "--run-dir", str(run)], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert res.returncode == 130, res.stderr
    assert f"--resume {run}" in res.stderr and (run / "checkpoint.zip").exists()
    info = json.loads((run / "run_info.json").read_text())
    assert info["interrupted"] is True and info["num_timesteps"] < 10**4


def test_training_leaves_the_ctrl_c_handler_as_it_found_it(tmp_path):
    import signal

    from agents.training import train

    before = signal.getsignal(signal.SIGINT)
    train("ppo", hyperparameters=_tiny_ppo(n_timesteps=128), run_dir=tmp_path / "run", progress_bar=False)
    assert signal.getsignal(signal.SIGINT) is before


def test_training_on_v1_records_its_env_id(tmp_path):
    from agents.training import _make_vec
    from mr_suspension_env.vector_env import MRQuarterCarV1VectorEnv

    run = tmp_path / "v1"
    res = train_cli("--algo", "ppo", "--env-id", "MRQuarterCar-v1", "--timesteps", "200", "--n-envs", "2",
                    "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    info = json.loads((run / "run_info.json").read_text())
    assert info["env_id"] == "MRQuarterCar-v1"
    assert "MRQuarterCar-v1" in (run / "config.yml").read_text()
    venv = _make_vec(2, {}, env_id="MRQuarterCar-v1")
    assert isinstance(venv.venv, MRQuarterCarV1VectorEnv)
    venv.close()
    res = train_cli("--algo", "ppo", "--env-id", "MRQuarterCar-v1", "--sweep", "--run-dir", str(tmp_path / "s"))
    assert res.returncode == 2 and "--env-id" in res.stderr


def test_a_frame_stacked_run_is_evaluated_on_the_history_it_was_trained_on(tmp_path):
    """``frame_stack: 3``: SB3's VecFrameStack in training; TrainedPolicy stacks the same way, so the
    benchmark's rollout reproduces the validation return the run recorded."""
    from agents.policies import TrainedPolicy
    from agents.shipping import validation_return
    from agents.training import load_hyperparameters, train

    hp = {**load_hyperparameters("ppo"), "frame_stack": 3, "n_timesteps": 512, "n_envs": 2, "n_steps": 256,
          "batch_size": 256, "eval_freq": 256, "eval_episodes": 2}
    summary = train("ppo", hyperparameters=hp, run_dir=tmp_path / "stacked", progress_bar=False)
    policy = TrainedPolicy(tmp_path / "stacked", 6)
    assert policy.model.observation_space.shape == (18,)
    assert validation_return(tmp_path / "stacked") == pytest.approx(summary["best_validation_return"], rel=1e-6)
    first, _ = policy.predict(np.ones((2, 6), np.float32))
    policy.predict(np.full((2, 6), 5.0, np.float32))
    policy.begin_episodes()  # a new episode forgets the old history
    assert np.array_equal(policy.predict(np.ones((2, 6), np.float32))[0], first)
    with pytest.raises(ConfigError, match="frame_stack"):
        train("ppo", hyperparameters={**hp, "frame_stack": 0}, run_dir=tmp_path / "bad", progress_bar=False)


def test_a_recurrent_run_carries_its_memory_and_is_evaluated_as_it_was_validated(tmp_path):
    """``recurrentppo`` (configs/recurrentppo.yml): TrainedPolicy carries the LSTM state from step to step
    and clears it for new episodes, so the benchmark's rollout reproduces the recorded validation return."""
    from agents.policies import TrainedPolicy
    from agents.shipping import validation_return
    from agents.training import load_hyperparameters, train

    hp = {**load_hyperparameters("recurrentppo"), "n_timesteps": 256, "n_envs": 2, "n_steps": 128,
          "batch_size": 128, "n_epochs": 1, "eval_freq": 256, "eval_episodes": 2}
    summary = train("recurrentppo", hyperparameters=hp, run_dir=tmp_path / "lstm", progress_bar=False)
    assert validation_return(tmp_path / "lstm") == pytest.approx(summary["best_validation_return"], rel=1e-6)
    policy = TrainedPolicy(tmp_path / "lstm", 6)
    ones, fives = np.ones((2, 6), np.float32), np.full((2, 6), 5.0, np.float32)

    def memory_after(*observations):
        policy.begin_episodes()
        for obs in observations:
            action, _ = policy.predict(obs)
        assert action.shape == (2, 1)
        return np.concatenate([np.ravel(h) for pair in policy._memory[0] for h in pair])

    assert np.array_equal(memory_after(ones, ones), memory_after(ones, ones))  # begin_episodes forgets
    assert not np.array_equal(memory_after(fives, ones), memory_after(ones, ones))  # the state holds the past
    with pytest.raises(ConfigError, match="MlpLstmPolicy"):
        train("recurrentppo", hyperparameters={**hp, "policy": "MlpPolicy"}, run_dir=tmp_path / "bad",
              progress_bar=False)


def test_the_discount_ablation_is_ppo_yml_with_another_gamma_and_preview_ppo_shares_its_settings():
    from agents.training import load_hyperparameters

    shipped = load_hyperparameters("ppo")
    ablation = load_hyperparameters("ppo", ROOT / "configs/ablations/ppo_gamma0.99.yml")
    assert {k: v for k, v in ablation.items() if shipped.get(k) != v} == {"gamma": 0.99}
    assert set(ablation) == set(shipped)
    assert load_hyperparameters("ppo", env_id="MRQuarterCarPreview-v0") == shipped
    observability = load_hyperparameters("ppo", ROOT / "configs/ablations/ppo_full_state.yml")
    assert {k: v for k, v in observability.items() if shipped.get(k) != v} == {
        "env_config": {"observation": {"full_state": True}}}
    rewards = load_hyperparameters("ppo", ROOT / "configs/ablations/ppo_obs_norm_only.yml")
    assert {k: v for k, v in rewards.items() if shipped.get(k) != v} == {
        "normalize": {"norm_obs": True, "norm_reward": False}}
    history = load_hyperparameters("ppo", ROOT / "configs/ablations/ppo_frame_stack4.yml")
    assert {k: v for k, v in history.items() if shipped.get(k) != v} == {"frame_stack": 4}
    noise = load_hyperparameters("ppo", ROOT / "configs/ablations/ppo_sensor_noise.yml")
    evaluated_with = yaml.safe_load((ROOT / "configs/ablations/sensor_noise.yml").read_text())
    assert {k: v for k, v in noise.items() if shipped.get(k) != v} == {"env_config": evaluated_with}


def test_the_no_preview_dagger_ablations_each_change_only_what_they_are_named_for():
    from agents.imitation import check_dagger
    from agents.training import load_hyperparameters

    def expert(base, **change):
        return lambda hp: {"expert": {**hp[base]["expert"], **change}}

    # (config, the config it builds on, what it changes there); None: the shipped configs/dagger.yml
    chain = [
        ("dagger_no_preview_expert", None, expert(None, road="scenarios", scenarios=8)),
        ("dagger_no_preview_principal", "dagger_no_preview_expert", expert("dagger_no_preview_expert",
                                                                           futures="principal")),
        ("dagger_principal_cost", "dagger_no_preview_principal", lambda hp: {"loss": "cost"}),
        ("dagger_principal_rms", "dagger_no_preview_principal", lambda hp: {"running_rms": [3.0]}),
        ("dagger_principal_cost_rms", "dagger_principal_cost", lambda hp: {"running_rms": [3.0]}),
        ("dagger_conditioned_cost", "dagger_principal_cost", expert("dagger_principal_cost", futures="conditioned")),
        ("dagger_conditioned4_cost", "dagger_conditioned_cost", expert("dagger_conditioned_cost", past_stride=4)),
    ]
    hp = {None: load_hyperparameters("dagger", env_id="MRQuarterCar-v0")}
    for name, base, change in chain:
        hp[name] = load_hyperparameters("dagger", ROOT / f"configs/ablations/{name}.yml", env_id="MRQuarterCar-v0")
        assert {k: v for k, v in hp[name].items() if hp[base].get(k) != v} == change(hp), name
        check_dagger(hp[name], f"{name}.yml")
