"""Damper loops under prescribed sinusoidal displacement (the paper's Figs. 2–16)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .base import DamperModel


@dataclass(frozen=True)
class Loop:
    """Samples over every cycle of x = A·sin(2πft); ``last`` selects the final (steady) cycle."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    states: np.ndarray  # (n_states, n_samples)
    points_per_cycle: int

    @property
    def last(self) -> slice:
        return slice(len(self.t) - self.points_per_cycle - 1, len(self.t))

    def energy_per_cycle(self) -> float:
        """∮F dx over the last cycle, J (positive: the damper dissipates)."""
        s = self.last
        return float(np.trapezoid(self.force[s] * self.v[s], self.t[s]))

    def peak_force(self) -> float:
        return float(np.max(np.abs(self.force[self.last])))

    def force_at_zero_velocity(self) -> tuple[float, float]:
        """Force where the last cycle's velocity changes sign: (at x = +A, at x = −A), N."""
        s = self.last
        v, f, x = self.v[s], self.force[s], self.x[s]
        idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]
        top = [0.5 * (f[i] + f[i + 1]) for i in idx if x[i] > 0]
        bottom = [0.5 * (f[i] + f[i + 1]) for i in idx if x[i] < 0]
        return (float(np.mean(top)) if top else math.nan, float(np.mean(bottom)) if bottom else math.nan)


def sine_loop(
    model: DamperModel,
    amplitude: float = 0.02,
    frequency: float = 1.0,
    voltage: float = 0.0,
    cycles: int = 3,
    points_per_cycle: int = 1000,
) -> Loop:
    """Drive ``model`` with x = amplitude·sin(2π·frequency·t) for ``cycles`` periods from rest.

    Internal states are integrated by ``solve_ivp`` (LSODA, which switches to a stiff method where the
    Bouc-Wen equation needs it; rtol 1e-8) on the sample grid.
    """
    for name, value in (("amplitude", amplitude), ("frequency", frequency)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not (isinstance(cycles, int) and cycles >= 1):
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    if not math.isfinite(voltage) or voltage < 0:
        raise ValueError(f"voltage must be a finite non-negative number, got {voltage!r}")
    w = 2 * math.pi * frequency
    t = np.linspace(0.0, cycles / frequency, cycles * points_per_cycle + 1)
    x, v, a = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t), -amplitude * w * w * np.sin(w * t)
    s0 = model.initial_state(voltage)
    if s0.size:

        def rhs(tt, s):
            return model.rates(amplitude * math.sin(w * tt), amplitude * w * math.cos(w * tt), s, voltage)

        zb = model.z_bound() or 1.0
        sol = solve_ivp(rhs, (0.0, t[-1]), s0, method="LSODA", t_eval=t, rtol=1e-8, atol=1e-10 * max(zb, amplitude),
                        max_step=0.25 / (frequency * 50))
        if not sol.success:
            raise RuntimeError(f"{model.name}: the loop integration failed: {sol.message}")
        states = sol.y
    else:
        states = np.zeros((0, t.size))
    force = model.force(x, v, a, states, voltage)
    if not np.all(np.isfinite(force)):
        raise FloatingPointError(f"{model.name} returned a non-finite force on this excitation")
    return Loop(t, x, v, a, np.asarray(force, dtype=float), states, points_per_cycle)


def plot_loop(loops: dict[str, Loop], path, title: str) -> None:
    """Force against displacement and against velocity, last cycle, one line per labelled loop."""
    from ..plots import pyplot, save_figure

    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for label, lp in loops.items():
        s = lp.last
        ax1.plot(1e3 * lp.x[s], 1e-3 * lp.force[s], lw=1.3, label=label)
        ax2.plot(lp.v[s], 1e-3 * lp.force[s], lw=1.3, label=label)
    ax1.set_xlabel("displacement (mm)")
    ax2.set_xlabel("velocity (m/s)")
    for ax in (ax1, ax2):
        ax.set_ylabel("force (kN)")
        ax.grid(alpha=0.3)
    ax1.set_title("(a) force vs displacement")
    ax2.set_title("(b) force vs velocity")
    if len(loops) > 1:
        ax2.legend(fontsize=8)
    fig.suptitle(title)
    save_figure(fig, path)
