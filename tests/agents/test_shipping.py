"""Shipping trained agents (agents.shipping), learning curves of seed sets, and the report's headline."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
TINY = {"n_timesteps": 300, "n_envs": 3, "eval_episodes": 2, "expert": {"horizon": 4, "maxiter": 2}, "epochs": 20,
        "batch_size": 50, "policy_kwargs": {"net_arch": [8]}, "env_config": {"episode_duration": 0.5}}


def run(*args, script="train.py"):
    cmd = [sys.executable, str(ROOT / script), *args] if script else [sys.executable, *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def seed_set(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ship")
    (tmp / "dagger.yml").write_text(yaml.safe_dump({"MRQuarterCarPreview-v0": TINY}))
    res = run("--no-progress", "--algo", "dagger", "--env-id", "MRQuarterCarPreview-v0", "--config",
              str(tmp / "dagger.yml"), "--seeds", "0", "1", "--run-dir", str(tmp / "set"))
    assert res.returncode == 0, res.stderr
    return tmp / "set"


def test_shipping_copies_the_best_member_and_it_reproduces_its_validation_return(seed_set, tmp_path):
    from agents.shipping import validation_return

    models = tmp_path / "models"
    res = run("-m", "agents.shipping", str(seed_set), "--name", "dagger_preview", "--models", str(models), script=None)
    assert res.returncode == 0, res.stderr
    members = {s: json.loads((seed_set / f"seed_{s}" / "run_info.json").read_text()) for s in (0, 1)}
    best_seed = max(members, key=lambda s: members[s]["best_validation_return"])
    dest = models / "dagger_preview"
    info = json.loads((dest / "run_info.json").read_text())
    assert info["seed"] == best_seed and info["shipped"]["from"] == str(seed_set / f"seed_{best_seed}")
    assert info["shipped"]["validation_return"] == pytest.approx(members[best_seed]["best_validation_return"],
                                                                 rel=1e-9)
    assert validation_return(dest) == pytest.approx(info["best_validation_return"], rel=1e-9)
    assert sorted(p.name for p in dest.iterdir()) == ["best_model.zip", "best_vecnormalize.pkl", "config.yml",
                                                      "run_info.json"]
    link = models / "best_MRQuarterCarPreview-v0"
    assert link.is_symlink() and link.resolve() == dest.resolve()
    index = (models / "README.md").read_text()
    assert "| `dagger_preview` | dagger | MRQuarterCarPreview-v0 |" in index
    # the optimiser's moments are not shipped: the file is smaller than the run's own
    source = seed_set / f"seed_{best_seed}" / "best_model.zip"
    assert (dest / "best_model.zip").stat().st_size <= source.stat().st_size
    # nothing is replaced without --force, and an old run without best_vecnormalize.pkl is refused
    before = (dest / "run_info.json").read_text()
    res = run("-m", "agents.shipping", str(seed_set), "--name", "dagger_preview", "--models", str(models), script=None)
    assert res.returncode == 2 and "exists; pass --force" in res.stderr
    assert (dest / "run_info.json").read_text() == before
    old = tmp_path / "old"
    old.mkdir()
    for f in ("best_model.zip", "config.yml", "run_info.json"):
        (old / f).write_bytes((dest / f).read_bytes())
    res = run("-m", "agents.shipping", str(old), "--name", "old", "--models", str(models), script=None)
    assert res.returncode == 2 and "best_vecnormalize.pkl" in res.stderr and not (models / "old").exists()


def test_the_learning_curves_of_a_seed_set(seed_set, tmp_path):
    from agents.learning_curves import curve_table, plot_learning_curves, seed_set_curve

    steps, returns = seed_set_curve(seed_set)
    assert steps.tolist() == [150, 300] and returns.shape == (2, 2)  # 2 seeds × 2 rounds of 3 × 50 steps
    refs = {"passive": -50.0, "constant": -45.0, "hybrid": -40.0}
    plot_learning_curves({"dagger": seed_set}, tmp_path / "c.png", refs)
    assert (tmp_path / "c.png").stat().st_size > 10_000
    table = curve_table({"dagger": seed_set}, refs)
    assert "| dagger | MRQuarterCarPreview-v0 | 2 |" in table and "hybrid (tuned) -40" in table
    with pytest.raises(ValueError, match="neither a seed set"):
        seed_set_curve(tmp_path)
    # one run folder is a set of one; the CLI's table is stamped with its own command
    one = seed_set / "seed_1"
    steps, returns = seed_set_curve(one)
    assert steps.tolist() == [150, 300] and returns.shape == (1, 2)
    res = run("-m", "agents.learning_curves", f"set={seed_set}", f"one={one}", "--out", str(tmp_path / "d.png"),
              "--table", str(tmp_path / "t.md"), script=None)
    assert res.returncode == 0, res.stderr
    lines = (tmp_path / "t.md").read_text().splitlines()
    assert lines[0].startswith("_Made by `.venv/bin/python -m agents.learning_curves set=") and lines[0].endswith("_")
    best = json.loads((one / "run_info.json").read_text())["best_validation_return"]
    assert any(line.startswith("| one | MRQuarterCarPreview-v0 | 1 |") and f"**{best:.0f}** |" in line
               for line in lines)


def _rows(policy, values, train_seeds=None):
    from agents.report import REPORT_METRICS

    costs = {m: 0.0 for m, _, _ in REPORT_METRICS if m != "return"}
    rows = []
    for k, v in enumerate(values):
        for sc in ("iso-C-20", "iso-D-20"):
            rows.append({"policy": policy, "scenario": sc, "seed": 9001 + k % 2, "return": v,
                         "train_seed": None if train_seeds is None else train_seeds[k], **costs})
    return rows


@pytest.mark.parametrize(("learned", "verdict"), [
    ([-90.0, -91.0, -89.0, -90.5, -89.5], "better than the law, the interval excluding a tie"),
    ([-80.0, -120.0, -95.0, -105.0, -100.0], "level with the law within the interval"),
])
def test_the_headline_sets_the_best_learned_policy_against_the_best_law(learned, verdict):
    from agents.report import headline_lines

    rows = _rows("hybrid", [-100.0, -100.0]) + _rows("passive", [-130.0, -130.0])
    rows += _rows("ppo:set", learned, [0, 1, 2, 3, 4]) + _rows("ppo:weak", [-200.0] * 2)
    text = "\n".join(headline_lines(rows, ["passive", "hybrid", "ppo:set", "ppo:weak"], ["iso-C-20", "iso-D-20"]))
    assert "`ppo:set` (the best learned policy" in text and "against `hybrid`" in text
    assert f"5 training seeds: {verdict}." in text
    change = 100 * (np.mean(learned) + 100.0) / 100.0
    assert f"**{change:+.1f} ±" in text and "the oracle" not in text
    # with the oracle: the share of the law-to-oracle gap the learned policy closes
    rows += _rows("oracle", [-50.0, -50.0])
    text = "\n".join(headline_lines(rows, ["passive", "hybrid", "ppo:set", "oracle"], ["iso-C-20", "iso-D-20"]))
    share = 100 * (np.mean(learned) + 100.0) / 50.0
    assert f"(-100 to -50) it closes **{share:.1f} ±" in text
    assert "`ppo:set`" in text and "against `hybrid`" in text  # the oracle is neither learned nor a law


def test_make_controller_loads_a_run_folder_as_the_trained_agent(seed_set):
    from agents.baselines import make_controller
    from agents.policies import TrainedPolicy, load_trained

    folder = seed_set / "seed_0"
    agent = make_controller(str(folder))
    assert isinstance(agent, TrainedPolicy) and agent.observation_config == load_trained(folder).observation_config
    with pytest.raises(ValueError, match="takes no law parameters"):
        make_controller(str(folder), c_sky=1.0)
    with pytest.raises(ValueError, match="unknown controller 'no-such-law'"):
        make_controller("no-such-law")
