"""Model forces along a measured record: each model driven by the measured motion (z through the
kernel's exact n = 2 stroke map), and the NRMSE against the measured force."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..kernel.layout import N_PARAMS, pack_stroke_map
from ..kernel.rates import internal_rate
from ..kernel.rk4 import increment, weighted
from ..kernel.stroke_map import bouc_wen_z
from .records import Record

STATELESS = ("bingham", "herschel_bulkley", "hysteretic_bingham", "hysteretic_bingham_mass")
BOUC_WEN_Z = ("bouc_wen", "bouc_wen_mass", "bouc_wen_variable_damping")
MODIFIED = ("modified_bouc_wen", "modified_bouc_wen_mass")
FITTABLE = STATELESS + BOUC_WEN_Z + MODIFIED
FIXED = {"A": 1.0, "n": 2.0}
SIGNED = {"f0"}


def _riccati_params(A: float, beta: float, gamma: float) -> np.ndarray:
    p = np.zeros(N_PARAMS)
    pack_stroke_map(p, A, beta, gamma)
    return p


@njit(cache=True)
def _z_along_stroke(x, p):
    """z of eq. 9 (n = 2) along the measured stroke, exactly: dz/dx is free of time."""
    z = np.zeros(x.size)
    for k in range(1, x.size):
        z[k] = bouc_wen_z(z[k - 1], x[k] - x[k - 1], p)
    return z


@njit(cache=True)
def _modified_states(t, x, v, c0, c1, k0, alpha, p):
    """(y, z) of eqs. 11–12 (n = 2) along the measured motion, the lower end fixed: the kernel's RK4
    (``kernel.rk4``) on y and the internal stroke s per sample interval, the motion given at its start,
    middle and end, z from the exact stroke map at every stage."""
    n = t.size
    y = np.zeros(n)
    z = np.zeros(n)
    inv = 1.0 / (c0 + c1)
    for k in range(n - 1):
        h = t[k + 1] - t[k]
        h2 = 0.5 * h
        xm, vm = 0.5 * (x[k] + x[k + 1]), 0.5 * (v[k] + v[k + 1])
        y0, z0 = y[k], z[k]
        yd1 = internal_rate(x[k], v[k], 0.0, y0, z0, c0, c1, alpha, k0, inv)
        r1 = v[k] - yd1
        yd2 = internal_rate(xm, vm, 0.0, y0 + h2 * yd1, bouc_wen_z(z0, h2 * r1, p), c0, c1, alpha, k0, inv)
        r2 = vm - yd2
        yd3 = internal_rate(xm, vm, 0.0, y0 + h2 * yd2, bouc_wen_z(z0, h2 * r2, p), c0, c1, alpha, k0, inv)
        r3 = vm - yd3
        yd4 = internal_rate(x[k + 1], v[k + 1], 0.0, y0 + h * yd3, bouc_wen_z(z0, h * r3, p), c0, c1, alpha, k0,
                            inv)
        r4 = v[k + 1] - yd4
        h6 = h / 6.0
        y[k + 1] = y0 + increment(weighted(yd1, yd2, yd3), yd4, h6)
        z[k + 1] = bouc_wen_z(z0, increment(weighted(r1, r2, r3), r4, h6), p)
    return y, z


def model_force(model, rec: Record) -> np.ndarray:
    """The model's force along the measured motion of ``rec``."""
    name = model.name
    if name in STATELESS:
        return np.asarray(model.force(rec.x, rec.v, rec.a, None), dtype=float)
    if model.n != 2.0:  # never silently change the model: the exact stroke map is the n = 2 solution
        raise ValueError(f"{name} with n = {model.n!r}: forces along a record are computed with the exact n = 2 "
                         "stroke map only (fits use n = 2); simulate other n with mr_suspension_env.dampers.loops")
    p = _riccati_params(model.A, model.beta, model.gamma)
    if name in BOUC_WEN_Z:
        z = _z_along_stroke(rec.x, p)
        return np.asarray(model.force(rec.x, rec.v, rec.a, z[None, :]), dtype=float)
    if name in MODIFIED:
        y, z = _modified_states(rec.t, rec.x, rec.v, model.c0, model.c1, model.k0, model.alpha, p)
        return np.asarray(model.force(rec.x, rec.v, rec.a, np.stack([y, z])), dtype=float)
    raise ValueError(f"fitting supports {', '.join(FITTABLE)}; got {name!r}")


def nrmse(model, records: list[Record]) -> list[float]:
    return [float(np.sqrt(np.mean((model_force(model, r) - r.force) ** 2)) / np.sqrt(np.mean(r.force**2)))
            for r in records]
