"""The package works when installed from its wheel, not only from the source tree: a wheel built from a
copy of the repository, installed into a fresh venv and run from another folder, finds the tuned
baseline values, the training configs and the evaluation suite that configs/ holds."""

import json
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".git", ".venv", "runs", "out", "build", "dist", "*.egg-info", "__pycache__",
                              ".pytest_cache", ".ruff_cache", ".hypothesis")
CHECK = """
import json
from pathlib import Path
import mr_suspension_env, agents
from agents.baselines import make_controller
from agents.evaluation import load_suite
from agents.training import load_hyperparameters
from mr_suspension_env.identify import MEASURED_FIT
assert MEASURED_FIT.is_file(), MEASURED_FIT
print(json.dumps({"package": mr_suspension_env.__file__, "agents": agents.__file__,
                  "hybrid": make_controller("hybrid").values, "ppo": load_hyperparameters("ppo"),
                  "scenarios": sorted(load_suite().scenarios)}, default=str))
"""


def test_the_installed_wheel_finds_its_configs(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=SKIP)
    wheels = tmp_path / "wheels"
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                          str(wheels), str(src)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    (wheel,) = wheels.glob("mr_suspension_env-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    # the dependencies come from this venv's site-packages, listed in a .pth: the .pth files there (this
    # checkout's editable install among them) are not read, so only the wheel provides the package
    site = Path(subprocess.check_output([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                        text=True).strip())
    (site / "deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    res = subprocess.run([py, "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    res = subprocess.run([py, "-c", CHECK], capture_output=True, text=True, timeout=300, cwd=elsewhere)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    assert got["package"].startswith(str(site)) and got["agents"].startswith(str(site))
    tuned = yaml.safe_load((ROOT / "configs" / "baselines.yml").read_text())["controllers"]["hybrid"]["params"]
    assert got["hybrid"] == tuned  # the tuned law, not its defaults
    from agents.training import load_hyperparameters

    assert got["ppo"] == json.loads(json.dumps(load_hyperparameters("ppo"), default=str))  # train.py's default
    eval_suite = yaml.safe_load((ROOT / "configs" / "eval.yml").read_text())
    assert got["scenarios"] == sorted(eval_suite["scenarios"])
