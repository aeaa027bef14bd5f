"""Bingham and Herschel-Bulkley models (paper sections 2.1–2.2): no internal state, no hysteresis."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import check_fields
from .base import DamperModel


@dataclass(frozen=True)
class Bingham(DamperModel):
    """Bingham plastic model (Stanway et al.), eq. 2: F − f0 = c0·ẋ + Fy·sgn(ẋ).

    Coulomb friction in parallel with a viscous damper: captures the post-yield force, and so the
    force–displacement loop reasonably, but is rigid before yield: no pre-yield hysteresis in the
    force–velocity plane (section 2.1).
    """

    name = "bingham"
    c0: float = 800000.0  # N·s/m, post-yield plastic damping
    Fy: float = 160000.0  # N, yield (Coulomb) force
    f0: float = -1449.0  # N, seal friction and measurement offset

    def __post_init__(self) -> None:
        check_fields(self, non_negative=("c0", "Fy"))

    def slip_force(self, v):
        """The continuous part c0·ẋ + f0; the Coulomb part is Fy·sgn(ẋ) (:attr:`yield_force`)."""
        return self.c0 * v + self.f0

    @property
    def yield_force(self) -> float:
        return self.Fy

    def force(self, x, v, a, state, voltage=0.0):
        return self.slip_force(v) + self.Fy * np.sign(v)


@dataclass(frozen=True)
class HerschelBulkley(DamperModel):
    """Herschel-Bulkley visco-plastic model, eq. 5: F − f0 = (k·|ẋ|^(1/M) + Fy)·sgn(ẋ).

    The post-yield viscosity is a power law, η_e = k|ẋ|^(1/M − 1) (eq. 4): shear thinning for M > 1,
    thickening for M < 1; M = 1 is exactly Bingham with c0 = k (section 2.2).
    """

    name = "herschel_bulkley"
    k: float = 250000.0  # N·(s/m)^(1/M)
    Fy: float = 160000.0  # N
    f0: float = -1449.0  # N
    M: float = 1.9  # dimensionless flow index

    def __post_init__(self) -> None:
        check_fields(self, positive=("M",), non_negative=("k", "Fy"))

    def equivalent_viscosity(self, v):
        """η_e = k·|ẋ|^(1/M − 1), N·s/m (eq. 4)."""
        return self.k * np.abs(v) ** (1.0 / self.M - 1.0)

    def slip_force(self, v):
        """The continuous part k|ẋ|^(1/M)·sgn(ẋ) + f0; the Coulomb part is Fy·sgn(ẋ)."""
        return self.k * np.abs(v) ** (1.0 / self.M) * np.sign(v) + self.f0

    @property
    def yield_force(self) -> float:
        return self.Fy

    def force(self, x, v, a, state, voltage=0.0):
        return self.slip_force(v) + self.Fy * np.sign(v)
