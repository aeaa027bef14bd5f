"""One episode length everywhere: episode_duration × control_frequency, whatever the control rate."""

import csv

import gymnasium as gym
import numpy as np
import pytest

import mr_suspension_env  # noqa: F401  (registers the env)
from mr_suspension_env.sb3_vec_env import SB3VecEnv

RATES = [50.0, 200.0]


def _episode_length(env) -> int:
    env.reset(seed=0)
    for k in range(1, 10_000):
        *_, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        if terminated or truncated:
            return k
    raise AssertionError("no episode end")


@pytest.mark.parametrize("rate", RATES)
def test_single_env_runs_ten_seconds_at_any_control_rate(rate):
    env = gym.make("MRQuarterCar-v0", config={"control_frequency": rate})
    steps = _episode_length(env)
    assert steps == round(10.0 * rate)
    assert env.unwrapped.max_episode_steps == steps
    env.close()


def test_single_env_follows_episode_duration():
    env = gym.make("MRQuarterCar-v0", config={"episode_duration": 2.5})
    assert _episode_length(env) == 250


@pytest.mark.parametrize("rate", RATES)
def test_vector_env_and_sb3_adapter_truncate_at_ten_seconds(rate):
    venv = gym.make_vec("MRQuarterCar-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        config={"control_frequency": rate})
    venv.reset(seed=0)
    n = round(10.0 * rate)
    for k in range(1, n + 1):
        *_, terminated, truncated, info = venv.step(np.zeros((3, 1)))
        assert not terminated.any()
        assert truncated.all() == (k == n), k
    assert np.allclose(info["final_info"]["time"][0], 10.0)
    venv.close()
    sb3 = SB3VecEnv.make(2, config={"control_frequency": rate})
    sb3.reset()
    dones = [sb3.step(np.zeros((2, 1), np.float32))[2].all() for _ in range(n)]
    assert dones[-1] and not any(dones[:-1])
    sb3.close()


@pytest.mark.parametrize("rate", RATES)
def test_evaluation_histories_cover_the_suite_duration_at_the_policy_rate(rate):
    from agents.baselines import make_controller
    from agents.evaluation import Suite, run_policy

    suite = Suite({"iso-c": {"type": "iso8608", "road_class": "C", "speed": 20.0}}, (1,), 4.0)
    rows, hist = run_policy(make_controller("skyhook"), {"control_frequency": rate}, suite)
    assert hist["a_body"].shape == (1, round(4.0 * rate))
    assert hist["control_frequency"] == rate
    assert np.isfinite(rows[0]["acc_aw"]) and rows[0]["acc_aw"] > 0


def test_evaluation_uses_the_env_configs_vehicle_for_the_tire_load():
    from agents.baselines import make_controller
    from agents.evaluation import Suite, run_policy
    from mr_suspension_env.params import VehicleParams

    suite = Suite({"iso-c": {"type": "iso8608", "road_class": "C", "speed": 20.0}}, (1,), 2.0)
    rows, hist = run_policy(make_controller("passive"), {"damper": "passive", "vehicle": {"body_mass": 480.0}}, suite)
    load = VehicleParams(body_mass=480.0).static_tire_load  # the configured car's, not the default car's
    assert rows[0]["dtl_rms_ratio"] == pytest.approx(np.sqrt(np.mean(hist["dtl"][0] ** 2)) / load, rel=1e-9)


@pytest.mark.parametrize("rate", RATES)
def test_training_episodes_last_ten_seconds(rate, tmp_path):
    from agents.training import load_hyperparameters, train

    hp = load_hyperparameters("ppo")
    hp.update(n_timesteps=round(10.0 * rate) * 2 + 64, n_envs=2, n_steps=64, batch_size=64, eval_freq=10**6,
              eval_episodes=1, env_config={"control_frequency": rate})
    train("ppo", hyperparameters=hp, run_dir=tmp_path / "run", progress_bar=False)
    with (tmp_path / "run" / "monitor.csv").open() as fh:
        next(fh)  # the JSON header line
        lengths = {int(row["l"]) for row in csv.DictReader(fh)}
    assert lengths == {round(10.0 * rate)}
