"""The physics kernel: the exact stroke map, the rates, and the one-car and block paths."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mr_suspension_env import ISO8608Road, MRDamperParams, QuarterCar, VehicleParams, kernel
from mr_suspension_env.kernel import blocks, one_car
from mr_suspension_env.params import V1_LIMITS
from mr_suspension_env.simulate import road_samples


def _z_by_ode(z0, ds, d: MRDamperParams):
    """dz/ds of eq. 24 divided by the stroke rate (n = 2), integrated tightly in s."""
    sgn = np.sign(ds)

    def f(s, z):
        return [d.A - d.beta * z[0] * z[0] - d.gamma * sgn * z[0] * abs(z[0])]

    sol = solve_ivp(f, (0, ds), [z0], method="DOP853", rtol=1e-12, atol=1e-16, first_step=abs(ds) / 1000)
    return sol.y[0, -1]


@pytest.mark.parametrize(
    "params",
    [MRDamperParams(), MRDamperParams(beta=1e5, gamma=1e5), MRDamperParams(beta=1e5, gamma=3e5)],
    ids=["beta>gamma(Table 1)", "beta=gamma", "beta<gamma"],
)
def test_exact_stroke_map_matches_ode(params):
    p = QuarterCar(mr=params).packed
    zmax = params.z_max
    for z0 in (-0.9 * zmax, -0.3 * zmax, 0.0, 0.5 * zmax, zmax, 0.99 * zmax):
        for ds in (-2e-3, -3e-4, -1e-6, 1e-6, 3e-4, 2e-3):
            assert kernel.bouc_wen_z(z0, ds, p) == pytest.approx(_z_by_ode(z0, ds, params), abs=1e-10 * zmax)


def test_stroke_map_above_bound_relaxes_back():
    # Above z_max (only reachable from a user's initial state) the coth form brings z back down.
    d = MRDamperParams()
    p = QuarterCar().packed
    z0 = 1.5 * d.z_max
    assert kernel.bouc_wen_z(z0, 1e-4, p) == pytest.approx(_z_by_ode(z0, 1e-4, d), rel=1e-10)
    assert d.z_max < kernel.bouc_wen_z(z0, 1e-4, p) < z0
    assert kernel.bouc_wen_z(0.0, 1.0, p) == pytest.approx(d.z_max, rel=1e-14)  # saturates, no overflow


@pytest.mark.parametrize("car", [QuarterCar(), QuarterCar(vehicle=VehicleParams(tire_damping=300.0),
                                                             limits=V1_LIMITS, split_reversals=True)],
                         ids=["v0", "v1-tire-damping"])
def test_kernel_rates_equal_reference_rhs(car):
    rng = np.random.default_rng(0)
    states = rng.normal(0, [0.05, 0.5, 0.02, 1.0, 0.05, 0.003, 0.0], (20, 7))
    states[:, 6] = rng.uniform(0, 2, 20)
    xr, vr, h = rng.normal(0, 0.05, 20), rng.normal(0, 0.5, 20), 0.005
    road = xr[:, None] + vr[:, None] * np.array([0.0, 0.5 * h, h])  # a straight road: its rate is vr
    out = kernel.observe(states, road, h, car.packed, np.empty((20, kernel.N_OUT)))
    for i in range(20):
        ref = car.outputs(states[i : i + 1], np.array([states[i, 6]]), xr[i : i + 1], vr[i : i + 1])
        for j, name in enumerate(kernel.OUTPUT_NAMES):
            assert out[i, j] == pytest.approx(ref[name][0], rel=1e-12, abs=1e-12), name


def _same_to_rounding(a, b, tol=1e-11):
    """Equal up to rounding: within tol of each channel's peak (the SIMD and one-car paths use
    different exp/atanh implementations, 4 ulp apart)."""
    scale = np.abs(b).reshape(-1, b.shape[-1]).max(axis=0) + 1e-300
    assert (np.abs(a - b) <= tol * scale).all(), np.max(np.abs(a - b) / scale)


def test_batch_equals_cars_one_by_one_in_serial_and_parallel_paths():
    car = QuarterCar()
    n, k, m = kernel.PARALLEL_MIN_CARS + 36, 50, 2
    rng = np.random.default_rng(1)
    roads = np.stack([road_samples(ISO8608Road("D", 25.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    volts = rng.uniform(0, 2, (n, k))
    states = np.tile(car.initial_state(0.0), (n, 1))
    out, bad = kernel.rollout(states, volts, roads, 0.005, m, car.packed)
    assert (bad == -1).all()
    for i in (0, 17, n - 1):
        s1 = car.initial_state(0.0)[None, :]
        o1, _ = kernel.rollout(s1, volts[i : i + 1], roads[i : i + 1], 0.005, m, car.packed)
        _same_to_rounding(o1[0], out[i])
        _same_to_rounding(s1, states[i : i + 1])
    few = np.tile(car.initial_state(0.0), (3, 1))  # below PARALLEL_MIN_CARS: the one-car path, bit for bit
    o3, _ = kernel.rollout(few, volts[:3], roads[:3], 0.005, m, car.packed)
    s1 = car.initial_state(0.0)[None, :]
    o1, _ = kernel.rollout(s1, volts[2:3], roads[2:3], 0.005, m, car.packed)
    np.testing.assert_array_equal(o1[0], o3[2])


def test_z_stays_within_bound_on_rough_roads():
    car = QuarterCar()
    n, k, m = 16, 300, 2
    roads = np.stack([road_samples(ISO8608Road("F", 30.0, 3.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    volts = np.random.default_rng(2).choice([0.0, 2.0], (n, k))
    out, bad = kernel.rollout(np.tile(car.initial_state(0.0), (n, 1)), volts, roads, 0.005, m, car.packed)
    assert (bad == -1).all()
    z = out[..., kernel.OUTPUT_NAMES.index("z")]
    assert np.abs(z).max() <= car.mr.z_max * (1 + 1e-12)
    assert np.abs(z).max() > 0.99 * car.mr.z_max  # the road is rough enough to saturate it


def test_rollout_rejects_misshaped_road():
    car = QuarterCar()
    with pytest.raises(ValueError, match="road must have shape"):
        kernel.rollout(np.zeros((2, 7)), np.zeros((2, 3)), np.zeros((2, 5)), 0.005, 2, car.packed)


def test_stepping_one_interval_at_a_time_with_offsets_equals_one_rollout():
    car = QuarterCar()
    n, k, m = 3, 20, 2
    roads = np.stack([road_samples(ISO8608Road("C", 20.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    volts = np.random.default_rng(4).uniform(0, 2, (n, k))
    whole = np.tile(car.initial_state(0.0), (n, 1))
    out, _ = kernel.rollout(whole, volts, roads, 0.005, m, car.packed)
    split = np.tile(car.initial_state(0.0), (n, 1))
    for j in range(k):
        o, _ = kernel.rollout(split, volts[:, j : j + 1], roads, 0.005, m, car.packed, offsets=np.full(n, 2 * m * j))
        np.testing.assert_array_equal(o[:, 0], out[:, j])
    np.testing.assert_array_equal(split, whole)


@pytest.mark.parametrize("n", [kernel.PARALLEL_MIN_CARS + 7, 2 * blocks.SOA_CARS + 3])
def test_passive_cars_in_blocks_equal_the_one_car_path_bit_for_bit_and_flag_a_bad_car(n):
    car = QuarterCar(damper="passive")  # no z map, no branch-free exp: the block path is exact
    k, m = 5, 2
    roads = np.stack([road_samples(ISO8608Road("C", 20.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    roads[2, 9:] = np.nan  # car 2 goes non-finite in its third interval
    volts = np.random.default_rng(3).uniform(0, 2, (n, k))
    states = np.tile(car.initial_state(1.0), (n, 1))
    out, bad = kernel.rollout(states, volts, roads, 0.005, m, car.packed)
    assert np.nonzero(bad >= 0)[0].tolist() == [2] and bad[2] == 2
    for i in (0, 3, n - 1):
        s1 = car.initial_state(1.0)[None, :]
        o1, _ = kernel.rollout(s1, volts[i : i + 1], roads[i : i + 1], 0.005, m, car.packed)
        np.testing.assert_array_equal(o1[0], out[i])
        np.testing.assert_array_equal(s1[0], states[i])
    s2 = car.initial_state(1.0)[None, :]  # the bad car keeps its state at the start of the failed interval
    kernel.rollout(s2, volts[2:3, :2], roads[2:3], 0.005, m, car.packed)
    np.testing.assert_array_equal(s2[0], states[2])


def test_structure_of_arrays_blocks_match_single_cars_and_flag_a_bad_car():
    car = QuarterCar()
    n, k, m = 300, 6, 2  # the parallel path: two blocks of 150 cars
    rng = np.random.default_rng(5)
    roads = np.stack([road_samples(ISO8608Road("E", 30.0, 1.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    roads[130, 9:] = np.nan  # car 130 goes non-finite in its third interval
    volts = rng.choice([0.0, 2.0], (n, k))  # bang-bang: many stroke reversals, so the rare z branch runs
    states = np.tile(car.initial_state(0.0), (n, 1))
    out, bad = kernel.rollout(states, volts, roads, 0.005, m, car.packed)
    assert np.nonzero(bad >= 0)[0].tolist() == [130] and bad[130] == 2
    for i in (0, 129, 131, 299):
        s1 = car.initial_state(0.0)[None, :]
        o1, _ = kernel.rollout(s1, volts[i : i + 1], roads[i : i + 1], 0.005, m, car.packed)
        _same_to_rounding(o1[0], out[i])
        _same_to_rounding(s1, states[i : i + 1])
    s2 = car.initial_state(0.0)[None, :]  # the bad car keeps its state at the start of the failed interval
    kernel.rollout(s2, volts[130:131, :2], roads[130:131], 0.005, m, car.packed)
    _same_to_rounding(s2, states[130:131])


def test_structure_of_arrays_chunks_a_block_longer_than_its_scratch():
    car = QuarterCar()
    n, k, m = blocks.SOA_CARS + 77, 3, 2
    roads = np.stack([road_samples(ISO8608Road("C", 20.0, 1.0, seed=i % 7), 0, 0.01, m, k) for i in range(n)])
    volts = np.random.default_rng(6).uniform(0, 2, (n, k))
    a = np.tile(car.initial_state(0.5), (n, 1))
    b = a.copy()
    out_a, out_b = np.empty((n, k, kernel.N_OUT)), np.empty((n, k, kernel.N_OUT))
    bad_a, bad_b = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    offsets = np.zeros(n, dtype=np.int64)
    blocks.rollout_soa(0, n, a, volts, roads, offsets, 0.005, m, car.packed, out_a, bad_a)  # one block, two chunks
    one_car.rollout_serial(b, volts, roads, offsets, 0.005, m, car.packed, out_b, bad_b)
    assert (bad_a == -1).all() and (bad_b == -1).all()
    _same_to_rounding(out_a, out_b)
    _same_to_rounding(a, b)


def test_simd_and_one_car_paths_agree_to_rounding_over_a_long_rough_run():
    car = QuarterCar()
    n, k, m = 100, 1000, 2
    roads = np.stack([road_samples(ISO8608Road("E", 30.0, 10.0, seed=i), 0, 0.01, m, k) for i in range(n)])
    volts = np.random.default_rng(1).choice([0.0, 2.0], (n, k))  # bang-bang: z often runs against its stroke
    out, bad = kernel.rollout(np.tile(car.initial_state(0.0), (n, 1)), volts, roads, 0.005, m, car.packed)
    assert (bad == -1).all()
    for i in range(0, n, 11):
        o1, _ = kernel.rollout(car.initial_state(0.0)[None, :], volts[i : i + 1], roads[i : i + 1], 0.005, m,
                               car.packed)
        _same_to_rounding(o1[0], out[i])


def test_copied_parameters_and_strided_commands_reuse_the_compiled_kernel():
    """numba compiles once per argument type: a writable copy of the parameters (a deep-copied env) or a
    strided command array must reach the kernel as the usual types, not cost a fresh compile."""
    import copy

    import gymnasium as gym

    car = QuarterCar()
    road = np.zeros((1, 2 * 2 * 3 + 1))
    kernel.rollout(car.initial_state(0.0)[None], np.zeros((1, 3)), road, 0.005, 2, car.packed)
    known = set(one_car.rollout_serial.signatures)
    strided = np.zeros((1, 6))[:, ::2]
    kernel.rollout(car.initial_state(0.0)[None], strided, road, 0.005, 2, car.packed.copy())
    env = gym.make("MRQuarterCar-v0")
    env.reset(seed=0)
    twin = copy.deepcopy(env)
    twin.step(twin.action_space.sample())
    assert set(one_car.rollout_serial.signatures) == known
    env.close()
    twin.close()
    p = car.packed.copy()
    assert not kernel.layout.one_signature(p, read_only=True).flags.writeable and p.flags.writeable  # a copy
    assert kernel.layout.one_signature(car.packed, read_only=True) is car.packed  # already right: as is
