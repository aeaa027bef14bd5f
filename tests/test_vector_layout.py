"""The native vector envs return what Gymnasium's own SyncVectorEnv returns in SAME_STEP mode over the
single envs (the layout of its info, final_obs and final_info included), across an autoreset: code
written for Gymnasium's vector API reads either the same way."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mr_suspension_env  # noqa: F401  (registers the tasks)

CASES = [  # env id, its config with a short episode, cars
    ("MRQuarterCar-v0", {}, 3),
    ("MRQuarterCar-v1", {}, 2),
    ("MRHalfCar-v0", {"episode_duration": 0.05}, 2),
]


def _assert_same_layout(native, sync, where=""):
    """Same keys all the way down; arrays of the same shape and kind, equal (to rounding), object arrays
    (final_obs) holding None or the same observation."""
    assert isinstance(native, dict) and isinstance(sync, dict), where
    assert sorted(native) == sorted(sync), f"{where}: {sorted(set(native) ^ set(sync))}"
    for key in sync:
        a, b = native[key], sync[key]
        if isinstance(b, dict):
            _assert_same_layout(a, b, f"{where}/{key}")
            continue
        a, b = np.asarray(a), np.asarray(b)
        assert (a.shape, a.dtype.kind) == (b.shape, b.dtype.kind), f"{where}/{key}: {a.dtype}, {b.dtype}"
        if b.dtype == object:
            for x, y in zip(a, b, strict=True):
                assert (x is None) == (y is None), f"{where}/{key}"
                if y is not None:
                    np.testing.assert_array_equal(x, y, err_msg=f"{where}/{key}")
        else:
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=f"{where}/{key}")


@pytest.mark.parametrize(("env_id", "config", "n"), CASES)
def test_native_vector_env_returns_what_gymnasiums_sync_vector_env_returns(env_id, config, n):
    kw = {"max_episode_steps": 4} if env_id.startswith("MRQuarterCar") else {}
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", config=config, **kw)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", config=config,
                        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **kw)
    o_n, i_n = native.reset(seed=3)
    o_s, i_s = sync.reset(seed=3)
    np.testing.assert_array_equal(o_n, o_s)
    _assert_same_layout(i_n, i_s, "reset")
    rng = np.random.default_rng(0)
    ended = 0
    for k in range(12):  # two autoresets at least
        actions = rng.uniform(0.0, 2.0, native.action_space.shape).astype(np.float32)
        o_n, r_n, te_n, tr_n, i_n = native.step(actions)
        o_s, r_s, te_s, tr_s, i_s = sync.step(actions)
        np.testing.assert_array_equal(o_n, o_s)
        np.testing.assert_array_equal(r_n, r_s)
        assert np.array_equal(te_n, te_s) and np.array_equal(tr_n, tr_s)
        _assert_same_layout(i_n, i_s, f"step {k}")
        ended += int((te_s | tr_s).any())
    assert ended >= 2  # the autoreset steps were compared, final_info included
    native.close()
    sync.close()
