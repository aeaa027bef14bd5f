"""One config over several seeds: each seed a normal run folder inside one set folder, K at a time.

Layout: ``<set>/seeds.json`` (algo, seeds, config) and ``<set>/seed_<s>/`` (what ``train`` writes).
``evaluate.py`` takes the set folder as one policy and reports the spread across the seeds.
"""

from __future__ import annotations

import functools
import json
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from .training import ENV_ID, _algo_class, load_hyperparameters, train

MANIFEST = "seeds.json"


PARENT_POLL_S = 1.0  # how often a worker looks whether the process that started it is still there


def end_with_parent(parent: int) -> None:
    """A worker's initializer: end the worker (SIGTERM to itself) once the process that started it,
    ``parent``, is gone. A SIGTERM or SIGKILL to ``train.py --seeds`` kills only that process; without
    this its workers go on training as orphans, holding the cores, with nobody to record their seeds."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="end-with-parent", daemon=True).start()


def member_dir(set_dir: Path, seed: int) -> Path:
    return set_dir / f"seed_{seed}"


def read_manifest(set_dir: Path) -> dict[str, Any] | None:
    """The set's manifest, or None when ``set_dir`` is not a seed set."""
    path = set_dir / MANIFEST
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
        if not isinstance(data["algo"], str) or not isinstance(data["seeds"], list):
            raise TypeError("'algo' must be a string and 'seeds' a list")
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a seed-set manifest ({exc})") from None
    return data


def _train_one(kwargs: dict[str, Any]) -> dict[str, Any]:
    return train(**kwargs)


def _prefixed(log: Callable[[str], None], seed: int, line: str) -> None:
    log(f"seed {seed}: {line}")


def seed_line(seed: int, line: str) -> None:
    """A seed's progress line (a validation), printed at once: a ``--workers K`` process shares the
    parent's stdout, and a buffered line would show only when the seed ends."""
    print(f"seed {seed}: {line}", flush=True)


def train_seeds(
    algo: str,
    seeds: Sequence[int],
    *,
    workers: int = 1,
    config_path: str | Path | None = None,
    timesteps: int | None = None,
    n_envs: int | None = None,
    set_dir: str | Path | None = None,
    force: bool = False,
    log: Callable[[str], None] = print,
    env_id: str = ENV_ID,
) -> dict[str, Any]:
    """Train ``algo`` once per seed, ``workers`` processes at a time. Every folder is checked before
    anything starts, so an existing run is never half-replaced; a failed seed does not stop the others."""
    _algo_class(algo)
    seeds = [int(s) for s in seeds]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds has duplicates: {seeds}")
    if workers < 1:
        raise ValueError(f"--workers must be positive, got {workers}")
    load_hyperparameters(algo, config_path, env_id)  # a bad config fails here, not in K processes
    root = Path(set_dir) if set_dir else Path("runs") / f"{algo}_seeds"
    taken = [str(member_dir(root, s)) for s in seeds if member_dir(root, s).exists() and
             any(member_dir(root, s).iterdir())]
    if taken and not force:
        raise FileExistsError(f"run folder(s) {', '.join(taken)} exist and are not empty; pass --force to replace them")
    old = read_manifest(root) if root.exists() else None
    if old is not None and old["algo"] != algo and not force:
        raise FileExistsError(f"{root} holds a {old['algo']} seed set, not {algo}; pass --force or another --run-dir")
    root.mkdir(parents=True, exist_ok=True)
    same = old is not None and old["algo"] == algo and old.get("env_id", ENV_ID) == env_id
    members = sorted(set(seeds) | (set(old["seeds"]) if same else set()))
    if old is not None and old.get("env_id", ENV_ID) != env_id and not force:
        raise FileExistsError(f"{root} holds a seed set on {old.get('env_id', ENV_ID)}, not {env_id}; pass --force or "
                              f"another --run-dir")
    manifest = {"algo": algo, "env_id": env_id, "seeds": members,
                "config_file": str(config_path) if config_path else None}
    (root / MANIFEST).write_text(json.dumps(manifest, indent=2))
    jobs = [dict(algo=algo, config_path=config_path, timesteps=timesteps, seed=s, n_envs=n_envs,
                 run_dir=member_dir(root, s), force=force, progress_bar=False, env_id=env_id,
                 # each validation as a line: through ``log`` in this process, printed by a worker process
                 log=functools.partial(_prefixed, log, s) if workers == 1 else functools.partial(seed_line, s))
            for s in seeds]
    results: dict[int, dict[str, Any]] = {}
    errors: dict[int, str] = {}

    def done(seed: int, summary: dict[str, Any]) -> None:
        results[seed] = summary
        best = summary["best_validation_return"]
        log(f"seed {seed}: {summary['num_timesteps']} steps in {summary['wall_seconds'] / 60:.1f} min, best validation "
            f"return {best if best is None else round(best, 1)} → {summary['run_dir']}")

    # a Ctrl-C ends the seed (or seeds) under way as train() ends a run, and no further seed is started
    interrupted = False
    if workers == 1:
        for job in jobs:
            if interrupted:
                break
            try:
                done(job["seed"], _train_one(job))
                interrupted = bool(results[job["seed"]].get("interrupted"))
            except Exception as exc:
                errors[job["seed"]] = f"{type(exc).__name__}: {exc}"
    else:
        # spawn: a fresh interpreter per worker (torch and numba threads do not survive a fork well)
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=end_with_parent, initargs=(os.getpid(),)) as pool:
            futures = {pool.submit(_train_one, job): job["seed"] for job in jobs}
            for fut in as_completed(futures):
                seed = futures[fut]
                try:
                    done(seed, fut.result())
                    if results[seed].get("interrupted") and not interrupted:
                        interrupted = True
                        for other in futures:
                            other.cancel()  # those not started yet
                except Exception as exc:
                    errors[seed] = f"{type(exc).__name__}: {exc}"
    for seed, message in sorted(errors.items()):
        log(f"seed {seed}: FAILED: {message}")
    not_started = [s for s in seeds if s not in results and s not in errors]
    if interrupted and not_started:
        log(f"interrupted: seed(s) {', '.join(map(str, not_started))} not trained")
    return {"set_dir": str(root), "results": results, "errors": errors, "interrupted": interrupted}
