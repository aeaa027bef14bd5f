"""Bouc-Wen family (paper sections 2.4–2.7). Spencer's convention: γ multiplies |ṙ|·z|z|^(n−1),
β multiplies ṙ·|z|^n, so z stays within (A/(β+γ))^(1/n) (A is the paper's δ)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..checks import check_fields
from ..params import MRDamperParams, check_bounded_hysteresis
from .base import DamperModel, signed_power


def bouc_wen_rate(z, r, A: float, beta: float, gamma: float, n: float):
    """ż = −γ|r|·z|z|^(n−1) − β·r·|z|^n + A·r for the relative velocity r (eqs. 9, 12, 24)."""
    return -gamma * np.abs(r) * signed_power(z, n) - beta * r * np.abs(z) ** n + A * r


@dataclass(frozen=True)
class BoucWen(DamperModel):
    """Eqs. 8–9: F − f0 = c0·ẋ + k0·x + α·z, ż = −γ|ẋ|z|z|^(n−1) − βẋ|z|^n + δẋ (Spencer et al.).

    Captures the force–displacement loop; in the force–velocity plane it misses the roll-off at low
    velocity and the clockwise loops at the velocity extremes (section 2.4).
    """

    name = "bouc_wen"
    state_names = ("z",)
    c0: float = 643230.0  # N·s/m, viscous damping
    k0: float = 279.14  # N/m, accumulator and fluid compressibility
    alpha: float = 472710.0  # N/m, weight of the hysteretic displacement z
    gamma: float = 5100.7  # 1/m^n
    beta: float = 150.0  # 1/m^n
    n: float = 2.2021  # dimensionless
    f0: float = -1449.3  # N
    A: float = 550.57  # dimensionless (the paper's δ)

    def __post_init__(self) -> None:
        check_fields(self, positive=("n", "A"), non_negative=("c0", "k0", "alpha"))
        check_bounded_hysteresis(self)

    def z_bound(self) -> float:
        return (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    def rates(self, x, v, state, voltage=0.0):
        return np.array([bouc_wen_rate(state[0], v, self.A, self.beta, self.gamma, self.n)])

    def force(self, x, v, a, state, voltage=0.0):
        return self.c0 * v + self.k0 * x + self.alpha * state[0] + self.f0 + self.mass * a


@dataclass(frozen=True)
class BoucWenMass(BoucWen):
    """Eq. 10 (the text's m·ẋ is m·ẍ): Bouc-Wen plus a mass element, for the clockwise loops at the
    velocity extremes; still no roll-off at low velocity (section 2.5)."""

    name = "bouc_wen_mass"
    m: float = 14424.0  # kg

    def __post_init__(self) -> None:
        super().__post_init__()
        check_fields(self, non_negative=("m",))


@dataclass(frozen=True)
class ModifiedBoucWen(DamperModel):
    """Spencer's modified Bouc-Wen model, eqs. 11–13 (section 2.6 parameter set):

        ẏ = [α·z + c0·ẋ + k0·(x − y)]/(c0 + c1),   ż from eq. 12 with r = ẋ − ẏ,
        F = c1·ẏ + k1·x + f0     (eq. 13's k1·(x − x0), with the offset −k1·x0 lumped into f0).

    The dashpot c1 produces the roll-off at low velocity; k0 sets the stiffness at high velocity.
    """

    name = "modified_bouc_wen"
    state_names = ("y", "z")
    c0: float = 533100.0  # N·s/m, viscous damping at large velocities
    k0: float = 15.9152  # N/m, stiffness at large velocities
    alpha: float = 271790.0  # N/m
    gamma: float = 4429.6  # 1/m^n
    beta: float = 8446.5  # 1/m^n
    n: float = 6.6862
    f0: float = -1251.0  # N
    A: float = 841.41  # the paper's δ
    k1: float = 64.0617  # N/m, accumulator stiffness
    c1: float = 28566000.0  # N·s/m, low-velocity roll-off dashpot

    def __post_init__(self) -> None:
        check_fields(self, positive=("n", "A", "c1"), non_negative=("c0", "k0", "alpha", "k1"))
        check_bounded_hysteresis(self)

    def z_bound(self) -> float:
        return (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    def _coefficients(self, state, voltage):
        return self.alpha, self.c0, self.c1

    def _ydot(self, x, v, state, voltage):
        alpha, c0, c1 = self._coefficients(state, voltage)
        return (alpha * state[1] + c0 * v + self.k0 * (x - state[0])) / (c0 + c1)

    def rates(self, x, v, state, voltage=0.0):
        yd = self._ydot(x, v, state, voltage)
        return np.array([yd, bouc_wen_rate(state[1], v - yd, self.A, self.beta, self.gamma, self.n)])

    def force(self, x, v, a, state, voltage=0.0):
        _, _, c1 = self._coefficients(state, voltage)
        return c1 * self._ydot(x, v, state, voltage) + self.k1 * x + self.f0 + self.mass * a


@dataclass(frozen=True)
class ModifiedBoucWenFriction(ModifiedBoucWen):
    """Modified Bouc-Wen plus a smoothed Coulomb friction, F += f_s·tanh(ẋ/v_s): not in the paper.

    Measured dampers (the shipped sine tests) build force at stroke velocities below ~15 mm/s faster
    than the c1 roll-off does, which the fast tests set: a force that saturates over a few mm/s, as seal
    friction does (the hyperbolic-tangent term of Kwok et al.'s MR damper model, 2006). With f_s = 0
    (the default, the section 2.6 set) it is :class:`ModifiedBoucWen`. README "Does a fit predict a
    motion it did not see?" shows what the term buys on left-out motions.
    """

    name = "modified_bouc_wen_friction"
    in_paper = False
    f_s: float = 0.0  # N, friction force at high stroke velocity
    v_s: float = 0.01  # m/s, stroke velocity over which the friction builds (tanh's scale)

    def __post_init__(self) -> None:
        super().__post_init__()
        check_fields(self, positive=("v_s",), non_negative=("f_s",))

    def force(self, x, v, a, state, voltage=0.0):
        return super().force(x, v, a, state, voltage) + self.f_s * np.tanh(np.asarray(v) / self.v_s)


@dataclass(frozen=True)
class ModifiedBoucWenMass(ModifiedBoucWen):
    """Modified Bouc-Wen plus a mass element (m = 14929 kg, Fig. 14): the clockwise loops too."""

    name = "modified_bouc_wen_mass"
    m: float = 14929.0  # kg

    def __post_init__(self) -> None:
        super().__post_init__()
        check_fields(self, non_negative=("m",))


@dataclass(frozen=True)
class ModifiedBoucWenVoltage(DamperModel):
    """The voltage-dependent modified Bouc-Wen model, eqs. 14–17 (and 22–28), with Table 1's
    RD-1005-1 parameters (the quarter car's damper): α, c0, c1 affine in the filtered voltage U,
    U̇ = −σ(U − v). F = c1·ẏ + k1·(x − x0). States y, z, U."""

    name = "modified_bouc_wen_voltage"
    state_names = ("y", "z", "U")
    voltage_dependent = True
    params: MRDamperParams = field(default_factory=MRDamperParams)

    def __post_init__(self) -> None:
        if not isinstance(self.params, MRDamperParams):
            raise ValueError(f"params must be MRDamperParams, got {type(self.params).__name__}")

    def initial_state(self, voltage: float = 0.0) -> np.ndarray:
        return np.array([0.0, 0.0, voltage])

    def z_bound(self) -> float:
        return self.params.z_max

    def _ydot(self, x, v, state):
        d, u = self.params, state[2]
        c0, c1 = d.c0(u), d.c1(u)
        return (d.alpha(u) * state[1] + c0 * v + d.k0 * (x - state[0])) / (c0 + c1)

    def rates(self, x, v, state, voltage=0.0):
        d = self.params
        yd = self._ydot(x, v, state)
        zd = bouc_wen_rate(state[1], v - yd, d.A, d.beta, d.gamma, d.n)
        return np.array([yd, zd, -d.sigma * (state[2] - voltage)])

    def force(self, x, v, a, state, voltage=0.0):
        d = self.params
        return d.c1(state[2]) * self._ydot(x, v, state) + d.k1 * (x - d.x0)


@dataclass(frozen=True)
class BoucWenVariableDamping(DamperModel):
    """Bouc-Wen with mass element and mono-decreasing damping (Guangqiang), eqs. 18–19:

        F − f0 = α·z + k·x + c(ẋ)·ẋ + m·ẍ,   c(ẋ) = a1·exp(−(a2·|ẋ|)^p1),   ż from eq. 9.

    Captures the shear thinning (roll-off at low velocity), stick and inertia: the best fit of all
    in the paper (section 2.7; the lost symbol before 21.637 is β).
    """

    name = "bouc_wen_variable_damping"
    state_names = ("z",)
    a1: float = 3308891.0  # N·s/m
    k: float = 486250.0  # N/m
    alpha: float = 927570.0  # N/m
    gamma: float = 31778.0  # 1/m^n
    beta: float = 21.637  # 1/m^n
    n: float = 2.7755
    f0: float = -1377.32  # N
    A: float = 217.27  # the paper's δ
    a2: float = 24.9054  # s/m
    m: float = 14929.0  # kg
    p1: float = 0.5403

    def __post_init__(self) -> None:
        check_fields(self, positive=("n", "A", "p1"), non_negative=("a1", "k", "alpha", "a2", "m"))
        check_bounded_hysteresis(self)

    def z_bound(self) -> float:
        return (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    def damping(self, v):
        """c(ẋ) = a1·exp(−(a2|ẋ|)^p1), N·s/m (eq. 19)."""
        return self.a1 * np.exp(-((self.a2 * np.abs(v)) ** self.p1))

    def rates(self, x, v, state, voltage=0.0):
        return np.array([bouc_wen_rate(state[0], v, self.A, self.beta, self.gamma, self.n)])

    def force(self, x, v, a, state, voltage=0.0):
        return self.alpha * state[0] + self.k * x + self.damping(v) * v + self.m * a + self.f0
