"""Model forces along a measured record: each model driven by the measured motion (z through the
kernel's exact n = 2 stroke map), and the NRMSE against the measured force."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import kernel
from .records import Record

STATELESS = ("bingham", "herschel_bulkley", "hysteretic_bingham", "hysteretic_bingham_mass")
BOUC_WEN_Z = ("bouc_wen", "bouc_wen_mass", "bouc_wen_variable_damping")
MODIFIED = ("modified_bouc_wen", "modified_bouc_wen_mass")
FITTABLE = STATELESS + BOUC_WEN_Z + MODIFIED
FIXED = {"A": 1.0, "n": 2.0}
SIGNED = {"f0"}


def _riccati_params(A: float, beta: float, gamma: float) -> np.ndarray:
    p = np.zeros(kernel.N_PARAMS)
    b_pos, b_neg = beta + gamma, beta - gamma
    p[kernel.P_A] = A
    p[kernel.P_KPOS], p[kernel.P_WPOS] = math.sqrt(A / b_pos), math.sqrt(A * b_pos)
    if b_neg != 0.0:
        p[kernel.P_KNEG], p[kernel.P_WNEG] = math.sqrt(A / abs(b_neg)), math.sqrt(A * abs(b_neg))
    p[kernel.P_BNEG_KIND] = math.copysign(1.0, b_neg) if b_neg != 0.0 else 0.0
    return p


@njit(cache=True)
def _z_along_stroke(x, p):
    """z of eq. 9 (n = 2) along the measured stroke, exactly: dz/dx is free of time."""
    z = np.zeros(x.size)
    for k in range(1, x.size):
        z[k] = kernel.bouc_wen_z(z[k - 1], x[k] - x[k - 1], p)
    return z


@njit(cache=True)
def _modified_states(t, x, v, c0, c1, k0, alpha, p):
    """(y, z) of eqs. 11–12 (n = 2) along the measured motion: RK4 on y and the internal stroke s per
    sample interval, z from the exact stroke map at every stage (the kernel's scheme)."""
    n = t.size
    y = np.zeros(n)
    z = np.zeros(n)
    inv = 1.0 / (c0 + c1)
    for k in range(n - 1):
        h = t[k + 1] - t[k]
        xm, vm = 0.5 * (x[k] + x[k + 1]), 0.5 * (v[k] + v[k + 1])
        y0, z0 = y[k], z[k]
        yd1 = (alpha * z0 + c0 * v[k] + k0 * (x[k] - y0)) * inv
        r1 = v[k] - yd1
        z2 = kernel.bouc_wen_z(z0, 0.5 * h * r1, p)
        yd2 = (alpha * z2 + c0 * vm + k0 * (xm - y0 - 0.5 * h * yd1)) * inv
        r2 = vm - yd2
        z3 = kernel.bouc_wen_z(z0, 0.5 * h * r2, p)
        yd3 = (alpha * z3 + c0 * vm + k0 * (xm - y0 - 0.5 * h * yd2)) * inv
        r3 = vm - yd3
        z4 = kernel.bouc_wen_z(z0, h * r3, p)
        yd4 = (alpha * z4 + c0 * v[k + 1] + k0 * (x[k + 1] - y0 - h * yd3)) * inv
        r4 = v[k + 1] - yd4
        y[k + 1] = y0 + h / 6.0 * (yd1 + 2 * yd2 + 2 * yd3 + yd4)
        z[k + 1] = kernel.bouc_wen_z(z0, h / 6.0 * (r1 + 2 * r2 + 2 * r3 + r4), p)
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
