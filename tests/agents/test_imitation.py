"""DAgger (train.py --algo dagger), the preview task MRQuarterCarPreview-v0, and run folders whose best
model reproduces its recorded validation return."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
PREVIEW = "MRQuarterCarPreview-v0"
TINY = {"n_timesteps": 400, "n_envs": 4, "eval_episodes": 2, "expert": {"horizon": 5, "maxiter": 3}, "epochs": 60,
        "batch_size": 50,
        "policy_kwargs": {"net_arch": [16, 16]}, "env_config": {"episode_duration": 0.5}}


def train_cli(*args):
    return subprocess.run([sys.executable, str(ROOT / "train.py"), "--no-progress", *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


def _config(tmp_path, env_id=PREVIEW, **extra):
    path = tmp_path / "dagger.yml"
    path.write_text(yaml.safe_dump({env_id: {**TINY, **extra}}))
    return path


def _validation_return(run):
    """The run's best model loaded as evaluate.py loads it, on its validation roads."""
    from agents.policies import resolve_policies
    from agents.rollout import episode_returns
    from agents.training import VALIDATION_SEED
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    info = json.loads((run / "run_info.json").read_text())
    (_, policy, cfg), = resolve_policies([str(run)])
    cfg = merge_config(task_config("MRQuarterCar-v0"), {**info["hyperparameters"].get("env_config", {}), **cfg})
    return float(episode_returns(policy, cfg, info["validation"]["episodes"], VALIDATION_SEED).mean()), info


@pytest.fixture(scope="module")
def dagger_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dagger")
    res = train_cli("--algo", "dagger", "--env-id", PREVIEW, "--config", str(_config(tmp)), "--run-dir", str(tmp / "r"))
    assert res.returncode == 0, res.stderr
    return tmp / "r"


def test_a_dagger_run_is_a_ppo_run_folder_that_reproduces_its_validation_return(dagger_run):
    from stable_baselines3 import PPO

    for name in ("best_model.zip", "best_vecnormalize.pkl", "final_model.zip", "vecnormalize.pkl", "config.yml",
                 "dagger_dataset.npz", "evaluations/evaluations.npz"):
        assert (dagger_run / name).exists(), name
    value, info = _validation_return(dagger_run)
    assert info["algo"] == "dagger" and info["env_id"] == PREVIEW and info["hyperparameters"]["normalize"] is True
    assert [r["round"] for r in info["rounds"]] == [0, 1]  # 400 steps = 2 rounds of 4 episodes of 50 steps
    assert info["best_validation_return"] == max(r["validation_return"] for r in info["rounds"])
    assert value == pytest.approx(info["best_validation_return"], rel=1e-9)
    model = PPO.load(dagger_run / "best_model.zip", device="cpu")
    assert model.observation_space.shape == (6 + 25,)  # the sensors and 25 road heights ahead
    curve = np.load(dagger_run / "evaluations" / "evaluations.npz")
    assert curve["timesteps"].tolist() == [200, 400] and curve["results"].shape == (2, 2)


def test_the_network_is_fitted_to_the_expert_labels(dagger_run):
    """The last round's policy is fitted to every label (its error on them well below the best constant
    command's), and the round-0 labels are the expert's commands along its own episodes."""
    from agents.mpc import PreviewMPC
    from agents.policies import TrainedPolicy
    from agents.rollout import run_episodes
    from mr_suspension_env.config import merge_config
    from mr_suspension_env.tasks import task_config

    data = np.load(dagger_run / "dagger_dataset.npz")
    x, y = data["observations"], data["commands"]
    (dagger_run / "best_model.zip").rename(dagger_run / "kept.zip")  # TrainedPolicy then loads the final round's
    try:
        policy = TrainedPolicy(dagger_run, x.shape[1])
    finally:
        (dagger_run / "kept.zip").rename(dagger_run / "best_model.zip")
    fitted = np.mean((policy.predict(x)[0][:, 0] - y) ** 2)
    assert fitted < 0.5 * np.var(y)
    # round 0: the expert drove episode i of round_seed(0, 0) + i
    from agents.imitation import round_seed

    cfg = merge_config(task_config(PREVIEW), {"episode_duration": 0.5})
    recorded = []

    class Recorder(PreviewMPC):
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            out = super().predict(observation)
            recorded.append(out[0].copy())
            return out

    run_episodes(Recorder(horizon=5, maxiter=3), cfg, 4, round_seed(0, 0))
    np.testing.assert_allclose(np.concatenate(recorded), y[:200], atol=1e-6)


def test_dagger_seed_sets_on_the_preview_task_are_evaluated_with_its_observation(tmp_path):
    from agents.policies import SeedSet, resolve_policies

    res = train_cli("--algo", "dagger", "--env-id", PREVIEW, "--config", str(_config(tmp_path, n_timesteps=200)),
                    "--seeds", "1", "2", "--run-dir", str(tmp_path / "set"))
    assert res.returncode == 0, res.stderr
    manifest = json.loads((tmp_path / "set" / "seeds.json").read_text())
    assert manifest["env_id"] == PREVIEW and manifest["seeds"] == [1, 2]
    (_, policy, cfg), = resolve_policies([str(tmp_path / "set")])
    assert isinstance(policy, SeedSet) and cfg["observation"]["preview_steps"] == 25


@pytest.mark.parametrize(("extra", "message"), [
    ({"gamma": 0.9}, "unknown key 'gamma' for dagger"),
    ({"expert": {"horizon": 0}}, "expert: mpc horizon must be a positive integer, got 0"),
    ({"expert": {"depth": 3}}, "expert:"),
    ({"learning_rate": "lin_1e-3"}, "learning_rate must be a positive number for dagger"),
    ({"epochs": 0}, "epochs must be a positive integer"),
    ({"normalize": False}, "normalize must be true for dagger"),
    ({"loss": "huber"}, "loss must be one of mse, cost for dagger, got 'huber'"),
    ({"frame_stack": 0}, "frame_stack must be a positive integer, got 0"),
    ({"env_config": {"observation": {"preview_steps": -1}}},
     "env_config: config 'observation.preview_steps' must be a non-negative integer"),
])
def test_bad_dagger_configs_are_refused_naming_the_key(tmp_path, extra, message):
    res = train_cli("--algo", "dagger", "--env-id", PREVIEW, "--config", str(_config(tmp_path, **extra)),
                    "--run-dir", str(tmp_path / "r"))
    assert res.returncode == 2 and message in res.stderr, res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "r").exists()


def test_a_dagger_run_is_not_resumed_and_not_swept(tmp_path, dagger_run):
    res = train_cli("--algo", "dagger", "--sweep", "--run-dir", str(tmp_path / "s"))
    assert res.returncode == 2 and "dagger has no search space" in res.stderr
    res = train_cli("--algo", "dagger", "--resume", str(dagger_run))
    assert res.returncode == 2 and "--resume" in res.stderr and "Traceback" not in res.stderr
    assert (dagger_run / "best_model.zip").exists()


@pytest.mark.parametrize(("task", "base"), [(PREVIEW, "MRQuarterCar-v0"),
                                            ("MRQuarterCarPreview-v1", "MRQuarterCar-v1")])
def test_the_preview_task_is_its_car_with_the_road_ahead_observed(task, base):
    """Same dynamics, rewards and info as the task without preview on the same seed and commands; the
    observation adds 25 road heights, the first of which is the road the wheel meets at the next step."""
    from gymnasium.utils.env_checker import check_env

    import mr_suspension_env  # noqa: F401  (registers the tasks)

    preview, plain = gym.make(task).unwrapped, gym.make(base).unwrapped
    check_env(preview, skip_render_check=True)
    assert preview.observation_space.shape == (31,) and plain.observation_space.shape == (6,)
    assert preview.observation_names[6:] == tuple(f"road_preview_{k}" for k in range(1, 26))
    o1, _ = preview.reset(seed=5)
    o2, _ = plain.reset(seed=5)
    np.testing.assert_array_equal(o1[:6], o2)
    # the road under the wheel (the full state's x_road) one step later is what the preview showed first
    seeing = gym.make(task, config={"observation": {"full_state": True}}).unwrapped
    road = seeing.observation_names.index("x_road")
    o3, _ = seeing.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.uniform(0, 2, 1).astype(np.float32)
        ahead = o3[-25]
        o1, r1, *_ , i1 = preview.step(a)
        o2, r2, *_ , i2 = plain.step(a)
        o3, *_ = seeing.step(a)
        np.testing.assert_array_equal(o1[:6], o2)
        assert r1 == r2 and i1["dtl"] == i2["dtl"]
        assert o3[road] == pytest.approx(ahead, abs=1e-7)
    v = gym.make_vec(task, num_envs=3, vectorization_mode="vector_entry_point")
    assert v.observation_space.shape == (3, 31)
    v.close()


def test_a_ppo_best_model_reproduces_its_recorded_validation_return(tmp_path):
    """best_model.zip is loaded with the VecNormalize statistics it was validated with
    (best_vecnormalize.pkl), not the final ones, which move on after the best validation."""
    from agents.training import load_hyperparameters

    hp = {**load_hyperparameters("ppo"), "n_timesteps": 3072, "n_envs": 4, "n_steps": 128, "batch_size": 256,
          "eval_freq": 1024, "eval_episodes": 3, "policy_kwargs": {"net_arch": [16, 16]},
          "env_config": {"episode_duration": 1.0}}
    path = tmp_path / "ppo.yml"
    path.write_text(yaml.safe_dump({"MRQuarterCar-v0": hp}))
    res = train_cli("--algo", "ppo", "--config", str(path), "--run-dir", str(tmp_path / "r"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "r" / "best_vecnormalize.pkl").exists()
    value, info = _validation_return(tmp_path / "r")
    assert value == pytest.approx(info["best_validation_return"], rel=1e-6)  # SB3 keeps the returns as float32


def test_ctrl_c_ends_dagger_after_the_round_under_way_and_keeps_its_best(tmp_path, ctrl_c_on_first_call, capsys):
    import agents.rollout as rollout
    from agents import train_cli as cli

    ctrl_c_on_first_call(rollout, "episode_returns")  # during round 0's validation
    run = tmp_path / "run"
    code = cli.main(["--no-progress", "--algo", "dagger", "--env-id", PREVIEW, "--config", str(_config(tmp_path)),
                     "--run-dir", str(run)])
    assert code == 130 and "cannot be resumed" in capsys.readouterr().err
    info = json.loads((run / "run_info.json").read_text())
    assert info["interrupted"] and [r["round"] for r in info["rounds"]] == [0]  # of 2
    assert _validation_return(run)[0] == pytest.approx(info["best_validation_return"], rel=1e-9)
    with np.load(run / "evaluations" / "evaluations.npz") as data:
        assert data["results"].shape == (1, 2)


def test_the_cost_loss_charges_an_error_what_the_experts_plan_says_it_costs():
    """½·e² + ½·(½·w·e² + slope out of a bound): a label at the lower bound whose plan loses return as the
    command rises is charged for rising, linearly, and below the bound (clipped away in use) only
    quadratically; inside the range only the curvature counts."""
    import torch

    from agents.imitation import cost_loss, cost_terms

    y = np.array([0.0, 1.0, 2.0])
    w, lin, side = cost_terms(y, slopes=np.array([-3.0, 0.5, 2.0]), curvatures=np.array([-2.0, -4.0, 0.5]),
                              v_min=0.0, v_max=2.0)
    np.testing.assert_allclose(w, [1.0, 2.0, 0.0])  # max(−H, 0) over its mean 2
    np.testing.assert_allclose(lin, [1.5, 0.0, 1.0])  # the slope out of the bound (none inside), over 2
    np.testing.assert_allclose(side, [1.0, 0.0, -1.0])

    def charged(j, e):
        t = [torch.tensor([[float(a[j])]]) for a in (w, lin, side)]
        return float(cost_loss(torch.tensor([[e]]), *t))

    assert charged(0, 0.0) == charged(1, 0.0) == charged(2, 0.0) == 0.0
    assert charged(0, 0.1) == pytest.approx(0.5 * 0.01 + 0.5 * (0.5 * 1.0 * 0.01 + 1.5 * 0.1))
    assert charged(0, -0.1) == pytest.approx(0.5 * 0.01 + 0.5 * 0.5 * 0.01)
    assert charged(2, -0.1) == pytest.approx(0.5 * 0.01 + 0.5 * 0.1)  # leaving the upper bound downwards
    assert charged(1, 0.1) == pytest.approx(charged(1, -0.1))


def test_label_costs_leave_the_experts_commands_alone_and_measure_its_plan():
    """PreviewMPC(label_costs=True) commands bit for bit as without; its slope is the planned return's
    secant over the first command's step (measured: within 7 % at a bound), and a plan at the lower bound
    loses return as the first command rises."""
    from agents.mpc import LABEL_COST_STEP, PreviewMPC
    from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

    runs = {}
    for costs in (False, True):
        venv = MRQuarterCarVectorEnv(2, config={"episode_duration": 0.3})
        obs, _ = venv.reset(seed=3)
        mpc = PreviewMPC(horizon=6, maxiter=4, label_costs=costs)
        mpc.begin_episodes(venv)
        commands, slopes, curvatures, checks = [], [], [], []
        for _ in range(20):
            b = venv.batch
            state, off = b.states[0].copy(), int(b.offsets[0])
            action, _ = mpc.predict(obs)
            commands.append(action.copy())
            if costs:
                slopes.append(mpc.slopes.copy())
                curvatures.append(mpc.curvatures.copy())
                h = min(mpc.horizon, (b.buf_len - 1 - off) // (2 * b.m))
                plan = mpc.plans[0, :h].copy()
                road = b.road_buf[0, off: off + 2 * b.m * h + 1]
                lo, hi = max(plan[0] - LABEL_COST_STEP, 0.0), min(plan[0] + LABEL_COST_STEP, 2.0)
                ends = [mpc.model.value_and_gradient(state, road, np.r_[a, plan[1:]])[0] for a in (lo, hi)]
                checks.append(((ends[1] - ends[0]) / (hi - lo), plan[0]))
            obs, *_ = venv.step(action.reshape(2, 1))
        runs[costs] = np.array(commands)
    np.testing.assert_array_equal(runs[False], runs[True])
    slopes, curvatures = np.array(slopes)[:, 0], np.array(curvatures)[:, 0]
    assert np.isfinite(slopes).all() and np.isfinite(curvatures).all() and np.abs(slopes).max() > 0
    for (secant, first), g, hc in zip(checks, slopes, curvatures, strict=True):
        # the mean of the end slopes against the secant: equal for a quadratic; at a bound (most labels) within
        # a tenth of the slope, inside the range both near 0 beside what the curvature charges over the step
        assert abs(secant - g) <= 0.1 * abs(g) + 0.2 * abs(hc) * LABEL_COST_STEP + 1e-4
        if first == 0.0:
            assert g <= 1e-6  # at the lower bound only because rising would cost return


def test_a_cost_weighted_dagger_run_keeps_the_experts_costs_with_its_labels(tmp_path):
    res = train_cli("--algo", "dagger", "--env-id", PREVIEW, "--config", str(_config(tmp_path, loss="cost")),
                    "--run-dir", str(tmp_path / "r"))
    assert res.returncode == 0, res.stderr
    data = np.load(tmp_path / "r" / "dagger_dataset.npz")
    assert set(data.files) == {"observations", "commands", "slopes", "curvatures"}
    assert data["slopes"].shape == data["commands"].shape == (400,) and np.isfinite(data["curvatures"]).all()
    value, info = _validation_return(tmp_path / "r")
    assert info["hyperparameters"]["loss"] == "cost"
    assert value == pytest.approx(info["best_validation_return"], rel=1e-9)


def test_stacked_episodes_are_what_the_acting_policy_stacks_step_by_step():
    """The fit's stacks (agents.imitation.stack_episodes, from the dataset's step-major rounds) are the
    ones ``push_frame`` builds while the policy acts: oldest first, zeros before an episode's first step."""
    from agents.imitation import stack_episodes
    from agents.policies import push_frame

    rng = np.random.default_rng(0)
    rounds, steps, cars, d, k = 2, 7, 3, 4, 3
    x = rng.normal(size=(rounds * steps * cars, d)).astype(np.float32)
    got = stack_episodes(x, cars, steps, k).reshape(rounds, steps, cars, k * d)
    for r in range(rounds):
        stack = None
        for t in range(steps):
            stack = push_frame(stack, x.reshape(rounds, steps, cars, d)[r, t], k)
            np.testing.assert_array_equal(got[r, t], stack)
    assert np.all(got[:, 0, :, : (k - 1) * d] == 0.0) and np.all(got[:, 1, :, :d] == 0.0)


def test_a_dagger_run_with_a_frame_stack_acts_on_the_stack_it_was_fitted_on(tmp_path):
    """frame_stack on the sensors-only task, with running_rms as well: the network reads its last three
    (normalised) observations with their features, and the run folder loaded as evaluate.py loads it
    reproduces its recorded validation return (the fit's stacks and the loader's agree)."""
    from stable_baselines3 import PPO

    cfg = _config(tmp_path, "MRQuarterCar-v0", frame_stack=3, running_rms=[0.1])
    res = train_cli("--algo", "dagger", "--env-id", "MRQuarterCar-v0", "--config", str(cfg), "--run-dir",
                    str(tmp_path / "r"))
    assert res.returncode == 0, res.stderr
    value, info = _validation_return(tmp_path / "r")
    assert info["hyperparameters"]["frame_stack"] == 3
    assert PPO.load(tmp_path / "r" / "best_model.zip", device="cpu").observation_space.shape == (3 * 12,)
    assert np.load(tmp_path / "r" / "dagger_dataset.npz")["observations"].shape == (400, 12)  # single steps kept
    assert value == pytest.approx(info["best_validation_return"], rel=1e-9)
