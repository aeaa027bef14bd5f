"""Frequency responses: the passive car against its transfer function, the MR car at 2 V, bad input."""

import numpy as np
import pytest

from mr_suspension_env import QuarterCar
from mr_suspension_env.response import frequency_response, passive_transfer


def test_passive_response_matches_the_analytic_transfer_function():
    car = QuarterCar(damper="passive")
    f = np.array([0.5, 1.0, 1.3, 2.0, 5.0, 10.0, 11.0, 20.0])
    resp = frequency_response(car, frequencies=f, amplitude=0.01)
    analytic = passive_transfer(f, car.vehicle, car.passive.damping)
    for key in ("body_acceleration", "sws", "dtl"):
        np.testing.assert_allclose(getattr(resp, key), analytic[key], rtol=5e-3, err_msg=key)


def test_mr_at_2V_locks_at_low_frequency():
    f = np.array([1.0, 10.0])
    mr = frequency_response(QuarterCar(), 2.0, f, amplitude=0.01)
    passive = passive_transfer(f, QuarterCar().vehicle, 1080.0)
    assert mr.sws[0] < 0.1 * passive["sws"][0]  # nearly locked near body resonance


def test_bad_response_input():
    with pytest.raises(ValueError, match="frequencies"):
        frequency_response(frequencies=np.array([1.0, -2.0]))
    with pytest.raises(ValueError, match="amplitude"):
        frequency_response(amplitude=0.0)
