"""One interface for every damper model: internal states, their rates, and the force.

A model is a frozen dataclass of parameters (SI units, the paper's values as defaults) with:

* ``state_names`` — its internal states (z, y, U, …), possibly none;
* ``initial_state(voltage)`` — at rest at equilibrium;
* ``rates(x, v, state, voltage)`` — d(state)/dt for stroke x, stroke velocity v = ẋ;
* ``force(x, v, a, state, voltage)`` — the damper force; a = ẍ enters only through the mass element,
  F = ``force(x, v, 0, …)`` + ``mass``·a, which lets a car solve its algebraic loop exactly.

Inputs broadcast: x, v, a may be arrays (one value per sample), ``state`` then has a leading axis of
the states. Sign: F > 0 resists extension (F·v > 0 dissipates).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np


@dataclass(frozen=True)
class DamperModel:
    """Base class; see the module docstring for the interface."""

    name: ClassVar[str] = "damper"
    state_names: ClassVar[tuple[str, ...]] = ()
    voltage_dependent: ClassVar[bool] = False
    in_paper: ClassVar[bool] = True  # a model of the paper's section 2 (the comparison of its loops shows those)

    @property
    def mass(self) -> float:
        """m of the mass element (kg), 0 without one."""
        return float(getattr(self, "m", 0.0))

    def initial_state(self, voltage: float = 0.0) -> np.ndarray:
        return np.zeros(len(self.state_names))

    def rates(self, x, v, state, voltage: float = 0.0) -> np.ndarray:
        return np.zeros((0, *np.shape(x)))

    def force(self, x, v, a, state, voltage: float = 0.0):
        raise NotImplementedError

    def z_bound(self) -> float | None:
        """(A/(β+γ))^(1/n) for the Bouc-Wen models (Spencer's convention), else None."""
        return None


def signed_power(z, n: float):
    """|z|^(n−1)·z, written so non-integer n never takes a power of a negative number."""
    return np.abs(z) ** (n - 1.0) * z
