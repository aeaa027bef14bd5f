"""Hysteretic Bingham plastic model (paper section 2.3), with and without the mass element."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import check_fields
from .base import DamperModel


@dataclass(frozen=True)
class HystereticBingham(DamperModel):
    """Eq. 6: F − f0 = c0·ẋ + k0·x + Fy·tanh((ẋ + λ1·x)·λ2).

    The sign function of Bingham replaced by a hysteretic shape function: captures the pre-yield
    hysteresis loop and the force roll-off at low velocity, not the clockwise loops at the velocity
    extremes (stick and inertia). λ1 widens the loop, λ2 steepens its pre-yield slope.
    """

    name = "hysteretic_bingham"
    c0: float = 643230.0  # N·s/m, post-yield damping
    k0: float = 6000.0  # N/m, accumulator gas stiffness
    Fy: float = 180000.0  # N, yield force
    f0: float = -15000.0  # N
    lambda1: float = 0.7  # 1/s, loop width
    lambda2: float = 100.0  # s/m, pre-yield slope

    def __post_init__(self) -> None:
        check_fields(self, non_negative=("c0", "k0", "Fy", "lambda1", "lambda2"))

    def force(self, x, v, a, state, voltage=0.0):
        return (self.c0 * v + self.k0 * x + self.Fy * np.tanh((v + self.lambda1 * x) * self.lambda2) + self.f0
                + self.mass * a)


@dataclass(frozen=True)
class HystereticBinghamMass(HystereticBingham):
    """Eq. 6 plus a mass element m·ẍ (Fig. 6): the fluid's stick and inertia, which add the two
    clockwise loops at the velocity extremes."""

    name = "hysteretic_bingham_mass"
    m: float = 14424.0  # kg, equivalent fluid mass

    def __post_init__(self) -> None:
        super().__post_init__()
        check_fields(self, non_negative=("m",))
