"""The block path of the multi-corner kernel (many cars, SIMD) against its one-car path."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mr_suspension_env  # noqa: F401  (registers the tasks)
from mr_suspension_env.vehicles import blocks, kernel

N_CARS = blocks.SOA_CARS + 6  # a full block and a part of one


def _batch(env_id: str, damper: str):
    env = gym.make_vec(env_id, num_envs=N_CARS, vectorization_mode="vector_entry_point",
                       config={"damper": damper, "road": {"type": "iso8608", "road_class": "D", "speed": 25.0}})
    env.reset(seed=3)
    b = env.batch
    rng = np.random.default_rng(5)
    for _ in range(10):  # off the rest state, onto a rough road
        env.step((2.0 * rng.random((N_CARS, b.vehicle.n_corners))).astype(np.float32))
    return b, rng


@pytest.mark.parametrize("env_id", ["MRHalfCar-v0", "MRFullCar-v0"])
@pytest.mark.parametrize("damper", ["mr", "passive"])
def test_blocks_give_each_car_the_one_car_trajectory(env_id, damper):
    """From ``kernel.PARALLEL_MIN_CARS`` cars on the cars run in blocks: every record entry of every car
    over 40 intervals of random commands, kinks split (a rough road: most substeps of a four-corner car
    cross one), within 1e-11 of its channel's peak of the one-car path's (the z map's SIMD exp), the
    passive car bit for bit (no exp)."""
    b, rng = _batch(env_id, damper)
    v = b.vehicle
    k = 40
    volts = 2.0 * rng.random((N_CARS, k, v.n_corners))
    start = b.states.copy()
    runs = []
    for path in ("serial", "blocks"):
        states, out, bad = start.copy(), np.zeros((N_CARS, k, b.record.shape[2])), np.empty(N_CARS, np.int64)
        if path == "serial":
            kernel.rollout_serial(states, volts, b.road, b.offsets, b.h, b.m, v.geometry, v.inv_inertia, v.packed,
                                  out, bad)
        else:
            assert N_CARS >= kernel.PARALLEL_MIN_CARS
            kernel.rollout(states, volts, b.road, b.offsets, b.h, b.m, v.geometry, v.inv_inertia, v.packed, out, bad)
        assert (bad == -1).all()
        runs.append((states, out))
    (s_ref, o_ref), (s_blk, o_blk) = runs
    if damper == "passive":
        assert np.array_equal(o_blk, o_ref) and np.array_equal(s_blk, s_ref)
    else:
        peak = np.abs(o_ref).max(axis=(0, 1))
        assert (np.abs(o_blk - o_ref).max(axis=(0, 1)) <= 1e-11 * peak + 1e-300).all()
        assert not np.array_equal(o_blk, o_ref)  # the two paths are distinct code


def test_a_diverging_car_is_reported_by_the_block_path_and_keeps_its_last_finite_state():
    """A car whose state becomes non-finite inside a block: ``bad`` names its interval, its state stays
    at that interval's start, and the other cars of the block go on as alone."""
    b, rng = _batch("MRFullCar-v0", "mr")
    v = b.vehicle
    volts = 2.0 * rng.random((N_CARS, 3, v.n_corners))
    states = b.states.copy()
    states[7, 0] = np.inf  # car 7's heave
    good = states.copy()
    out, bad = np.zeros((N_CARS, 3, b.record.shape[2])), np.empty(N_CARS, np.int64)
    assert kernel.rollout(states, volts, b.road, b.offsets, b.h, b.m, v.geometry, v.inv_inertia, v.packed, out, bad)
    assert bad[7] == 0 and (np.delete(bad, 7) == -1).all()
    assert np.array_equal(states[7], good[7])
    alone = good[8:9].copy()
    out1, bad1 = np.zeros((1, 3, b.record.shape[2])), np.empty(1, np.int64)
    kernel.rollout_serial(alone, volts[8:9], b.road[8:9], b.offsets[8:9], b.h, b.m, v.geometry, v.inv_inertia,
                          v.packed, out1, bad1)
    assert np.allclose(states[8], alone[0], rtol=1e-12, atol=1e-15)


def test_padding_keeps_the_half_car_in_the_full_car_layout():
    g, inv_inertia = np.ones((2, 2)), np.array([1.0, 2.0])
    p = np.arange(2 * 5, dtype=float).reshape(2, 5)
    gp, ip, pp = blocks.padded(g, inv_inertia, p)
    assert gp.shape == (blocks.NC, blocks.NB) and (gp[:2, :2] == 1.0).all() and (gp[2:] == 0.0).all()
    assert (gp[:, 2] == 0.0).all() and list(ip) == [1.0, 2.0, 0.0]
    assert (pp[:2] == p).all() and (pp[2:] == p[0]).all()
    assert not (gp.flags.writeable or ip.flags.writeable or pp.flags.writeable)
