"""No leaked files, database connections or envs: a tiny train (done, interrupted and failing), a tiny
sweep and a tiny evaluation, each run in this process with every ResourceWarning recorded and the
garbage collected afterwards, must leave none behind."""

import gc
import warnings
from contextlib import contextmanager

import pytest
import yaml

from agents.evaluation import DEFAULT_SUITE, evaluate
from agents.sweep import sweep
from agents.training import ConfigError, load_hyperparameters, train

TINY = {"n_timesteps": 256, "n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1, "eval_freq": 128,
        "eval_episodes": 2, "checkpoint_freq": 128, "policy_kwargs": {"net_arch": [8]}}


@contextmanager
def no_leaks():
    """Record every ResourceWarning, including those raised in ``__del__`` during the final collection."""
    gc.collect()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ResourceWarning)
        yield
        gc.collect()
    leaks = [str(w.message) for w in caught if issubclass(w.category, ResourceWarning)]
    assert not leaks, leaks


def tiny_hp():
    return {**load_hyperparameters("ppo"), **TINY}


def test_training_closes_everything_when_done_interrupted_or_failing(tmp_path):
    with no_leaks():
        train("ppo", hyperparameters=tiny_hp(), run_dir=tmp_path / "done", progress_bar=False)

    def interrupt(step, mean_return):
        raise KeyboardInterrupt

    with no_leaks():
        s = train("ppo", hyperparameters=tiny_hp(), run_dir=tmp_path / "ctrl-c", progress_bar=False,
                  after_eval=interrupt)
    assert s["interrupted"]

    def broken(step, mean_return):
        raise RuntimeError("boom")

    with no_leaks(), pytest.raises(RuntimeError, match="boom"):
        train("ppo", hyperparameters=tiny_hp(), run_dir=tmp_path / "error", progress_bar=False, after_eval=broken)
    with no_leaks(), pytest.raises(ConfigError, match="batch_size"):  # SB3 refuses it while building the model
        train("ppo", hyperparameters={**tiny_hp(), "batch_size": 1}, run_dir=tmp_path / "bad", progress_bar=False)
    assert not (tmp_path / "bad").exists()  # a failed start leaves no folder that blocks the next run


def test_a_sweep_closes_its_trials_and_its_database(tmp_path):
    (tmp_path / "ppo.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": tiny_hp()}))
    (tmp_path / "search.yml").write_text(yaml.safe_dump({"MRQuarterCar-v0": {
        "trial": {"n_timesteps": 256, "eval_freq": 128},
        "median_pruner": {"n_startup_trials": 0, "n_warmup_steps": 0},
        "params": {"n_epochs": {"choices": [1, 2]}}}}))
    with no_leaks():
        s = sweep("ppo", 2, run_dir=tmp_path / "sweep", config_path=tmp_path / "ppo.yml",
                  search_path=tmp_path / "search.yml", log=lambda *_: None)
    assert sum(s["states"].values()) == 2


def test_an_evaluation_closes_its_envs(tmp_path):
    with no_leaks():
        evaluate(["passive", "skyhook"], DEFAULT_SUITE, 1, tmp_path / "out", scenarios=["iso-C-20"],
                 progress=False)
    assert (tmp_path / "out" / "report.md").exists()
