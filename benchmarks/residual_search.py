"""Direct policy search on top of the best classic law: how much can any sensors-only policy add to it?

A residual policy v = clip(v_hybrid(o) + w₂·tanh(W₁·ô + b₁) + b₂, 0, v_max) on MRQuarterCar-v0: the
tuned hybrid skyhook–groundhook law (``configs/baselines.yml``) plus a one-hidden-layer tanh network of
the six sensor entries ô (standardised by their mean and spread under the law on 128 training roads).
Its weights are searched by CMA-ES (``cma``, Hansen's implementation) on the episode return itself,
with no value function, discount or gradient noise: each generation's candidates all drive the same
training-sampler roads (common random numbers, new roads every generation, far from the validation and
tuning seeds), so their ranking is not the roads'. The search starts at a zero residual (the law
itself). Every ``--every`` generations the search mean is validated on train.py's 16 validation roads;
the best one is then benchmarked against the law on the evaluation suite's 9 ISO scenarios × 3 seeds.

Run: ``.venv/bin/python benchmarks/residual_search.py [--generations 400] [--out FILE.md]`` (README:
``--out docs/results/residual_search.md``, then ``scripts/results.py splice``; ~10 min on 2 cores).
"""

from __future__ import annotations

import argparse
import datetime as dt
import shlex
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.baselines import make_controller
from agents.imitation import round_seed
from agents.oracle import scenario_config
from agents.rollout import episode_returns, run_episodes
from agents.suite import ISO_PREFIX, load_suite
from agents.training import VALIDATION_SEED
from mr_suspension_env.batch import road_from_spec
from mr_suspension_env.params import MRDamperParams
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

SENSORS = 6
NORMALISATION_SEED = 555  # the roads the sensor statistics come from (not a training, tuning or validation seed)


class ResidualPolicies:
    """P residual policies at once: ``act(obs (P, R, 6))`` → volts (P, R); one weight vector per row."""

    def __init__(self, law, mean: np.ndarray, std: np.ndarray, hidden: int, v_max: float) -> None:
        self.law, self.mean, self.std, self.hidden, self.v_max = law, mean, std, hidden, v_max
        self.size = hidden * SENSORS + 2 * hidden + 1

    def act(self, theta: np.ndarray, obs: np.ndarray) -> np.ndarray:
        p, r, _ = obs.shape
        h, i = self.hidden, self.hidden * SENSORS
        base = np.reshape(self.law.predict(obs.reshape(p * r, SENSORS))[0], (p, r))
        w1, b1, w2, b2 = theta[:, :i].reshape(p, h, SENSORS), theta[:, i:i + h], theta[:, i + h:i + 2 * h], theta[:, -1]
        x = np.clip((obs - self.mean) / self.std, -10.0, 10.0)  # as VecNormalize clips
        hid = np.tanh(np.einsum("phd,prd->prh", w1, x) + b1[:, None, :])
        return np.clip(base + np.einsum("ph,prh->pr", w2, hid) + b2[:, None], 0.0, self.v_max)

    def one(self, theta: np.ndarray):
        """One weight vector as a controller for ``rollout`` (``predict`` on a batch of observations)."""
        outer = self

        class Residual:
            def predict(self, observation, state=None, episode_start=None, deterministic=True):
                return outer.act(theta[None], np.asarray(observation)[None])[0][:, None].astype(np.float32), None

        return Residual()


def sensor_statistics(law) -> tuple[np.ndarray, np.ndarray]:
    venv = MRQuarterCarVectorEnv(128, config={})
    obs, _ = venv.reset(seed=NORMALISATION_SEED)
    seen = []
    for _ in range(venv.max_episode_steps):
        seen.append(obs.copy())
        obs, *_ = venv.step(np.reshape(law.predict(obs)[0], (128, 1)).astype(np.float32))
    venv.close()
    x = np.concatenate(seen)
    return x.mean(0), np.sqrt(x.var(0) + 1e-8)


def search(policies: ResidualPolicies, generations: int, population: int, roads: int, sigma: float, every: int,
           seed: int) -> tuple[np.ndarray, list[tuple[int, float]]]:
    """CMA-ES from a zero residual; returns the best-validated mean and the validation curve."""
    import cma

    rng = np.random.default_rng(seed)
    x0 = np.zeros(policies.size)
    x0[: policies.hidden * SENSORS] = rng.normal(0.0, 0.5, policies.hidden * SENSORS)  # features on, output off
    es = cma.CMAEvolutionStrategy(x0, sigma, {"popsize": population, "seed": seed + 1, "verbose": -9})
    venv = MRQuarterCarVectorEnv(population * roads, config={})
    curve = [(0, float(np.mean(episode_returns(policies.one(x0), {}, 16, VALIDATION_SEED))))]
    best = (curve[0][1], x0.copy())
    start = time.perf_counter()
    for g in range(1, generations + 1):
        thetas = np.array(es.ask())
        base = round_seed(seed, g)  # far from the validation (424242 + i) and tuning (7 + i) roads
        obs, _ = venv.reset(seed=[base + r for _ in range(population) for r in range(roads)])
        total = np.zeros(population * roads)
        for _ in range(venv.max_episode_steps):
            act = policies.act(thetas, obs.reshape(population, roads, SENSORS))
            obs, reward, *_ = venv.step(act.reshape(-1, 1).astype(np.float32))
            total += reward
        es.tell(list(thetas), list(-total.reshape(population, roads).mean(1)))
        if g % every == 0 or g == generations:
            value = float(np.mean(episode_returns(policies.one(es.mean), {}, 16, VALIDATION_SEED)))
            curve.append((g, value))
            if value > best[0]:
                best = (value, es.mean.copy())
            print(f"generation {g}: validation return {value:.1f} (sigma {es.sigma:.3f}, "
                  f"{time.perf_counter() - start:.0f} s)", flush=True)
    venv.close()
    return best[1], curve


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--generations", type=int, default=400)
    p.add_argument("--population", type=int, default=32)
    p.add_argument("--roads", type=int, default=16, help="training roads per candidate and generation")
    p.add_argument("--hidden", type=int, default=8)
    p.add_argument("--sigma", type=float, default=0.1, help="CMA-ES's initial step size")
    p.add_argument("--every", type=int, default=20, help="generations between validations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="write the README table (Markdown) here")
    args = p.parse_args(argv)
    for flag in ("generations", "population", "roads", "hidden", "every"):
        if getattr(args, flag) < 1:
            p.error(f"--{flag} must be positive, got {getattr(args, flag)}")
    if not (args.sigma > 0 and np.isfinite(args.sigma)):
        p.error(f"--sigma must be a positive number, got {args.sigma}")
    law = make_controller("hybrid")
    policies = ResidualPolicies(law, *sensor_statistics(law), args.hidden, MRDamperParams.v_max)
    best, curve = search(policies, args.generations, args.population, args.roads, args.sigma, args.every, args.seed)

    suite = load_suite()
    episodes = [(n, s, spec) for n, s, spec in suite.road_specs() if n.startswith(ISO_PREFIX)]
    roads = [road_from_spec(spec, suite.duration) for _, _, spec in episodes]
    cfg = scenario_config(None, "v0", suite.duration)  # the benchmark's env for these roads
    r_law = run_episodes(law, cfg, len(roads), 0, roads=roads)[0]
    r_res = run_episodes(policies.one(best), cfg, len(roads), 0, roads=roads)[0]
    law_val, best_val = curve[0][1], max(v for _, v in curve)
    lines = [f"_Made by `{shlex.join(['.venv/bin/python', 'benchmarks/residual_search.py', *(argv or sys.argv[1:])])}` "
             f"on {dt.date.today().isoformat()}_", "",
             f"CMA-ES, population {args.population}, {args.roads} training roads per candidate and generation, "
             f"{args.generations} generations ({args.generations * args.population * args.roads} episodes), "
             f"{policies.size} weights (hidden layer of {args.hidden}).", "",
             "| | validation return (16 roads) | ISO mean return (9 scenarios × 3 seeds) | vs the law |",
             "|---|---|---|---|",
             f"| hybrid law (the start) | {law_val:.0f} | {r_law.mean():.0f} | – |",
             f"| law + searched residual | {best_val:.0f} | {r_res.mean():.0f} | "
             f"{100 * (r_res.mean() - r_law.mean()) / abs(r_law.mean()):+.1f} % |", "",
             "Validation return of the search mean: " + ", ".join(f"{g}: {v:.0f}" for g, v in curve) + "."]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
