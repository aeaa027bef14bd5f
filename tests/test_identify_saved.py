"""A saved fit reloads exactly, predicts records it was not fitted on, and refuses what it cannot do."""

import json
import re

import numpy as np
import pytest

from mr_suspension_env import cli
from mr_suspension_env.dampers import make_damper
from mr_suspension_env.identify import (
    DATA_DIR,
    fit,
    fit_current_dependent,
    fit_to_json,
    load_fit,
    load_sine_test,
    model_force,
    predict,
)


@pytest.fixture(scope="module")
def one_fit():
    rec = load_sine_test(DATA_DIR / "10mm1Hz1A.txt")
    return rec, fit("modified_bouc_wen", [rec], seed=0, starts=1, max_nfev=60)


def test_the_json_rebuilds_the_fitted_model_exactly(one_fit):
    rec, result = one_fit
    j = json.loads(json.dumps(fit_to_json(result, data=["10mm1Hz1A.txt"], seed=0)))
    assert j["params"]["A"] == 1.0 and j["params"]["n"] == 2.0  # the fixed ones are there
    assert set(j["fitted"]) == set(result.params) and set(j["fixed"]) == {"A", "n"}
    assert j["model"] == "modified_bouc_wen" and j["data"] == ["10mm1Hz1A.txt"] and j["package_version"]
    rebuilt = make_damper(j["model"], **j["params"])
    assert np.array_equal(model_force(rebuilt, rec), model_force(result.model, rec))
    assert predict(j, rec).nrmse == result.nrmse[0]


def test_a_fit_predicts_another_motion_of_the_same_damper(one_fit):
    _, result = one_fit
    other = load_sine_test(DATA_DIR / "5mm3Hz1A.txt")
    p = predict(fit_to_json(result), other)
    assert p.force.shape == other.force.shape and 0.0 < p.nrmse < 0.5  # a real prediction, not a copy


def test_a_friction_fit_saves_its_branch_and_reloads_exactly(one_fit):
    rec, _ = one_fit
    result = fit("modified_bouc_wen_friction", [rec], seed=0, starts=1, max_nfev=30)
    j = json.loads(json.dumps(fit_to_json(result)))
    assert {"f_s", "v_s"} <= set(j["fitted"]) and j["params"]["f_s"] > 0.0
    assert predict(j, rec).nrmse == result.nrmse[0]


def test_a_model_with_another_n_is_simulated_with_its_own_n():
    rec = load_sine_test(DATA_DIR / "10mm1Hz1A.txt")
    base = dict(c0=1.4e4, k0=1e4, alpha=4.5e5, gamma=3.3e5, beta=3.3e5, f0=0.0, k1=1e4, c1=2.8e5, A=1.0)
    two = model_force(make_damper("modified_bouc_wen", **base, n=2.0), rec)
    # the general map at n = 2 is the exact one to its step error; another n gives other forces
    np.testing.assert_allclose(model_force(make_damper("modified_bouc_wen", **base, n=2.0), rec, general=True), two,
                               rtol=0, atol=1e-6 * np.abs(two).max())
    three = model_force(make_damper("modified_bouc_wen", **base, n=3.0), rec)
    assert np.all(np.isfinite(three)) and np.abs(three - two).max() > 0.01 * np.abs(two).max()
    with pytest.raises(ValueError, match=r"n = 0\.5"):
        model_force(make_damper("modified_bouc_wen", **base, n=0.5), rec)


def test_a_fit_with_n_free_saves_n_and_reloads_exactly():
    rec = load_sine_test(DATA_DIR / "10mm1Hz1A.txt")
    result = fit("modified_bouc_wen", [rec], seed=0, starts=1, max_nfev=40, free_n=True)
    j = json.loads(json.dumps(fit_to_json(result)))
    assert "n" in j["fitted"] and set(j["fixed"]) == {"A"} and 1.0 <= j["params"]["n"] <= 10.0
    assert j["params"]["n"] != 2.0  # it moved
    assert predict(j, rec).nrmse == result.nrmse[0]


@pytest.mark.parametrize(("change", "match"), [({"format": 0}, "format"), ({"model": "magic"}, "magic"),
                                               ({"params": {"c0": 1.0}}, "missing"),
                                               ({"params": {"c0": "x"}}, "numbers")])
def test_a_bad_fit_json_is_named(one_fit, change, match):
    with pytest.raises(ValueError, match=match):
        load_fit({**fit_to_json(one_fit[1]), **change})


def test_a_current_dependent_fit_predicts_at_the_records_current():
    recs = [load_sine_test(DATA_DIR / f"10mm1Hz{c}A.txt") for c in ("0", "1")]
    cf = fit_current_dependent(recs, seed=0, starts=1, max_nfev=20)
    j = json.loads(json.dumps(fit_to_json(cf)))
    for r in recs:
        assert predict(j, r).nrmse == pytest.approx(cf.nrmse[r.name], rel=1e-12)
    with pytest.raises(ValueError, match="coil current"):
        load_fit(j).model(None)


def test_a_current_dependent_friction_fit_reloads_predicts_and_stays_off_the_car(tmp_path, capsys):
    from mr_suspension_env.identify import mr_damper_params

    data = [str(DATA_DIR / f"10mm1Hz{c}A.txt") for c in ("0", "1")]
    recs = [load_sine_test(d) for d in data]
    cf = fit_current_dependent(recs, seed=0, starts=1, max_nfev=20, friction=True)
    assert cf.model_name == "modified_bouc_wen_friction" and cf.params["fs_b"] > 0.0
    assert cf.model_at(1.0).f_s == pytest.approx(cf.params["fs_a"] + cf.params["fs_b"])
    j = json.loads(json.dumps(fit_to_json(cf)))
    assert j["model"] == "modified_bouc_wen_friction" and {"fs_a", "fs_b", "v_s"} <= set(j["fitted"])
    for r in recs:
        assert predict(j, r).nrmse == pytest.approx(cf.nrmse[r.name], rel=1e-12)
    with pytest.raises(ValueError, match="missing \\['v_s'\\]"):
        load_fit({**j, "params": {k: v for k, v in j["params"].items() if k != "v_s"}})
    with pytest.raises(ValueError, match="no friction branch"):
        mr_damper_params(j)
    # the CLI fits it by name; other models are refused a current-dependent fit
    assert cli.main(["fit", "--model", "bingham", "--current-dependent", "--data", *data]) == 2
    assert "friction branch (modified_bouc_wen_friction)" in capsys.readouterr().err


def test_a_tabulated_current_dependence_refines_the_affine_fit_and_reloads(capsys):
    """dependence="table": c0, c1, α, f_s held at each fitted current, linear in between, started from the
    affine fit (a special case of it), so its cost is no higher; the JSON reloads it exactly; it neither
    extrapolates nor drives the car."""
    from mr_suspension_env.identify import mr_damper_params
    from mr_suspension_env.identify.fitting import knot_key

    data = [str(DATA_DIR / f"10mm1Hz{c}A.txt") for c in ("0", "0x5", "1")]
    recs = [load_sine_test(d) for d in data]
    kw = dict(seed=0, starts=1, max_nfev=8, friction=True)
    affine = fit_current_dependent(recs, **kw)
    table = fit_current_dependent(recs, **kw, dependence="table")
    assert affine.dependence == "affine" and table.dependence == "table" and table.knots == (0.0, 0.5, 1.0)
    assert sum(e**2 for e in table.nrmse.values()) <= sum(e**2 for e in affine.nrmse.values()) * (1 + 1e-9)
    # at a knot the knot's values, between two knots the straight line through them
    assert table.model_at(0.5).alpha == table.params[knot_key("alpha", 0.5)]
    mid = 0.5 * (table.params[knot_key("c1", 0.5)] + table.params[knot_key("c1", 1.0)])
    assert table.model_at(0.75).c1 == pytest.approx(mid, rel=1e-12)
    with pytest.raises(ValueError, match=re.escape("1.2 A is outside the tabulated fit's currents 0–1 A")):
        table.model_at(1.2)
    j = json.loads(json.dumps(fit_to_json(table)))
    assert j["dependence"] == "table" and knot_key("f_s", 0.5) in j["fitted"]
    for r in recs:
        assert predict(j, r).nrmse == pytest.approx(table.nrmse[r.name], rel=1e-12)
    with pytest.raises(ValueError, match=re.escape("missing ['c0@0.5']")):
        load_fit({**j, "params": {k: v for k, v in j["params"].items() if k != "c0@0.5"}})
    with pytest.raises(ValueError, match="--dependence affine"):
        mr_damper_params(j)
    # the CLI: --dependence only with --current-dependent
    assert cli.main(["fit", "--model", "bingham", "--dependence", "table", "--data", data[0]]) == 2
    assert "--dependence table" in capsys.readouterr().err


def test_predict_command_prints_nrmse_and_writes_the_prediction(one_fit, tmp_path, capsys):
    (tmp_path / "fit.json").write_text(json.dumps(fit_to_json(one_fit[1])))
    data = [str(DATA_DIR / "10mm1Hz1A.txt"), str(DATA_DIR / "5mm3Hz1A.txt")]
    assert cli.main(["predict", "--params", str(tmp_path / "fit.json"), "--data", *data,
                     "--out", str(tmp_path / "pred.csv")]) == 0
    out = capsys.readouterr().out
    assert "on 10mm1Hz1A: NRMSE" in out and "on 5mm3Hz1A: NRMSE" in out and "mean NRMSE over 2 record(s)" in out
    header = (tmp_path / "pred.csv").read_text().splitlines()[0]
    assert header == "record,t,x,v,force_measured,force_predicted"


def test_fit_refuses_mixed_currents_without_current_dependent(capsys):
    data = [str(DATA_DIR / "10mm1Hz1A.txt"), str(DATA_DIR / "10mm1Hz0A.txt")]
    assert cli.main(["fit", "--model", "bingham", "--data", *data]) == 2
    assert "mixes coil currents (0 A, 1 A)" in capsys.readouterr().err


def test_the_measured_damper_drives_the_car_and_the_env():
    import gymnasium as gym

    from mr_suspension_env.identify import MEASURED_FIT, mr_damper_params

    params = mr_damper_params("measured")
    saved = json.loads(MEASURED_FIT.read_text())
    assert params["c1b"] == saved["params"]["c1b"] and (params["v_min"], params["v_max"]) == (0.0, 1.0)
    env = gym.make("MRQuarterCar-v0", config={"mr_damper": "measured"})
    assert env.action_space.high[0] == 1.0  # the command is the coil current, over the fitted range
    env.reset(seed=0, options={"road": "paper-step"})
    forces = []
    for k in range(200):
        obs, reward, *_, info = env.step(np.array([1.0 if k % 20 < 10 else 0.0], np.float32))
        assert np.isfinite(obs).all() and np.isfinite(reward)
        forces.append(info["damper_force"])
    assert np.ptp(forces) > 10.0  # the damper works on the car


def test_the_shipped_measured_fit_reproduces_its_own_record():
    from mr_suspension_env.identify import MEASURED_FIT

    saved = json.loads(MEASURED_FIT.read_text())
    rec = load_sine_test(DATA_DIR / "10mm1Hz1A.txt")
    assert predict(saved, rec).nrmse == pytest.approx(saved["nrmse"]["10mm1Hz1A"], rel=1e-9)


def test_a_single_current_fit_cannot_be_the_cars_damper(one_fit, tmp_path):
    import gymnasium as gym

    (tmp_path / "one.json").write_text(json.dumps(fit_to_json(one_fit[1])))
    with pytest.raises(ValueError, match="current-dependent fit"):
        gym.make("MRQuarterCar-v0", config={"mr_damper": str(tmp_path / "one.json")})


def test_the_benchmark_runs_the_laws_on_the_measured_damper(tmp_path):
    from agents.evaluation import EvaluationError, Suite, evaluate, resolve_policies, run_policy

    ((_, c, cfg),) = resolve_policies(["mr-max"], {"mr_damper": "measured"})
    assert c.predict(np.zeros((1, 6)))[0][0, 0] == 1.0 and cfg["mr_damper"] == "measured"
    suite = Suite({"iso-C-20": {"type": "iso8608", "road_class": "C", "speed": 20.0}}, (1,), 2.0)
    rows, hist = run_policy(c, cfg, suite)
    assert np.allclose(hist["voltage"], 1.0) and np.isfinite(rows[0]["return"])
    with pytest.raises(EvaluationError, match="env-config"):
        evaluate(["passive"], "unused.yml", 1, tmp_path / "out", env_config={"mr_damper": {"c0a": -1.0}})


def test_fit_predict_and_rank_models_draw_their_plots(tmp_path):
    rec = str(DATA_DIR / "10mm1Hz1A.txt")
    assert cli.main(["fit", "--model", "bingham", "--data", rec, "--out", str(tmp_path / "b.json"),
                     "--plot", str(tmp_path / "fit.png")]) == 0
    assert cli.main(["predict", "--params", str(tmp_path / "b.json"), "--data", rec,
                     "--plot", str(tmp_path / "pred.png")]) == 0
    assert cli.main(["rank-models", "--data", str(DATA_DIR), "--current", "1", "--models", "bingham",
                     "--out", str(tmp_path / "rank")]) == 0
    for png in (tmp_path / "fit.png", tmp_path / "pred.png", tmp_path / "rank" / "bingham.png"):
        assert png.stat().st_size > 10_000, png  # a drawn figure
    assert (tmp_path / "rank" / "ranking.md").read_text().startswith("_Made by `mr-suspension rank-models")


def test_a_current_dependent_fit_with_n_free_predicts_but_cannot_drive_the_car():
    from mr_suspension_env.identify import mr_damper_params

    recs = [load_sine_test(DATA_DIR / f"10mm1Hz{c}A.txt") for c in ("0", "1")]
    cf = fit_current_dependent(recs, seed=0, starts=1, max_nfev=15, free_n=True)
    j = json.loads(json.dumps({**fit_to_json(cf), "currents": [0.0, 1.0]}))
    assert "n" in j["fitted"] and "n" not in j["fixed"] and j["params"]["n"] != 2.0
    for r in recs:
        assert predict(j, r).nrmse == pytest.approx(cf.nrmse[r.name], rel=1e-12)
    with pytest.raises(ValueError, match="takes n = 2"):
        mr_damper_params(j)
