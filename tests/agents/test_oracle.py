"""The clairvoyant optimum and the preview MPC: exact gradients, optimality, replay, cache, bad inputs."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.oracle import (
    OracleError,
    ReturnModel,
    episode_start,
    replay_returns,
    scenario_config,
    solve_scenario,
)
from mr_suspension_env import kernel
from mr_suspension_env.batch import road_from_spec
from mr_suspension_env.kernel.layout import N_PARAMS, pack_stroke_map
from mr_suspension_env.kernel.tangent import bouc_wen_z_partials, rollout_jacobians

ROOT = Path(__file__).resolve().parents[2]
ROUGH = {"type": "iso8608", "road_class": "E", "speed": 30.0, "seed": 3}


def _problem(model, env_config=None, steps=150, spec=ROUGH):
    cfg = scenario_config(env_config, model, steps / 100.0)
    rm = ReturnModel(cfg)
    road = road_from_spec(spec, cfg["episode_duration"])
    state, zi = episode_start(cfg, road)
    return cfg, rm, road, state, zi, rm.road_samples(road, steps)


@pytest.mark.parametrize("kind", ["beta>gamma", "beta<gamma", "beta=gamma"])
def test_z_map_partials_match_finite_differences(kind):
    p = np.zeros(N_PARAMS)
    beta, gamma = {"beta>gamma": (2.0e6, 1.4e5), "beta<gamma": (1.4e5, 2.0e6), "beta=gamma": (1.0e6, 1.0e6)}[kind]
    pack_stroke_map(p, 58.0, beta, gamma)
    zmax = math.sqrt(58.0 / (beta + gamma))
    for z0 in (-0.9 * zmax, -0.3 * zmax, 0.0, 0.4 * zmax, 0.95 * zmax):
        for ds in (-2e-4, -1e-5, 3e-6, 5e-5, 4e-4):
            z, pz, ps = bouc_wen_z_partials(z0, ds, p)
            assert z == kernel.bouc_wen_z(z0, ds, p)
            ez, es = 1e-4 * zmax, 1e-4 * abs(ds)
            fz = (kernel.bouc_wen_z(z0 + ez, ds, p) - kernel.bouc_wen_z(z0 - ez, ds, p)) / (2 * ez)
            fs = (kernel.bouc_wen_z(z0, ds + es, p) - kernel.bouc_wen_z(z0, ds - es, p)) / (2 * es)
            assert pz == pytest.approx(fz, rel=1e-6, abs=1e-9), (z0, ds)
            assert ps == pytest.approx(fs, rel=1e-6, abs=1e-9 * 58.0), (z0, ds)


@pytest.mark.parametrize("model", ["v0", "v1"])
def test_jacobian_rollout_is_the_kernel_bit_for_bit(model):
    _, rm, _, state, _, road = _problem(model)
    v = np.random.default_rng(0).choice([0.0, 2.0], 150)
    k = v.size
    states, ch = np.empty((k + 1, 7)), np.empty((k, 3))
    assert rollout_jacobians(state, v, road, rm.h, rm.m, rm.params, states, ch, np.empty((k, 7, 8)),
                             np.empty((k, 3, 8))) == -1
    s = state[None].copy()
    out, _ = kernel.rollout(s, v[None], road[None], rm.h, rm.m, rm.params)
    cols = [kernel.OUTPUT_INDEX[c] for c in ("a_body", "sws", "dtl")]
    np.testing.assert_array_equal(ch, out[0][:, cols])
    np.testing.assert_array_equal(states[-1], s[0])


@pytest.mark.parametrize(("model", "env_config"), [
    ("v0", None),
    ("v0", {"reward": {"acc_weighting": "wk"}}),  # the Wk filter's adjoint
    ("v1", None),  # lift-off, stops and split substeps (the split's place moves with the state)
    ("v1", {"reward": {"acc_weighting": "wk"}, "mr_damper": "measured"}),
])
def test_gradient_matches_finite_differences(model, env_config):
    cfg, rm, _, state, zi, road = _problem(model, env_config)
    rng = np.random.default_rng(1)
    v = rm.v_max * rng.uniform(0.05, 0.95, 150)  # inside the damper's range: no clipping within ±e
    r, g = rm.value_and_gradient(state, road, v, zi)
    for _ in range(3):
        d = rng.normal(size=v.size)
        e = 1e-6
        fd = (rm.value_and_gradient(state, road, v + e * d, zi)[0]
              - rm.value_and_gradient(state, road, v - e * d, zi)[0]) / (2 * e)
        assert g @ d == pytest.approx(fd, rel=1e-6), (g @ d, fd)
    # the return is the env's
    assert replay_returns(cfg, [road_from_spec(ROUGH, cfg["episode_duration"])], v[None])[0] == pytest.approx(
        r, rel=1e-12)


@pytest.mark.parametrize("model", ["v0", "v1"])
def test_oracle_beats_every_baseline_and_replays(model, tmp_path):
    from agents.baselines import baseline_names, env_config_for, make_controller
    from agents.rollout import run_episodes
    from mr_suspension_env.config import merge_config

    for spec in ({"type": "bump", "height": 0.05, "length": 2.0, "speed": 10.0, "start": 0.2},
                 {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 9001},
                 {"type": "iso8608", "road_class": "D", "speed": 10.0, "seed": 9002}):
        res, hit = solve_scenario(spec, None, model, 1.5, starts=("zero",), cache_dir=tmp_path)
        assert not hit and res.replayed == pytest.approx(res.ret, rel=1e-9)
        cfg = scenario_config(None, model, 1.5)
        road = road_from_spec(spec, 1.5)
        for name in baseline_names():
            c = make_controller(name, model=model)
            ret = run_episodes(c, merge_config(cfg, env_config_for(c, {})), 1, 0, roads=[road])[0][0]
            assert res.ret >= ret, (spec, name, res.ret, ret)


def test_cache_hits_misses_and_survives_a_corrupt_entry(tmp_path):
    spec = {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 9001}
    first, hit = solve_scenario(spec, None, "v0", 0.5, starts=("zero",), cache_dir=tmp_path)
    assert not hit
    again, hit = solve_scenario(spec, None, "v0", 0.5, starts=("zero",), cache_dir=tmp_path)
    assert hit and again.ret == first.ret
    np.testing.assert_array_equal(again.volts, first.volts)
    # another config, another seed, another model: each its own entry
    assert not solve_scenario(spec, {"reward": {"a_ref": 2.0}}, "v0", 0.5, starts=("zero",), cache_dir=tmp_path)[1]
    assert not solve_scenario({**spec, "seed": 9002}, None, "v0", 0.5, starts=("zero",), cache_dir=tmp_path)[1]
    assert not solve_scenario(spec, None, "v1", 0.5, starts=("zero",), cache_dir=tmp_path)[1]
    entries = sorted(tmp_path.glob("*.json"))
    assert len(entries) == 4
    stored = json.loads(entries[0].read_text())
    assert {"env_id", "road", "return", "volts"} <= set(stored)
    for path in entries:
        path.write_text("{ not json")
    with pytest.warns(UserWarning, match="unreadable"):
        redo, hit = solve_scenario(spec, None, "v0", 0.5, starts=("zero",), cache_dir=tmp_path)
    assert not hit and redo.ret == pytest.approx(first.ret, rel=1e-12)


def test_mpc_beats_the_best_law_and_stays_below_the_oracle():
    from agents.baselines import make_controller
    from agents.mpc import PreviewMPC
    from agents.rollout import run_episodes

    spec = {"type": "iso8608", "road_class": "C", "speed": 20.0, "seed": 9001}
    cfg = scenario_config(None, "v0", 2.0)
    road = road_from_spec(spec, 2.0)
    mpc = PreviewMPC(horizon=20, replan=2)
    ret_mpc = run_episodes(mpc, cfg, 1, 0, roads=[road])[0][0]
    ret_law = run_episodes(make_controller("hybrid"), cfg, 1, 0, roads=[road])[0][0]
    oracle, _ = solve_scenario(spec, None, "v0", 2.0, starts=("zero", "mpc"))
    assert ret_law < ret_mpc <= oracle.ret + 1e-9 * abs(oracle.ret)
    assert mpc.ms_per_step > 0 and mpc.name == "mpc-H20-every2"


def test_bad_oracle_and_mpc_settings_are_named():
    from agents.mpc import PreviewMPC

    spec = {"type": "bump", "height": 0.05, "length": 2.0, "speed": 10.0, "start": 0.2}
    with pytest.raises(OracleError, match="unknown oracle start"):
        solve_scenario(spec, starts=("zero", "lucky"))
    with pytest.raises(OracleError, match="maxiter"):
        solve_scenario(spec, maxiter=0)
    with pytest.raises(OracleError, match="model"):
        solve_scenario(spec, model="v9")
    with pytest.raises(OracleError, match="road"):
        solve_scenario({"type": "iso8608", "road_class": "Q", "speed": 20.0, "seed": 1})
    with pytest.raises(OracleError, match="terminate_on_bump_stop"):
        solve_scenario(spec, {"terminate_on_bump_stop": True})
    with pytest.raises(OracleError, match="refine_transits"):  # the tangent does not follow it
        solve_scenario(spec, {"refine_transits": True}, model="v1")
    with pytest.raises(OracleError, match="passive car ignores"):
        ReturnModel({**scenario_config(None, "v0", 1.0), "damper": "passive"})
    cfg = scenario_config(None, "v0", 0.1)
    rm = ReturnModel(cfg)
    road = rm.road_samples(road_from_spec(spec, 0.1), 10)
    with pytest.raises(OracleError, match="command 3 is nan"):
        rm.value_and_gradient(episode_start(cfg, road_from_spec(spec, 0.1))[0], road,
                              np.array([0.0, 1.0, 2.0, np.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(OracleError, match="horizon"):
        PreviewMPC(horizon=0)
    with pytest.raises(OracleError, match="replan"):
        PreviewMPC(horizon=5, replan=6)
    with pytest.raises(OracleError, match="mpc road must be one of preview, hold, scenarios, got 'ahead'"):
        PreviewMPC(horizon=5, road="ahead")
    with pytest.raises(OracleError, match="scenarios must be a positive integer, got 0"):
        PreviewMPC(horizon=5, road="scenarios", scenarios=0)
    with pytest.raises(OracleError, match=r"re-plans every step .*got replan 2"):
        PreviewMPC(horizon=5, road="scenarios", replan=2)
    with pytest.raises(OracleError, match=r"recourse .* needs road 'scenarios', got road 'hold'"):
        PreviewMPC(horizon=5, road="hold", recourse=True)


@pytest.mark.parametrize("road_model", ["preview", "hold"])
def test_mpc_plans_over_the_road_ahead_or_the_present_height_held(road_model):
    from agents.mpc import PreviewMPC
    from agents.rollout import run_episodes

    spec = {"type": "iso8608", "road_class": "D", "speed": 20.0, "seed": 5}
    cfg = scenario_config(None, "v0", 0.3)
    seen = []  # (the road a plan was made over, the env's road buffer over the same samples)

    class Spied(PreviewMPC):
        def begin_episodes(self, venv):
            super().begin_episodes(venv)
            ascend = self.model.ascend

            def spy(state, road, x0, zi, options):
                off = int(venv.batch.offsets[0])
                seen.append((road.copy(), venv.batch.road_buf[0, off: off + road.size].copy()))
                return ascend(state, road, x0, zi, options)

            self.model.ascend = spy

    mpc = Spied(horizon=8, maxiter=2, road=road_model)
    run_episodes(mpc, cfg, 1, 0, roads=[road_from_spec(spec, 0.3)])
    assert len(seen) == 30 and mpc.name == ("mpc-H8" if road_model == "preview" else "mpc-H8-hold")
    for planned, ahead in seen:
        assert np.ptp(ahead) > 0  # the road ahead does change over the horizon
        np.testing.assert_array_equal(planned, ahead if road_model == "preview" else np.full_like(ahead, ahead[0]))


@pytest.mark.parametrize("kind", ["iso8608", "training mix, with a bump"])
def test_road_futures_start_at_the_present_height_with_the_roads_increment_statistics(kind):
    from scipy.integrate import trapezoid

    from agents.road_futures import RoadFutures
    from mr_suspension_env.roads import ISO8608_BAND, ISO8608Road, RoadSampler

    road = ISO8608Road(road_class="C", speed=20.0, duration=10.0, seed=3)
    if kind == "iso8608":
        futures = RoadFutures(road, 800, np.random.default_rng(0))
        assert road.seed not in [r.seed for r in futures.roads] and len({r.seed for r in futures.roads}) == 400
    else:  # a bank stretch with a bump on it: the futures are the bank's other stretches, bumps unforeseen
        sampled = RoadSampler(classes=("C",), speed_range=(20.0, 20.0), bump_probability=1.0).sample(
            np.random.default_rng(1))
        futures = RoadFutures(sampled, 800, np.random.default_rng(0))
        assert futures.bank is sampled.parts[0]
    dt, n = 0.0025, 101  # 0.25 s ahead: 5 m of road at 20 m/s
    x = futures.sample(0.01, n, dt)
    assert x.shape == (800, n) and np.all(x[:, 0] == 0.01)
    np.testing.assert_allclose(x[0::2] + x[1::2], 0.02, atol=1e-15)  # mirrored pairs about the present height
    assert RoadFutures(road, 3, np.random.default_rng(0)).sample(0.0, n, dt).shape == (3, n)
    # the variance of a height increment over distance d: ∫ G_d(n)·2(1 − cos 2πnd) dn over the band
    d = road.speed * dt * (n - 1)
    freq = np.linspace(*ISO8608_BAND, 400_001)
    expected = trapezoid(road.psd(freq) * 2 * (1 - np.cos(2 * np.pi * freq * d)), freq)
    assert np.var(x[:, -1]) == pytest.approx(expected, rel=0.25)  # 400 independent draws: ~7 % spread
    with pytest.raises(OracleError, match="ISO 8608 road's statistics, not from BumpRoad"):
        RoadFutures(road_from_spec({"type": "bump", "height": 0.05, "length": 2.0, "speed": 10.0}, 1.0), 4,
                    np.random.default_rng(0))


def test_principal_road_futures_are_the_increments_leading_shapes_in_mirrored_pairs():
    """futures="principal": ±√(K·λ_k)·φ_k about the present height for the K leading eigenpairs of the
    increments' second moment, the same shapes at every step; their second moment is the covariance's
    restriction to those K directions, and on an ISO 8608 road 4 of them hold nearly all its variance."""
    from agents.mpc import PreviewMPC
    from agents.road_futures import COVARIANCE_WINDOWS, RoadFutures
    from mr_suspension_env.roads import ISO8608Road

    road = ISO8608Road(road_class="C", speed=20.0, duration=10.0, seed=3)
    dt, n = 0.0025, 101
    futures = RoadFutures(road, 8, np.random.default_rng(0), "principal")
    x = futures.sample(0.01, n, dt)
    assert x.shape == (8, n) and np.all(x[:, 0] == 0.01)
    np.testing.assert_allclose(x[0::2] + x[1::2], 0.02, atol=1e-15)
    np.testing.assert_array_equal(futures.sample(0.01, n, dt), x)  # no sampling noise from one plan to the next
    np.testing.assert_allclose(futures.sample(-0.03, n, dt) + 0.03, x - 0.01, atol=1e-15)
    # the covariance the shapes come from, estimated from the same windows of the other roads
    again = RoadFutures(road, 8, np.random.default_rng(0))
    w = np.stack([again._window(j % again.pairs, n, dt) for j in range(COVARIANCE_WINDOWS)])
    w -= w[:, :1]
    moment = w.T @ w / COVARIANCE_WINDOWS
    lam, phi = np.linalg.eigh(moment)
    lead = phi[:, -4:] * lam[-4:] @ phi[:, -4:].T
    inc = x - 0.01
    np.testing.assert_allclose(inc.T @ inc / 8, lead, atol=1e-12 * lam[-1])
    assert lam[-4:].sum() / lam.sum() > 0.9
    assert RoadFutures(road, 3, np.random.default_rng(0), "principal").sample(0.0, n, dt).shape == (3, n)
    # a window shorter than the pairs (the horizon's last steps: 5 samples, 4 directions, 8 pairs): the pairs
    # cycle over the directions and the second moment stays the covariance's
    short = RoadFutures(road, 16, np.random.default_rng(0), "principal")
    y = short.sample(0.0, 5, dt)
    assert y.shape == (16, 5) and np.all(y[:, 0] == 0.0)
    again = RoadFutures(road, 16, np.random.default_rng(0))  # the same windows, drawn afresh
    w = np.stack([again._window(j % again.pairs, 5, dt) for j in range(COVARIANCE_WINDOWS)])
    w -= w[:, :1]
    np.testing.assert_allclose(y.T @ y / 16, w.T @ w / COVARIANCE_WINDOWS, atol=1e-12 * np.abs(w).max() ** 2)
    # the horizon's last steps: a shorter window's shapes come from the leading block of the longer
    # window's moment (the same windows cut short), with no new windows drawn
    state = futures.rng.bit_generator.state
    z = futures.sample(0.0, 6, dt)
    assert futures.rng.bit_generator.state == state
    lam6, phi6 = np.linalg.eigh(moment[:6, :6])
    np.testing.assert_allclose(z.T @ z / 8, phi6[:, -4:] * lam6[-4:] @ phi6[:, -4:].T, atol=1e-12 * lam[-1])
    with pytest.raises(OracleError, match="futures must be one of sampled, principal, conditioned, got 'sobol'"):
        RoadFutures(road, 8, np.random.default_rng(0), "sobol")
    with pytest.raises(OracleError, match="futures must be one of sampled, principal, conditioned, got 'sobol'"):
        PreviewMPC(horizon=5, road="scenarios", futures="sobol")
    with pytest.raises(OracleError, match="futures 'principal' shape the road futures of road 'scenarios', got"):
        PreviewMPC(horizon=5, road="hold", futures="principal")
    assert PreviewMPC(horizon=5, road="scenarios", futures="principal").name == "mpc-H5-scenarios8-principal"


def test_conditioned_road_futures_centre_on_the_forecast_from_the_road_just_driven():
    """futures="conditioned": the principal sigma-point set of the increments given the road's last
    PAST_SAMPLES heights, about their conditional mean; on the road itself (not the windows it was
    estimated from) that centre forecasts the next 10 ms far better than the present height held, and the
    MPC hands it the road its car has just driven."""
    from agents.mpc import PreviewMPC
    from agents.road_futures import CONDITIONED_WINDOWS, PAST_SAMPLES, RoadFutures
    from agents.rollout import run_episodes
    from mr_suspension_env.roads import ISO8608Road

    road = ISO8608Road(road_class="C", speed=20.0, duration=10.0, seed=3)
    dt, n, P = 0.0025, 101, PAST_SAMPLES
    futures = RoadFutures(road, 8, np.random.default_rng(0), "conditioned")
    past, present = road.samples(5.0 - P * dt, dt, P), float(road.samples(5.0, dt, 1)[0])
    x = futures.sample(present, n, dt, past)
    assert x.shape == (8, n) and np.all(x[:, 0] == present)
    centre = 0.5 * (x[0::2] + x[1::2])
    np.testing.assert_allclose(centre, np.tile(centre[0], (4, 1)), atol=1e-15)
    # the conditional mean and moment from the joint moment of the same windows, estimated afresh
    again = RoadFutures(road, 8, np.random.default_rng(0))
    w = np.stack([again._window(j % again.pairs, P + n, dt) for j in range(CONDITIONED_WINDOWS)])
    w -= w[:, P:P + 1]
    m = w.T @ w / CONDITIONED_WINDOWS
    # the least-squares gain with the module's ridge (1e-10 of the past's mean variance: close samples of a
    # smooth road are nearly collinear, and the gain's small directions are not determined without it)
    gain = np.linalg.solve(m[:P, :P] + 1e-10 * np.trace(m[:P, :P]) / P * np.eye(P), m[P:, :P].T).T
    np.testing.assert_allclose(centre[0], present + gain @ (past - present), atol=1e-9 * np.abs(past - present).max())
    cond = m[P:, P:] - gain @ m[P:, :P].T
    lam, phi = np.linalg.eigh(cond)
    inc = x[0::2] - centre[0]
    np.testing.assert_allclose(inc.T @ inc / 4, phi[:, -4:] * lam[-4:] @ phi[:, -4:].T, atol=1e-6 * lam[-1])
    assert np.trace(cond) < 0.95 * np.trace(m[P:, P:])  # the past tells the plan something over the horizon
    # on the road's own realisation, at 200 times: the centre's error over the next 10 ms against the held height's
    err_c, err_h = [], []
    for t in np.linspace(1.0, 9.0, 200):
        now, before = road.samples(t, dt, 5), road.samples(t - P * dt, dt, P)
        ahead = futures.sample(float(now[0]), n, dt, before)
        err_c.append(np.mean((0.5 * (ahead[0] + ahead[1]))[1:5] - now[1:]) ** 2)
        err_h.append(np.mean(now[1:] - now[0]) ** 2)
    assert np.mean(err_c) < 0.1 * np.mean(err_h)
    # past_stride 4: conditioned on every fourth height back from the present only (the control steps')
    thin = RoadFutures(road, 8, np.random.default_rng(0), "conditioned", past_stride=4)
    rows = np.arange(P - 4, -1, -4)[::-1]
    own = m[np.ix_(rows, rows)]
    gain4 = np.linalg.solve(own + 1e-10 * np.trace(own) / rows.size * np.eye(rows.size), m[P:, rows].T).T
    x4 = thin.sample(present, n, dt, past)
    np.testing.assert_allclose(0.5 * (x4[0] + x4[1]), present + gain4 @ (past[rows] - present),
                               atol=1e-9 * np.abs(past - present).max())
    np.testing.assert_array_equal(thin.sample(present, n, dt, np.where(np.isin(np.arange(P), rows), past, 9.0)), x4)
    for bad in (0, P + 1, 2.0, True):
        with pytest.raises(OracleError, match=f"past_stride must be an integer from 1 to {P}, got {bad!r}"):
            PreviewMPC(horizon=5, road="scenarios", futures="conditioned", past_stride=bad)
    with pytest.raises(OracleError, match="past_stride thins the past of futures 'conditioned', got futures 'princ"):
        PreviewMPC(horizon=5, road="scenarios", futures="principal", past_stride=4)
    assert PreviewMPC(horizon=5, road="scenarios", futures="conditioned", past_stride=4).name == (
        "mpc-H5-scenarios8-conditioned4")
    with pytest.raises(OracleError, match=f"futures 'conditioned' need the road's last {P} heights, got None"):
        futures.sample(present, n, dt)
    with pytest.raises(OracleError, match=rf"need the road's last {P} heights, got \(3,\)"):
        futures.sample(present, n, dt, past[:3])
    # the MPC conditions each plan on its car's road up to the present sample
    calls = []

    class Seen(RoadFutures):
        def sample(self, present, n, dt, past=None):
            calls.append((present, past))
            return super().sample(present, n, dt, past)

    mpc = PreviewMPC(horizon=5, maxiter=3, road="scenarios", futures="conditioned")
    assert mpc.name == "mpc-H5-scenarios8-conditioned"
    import agents.mpc as mpc_module
    original, mpc_module.RoadFutures = mpc_module.RoadFutures, Seen
    try:
        ret = run_episodes(mpc, scenario_config(None, "v0", 0.1), 1, 0, roads=[road])[0][0]
    finally:
        mpc_module.RoadFutures = original
    assert math.isfinite(ret) and len(calls) == 10
    for k, (now, before) in enumerate(calls):  # the kernel's road grid is dt = half the 5 ms substep
        np.testing.assert_allclose(np.append(before, now), road.samples(0.01 * k - P * dt, dt, P + 1),
                                   rtol=0, atol=1e-12 * np.abs(past).max())


def test_scenario_mpc_plans_over_sampled_futures_and_reduces_to_the_hold_mpc_on_the_held_road():
    from agents.mpc import PreviewMPC
    from agents.rollout import run_episodes

    spec = {"type": "iso8608", "road_class": "D", "speed": 20.0, "seed": 5}
    cfg = scenario_config(None, "v0", 0.3)
    road = road_from_spec(spec, 0.3)
    seen = []

    class Held(PreviewMPC):  # every future is the present height held: the hold MPC's single forecast
        def _futures(self, i, ahead):
            seen.append((super()._futures(i, ahead), ahead.copy()))
            return np.tile(np.full_like(ahead, ahead[0]), (4, 1))

    held = Held(horizon=8, maxiter=3, road="scenarios", scenarios=4)
    hold = PreviewMPC(horizon=8, maxiter=3, road="hold")
    assert held.name == "mpc-H8-scenarios4"
    # four equal futures average to the one (exactly: 4 is a power of two), so the plans are the same bits
    np.testing.assert_array_equal(run_episodes(held, cfg, 1, 0, roads=[road])[0],
                                  run_episodes(hold, cfg, 1, 0, roads=[road])[0])
    assert len(seen) == 30
    for futures, ahead in seen:  # four futures from the present height, none of them the road ahead
        assert futures.shape == (4, ahead.size) and np.all(futures[:, 0] == ahead[0])
        assert np.ptp(futures[:, -1]) > 0 and not np.any(np.all(futures == ahead, axis=1))
    tree = PreviewMPC(horizon=8, maxiter=3, road="scenarios", scenarios=2, recourse=True)
    ret_tree = run_episodes(tree, cfg, 1, 0, roads=[road])[0][0]
    assert math.isfinite(ret_tree) and tree.name == "mpc-H8-scenarios2-tree"
    with pytest.raises(OracleError, match="ISO 8608 road's statistics, not from BumpRoad"):
        run_episodes(tree, cfg, 1, 0, roads=[road_from_spec({"type": "bump", "height": 0.05, "length": 2.0,
                                                              "speed": 10.0}, 0.3)])


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mr_suspension_env.cli", "oracle", *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


def test_oracle_cli_names_bad_scenarios_and_writes_its_result(tmp_path):
    res = _cli("--scenario", "iso-X-20")
    assert res.returncode == 2 and "unknown scenario 'iso-X-20'" in res.stderr and "iso-C-20" in res.stderr
    res = _cli("--scenario", "bump", "--seed", "-1")
    assert res.returncode == 2 and "--seed" in res.stderr
    suite = tmp_path / "suite.yml"
    suite.write_text("seeds: [9001]\nduration: 0.5\nscenarios:\n"
                     "  iso-C-20: {type: iso8608, road_class: C, speed: 20}\n")
    out = tmp_path / "o.json"
    res = _cli("--scenario", "iso-C-20", "--suite", str(suite), "--starts", "zero", "--cache", "none",
               "--out", str(out))
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text())
    assert len(data["volts"]) == 50 and data["return"] == data["reached"]["zero"] and "oracle return" in res.stdout
    res = _cli("--scenario", "iso-C-20", "--suite", str(suite), "--starts", "zero", "--out", str(out))
    assert res.returncode == 2 and "exists" in res.stderr and json.loads(out.read_text()) == data  # kept


def test_evaluate_with_oracle_and_mpc_reports_the_gap_closed(tmp_path):
    suite = tmp_path / "suite.yml"
    suite.write_text("seeds: [9001, 9002]\nduration: 0.6\nscenarios:\n"
                     "  iso-C-20: {type: iso8608, road_class: C, speed: 20}\n  bump: {type: bump, height: 0.05, "
                     "length: 2.0, speed: 10.0, start: 0.1}\n")
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--no-progress", "--policies", "hybrid", "mpc",
                          "oracle", "--suite", str(suite), "--out", str(out), "--mpc-horizon", "10",
                          "--oracle-cache", str(tmp_path / "cache")], capture_output=True, text=True, timeout=600,
                         cwd=ROOT)
    assert res.returncode == 0, res.stderr
    rows = json.loads((out / "metrics.json").read_text())["rows"]
    assert {r["policy"] for r in rows} == {"passive", "hybrid", "mpc-H10", "oracle"}  # passive added
    for r in rows:
        if r["policy"] == "passive":
            assert r["gap_closed"] == 0.0
        elif r["policy"] == "oracle":
            assert r["gap_closed"] == 1.0
        else:
            assert r["gap_closed"] <= 1.0 + 1e-9
    report = (out / "report.md").read_text()
    assert "| mean gap closed |" in report and "| oracle | 1.00 |" in report and "## Planning cost" in report
    # one per distinct episode: the ISO road per seed, the bump (no seed) once
    assert len(list((tmp_path / "cache").glob("*.json"))) == 3
    bad = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--no-progress", "--policies", "mpc",
                          "--suite", str(suite), "--out", str(tmp_path / "o2"), "--mpc-horizon", "0"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert bad.returncode == 2 and "mpc horizon must be a positive integer, got 0" in bad.stderr
    bad = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--no-progress", "--policies", "mpc",
                          "--suite", str(suite), "--out", str(tmp_path / "o2"), "--mpc-road", "scenarios",
                          "--mpc-scenarios", "0"], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert bad.returncode == 2 and "mpc scenarios must be a positive integer, got 0" in bad.stderr
    bad = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--no-progress", "--policies", "mpc",
                          "--suite", str(suite), "--out", str(tmp_path / "o2"), "--mpc-futures", "principal"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert bad.returncode == 2 and "mpc futures 'principal' shape the road futures of road 'scenarios'" in bad.stderr


def test_the_cache_hashes_the_physics_and_the_planner_it_starts_from_not_the_road_futures():
    from agents.oracle import hashed_files

    names = {(f.parent.name, f.name) for f in hashed_files()}
    need = {("kernel", "one_car.py"), ("agents", "mpc.py"), ("agents", "oracle.py"), ("configs", "baselines.yml")}
    assert need <= names
    assert ("agents", "road_futures.py") not in names and ("agents", "evaluate_cli.py") not in names
