"""Model forces along a measured record: each model driven by the measured motion (z through the
kernel's exact n = 2 stroke map, or for any other n the same map integrated numerically), and the
NRMSE against the measured force."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernel.layout import N_PARAMS, pack_stroke_map
from ..kernel.rates import internal_rate
from ..kernel.rk4 import increment, weighted
from ..kernel.stroke_map import bouc_wen_z
from .records import Record

STATELESS = ("bingham", "herschel_bulkley", "hysteretic_bingham", "hysteretic_bingham_mass")
BOUC_WEN_Z = ("bouc_wen", "bouc_wen_mass", "bouc_wen_variable_damping")
MODIFIED = ("modified_bouc_wen", "modified_bouc_wen_mass", "modified_bouc_wen_friction")
FITTABLE = STATELESS + BOUC_WEN_Z + MODIFIED
FIXED = {"A": 1.0, "n": 2.0}
SIGNED = {"f0"}
N_RANGE = (1.0, 10.0)  # n a fit may take: below 1, |z|^n has no bounded slope at z = 0 (the map's step rule)
Z_STEP = 0.1  # a general-n map step spans at most this share of the z equation's fastest scale
SATURATED = 1e-13  # |dz/ds| below this share of A: z is on its fixed point
MAX_Z_STEPS = 1000  # per increment: more means z saturates within a hundredth of one sample's stroke, which the
# record cannot resolve (a fit's trial point so far out is refused, not integrated for minutes)


@njit(cache=True)
def _general_rate(z, A, beta, gamma, n):
    """dz/ds of eq. 9 where z's stroke runs forward (the sign folded out): A − (β + γ·sgn z)·|z|^n."""
    return A - (beta + math.copysign(gamma, z)) * abs(z) ** n


@njit(cache=True)
def general_z(z0, ds, A, beta, gamma, n):
    """z after an internal-stroke increment ``ds`` from ``z0`` for any n ≥ 1, the map that
    ``kernel.stroke_map.bouc_wen_z`` gives exactly for n = 2: dz/ds is free of time, so z is a function of
    the stroke travelled; RK4 in s, each step at most ``Z_STEP`` over the largest |∂(dz/ds)/∂z| on the
    way, n·A/z_bound at the bound z_bound = (A/(β+|γ|))^(1/n) (or at z0 if it starts beyond)."""
    sign = math.copysign(1.0, ds)
    z = z0 * sign
    ds *= sign
    if ds == 0.0:
        return z0
    bound = (A / (beta + abs(gamma))) ** (1.0 / n)
    scale = max(n * A / bound, n * (beta + abs(gamma)) * abs(z) ** (n - 1.0))
    steps = math.ceil(ds * scale / Z_STEP)
    if steps > MAX_Z_STEPS:  # parameters far outside any damper (a wild trial point of a fit): refused
        raise ValueError("the Bouc-Wen z map needs more than 1000 steps (MAX_Z_STEPS) for one increment")
    m = max(1, int(steps))
    h = ds / m
    for _ in range(m):
        k1 = _general_rate(z, A, beta, gamma, n)
        if z > 0.0 and abs(k1) <= SATURATED * A:  # on the stable fixed point z_bound: z stays there, to the
            break  # digit (a saturated z, most of a stroke, would otherwise take all m steps)
        k2 = _general_rate(z + 0.5 * h * k1, A, beta, gamma, n)
        k3 = _general_rate(z + 0.5 * h * k2, A, beta, gamma, n)
        k4 = _general_rate(z + h * k3, A, beta, gamma, n)
        z += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    return sign * z


@njit(cache=True)
def _z_map(z0, ds, p, A, beta, gamma, n, general):
    if n == 2.0 and not general:  # general: a fit moving n differentiates one map on both sides of 2
        return bouc_wen_z(z0, ds, p)
    return general_z(z0, ds, A, beta, gamma, n)


def _riccati_params(A: float, beta: float, gamma: float) -> np.ndarray:
    p = np.zeros(N_PARAMS)
    pack_stroke_map(p, A, beta, gamma)
    return p


@njit(cache=True)
def _z_along_stroke(x, p, A, beta, gamma, n, general):
    """z of eq. 9 along the measured stroke (dz/dx is free of time): exactly for n = 2."""
    z = np.zeros(x.size)
    for k in range(1, x.size):
        z[k] = _z_map(z[k - 1], x[k] - x[k - 1], p, A, beta, gamma, n, general)
    return z


@njit(cache=True)
def _modified_states(t, x, v, c0, c1, k0, alpha, p, A, beta, gamma, n, general):
    """(y, z) of eqs. 11–12 along the measured motion, the lower end fixed: the kernel's RK4
    (``kernel.rk4``) on y and the internal stroke s per sample interval, the motion given at its start,
    middle and end, z from the stroke map at every stage (exact for n = 2)."""
    y = np.zeros(t.size)
    z = np.zeros(t.size)
    inv = 1.0 / (c0 + c1)
    for k in range(t.size - 1):
        h = t[k + 1] - t[k]
        h2 = 0.5 * h
        xm, vm = 0.5 * (x[k] + x[k + 1]), 0.5 * (v[k] + v[k + 1])
        y0, z0 = y[k], z[k]
        yd1 = internal_rate(x[k], v[k], 0.0, y0, z0, c0, c1, alpha, k0, inv)
        r1 = v[k] - yd1
        z2 = _z_map(z0, h2 * r1, p, A, beta, gamma, n, general)
        yd2 = internal_rate(xm, vm, 0.0, y0 + h2 * yd1, z2, c0, c1, alpha, k0, inv)
        r2 = vm - yd2
        z3 = _z_map(z0, h2 * r2, p, A, beta, gamma, n, general)
        yd3 = internal_rate(xm, vm, 0.0, y0 + h2 * yd2, z3, c0, c1, alpha, k0, inv)
        r3 = vm - yd3
        z4 = _z_map(z0, h * r3, p, A, beta, gamma, n, general)
        yd4 = internal_rate(x[k + 1], v[k + 1], 0.0, y0 + h * yd3, z4, c0, c1, alpha, k0, inv)
        r4 = v[k + 1] - yd4
        h6 = h / 6.0
        y[k + 1] = y0 + increment(weighted(yd1, yd2, yd3), yd4, h6)
        z[k + 1] = _z_map(z0, increment(weighted(r1, r2, r3), r4, h6), p, A, beta, gamma, n, general)
    return y, z


def model_force(model, rec: Record, general: bool = False) -> np.ndarray:
    """The model's force along the measured motion of ``rec``; ``general`` integrates z numerically even at
    n = 2 (a fit of n needs one map on both sides of 2)."""
    name = model.name
    if name in STATELESS:
        return np.asarray(model.force(rec.x, rec.v, rec.a, None), dtype=float)
    if model.n < N_RANGE[0]:
        raise ValueError(f"{name} with n = {model.n!r}: forces along a record need n ≥ {N_RANGE[0]:g} (below it "
                         "|z|^n has an unbounded slope at z = 0)")
    shape = (float(model.A), float(model.beta), float(model.gamma), float(model.n), bool(general))
    p = _riccati_params(model.A, model.beta, model.gamma)
    if name in BOUC_WEN_Z:
        z = _z_along_stroke(rec.x, p, *shape)
        return np.asarray(model.force(rec.x, rec.v, rec.a, z[None, :]), dtype=float)
    if name in MODIFIED:
        y, z = _modified_states(rec.t, rec.x, rec.v, model.c0, model.c1, model.k0, model.alpha, p, *shape)
        return np.asarray(model.force(rec.x, rec.v, rec.a, np.stack([y, z])), dtype=float)
    raise ValueError(f"fitting supports {', '.join(FITTABLE)}; got {name!r}")


def nrmse(model, records: list[Record]) -> list[float]:
    return [float(np.sqrt(np.mean((model_force(model, r) - r.force) ** 2)) / np.sqrt(np.mean(r.force**2)))
            for r in records]
