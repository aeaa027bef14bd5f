"""MRQuarterCar-v1: tire lift-off, suspension stops, substeps split at kinks; v0 frozen beside it."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import mr_suspension_env  # noqa: F401  (registers the envs)
from mr_suspension_env import HarmonicRoad, ISO8608Road, QuarterCar, StepRoad, kernel, simulate
from mr_suspension_env.config import default_config, merge_config
from mr_suspension_env.params import GRAVITY, V1_LIMITS, ChassisLimits
from mr_suspension_env.simulate import road_samples

from .reference import radau_outputs

V1_CAR = QuarterCar(limits=V1_LIMITS, split_reversals=True)


def _make(version: str, **kwargs):
    with warnings.catch_warnings():  # v0's "a newer version exists" notice
        warnings.simplefilter("ignore", DeprecationWarning)
        return gym.make(f"MRQuarterCar-{version}", **kwargs)


def test_v0_is_frozen_to_its_fingerprint():
    # A fingerprint of one v0 episode, recorded before v1 existed (and before the kernel became a package):
    # any change to v0's model fails here. numba compiles the kernel for the host CPU, and its instruction
    # selection moves the last bits: on an AMD EPYC (2026-12-23) the reward sum came out 1 ulp (2e-12) from the
    # recording machine's with the same code, so the sum is held to 1e-13 relative (≈ 7e-10) rather than to
    # the bit (a change of the model moves it by far more; the accuracy tests check the physics itself).
    env = _make("v0")
    obs, _ = env.reset(seed=5)
    rewards = []
    for k in range(200):
        obs, reward, *_ = env.step(np.array([(k % 7) / 3.0], np.float32))
        rewards.append(reward)
    assert float(np.sum(rewards)) == pytest.approx(-6728.618663831589, rel=1e-13, abs=0.0)
    assert float(np.abs(obs).sum()) == pytest.approx(42.576927185058594, rel=1e-6, abs=0.0)  # float32
    env.close()


def test_v1_defaults_and_registration():
    env = _make("v1")
    cfg = env.unwrapped.config
    assert cfg["limits"] == {"tire_lift_off": True, "stop_stroke": 0.08, "stop_stiffness": 4e6}
    assert cfg["split_reversals"] is True
    assert cfg["pre_roll"] == 2.0 and default_config("v0")["pre_roll"] == 0.0
    assert env.unwrapped.observation_names == _make("v0").unwrapped.observation_names
    sws = env.unwrapped.observation_names.index("sws")
    assert 0.3 < env.observation_space.high[sws] < 1.0  # tightened by the stops (v0: 5 m)
    env.close()


def test_the_v1_tire_never_pulls_and_the_wheel_flies():
    road = StepRoad(0.1, 0.0)  # the paper's step: v0's tire ends up in tension
    v0 = simulate(road, QuarterCar(), 2.0, 1.0, 0.001)
    v1 = simulate(road, V1_CAR, 2.0, 1.0, 0.001)
    load = QuarterCar().vehicle.static_tire_load
    assert v0.dtl.min() < -1.5 * load  # the two-sided tire pulls the wheel down (0.64x the static load)
    assert v1.dtl.min() >= -load * (1 + 1e-12)  # never below "no force at all"
    assert (v1.dtl <= -load * (1 - 1e-12)).any()  # and the wheel does leave the road


def test_the_stops_hold_the_travel():
    # A 0.2 m step at 0 V: v0 travels far past 0.08 m; v1's stops push back and take up the travel.
    road = StepRoad(0.2, 0.0)
    v0 = simulate(road, QuarterCar(), 0.0, 1.0, 0.001)
    car = QuarterCar(limits=V1_LIMITS, split_reversals=True)
    env = _make("v1", config={"road": {"type": "step", "height": 0.2, "time": 0.0}, "initial_voltage": 0.0})
    env.reset(seed=0)
    sws, stop = [], []
    for _ in range(100):
        info = env.step(np.array([0.0], np.float32))[4]
        sws.append(info["sws"])
        stop.append(info["stop_force"])
    sws, stop = np.array(sws), np.array(stop)
    assert np.abs(sws).max() < 0.8 * np.abs(v0.sws).max()  # the stops take up the travel
    held_100g = car.limits.stop_stroke + np.sqrt(100 * car.vehicle.body_mass * GRAVITY / car.limits.stop_stiffness)
    assert np.abs(sws).max() < held_100g
    over = np.abs(sws) > 0.08
    assert over.any() and (stop[over] != 0).all() and (stop[~over] == 0).all()
    assert (np.sign(stop[over]) == -np.sign(sws[over])).all()  # they push back towards equilibrium
    env.close()


@pytest.fixture(scope="module")
def rough_bang_bang():
    """The issue's hard case: an ISO class E road at 30 m/s, a random 100 Hz 0/2 V command, 3 s."""
    road = ISO8608Road("E", speed=30.0, duration=3.0, seed=7)
    volts = np.random.default_rng(3).choice([0.0, 2.0], size=300)
    return road, volts


# Worst |ours − Radau| / peak over every 10 ms sample at the default 5 ms substep (Radau rtol 1e-9).
# The paper's car with split substeps meets 1 % (0.84 % measured; 8.3 % without the split); v1's
# lift-off and stops leave it at 1.3 % (a_body 1.12 %, damper force 1.26 % measured). With the
# pieces where z swings redone in halves (refine_transits) both meet the 1 %: v0 0.37 %,
# v1 0.43 % measured (damper force; a_body 0.37 % / 0.39 %).
SAMPLE_TOL = {"v0 split": 0.01, "v1": 0.014, "v0 refined": 0.01, "v1 refined": 0.01}
SAMPLE_CARS = {"v0 split": QuarterCar(split_reversals=True), "v1": V1_CAR,
               "v0 refined": QuarterCar(split_reversals=True, refine_transits=True),
               "v1 refined": QuarterCar(limits=V1_LIMITS, split_reversals=True, refine_transits=True)}


@pytest.mark.parametrize("model", ["v0", "v1"])
def test_every_sample_matches_radau(rough_bang_bang, model):
    road, volts = rough_bang_bang
    cases = [case for case in SAMPLE_TOL if case.startswith(model)]
    # one reference for the model: the split and the refined split are schemes, not physics
    ref = radau_outputs(SAMPLE_CARS[cases[0]], road, volts, 0.01, 0.01, rtol=1e-9, atol=1e-12)
    for case in cases:
        ours = simulate(road, SAMPLE_CARS[case], volts, 3.0, 0.01)
        for name in ("a_body", "sws", "dtl", "damper_force"):
            err = np.abs(getattr(ours, name) - ref[name]).max() / np.abs(ref[name]).max()
            assert err < SAMPLE_TOL[case], f"{case}, {name}: {100 * err:.3f} % of its peak"


def test_output_between_substeps_matches_radau(rough_bang_bang):
    # simulate()'s default 1 ms output from 5 ms substeps (RK4's continuous extension, kernel.dense) on
    # the hard case: peaks and RMS within 0.5 % (the spec; 0.08 % measured), every sample within 3 %
    # of its peak (2.8 % measured for the damper force, the interpolated samples next to a kink).
    road, volts = rough_bang_bang
    ref = radau_outputs(V1_CAR, road, volts, 0.01, 0.001, rtol=1e-9, atol=1e-12)
    ours = simulate(road, V1_CAR, np.repeat(volts, 10), 3.0, 0.001)
    for name in ("a_body", "sws", "dtl", "damper_force"):
        a, b = getattr(ours, name), ref[name]
        peak = np.abs(b).max()
        assert abs(np.abs(a).max() - peak) < 0.005 * peak, name
        assert abs(np.sqrt(np.mean(a**2)) - np.sqrt(np.mean(b**2))) < 0.005 * np.sqrt(np.mean(b**2)), name
        assert np.abs(a - b).max() < 0.03 * peak, f"{name}: {100 * np.abs(a - b).max() / peak:.2f} % of its peak"


def test_tire_damping_matches_radau_and_damps_the_wheel(rough_bang_bang):
    # c_t·(ẋ_r − ẋ_W) in the tire force (VehicleParams.tire_damping), with the road's rate the kernel
    # takes from its samples: peaks and RMS within 0.5 % of Radau on the road's exact rate (class D at
    # 10 m/s, 0.29 % measured; the road's rate reaches 100 Hz there: README has rougher cases), and the
    # wheel-hop DTL smaller than without it.
    from mr_suspension_env import VehicleParams

    _, volts = rough_bang_bang
    road = ISO8608Road("D", speed=10.0, duration=3.0, seed=7)
    damped = QuarterCar(vehicle=VehicleParams(tire_damping=500.0), limits=V1_LIMITS, split_reversals=True)
    ref = radau_outputs(damped, road, volts, 0.01, 0.01, rtol=1e-9, atol=1e-12)
    ours = simulate(road, damped, volts, 3.0, 0.01)
    for name in ("a_body", "sws", "dtl", "damper_force"):
        a, b = getattr(ours, name), ref[name]
        assert abs(np.abs(a).max() - np.abs(b).max()) < 0.005 * np.abs(b).max(), name
        assert abs(np.sqrt(np.mean(a**2)) - np.sqrt(np.mean(b**2))) < 0.005 * np.sqrt(np.mean(b**2)), name
    hop = HarmonicRoad(0.005, damped.vehicle.wheel_frequency_hz)
    wheel_dtl = [np.sqrt(np.mean(simulate(hop, QuarterCar(vehicle=VehicleParams(tire_damping=c)), 0.0, 3.0,
                                          0.001).dtl[1000:] ** 2)) for c in (0.0, 500.0)]
    assert wheel_dtl[1] < 0.95 * wheel_dtl[0]


def test_split_substeps_in_blocks_equal_the_one_car_path():
    n, k, m = kernel.PARALLEL_MIN_CARS + 20, 60, 2
    roads = np.stack([road_samples(ISO8608Road("E", 30.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    volts = np.random.default_rng(1).choice([0.0, 2.0], (n, k))
    for damper in ("mr", "passive"):
        car = QuarterCar(damper=damper, limits=V1_LIMITS, split_reversals=True)
        out, bad = kernel.rollout(np.tile(car.initial_state(0.0), (n, 1)), volts, roads, 0.005, m, car.packed)
        assert (bad == -1).all()
        assert out[..., kernel.OUTPUT_INDEX["airborne"]].mean() > 0.05  # the road throws the wheel
        for i in (0, n // 2, n - 1):
            o1, _ = kernel.rollout(car.initial_state(0.0)[None, :], volts[i : i + 1], roads[i : i + 1], 0.005, m,
                                   car.packed)
            scale = np.abs(o1[0]).max(axis=0) + 1e-300
            assert (np.abs(o1[0] - out[i]) <= 1e-11 * scale).all(), damper
            if damper == "passive":  # no exp, no z map: the blocks' split pieces are the one car's, bit for bit
                np.testing.assert_array_equal(o1[0], out[i])


def test_refined_split_where_it_applies_and_where_it_is_refused(rough_bang_bang):
    road, volts = rough_bang_bang
    refined = SAMPLE_CARS["v1 refined"]
    # it redoes some substeps, and only those: off, the same car gives v1's numbers bit for bit
    a, b = simulate(road, refined, volts, 3.0, 0.01), simulate(road, V1_CAR, volts, 3.0, 0.01)
    assert not np.array_equal(a.damper_force, b.damper_force)
    np.testing.assert_array_equal(simulate(road, QuarterCar(limits=V1_LIMITS, split_reversals=True,
                                                            refine_transits=False), volts, 3.0, 0.01).damper_force,
                                  b.damper_force)
    # the blocks (SIMD, a batch of PARALLEL_MIN_CARS or more) redo the same pieces as one car does, to rounding
    n, k, m = kernel.PARALLEL_MIN_CARS + 6, 40, 2
    roads = np.stack([road_samples(ISO8608Road("E", 30.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    cmd = np.random.default_rng(1).choice([0.0, 2.0], (n, k))
    for car in (refined, SAMPLE_CARS["v0 refined"]):
        out, bad = kernel.rollout(np.tile(car.initial_state(0.0), (n, 1)), cmd, roads, 0.005, m, car.packed)
        assert (bad == -1).all()
        for i in (0, n // 2, n - 1):
            o1, _ = kernel.rollout(car.initial_state(0.0)[None, :], cmd[i : i + 1], roads[i : i + 1], 0.005, m,
                                   car.packed)
            scale = np.abs(o1[0]).max(axis=0) + 1e-300
            assert (np.abs(o1[0] - out[i]) <= 1e-11 * scale).all()
    split, _ = kernel.rollout(np.tile(V1_CAR.initial_state(0.0), (n, 1)), cmd, roads, 0.005, m, V1_CAR.packed)
    out, _ = kernel.rollout(np.tile(refined.initial_state(0.0), (n, 1)), cmd, roads, 0.005, m, refined.packed)
    moved = np.abs(out - split).max(axis=(1, 2)) > 1e-9 * np.abs(split).max()
    assert moved.all()  # the blocks do refine: on this road every run has transits redone
    # output finer than the substep: integrated at the output interval (no dense output for it yet)
    fine = simulate(road, refined, 2.0, 0.5, 0.001)
    np.testing.assert_array_equal(fine.damper_force, simulate(road, refined, 2.0, 0.5, 0.001,
                                                              max_substep=0.001).damper_force)
    with pytest.raises(ValueError, match="needs split_reversals"):
        QuarterCar(refine_transits=True)
    with pytest.raises(ValueError, match="'refine_transits' must be true or false"):
        merge_config(default_config("v1"), {"refine_transits": "yes"})
    with pytest.raises(ValueError, match="'refine_transits' needs 'split_reversals'"):
        merge_config(default_config("v0"), {"refine_transits": True})
    env = _make("v1", config={"refine_transits": True})
    env.reset(seed=0)
    for _ in range(20):
        obs, reward, *_ = env.step(np.array([2.0], np.float32))
    assert np.isfinite(obs).all() and np.isfinite(reward)
    env.close()


def test_extreme_roads_stay_in_the_v1_box():
    from mr_suspension_env.vector_env import MRQuarterCarV1VectorEnv

    cfg = {"road": {"type": "iso8608", "road_class": "H", "speed": 40.0, "seed": 3},
           "observation": {"full_state": True, "damper_force": True}}
    venv = MRQuarterCarV1VectorEnv(8, config=cfg)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(500):
        obs, reward, *_ = venv.step(rng.choice([0.0, 2.0], (8, 1)).astype(np.float32))
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
        assert venv.single_observation_space.contains(obs[0])
        assert (obs >= venv.single_observation_space.low).all() and (obs <= venv.single_observation_space.high).all()
    venv.close()


def _start(pre_roll: float, wk: bool = False, seed: int = 4):
    cfg = {"pre_roll": pre_roll, "reward": {"acc_weighting": "wk" if wk else "none"}}
    env = _make("v1", config=cfg)
    env.reset(seed=seed)
    return env.unwrapped


def test_v1_starts_in_the_roads_steady_state():
    # The start after the default 2 s pre-roll is what a 6 s pre-roll gives, to a few % of the
    # state's spread on the road: the start-up transient has died out. From rest it has not.
    long, default, rest = _start(6.0), _start(2.0), _start(0.0)
    assert long.road == default.road == rest.road  # the same episode road (the same reset seed)
    spread = []
    for _ in range(300):
        long.step(np.array([0.0], np.float32))
        spread.append(long._batch.states[0, :4].copy())
    spread = np.std(spread, axis=0)
    s6, s2, s0 = (e._batch.states[0, :4] for e in (_start(6.0), default, rest))
    assert (np.abs(s2 - s6) < 0.15 * spread).all(), (s2 - s6) / spread
    assert (np.abs(s0 - s6) > 0.3 * spread).any()  # at rest: far from the road's motion
    assert np.abs(s2[1]) > 0  # moving at t = 0


def test_the_pre_roll_warms_the_wk_filter():
    # The Wk filter runs over the pre-roll too: the first step's weighted acceleration is not that of a
    # filter started cold at t = 0, and the filter never feeds back into the car.
    env = _start(2.0, wk=True)
    env.step(np.array([0.0], np.float32))
    a_w = env._batch.a_weighted[0]
    fresh = _start(2.0, wk=False)
    fresh.step(np.array([0.0], np.float32))
    assert env._batch.states[0].tolist() == fresh._batch.states[0].tolist()  # the filter does not touch the car
    cold = _start(2.0, wk=True)
    cold._batch.wk_zi[:] = 0.0  # the filter started cold at t = 0 instead
    cold.step(np.array([0.0], np.float32))
    assert abs(a_w - cold._batch.a_weighted[0]) > 1e-3 * abs(a_w)


def test_bad_pre_roll_names_the_field():
    for value in (-1.0, float("nan"), "2"):
        with pytest.raises(ValueError, match="pre_roll"):
            merge_config(default_config("v1"), {"pre_roll": value})


@pytest.mark.parametrize(("field", "value"), [
    ("stop_stroke", 0.0), ("stop_stroke", -0.1), ("stop_stroke", float("nan")),
    ("stop_stiffness", 0.0), ("stop_stiffness", float("inf")), ("tire_lift_off", "yes"),
])
def test_bad_limits_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        ChassisLimits(**{field: value})
    with pytest.raises(ValueError, match=field):
        merge_config(default_config("v1"), {"limits": {field: value}})


@pytest.mark.parametrize("value", [-1.0, float("nan"), float("inf"), "300"])
def test_bad_tire_damping_names_the_field(value):
    from mr_suspension_env import VehicleParams

    with pytest.raises(ValueError, match="tire_damping"):
        VehicleParams(tire_damping=value)
    with pytest.raises(ValueError, match="tire_damping"):
        merge_config(default_config("v1"), {"vehicle": {"tire_damping": value}})


def test_the_stability_check_sees_tire_damping_beside_the_limits():
    # The RK4 stability check linearises the car about rest, where lift-off and the stops are idle: v1's
    # modes are v0's, and a tire damping too stiff for the substep is named instead of blowing up in the
    # pre-roll.
    from mr_suspension_env import VehicleParams

    np.testing.assert_array_equal(np.sort_complex(V1_CAR.linear_rates()), np.sort_complex(QuarterCar().linear_rates()))
    with pytest.raises(ValueError, match=r"tire_damping=20000\.0"):
        merge_config(default_config("v1"), {"vehicle": {"tire_damping": 2e4}})
    merge_config(default_config("v1"), {"vehicle": {"tire_damping": 500.0}})  # an ordinary value passes
    assert QuarterCar(vehicle=VehicleParams(tire_damping=2e4)).linear_rates().real.min() < -600
