"""The one physics kernel: a batch of quarter cars advanced over control intervals (numba).

``simulate()``, the single env and the vector env all call :func:`rollout`; nothing else
re-implements the equations (the plain-Python right-hand side in ``quarter_car`` exists only as the
reference for scipy's solvers and is compared against this kernel in the tests).

State of one car (float64, 7 entries, coordinates about static equilibrium, upward positive)::

    0 x_B  body displacement, m          4 y  internal node of the modified Bouc-Wen model
    1 v_B  body velocity, m/s                 (absolute coordinate, eq. 23), m
    2 x_W  wheel displacement, m         5 z  Bouc-Wen evolutionary variable, m
    3 v_W  wheel velocity, m/s           6 U  filtered voltage (eq. 28), V

Numerics. The z equation (eq. 24) is stiff: its eigenvalue ≈ −2A|ẋ−ẏ|/z_max passes 10⁵ s⁻¹ on a
road step. It is rate independent, though: with r = ẋ_B − ẏ the internal stroke rate,
ż = r·g(z, sign r), so along the internal stroke s = ∫r dt, dz/ds = A − β|z|^n − γ·sign(ds)·z|z|^(n−1)
is free of time. For n = 2 that is a Riccati equation solved exactly (tanh/tan/coth forms, with the
coefficient β+γ where z and ds share a sign and β−γ where they do not). So the kernel integrates the
non-stiff states (x_B, v_B, x_W, v_W, y) together with s by classic RK4, and at every stage evaluates
z *exactly* from the substep's stroke increment. U is advanced exactly too: the command is held
constant over the control interval (zero-order hold), so U(τ) = v + (U₀ − v)·e^(−στ).
No state is ever clipped; a non-finite state is reported to the caller, which raises.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# Layout of the packed parameter vector (see ``quarter_car.QuarterCar.packed``).
P_MB, P_MW, P_KS, P_KT, P_KIND, P_C, P_C0A, P_C0B, P_K0, P_C1A, P_C1B, P_K1 = range(12)
P_ALA, P_ALB, P_A, P_BPOS, P_BNEG, P_SIGMA = range(12, 18)
N_PARAMS = 18
KIND_PASSIVE = 0.0
KIND_MR = 1.0

N_STATE = 7
# Columns of the per-interval output record (values at the end of each interval).
OUTPUT_NAMES = (
    "x_body", "v_body", "a_body", "x_wheel", "v_wheel", "a_wheel", "sws", "damper_velocity",
    "dtl", "damper_force", "y", "z", "voltage_filtered",
)  # fmt: skip
N_OUT = len(OUTPUT_NAMES)


@njit(cache=True, inline="always")
def _riccati_up(z0: float, ds: float, a: float, b: float) -> float:
    """Exact solution of dz/ds = a − b·z² after ``ds`` ≥ 0, from ``z0`` (any sign of b)."""
    if b > 0.0:
        k = math.sqrt(a / b)
        w = math.sqrt(a * b)
        u = z0 / k
        if u < 1.0:
            return k * math.tanh(w * ds + math.atanh(u))
        if u == 1.0:
            return k
        return k / math.tanh(w * ds + math.atanh(1.0 / u))  # above the fixed point: coth form
    if b == 0.0:
        return z0 + a * ds
    k = math.sqrt(-a / b)
    w = math.sqrt(-a * b)
    return k * math.tan(w * ds + math.atan(z0 / k))


@njit(cache=True, inline="always")
def _riccati_time_to_zero(z0: float, a: float, b: float) -> float:
    """Stroke needed to bring z from ``z0`` < 0 up to 0 under dz/ds = a − b·z²."""
    if b > 0.0:
        k = math.sqrt(a / b)
        u = z0 / k
        if u <= -1.0:
            return math.inf  # at or below the repelling fixed point −k: z never reaches 0
        return -math.atanh(u) / math.sqrt(a * b)
    if b == 0.0:
        return -z0 / a
    k = math.sqrt(-a / b)
    return -math.atan(z0 / k) / math.sqrt(-a * b)


@njit(cache=True)
def bouc_wen_z(z0: float, ds: float, a: float, b_pos: float, b_neg: float) -> float:
    """z after an internal-stroke increment ``ds`` from ``z0`` (n = 2), exactly.

    dz/ds = a − b_pos·z² where z and ds share a sign, a − b_neg·z² where they do not
    (b_pos = β + γ, b_neg = β − γ). Odd symmetry z → −z, s → −s maps ds < 0 onto ds > 0.
    """
    sign = 1.0
    if ds < 0.0:
        sign = -1.0
        z0 = -z0
        ds = -ds
    if z0 < 0.0:
        s0 = _riccati_time_to_zero(z0, a, b_neg)
        if ds < s0:
            return sign * _riccati_up(z0, ds, a, b_neg)
        ds -= s0
        z0 = 0.0
    return sign * _riccati_up(z0, ds, a, b_pos)


@njit(cache=True, inline="always")
def _rates(xb, vb, xw, vw, y, z, u, xr, p):
    """(a_B, a_W, ẏ, r, f_d) for one car: eqs. 20–23 (MR) or 20, 21, 29 (passive)."""
    sws = xb - xw
    if p[P_KIND] == KIND_MR:
        c0 = p[P_C0A] + p[P_C0B] * u
        c1 = p[P_C1A] + p[P_C1B] * u
        alpha = p[P_ALA] + p[P_ALB] * u
        yd = (alpha * z + c0 * vb + c1 * vw + p[P_K0] * (xb - y)) / (c0 + c1)
        # The preload −k1·x0 of eq. 22 is constant and carried by the static equilibrium.
        fd = c1 * (yd - vw) + p[P_K1] * sws
        r = vb - yd
    else:
        yd = 0.0
        r = 0.0
        fd = p[P_C] * (vb - vw)
    ab = (-p[P_KS] * sws - fd) / p[P_MB]
    aw = (p[P_KS] * sws + fd + p[P_KT] * (xr - xw)) / p[P_MW]
    return ab, aw, yd, r, fd


@njit(cache=True, inline="always")
def _record(o, xb, vb, xw, vw, y, z, u, xr, p):
    """Write the output record (:data:`OUTPUT_NAMES`) of one car's state into ``o``."""
    ab, aw, _, _, fd = _rates(xb, vb, xw, vw, y, z, u, xr, p)
    o[0], o[1], o[2], o[3], o[4], o[5] = xb, vb, ab, xw, vw, aw
    o[6], o[7], o[8], o[9] = xb - xw, vb - vw, p[P_KT] * (xr - xw), fd
    o[10], o[11], o[12] = y, z, u


@njit(cache=True)
def _rollout_car(i, states, volts, road, h, m, p, out):
    """Advance car ``i`` over all intervals; return the first interval that went non-finite, or −1."""
    n_int = volts.shape[1]
    a = p[P_A]
    b_pos = p[P_BPOS]
    b_neg = p[P_BNEG]
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3],
                               states[i, 4], states[i, 5], states[i, 6])  # fmt: skip
    for k in range(n_int):
        v = volts[i, k]
        for j in range(m):
            base = 2 * (k * m + j)
            xr0 = road[i, base]
            xrm = road[i, base + 1]
            xr1 = road[i, base + 2]
            u_mid = v + (u - v) * e_half
            u_end = v + (u_mid - v) * e_half
            # RK4 on (x_B, v_B, x_W, v_W, y, s); z from the exact stroke map at every stage.
            ab1, aw1, yd1, r1, _ = _rates(xb, vb, xw, vw, y, z, u, xr0, p)
            h2 = 0.5 * h
            s2 = h2 * r1
            ab2, aw2, yd2, r2, _ = _rates(xb + h2 * vb, vb + h2 * ab1, xw + h2 * vw, vw + h2 * aw1,
                                          y + h2 * yd1, bouc_wen_z(z, s2, a, b_pos, b_neg), u_mid, xrm, p)
            s3 = h2 * r2
            vb3 = vb + h2 * ab2
            vw3 = vw + h2 * aw2
            ab3, aw3, yd3, r3, _ = _rates(xb + h2 * (vb + h2 * ab1), vb3, xw + h2 * (vw + h2 * aw1), vw3,
                                          y + h2 * yd2, bouc_wen_z(z, s3, a, b_pos, b_neg), u_mid, xrm, p)
            s4 = h * r3
            vb4 = vb + h * ab3
            vw4 = vw + h * aw3
            ab4, aw4, yd4, r4, _ = _rates(xb + h * vb3, vb4, xw + h * vw3, vw4,
                                          y + h * yd3, bouc_wen_z(z, s4, a, b_pos, b_neg), u_end, xr1, p)
            h6 = h / 6.0
            xb += h6 * (vb + 2.0 * (vb + h2 * ab1) + 2.0 * vb3 + vb4)
            xw += h6 * (vw + 2.0 * (vw + h2 * aw1) + 2.0 * vw3 + vw4)
            vb += h6 * (ab1 + 2.0 * ab2 + 2.0 * ab3 + ab4)
            vw += h6 * (aw1 + 2.0 * aw2 + 2.0 * aw3 + aw4)
            y += h6 * (yd1 + 2.0 * yd2 + 2.0 * yd3 + yd4)
            if p[P_KIND] == KIND_MR:
                z = bouc_wen_z(z, h6 * (r1 + 2.0 * r2 + 2.0 * r3 + r4), a, b_pos, b_neg)
            u = u_end
        if not (math.isfinite(xb) and math.isfinite(vb) and math.isfinite(xw) and math.isfinite(vw)
                and math.isfinite(y) and math.isfinite(z)):
            return k  # states[i] keeps the last finite state, for the caller's report
        states[i, 0] = xb
        states[i, 1] = vb
        states[i, 2] = xw
        states[i, 3] = vw
        states[i, 4] = y
        states[i, 5] = z
        states[i, 6] = u
        _record(out[i, k], xb, vb, xw, vw, y, z, u, road[i, 2 * (k + 1) * m], p)
    return -1


@njit(cache=True)
def _rollout_serial(states, volts, road, h, m, p, out, bad):
    for i in range(states.shape[0]):
        bad[i] = _rollout_car(i, states, volts, road, h, m, p, out)


@njit(cache=True, parallel=True)
def _rollout_parallel(states, volts, road, h, m, p, out, bad):
    for i in prange(states.shape[0]):
        bad[i] = _rollout_car(i, states, volts, road, h, m, p, out)


# Below this many cars the thread start-up of the parallel loop costs more than it saves.
PARALLEL_MIN_CARS = 64


def rollout(
    states: np.ndarray,
    volts: np.ndarray,
    road: np.ndarray,
    h: float,
    m: int,
    params: np.ndarray,
    out: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Advance N cars in place over K control intervals of ``m`` substeps of ``h`` seconds each.

    states: (N, 7) float64, updated in place. volts: (N, K) command held over each interval.
    road: (N, 2·m·K + 1) road height at every half substep from the start of the first interval.
    params: the packed vector of ``QuarterCar.packed``. Returns ``(out, bad)``: out (N, K, 13) holds
    :data:`OUTPUT_NAMES` at the end of every interval; ``bad[i]`` is the first interval where car i
    went non-finite (its state then stays at the start of that interval), or −1.
    """
    n, k = volts.shape
    if road.shape != (n, 2 * m * k + 1):
        raise ValueError(f"road must have shape {(n, 2 * m * k + 1)}, got {road.shape}")
    if out is None:
        out = np.empty((n, k, N_OUT))
    bad = np.empty(n, dtype=np.int64)
    kernel = _rollout_parallel if n >= PARALLEL_MIN_CARS else _rollout_serial
    kernel(states, volts, road, float(h), int(m), params, out, bad)
    return out, bad


@njit(cache=True)
def observe(states, road_now, p, out):
    """Output record (:data:`OUTPUT_NAMES`) of each car's current state, into ``out`` (N, 13)."""
    for i in range(states.shape[0]):
        _record(out[i], states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4],
                states[i, 5], states[i, 6], road_now[i], p)
    return out
