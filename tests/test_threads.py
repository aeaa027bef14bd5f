"""BLAS on one thread inside the solvers' calls, and as it was outside them."""

import numpy as np
from threadpoolctl import ThreadpoolController

from mr_suspension_env import threads


def _blas_threads() -> list[int]:
    return [lib["num_threads"] for lib in ThreadpoolController().select(user_api="blas").info()]


def test_one_blas_thread_limits_every_blas_inside_and_restores_the_counts_after(monkeypatch):
    with ThreadpoolController().limit(limits=2, user_api="blas"):  # two outside, on any machine
        before = _blas_threads()
        assert before == [2] * len(before) and before, "numpy's BLAS is loaded"
        with threads.one_blas_thread():
            assert _blas_threads() == [1] * len(before)
        assert _blas_threads() == before
        monkeypatch.setattr(threads, "BLAS_THREADS", None)  # the benchmark's "before": BLAS left alone
        with threads.one_blas_thread():
            assert _blas_threads() == before


def test_the_mpc_and_the_fits_solve_on_one_blas_thread(monkeypatch):
    """The solver calls themselves run inside the limit (a spy on scipy's entry points)."""
    from scipy import optimize

    from agents.oracle import ReturnModel, scenario_config
    from mr_suspension_env.identify import fitting
    from mr_suspension_env.identify.records import load_sine_test, shipped_records

    seen = []
    real_minimize, real_lsq = optimize.minimize, fitting.least_squares

    def spy(real):
        def call(*args, **kwargs):
            seen.append(_blas_threads())
            return real(*args, **kwargs)
        return call

    monkeypatch.setattr(optimize, "minimize", spy(real_minimize))
    monkeypatch.setattr(fitting, "least_squares", spy(real_lsq))
    model = ReturnModel(scenario_config(None, "v0", 0.05))
    record = [load_sine_test(p) for p in shipped_records() if p.stem == "5mm3Hz1A"]
    with ThreadpoolController().limit(limits=2, user_api="blas"):  # two outside, on any machine
        model.ascend(np.zeros(7), np.zeros(2 * model.m * 5 + 1), np.zeros(5), None, {"maxiter": 2})
        fitting.fit("bingham", record, starts=1, max_nfev=5)
        outside = _blas_threads()
    assert outside == [2] * len(outside)
    assert seen == [[1] * len(outside)] * 2
