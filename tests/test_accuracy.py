"""The kernel against scipy's Radau (rtol 1e-10, atol 1e-12) on the paper's six scenarios and a random
road with a random command: peak and RMS of body acceleration, SWS and DTL within 0.5 % (the spec).

The whole histories are compared too, as a regression guard: where the internal stroke reverses
inside a substep, z(s) has a kink and RK4 loses its order for that substep, so the worst pointwise
body-acceleration error on a bang-bang command is a few % of its peak at 5 ms substeps (6.0 % measured
on the random case below; 0.6 % for SWS and DTL). Peaks and RMS are unaffected.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mr_suspension_env import HarmonicRoad, ISO8608Road, QuarterCar, StepRoad, simulate

from .reference import radau_outputs, road_at

TOL = 0.005  # peak and RMS
POINTWISE_TOL = {"a_body": 0.08, "sws": 0.01, "dtl": 0.01}  # worst |difference| / peak
SCENARIOS = [
    (road, damper, v)
    for road in (HarmonicRoad(0.1, 1.0), StepRoad(0.1, 0.0))
    for damper, v in (("passive", 0.0), ("mr", 0.0), ("mr", 2.0))
]


def _check(ours, ref, step: int) -> None:
    errs, pointwise = {}, {}
    for name in ("a_body", "sws", "dtl"):
        a, b = getattr(ours, name), ref[name][::step]
        assert a.shape == b.shape
        errs[f"peak {name}"] = abs(np.abs(a).max() - np.abs(b).max()) / np.abs(b).max()
        rms_a, rms_b = np.sqrt(np.mean(a**2)), np.sqrt(np.mean(b**2))
        errs[f"rms {name}"] = abs(rms_a - rms_b) / rms_b
        pointwise[name] = np.abs(a - b).max() / np.abs(b).max()
    worst = max(errs, key=errs.get)
    assert errs[worst] < TOL, f"{worst}: {100 * errs[worst]:.3f} % (all: {errs})"
    for name, err in pointwise.items():
        assert err < POINTWISE_TOL[name], f"pointwise {name}: {100 * err:.2f} %"


@pytest.fixture(scope="module")
def references():
    refs = {}
    for road, damper, v in SCENARIOS:
        car = QuarterCar(damper=damper)
        f = car.reference_rhs(lambda t, v=v: v, road_at(road.position))
        t_eval = np.arange(5001) * 0.001
        sol = solve_ivp(f, (0, 5), car.initial_state(v), method="Radau", rtol=1e-10, atol=1e-12, t_eval=t_eval)
        assert sol.success
        refs[(road, damper, v)] = car.outputs(sol.y.T, np.full(t_eval.size, v), road.position(t_eval))
    return refs


@pytest.mark.parametrize("dt", [0.001, 0.01], ids=["simulate-default-1ms", "env-default-10ms-2-substeps"])
@pytest.mark.parametrize("scenario", SCENARIOS, ids=[f"{type(r).__name__}-{d}-{v:g}V" for r, d, v in SCENARIOS])
def test_paper_scenarios_match_radau(references, scenario, dt):
    road, damper, v = scenario
    ours = simulate(road, QuarterCar(damper=damper), v, 5.0, dt)
    _check(ours, references[scenario], round(dt / 0.001))


def test_random_road_random_command_matches_radau():
    road = ISO8608Road("C", speed=20.0, duration=3.0, seed=7)
    volts = np.random.default_rng(3).choice([0.0, 0.5, 1.0, 2.0], size=300)  # 100 Hz ZOH, 3 s
    car = QuarterCar()
    ref = radau_outputs(car, road, volts, 0.01, 0.01)
    ours = simulate(road, car, volts, 3.0, 0.01)
    _check(ours, ref, 1)
