"""Frequency response of the quarter car from sine excitation (any damper; the MR one is nonlinear, so
its "transmissibility" is the gain of the fundamental and depends on the amplitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import VehicleParams
from .quarter_car import QuarterCar
from .roads import HarmonicRoad
from .simulate import simulate


@dataclass(frozen=True)
class FrequencyResponse:
    """Gains of the fundamental per metre of road amplitude at each frequency."""

    frequency: np.ndarray  # Hz
    body_acceleration: np.ndarray  # |a_B| / |x_r|, (m/s²)/m
    sws: np.ndarray  # |SWS| / |x_r|, m/m
    dtl: np.ndarray  # |DTL| / |x_r|, N/m
    amplitude: float  # m, road amplitude used


def passive_transfer(frequency: np.ndarray, vehicle: VehicleParams, damping: float) -> dict[str, np.ndarray]:
    """Analytic gains of the linear (passive) quarter car, eqs. 20, 21 and 29, for x_r = e^(jωt)."""
    w = 2 * np.pi * np.asarray(frequency, dtype=float)
    mb, mw, ks, kt, c = vehicle.body_mass, vehicle.wheel_mass, vehicle.spring_stiffness, vehicle.tire_stiffness, damping
    s = 1j * w
    # [mb s² + c s + ks, −(c s + ks); −(c s + ks), mw s² + c s + ks + kt] · [xb, xw] = [0, kt]
    a11, a12, a22 = mb * s**2 + c * s + ks, -(c * s + ks), mw * s**2 + c * s + ks + kt
    det = a11 * a22 - a12 * a12
    xb, xw = -a12 * kt / det, a11 * kt / det
    return {"body_acceleration": np.abs(s**2 * xb), "sws": np.abs(xb - xw), "dtl": np.abs(kt * (1 - xw))}


def _fundamental(x: np.ndarray, t: np.ndarray, f: float) -> float:
    """Amplitude of the component at f (x spans a whole number of periods)."""
    return float(2.0 * abs(np.mean(x * np.exp(-2j * np.pi * f * t))))


def frequency_response(
    car: QuarterCar | None = None,
    voltage: float = 0.0,
    frequencies: np.ndarray | None = None,
    amplitude: float = 0.01,
    settle: float = 8.0,
    cycles: int = 10,
    dt: float = 0.0005,
) -> FrequencyResponse:
    """Estimate gains over ``frequencies`` (default 40 log-spaced from 0.5 to 20 Hz) by simulating a sine
    road of ``amplitude`` for ``settle`` s, then reading the fundamental over ``cycles`` whole periods."""
    car = car if car is not None else QuarterCar()
    f = np.geomspace(0.5, 20.0, 40) if frequencies is None else np.asarray(frequencies, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or (f <= 0).any():
        raise ValueError(f"frequencies must be positive finite values, got {frequencies!r}")
    if not (math.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"amplitude must be a positive road amplitude in m, got {amplitude!r}")
    gains: dict[str, list[float]] = {"body_acceleration": [], "sws": [], "dtl": []}
    for fi in f:
        periods = math.ceil(settle * fi) + cycles
        n_per = max(1, round(1.0 / (fi * dt)))  # samples per period, so the analysis spans whole periods
        step = 1.0 / (fi * n_per)
        r = simulate(HarmonicRoad(amplitude, fi), car, voltage, periods * n_per * step, step)
        last = slice(len(r.t) - 1 - cycles * n_per, len(r.t) - 1)
        for key, series in (("body_acceleration", r.a_body), ("sws", r.sws), ("dtl", r.dtl)):
            gains[key].append(_fundamental(series[last], r.t[last], fi) / amplitude)
    return FrequencyResponse(f, *(np.asarray(gains[k]) for k in ("body_acceleration", "sws", "dtl")), amplitude)


def plot_response(responses: dict[str, FrequencyResponse], path, vehicle: VehicleParams | None = None,
                  passive_damping: float | None = None) -> None:
    """Gains against frequency, one line per labelled response, with the analytic passive line if asked."""
    from .plots import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    keys = (("body_acceleration", "|a_B| / |x_r| ((m/s²)/m)"), ("sws", "|SWS| / |x_r|"), ("dtl", "|DTL| / |x_r| (N/m)"))
    for label, resp in responses.items():
        for ax, (key, _) in zip(axes, keys, strict=True):
            ax.loglog(resp.frequency, getattr(resp, key), "o-", ms=3, lw=1, label=label)
    if vehicle is not None and passive_damping is not None:
        ff = np.geomspace(min(r.frequency.min() for r in responses.values()),
                          max(r.frequency.max() for r in responses.values()), 300)
        analytic = passive_transfer(ff, vehicle, passive_damping)
        for ax, (key, _) in zip(axes, keys, strict=True):
            ax.loglog(ff, analytic[key], "k--", lw=1, label="passive, analytic")
    for ax, (_, ylabel) in zip(axes, keys, strict=True):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend()
    axes[0].set_title("Quarter-car frequency response (gain of the fundamental)")
    axes[-1].set_xlabel("frequency (Hz)")
    save_figure(fig, path)
