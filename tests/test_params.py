"""Table 1 parameters, the derived quantities, and the parameters' validation."""

import math

import pytest

from mr_suspension_env import MRDamperParams, PassiveDamperParams, QuarterCar, VehicleParams


def test_paper_defaults():
    v, d = VehicleParams(), MRDamperParams()
    assert (v.body_mass, v.wheel_mass, v.spring_stiffness, v.tire_stiffness) == (240, 36, 16000, 160000)
    assert PassiveDamperParams().damping == 1080
    assert (d.c0a, d.c0b, d.k0, d.c1a, d.c1b, d.k1, d.x0) == (784, 1803, 3610, 14649, 34622, 840, 0.0908)
    assert (d.alpha_a, d.alpha_b, d.gamma, d.beta, d.A, d.n, d.sigma) == (12441, 38430, 136320, 2059020, 58, 2, 190)
    assert (d.v_min, d.v_max) == (0.0, 2.0)


def test_derived_quantities():
    v, d = VehicleParams(), MRDamperParams()
    assert v.static_tire_load == pytest.approx(276 * 9.80665)
    assert d.z_max == pytest.approx(5.14e-3, rel=1e-3)  # 5.14 mm for Table 1: (A/(β+γ))^(1/2)
    assert d.c0(2.0) == 784 + 2 * 1803 and d.c1(1.0) == 14649 + 34622 and d.alpha(0.5) == 12441 + 0.5 * 38430
    assert d.preload == pytest.approx(840 * 0.0908)
    assert 1.0 < v.body_frequency_hz < 1.5 and 10 < v.wheel_frequency_hz < 12


@pytest.mark.parametrize("field", ["body_mass", "wheel_mass", "spring_stiffness", "tire_stiffness"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_vehicle_rejects_non_positive(field, bad):
    with pytest.raises(ValueError, match=field):
        VehicleParams(**{field: bad})


def test_damper_rejections_name_the_field():
    with pytest.raises(ValueError, match="damping"):
        PassiveDamperParams(damping=-5)
    with pytest.raises(ValueError, match="sigma"):
        MRDamperParams(sigma=0)
    with pytest.raises(ValueError, match="n must"):
        MRDamperParams(n=0)
    with pytest.raises(ValueError, match="v_max"):
        MRDamperParams(v_min=1.0, v_max=1.0)
    with pytest.raises(ValueError, match="beta"):
        MRDamperParams(beta=-1e6, gamma=1e5)


def test_voltage_range_is_configurable_and_checked():
    d = MRDamperParams(v_max=5.0)
    assert d.check_voltage(4.5) == 4.5
    for bad in (-0.1, 5.1, math.nan, "x"):
        with pytest.raises(ValueError, match="voltage"):
            d.check_voltage(bad)


def test_unknown_damper_and_unsupported_exponent():
    with pytest.raises(ValueError, match="'viscous'"):
        QuarterCar(damper="viscous")
    with pytest.raises(ValueError, match="n = 2"):
        QuarterCar(mr=MRDamperParams(n=1.5))
