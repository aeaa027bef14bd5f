"""benchmarks/residual_search.py: the residual policies it searches over."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def residual():
    spec = importlib.util.spec_from_file_location("residual_search", ROOT / "benchmarks" / "residual_search.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_zero_residual_is_the_law_and_each_weight_vector_acts_on_its_own_rows(residual):
    from agents.baselines import make_controller

    law = make_controller("hybrid")
    rng = np.random.default_rng(3)
    obs = rng.normal(0.0, [2.0, 0.01, 0.3, 0.1, 20.0, 0.5], size=(2, 5, 6))
    policies = residual.ResidualPolicies(law, np.zeros(6), np.ones(6), hidden=4, v_max=2.0)
    theta = rng.normal(size=(2, policies.size))
    theta[0, -(2 * 4 + 1) + 4:] = 0.0  # candidate 0: output weights and bias zero, hidden layer anything
    act = policies.act(theta, obs)
    expected_law = np.reshape(law.predict(obs.reshape(10, 6))[0], (2, 5))
    assert np.array_equal(act[0], expected_law[0])
    assert not np.allclose(act[1], expected_law[1]) and np.all((act >= 0.0) & (act <= 2.0))
    # one vector as a controller: the same command as its row of the batch
    single, _ = policies.one(theta[1]).predict(obs[1].astype(np.float32))
    assert single.shape == (5, 1) and np.allclose(single[:, 0], act[1], atol=1e-6)
