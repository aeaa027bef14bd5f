"""train.py --seeds ... --workers K, and evaluate.py on the seed set."""

import csv
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
TINY = """
MRQuarterCar-v0:
  policy: MlpPolicy
  normalize: true
  n_timesteps: 256
  n_envs: 2
  n_steps: 64
  batch_size: 64
  eval_episodes: 2
  eval_freq: 128
  policy_kwargs: {net_arch: [16]}
"""


def cli(script, *args):
    return subprocess.run([sys.executable, str(ROOT / script), "--no-progress", *args], capture_output=True, text=True,
                          timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def seed_set(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("seeds")
    (tmp / "ppo.yml").write_text(TINY)
    res = cli("train.py", "--algo", "ppo", "--config", str(tmp / "ppo.yml"), "--seeds", "3", "5", "--workers", "2",
              "--run-dir", str(tmp / "set"))
    assert res.returncode == 0, res.stderr
    return tmp, res


def test_each_seed_trains_in_its_own_folder(seed_set):
    tmp, res = seed_set
    assert "2 of 2 seeds trained" in res.stdout
    # each validation of each worker's seed as it happens (the lines of one seed in order, before its summary)
    for seed in (3, 5):
        lines = [line for line in res.stdout.splitlines() if line.startswith(f"seed {seed}: ")]
        assert [line.split(": ")[1] for line in lines[:2]] == ["128 steps", "256 steps"], res.stdout
        assert "validation return" in lines[0] and "best validation return" in lines[-1]
    manifest = json.loads((tmp / "set" / "seeds.json").read_text())
    assert manifest["algo"] == "ppo" and manifest["seeds"] == [3, 5]
    for seed in (3, 5):
        info = json.loads((tmp / "set" / f"seed_{seed}" / "run_info.json").read_text())
        assert info["seed"] == seed and info["num_timesteps"] >= 256
    # different seeds, different networks
    from stable_baselines3 import PPO

    a, b = (PPO.load(tmp / "set" / f"seed_{s}" / "final_model.zip") for s in (3, 5))
    pa, pb = (next(iter(m.policy.parameters())).detach().numpy() for m in (a, b))
    assert not np.allclose(pa, pb)


def test_an_existing_seed_folder_is_not_replaced_without_force(seed_set):
    tmp, _ = seed_set
    before = (tmp / "set" / "seed_5" / "final_model.zip").read_bytes()
    res = cli("train.py", "--algo", "ppo", "--config", str(tmp / "ppo.yml"), "--seeds", "5", "7",
              "--run-dir", str(tmp / "set"))
    assert res.returncode == 2 and "seed_5" in res.stderr and "--force" in res.stderr
    assert (tmp / "set" / "seed_5" / "final_model.zip").read_bytes() == before and not (tmp / "set" / "seed_7").exists()


def test_flags_that_do_not_go_together_are_refused(tmp_path):
    for args, needle in ((["--seeds", "1", "--resume", "x"], "--seeds cannot be combined with --resume"),
                         (["--workers", "2"], "--workers needs --seeds"),
                         (["--seeds", "1", "1"], "duplicates"),
                         (["--sweep", "--seeds", "1"], "--sweep cannot be combined with --seeds"),
                         (["--storage", "sqlite:///x.db"], "--storage needs --sweep")):
        res = cli("train.py", "--algo", "ppo", "--run-dir", str(tmp_path / "r"), *args)
        assert res.returncode == 2 and needle in res.stderr, (args, res.stderr)
    assert not (tmp_path / "r").exists()


def test_evaluate_reports_the_spread_across_seeds(seed_set):
    tmp, _ = seed_set
    out = tmp / "eval"
    res = cli("evaluate.py", "--policies", "passive", str(tmp / "set"), "--scenarios", "iso-C-20", "paper-step",
              "--seeds", "2", "--out", str(out))
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader(io.StringIO((out / "metrics.csv").read_text())))
    mine = [r for r in rows if r["policy"] == "ppo:set"]
    assert len(mine) == 2 * 2 * 2  # training seeds × scenarios × evaluation seeds
    assert {r["train_seed"] for r in mine} == {"3", "5"} and {
        r["train_seed"] for r in rows if r["policy"] == "passive"
    } == {""}
    report = (out / "report.md").read_text()
    section = report.split("## Across training seeds")[1].split("## Ranking")[0]
    per_seed = {s: np.mean([float(r["return"]) for r in mine if r["train_seed"] == s and r["scenario"] == "iso-C-20"])
                for s in ("3", "5")}
    for s, value in per_seed.items():
        line = next(ln for ln in section.splitlines() if ln.startswith(f"| {s} |"))
        assert float(line.split("|")[2]) == pytest.approx(value, rel=1e-3)
    mean_line = next(ln for ln in section.splitlines() if "mean of 2" in ln)
    mean, rest = mean_line.split("|")[2].split("±")
    assert float(mean) == pytest.approx(np.mean(list(per_seed.values())), rel=1e-3)
    sd = float(re.search(r"sd ([-\d.e+]+)", rest).group(1))
    assert sd == pytest.approx(np.std(list(per_seed.values()), ddof=1), rel=0.05)


def _gone(pid: int) -> bool:
    """The process has ended (a zombie nobody reaps counts: it runs nothing)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return True
    return "\nState:\tZ" in status


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads process states from /proc (Linux)")
def test_seed_workers_end_when_the_process_that_started_them_is_killed(tmp_path):
    """``train.py --seeds … --workers K`` killed by SIGKILL (or SIGTERM) cannot pass it on: its workers
    must not train on as orphans. A pool built as multi_seed builds it, its worker busy, its parent killed."""
    import os
    import signal
    import time

    script = tmp_path / "parent.py"
    script.write_text(
        "import multiprocessing, os, sys, time\n"
        "from concurrent.futures import ProcessPoolExecutor\n"
        f"sys.path.insert(0, {str(ROOT)!r})\n"
        "from agents.multi_seed import end_with_parent\n"
        "if __name__ == '__main__':\n"
        "    pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context('spawn'), "
        "initializer=end_with_parent, initargs=(os.getpid(),))\n"
        "    print(pool.submit(os.getpid).result(), flush=True)\n"
        "    pool.submit(time.sleep, 600)\n"
        "    time.sleep(600)\n")
    with subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True) as parent:
        worker = int(parent.stdout.readline())
        assert not _gone(worker)
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 30
        while not _gone(worker) and time.monotonic() < deadline:
            time.sleep(0.1)  # the worker looks for its parent once a second (multi_seed.PARENT_POLL_S)
        assert _gone(worker), f"worker {worker} still runs after its parent was killed"
