"""Would a history of sensor readings let a network imitate the hedging planner better? Measured offline.

The no-preview DAgger runs (``train.py --algo dagger --config configs/ablations/dagger_no_preview_expert.yml``)
keep every (observation, expert command) they labelled (``dagger_dataset.npz``: rounds × steps × cars,
in that order). This refits the runs' network (two tanh layers of 256, Adam, MSE, as ``agents.imitation``
fits it) on the last k observations of each step instead of the present one (stacked oldest first with
zeros before an episode's first step, as SB3's ``VecFrameStack`` stacks them), on the episodes of every
seed but one, and reports the mean squared error against the expert's commands on the held-out seed's
episodes (and as a share of those commands' variance). If the sensors' past held what the expert reads
from the car's full state (the damper's z, the road), the held-out error would fall with k.

``--running-rms τ ...`` adds a row per τ: the present reading with each reading's running RMS over the last
τ seconds (``running_rms: [τ]`` of a run config, ``agents.sensor_history``), the road's roughness as the car
feels it, which the expert's road futures know (their class and speed) and one step's readings do not tell.

Run: ``.venv/bin/python benchmarks/imitation_history.py [--runs runs/dagger_no_preview_seeds] [--history 1 4 8]
[--running-rms 1 3] [--hidden 256 256]
[--out FILE.md]`` (README: ``--out docs/results/imitation_history.md``, then
``scripts/results.py splice``; about 10 min here on one core).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import shlex
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.imitation import DATASET
from agents.multi_seed import member_dir, read_manifest


def episodes(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """A run's labelled episodes: observations (E, T, D) and expert commands (E, T)."""
    info = json.loads((run / "run_info.json").read_text())
    cars = int(info["hyperparameters"]["n_envs"])
    with np.load(run / DATASET) as data:
        obs, cmd = data["observations"], data["commands"]
    rounds = len(info["rounds"])
    steps = len(obs) // (rounds * cars)
    obs = obs.reshape(rounds, steps, cars, -1).transpose(0, 2, 1, 3).reshape(rounds * cars, steps, -1)
    return obs, cmd.reshape(rounds, steps, cars).transpose(0, 2, 1).reshape(rounds * cars, steps)


def stacked(obs: np.ndarray, k: int) -> np.ndarray:
    """(E, T, D) → (E·T, k·D): each step's last k observations, oldest first, zeros before the first."""
    e, t, d = obs.shape
    padded = np.concatenate([np.zeros((e, k - 1, d), obs.dtype), obs], axis=1)
    return np.concatenate([padded[:, j:j + t] for j in range(k)], axis=-1).reshape(e * t, k * d)


def with_running_rms(obs: np.ndarray, tau: float, dt: float = 0.01) -> np.ndarray:
    """(E, T, D) → (E·T, 2·D): each step's readings and their running RMS features over τ, as a run with
    ``running_rms: [τ]`` computes them along each episode."""
    from agents.sensor_history import RunningRMS

    rms = RunningRMS([tau], dt)
    return np.stack([rms(obs[:, t]) for t in range(obs.shape[1])], axis=1).reshape(-1, 2 * obs.shape[2])


def fit_and_score(x: np.ndarray, y: np.ndarray, x_test: np.ndarray, y_test: np.ndarray, epochs: int,
                  seed: int, hidden: tuple[int, ...] = (256, 256)) -> tuple[float, float]:
    """Train and held-out MSE (V², the command clipped to the damper's 0–2 V as the policy's is) of a
    network with tanh hidden layers of the sizes ``hidden`` (the runs': two of 256)."""
    import torch

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    mean, std = x.mean(0), x.std(0) + 1e-8

    def tensor(a: np.ndarray):
        return torch.as_tensor(np.clip((a - mean) / std, -10.0, 10.0), dtype=torch.float32)  # as VecNormalize

    xt, xv = tensor(x), tensor(x_test)
    yt, yv = torch.as_tensor(y)[:, None], torch.as_tensor(y_test)[:, None]
    layers, width = [], x.shape[1]
    for size in hidden:
        layers += [torch.nn.Linear(width, size), torch.nn.Tanh()]
        width = size
    net = torch.nn.Sequential(*layers, torch.nn.Linear(width, 1))
    opt = torch.optim.Adam(net.parameters(), 1e-3)
    for _ in range(epochs):
        perm = torch.randperm(len(xt))
        for i in range(0, len(xt), 512):
            b = perm[i:i + 512]
            loss = torch.mean((net(xt[b]) - yt[b]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        return (float(torch.mean((net(xt).clamp(0.0, 2.0) - yt) ** 2)),
                float(torch.mean((net(xv).clamp(0.0, 2.0) - yv) ** 2)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", default="runs/dagger_no_preview_seeds", help="a DAgger seed set (train.py --seeds)")
    parser.add_argument("--history", type=int, nargs="+", default=[1, 4, 8], help="observations the network sees")
    parser.add_argument("--running-rms", type=float, nargs="*", default=[], metavar="TAU",
                        help="also rows with the present reading and its running RMS over TAU seconds")
    parser.add_argument("--held-out", type=int, default=None, help="the seed whose episodes are held out (its last)")
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--hidden", type=int, nargs="+", default=[256, 256], metavar="SIZE",
                        help="the network's hidden layer sizes (the runs' policy: 256 256)")
    parser.add_argument("--out", help="write the table here (markdown)")
    args = parser.parse_args(argv)
    root = Path(args.runs)
    manifest = read_manifest(root)
    if not manifest:
        parser.error(f"--runs {root}: not a seed set (no seeds.json)")
    seeds = [int(s) for s in manifest["seeds"]]
    held = seeds[-1] if args.held_out is None else args.held_out
    if held not in seeds or len(seeds) < 2:
        parser.error(f"--held-out {held}: must be one of the set's seeds {seeds}, and the set needs two or more")
    if any(k < 1 for k in args.hidden):
        parser.error(f"--hidden {args.hidden}: each layer needs at least one unit")
    if any(k < 1 for k in args.history):
        parser.error(f"--history {args.history}: each must be ≥ 1")
    if not all(np.isfinite(t) and t > 0 for t in args.running_rms):
        parser.error(f"--running-rms {args.running_rms}: each must be a positive number of seconds")
    data = {s: episodes(member_dir(root, s)) for s in seeds}
    train = [data[s] for s in seeds if s != held]
    rows = []
    y = np.concatenate([c.reshape(-1) for _, c in train])
    d = data[held][0].shape[2]  # readings per observation (the labels' inputs read from the data, not assumed)
    inputs = [(f"{k} ({d * k} inputs)", lambda o, k=k: stacked(o, k), k) for k in args.history]
    inputs += [(f"1 + running RMS over {t:g} s ({2 * d} inputs)", lambda o, t=t: with_running_rms(o, t), 100 + i)
               for i, t in enumerate(args.running_rms)]
    for label, features, fit_seed in inputs:
        x = np.concatenate([features(o) for o, _ in train])
        mse_train, mse_test = fit_and_score(x, y, features(data[held][0]), data[held][1].reshape(-1),
                                            args.epochs, seed=fit_seed, hidden=tuple(args.hidden))
        print(f"{label}: train MSE {mse_train:.4f} V², held-out {mse_test:.4f} V²", flush=True)
        share = mse_test / float(np.var(data[held][1]))
        rows.append(f"| {label} | {len(x)} | {mse_train:.4f} | **{mse_test:.4f}** | {100 * share:.1f} % |")
    if args.out:
        cmd = "benchmarks/imitation_history.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        Path(args.out).write_text(
            f"_Made by `.venv/bin/python {cmd.strip()}` on {dt.date.today().isoformat()}: the labels of `{root}`, "
            f"seeds {', '.join(str(s) for s in seeds if s != held)} fitted, seed {held}'s "
            f"{len(data[held][1])} episodes held out; {args.epochs} epochs; hidden layers "
            f"{' × '.join(str(k) for k in args.hidden)}._\n\n"
            "| last k observations seen | labels fitted | MSE on them (V²) | MSE on the held-out seed (V²) | "
            "of the held-out commands' variance |\n"
            "|---|---|---|---|---|\n" + "\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
