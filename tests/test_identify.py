"""Fitting on the shipped measurements of a real MR damper (data: MIT licence, see its LICENSE)."""

import numpy as np
import pytest

from mr_suspension_env.dampers import make_damper
from mr_suspension_env.identify import DATA_DIR, fit, load_csv, load_sine_test, model_force, nrmse, shipped_records


@pytest.fixture(scope="module")
def record_1A():
    return load_sine_test(DATA_DIR / "10mm1Hz1A.txt")


def test_shipped_data_and_licence_are_there():
    assert len(shipped_records()) == 20
    assert "MIT License" in (DATA_DIR / "LICENSE").read_text()


def test_loader_converts_to_si(record_1A):
    raw = np.loadtxt(DATA_DIR / "10mm1Hz1A.txt")
    assert record_1A.current == 1.0
    np.testing.assert_allclose(record_1A.x, raw[:, 1] * 1e-3)
    assert 0.009 < np.abs(record_1A.x).max() < 0.011  # a 10 mm test
    assert 1000 < np.abs(record_1A.force).max() < 2000


@pytest.fixture(scope="module")
def fits(record_1A):
    return {name: fit(name, [record_1A], seed=0) for name in ("bingham", "hysteretic_bingham", "modified_bouc_wen")}


def test_modified_bouc_wen_fits_a_1A_record_closely(fits):
    # 0.08: the paper's form with n = 2 reproduces the loops to about 5.6 % here; a clearly wrong model
    # (Bingham) misses by ~20 %.
    assert fits["modified_bouc_wen"].nrmse[0] < 0.08


def test_bingham_is_clearly_worse_than_the_hysteretic_models(fits):
    b = fits["bingham"].nrmse[0]
    assert b > 2 * fits["modified_bouc_wen"].nrmse[0] and b > 2 * fits["hysteretic_bingham"].nrmse[0]


def test_fits_are_reproducible_for_a_seed(record_1A, fits):
    again = fit("modified_bouc_wen", [record_1A], seed=0)
    assert again.params == fits["modified_bouc_wen"].params


def test_model_force_of_a_stateless_model_is_its_formula(record_1A):
    m = make_damper("bingham", c0=1000.0, Fy=500.0, f0=0.0)
    np.testing.assert_allclose(model_force(m, record_1A), 1000.0 * record_1A.v + 500.0 * np.sign(record_1A.v))


def test_csv_loader_units_and_bad_files(tmp_path):
    t = np.arange(20) * 0.01
    good = tmp_path / "good.csv"
    np.savetxt(good, np.column_stack([t, 5 * np.sin(t), 5 * np.cos(t), 100 * np.sin(t)]), delimiter=",",
               header="t,x,v,force", comments="")
    rec = load_csv(good, x_unit="mm", force_unit="kN")
    assert rec.x.max() == pytest.approx(5e-3 * np.sin(t).max()) and rec.force.max() == pytest.approx(
        1e5 * np.sin(t).max()
    )
    missing = tmp_path / "missing.csv"
    np.savetxt(missing, np.column_stack([t, t]), delimiter=",", header="t,x", comments="")
    with pytest.raises(ValueError, match="missing column"):
        load_csv(missing)
    nan = tmp_path / "nan.csv"
    data = np.column_stack([t, t, t, t])
    data[3, 3] = np.nan
    np.savetxt(nan, data, delimiter=",", header="t,x,v,force", comments="")
    with pytest.raises(ValueError, match="'force' has non-finite"):
        load_csv(nan)
    with pytest.raises(ValueError, match="unknown displacement unit 'inch'"):
        load_csv(good, x_unit="inch")
    three = tmp_path / "three.txt"
    np.savetxt(three, np.column_stack([t, t, t]))
    with pytest.raises(ValueError, match="expected 4 columns"):
        load_sine_test(three)


def test_bad_model_names(record_1A):
    with pytest.raises(ValueError, match="'nope'"):
        fit("nope", [record_1A])
    with pytest.raises(ValueError, match="not fitted yet"):
        fit("modified_bouc_wen_voltage", [record_1A])


def test_current_dependent_fit_covers_all_currents_with_one_model():
    from mr_suspension_env.identify import fit_current_dependent

    records = [load_sine_test(p) for p in sorted(DATA_DIR.glob("10mm1Hz*.txt"))]
    assert sorted(r.current for r in records) == [0.0, 0.25, 0.5, 0.75, 1.0]
    cf = fit_current_dependent(records, seed=0)
    assert max(cf.nrmse.values()) < 0.15  # one model for 0–1 A (0.067–0.086 measured)
    assert cf.params["alpha_b"] > 0 and cf.params["c0b"] > 0  # the yield force grows with current
    assert cf.model_at(1.0).alpha > cf.model_at(0.0).alpha
    with pytest.raises(ValueError, match="two or more currents"):
        fit_current_dependent(records[:1])


def test_the_general_z_map_solves_the_z_equation():
    """For n = 2 it agrees with the exact Riccati map; for n = 1.5 with Radau on dz/ds."""
    from scipy.integrate import solve_ivp

    from mr_suspension_env.identify.along_record import _riccati_params, general_z
    from mr_suspension_env.kernel.stroke_map import bouc_wen_z

    A, beta, gamma = 1.0, 3e6, 2e6
    p = _riccati_params(A, beta, gamma)
    for n in (2.0, 1.5):
        bound = (A / (beta + gamma)) ** (1.0 / n)
        for z0 in (-0.9 * bound, 0.0, 0.6 * bound):
            for ds in (0.02 * bound, -0.5 * bound, 5.0 * bound):

                d = float(np.sign(ds))  # dz/ds along |ds|, the stroke's direction d folded in
                ref = solve_ivp(lambda s, z, d=d, n=n: [d * A - (beta * d + gamma * np.sign(z[0])) * abs(z[0]) ** n],
                                (0.0, abs(ds)), [z0], method="Radau", rtol=1e-12, atol=1e-9 * bound).y[0, -1]
                got = general_z(z0, ds, A, beta, gamma, n)
                assert got == pytest.approx(ref, rel=1e-6, abs=5e-6 * bound)  # |z|^1.5 is not smooth at z = 0
                if n == 2.0:
                    assert got == pytest.approx(bouc_wen_z(z0, ds, p), rel=1e-7, abs=1e-9 * bound)


def test_records_count_alike_in_a_joint_fit():
    """The summed squares of a fit are the sum of its records' squared NRMSEs (weights by RMS force and
    length), so a 0 A test is not outvoted by the 1 A tests' tenfold forces."""
    from mr_suspension_env.identify.fitting import record_weights

    records = [load_sine_test(DATA_DIR / n) for n in ("10mm1Hz0A.txt", "25mm0x5Hz1A.txt")]
    model = make_damper("modified_bouc_wen", c0=2e4, k0=1e3, alpha=3e5, gamma=3e5, beta=3e5, f0=0.0, k1=1e3,
                        c1=3e5, A=1.0, n=2.0)
    from mr_suspension_env.identify import nrmse

    squares = sum(float(np.sum((w * (model_force(model, r) - r.force)) ** 2))
                  for w, r in zip(record_weights(records), records, strict=True))
    assert squares == pytest.approx(sum(e**2 for e in nrmse(model, records)), rel=1e-12)


def test_the_global_stage_and_its_flags(record_1A, tmp_path, capsys):
    """A differential-evolution start can only add a candidate: the fit is at least as good; the CLI
    passes --global and --free-n through, and --free-n on a model without n is refused."""
    import json

    from mr_suspension_env import cli

    local = fit("bingham", [record_1A], seed=0)
    assert fit("bingham", [record_1A], seed=0, global_stage=True).cost <= local.cost * (1 + 1e-9)
    out = tmp_path / "b.json"
    assert cli.main(["fit", "--model", "bingham", "--data", str(DATA_DIR / "10mm1Hz1A.txt"), "--global",
                     "--out", str(out)]) == 0
    assert json.loads(out.read_text())["model"] == "bingham"
    assert cli.main(["fit", "--model", "bingham", "--data", str(DATA_DIR / "10mm1Hz1A.txt"), "--free-n"]) != 0
    assert "bingham has no Bouc-Wen exponent n" in capsys.readouterr().err


def test_a_low_velocity_friction_branch_predicts_a_left_out_motion_better():
    # README "Does a fit predict a motion it did not see?": at 1 A, fitted to the other three motions, the
    # plain model predicts the 10 mm / 1 Hz test at NRMSE 0.085, the one with f_s·tanh(ẋ/v_s) at 0.052
    at = [load_sine_test(DATA_DIR / f"{m}1A.txt") for m in ("10mm1Hz", "25mm0x1Hz", "25mm0x5Hz", "5mm3Hz")]
    plain = fit("modified_bouc_wen", at[1:], seed=0)
    friction = fit("modified_bouc_wen_friction", at[1:], seed=0)
    assert friction.params["f_s"] > 100.0 and 1e-3 < friction.params["v_s"] < 0.05  # a friction of mm/s scale
    assert nrmse(friction.model, at[:1])[0] < 0.75 * nrmse(plain.model, at[:1])[0]
