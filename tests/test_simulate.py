"""simulate(): rest on a flat road, records and CSV, held voltages, the passive steady state, bad input."""

import csv
import math

import numpy as np
import pytest

from mr_suspension_env import (
    HarmonicRoad,
    ISO8608Road,
    QuarterCar,
    Road,
    SimulationDiverged,
    StepRoad,
    VehicleParams,
    simulate,
)
from mr_suspension_env.params import V1_LIMITS
from mr_suspension_env.simulate import CSV_COLUMNS


@pytest.mark.parametrize("damper,voltage", [("passive", 0.0), ("mr", 0.0), ("mr", 2.0)])
def test_at_rest_on_a_flat_road_nothing_moves(damper, voltage):
    # The k1·x0 preload is balanced at equilibrium and the damper starts at rheological equilibrium.
    r = simulate(HarmonicRoad(0.0, 1.0), QuarterCar(damper=damper), voltage, 2.0, 0.01)
    for name in ("x_body", "a_body", "sws", "dtl", "damper_force", "z", "y"):
        assert np.abs(getattr(r, name)).max() == 0.0, name
    assert np.all(r.voltage_filtered == (voltage if damper == "mr" else 0.0))


def test_result_record_and_csv(tmp_path):
    r = simulate(StepRoad(0.05, 0.0), QuarterCar(), 1.0, 0.5, 0.001)
    assert r.t.shape == (501,) and r.t[-1] == pytest.approx(0.5)
    np.testing.assert_allclose(r.sws, r.x_body - r.x_wheel)
    np.testing.assert_allclose(r.dtl, 160000 * (r.x_road - r.x_wheel))
    np.testing.assert_allclose(r.sws_rate, r.v_body - r.v_wheel)
    # eq. 20: M_B·a_B = −k_s·SWS − f_d
    np.testing.assert_allclose(240 * r.a_body, -16000 * r.sws - r.damper_force, atol=1e-9)
    path = r.to_csv(tmp_path / "sub" / "run.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 502
    assert float(rows[-1][CSV_COLUMNS.index("sws")]) == pytest.approx(r.sws[-1], rel=1e-9)


def test_voltage_schedule_is_held_and_filtered():
    volts = np.r_[np.zeros(50), np.full(50, 2.0)]
    r = simulate(HarmonicRoad(0.0, 1.0), QuarterCar(), volts, 1.0, 0.01)
    assert r.voltage_command[49] == 0.0 and r.voltage_command[50] == 2.0
    # U̇ = −σ(U − v): after 10 ms at 2 V, U = 2·(1 − e^(−1.9))
    assert r.voltage_filtered[51] == pytest.approx(2 * (1 - math.exp(-190 * 0.01)), rel=1e-12)


def test_passive_steady_state_matches_the_analytic_transfer_function():
    f, a = 1.5, 0.01
    r = simulate(HarmonicRoad(a, f), QuarterCar(damper="passive"), 0.0, 20.0, 0.001)
    v = VehicleParams()
    w = 2 * np.pi * f
    c = 1080.0
    mass = np.diag([v.body_mass, v.wheel_mass])
    ks, kt = v.spring_stiffness, v.tire_stiffness
    k = np.array([[ks, -ks], [-ks, ks + kt]])
    damp = np.array([[c, -c], [-c, c]])
    x = np.linalg.solve(-(w**2) * mass + 1j * w * damp + k, np.array([0, v.tire_stiffness * a]))
    last = r.t >= 16.0
    assert np.abs(r.x_body[last]).max() == pytest.approx(abs(x[0]), rel=2e-3)
    assert np.abs(r.sws[last]).max() == pytest.approx(abs(x[0] - x[1]), rel=2e-3)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": -1.0}, "duration"),
        ({"dt": 0.0}, "dt"),
        ({"dt": math.nan}, "dt"),
        ({"voltage": 2.5}, "2.5"),
        ({"voltage": math.nan}, "nan"),
        ({"voltage": np.r_[np.zeros(9), [-1.0]], "duration": 0.1, "dt": 0.01}, "-1.0"),
        ({"voltage": np.zeros(3), "duration": 0.1, "dt": 0.01}, "10 commands"),
        ({"duration": 0.105, "dt": 0.01}, "whole number"),
    ],
)
def test_bad_input_names_the_value(kwargs, match):
    args = {"road": HarmonicRoad(), "car": QuarterCar(), "voltage": 0.0, "duration": 1.0, "dt": 0.01} | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(**args)


def test_bad_road_parameters():
    with pytest.raises(ValueError, match="frequency"):
        HarmonicRoad(0.1, 0.0)
    with pytest.raises(ValueError, match="time"):
        StepRoad(0.1, -1.0)


class _BrokenRoad(Road):
    def position(self, t):
        t = np.asarray(t, dtype=float)
        return np.where(t < 0.5, 0.0, np.nan)


@pytest.mark.parametrize(("dt", "where"), [(0.01, r"t=0\.49"), (0.001, r"t=0\.495 s and t=0\.5 s")])
def test_non_finite_state_raises_with_time_and_state(dt, where):
    # dt = 1 ms: 5 ms substeps with output between them (kernel.dense), the road breaking inside a chunk
    # of substeps (the outputs of the substeps before it are written, the state is the last finite one)
    with pytest.raises(SimulationDiverged, match=where + ".*last finite state") as info:
        simulate(_BrokenRoad(), QuarterCar(), 1.0, 1.0, dt)
    assert "nan" not in str(info.value).split("state")[-1].lower()


@pytest.mark.parametrize("car", [QuarterCar(), QuarterCar(damper="passive"),
                                 QuarterCar(limits=V1_LIMITS, split_reversals=True)], ids=["v0", "passive", "v1"])
def test_output_between_substeps_keeps_the_substep_ends_bit_for_bit(car):
    # 1 ms output comes from 5 ms substeps: every 5th sample is the 5 ms run's own, bit for bit, and the
    # samples between are about as close to a run at 1 ms substeps as the substep ends are (the ends'
    # error twice over, plus 0.1 % of the peak for the interpolation).
    road = ISO8608Road("D", speed=25.0, duration=2.0, seed=1)
    fine, coarse = simulate(road, car, 1.0, 2.0, 0.001), simulate(road, car, 1.0, 2.0, 0.005)
    exact = simulate(road, car, 1.0, 2.0, 0.001, max_substep=0.001)
    for name in ("x_body", "v_body", "a_body", "sws", "dtl", "damper_force", "y", "z", "voltage_filtered"):
        np.testing.assert_array_equal(getattr(fine, name)[::5], getattr(coarse, name), err_msg=name)
        at_ends = np.abs(getattr(coarse, name) - getattr(exact, name)[::5]).max()
        between = np.abs(getattr(fine, name) - getattr(exact, name)).max()
        assert between <= 2.0 * at_ends + 1e-3 * np.abs(getattr(exact, name)).max(), name
    np.testing.assert_array_equal(fine.x_road, road.samples(0.0, 0.001, 2001))


def test_harmonic_output_between_substeps_reads_the_road_to_rounding_and_the_ends_bit_for_bit():
    # HarmonicRoad.output_samples (angle addition) between the substeps; the substep ends are the
    # integrator's own road heights, as in a run sampled at the substeps
    road = HarmonicRoad(0.1, 1.0)
    fine, coarse = simulate(road, QuarterCar(), 2.0, 5.0, 0.001), simulate(road, QuarterCar(), 2.0, 5.0, 0.005)
    np.testing.assert_array_equal(fine.x_road[::5], coarse.x_road)
    np.testing.assert_allclose(fine.x_road, road.position(fine.t), rtol=0, atol=1e-14)
    np.testing.assert_allclose(fine.dtl, 160000 * (fine.x_road - fine.x_wheel), rtol=1e-9, atol=1e-9)


def test_a_command_changing_every_output_interval_sets_the_substep():
    # The command is held over a substep, so one that changes every 1 ms is integrated at 1 ms.
    road = ISO8608Road("C", speed=20.0, duration=1.0, seed=2)
    volts = np.random.default_rng(0).choice([0.0, 2.0], 1000)
    a = simulate(road, QuarterCar(), volts, 1.0, 0.001)
    b = simulate(road, QuarterCar(), volts, 1.0, 0.001, max_substep=0.001)
    np.testing.assert_array_equal(a.a_body, b.a_body)
    held = np.repeat(volts[::5], 5)  # held over 5 ms: 5 ms substeps, not the same numbers
    assert not np.array_equal(simulate(road, QuarterCar(), held, 1.0, 0.001).a_body,
                              simulate(road, QuarterCar(), held, 1.0, 0.001, max_substep=0.001).a_body)
