"""Figures and CSV exports of roads and simulation results (matplotlib, Agg backend)."""

from __future__ import annotations

import csv
import itertools
from pathlib import Path
from typing import IO

import numpy as np

from .roads import ISO8608_BAND, ISO8608_CLASSES, ISO8608Road, Road, spatial_psd


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    fig.clf()
    pyplot().close(fig)


def write_road_csv(road: Road, t: np.ndarray, fh: IO[str]) -> None:
    """Columns ``t, x_road, v_road`` (s, m, m/s) with a header row, into an open text stream."""
    w = csv.writer(fh)
    w.writerow(("t", "x_road", "v_road"))
    w.writerows(zip(*(np.char.mod("%.10g", c) for c in (t, road.position(t), road.velocity(t))), strict=True))


def plot_road(road: Road, t: np.ndarray, path: Path) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axes[0].plot(t, road.position(t), lw=1.0)
    axes[0].set_ylabel("x_road (m)")
    axes[1].plot(t, road.velocity(t), lw=1.0, color="tab:orange")
    axes[1].set_ylabel("v_road (m/s)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(repr(road) if len(repr(road)) < 90 else type(road).__name__)
    for ax in axes:
        ax.grid(alpha=0.3)
    save_figure(fig, path)


def plot_road_psd(road: ISO8608Road, path: Path) -> None:
    """Welch estimate of the profile's spatial PSD against G_d(n) and the class limits."""
    plt = pyplot()
    n, g = spatial_psd(road)
    lo, hi = ISO8608_BAND
    band = (n >= lo) & (n <= hi)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    ax.loglog(n[band], g[band], lw=1.0, label="generated profile (Welch)")
    nn = np.geomspace(lo, hi, 200)
    ax.loglog(nn, road.psd(nn), "k--", lw=2, label=f"ISO 8608 G_d(n), G_d(n0) = {road.level:.3g} m³")
    levels = list(ISO8608_CLASSES.values())
    for a, b in itertools.pairwise(levels):  # class boundaries: geometric means of neighbours
        ax.loglog(nn, np.sqrt(a * b) * (nn / 0.1) ** -road.waviness, color="0.7", lw=0.6)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("spatial frequency n (cycle/m)")
    ax.set_ylabel("displacement PSD G_d(n) (m³)")
    name = road.road_class if road.gd_n0 is None else "explicit G_d(n0)"
    ax.set_title(f"ISO 8608 road, class {name}, {road.profile_length:.0f} m; grey: class boundaries")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    save_figure(fig, path)


def plot_result(result, path: Path, title: str) -> None:
    """Road, body acceleration, SWS and DTL against time for a :class:`SimulationResult`."""
    plt = pyplot()
    panels = (("x_road", "road (m)"), ("a_body", "body accel. (m/s²)"), ("sws", "SWS (m)"), ("dtl", "DTL (N)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 8), sharex=True)
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(result.t, getattr(result, key), lw=1.0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    save_figure(fig, path)
