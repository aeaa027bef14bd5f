"""``MRHalfCar-v0`` and ``MRFullCar-v0``: the checkers, determinism, the reward's terms, the action's
order, the passive variant, the vector env against the single env, the SB3 adapter, bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env.roads import BumpRoad
from mr_suspension_env.sb3_vec_env import SB3VecEnv
from mr_suspension_env.vehicles.roads import TwoTrackISO8608Road
from mr_suspension_env.vehicles.vector_env import MRFullCarVectorEnv

IDS = ("MRHalfCar-v0", "MRFullCar-v0")


def _run(env, seed, steps, volts=None):
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        a = env.action_space.sample() if volts is None else volts
        obs, r, _, _, info = env.step(a)
        out.append(obs)
        rewards.append(r)
    return np.array(out), np.array(rewards), info


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_checkers_pass(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(env_id).unwrapped, warn=False)
    assert env.action_space.shape == (len(env.unwrapped.vehicle.params.corner_names),)
    assert env.observation_space.shape == (6 * env.action_space.shape[0],)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_episode_and_truncation_at_the_episode_length(env_id):
    env = gym.make(env_id, config={"episode_duration": 0.5})
    a = _run(env, 3, 50)
    b = _run(env, 3, 50)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    c = _run(env, 4, 50)
    assert not np.array_equal(a[1], c[1])
    env.reset(seed=0)
    for k in range(50):
        *_, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
        assert truncated == (k == 49)


def test_reward_is_the_weighted_sum_of_its_named_terms():
    env = gym.make("MRHalfCar-v0", config={"road": BumpRoad(0.05, 1.5, 15.0, 0.2)})
    env.reset(seed=0)
    weights = env.unwrapped.config["reward"]["weights"]
    assert set(weights) == {"heave", "pitch", "sws", "dtl"}
    seen = 0.0
    for _ in range(60):
        _, r, _, _, info = env.step(np.array([1.0, 0.5], np.float32))
        assert r == pytest.approx(-sum(weights[k] * t for k, t in info["reward_terms"].items()), rel=1e-12)
        seen += info["reward_terms"]["pitch"]
        assert info["dtl"].shape == (2,) and info["airborne"].shape == (2,)
    assert seen > 0.0


def test_the_rear_damper_acts_on_the_rear_corner():
    """Locking the rear damper (2 V) changes the rear's suspension travel on a bump more than the
    front's, and the front command the front's more: the action's order is front, rear."""
    road = {"type": "bump", "height": 0.05, "length": 1.5, "speed": 15.0, "start": 0.2}

    def travel(volts):
        env = gym.make("MRHalfCar-v0", config={"road": road, "episode_duration": 1.0})
        env.reset(seed=0)
        peak = np.zeros(2)
        for _ in range(100):
            *_, info = env.step(np.asarray(volts, np.float32))
            peak = np.maximum(peak, np.abs(info["sws"]))
        return peak

    base, front, rear = travel([0.0, 0.0]), travel([2.0, 0.0]), travel([0.0, 2.0])
    assert abs(front[0] - base[0]) > abs(front[1] - base[1])
    assert abs(rear[1] - base[1]) > abs(rear[0] - base[0])


@pytest.mark.parametrize("env_id", IDS)
def test_passive_car_ignores_the_action(env_id):
    env = gym.make(env_id, config={"damper": "passive", "episode_duration": 0.3})
    n = env.action_space.shape
    a = _run(env, 1, 30, np.zeros(n, np.float32))
    b = _run(env, 1, 30, np.full(n, 2.0, np.float32))
    assert np.array_equal(a[1], b[1])


def test_full_car_reward_has_roll_and_its_roads_two_paths():
    env = gym.make("MRFullCar-v0")
    env.reset(seed=2)
    assert set(env.unwrapped.config["reward"]["weights"]) == {"heave", "pitch", "roll", "sws", "dtl"}
    left, right = env.unwrapped.road
    t = np.linspace(0.0, 5.0, 501)
    assert 0.1 < np.corrcoef(left.position(t), right.position(t))[0, 1] < 0.999  # coherent, not copied
    rolled = 0.0
    for _ in range(100):
        *_, info = env.step(np.ones(4, np.float32))
        rolled += info["reward_terms"]["roll"]
    assert rolled > 0.0
    env.reset(options={"road": TwoTrackISO8608Road("C", 15.0, 10.0, seed=1)})
    env.reset(options={"road": {"type": "two-track", "road_class": "B", "speed": 25.0, "seed": 2}})
    with pytest.raises(ValueError, match="two-track road"):
        env.reset(options={"road": {"type": "two-track", "lanes": 3}})


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_cars_are_the_single_env_with_their_seeds(env_id):
    """Car i of a vector env seeded s is the single env seeded s + i, step for step, across an autoreset."""
    cfg = {"episode_duration": 0.2}
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point", config=cfg)
    single = gym.make(env_id, config=cfg)
    obs_v, _ = venv.reset(seed=10)
    obs_s, _ = single.reset(seed=12)
    assert np.array_equal(obs_v[2], obs_s)
    rng = np.random.default_rng(0)
    for k in range(20):
        acts = (2.0 * rng.random(venv.action_space.shape)).astype(np.float32)
        obs_v, rew_v, _, trunc_v, info = venv.step(acts)
        obs_s, rew_s, _, trunc_s, info_s = single.step(acts[2])
        assert rew_v[2] == rew_s and trunc_v[2] == trunc_s
        if trunc_s:
            assert np.array_equal(info["final_obs"][2], obs_s) and info["final_info"]["time"][2] == info_s["time"]
            assert k == 19
        else:
            assert np.array_equal(obs_v[2], obs_s)


def test_sb3_adapter_runs_the_full_car_vector_env():
    from stable_baselines3 import PPO

    venv = SB3VecEnv(MRFullCarVectorEnv(4, config={"episode_duration": 0.3}))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0)
    model.learn(96)
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert obs.shape == (4, 24) and action.shape == (4, 4)
    venv.step_async(action)
    *_, dones, infos = venv.step_wait()
    assert dones.shape == (4,) and len(infos) == 4


@pytest.mark.parametrize(("config", "match"), [
    ({"wheels": 3}, "config key 'wheels' is unknown"),
    ({"front_axle": {"wheel_mass": -1.0}}, "AxleParams.wheel_mass"),
    ({"rear_axle": {"tire_damping": -3.0}}, "AxleParams.tire_damping"),
    ({"limits": {"stop_stroke": 0.0}}, "stop_stroke"),
    ({"body": {"pitch_inertia": float("nan")}}, "HalfCarParams.pitch_inertia"),
    ({"body": {"roll_inertia": 400.0}}, "config key 'body.roll_inertia' is unknown"),
    ({"reward": {"weights": {"roll": 1.0}}}, "reward.weights.roll"),
    ({"substeps": 0}, "config 'substeps'"),
    ({"reward": {"a_ref": 1e-200}}, r"reward.a_ref.*overflows"),
    ({"reward": {"a_ref": 1e-200, "weights": {"heave": 0.0}}}, r"reward.a_ref.*overflows"),
    ({"reward": {"sws_limit": float("inf")}}, "reward.sws_limit"),
    ({"initial_voltage": 5.0}, "initial_voltage"),
    ({"road_sampler": {"classes": ["Z"]}}, "road_sampler.classes"),
])
def test_bad_config_is_named(config, match):
    with pytest.raises(ValueError, match=match):
        gym.make("MRHalfCar-v0", config=config)


def test_bad_full_car_config_is_named():
    with pytest.raises(ValueError, match=r"FullCarParams\.roll_inertia"):
        gym.make("MRFullCar-v0", config={"body": {"roll_inertia": 0.0}})
    with pytest.raises(ValueError, match="num_envs"):
        gym.make_vec("MRFullCar-v0", num_envs=0, vectorization_mode="vector_entry_point")
    venv = gym.make_vec("MRFullCar-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        venv.step(np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError, match=r"finite, got nan at index \(1, 3\)"):
        venv.step(np.array([[0, 0, 0, 0], [0, 0, 0, np.nan]], np.float32))


@pytest.mark.parametrize(("action", "match"), [
    (np.array([np.nan, 0.0]), "finite"), (np.zeros(3), r"shape \(2,\)"), ("1.0", "shape"), (1.0, "shape"),
])
def test_bad_action_is_named(action, match):
    env = gym.make("MRHalfCar-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


@pytest.mark.parametrize("env_id", IDS)
def test_default_weights_balance_the_passive_cars_terms(env_id):
    """The documented rule (vehicles.config.REWARD_WEIGHTS): on training roads the passive car's weighted
    sws and dtl terms each about equal its comfort terms together (within 25 % on 16 roads)."""
    venv = gym.make_vec(env_id, num_envs=16, vectorization_mode="vector_entry_point", config={"damper": "passive"})
    venv.reset(seed=7)
    weights = venv.config["reward"]["weights"]
    sums = dict.fromkeys(weights, 0.0)
    for _ in range(1000):
        *_, info = venv.step(np.zeros(venv.action_space.shape, np.float32))
        for k in sums:
            sums[k] += weights[k] * info["reward_terms"][k].mean()
    comfort = sum(v for k, v in sums.items() if k not in ("sws", "dtl"))
    assert sums["sws"] == pytest.approx(comfort, rel=0.25) and sums["dtl"] == pytest.approx(comfort, rel=0.25)


@pytest.mark.parametrize(("env_id", "width"), [("MRHalfCar-v0", 420), ("MRFullCar-v0", 840)])
def test_rgb_array_frames_show_the_car_moving(env_id, width):
    env = gym.make(env_id, render_mode="rgb_array", config={"road": BumpRoad(0.08, 1.0, 10.0, 0.1)})
    env.reset(seed=0)
    first = env.render()
    for _ in range(25):
        env.step(np.ones(env.action_space.shape, np.float32))
    frame = env.render()
    assert frame.shape == (400, width, 3) and frame.dtype == np.uint8
    assert not np.array_equal(first, frame)
    with pytest.raises(ValueError, match="render_mode"):
        type(env.unwrapped)(render_mode="human")


def test_block_kernel_path_gives_each_car_its_serial_trajectory():
    """From vehicles.kernel.PARALLEL_MIN_CARS cars on, blocks of cars run in SIMD form on several threads:
    each car's observations and rewards as alone, to rounding (tests/vehicles/test_blocks.py)."""
    big = gym.make_vec("MRFullCar-v0", num_envs=64, vectorization_mode="vector_entry_point")
    small = gym.make_vec("MRFullCar-v0", num_envs=3, vectorization_mode="vector_entry_point")
    big.reset(seed=0)
    small.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(30):
        acts = (2.0 * rng.random((64, 4))).astype(np.float32)
        obs_b, rew_b, *_ = big.step(acts)
        obs_s, rew_s, *_ = small.step(acts[:3])
        assert np.allclose(obs_b[:3], obs_s, rtol=1e-5, atol=1e-6) and np.allclose(rew_b[:3], rew_s, rtol=1e-9)


@pytest.mark.parametrize("env_id", IDS)
def test_stepping_on_past_the_episode_end_reads_on_along_the_road(env_id):
    """Gymnasium leaves steps after truncation to the user: the car drives on along its road (the next
    window of it), as a longer episode would, and never reads past its buffer."""
    road = {"type": "two-track" if env_id == "MRFullCar-v0" else "iso8608", "road_class": "C", "speed": 20.0,
            "seed": 4, "duration": 2.0}
    short = gym.make(env_id, config={"episode_duration": 0.5, "road": road})
    long = gym.make(env_id, config={"episode_duration": 1.0, "road": road})
    short.reset(seed=0)
    long.reset(seed=0)
    acts = np.full(short.action_space.shape, 0.7, np.float32)
    for k in range(90):
        obs_s, *_ = short.step(acts)
        obs_l, *_ = long.step(acts)
        assert np.allclose(obs_s, obs_l, rtol=1e-6, atol=1e-9), k


def test_a_long_episode_holds_a_bounded_road_window():
    from mr_suspension_env.batch import BUFFER_STEPS

    env = gym.make("MRFullCar-v0", config={"episode_duration": 1e5})  # 10⁷ steps: the whole road would be 2.6 GB
    env.reset(seed=0)
    batch = env.unwrapped.batch
    assert batch.road.shape[2] == 2 * batch.m * BUFFER_STEPS + 1
    obs, reward, *_ = env.step(np.ones(4, np.float32))
    assert np.isfinite(reward) and np.all(np.isfinite(obs))
