"""Test settings: plots draw off-screen (the Agg backend), so the suite runs without a display; and a
fixture that presses Ctrl-C at a chosen point of a training loop."""

import os
import signal

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def ctrl_c_on_first_call(monkeypatch):
    """``ctrl_c_on_first_call(module, name)``: the first call of ``module.name`` sends this process a
    SIGINT (the user's Ctrl-C) before it runs; later calls run as they are."""

    def install(module, name):
        real, calls = getattr(module, name), []

        def press_once(*args, **kwargs):
            calls.append(1)
            if len(calls) == 1:
                os.kill(os.getpid(), signal.SIGINT)
            return real(*args, **kwargs)

        monkeypatch.setattr(module, name, press_once)

    return install
