"""train.py --algo residual: a CMA-ES residual on top of a tuned law (agents.residual)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
TINY = {"n_timesteps": 1800, "population": 4, "roads": 3, "eval_freq": 1200, "eval_episodes": 2,
        "policy_kwargs": {"net_arch": [3]}, "env_config": {"episode_duration": 0.5}}


def train_cli(*args):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), "--no-progress", *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("residual")
    (tmp / "residual.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": TINY}))
    res = train_cli("--algo", "residual", "--config", str(tmp / "residual.yml"), "--run-dir", str(tmp / "run"))
    assert res.returncode == 0, res.stderr
    return tmp / "run"


def test_a_zero_residual_is_the_law_and_each_weight_vector_acts_on_its_own_rows():
    from agents.baselines import make_controller
    from agents.residual import ResidualModel

    law = make_controller("hybrid")
    model = ResidualModel("hybrid", law.values, np.zeros(6), np.ones(6), hidden=4, v_max=2.0)
    rng = np.random.default_rng(3)
    obs = rng.normal(0.0, [2.0, 0.01, 0.3, 0.1, 20.0, 0.5], size=(2, 5, 6))
    theta = rng.normal(size=(2, model.size))
    theta[0, 4 * 6 + 4:] = 0.0  # candidate 0: output weights and bias zero, hidden layer anything
    act = model.act(theta, obs)
    expected_law = np.reshape(law.predict(obs.reshape(10, 6))[0], (2, 5, 1))  # (candidates, roads, dampers)
    assert act.shape == (2, 5, 1) and np.array_equal(act[0], expected_law[0])
    assert not np.allclose(act[1], expected_law[1]) and np.all((act >= 0.0) & (act <= 2.0))
    single, _ = model.with_theta(theta[1]).predict(obs[1])  # one vector as a controller: its row of the batch
    assert single.shape == (5, 1) and np.allclose(single, act[1], atol=1e-6)


def test_a_residual_run_reproduces_its_validation_and_ships(residual_run, tmp_path):
    from agents.baselines import make_controller
    from agents.shipping import validation_return

    info = json.loads((residual_run / "run_info.json").read_text())
    assert info["algo"] == "residual" and info["generations"] == 3 and info["num_timesteps"] == 3 * 4 * 3 * 50
    # validations at 0 (the law), after generations 2 and 3 (eval_freq rounds to 2 generations)
    with np.load(residual_run / "evaluations" / "evaluations.npz") as data:
        assert data["timesteps"].tolist() == [0, 1200, 1800] and data["results"].shape == (3, 2)
        assert info["best_validation_return"] == pytest.approx(data["results"].mean(1).max())
        assert info["law_validation_return"] == pytest.approx(data["results"][0].mean())
    assert validation_return(residual_run) == pytest.approx(info["best_validation_return"], rel=1e-9)
    # the law's tuned parameters are frozen into the model
    c = make_controller(str(residual_run))
    assert c.model.law_values == make_controller("hybrid").values
    res = subprocess.run([sys.executable, "-m", "agents.shipping", str(residual_run), "--name", "res", "--models",
                          str(tmp_path / "models")], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in (tmp_path / "models" / "res").iterdir()) == ["best_model.npz", "config.yml",
                                                                                "run_info.json"]


def test_bad_residual_configs_are_named(tmp_path):
    from agents.training import ConfigError, check_hyperparameters

    for bad, word in (({"population": 1}, "population"), ({"sigma": 0}, "sigma"), ({"law": "passive"}, "law"),
                      ({"policy_kwargs": {"net_arch": [4, 4]}}, "net_arch"), ({"gamma": 0.9}, "gamma"),
                      ({"normalize": True}, "normalize")):
        with pytest.raises(ConfigError, match=word):
            check_hyperparameters("residual", {**TINY, **bad}, "r.yml")
    # and from the command line: one line naming the key, no run folder left behind
    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": {**TINY, "roads": 1}}))
    res = train_cli("--algo", "residual", "--config", str(tmp_path / "r.yml"), "--run-dir", str(tmp_path / "x"))
    assert res.returncode == 2 and "roads" in res.stderr and not (tmp_path / "x").exists(), res.stderr


def test_ctrl_c_ends_the_search_after_the_generation_under_way_and_keeps_its_best(tmp_path, ctrl_c_on_first_call,
                                                                                 capsys):
    # Ctrl-C as generation 1 (of 3) starts (its road seeds are the first thing it takes): it still finishes
    # and is validated, the models and the record are written, and train.py exits 130 saying the run
    # cannot be resumed
    import signal

    import agents.imitation as imitation
    from agents import train_cli as cli

    ctrl_c_on_first_call(imitation, "round_seed")
    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": TINY}))
    run = tmp_path / "run"
    before = signal.getsignal(signal.SIGINT)
    code = cli.main(["--no-progress", "--algo", "residual", "--config", str(tmp_path / "r.yml"), "--run-dir", str(run)])
    assert code == 130 and "cannot be resumed" in capsys.readouterr().err
    assert signal.getsignal(signal.SIGINT) is before
    info = json.loads((run / "run_info.json").read_text())
    assert info["interrupted"] and info["generations"] == 1 and info["num_timesteps"] == 4 * 3 * 50
    with np.load(run / "evaluations" / "evaluations.npz") as data:
        assert data["timesteps"].tolist() == [0, 600]
        assert info["best_validation_return"] == pytest.approx(data["results"].mean(1).max())
    assert (run / "best_model.npz").exists() and (run / "final_model.npz").exists()


def test_a_seed_sets_generations_are_logged_with_their_seed(tmp_path):
    from agents.multi_seed import train_seeds

    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": TINY}))
    lines = []
    s = train_seeds("residual", [4], config_path=tmp_path / "r.yml", set_dir=tmp_path / "set", log=lines.append)
    assert not s["errors"]
    assert lines[0].startswith("seed 4: residual generation 2/3: validation return")  # every 2nd (1200 steps)
    assert lines[-1].startswith("seed 4: ") and "best validation return" in lines[-1]


def test_ctrl_c_in_a_seed_set_starts_no_further_seed(tmp_path, ctrl_c_on_first_call):
    import agents.imitation as imitation
    from agents.multi_seed import train_seeds

    ctrl_c_on_first_call(imitation, "round_seed")
    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": TINY}))
    lines = []
    s = train_seeds("residual", [0, 1], config_path=tmp_path / "r.yml", set_dir=tmp_path / "set", log=lines.append)
    assert s["interrupted"] and list(s["results"]) == [0] and s["results"][0]["generations"] == 1
    assert not (tmp_path / "set" / "seed_1").exists() and "seed(s) 1 not trained" in lines[-1]


def test_on_the_full_car_a_zero_residual_is_the_per_corner_law_and_each_damper_has_its_own_output(tmp_path):
    from agents.residual import ResidualModel
    from agents.vehicle_bench import tuned_params
    from agents.vehicle_laws import make_vehicle_controller
    from mr_suspension_env.vehicles.vector_env import MRFullCarVectorEnv

    venv = MRFullCarVectorEnv(6)
    obs, _ = venv.reset(seed=5)
    for _ in range(30):  # a moving car: the law's command varies from corner to corner
        obs, *_ = venv.step(np.full((6, 4), 0.5, np.float32))
    values = tuned_params("MRFullCar-v0")["hybrid"]
    law = make_vehicle_controller("hybrid", venv, values)
    model = ResidualModel("hybrid", values, obs.mean(0), obs.std(0) + 1e-3, hidden=3, v_max=2.0,
                          vehicle={"env_id": "MRFullCar-v0", "env_config": {}})
    assert model.actions == 4 and model.size == 3 * 24 + 3 + 4 * (3 + 1)
    rng = np.random.default_rng(0)
    theta = rng.normal(size=(2, model.size))
    theta[0, 3 * 24 + 3:] = 0.0  # candidate 0: no output
    act = model.act(theta, np.stack([obs, obs]))
    expected = law.predict(obs)[0]
    assert act.shape == (2, 6, 4) and np.array_equal(act[0], expected) and len(np.unique(expected)) > 1
    # candidate 1's W₂ row c drives damper c alone: a change to one row moves one damper
    moved = theta[1].copy()
    moved[3 * 24 + 3 + 2 * 3: 3 * 24 + 3 + 3 * 3] += 0.5  # W₂'s row of damper 2 (rear left)
    delta = model.act(np.stack([theta[1], moved]), np.stack([obs, obs]))
    changed = np.abs(delta[1] - delta[0]).max(axis=0) > 0
    assert changed.tolist() == [False, False, True, False]
    # saved and loaded: the vehicle law is rebuilt from the env id and config, the same volts
    model.with_theta(theta[1]).save(tmp_path / "m.npz")
    loaded = ResidualModel.load(tmp_path / "m.npz")
    assert loaded.vehicle == {"env_id": "MRFullCar-v0", "env_config": {}}
    assert np.array_equal(loaded.predict(obs)[0], model.with_theta(theta[1]).predict(obs)[0])
    assert loaded.predict(obs)[0].shape == (6, 4)


def test_a_half_car_residual_run_starts_at_the_tuned_law_and_is_evaluated_as_a_run(tmp_path):
    from agents.policies import TrainedPolicy
    from agents.rollout import episode_returns
    from agents.training import VALIDATION_SEED
    from agents.vehicle_bench import tuned_params
    from agents.vehicle_laws import make_vehicle_controller
    from mr_suspension_env.vehicles.vector_env import MRHalfCarVectorEnv

    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRHalfCar-v0": TINY}))
    res = train_cli("--algo", "residual", "--env-id", "MRHalfCar-v0", "--config", str(tmp_path / "r.yml"),
                    "--run-dir", str(tmp_path / "run"))
    assert res.returncode == 0, res.stderr
    run = tmp_path / "run"
    info = json.loads((run / "run_info.json").read_text())
    assert info["env_id"] == "MRHalfCar-v0" and info["generations"] == 3
    cfg = TINY["env_config"]
    law = make_vehicle_controller("hybrid", MRHalfCarVectorEnv(1), tuned_params("MRHalfCar-v0")["hybrid"])
    law_return = episode_returns(law, cfg, 2, VALIDATION_SEED, env_id="MRHalfCar-v0").mean()
    assert info["law_validation_return"] == pytest.approx(law_return, rel=1e-12)  # the search starts at the law
    policy = TrainedPolicy(run, 12)  # as evaluate.py --env-id MRHalfCar-v0 loads a run
    again = episode_returns(policy, cfg, 2, VALIDATION_SEED, env_id="MRHalfCar-v0").mean()
    assert again == pytest.approx(info["best_validation_return"], rel=1e-9)
    from agents.vehicle_bench import _run_label  # the benchmark table's row names the law under the residual

    assert _run_label(str(run)).startswith("residual on hybrid `")
    from agents.shipping import ship  # and it ships: the copy reproduces the recorded validation return

    dest = ship(run, "res_half", tmp_path / "models")
    shipped = json.loads((dest / "run_info.json").read_text())["shipped"]["validation_return"]
    assert shipped == pytest.approx(info["best_validation_return"], rel=1e-9)
    assert (tmp_path / "models" / "best_MRHalfCar-v0").resolve() == dest.resolve()


def test_a_residual_on_a_trained_policy_starts_at_that_policy_and_reloads_it(tmp_path):
    # law: a run folder (the shipped no-preview DAgger student): the search starts at the student's own
    # return, and the saved model rebuilds its base from the folder
    from agents.baselines import make_controller
    from agents.rollout import episode_returns
    from agents.training import VALIDATION_SEED

    student = str(ROOT / "models" / "dagger_MRQuarterCar-v0")
    (tmp_path / "r.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": {**TINY, "law": student}}))
    res = train_cli("--algo", "residual", "--config", str(tmp_path / "r.yml"), "--run-dir", str(tmp_path / "run"))
    assert res.returncode == 0, res.stderr
    info = json.loads((tmp_path / "run" / "run_info.json").read_text())
    cfg = TINY["env_config"]
    own = episode_returns(make_controller(student), cfg, 2, VALIDATION_SEED).mean()
    assert info["law_validation_return"] == pytest.approx(own, rel=1e-12)
    c = make_controller(str(tmp_path / "run"))
    assert c.model.law_name == student and c.model.law_values == {}
    again = episode_returns(c, cfg, 2, VALIDATION_SEED).mean()
    assert again == pytest.approx(info["best_validation_return"], rel=1e-9)


def test_a_residuals_policy_law_must_be_a_quarter_car_run_on_the_default_observation(tmp_path):
    from agents.training import ConfigError, check_hyperparameters

    not_a_run = tmp_path / "empty"
    not_a_run.mkdir()
    (not_a_run / "run_info.json").write_text("{}")
    for folder, words in ((not_a_run, "not a quarter-car policy"),
                          (ROOT / "models" / "dagger_MRQuarterCarPreview-v0", "another observation"),
                          (ROOT / "models" / "residual_MRQuarterCar-v1", "another car")):
        with pytest.raises(ConfigError, match=words):
            check_hyperparameters("residual", {**TINY, "law": str(folder)}, "r.yml", env_id="MRQuarterCar-v0")


def test_a_multi_corner_task_takes_its_own_laws():
    from agents.training import ConfigError, check_hyperparameters

    check_hyperparameters("residual", {**TINY, "law": "modal_skyhook"}, "r.yml", "MRFullCar-v0")
    with pytest.raises(ConfigError, match="law"):
        check_hyperparameters("residual", {**TINY, "law": "modal_skyhook"}, "r.yml", "MRQuarterCar-v0")
    with pytest.raises(ConfigError, match="law"):  # the quarter car's LQR is not a vehicle law
        check_hyperparameters("residual", {**TINY, "law": "clipped_optimal"}, "r.yml", "MRHalfCar-v0")


@pytest.mark.parametrize("inputs", ["all", "own_corner"])
def test_input_sensitivity_is_the_mean_slope_of_each_dampers_correction(inputs):
    # against central differences of the correction alone: the same law under both weight vectors, a
    # large output bias so that no command is clipped
    from agents.residual import ResidualModel

    rng = np.random.default_rng(4)
    model = ResidualModel("hybrid", {"alpha": 0.9, "gain": 4.0}, np.zeros(12), np.full(12, 0.5), hidden=3,
                          v_max=1e6, vehicle={"env_id": "MRHalfCar-v0", "env_config": {}}, inputs=inputs)
    theta = rng.normal(size=model.size)
    theta[-2:] = 100.0  # b₂
    bias_only = theta.copy()
    bias_only[model.w1_size:-2] = 0.0  # b₁ and W₂ zero: the law plus b₂
    obs = rng.normal(0.0, 0.5, (40, 12))
    eps, slopes = 1e-6, np.zeros((40, 2, 12))
    for d in range(12):
        step = np.zeros(12)
        step[d] = eps
        pair = np.stack([theta, bias_only])
        up, down = model.act(pair, np.stack([obs + step] * 2)), model.act(pair, np.stack([obs - step] * 2))
        slopes[:, :, d] = ((up[0] - up[1]) - (down[0] - down[1])) / (2 * eps) * 0.5  # per standardised unit
    assert np.allclose(model.with_theta(theta).input_sensitivity(obs), np.abs(slopes).mean(0), rtol=1e-5, atol=1e-8)


def test_residual_inputs_script_reports_each_dampers_shares(capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location("residual_inputs", ROOT / "scripts" / "residual_inputs.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert script.main([str(ROOT / "models" / "best_MRHalfCar-v0"), "--cars", "2"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith(("| front |", "| rear |"))]
    shares = [[float(v.strip(" %")) for v in row.split("|")[2:4]] for row in rows]
    assert len(shares) == 2 and all(abs(sum(s) - 100.0) < 0.2 for s in shares)
    with pytest.raises(SystemExit) as bad:  # a quarter-car model: named, no traceback
        script.main([str(ROOT / "models" / "best_MRQuarterCar-v0")])
    assert bad.value.code == 2 and "not a residual run of" in capsys.readouterr().err


def test_an_own_corner_residual_reads_only_its_corners_sensors(tmp_path):
    from agents.residual import ResidualModel
    from agents.training import ConfigError, check_hyperparameters

    model = ResidualModel("hybrid", {"alpha": 0.9, "gain": 4.0}, np.zeros(24), np.ones(24), hidden=3, v_max=2.0,
                          vehicle={"env_id": "MRFullCar-v0", "env_config": {}}, inputs="own_corner")
    assert model.size == 4 * (3 * 6 + 3 + 3) + 4
    rng = np.random.default_rng(8)
    theta = rng.normal(0.0, 0.3, model.size)
    obs = rng.normal(0.0, 0.3, (5, 24))
    moved = obs.copy()
    moved[:, model._cols[1]] += 1.0  # the front right corner's sensors only
    diff = np.abs(model.act(theta[None], moved[None])[0] - model.act(theta[None], obs[None])[0]).max(axis=0)
    assert diff[1] > 0 and np.all(diff[[0, 2, 3]] == 0.0)  # the per-corner law reads its own corner too
    sens = model.with_theta(theta).input_sensitivity(obs)
    off = np.ones((4, 24), bool)
    for c in range(4):
        off[c, model._cols[c]] = False
    assert np.all(sens[off] == 0.0) and np.all(sens[~off] > 0.0)
    model.with_theta(theta).save(tmp_path / "m.npz")
    assert ResidualModel.load(tmp_path / "m.npz").inputs == "own_corner"
    from agents.vehicle_bench import _run_label  # the benchmark's row says so

    (tmp_path / "run_info.json").write_text(json.dumps({"algo": "residual", "num_timesteps": 2e6, "hyperparameters": {
        "law": "hybrid", "inputs": "own_corner"}}))
    assert _run_label(str(tmp_path)) == f"residual on hybrid, own-corner inputs `{tmp_path}` (2 M steps)"
    with pytest.raises(ConfigError, match="inputs"):  # a quarter car has no other corner to leave out
        check_hyperparameters("residual", {**TINY, "inputs": "own_corner"}, "r.yml", "MRQuarterCar-v0")
    with pytest.raises(ConfigError, match="inputs"):
        check_hyperparameters("residual", {**TINY, "inputs": "some"}, "r.yml", "MRHalfCar-v0")
