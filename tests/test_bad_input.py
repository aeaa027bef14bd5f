"""The bad-input matrix: every config key, action form, reset option, CLI mistake, suite YAML, training
config and model file gets a clear error naming the bad value (one line and exit 2 on the command line),
and no non-finite value ever leaves the envs."""

import gymnasium as gym
import numpy as np
import pytest
import yaml

import mr_suspension_env  # noqa: F401  (registers the env)
from mr_suspension_env import cli
from mr_suspension_env.simulate import SimulationDiverged
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

BAD_CONFIGS = [
    ({"control_frequency": 1e-6}, "substeps"),
    ({"control_frequency": 0}, "control_frequency"),
    ({"control_frequency": "100"}, "control_frequency"),
    ({"substeps": 0}, "substeps"),
    ({"substeps": 1.5}, "substeps"),
    ({"episode_duration": -1.0}, "episode_duration"),
    ({"episode_duration": float("nan")}, "episode_duration"),
    ({"episode_duration": True}, "episode_duration"),
    ({"reward": {"a_ref": 1e-300}}, "reward.a_ref"),
    ({"reward": {"sws_limit": 1e-200}}, "reward.sws_limit"),
    ({"reward": {"weights": {"acc": -1.0, "sws": 1.0, "dtl": 1.0}}}, "reward.weights.acc"),
    ({"reward": {"weights": {"acc": float("inf"), "sws": 1.0, "dtl": 1.0}}}, "reward.weights.acc"),
    ({"reward": {"weights": {"ac": 1.0}}}, "reward.weights.ac"),
    ({"reward": {"acc_weighting": "iso"}}, "acc_weighting"),
    ({"vehicle": {"tire_stiffness": 3e7}}, "tire_stiffness"),
    ({"vehicle": {"wheel_mass": 0.01}}, "wheel_mass"),
    ({"vehicle": {"body_mass": -240.0}}, "body_mass"),
    ({"vehicle": {"mass": 1.0}}, "vehicle.mass"),
    ({"passive_damper": {"damping": 1e7}, "damper": "passive"}, "passive_damper.damping"),
    ({"mr_damper": {"v_max": 1e308}}, "mr_damper"),
    ({"mr_damper": {"gamma": -1e6}}, "gamma"),
    ({"initial_voltage": 5.0}, "initial_voltage"),
    ({"observation": {"noise_std": [1.0, 2.0]}}, "noise_std"),
    ({"observation": {"preview_steps": -1}}, "preview_steps"),
    ({"observation": {"full_state": 1}}, "full_state"),
    ({"road_sampler": {"bump_probability": 2.0}}, "bump_probability"),
    ({"road_sampler": {"classes": ["Z"]}}, "road_sampler.classes"),
    ({"road_sampler": {"speed_range": [30.0, 10.0]}}, "speed_range"),
    ({"terminate_on_bump_stop": "yes"}, "terminate_on_bump_stop"),
    ({"damper": "magic"}, "damper"),
    ({"dampr": "mr"}, "dampr"),
]


@pytest.mark.parametrize(("config", "named"), BAD_CONFIGS, ids=[n for _, n in BAD_CONFIGS])
def test_a_bad_config_is_refused_naming_the_field(config, named):
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        gym.make("MRQuarterCar-v0", config=config)
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        MRQuarterCarVectorEnv(2, config=config)


BAD_ROADS = [
    ({"type": "step", "height": 1e200}, "height"),
    ({"type": "bump", "height": 1e200}, "height"),
    ({"type": "iso8608", "road_class": "C", "speed": 1e7}, "speed"),
    ({"type": "iso8608", "road_class": "C", "speed": 20.0, "duration": 1e9}, "samples"),
    ({"type": "harmonic", "amplitude": 0.1, "frequncy": 1.0}, "frequncy"),
    ({"type": "warp"}, "warp"),
    ("paper-bump", "paper-bump"),
    (42, "road spec"),
]


@pytest.mark.parametrize(("road", "named"), BAD_ROADS, ids=[n for _, n in BAD_ROADS])
def test_a_bad_road_is_refused_at_reset(road, named):
    env = gym.make("MRQuarterCar-v0")
    with pytest.raises(ValueError, match=named):
        env.reset(seed=0, options={"road": road})
    venv = MRQuarterCarVectorEnv(2)
    with pytest.raises(ValueError, match=named):
        venv.reset(seed=0, options={"road": road})


def test_bad_reset_options_are_named():
    env = gym.make("MRQuarterCar-v0")
    with pytest.raises(ValueError, match="roads"):
        env.reset(options={"roads": []})
    with pytest.raises(ValueError, match="vehicle"):
        env.reset(options={"config": {"vehicle": {}}})
    venv = MRQuarterCarVectorEnv(2)
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": [True]})
    with pytest.raises(ValueError, match="2 seeds"):
        venv.reset(seed=[1, 2, 3])


BAD_ACTIONS = [np.nan, np.inf, [np.nan], True, "1.5", np.array([True]), [1.0, 2.0], None, object()]


@pytest.mark.parametrize("action", BAD_ACTIONS, ids=[repr(a)[:20] for a in BAD_ACTIONS])
def test_a_bad_action_is_refused(action):
    env = gym.make("MRQuarterCar-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(action)


@pytest.mark.parametrize("actions", [np.ones((1, 3)), np.ones(4), [[True]] * 3, ["1"] * 3, [np.nan, 0, 0]],
                         ids=["(1,N)", "N+1", "bool", "str", "nan"])
def test_bad_vector_actions_are_refused(actions):
    venv = MRQuarterCarVectorEnv(3)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        venv.step(actions)


@pytest.mark.parametrize("n", [1, 3, 128])  # 128: the SIMD batch path
def test_an_overflowing_reward_raises_instead_of_returning_inf(n):
    cfg = {"reward": {"weights": {"acc": 1e308, "sws": 1.0, "dtl": 1.0}}}
    venv = MRQuarterCarVectorEnv(n, config=cfg)
    venv.reset(seed=0, options={"road": "paper-step"})
    with pytest.raises(SimulationDiverged, match="reward"):
        for _ in range(50):
            _, rew, *_ = venv.step(np.full((n, 1), 2.0))
            assert np.isfinite(rew).all()
    env = gym.make("MRQuarterCar-v0", config=cfg)
    env.reset(seed=0, options={"road": "paper-step"})
    with pytest.raises(SimulationDiverged, match="reward"):
        for _ in range(50):
            _, rew, *_ = env.step(np.array([2.0], np.float32))
            assert np.isfinite(rew)


# --- the command line: one line on stderr, exit 2, never a traceback -------------------------------------
BAD_COMMANDS = [
    ["simulate", "--voltage", "50"],
    ["simulate", "--damper", "passive", "--voltage", "1"],
    ["simulate", "--damper-model", "bingham", "--voltage", "1"],
    ["simulate", "--damper-model", "bingham", "--road", "step", "--height", "1e200"],
    ["simulate", "--road", "iso8608", "--speed", "1e7"],
    ["simulate", "--dt", "1e-12"],
    ["simulate", "--duration", "-1"],
    ["simulate", "--duration", "1e308", "--dt", "1e-308"],
    ["simulate", "--out", "{tmp}/missing/x.csv"],
    ["simulate", "--out", "{tmp}"],
    ["simulate", "--plot", "-"],
    ["simulate", "--out", "{tmp}/taken.csv"],
    ["road", "--type", "step"],
    ["road", "--type", "step", "--psd-plot", "{tmp}/p.png"],
    ["road", "--type", "iso8608", "--duration", "1e9", "--out", "{tmp}/r.csv"],
    ["response", "--damper", "passive", "--voltage", "1", "--out", "{tmp}/r.png"],
    ["response", "--points", "1", "--out", "{tmp}/r.png"],
    ["loops", "--model", "bingham", "--voltage", "1", "--out", "{tmp}/l.png"],
    ["paper", "--out", "{tmp}/full", "--dt", "1e-9"],
    ["paper", "--out", "{tmp}/full"],
    ["compare-models", "--out", "{tmp}/full"],
    ["fit", "--model", "bingham", "--data", "{tmp}/none.txt"],
    ["fit", "--model", "bingham", "--data", "{tmp}/empty.csv"],
    ["rank-models", "--data", "{tmp}/none", "--out", "{tmp}/rank"],
    ["tune-baselines", "--episodes", "0", "--out", "{tmp}/b.yml"],
    ["predict", "--params", "{tmp}/taken.csv", "--data", "{data}/10mm1Hz1A.txt"],
    ["predict", "--params", "{tmp}/none.json", "--data", "{data}/10mm1Hz1A.txt"],
    ["fit", "--model", "bingham", "--data", "{data}/10mm1Hz1A.txt", "{data}/10mm1Hz0A.txt"],
]


@pytest.mark.parametrize("argv", BAD_COMMANDS, ids=[" ".join(a[:4]) for a in BAD_COMMANDS])
def test_a_user_mistake_gives_one_line_and_exit_2(argv, tmp_path, capsys):
    (tmp_path / "taken.csv").write_text("precious")
    (tmp_path / "empty.csv").write_text("t,x,v,force\n")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.png").write_text("precious")
    from mr_suspension_env.identify import DATA_DIR

    argv = [a.replace("{tmp}", str(tmp_path)).replace("{data}", str(DATA_DIR)) for a in argv]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mr-suspension: error:"), err
    assert (tmp_path / "taken.csv").read_text() == "precious"  # nothing overwritten
    assert (tmp_path / "full" / "keep.png").read_text() == "precious"
    assert not (tmp_path / "missing").exists()


def test_special_files_and_standard_output_are_outputs(tmp_path, capsys):
    assert cli.main(["simulate", "--road", "step", "--duration", "0.01", "--out", "/dev/null"]) == 0
    assert "wrote /dev/null" in capsys.readouterr().out
    assert cli.main(["simulate", "--road", "step", "--duration", "0.01", "--out", "-"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("t,x_road,") and len(out) == 12  # the header and 11 samples, nothing else


# --- the benchmark's suite YAML and the training configs ----------------------------------------------
GOOD_SUITE = {"seeds": [1, 2], "duration": 2.0, "scenarios": {"iso": {"type": "iso8608", "road_class": "C",
                                                                    "speed": 20.0}}}
BAD_SUITES = [
    ({"scenarios": {"x": {"type": "warp"}}}, "warp"),
    ({"scenarios": {"x": {"type": "step", "hieght": 0.1}}}, "hieght"),
    ({"scenarios": {}}, "scenarios"),
    ({"seeds": 5}, "seeds"),
    ({"seeds": ["a"]}, "seeds"),
    ({"seeds": [1, 1]}, "duplicates"),
    ({"duration": -1.0}, "duration"),
    ({"durations": 1.0}, "durations"),
]


@pytest.mark.parametrize(("change", "named"), BAD_SUITES, ids=[n for _, n in BAD_SUITES])
def test_a_bad_suite_is_refused_before_anything_runs(change, named, tmp_path):
    from agents.evaluation import EvaluationError, load_suite

    path = tmp_path / "suite.yml"
    path.write_text(yaml.safe_dump({**GOOD_SUITE, **change}))
    with pytest.raises(EvaluationError, match=named):
        load_suite(path)


def test_a_policy_named_twice_is_refused():
    from agents.evaluation import EvaluationError, resolve_policies

    with pytest.raises(EvaluationError, match="twice: passive"):
        resolve_policies(["passive", "skyhook", "passive"])


BAD_HYPERPARAMETERS = [
    ("eval_freq", 0), ("eval_episodes", -1), ("checkpoint_freq", 1.5), ("action_low", "low"), ("action_low", 1.0),
    ("learning_rate", "lin_x"), ("learning_rate", -1.0), ("n_steps", 0), ("gamma", 1.5), ("gamma", "0.99"),
    ("n_envs", 0), ("n_timesteps", float("inf")), ("normalize", "yes"), ("policy", "CnnPolicy"),
]


@pytest.mark.parametrize(("key", "value"), BAD_HYPERPARAMETERS, ids=[f"{k}={v!r}" for k, v in BAD_HYPERPARAMETERS])
def test_a_bad_hyperparameter_is_named(key, value):
    from agents.training import ConfigError, check_hyperparameters, load_hyperparameters

    hp = {**load_hyperparameters("ppo"), key: value}
    with pytest.raises(ConfigError, match=key):
        check_hyperparameters("ppo", hp, "test.yml")


@pytest.mark.parametrize("broken", ["checkpoint.zip", "checkpoint_vecnormalize.pkl", "run_info.json",
                                    "evaluations/evaluations.npz"])
def test_resume_from_a_corrupt_file_names_it(broken, tmp_path):
    from agents.training import ConfigError, load_hyperparameters, train

    run = tmp_path / "run"
    hp = {**load_hyperparameters("ppo"), "n_timesteps": 256, "n_envs": 2, "n_steps": 64, "batch_size": 64,
          "n_epochs": 1, "eval_freq": 128, "eval_episodes": 1, "checkpoint_freq": 128,
          "env_config": {"episode_duration": 1.0}}
    train("ppo", hyperparameters=hp, run_dir=run, progress_bar=False)
    (run / broken).write_bytes(b"\x00 not what it should be")
    with pytest.raises(ConfigError, match=broken.split("/")[-1]):
        train("ppo", resume=run, timesteps=512, progress_bar=False)
