"""What the paper says each model does, in numbers."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mr_suspension_env import HarmonicRoad, QuarterCar, StepRoad, simulate
from mr_suspension_env.dampers import MODELS, make_damper
from mr_suspension_env.dampers.car import simulate_with_damper
from mr_suspension_env.dampers.loops import sine_loop

HYSTERETIC = ["hysteretic_bingham", "hysteretic_bingham_mass", "bouc_wen", "bouc_wen_mass", "modified_bouc_wen",
              "modified_bouc_wen_mass", "modified_bouc_wen_voltage", "bouc_wen_variable_damping"]
BOUC_WEN = ["bouc_wen", "bouc_wen_mass", "modified_bouc_wen", "modified_bouc_wen_mass", "modified_bouc_wen_voltage",
            "bouc_wen_variable_damping"]
MASS_PAIRS = [("hysteretic_bingham", "hysteretic_bingham_mass", 14424.0), ("bouc_wen", "bouc_wen_mass", 14424.0),
              ("modified_bouc_wen", "modified_bouc_wen_mass", 14929.0)]


def test_paper_parameters_are_the_defaults():
    assert (make_damper("bingham").c0, make_damper("bingham").Fy, make_damper("bingham").f0) == (800000, 160000, -1449)
    hb = make_damper("herschel_bulkley")
    assert (hb.k, hb.Fy, hb.M) == (250000, 160000, 1.9)
    bw = make_damper("bouc_wen")
    assert (bw.alpha, bw.gamma, bw.beta, bw.n, bw.A, bw.k0) == (472710, 5100.7, 150, 2.2021, 550.57, 279.14)
    m = make_damper("modified_bouc_wen")
    assert (m.c0, m.c1, m.k1, m.n, m.beta, m.gamma) == (533100, 28566000, 64.0617, 6.6862, 8446.5, 4429.6)
    vd = make_damper("bouc_wen_variable_damping")
    assert (vd.a1, vd.a2, vd.p1, vd.beta, vd.m) == (3308891, 24.9054, 0.5403, 21.637, 14929)


def _branch_forces(loop, v_star):
    """Forces at velocity v_star on the rising-displacement and the falling-displacement branches... of the
    velocity: one branch has increasing velocity (x < 0 side), the other decreasing (x > 0 side)."""
    s = loop.last
    v, f, a = loop.v[s], loop.force[s], loop.a[s]
    out = []
    for accel in (True, False):
        mask = (a > 0) if accel else (a < 0)
        i = np.argmin(np.where(mask, np.abs(v - v_star), np.inf))
        out.append(f[i])
    return out


def test_bingham_is_single_valued_off_zero_velocity():
    loop = sine_loop(make_damper("bingham"))
    for v_star in (-0.1, -0.02, 0.01, 0.05, 0.1):
        up, down = _branch_forces(loop, v_star)
        assert up == pytest.approx(down, rel=1e-3)


def test_herschel_bulkley_thins_and_reduces_to_bingham():
    hb = make_damper("herschel_bulkley")
    eta = hb.equivalent_viscosity(np.array([0.01, 0.05, 0.1, 0.5]))
    assert np.all(np.diff(eta) < 0)  # M > 1: shear thinning
    v = np.linspace(-0.3, 0.3, 61)
    hb1 = make_damper("herschel_bulkley", M=1.0, k=800000.0)
    np.testing.assert_array_equal(hb1.force(0, v, 0, None), make_damper("bingham").force(0, v, 0, None))


@pytest.mark.parametrize("name", HYSTERETIC)
def test_hysteretic_models_show_pre_yield_hysteresis(name):
    loop = sine_loop(make_damper(name), voltage=1.0)
    up, down = _branch_forces(loop, 0.0)
    assert abs(up - down) > 0.2 * loop.peak_force()


@pytest.mark.parametrize("plain,with_mass,m", MASS_PAIRS)
def test_mass_element_adds_exactly_m_times_acceleration(plain, with_mass, m):
    a, b = sine_loop(make_damper(plain)), sine_loop(make_damper(with_mass))
    np.testing.assert_allclose(b.force - a.force, m * a.a, rtol=1e-9, atol=1e-6)


def test_the_friction_branch_adds_exactly_its_tanh():
    plain = sine_loop(make_damper("modified_bouc_wen"), 0.01, 1.0)
    np.testing.assert_array_equal(sine_loop(make_damper("modified_bouc_wen_friction"), 0.01, 1.0).force, plain.force)
    rubbing = sine_loop(make_damper("modified_bouc_wen_friction", f_s=500.0, v_s=0.005), 0.01, 1.0)
    np.testing.assert_allclose(rubbing.force - plain.force, 500.0 * np.tanh(plain.v / 0.005), rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("name", list(MODELS))
def test_every_model_dissipates_energy_per_steady_cycle(name):
    for amplitude, frequency in ((0.02, 1.0), (0.005, 3.0)):
        assert sine_loop(make_damper(name), amplitude, frequency, voltage=1.0).energy_per_cycle() > 0


def test_voltage_dependent_force_grows_monotonically_with_voltage():
    peaks = [sine_loop(make_damper("modified_bouc_wen_voltage"), voltage=v).peak_force() for v in np.linspace(0, 2, 6)]
    energies = [sine_loop(make_damper("modified_bouc_wen_voltage"), voltage=v).energy_per_cycle()
                for v in np.linspace(0, 2, 6)]
    assert np.all(np.diff(peaks) > 0) and np.all(np.diff(energies) > 0)


@pytest.mark.parametrize("name", BOUC_WEN)
def test_bouc_wen_state_stays_within_its_bound(name):
    model = make_damper(name)
    zi = model.state_names.index("z")
    for amplitude, frequency in ((0.02, 1.0), (0.05, 2.0)):
        loop = sine_loop(model, amplitude, frequency, voltage=2.0)
        z = loop.states[zi]
        assert np.abs(z).max() <= model.z_bound() * (1 + 1e-6)
        assert np.abs(z).max() > 0.9 * model.z_bound()  # and it gets there: the test can fail


@settings(max_examples=25, deadline=None)
@given(
    name=st.sampled_from(list(MODELS)),
    amplitude=st.floats(1e-4, 0.1),
    frequency=st.floats(0.1, 10.0),
    voltage=st.floats(0.0, 2.0),
)
def test_no_model_returns_a_non_finite_force(name, amplitude, frequency, voltage):
    loop = sine_loop(make_damper(name), amplitude, frequency, voltage, cycles=2, points_per_cycle=200)
    assert np.all(np.isfinite(loop.force)) and np.all(np.isfinite(loop.states))


@pytest.mark.parametrize(
    "name,kwargs,match",
    [
        ("bingham", {"c0": -1.0}, "c0"),
        ("herschel_bulkley", {"M": 0.0}, "M"),
        ("bouc_wen", {"n": 0.0}, "n must be a positive"),
        ("bouc_wen", {"n": -2.0}, "n must be a positive"),
        ("modified_bouc_wen", {"c1": math.nan}, "c1"),
        ("bouc_wen_mass", {"m": -5.0}, "m must be"),
        ("bouc_wen", {"beta": -6000.0}, "beta \\+ gamma"),
        ("bouc_wen", {"colour": 1}, "colour"),
        ("modified_bouc_wen_friction", {"f_s": -1.0}, "f_s"),
        ("modified_bouc_wen_friction", {"v_s": 0.0}, "v_s"),
        ("nope", {}, "'nope'"),
    ],
)
def test_bad_parameters_name_the_field(name, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_damper(name, **kwargs)


def test_bad_loop_excitation():
    with pytest.raises(ValueError, match="amplitude"):
        sine_loop(make_damper("bingham"), amplitude=0.0)
    with pytest.raises(ValueError, match="cycles"):
        sine_loop(make_damper("bingham"), cycles=0)


@pytest.mark.parametrize("road", [HarmonicRoad(0.1, 1.0), StepRoad(0.1, 0.0)], ids=["harmonic", "step"])
def test_table1_model_in_the_car_matches_the_fast_kernel(road):
    generic = simulate_with_damper(road, make_damper("modified_bouc_wen_voltage"), voltage=2.0, duration=3.0)
    # 1 ms substeps: sample by sample, v0's one-piece 5 ms substeps are up to 3 % of the peak off where
    # the stroke reverses (the same model; tests/test_accuracy.py holds the kernel's error)
    fast = simulate(road, QuarterCar(), 2.0, 3.0, 0.001, max_substep=0.001)
    for key in ("sws", "dtl", "a_body"):
        a, b = getattr(generic, key), getattr(fast, key)
        assert np.abs(a - b).max() < 5e-3 * np.abs(b).max(), key


@pytest.mark.parametrize("name", list(MODELS))
def test_every_model_plugs_into_the_quarter_car(name):
    r = simulate_with_damper(HarmonicRoad(0.02, 1.5), make_damper(name), voltage=1.0, duration=1.0, dt=0.002)
    assert np.all(np.isfinite(r.sws)) and np.abs(r.sws).max() > 0
    if make_damper(name).mass:  # eq. 20 still holds with the solved algebraic loop
        np.testing.assert_allclose(240 * r.a_body, -16000 * r.sws - r.damper_force, atol=1e-6)


@pytest.mark.parametrize("name", ["bouc_wen", "bouc_wen_mass", "modified_bouc_wen", "modified_bouc_wen_mass",
                                  "bouc_wen_variable_damping"])
@pytest.mark.parametrize(("kwargs", "match"), [({"gamma": -1e6}, "gamma must be >= 0"),
                                               ({"beta": -1e9}, "beta \\+ gamma must be > 0"),
                                               ({"A": 0.0}, "A must be a positive")])
def test_parameters_outside_the_bounded_hysteresis_region_are_refused(name, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_damper(name, **kwargs)


def test_gamma_below_zero_really_lets_z_run_away():
    """Why γ < 0 is refused: Table 1 with γ = −10⁶, driven by a sine stroke, takes z far past z_max."""
    from mr_suspension_env.dampers.bouc_wen import bouc_wen_rate
    from mr_suspension_env.params import MRDamperParams

    d = MRDamperParams()
    beta, gamma, z_max = d.beta, -1e6, (d.A / (d.beta - 1e6)) ** 0.5
    t = np.linspace(0.0, 2.0, 200_001)
    r = 0.05 * 2 * np.pi * np.cos(2 * np.pi * t)  # stroke rate of a 5 cm, 1 Hz sine
    z = 0.0
    for k in range(t.size - 1):  # explicit Euler at 10 µs: fine for this check
        z += (t[k + 1] - t[k]) * bouc_wen_rate(z, r[k], d.A, beta, gamma, 2.0)
        if abs(z) > 10 * z_max:
            break
    assert abs(z) > 10 * z_max and t[k] > 0.25  # it ran away after the first reversal (t = 0.25 s)
