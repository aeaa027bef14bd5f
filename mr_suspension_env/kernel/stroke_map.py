"""The exact z map of the n = 2 Bouc-Wen equation (eq. 24): the one-car form beside its SIMD form.

Along the internal stroke s the z equation is a Riccati equation in s, free of time, solved exactly
(the package docstring derives it). ``bouc_wen_z`` is the reference, with library exp/atanh/tan and
branches; ``z_common`` and ``z_against_lanes`` are the same map split for loops over many cars: the
β+γ branch every car takes, and the β > γ case where z runs against its stroke, branch-free.
"""

from __future__ import annotations

import math

from numba import njit

from .branch_free import EXP_Y_MAX, atanh_unit, exp_small
from .layout import P_A, P_BNEG_KIND, P_KNEG, P_KPOS, P_WNEG, P_WPOS


@njit(cache=True, error_model="numpy", inline="always")
def _riccati_step(u: float, x: float) -> float:
    """tanh(x + atanh u) for x ≥ 0, with E = e^(2x): (u(E+1) + E − 1)/(E + 1 + u(E − 1)).

    The addition formula with tanh x = (E − 1)/(E + 1), folded into one division; for u > 1 the same
    expression is coth(x + acoth u), the solution above the fixed point. Absolute error ~1e-16.
    """
    if x > 20.0:
        return 1.0  # tanh(x) = 1 to double precision; also keeps e^(2x) from overflowing
    e = math.exp(2.0 * x)
    return (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))


@njit(cache=True, error_model="numpy", inline="always")
def _riccati_lanes(u: float, x: float) -> float:
    """``_riccati_step`` for SIMD loops: ``exp_small`` and a select instead of a call and a branch."""
    e = exp_small(min(2.0 * x, EXP_Y_MAX))
    t = (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))
    return 1.0 if x > 20.0 else t


@njit(cache=True, error_model="numpy", inline="always")
def bouc_wen_z(z0: float, ds: float, p) -> float:
    """z after an internal-stroke increment ``ds`` from ``z0`` (n = 2), exactly.

    dz/ds = A − b₊·z² where z and ds share a sign, A − b₋·z² where they do not (b₊ = β + γ,
    b₋ = β − γ). With k = √(A/b), w = √(A·b) the solution from z0 is k·tanh(w·s + atanh(z0/k)), written
    through the addition formula so one tanh serves a whole stage. Odd symmetry (z, s) → (−z, −s)
    maps ds < 0 onto ds > 0.
    """
    sign = math.copysign(1.0, ds)  # branch-free: the sign of ds flips often on a road
    z0 *= sign
    ds *= sign
    if z0 < 0.0:  # z rises towards 0 on the b₋ branch first
        kind = p[P_BNEG_KIND]
        k = p[P_KNEG]
        w = p[P_WNEG]
        if kind > 0.0:
            u = z0 / k
            e = math.exp(2.0 * w * ds)
            if e - 1.0 < -u * (e + 1.0):  # tanh(w·ds) < −u: z stays below 0
                return sign * k * (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))
            s0 = math.atanh(-u) / w
        elif kind < 0.0:  # β < γ: dz/ds = A + |b₋|·z², tan form
            s0 = math.atan(-z0 / k) / w
            if ds < s0:
                u = z0 / k
                t = math.tan(w * ds)
                return sign * k * (u + t) / (1.0 - u * t)
        else:  # β = γ: dz/ds = A
            s0 = -z0 / p[P_A]
            if ds < s0:
                return sign * (z0 + p[P_A] * ds)
        ds -= s0
        z0 = 0.0
    return sign * p[P_KPOS] * _riccati_step(z0 / p[P_KPOS], p[P_WPOS] * ds)


@njit(cache=True, error_model="numpy", inline="always")
def z_against_lanes(z0, ds, sign, k, w, kpos, wpos):
    """``bouc_wen_z``'s β > γ case z0 < 0 ≤ ds (signs folded in), branch-free for the rare-lane loop of
    ``blocks.fix_z``: z rises towards 0 on the b₋ branch, k·tanh(w·ds + atanh(z0/k)), and past 0 goes on
    along the b₊ branch from z = 0; both outcomes are computed and one kept."""
    u = z0 / k
    e = exp_small(min(2.0 * w * ds, EXP_Y_MAX))
    stay = sign * k * (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))
    s0 = atanh_unit(-u) / w  # the stroke at which z reaches 0
    cross = sign * kpos * _riccati_lanes(0.0 / kpos, wpos * (ds - s0))
    return stay if e - 1.0 < -u * (e + 1.0) else cross  # tanh(w·ds) < −u: z stays below 0


@njit(cache=True, error_model="numpy", inline="always")
def z_common(z0, ds, kpos, wpos):
    """``bouc_wen_z`` where z and ds share a sign (the β+γ branch), as SIMD lanes need it, and whether
    they do not (then ``blocks.fix_z`` finishes the car). ``bouc_wen_z``'s last line, with ``exp_small``."""
    sign = math.copysign(1.0, ds)
    zs = z0 * sign
    return sign * kpos * _riccati_lanes(zs / kpos, wpos * (ds * sign)), zs < 0.0
