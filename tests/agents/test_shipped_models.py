"""The trained agents shipped in models/: each loads as evaluate.py and make_controller load it, is small,
and reproduces the validation return it records."""

import json
from pathlib import Path

import pytest

MODELS = Path(__file__).resolve().parents[2] / "models"
SHIPPED = sorted(p.parent.name for p in MODELS.glob("*/run_info.json") if not p.parent.is_symlink())


def test_the_repository_ships_a_model_for_each_task_it_benchmarks_learning_on():
    from agents.policies import has_model

    assert (MODELS / "README.md").is_file()
    for task in ("MRQuarterCar-v0", "MRQuarterCarPreview-v0", "MRQuarterCarPreview-v1", "MRHalfCar-v0",
                 "MRFullCar-v0"):
        link = MODELS / f"best_{task}"
        assert link.is_symlink() and has_model(link), task
        assert json.loads((link / "run_info.json").read_text())["env_id"] == task
    index = (MODELS / "README.md").read_text()
    assert all(f"| `{name}` |" in index for name in SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_a_shipped_model_reproduces_its_recorded_validation_return(name):
    from agents.shipping import validation_return

    folder = MODELS / name
    info = json.loads((folder / "run_info.json").read_text())
    assert sum(f.stat().st_size for f in folder.iterdir()) < 600_000  # a few hundred KB
    assert {"seed", "num_timesteps", "env_id", "packages", "best_validation_return"} <= set(info)
    # float32 networks: another CPU's kernels may round differently, so not bit for bit
    assert validation_return(folder) == pytest.approx(info["shipped"]["validation_return"], rel=1e-5)
    assert info["shipped"]["validation_return"] == pytest.approx(info["best_validation_return"], rel=1e-6)


@pytest.mark.parametrize("task", ["MRQuarterCar-v0", "MRQuarterCarPreview-v0", "MRQuarterCarPreview-v1"])
def test_make_controller_loads_a_shipped_model(task):
    import numpy as np

    from agents.baselines import make_controller

    c = make_controller(str(MODELS / f"best_{task}"))
    dim = 31 if "Preview" in task else 6
    action, _ = c.predict(np.zeros((3, dim), np.float32))
    assert action.shape == (3, 1) and np.all((action >= 0) & (action <= 2))
    assert c.observation_config.get("preview_steps", 0) == (25 if "Preview" in task else 0)


@pytest.mark.parametrize("task,dampers", [("MRHalfCar-v0", 2), ("MRFullCar-v0", 4)])
def test_make_controller_loads_a_shipped_multi_corner_model(task, dampers):
    import numpy as np

    from agents.baselines import make_controller

    c = make_controller(str(MODELS / f"best_{task}"))
    action, _ = c.predict(np.zeros((3, 6 * dampers), np.float32))
    assert action.shape == (3, dampers) and np.all((action >= 0) & (action <= 2))
