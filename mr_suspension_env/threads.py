"""BLAS and LAPACK on one thread for the package's small linear algebra.

numpy's and scipy's OpenBLAS start a thread per core and use them even for the tiny problems here: the
L-BFGS-B updates of a 25-command plan, the eigenvectors of a 26 × 26 moment, the least-squares steps of
a damper fit. When the cores are busy (numba's kernel threads, a training run, a second job) the
calling thread waits on a descheduled helper, and such calls take milliseconds instead of
microseconds. So the planners and the fits make their solver calls inside :func:`one_blas_thread`
(threadpoolctl; ~40 µs to enter and leave): the same plans bit for bit, in a fraction of the time
(``benchmarks/bench_planner.py``), and fits that no longer depend on the machine's core count.
"""

from __future__ import annotations

import contextlib
from typing import Any

from threadpoolctl import ThreadpoolController

BLAS_THREADS: int | None = 1  # the threads inside one_blas_thread; None leaves BLAS alone (the benchmark's "before")
_controller: ThreadpoolController | None = None


def one_blas_thread() -> Any:
    """A context manager under which every loaded BLAS/LAPACK runs on ``BLAS_THREADS`` threads; the
    thread counts before it are restored on leaving."""
    global _controller
    if BLAS_THREADS is None:
        return contextlib.nullcontext()
    if _controller is None:  # found once: the libraries numpy and scipy loaded
        _controller = ThreadpoolController()
    return _controller.limit(limits=BLAS_THREADS, user_api="blas")
