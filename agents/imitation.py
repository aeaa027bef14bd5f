"""DAgger: a network that imitates the preview MPC, trained as ``train.py --algo dagger``.

Dataset Aggregation (Ross, Gordon & Bagnell 2011, "A reduction of imitation learning and structured
prediction to no-regret online learning"): round 0 drives ``n_envs`` training-sampler episodes with the
expert (``mpc.PreviewMPC``, which plans over the road ``expert.horizon`` steps ahead from the car's
full state) and records (observation, expert command); every later round drives ``n_envs`` new
episodes with the network fitted so far and labels each state it visits with the expert's command
there (the β_i = 0 for i ≥ 1 variant of the paper), so the network learns to recover from its own
mistakes, not only to follow the expert's path. After each round the network is fitted afresh by mean
squared error to every label so far and validated on the validation roads of PPO/SAC runs
(``training.VALIDATION_SEED``).

The network is the mean of an SB3 PPO ``MlpPolicy`` (its action is clipped to the damper's range, as
PPO's deterministic action is), with VecNormalize observation statistics of the data, so a DAgger run
folder is a PPO run folder: ``evaluate.py``, ``make_controller`` and a later PPO fine-tune load it as
one. The expert sees the road ahead whatever the task: on ``MRQuarterCarPreview-v0`` the network
observes it too; on ``MRQuarterCar-v0`` it must act from the sensors alone.

``loss: cost`` weighs the fit by what each error costs the expert: the expert records, with every label,
its plan's slope g and curvature H in the first command (``PreviewMPC(label_costs=True)``), and the
network is fitted to ½·MSE + ½·C, where C is the plan's local cost of the error e = π − a (π the network's
command, a the label): ½·max(−H, 0)·e², plus |g| times the part of e that leaves a bound the label sits at
(the plan's return falls that way at the rate g), C divided by the mean of max(−H, 0) over the labels so
that both halves are of a size. The default ``loss: mse`` is the plain fit.

``frame_stack: k`` lets the network read its last k observations, as a PPO run's does (SB3's
``VecFrameStack`` layout over the normalised observations, zeros before an episode's first; acted on by
``policies.TrainedPolicy`` the same way): the dataset keeps each step's own observation, and the fit
stacks each episode's, normalised by the statistics of the single observations. A short history tells
the network rates its sensors do not read directly, such as the tire's deflection rate (the wheel's and
the body's accelerations give the tire force).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from mr_suspension_env.config import episode_steps, merge_config
from mr_suspension_env.tasks import PREVIEW_STEPS, task_config

from .policies import push_frame
from .sensor_history import RunningRMS, history_vec_env, run_running_rms
from .training import (
    BEST_NORMALIZE,
    VALIDATION_SEED,
    ConfigError,
    InterruptFlag,
    RunSetup,
    _atomic_save,
    vector_env_class,
    write_record,
)

# The keys of a DAgger config section (zoo style, as PPO's): the budget in env steps (n_timesteps, rounded
# up to whole rounds of n_envs episodes), the network and its fit, the expert's settings.
DAGGER_KEYS = {"n_timesteps", "policy", "n_envs", "normalize", "env_config", "eval_episodes", "policy_kwargs",
               "expert", "epochs", "batch_size", "learning_rate", "eval_freq", "checkpoint_freq", "running_rms",
               "loss", "frame_stack"}
BOUND_TOLERANCE = 1e-6  # V: a label this close to the damper's range's end sits at the bound
LOSSES = ("mse", "cost")  # the fit: mean squared error, or half of it and half the expert's cost (module doc)
DEFAULT_EXPERT = {"horizon": PREVIEW_STEPS, "replan": 1, "maxiter": 20}
DATASET = "dagger_dataset.npz"  # every (observation, expert command) of the run, float32 (loss cost: + slopes,
# curvatures)


def check_dagger(hp: Mapping[str, Any], source: str) -> None:
    """Raise :class:`ConfigError` naming ``source`` and the key for a bad DAgger section."""
    from .mpc import PreviewMPC
    from .oracle import OracleError

    for key in hp:
        if key not in DAGGER_KEYS:
            raise ConfigError(f"{source}: unknown key {key!r} for dagger; known: {', '.join(sorted(DAGGER_KEYS))}")
    if hp.get("normalize", True) is not True:
        raise ConfigError(f"{source}: normalize must be true for dagger (the network sees standardised observations)")
    expert = hp.get("expert", {})
    if not isinstance(expert, Mapping):
        raise ConfigError(f"{source}: expert must be a mapping of the preview MPC's settings (horizon, replan, "
                          f"maxiter), got {expert!r}")
    try:
        PreviewMPC(**{**DEFAULT_EXPERT, **expert})
    except (OracleError, TypeError) as exc:
        raise ConfigError(f"{source}: expert: {exc}") from None
    if hp.get("loss", "mse") not in LOSSES:
        raise ConfigError(f"{source}: loss must be one of {', '.join(LOSSES)} for dagger, got {hp['loss']!r}")
    rate = hp.get("learning_rate", 1e-3)
    if isinstance(rate, str):
        raise ConfigError(f"{source}: learning_rate must be a positive number for dagger (Adam's step), got {rate!r}")
    kwargs = hp.get("policy_kwargs", {})
    if not isinstance(kwargs, Mapping) or set(kwargs) - {"net_arch", "log_std_init", "ortho_init"}:
        raise ConfigError(f"{source}: policy_kwargs may hold net_arch, log_std_init and ortho_init, got {kwargs!r}")


class _Learner:
    """The fitted policy behind ``predict`` (raw observations in, volts out), as ``policies.TrainedPolicy``:
    with ``running_rms``, its features of the readings so far, with ``frame_stack`` its last normalised
    observations (both cleared by :meth:`begin_episodes`)."""

    def __init__(self, model, normalizer, history: RunningRMS | None, frame_stack: int = 1) -> None:
        self.model, self.normalizer, self.history, self.frame_stack = model, normalizer, history, frame_stack
        self._stack: np.ndarray | None = None

    def begin_episodes(self, venv=None) -> None:
        self._stack = None
        if self.history is not None:
            self.history.reset()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = observation if self.history is None else self.history(observation)
        obs = self.normalizer.normalize_obs(obs)
        if self.frame_stack > 1:
            self._stack = obs = push_frame(self._stack, obs, self.frame_stack)
        return self.model.predict(obs, deterministic=True)


def stack_episodes(x: np.ndarray, cars: int, steps: int, k: int) -> np.ndarray:
    """(N, k·D): each row of ``x`` (N, D; rounds of ``steps`` steps of ``cars`` cars, step-major, one
    episode per car and round, as :func:`_collect` records them) with the k − 1 before it in its episode
    ahead of it, zeros before the episode's first (``push_frame``'s layout)."""
    d = x.shape[1]
    eps = x.reshape(-1, steps, cars, d)
    out = np.zeros((*eps.shape[:3], k * d), dtype=np.float32)
    for j in range(k):  # block j holds the observation k − 1 − j steps back
        lag = k - 1 - j
        out[:, lag:, :, j * d:(j + 1) * d] = eps[:, : steps - lag]
    return out.reshape(-1, k * d)


def _collect(setup: RunSetup, cfg: Mapping[str, Any], learner: _Learner | None, seed: int) -> tuple[np.ndarray, ...]:
    """(observations, expert commands, the expert plans' slopes and curvatures in their first command)
    along ``n_envs`` episodes driven by the expert (learner None) or by the learner, one episode per car;
    the last two zero unless ``loss: cost``."""
    from .mpc import PreviewMPC

    venv = vector_env_class(setup.env_id)(setup.n_envs, config=dict(cfg))
    history = run_running_rms(setup.hp, setup.hp.get("env_config"), setup.env_id)  # the dataset's inputs
    try:
        obs, _ = venv.reset(seed=seed)
        costs = setup.hp.get("loss", "mse") == "cost"
        expert = PreviewMPC(**{**DEFAULT_EXPERT, **setup.hp.get("expert", {})}, label_costs=costs)
        expert.begin_episodes(venv)
        if learner is not None:
            learner.begin_episodes(venv)
        xs, ys, gs, hs = [], [], [], []
        for _ in range(venv.max_episode_steps):
            label, _ = expert.predict(obs)
            xs.append(obs.astype(np.float32) if history is None else history(obs))
            ys.append(label.astype(np.float32))
            gs.append(expert.slopes.copy())
            hs.append(expert.curvatures.copy())
            action = label if learner is None else learner.predict(obs)[0]
            obs, *_ = venv.step(np.reshape(action, venv.action_space.shape))
    finally:
        venv.close()
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(gs), np.concatenate(hs)


def cost_terms(y: np.ndarray, slopes: np.ndarray, curvatures: np.ndarray, v_min: float,
               v_max: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The per-label weights of ``loss: cost`` (module docstring): (quadratic weight max(−H, 0), the slope
    out of the bound the label sits at, its side: +1 at v_min, −1 at v_max, 0 inside), both weights
    divided by the quadratic one's mean."""
    w = np.maximum(-curvatures, 0.0)
    low, high = y <= v_min + BOUND_TOLERANCE, y >= v_max - BOUND_TOLERANCE
    lin = np.where(low, np.maximum(-slopes, 0.0), np.where(high, np.maximum(slopes, 0.0), 0.0))
    scale = float(np.mean(w)) if np.mean(w) > 0.0 else 1.0
    return w / scale, lin / scale, np.where(low, 1.0, np.where(high, -1.0, 0.0))


def cost_loss(e, w, lin, side):
    """½·mean(e²) + ½·mean(C) with C = ½·w·e² + lin·max(side·e, 0) (torch tensors; e = command − label)."""
    import torch

    return torch.mean(0.5 * e ** 2 + 0.5 * (0.5 * w * e ** 2 + lin * torch.relu(side * e)))


def _fit(setup: RunSetup, cfg: Mapping[str, Any], x: np.ndarray, y: np.ndarray, k: int,
         costs: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[_Learner, float]:
    """A fresh PPO policy (seeded by the run's seed and the round) fitted by mean squared error of its
    deterministic action to the labels, or with ``costs`` (the labels' slopes and curvatures) by
    :func:`cost_loss`; returns it with the last epoch's mean loss (V², or the cost loss's)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    from mr_suspension_env.sb3_vec_env import SB3VecEnv

    hp = setup.hp
    frames = int(hp.get("frame_stack", 1))
    venv = SB3VecEnv(vector_env_class(setup.env_id)(1, config=dict(cfg)))
    history = run_running_rms(hp, hp.get("env_config"), setup.env_id)
    if history is not None:  # the network's observation space: the readings and their features
        venv = history_vec_env(venv, history)
    env = VecNormalize(venv, training=False, norm_reward=False)
    env.obs_rms.mean, env.obs_rms.var = x.mean(0, dtype=np.float64), x.var(0, dtype=np.float64)
    env.obs_rms.count = len(x)
    # the network's observation space: the normalised observations, stacked (the normaliser's stay single)
    model = PPO(hp.get("policy", "MlpPolicy"), VecFrameStack(env, frames) if frames > 1 else env,
                seed=setup.seed * 1000 + k, device="cpu", policy_kwargs=dict(hp.get("policy_kwargs", {})))
    policy = model.policy
    xn = env.normalize_obs(x)
    if frames > 1:
        xn = stack_episodes(xn, setup.n_envs, episode_steps(cfg), frames)
    xt = torch.as_tensor(xn, dtype=torch.float32)
    yt = torch.as_tensor(y[:, None], dtype=torch.float32)
    if costs is not None:
        low, high = float(env.action_space.low[0]), float(env.action_space.high[0])
        terms = [torch.as_tensor(t, dtype=torch.float32)[:, None] for t in cost_terms(y, *costs, low, high)]
    opt = torch.optim.Adam(policy.parameters(), float(hp.get("learning_rate", 1e-3)))
    batch = int(hp.get("batch_size", 512))
    gen = torch.Generator().manual_seed(setup.seed * 1000 + k)
    loss_sum = 0.0
    policy.set_training_mode(True)
    for _ in range(int(hp.get("epochs", 30))):
        perm = torch.randperm(len(xt), generator=gen)
        loss_sum = 0.0
        for i in range(0, len(xt), batch):
            b = perm[i: i + batch]
            # SB3's deterministic action (the Gaussian's mean), differentiable: what predict() returns, unclipped
            e = policy._predict(xt[b], deterministic=True) - yt[b]
            loss = torch.mean(e ** 2) if costs is None else cost_loss(e, *(t[b] for t in terms))
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_sum += float(loss.detach()) * len(b)
    policy.set_training_mode(False)
    env.close()
    return _Learner(model, env, history, frames), loss_sum / len(xt)  # the wrapper never stepped: its windows are fresh


def round_seed(seed: int, k: int) -> int:
    """Road seed of round ``k`` of a run with ``seed``: far from the validation roads' (424242 + i) and
    the tuning's (7 + i), distinct per (seed, round)."""
    return 10_000_000 + 100_000 * seed + 1000 * k


def run_dagger(setup: RunSetup, log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Train a DAgger run set up by ``training.setup_run`` (a new run: DAgger rounds are not resumed);
    writes best_model.zip with best_vecnormalize.pkl (the best validated round), final_model.zip with
    vecnormalize.pkl (the last), evaluations/evaluations.npz (SB3's layout: validation returns per
    round against the env steps labelled), the dataset and run_info.json; returns the run summary."""
    import torch

    from .rollout import episode_returns

    if setup.resume:
        raise ConfigError(f"--resume {setup.run}: DAgger runs are not resumable (train it again; a round is minutes)")
    torch.set_num_threads(1)
    setup.hp["normalize"] = True  # recorded, so the loaders apply the statistics the network was fitted on
    hp, run = setup.hp, setup.run
    cfg = merge_config(task_config(setup.env_id), hp.get("env_config", {}))
    steps = episode_steps(cfg)
    rounds = max(1, math.ceil(int(hp["n_timesteps"]) / (setup.n_envs * steps)))
    write_record(setup)
    start = time.perf_counter()
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    gs: list[np.ndarray] = []
    hs: list[np.ndarray] = []
    weighted = hp.get("loss", "mse") == "cost"
    learner = None
    best, history, curve = -math.inf, [], []
    with InterruptFlag() as stop:  # Ctrl-C: stop after the round under way (the first round always ends)
        for k in range(rounds):
            if stop.requested:
                break
            xn, yn, gn, hn = _collect(setup, cfg, learner, round_seed(setup.seed, k))
            xs.append(xn)
            ys.append(yn)
            gs.append(gn)
            hs.append(hn)
            x, y = np.concatenate(xs), np.concatenate(ys)  # every label so far: DAgger's aggregate
            costs = (np.concatenate(gs), np.concatenate(hs)) if weighted else None
            learner, loss = _fit(setup, cfg, x, y, k, costs)
            returns = episode_returns(learner, cfg, setup.eval_episodes, VALIDATION_SEED)
            value = float(np.mean(returns))
            curve.append(returns)
            history.append({"round": k, "labels": len(x), "loss": loss, "validation_return": value,
                            "seconds": time.perf_counter() - start})
            if log is not None:
                log(f"dagger round {k}: {len(x)} labels, loss {loss:.4f}{'' if weighted else ' V²'}, validation "
                    f"return {value:.1f}")
            if value > best:
                best = value
                _atomic_save(learner.model.save, run / "best_model.zip")
                _atomic_save(learner.normalizer.save, run / BEST_NORMALIZE)
    _atomic_save(learner.model.save, run / "final_model.zip")
    _atomic_save(learner.normalizer.save, run / "vecnormalize.pkl")
    (run / "evaluations").mkdir(exist_ok=True)
    np.savez(run / "evaluations" / "evaluations.npz", timesteps=np.array([h["labels"] for h in history]),
             results=np.array(curve), ep_lengths=np.full((len(history), setup.eval_episodes), steps))
    extra = {"slopes": costs[0], "curvatures": costs[1]} if weighted else {}
    np.savez_compressed(run / DATASET, observations=x, commands=y, **extra)
    summary = json.loads((run / "run_info.json").read_text())
    summary.update({"num_timesteps": len(x), "rounds": history, "wall_seconds": time.perf_counter() - start,
                    "interrupted": len(history) < rounds, "stopped_early": False, "best_validation_return": best})
    (run / "run_info.json").write_text(json.dumps(summary, indent=2))
    return summary
