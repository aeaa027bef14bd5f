"""MRQuarterCar-v0, the single env: Gymnasium's checker, spaces, episodes, bad input."""

import copy
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import mr_suspension_env  # noqa: F401  (registers the env)
from mr_suspension_env.env import MRQuarterCarEnv
from mr_suspension_env.roads import HarmonicRoad


def test_registration_works_without_prior_import_and_is_idempotent():
    code = (
        "import gymnasium as gym; env = gym.make('mr_suspension_env:MRQuarterCar-v0'); "
        "import importlib, mr_suspension_env; importlib.reload(mr_suspension_env); "
        "print(env.unwrapped.max_episode_steps, env.action_space, env.observation_space.shape)"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split()[0] == "1000"
    spec = gym.spec("MRQuarterCar-v0")
    assert spec.vector_entry_point.endswith("MRQuarterCarVectorEnv")


def test_spaces_and_action_handling():
    env = gym.make("MRQuarterCar-v0")
    assert env.action_space.low[0] == 0.0 and env.action_space.high[0] == 2.0
    assert env.action_space.dtype == np.float32 and env.observation_space.dtype == np.float32
    assert env.observation_space.shape == (6,) and np.isfinite(env.observation_space.high).all()
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([5.0], np.float32))
    assert info["voltage"] == 2.0  # clipped to the box
    _, _, _, _, info = env.step(-1.0)
    assert info["voltage"] == 0.0
    for bad in (np.array([np.nan], np.float32), np.inf, [np.nan]):
        with pytest.raises(ValueError, match="finite"):
            env.step(bad)
    with pytest.raises(ValueError, match="one voltage"):
        env.step(np.array([1.0, 2.0]))


def test_v_max_comes_from_the_damper_parameters():
    env = MRQuarterCarEnv(config={"mr_damper": {"v_max": 5.0}})
    assert env.action_space.high[0] == 5.0 and env.observation_space.high[5] == 5.0


# The one documented allow-list entry: both checkers advise a [-1, 1] (or [0, 1]) action box; ours is
# in volts on purpose, [0, v_max].
ACTION_BOX_ADVICE = "symmetric and normalized"


# gym.make of v0 notes that v1 exists (Gymnasium's notice for every older version); v0 stays supported.
NEWER_VERSION_NOTICE = "is out of date. You should consider upgrading to version `v1`"


@pytest.mark.parametrize("version", ["v0", "v1"])
def test_gymnasium_check_env_with_warnings_as_errors(version):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(gym.make(f"MRQuarterCar-{version}").unwrapped, skip_render_check=True)
        gym_check_env(gym.make(f"MRQuarterCar-{version}", render_mode="rgb_array").unwrapped)
    allowed = (ACTION_BOX_ADVICE, NEWER_VERSION_NOTICE) if version == "v0" else (ACTION_BOX_ADVICE,)
    unexpected = [str(w.message) for w in caught if not any(a in str(w.message) for a in allowed)]
    assert not unexpected, unexpected


def test_sb3_check_env_with_a_documented_allow_list():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(MRQuarterCarEnv(), warn=True)
    unexpected = [str(w.message) for w in caught if ACTION_BOX_ADVICE not in str(w.message)]
    assert not unexpected, unexpected
    assert any(ACTION_BOX_ADVICE in str(w.message) for w in caught)  # the allow-list is not stale


def test_reward_terms_info_and_weights():
    env = MRQuarterCarEnv(config={"road": "paper-harmonic"})
    env.reset(seed=0)
    for _ in range(50):
        obs, reward, _term, _trunc, info = env.step(np.array([1.0], np.float32))
    t = info["reward_terms"]
    assert reward == pytest.approx(-(1.0 * t["acc"] + 100.0 * t["sws"] + 30.0 * t["dtl"]))
    assert t["acc"] == pytest.approx(info["a_body"] ** 2)
    assert t["sws"] == pytest.approx((info["sws"] / 0.08) ** 2)
    assert t["dtl"] == pytest.approx((info["dtl"] / env._batch.static_load) ** 2)
    for key in ("a_body", "sws", "dtl", "damper_force", "voltage", "voltage_filtered", "time"):
        assert np.isfinite(info[key])
    assert obs[0] == pytest.approx(info["a_body"], rel=1e-6) and obs[1] == pytest.approx(info["sws"], rel=1e-6)
    env2 = MRQuarterCarEnv(
        config={"road": "paper-harmonic", "reward": {"weights": {"acc": 0.0, "sws": 1.0, "dtl": 0.0}}}
    )
    env2.reset(seed=0)
    for _ in range(50):
        _, r2, *_ = env2.step(np.array([1.0], np.float32))
    assert r2 == pytest.approx(-t["sws"])


def test_env_matches_simulate_on_the_paper_road():
    from mr_suspension_env import QuarterCar, simulate

    env = MRQuarterCarEnv(config={"road": "paper-harmonic", "initial_voltage": 2.0})
    env.reset(seed=0)
    sws = [env.step(np.array([2.0], np.float32))[4]["sws"] for _ in range(500)]
    ref = simulate(HarmonicRoad(0.1, 1.0), QuarterCar(), 2.0, 5.0, 0.01)
    np.testing.assert_allclose(sws, ref.sws[1:], rtol=0, atol=1e-12)


def test_wk_weighted_reward_option():
    env = MRQuarterCarEnv(config={"road": "paper-step", "reward": {"acc_weighting": "wk"}})
    env.reset(seed=0)
    infos = [env.step(np.array([0.0], np.float32))[4] for _ in range(200)]
    acc_terms = np.array([i["reward_terms"]["acc"] for i in infos])
    raw = np.array([i["a_body"] ** 2 for i in infos])
    assert np.isfinite(acc_terms).all() and not np.allclose(acc_terms, raw)
    assert acc_terms.sum() < raw.sum()  # Wk attenuates the step's broadband content


def test_reset_options_select_roads_and_bad_options_are_named():
    env = MRQuarterCarEnv()
    for spec in ("paper-step", {"type": "bump", "height": 0.05, "speed": 10.0}, HarmonicRoad(0.05, 2.0),
                 {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 3}):
        env.reset(seed=0, options={"road": spec})
        assert np.isfinite(env.step(np.array([1.0], np.float32))[0]).all()
    with pytest.raises(ValueError, match="gravel"):
        env.reset(options={"road": "gravel"})
    with pytest.raises(ValueError, match="speed"):
        env.reset(options={"road": {"type": "iso8608", "speed": -5}})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"colour": 1})
    with pytest.raises(ValueError, match="may change only"):
        env.reset(options={"config": {"damper": "passive"}})
    env.reset(seed=0, options={"config": {"reward": {"sws_limit": 0.05}}})
    assert env.config["reward"]["sws_limit"] == 0.05


@pytest.mark.parametrize(
    "config,match",
    [
        ({"dampr": "mr"}, "'dampr'"),
        ({"reward": {"wieghts": {}}}, "reward.wieghts"),
        ({"reward": {"weights": {"acc": -1.0, "sws": 1.0, "dtl": 1.0}}}, "reward.weights.acc"),
        ({"control_frequency": 0}, "control_frequency"),
        ({"substeps": 1.5}, "substeps"),
        ({"damper": "hydraulic"}, "hydraulic"),
        ({"road_sampler": {"classes": ["C", "Z"]}}, "'Z'"),
        ({"vehicle": {"body_mass": -1}}, "body_mass"),
        ({"vehicle": {"bodymass": 1}}, "vehicle.bodymass"),
        ({"observation": {"noise_std": [1, 2]}}, "noise_std"),
    ],
)
def test_bad_config_names_the_field(config, match):
    with pytest.raises(ValueError, match=match):
        gym.make("MRQuarterCar-v0", config=config)


def test_passive_car_ignores_the_action():
    env = MRQuarterCarEnv(config={"damper": "passive", "road": "paper-step"})
    runs = []
    for v in (0.0, 2.0):
        env.reset(seed=0)
        runs.append([env.step(np.array([v], np.float32))[0] for _ in range(100)])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_bump_stop_termination_is_optional():
    env = MRQuarterCarEnv(config={"road": {"type": "step", "height": 0.15}, "terminate_on_bump_stop": True})
    env.reset(seed=0)
    terminated = [env.step(np.array([0.0], np.float32))[2] for _ in range(100)]
    assert any(terminated)
    env = MRQuarterCarEnv(config={"road": {"type": "step", "height": 0.15}})
    env.reset(seed=0)
    assert not any(env.step(np.array([0.0], np.float32))[2] for _ in range(100))


def test_observation_options():
    env = MRQuarterCarEnv(config={"observation": {"full_state": True, "damper_force": True, "preview_steps": 3},
                                  "road": {"type": "harmonic", "amplitude": 0.05, "frequency": 1.0}})
    assert env.observation_space.shape == (6 + 5 + 1 + 1 + 3,)
    names = env.observation_names
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        obs, *_, info = env.step(np.array([1.0], np.float32))
    t = 0.1
    assert obs[names.index("x_road")] == pytest.approx(0.05 * np.sin(2 * np.pi * t), rel=1e-5)
    assert obs[names.index("road_preview_3")] == pytest.approx(0.05 * np.sin(2 * np.pi * (t + 0.03)), rel=1e-5)
    assert obs[names.index("damper_force")] == pytest.approx(info["damper_force"], rel=1e-5)
    assert obs in env.observation_space


def test_sensor_noise_is_seeded():
    cfg = {"observation": {"noise_std": [0.1, 0.001, 0.01, 0.01, 1.0, 0.0]}, "road": "paper-harmonic"}
    a, b, clean = (
        MRQuarterCarEnv(config=cfg),
        MRQuarterCarEnv(config=cfg),
        MRQuarterCarEnv(config={"road": "paper-harmonic"}),
    )
    for e in (a, b, clean):
        e.reset(seed=5)
    oa = [a.step(np.array([1.0], np.float32))[0] for _ in range(20)]
    ob = [b.step(np.array([1.0], np.float32))[0] for _ in range(20)]
    oc = [clean.step(np.array([1.0], np.float32))[0] for _ in range(20)]
    np.testing.assert_array_equal(oa, ob)
    assert np.abs(np.array(oa) - np.array(oc))[:, 0].std() == pytest.approx(0.1, rel=0.5)
    np.testing.assert_array_equal(np.array(oa)[:, 5], np.array(oc)[:, 5])


def test_seeded_episodes_are_deterministic_and_seeds_differ():
    def rollout(seed):
        env = gym.make("MRQuarterCar-v0")
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return np.array([env.step(env.action_space.sample())[0] for _ in range(200)])

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert np.abs(rollout(3) - rollout(4)).max() > 0


def test_pickle_and_deepcopy_keep_the_state():
    env = MRQuarterCarEnv()
    env.reset(seed=1)
    for _ in range(10):
        env.step(np.array([1.0], np.float32))
    clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    expected = [env.step(np.array([0.5], np.float32))[0] for _ in range(5)]
    for clone in clones:
        np.testing.assert_array_equal([clone.step(np.array([0.5], np.float32))[0] for _ in range(5)], expected)


def test_rgb_array_rendering():
    env = gym.make("MRQuarterCar-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([2.0], np.float32))
    frame = env.render()
    assert frame.shape == (400, 480, 3) and frame.dtype == np.uint8 and frame.std() > 10
    with pytest.raises(ValueError, match="render_mode"):
        MRQuarterCarEnv(render_mode="vr")


def test_record_video(tmp_path):
    pytest.importorskip("moviepy", reason="moviepy is a dev/render extra; scripts/setup.sh installs it")
    from gymnasium.wrappers import RecordVideo

    base = gym.make("MRQuarterCar-v0", render_mode="rgb_array", max_episode_steps=60)
    env = RecordVideo(base, video_folder=str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        done = term or trunc
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_a_configured_voltage_range_bounds_the_clipping():
    with pytest.raises(ValueError, match="initial_voltage"):
        MRQuarterCarEnv(config={"mr_damper": {"v_min": 0.5, "v_max": 1.5}})  # starts at 0 V: outside
    env = MRQuarterCarEnv(config={"mr_damper": {"v_min": 0.5, "v_max": 1.5}, "initial_voltage": 0.5})
    assert env.action_space.low[0] == 0.5
    env.reset(seed=0)
    assert env.step(np.array([0.0], np.float32))[4]["voltage"] == 0.5
    assert env.step(np.array([9.0], np.float32))[4]["voltage"] == 1.5
