"""Test settings: plots draw off-screen (the Agg backend), so the suite runs without a display."""

import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")
