"""``running_rms``: the sensors' running RMS as extra policy inputs (agents/sensor_history.py), in training
(DAgger, SB3) and in the benchmark's loader, which must act on the same features the run was validated on."""

import json

import numpy as np
import pytest
from scipy import signal

from agents.sensor_history import EPS, RunningRMS, history_vec_env
from agents.training import ConfigError

DAGGER = {"n_timesteps": 200, "n_envs": 2, "eval_episodes": 2, "expert": {"horizon": 5, "maxiter": 3}, "epochs": 20,
          "batch_size": 50, "policy_kwargs": {"net_arch": [16, 16]}, "running_rms": [0.05, 0.2],
          "env_config": {"episode_duration": 0.5}}


def test_the_features_are_each_readings_bias_corrected_exponential_rms():
    """Against scipy's first-order filter of the squares, divided by the window's weight so far."""
    rng = np.random.default_rng(0)
    obs = rng.normal(0.0, 1.0, (50, 3, 4)).astype(np.float32) * np.array([1.0, 1e-2, 3.0, 0.0], np.float32)
    taus, dt = [0.05, 0.3], 0.01
    rms = RunningRMS(taus, dt)
    got = np.stack([rms(o) for o in obs])  # (T, cars, 4 · 3)
    assert got.shape == (50, 3, 12)
    np.testing.assert_array_equal(got[:, :, :4], obs)
    for j, tau in enumerate(taus):
        a = np.exp(-dt / tau)
        mean_sq = signal.lfilter([1.0 - a], [1.0, -a], obs.astype(np.float64) ** 2, axis=0)
        weight = 1.0 - a ** np.arange(1, 51)
        want = np.log(np.sqrt(mean_sq / weight[:, None, None]) + EPS)
        np.testing.assert_allclose(got[:, :, 4 + 4 * j: 8 + 4 * j], want, rtol=1e-6, atol=1e-6)
    assert np.all(got[:, :, 7] == np.float32(np.log(EPS)))  # a reading at 0 throughout: finite, ln ε
    np.testing.assert_allclose(got[0, :, 4:8], np.log(np.abs(obs[0]) + EPS), rtol=1e-6)  # the first: ln|o₀|


def test_windows_restart_on_reset_per_row_and_on_a_new_batch_size_and_peek_moves_nothing():
    rms = RunningRMS([0.1], 0.01)
    ones, fives = np.ones((2, 3), np.float32), np.full((2, 3), 5.0, np.float32)
    first = rms(ones)
    rms(fives)
    peeked = rms.peek(1, ones[1])
    nxt = rms(ones)
    np.testing.assert_array_equal(peeked, nxt[1])  # peek is what the next call gives that row
    rms.reset_rows(np.array([0]))
    np.testing.assert_array_equal(rms(ones)[0], first[0])  # row 0 afresh
    assert not np.array_equal(rms(ones)[1], first[1])  # row 1 remembers the fives
    np.testing.assert_array_equal(rms(np.ones((3, 3), np.float32))[:2], np.vstack([first, first[:1]])[:2])
    rms.reset()
    np.testing.assert_array_equal(rms(ones), first)
    np.testing.assert_array_equal(rms(ones[0]), first[0])  # one car's (D,) reading


def test_the_sb3_wrapper_gives_a_finished_episode_its_own_windows_terminal_features():
    from mr_suspension_env.sb3_vec_env import SB3VecEnv

    venv = SB3VecEnv.make(2, config={"episode_duration": 0.05})  # 5 steps an episode
    mirror = RunningRMS([0.02], 0.01)
    env = history_vec_env(venv, RunningRMS([0.02], 0.01))
    assert env.observation_space.shape == (12,)
    env.seed(3)
    obs = env.reset()
    raw = venv.venv.batch.obs.copy()
    np.testing.assert_array_equal(obs, mirror(raw))
    for k in range(1, 8):
        obs, _, done, infos = env.step(np.full((2, 1), 1.0, np.float32))
        if k == 5:
            assert done.all()
            np.testing.assert_array_equal(infos[0]["terminal_observation"],
                                          mirror.peek(0, infos[0]["terminal_observation"][:6]))
            mirror.reset()
        np.testing.assert_array_equal(obs, mirror(obs[:, :6]))
        assert env.observation_space.contains(obs[0]), obs[0]
    env.close()


@pytest.mark.parametrize("bad", [[], [0.0], [-1.0], ["1"], 1.0, [float("nan")]])
def test_bad_running_rms_is_refused_naming_the_key(tmp_path, bad):
    from agents.training import train

    with pytest.raises(ConfigError, match="running_rms"):
        train("dagger", hyperparameters={**DAGGER, "running_rms": bad}, run_dir=tmp_path / "r", progress_bar=False)
    assert not (tmp_path / "r").exists()


def test_the_residual_search_and_the_vehicle_tasks_refuse_running_rms(tmp_path):
    from agents.training import load_hyperparameters, train

    hp = {**load_hyperparameters("residual"), "running_rms": [1.0]}
    with pytest.raises(ConfigError, match="unknown key 'running_rms' for residual"):
        train("residual", hyperparameters=hp, run_dir=tmp_path / "r", progress_bar=False)
    hp = {**load_hyperparameters("ppo", env_id="MRHalfCar-v0"), "running_rms": [1.0]}
    with pytest.raises(ConfigError, match=r"running_rms .*not MRHalfCar-v0"):
        train("ppo", hyperparameters=hp, run_dir=tmp_path / "h", progress_bar=False, env_id="MRHalfCar-v0")


def _loaded_return(run):
    from agents.policies import resolve_policies
    from agents.rollout import episode_returns
    from agents.training import VALIDATION_SEED
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    info = json.loads((run / "run_info.json").read_text())
    (_, policy, cfg), = resolve_policies([str(run)])
    cfg = merge_config(task_config("MRQuarterCar-v0"), {**info["hyperparameters"].get("env_config", {}), **cfg})
    return float(episode_returns(policy, cfg, info["validation"]["episodes"], VALIDATION_SEED).mean()), policy, info


def test_a_dagger_run_with_running_rms_is_fitted_on_and_evaluated_with_the_features(tmp_path):
    """The dataset holds the readings and their running RMS along each episode; the loaded model acts
    on the same features, so it reproduces the validation return the run recorded."""
    from agents.training import train

    summary = train("dagger", hyperparameters=DAGGER, run_dir=tmp_path / "r", progress_bar=False)
    data = np.load(tmp_path / "r" / "dagger_dataset.npz")
    x = data["observations"]
    assert x.shape[1] == 18  # 6 readings + 6 features per time constant
    cars, steps = 2, 50
    first_round = x[: cars * steps].reshape(steps, cars, 18)  # rounds × steps × cars, in that order
    mirror = RunningRMS(DAGGER["running_rms"], 0.01)
    want = np.stack([mirror(first_round[k, :, :6]) for k in range(steps)])
    np.testing.assert_allclose(first_round, want, rtol=1e-6, atol=1e-6)
    value, policy, info = _loaded_return(tmp_path / "r")
    assert policy.model.observation_space.shape == (18,) and info["hyperparameters"]["running_rms"] == [0.05, 0.2]
    assert value == pytest.approx(summary["best_validation_return"], rel=1e-9)
    policy.begin_episodes()
    without = info["hyperparameters"].copy()
    del without["running_rms"]
    (tmp_path / "r" / "run_info.json").write_text(json.dumps({**info, "hyperparameters": without}))
    from agents.suite import EvaluationError

    with pytest.raises(EvaluationError, match=r"shape \(18,\)"):
        _loaded_return(tmp_path / "r")


def test_a_ppo_run_with_running_rms_reproduces_its_validation_return(tmp_path):
    from agents.shipping import validation_return
    from agents.training import load_hyperparameters, train

    hp = {**load_hyperparameters("ppo"), "running_rms": [0.5], "n_timesteps": 512, "n_envs": 2, "n_steps": 256,
          "batch_size": 256, "eval_freq": 256, "eval_episodes": 2}
    summary = train("ppo", hyperparameters=hp, run_dir=tmp_path / "p", progress_bar=False)
    assert validation_return(tmp_path / "p") == pytest.approx(summary["best_validation_return"], rel=1e-6)
