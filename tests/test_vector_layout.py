"""The native vector envs return what Gymnasium's own SyncVectorEnv returns over the single envs, in the
SAME_STEP (the default) and NEXT_STEP autoreset modes (the layout of its info, final_obs and final_info
included), across autoresets, and leave resets to the caller in the DISABLED mode: code written for
Gymnasium's vector API, and its vector wrappers, read them the same way."""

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


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
@pytest.mark.parametrize(("env_id", "config", "n"), CASES)
def test_native_vector_env_returns_what_gymnasiums_sync_vector_env_returns(env_id, config, n, mode):
    kw = {"max_episode_steps": 4} if env_id.startswith("MRQuarterCar") else {}
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", config=config,
                          **({} if mode == AutoresetMode.SAME_STEP else {"autoreset_mode": mode}), **kw)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", config=config,
                        vector_kwargs={"autoreset_mode": mode}, **kw)
    assert native.metadata["autoreset_mode"] == mode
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


def test_disabled_autoreset_leaves_resets_to_the_caller():
    native = gym.make_vec("MRQuarterCar-v0", num_envs=2, vectorization_mode="vector_entry_point",
                          max_episode_steps=3, autoreset_mode="Disabled")
    sync = gym.make_vec("MRQuarterCar-v0", num_envs=2, vectorization_mode="sync", max_episode_steps=3,
                        vector_kwargs={"autoreset_mode": AutoresetMode.DISABLED})
    for env in (native, sync):
        env.reset(seed=5)
    actions = np.full((2, 1), 0.7, np.float32)
    for _ in range(3):
        o_n, r_n, _, tr_n, _ = native.step(actions)
        o_s, r_s, _, tr_s, _ = sync.step(actions)
        np.testing.assert_array_equal(r_n, r_s)
    assert tr_n.all() and tr_s.all()
    np.testing.assert_array_equal(o_n, o_s)
    mask = np.array([True, False])  # the caller restarts car 0 only
    (o_n, i_n), (o_s, i_s) = (env.reset(options={"reset_mask": mask}) for env in (native, sync))
    np.testing.assert_array_equal(o_n[0], o_s[0])
    assert i_n["time"][0] == i_s["time"][0] == 0.0 and i_n["time"][1] > 0.0


def test_gymnasiums_vector_wrappers_take_the_next_step_mode():
    from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics

    env = gym.make_vec("MRQuarterCar-v1", num_envs=3, vectorization_mode="vector_entry_point", max_episode_steps=4,
                       autoreset_mode=AutoresetMode.NEXT_STEP)
    env = RecordEpisodeStatistics(NormalizeObservation(env))  # NormalizeObservation refuses SAME_STEP
    env.reset(seed=0)
    total = np.zeros(3)
    for _ in range(4):
        _, reward, _, truncated, info = env.step(np.ones((3, 1), np.float32))
        total += reward
    assert truncated.all()
    np.testing.assert_allclose(info["episode"]["r"], total)


def test_a_bad_autoreset_mode_is_named():
    with pytest.raises(ValueError, match=r"autoreset_mode.*'sometimes'"):
        gym.make_vec("MRQuarterCar-v0", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode="sometimes")
    from mr_suspension_env.sb3_vec_env import SB3VecEnv
    from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

    with pytest.raises(ValueError, match="SAME_STEP"):
        SB3VecEnv(MRQuarterCarVectorEnv(2, autoreset_mode=AutoresetMode.NEXT_STEP))
