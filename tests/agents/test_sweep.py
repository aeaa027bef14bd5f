"""Optuna sweeps: a tiny study on SQLite, two workers on one study (SQLite and PostgreSQL), a killed
worker's trial retried, bad storage URLs. Trials train PPO for a few hundred steps."""

import csv
import io
import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
PG_ENV = "MR_SUSPENSION_TEST_POSTGRES"

TINY_CONFIG = """
MRQuarterCar-v0:
  policy: MlpPolicy
  normalize: true
  n_timesteps: 100000
  n_envs: 4
  n_steps: 32
  batch_size: 64
  eval_episodes: 2
  checkpoint_freq: 100000
  policy_kwargs: {net_arch: [16]}
"""
TINY_SEARCH = """
MRQuarterCar-v0:
  trial: {n_timesteps: 512, eval_freq: 256}
  median_pruner: {n_startup_trials: 1, n_warmup_steps: 0}
  tpe: {n_startup_trials: 2}
  params:
    learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true, schedule: lin}
    n_epochs: {choices: [1, 2]}
    policy_kwargs.net_arch: {choices: [[16], [32, 32]]}
"""


@pytest.fixture
def tiny(tmp_path):
    (tmp_path / "ppo.yml").write_text(TINY_CONFIG)
    (tmp_path / "search.yml").write_text(TINY_SEARCH)
    return tmp_path


def sweep_args(tiny, run_dir, *extra):
    return [sys.executable, str(ROOT / "train.py"), "--algo", "ppo", "--sweep", "--config", str(tiny / "ppo.yml"),
            "--search", str(tiny / "search.yml"), "--run-dir", str(run_dir), *extra]


def load_trials(storage, name):
    """The study's trials, read with an engine that is closed again (a leaked connection is an error)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rdb = optuna.storages.RDBStorage(storage)
    try:
        return optuna.load_study(study_name=name, storage=rdb).trials
    finally:
        rdb.engine.dispose()


def test_search_space_errors_name_the_key(tmp_path):
    from agents.sweep import SweepError, load_search_space

    path = tmp_path / "s.yml"
    for body, needle in (("params: {gamma: {low: 0.9}}", "params.gamma: needs 'low' and 'high'"),
                         ("params: {gamma: {low: 0.99, high: 0.9}}", "low (0.99) must be below high (0.9)"),
                         ("params: {ent_coef: {low: 0, high: 0.1, log: true}}", "log range needs low > 0"),
                         ("params: {gamma: {choices: []}}", "params.gamma.choices must be a non-empty list"),
                         ("params: {gamma: {low: 0.9, high: 1, stepp: 2}}", "unknown key(s) ['stepp']"),
                         ("params: {gamma: {choices: [0.9]}}\ntrail: {}", "unknown key(s) ['trail']"),
                         ("params: {gamma: {choices: [0.9]}}\nmedian_pruner: {n_warm: 3}", "['n_warm']")):
        path.write_text("MRQuarterCar-v0:\n  " + body.replace("\n", "\n  ") + "\n")
        with pytest.raises(SweepError) as info:
            load_search_space("ppo", path)
        assert needle in str(info.value) and str(path) in str(info.value)


def test_an_unknown_hyperparameter_in_the_search_space_fails_before_any_trial(tiny):
    (tiny / "search.yml").write_text(TINY_SEARCH.replace("n_epochs:", "n_epoch:"))
    res = subprocess.run(sweep_args(tiny, tiny / "run", "--n-trials", "2"), capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert res.returncode == 2 and "'n_epoch'" in res.stderr
    assert not (tiny / "run").exists()


def test_tiny_sweep_on_sqlite_completes_and_writes_the_best_config(tiny):
    from agents.sweep import sweep
    from agents.training import load_hyperparameters

    run = tiny / "run"
    s = sweep("ppo", 3, sampler="random", pruner="none", run_dir=run, config_path=tiny / "ppo.yml",
              search_path=tiny / "search.yml", log=lambda _: None)
    assert s["states"] == {"COMPLETE": 3}
    trials = load_trials(f"sqlite:///{run / 'study.db'}", "ppo-sweep")
    assert len({json.dumps(t.params, sort_keys=True) for t in trials}) == 3  # three different draws
    assert all(max(t.intermediate_values) >= 512 for t in trials)  # validation reported to Optuna
    best = max(trials, key=lambda t: t.value)
    assert s["best_trial"] == best.number
    hp = load_hyperparameters("ppo", s["best_config"])  # ready for train.py --config
    assert hp["n_timesteps"] == 100000  # the base config's budget, not the trial's
    assert hp["learning_rate"] == f"lin_{best.params['learning_rate']!r}"
    assert hp["n_epochs"] == best.params["n_epochs"]
    assert json.dumps(hp["policy_kwargs"]["net_arch"]) == best.params["policy_kwargs.net_arch"]
    rows = list(csv.DictReader(io.StringIO((run / "ppo-sweep" / "trials.csv").read_text())))
    assert [int(r["number"]) for r in rows] == [0, 1, 2] and all(r["state"] == "COMPLETE" for r in rows)
    for t in trials:  # each trial is a normal run folder
        info = json.loads((run / "ppo-sweep" / f"trial_{t.number:04d}" / "run_info.json").read_text())
        assert info["best_validation_return"] == pytest.approx(t.value)
    # the study is complete: a further call runs nothing and keeps everything
    again = sweep("ppo", 3, sampler="random", pruner="none", run_dir=run, config_path=tiny / "ppo.yml",
                  search_path=tiny / "search.yml", log=lambda _: None)
    assert again["states"] == {"COMPLETE": 3}


def run_two_workers(tiny, storage, n_trials=4):
    name = f"two-{uuid.uuid4().hex[:8]}"
    procs = [subprocess.Popen(sweep_args(tiny, tiny / f"worker{k}", "--n-trials", str(n_trials), "--storage", storage,
                                         "--study-name", name, "--sampler", "random", "--pruner", "none"),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
             for k in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    trials = load_trials(storage, name)
    numbers = [t.number for t in trials]
    assert len(numbers) == len(set(numbers)) and len(trials) >= n_trials
    assert all(t.state.name == "COMPLETE" for t in trials)
    assert len({json.dumps(t.params, sort_keys=True) for t in trials}) == len(trials)  # no draw repeated
    workers = {t.user_attrs["worker"] for t in trials}
    assert len(workers) == 2  # both processes took trials
    folders = sorted(f.name for k in range(2) for f in (tiny / f"worker{k}" / name).glob("trial_*"))
    assert folders == sorted(f"trial_{n:04d}" for n in numbers)  # each trial ran once, in one worker's folder


def test_two_workers_share_a_sqlite_study_without_duplicate_trials(tiny):
    run_two_workers(tiny, f"sqlite:///{tiny / 'shared.db'}")


@pytest.fixture
def postgres_url():
    url = os.environ.get(PG_ENV)
    if url:
        return url
    if os.environ.get("CI"):
        pytest.fail(f"CI must provide a PostgreSQL server: .ci/run starts one and sets {PG_ENV}")
    pytest.skip(f"no PostgreSQL server: set {PG_ENV} to its URL, e.g. {PG_ENV}=$(bash scripts/postgres.sh start)")


def test_two_workers_share_a_postgresql_study_without_duplicate_trials(tiny, postgres_url):
    run_two_workers(tiny, postgres_url)


def test_a_killed_worker_leaves_the_study_usable_and_its_trial_is_retried(tiny):
    storage = f"sqlite:///{tiny / 'study.db'}"
    common = ("--storage", storage, "--sampler", "random", "--pruner", "none", "--heartbeat", "1")
    first = subprocess.Popen(sweep_args(tiny, tiny / "w1", "--n-trials", "3", *common), stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, cwd=ROOT)
    try:
        deadline = time.monotonic() + 300
        running = []
        while not running:  # wait for the worker's first trial to be under way (parameters drawn), then kill it
            assert first.poll() is None and time.monotonic() < deadline
            if (tiny / "study.db").exists():
                try:
                    running = [t for t in load_trials(storage, "ppo-sweep")
                               if t.state.name == "RUNNING" and len(t.params) == 3]
                except Exception:  # the study is still being created
                    running = []
            time.sleep(0.05)
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    killed_at = time.monotonic()
    killed = running[0]
    assert load_trials(storage, "ppo-sweep")[killed.number].state.name == "RUNNING"  # stuck until noticed
    # A heartbeat is stale after 2 s (twice the interval): the second worker must start later than that.
    time.sleep(max(0.0, 2.2 - (time.monotonic() - killed_at)))
    res = subprocess.run(sweep_args(tiny, tiny / "w2", "--n-trials", "3", *common), capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    trials = load_trials(storage, "ppo-sweep")
    assert trials[killed.number].state.name == "FAIL"
    retry = [t for t in trials if t.system_attrs.get("failed_trial") == killed.number]
    assert len(retry) == 1 and retry[0].state.name == "COMPLETE"
    assert retry[0].params == killed.params == trials[killed.number].params
    assert sum(t.state.name == "COMPLETE" for t in trials) == 3
    assert (tiny / "w1" / "ppo-sweep" / f"trial_{killed.number:04d}").is_dir()  # the killed trial's files kept
    rows = list(csv.DictReader(io.StringIO((tiny / "w2" / "ppo-sweep" / "trials.csv").read_text())))
    assert any(r["retry_of"] == str(killed.number) for r in rows)
    best = yaml.safe_load((tiny / "w2" / "ppo-sweep" / "best_config.yml").read_text())
    assert "MRQuarterCar-v0" in best


@pytest.mark.parametrize("url, needle", [("bogus://nowhere", "Can't load plugin"),
                                         ("postgresql://u:secret@127.0.0.1:1/optuna", "Connection refused"),
                                         ("sqlite:////no/such/folder/x.db", "unable to open database")])
def test_a_bad_storage_url_fails_fast_with_a_clear_message(tiny, url, needle):
    start = time.monotonic()
    res = subprocess.run(sweep_args(tiny, tiny / "run", "--storage", url), capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert res.returncode == 2 and "cannot open the study database" in res.stderr and needle in res.stderr
    assert "secret" not in res.stderr  # the password is not echoed
    assert time.monotonic() - start < 60 and not (tiny / "run").exists()


def test_a_worker_with_another_config_cannot_join_the_study(tiny):
    from agents.sweep import SweepError, sweep

    run = tiny / "run"
    sweep("ppo", 1, sampler="random", pruner="none", run_dir=run, config_path=tiny / "ppo.yml",
          search_path=tiny / "search.yml", log=lambda _: None)
    (tiny / "other.yml").write_text(TINY_CONFIG.replace("n_steps: 32", "n_steps: 64"))
    with pytest.raises(SweepError, match="different base_config"):
        sweep("ppo", 2, sampler="random", pruner="none", run_dir=run, config_path=tiny / "other.yml",
              search_path=tiny / "search.yml", log=lambda _: None)
    assert len(load_trials(f"sqlite:///{run / 'study.db'}", "ppo-sweep")) == 1  # nothing ran
