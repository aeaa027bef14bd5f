"""A probe for the learned-controller work: can a network imitate the preview MPC?

DAgger (Ross, Gordon & Bagnell 2011) with the preview MPC (``agents.mpc.PreviewMPC``) as the expert:
round 0 drives 16 training-sampler episodes with the MPC and records (observation, MPC command); each
later round drives 16 new episodes with the current network and labels every visited state with the
MPC's command there; after each round an MLP (2 × 256 tanh, output 2·sigmoid in [0, 2] V) is fitted by
mean squared error to all labels so far and scored on the 16 validation roads of ``train.py`` (seed
424242), beside the MPC and the tuned hybrid law on the same roads. The env observes the sensors
(default), plus the road ``--preview`` control steps ahead, plus the full state with ``--full-state``.

A measurement, not a shipped training path. Run: ``.venv/bin/python benchmarks/imitation_probe.py
[--preview 25] [--full-state] [--rounds 3] [--out FILE.md]`` (about 7 min per variant here).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.baselines import make_controller
from agents.mpc import PreviewMPC
from agents.rollout import episode_returns
from agents.training import VALIDATION_SEED
from mr_suspension_env.config import default_config, merge_config
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

N_EPISODES = 16


class Imitator:
    """The fitted network behind a policy's ``predict`` (observations standardised by the data's)."""

    def __init__(self, net, mean: np.ndarray, std: np.ndarray) -> None:
        self.net, self.mean, self.std = net, mean, std

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        import torch

        with torch.no_grad():
            x = torch.as_tensor((obs - self.mean) / self.std, dtype=torch.float32)
            return self.net(x).numpy()[:, 0].astype(np.float64), None


def collect(cfg, horizon: int, learner: Imitator | None, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(observations, MPC commands) along 16 episodes driven by the MPC (learner None) or the learner."""
    venv = MRQuarterCarVectorEnv(N_EPISODES, config=cfg)
    obs, _ = venv.reset(seed=seed)
    mpc = PreviewMPC(horizon=horizon)
    mpc.begin_episodes(venv)
    xs, ys = [], []
    for _ in range(venv.max_episode_steps):
        label, _ = mpc.predict(obs)
        xs.append(obs.copy())
        ys.append(label.copy())
        obs, *_ = venv.step(label if learner is None else learner.predict(obs)[0])
    venv.close()
    return np.concatenate(xs), np.concatenate(ys)


def fit(x: np.ndarray, y: np.ndarray, epochs: int = 30) -> tuple[Imitator, float]:
    import torch

    torch.manual_seed(0)
    mean, std = x.mean(0), x.std(0) + 1e-6
    body = torch.nn.Sequential(torch.nn.Linear(x.shape[1], 256), torch.nn.Tanh(), torch.nn.Linear(256, 256),
                               torch.nn.Tanh(), torch.nn.Linear(256, 1))

    def net(t):
        return 2.0 * torch.sigmoid(body(t))

    opt = torch.optim.Adam(body.parameters(), 1e-3)
    xt = torch.as_tensor((x - mean) / std, dtype=torch.float32)
    yt = torch.as_tensor(y[:, None], dtype=torch.float32)
    for _ in range(epochs):
        perm = torch.randperm(len(xt))
        for i in range(0, len(xt), 512):
            b = perm[i: i + 512]
            loss = torch.mean((net(xt[b]) - yt[b]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    return Imitator(net, mean, std), float(loss.detach())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preview", type=int, default=25, help="road preview steps the network observes")
    p.add_argument("--horizon", type=int, default=25, help="the expert MPC's horizon (it always sees that far)")
    p.add_argument("--full-state", action="store_true", help="observe the full state (y, z, U included)")
    p.add_argument("--rounds", type=int, default=3, help="DAgger rounds after the MPC-driven one")
    p.add_argument("--out", help="append the result as a Markdown table row to this file")
    args = p.parse_args(argv)
    cfg = merge_config(default_config(), {"observation": {"preview_steps": args.preview,
                                                          "full_state": args.full_state}})
    t0 = time.perf_counter()
    x, y = collect(cfg, args.horizon, None, 1000)
    learner, loss = fit(x, y)
    print(f"round 0: {len(x)} labels, loss {loss:.3f} V², {time.perf_counter() - t0:.0f} s", flush=True)
    returns = []
    for k in range(1, args.rounds + 1):
        xn, yn = collect(cfg, args.horizon, learner, 1000 + 100 * k)
        x, y = np.concatenate([x, xn]), np.concatenate([y, yn])
        learner, loss = fit(x, y)
        returns.append(float(episode_returns(learner, cfg, N_EPISODES, VALIDATION_SEED).mean()))
        print(f"round {k}: {len(x)} labels, loss {loss:.3f} V², validation return {returns[-1]:.1f}, "
              f"{time.perf_counter() - t0:.0f} s", flush=True)
    mpc = float(episode_returns(PreviewMPC(horizon=args.horizon), cfg, N_EPISODES, VALIDATION_SEED).mean())
    hybrid = float(episode_returns(make_controller("hybrid"), default_config(), N_EPISODES, VALIDATION_SEED).mean())
    share = (returns[-1] - hybrid) / (mpc - hybrid)
    seen = f"sensors{' + full state' if args.full_state else ''} + {args.preview} preview steps"
    print(f"{seen}: imitator {returns[-1]:.1f}, MPC {mpc:.1f}, hybrid {hybrid:.1f}: the imitator closes "
          f"{100 * share:.0f} % of the hybrid-to-MPC gap")
    if args.out:
        with Path(args.out).open("a") as fh:
            fh.write(f"| {seen} | {' / '.join(f'{r:.0f}' for r in returns)} | {mpc:.0f} | {hybrid:.0f} | "
                     f"{100 * share:.0f} % |\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
