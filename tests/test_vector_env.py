"""The native vector env: batched spaces, autoreset against the single env, modes, bad input, SB3."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mr_suspension_env  # noqa: F401
from mr_suspension_env.sb3_vec_env import SB3VecEnv
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv


def _make_vec(n, **kw):
    return gym.make_vec("MRQuarterCar-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw)


def test_make_vec_native_declares_autoreset_and_batched_spaces():
    venv = _make_vec(4)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert venv.action_space.shape == (4, 1) and venv.observation_space.shape == (4, 6)
    assert venv.unwrapped.max_episode_steps == 1000
    obs, info = venv.reset(seed=0)
    assert obs.shape == (4, 6) and obs.dtype == np.float32 and "a_body" in info


def test_vector_transitions_equal_single_env_transitions_across_autoreset():
    n, steps, horizon = 3, 130, 50  # 2 autoresets per car
    venv = _make_vec(n, max_episode_steps=horizon)
    singles = [gym.make("MRQuarterCar-v0", max_episode_steps=horizon) for _ in range(n)]
    v_obs, _ = venv.reset(seed=10)
    s_obs = [env.reset(seed=10 + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(v_obs, np.stack(s_obs))
    actions = np.random.default_rng(0).uniform(0, 2, (steps, n, 1)).astype(np.float32)
    for t in range(steps):
        v_obs, v_rew, v_term, v_trunc, v_info = venv.step(actions[t])
        for i, env in enumerate(singles):
            obs, rew, term, trunc, info = env.step(actions[t, i])
            assert (term, trunc) == (v_term[i], v_trunc[i])
            assert rew == v_rew[i]
            if term or trunc:
                np.testing.assert_array_equal(v_info["final_obs"][i], obs)
                assert v_info["final_info"]["sws"][i] == info["sws"]
                obs, _ = env.reset()
            np.testing.assert_array_equal(v_obs[i], obs)


def test_a_large_vector_env_matches_single_envs_to_rounding():
    from mr_suspension_env import kernel

    n, steps = kernel.PARALLEL_MIN_CARS, 200  # the SIMD path of the kernel
    venv = _make_vec(n)
    venv.reset(seed=40)
    picks = (0, 31, n - 1)
    singles = {i: gym.make("MRQuarterCar-v0") for i in picks}
    for i, env in singles.items():
        env.reset(seed=40 + i)
    actions = np.random.default_rng(1).choice([0.0, 2.0], (steps, n, 1)).astype(np.float32)
    for t in range(steps):
        v_obs, v_rew, *_ = venv.step(actions[t])
        for i, env in singles.items():
            obs, rew, *_ = env.step(actions[t, i])
            np.testing.assert_allclose(v_obs[i], obs, rtol=1e-5, atol=1e-7)  # float32 observations
            assert v_rew[i] == pytest.approx(rew, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_sync_and_async_modes(mode):
    venv = gym.make_vec("MRQuarterCar-v0", num_envs=2, vectorization_mode=mode)
    native = MRQuarterCarVectorEnv(2)
    obs, _ = venv.reset(seed=1)
    ref, _ = native.reset(seed=1)
    assert np.array_equal(obs, ref)
    actions = np.array([[0.0], [2.0]], np.float32)
    for _ in range(5):
        obs, rew, _term, _trunc, _ = venv.step(actions)
        ref, ref_rew, *_ = native.step(actions)
    assert obs.shape == (2, 6)  # car i of every vectorisation mode is the single env seeded 1 + i
    assert np.array_equal(obs, ref) and np.array_equal(rew, ref_rew)
    assert not np.array_equal(obs[0], obs[1])  # 0 V and 2 V: the cars really differ
    venv.close()


def test_vector_bad_actions_and_options():
    venv = MRQuarterCarVectorEnv(3)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="car 1 got nan"):
        venv.step(np.array([[0.0], [np.nan], [1.0]]))
    with pytest.raises(ValueError, match=r"shape \(3, 1\) or \(3,\)"):
        venv.step(np.zeros(4))
    with pytest.raises(ValueError, match="3 roads"):
        venv.reset(options={"roads": ["paper-step"]})
    with pytest.raises(ValueError, match="num_envs"):
        MRQuarterCarVectorEnv(0)


def test_reset_mask_resets_only_the_masked_cars():
    venv = MRQuarterCarVectorEnv(2, max_episode_steps=None)
    venv.reset(seed=0)
    for _ in range(10):
        venv.step(np.ones((2, 1)))
    obs, _ = venv.reset(options={"reset_mask": np.array([True, False])})
    assert np.all(obs[0] == 0) and np.any(obs[1] != 0)


def test_extreme_inputs_give_no_non_finite_value_and_stay_in_the_box():
    # 10⁶ car steps: class H at 40 m/s and ±0.2 m steps, bang-bang commands.
    n, steps = 1000, 1000
    cfg = {"observation": {"full_state": True, "damper_force": True, "preview_steps": 1}}
    venv = MRQuarterCarVectorEnv(n, config=cfg, max_episode_steps=steps)
    roads = [{"type": "iso8608", "road_class": "H", "speed": 40.0, "seed": i} for i in range(n // 2)]
    roads += [{"type": "step", "height": 0.2 if i % 2 else -0.2, "time": 0.01 * (i % 500)} for i in range(n - n // 2)]
    obs, _ = venv.reset(seed=0, options={"roads": roads})
    rng = np.random.default_rng(0)
    low, high = venv.single_observation_space.low, venv.single_observation_space.high
    for _ in range(steps):
        obs, rew, _term, _trunc, info = venv.step(rng.choice([0.0, 2.0], (n, 1)))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
        assert (obs >= low).all() and (obs <= high).all()
        assert np.isfinite(info["damper_force"]).all() and np.isfinite(info["dtl"]).all()


def test_sb3_adapter_runs_ppo_and_reports_terminal_observations():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    env = SB3VecEnv.make(4, max_episode_steps=20)
    env.seed(3)
    obs = env.reset()
    assert obs.shape == (4, 6)
    for _t in range(20):
        obs, _rew, dones, infos = env.step(np.ones((4, 1), np.float32))
    assert dones.all() and all(info["TimeLimit.truncated"] for info in infos)
    assert all(info["terminal_observation"].shape == (6,) for info in infos)
    assert np.all(obs == 0)  # already the next episode's first observation
    model = PPO("MlpPolicy", VecMonitor(env), n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps >= 256


def test_sb3_adapter_can_widen_the_action_box_below_zero_volts():
    env = SB3VecEnv.make(2, action_low=-2.0)
    assert env.action_space.low[0] == -2.0 and env.action_space.high[0] == 2.0
    env.reset()
    env.step(np.array([[-1.5], [1.0]], np.float32))
    np.testing.assert_array_equal(env.venv._batch._volts[:, 0], [0.0, 1.0])  # below 0 V means off
    with pytest.raises(ValueError, match="action_low"):
        SB3VecEnv.make(1, action_low=0.5)
