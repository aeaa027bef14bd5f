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

Loops. Few cars (``simulate``, the single env, a vector env of fewer than ``PARALLEL_MIN_CARS``)
go one car at a time with the state in registers (``_rollout_car``): one trajectory is a serial chain
of exp, division and multiply-adds, so latency rules and the library exp serves best. Batches go by
blocks of cars on all cores. MR cars in structure-of-arrays form (``_rollout_soa``): each RK4 stage
is one loop over up to 256 cars that compiles to SIMD instructions, which needs exp, log and atanh
without library calls or branches (``_exp_small``, ``_log_ge1``, ``_atanh_unit``, within 4 ulp of the
library's); the cars whose z runs against their stroke (about one in five on a rough road) are gathered
and mapped in a second SIMD loop. A car's trajectory thus differs between the two paths by rounding
only: 6e-14 of each channel's peak after 1000 bang-bang steps on a class E road (tested at 1e-11).
Passive cars go four at a time with their substeps interleaved (``_advance4``, generated from
``_substep`` by scripts/gen_kernel_lanes.py; bit-identical to ``_rollout_car``, tested).
Every function uses numba's ``error_model="numpy"``: a float division by zero gives inf or nan (which
the finiteness check reports) instead of a per-division test that keeps loops from vectorising.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

# Layout of the packed parameter vector (see ``quarter_car.QuarterCar.packed``).
P_MB, P_MW, P_KS, P_KT, P_KIND, P_C, P_C0A, P_C0B, P_K0, P_C1A, P_C1B, P_K1 = range(12)
P_ALA, P_ALB, P_A, P_SIGMA = range(12, 16)
# Riccati constants of the exact z map: k = √(A/|b|), w = √(A·|b|) for b₊ = β+γ and b₋ = β−γ.
P_KPOS, P_WPOS, P_KNEG, P_WNEG, P_BNEG_KIND = range(16, 21)
P_INV_MB, P_INV_MW = 21, 22  # 1/M_B, 1/M_W: multiplications in the hot loop
N_PARAMS = 23
KIND_PASSIVE = 0.0
KIND_MR = 1.0

N_STATE = 7
# Columns of the per-interval output record (values at the end of each interval).
OUTPUT_NAMES = (
    "x_body", "v_body", "a_body", "x_wheel", "v_wheel", "a_wheel", "sws", "damper_velocity",
    "dtl", "damper_force", "y", "z", "voltage_filtered",
)
N_OUT = len(OUTPUT_NAMES)
OUTPUT_INDEX = {name: i for i, name in enumerate(OUTPUT_NAMES)}  # column of each output


# e^y by Cody-Waite reduction, y = k·ln 2 + r with |r| ≤ ln 2 / 2, a degree-13 Taylor polynomial of e^r
# (truncation < 1e-17) and 2^k built from k's bits: no library call and no branch, so the loop over a
# block's cars compiles to SIMD instructions (a call to exp would keep it scalar). Within 2 ulp of exp.
_LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that k·_LN2_HI is exact for k < 2^11
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.4426950408889634
_EXP_Y_MAX = 40.0  # the callers need e^y only up to y = 40 (tanh(20) = 1 in double precision)


@njit(cache=True, error_model="numpy", inline="always")
def _exp_small(y: float) -> float:
    """e^y for 0 ≤ y ≤ 40."""
    k = int(y * _INV_LN2 + 0.5)
    r = (y - k * _LN2_HI) - k * _LN2_LO
    q = 1.0 / 6227020800.0
    q = q * r + 1.0 / 479001600.0
    q = q * r + 1.0 / 39916800.0
    q = q * r + 1.0 / 3628800.0
    q = q * r + 1.0 / 362880.0
    q = q * r + 1.0 / 40320.0
    q = q * r + 1.0 / 5040.0
    q = q * r + 1.0 / 720.0
    q = q * r + 1.0 / 120.0
    q = q * r + 1.0 / 24.0
    q = q * r + 1.0 / 6.0
    q = q * r + 0.5
    q = q * r + 1.0
    q = q * r + 1.0
    scale = (2.0 if k & 1 else 1.0) * (4.0 if k & 2 else 1.0) * (16.0 if k & 4 else 1.0)
    scale *= (256.0 if k & 8 else 1.0) * (65536.0 if k & 16 else 1.0) * (4294967296.0 if k & 32 else 1.0)
    return q * scale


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
    """``_riccati_step`` for SIMD loops: ``_exp_small`` and a select instead of a call and a branch."""
    e = _exp_small(min(2.0 * x, _EXP_Y_MAX))
    t = (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))
    return 1.0 if x > 20.0 else t


@njit(cache=True, error_model="numpy", inline="always")
def _log_ge1(x: float) -> float:
    """ln x for 1 ≤ x < 2^64, branch-free like ``_exp_small``: x = 2^e·f with f in (√½, √2] by exact
    halvings, then ln f = 2·atanh((f−1)/(f+1)) by its series (|t| ≤ 0.172). Within 1 ulp of log."""
    e = 0.0
    for big, k in ((4294967296.0, 32.0), (65536.0, 16.0), (256.0, 8.0), (16.0, 4.0), (4.0, 2.0), (2.0, 1.0)):
        over = x >= big
        x = x / big if over else x
        e = e + k if over else e
    over = x > 1.4142135623730951
    x = 0.5 * x if over else x
    e = e + 1.0 if over else e
    t = (x - 1.0) / (x + 1.0)
    return e * _LN2_HI + (e * _LN2_LO + 2.0 * t * _atanh_series(t * t))


@njit(cache=True, error_model="numpy", inline="always")
def _atanh_series(t2: float) -> float:
    """(atanh t)/t = Σ t^(2j)/(2j + 1), j ≤ 10, for t² = t2 ≤ 0.03 (truncation < 1e-17)."""
    q = 1.0 / 21.0
    for d in (19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0):
        q = q * t2 + 1.0 / d
    return q * t2 + 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _atanh_unit(a: float) -> float:
    """atanh a for 0 ≤ a < 1, branch-free (4 ulp): its series near 0, ½·ln((1 + a)/(1 − a)) beyond."""
    near = a * _atanh_series(a * a)
    far = 0.5 * _log_ge1(max((1.0 + a) / (1.0 - a), 1.0))
    return near if a < 0.17 else far


@njit(cache=True, error_model="numpy", inline="always")
def _z_against_lanes(z0, ds, sign, k, w, kpos, wpos):
    """``bouc_wen_z``'s β > γ case z0 < 0 ≤ ds (signs folded in), branch-free for the rare-lane loop of
    ``_fix_z``: z rises towards 0 on the b₋ branch, k·tanh(w·ds + atanh(z0/k)), and past 0 goes on
    along the b₊ branch from z = 0; both outcomes are computed and one kept."""
    u = z0 / k
    e = _exp_small(min(2.0 * w * ds, _EXP_Y_MAX))
    stay = sign * k * (u * (e + 1.0) + e - 1.0) / (e + 1.0 + u * (e - 1.0))
    s0 = _atanh_unit(-u) / w  # the stroke at which z reaches 0
    cross = sign * kpos * _riccati_lanes(0.0 / kpos, wpos * (ds - s0))
    return stay if e - 1.0 < -u * (e + 1.0) else cross  # tanh(w·ds) < −u: z stays below 0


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
def _coefficients(u, p):
    """(c0, c1, α, 1/(c0 + c1)) at filtered voltage U (eqs. 25–27)."""
    c0 = p[P_C0A] + p[P_C0B] * u
    c1 = p[P_C1A] + p[P_C1B] * u
    return c0, c1, p[P_ALA] + p[P_ALB] * u, 1.0 / (c0 + c1)


@njit(cache=True, error_model="numpy", inline="always")
def _rates(xb, vb, xw, vw, y, z, coef, xr, p):
    """(a_B, a_W, ẏ, r, f_d) for one car: eqs. 20–23 (MR) or 20, 21, 29 (passive)."""
    if p[P_KIND] == KIND_MR:
        c0, c1, alpha, inv = coef
        return _rates_mr(xb, vb, xw, vw, y, z, c0, c1, alpha, inv, xr, p[P_K0], p[P_K1], p[P_KS], p[P_KT],
                         p[P_INV_MB], p[P_INV_MW])
    sws = xb - xw
    fd = p[P_C] * (vb - vw)
    ab = (-p[P_KS] * sws - fd) * p[P_INV_MB]
    aw = (p[P_KS] * sws + fd + p[P_KT] * (xr - xw)) * p[P_INV_MW]
    return ab, aw, 0.0, 0.0, fd


@njit(cache=True, error_model="numpy", inline="always")
def _rates_mr(xb, vb, xw, vw, y, z, c0, c1, alpha, inv, xr, k0, k1, ks, kt, inv_mb, inv_mw):
    """The MR car's rates with every parameter a scalar argument: the structure-of-arrays loops hoist
    the parameters out of the loop this way."""
    sws = xb - xw
    yd = (alpha * z + c0 * vb + c1 * vw + k0 * (xb - y)) * inv
    # The preload −k1·x0 of eq. 22 is constant and carried by the static equilibrium.
    fd = c1 * (yd - vw) + k1 * sws
    r = vb - yd
    ab = (-ks * sws - fd) * inv_mb
    aw = (ks * sws + fd + kt * (xr - xw)) * inv_mw
    return ab, aw, yd, r, fd


@njit(cache=True, error_model="numpy", inline="always")
def _record(o, xb, vb, ab, xw, vw, aw, fd, y, z, u, xr, p):
    """Write the output record (:data:`OUTPUT_NAMES`) of one car into ``o``."""
    o[0], o[1], o[2], o[3], o[4], o[5] = xb, vb, ab, xw, vw, aw
    o[6], o[7], o[8], o[9] = xb - xw, vb - vw, p[P_KT] * (xr - xw), fd
    o[10], o[11], o[12] = y, z, u


@njit(cache=True, error_model="numpy", inline="always")
def _substep(xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1, v, xrm, xr1, h, e_half, mr, p):
    """One RK4 substep of h on (x_B, v_B, x_W, v_W, y, s), z exact from the stroke map at every stage.

    (ab1, aw1, yd1, r1) are the rates at the start (first-same-as-last: the caller passes the rates
    this function returned for the previous substep). Returns the new state and its rates, f_d included.
    """
    h2 = 0.5 * h
    u_mid = v + (u - v) * e_half
    u_end = v + (u_mid - v) * e_half
    coef_mid = _coefficients(u_mid, p)
    vb2 = vb + h2 * ab1
    vw2 = vw + h2 * aw1
    z2 = bouc_wen_z(z, h2 * r1, p) if mr else z
    ab2, aw2, yd2, r2, _ = _rates(xb + h2 * vb, vb2, xw + h2 * vw, vw2, y + h2 * yd1, z2, coef_mid, xrm, p)
    vb3 = vb + h2 * ab2
    vw3 = vw + h2 * aw2
    z3 = bouc_wen_z(z, h2 * r2, p) if mr else z
    ab3, aw3, yd3, r3, _ = _rates(xb + h2 * vb2, vb3, xw + h2 * vw2, vw3, y + h2 * yd2, z3, coef_mid, xrm, p)
    vb4 = vb + h * ab3
    vw4 = vw + h * aw3
    z4 = bouc_wen_z(z, h * r3, p) if mr else z
    coef_end = _coefficients(u_end, p)
    ab4, aw4, yd4, r4, _ = _rates(xb + h * vb3, vb4, xw + h * vw3, vw4, y + h * yd3, z4, coef_end, xr1, p)
    h6 = h / 6.0
    xb += h6 * (vb + 2.0 * vb2 + 2.0 * vb3 + vb4)
    xw += h6 * (vw + 2.0 * vw2 + 2.0 * vw3 + vw4)
    vb += h6 * (ab1 + 2.0 * ab2 + 2.0 * ab3 + ab4)
    vw += h6 * (aw1 + 2.0 * aw2 + 2.0 * aw3 + aw4)
    y += h6 * (yd1 + 2.0 * yd2 + 2.0 * yd3 + yd4)
    if mr:
        z = bouc_wen_z(z, h6 * (r1 + 2.0 * r2 + 2.0 * r3 + r4), p)
    ab, aw, yd, r, fd = _rates(xb, vb, xw, vw, y, z, coef_end, xr1, p)
    return xb, vb, xw, vw, y, z, u_end, ab, aw, yd, r, fd


# --- BEGIN GENERATED by scripts/gen_kernel_lanes.py: do not edit ---
# fmt: off

@njit(cache=True, error_model="numpy")
def _substep4(xb_0, vb_0, xw_0, vw_0, y_0, z_0, u_0, ab1_0, aw1_0, yd1_0, r1_0, v_0, xrm_0, xr1_0, xb_1, vb_1, xw_1, vw_1, y_1, z_1, u_1, ab1_1, aw1_1, yd1_1, r1_1, v_1, xrm_1, xr1_1, xb_2, vb_2, xw_2, vw_2, y_2, z_2, u_2, ab1_2, aw1_2, yd1_2, r1_2, v_2, xrm_2, xr1_2, xb_3, vb_3, xw_3, vw_3, y_3, z_3, u_3, ab1_3, aw1_3, yd1_3, r1_3, v_3, xrm_3, xr1_3, h, e_half, mr, p):  # noqa: E501
    """Four cars' ``_substep``, statement by statement (generated)."""
    h2_0 = 0.5 * h
    h2_1 = 0.5 * h
    h2_2 = 0.5 * h
    h2_3 = 0.5 * h
    u_mid_0 = v_0 + (u_0 - v_0) * e_half
    u_mid_1 = v_1 + (u_1 - v_1) * e_half
    u_mid_2 = v_2 + (u_2 - v_2) * e_half
    u_mid_3 = v_3 + (u_3 - v_3) * e_half
    u_end_0 = v_0 + (u_mid_0 - v_0) * e_half
    u_end_1 = v_1 + (u_mid_1 - v_1) * e_half
    u_end_2 = v_2 + (u_mid_2 - v_2) * e_half
    u_end_3 = v_3 + (u_mid_3 - v_3) * e_half
    coef_mid_0 = _coefficients(u_mid_0, p)
    coef_mid_1 = _coefficients(u_mid_1, p)
    coef_mid_2 = _coefficients(u_mid_2, p)
    coef_mid_3 = _coefficients(u_mid_3, p)
    vb2_0 = vb_0 + h2_0 * ab1_0
    vb2_1 = vb_1 + h2_1 * ab1_1
    vb2_2 = vb_2 + h2_2 * ab1_2
    vb2_3 = vb_3 + h2_3 * ab1_3
    vw2_0 = vw_0 + h2_0 * aw1_0
    vw2_1 = vw_1 + h2_1 * aw1_1
    vw2_2 = vw_2 + h2_2 * aw1_2
    vw2_3 = vw_3 + h2_3 * aw1_3
    z2_0 = bouc_wen_z(z_0, h2_0 * r1_0, p) if mr else z_0
    z2_1 = bouc_wen_z(z_1, h2_1 * r1_1, p) if mr else z_1
    z2_2 = bouc_wen_z(z_2, h2_2 * r1_2, p) if mr else z_2
    z2_3 = bouc_wen_z(z_3, h2_3 * r1_3, p) if mr else z_3
    ab2_0, aw2_0, yd2_0, r2_0, __0 = _rates(xb_0 + h2_0 * vb_0, vb2_0, xw_0 + h2_0 * vw_0, vw2_0, y_0 + h2_0 * yd1_0, z2_0, coef_mid_0, xrm_0, p)  # noqa: E501
    ab2_1, aw2_1, yd2_1, r2_1, __1 = _rates(xb_1 + h2_1 * vb_1, vb2_1, xw_1 + h2_1 * vw_1, vw2_1, y_1 + h2_1 * yd1_1, z2_1, coef_mid_1, xrm_1, p)  # noqa: E501
    ab2_2, aw2_2, yd2_2, r2_2, __2 = _rates(xb_2 + h2_2 * vb_2, vb2_2, xw_2 + h2_2 * vw_2, vw2_2, y_2 + h2_2 * yd1_2, z2_2, coef_mid_2, xrm_2, p)  # noqa: E501
    ab2_3, aw2_3, yd2_3, r2_3, __3 = _rates(xb_3 + h2_3 * vb_3, vb2_3, xw_3 + h2_3 * vw_3, vw2_3, y_3 + h2_3 * yd1_3, z2_3, coef_mid_3, xrm_3, p)  # noqa: E501
    vb3_0 = vb_0 + h2_0 * ab2_0
    vb3_1 = vb_1 + h2_1 * ab2_1
    vb3_2 = vb_2 + h2_2 * ab2_2
    vb3_3 = vb_3 + h2_3 * ab2_3
    vw3_0 = vw_0 + h2_0 * aw2_0
    vw3_1 = vw_1 + h2_1 * aw2_1
    vw3_2 = vw_2 + h2_2 * aw2_2
    vw3_3 = vw_3 + h2_3 * aw2_3
    z3_0 = bouc_wen_z(z_0, h2_0 * r2_0, p) if mr else z_0
    z3_1 = bouc_wen_z(z_1, h2_1 * r2_1, p) if mr else z_1
    z3_2 = bouc_wen_z(z_2, h2_2 * r2_2, p) if mr else z_2
    z3_3 = bouc_wen_z(z_3, h2_3 * r2_3, p) if mr else z_3
    ab3_0, aw3_0, yd3_0, r3_0, __0 = _rates(xb_0 + h2_0 * vb2_0, vb3_0, xw_0 + h2_0 * vw2_0, vw3_0, y_0 + h2_0 * yd2_0, z3_0, coef_mid_0, xrm_0, p)  # noqa: E501
    ab3_1, aw3_1, yd3_1, r3_1, __1 = _rates(xb_1 + h2_1 * vb2_1, vb3_1, xw_1 + h2_1 * vw2_1, vw3_1, y_1 + h2_1 * yd2_1, z3_1, coef_mid_1, xrm_1, p)  # noqa: E501
    ab3_2, aw3_2, yd3_2, r3_2, __2 = _rates(xb_2 + h2_2 * vb2_2, vb3_2, xw_2 + h2_2 * vw2_2, vw3_2, y_2 + h2_2 * yd2_2, z3_2, coef_mid_2, xrm_2, p)  # noqa: E501
    ab3_3, aw3_3, yd3_3, r3_3, __3 = _rates(xb_3 + h2_3 * vb2_3, vb3_3, xw_3 + h2_3 * vw2_3, vw3_3, y_3 + h2_3 * yd2_3, z3_3, coef_mid_3, xrm_3, p)  # noqa: E501
    vb4_0 = vb_0 + h * ab3_0
    vb4_1 = vb_1 + h * ab3_1
    vb4_2 = vb_2 + h * ab3_2
    vb4_3 = vb_3 + h * ab3_3
    vw4_0 = vw_0 + h * aw3_0
    vw4_1 = vw_1 + h * aw3_1
    vw4_2 = vw_2 + h * aw3_2
    vw4_3 = vw_3 + h * aw3_3
    z4_0 = bouc_wen_z(z_0, h * r3_0, p) if mr else z_0
    z4_1 = bouc_wen_z(z_1, h * r3_1, p) if mr else z_1
    z4_2 = bouc_wen_z(z_2, h * r3_2, p) if mr else z_2
    z4_3 = bouc_wen_z(z_3, h * r3_3, p) if mr else z_3
    coef_end_0 = _coefficients(u_end_0, p)
    coef_end_1 = _coefficients(u_end_1, p)
    coef_end_2 = _coefficients(u_end_2, p)
    coef_end_3 = _coefficients(u_end_3, p)
    ab4_0, aw4_0, yd4_0, r4_0, __0 = _rates(xb_0 + h * vb3_0, vb4_0, xw_0 + h * vw3_0, vw4_0, y_0 + h * yd3_0, z4_0, coef_end_0, xr1_0, p)  # noqa: E501
    ab4_1, aw4_1, yd4_1, r4_1, __1 = _rates(xb_1 + h * vb3_1, vb4_1, xw_1 + h * vw3_1, vw4_1, y_1 + h * yd3_1, z4_1, coef_end_1, xr1_1, p)  # noqa: E501
    ab4_2, aw4_2, yd4_2, r4_2, __2 = _rates(xb_2 + h * vb3_2, vb4_2, xw_2 + h * vw3_2, vw4_2, y_2 + h * yd3_2, z4_2, coef_end_2, xr1_2, p)  # noqa: E501
    ab4_3, aw4_3, yd4_3, r4_3, __3 = _rates(xb_3 + h * vb3_3, vb4_3, xw_3 + h * vw3_3, vw4_3, y_3 + h * yd3_3, z4_3, coef_end_3, xr1_3, p)  # noqa: E501
    h6_0 = h / 6.0
    h6_1 = h / 6.0
    h6_2 = h / 6.0
    h6_3 = h / 6.0
    xb_0 += h6_0 * (vb_0 + 2.0 * vb2_0 + 2.0 * vb3_0 + vb4_0)
    xb_1 += h6_1 * (vb_1 + 2.0 * vb2_1 + 2.0 * vb3_1 + vb4_1)
    xb_2 += h6_2 * (vb_2 + 2.0 * vb2_2 + 2.0 * vb3_2 + vb4_2)
    xb_3 += h6_3 * (vb_3 + 2.0 * vb2_3 + 2.0 * vb3_3 + vb4_3)
    xw_0 += h6_0 * (vw_0 + 2.0 * vw2_0 + 2.0 * vw3_0 + vw4_0)
    xw_1 += h6_1 * (vw_1 + 2.0 * vw2_1 + 2.0 * vw3_1 + vw4_1)
    xw_2 += h6_2 * (vw_2 + 2.0 * vw2_2 + 2.0 * vw3_2 + vw4_2)
    xw_3 += h6_3 * (vw_3 + 2.0 * vw2_3 + 2.0 * vw3_3 + vw4_3)
    vb_0 += h6_0 * (ab1_0 + 2.0 * ab2_0 + 2.0 * ab3_0 + ab4_0)
    vb_1 += h6_1 * (ab1_1 + 2.0 * ab2_1 + 2.0 * ab3_1 + ab4_1)
    vb_2 += h6_2 * (ab1_2 + 2.0 * ab2_2 + 2.0 * ab3_2 + ab4_2)
    vb_3 += h6_3 * (ab1_3 + 2.0 * ab2_3 + 2.0 * ab3_3 + ab4_3)
    vw_0 += h6_0 * (aw1_0 + 2.0 * aw2_0 + 2.0 * aw3_0 + aw4_0)
    vw_1 += h6_1 * (aw1_1 + 2.0 * aw2_1 + 2.0 * aw3_1 + aw4_1)
    vw_2 += h6_2 * (aw1_2 + 2.0 * aw2_2 + 2.0 * aw3_2 + aw4_2)
    vw_3 += h6_3 * (aw1_3 + 2.0 * aw2_3 + 2.0 * aw3_3 + aw4_3)
    y_0 += h6_0 * (yd1_0 + 2.0 * yd2_0 + 2.0 * yd3_0 + yd4_0)
    y_1 += h6_1 * (yd1_1 + 2.0 * yd2_1 + 2.0 * yd3_1 + yd4_1)
    y_2 += h6_2 * (yd1_2 + 2.0 * yd2_2 + 2.0 * yd3_2 + yd4_2)
    y_3 += h6_3 * (yd1_3 + 2.0 * yd2_3 + 2.0 * yd3_3 + yd4_3)
    z_0 = bouc_wen_z(z_0, h6_0 * (r1_0 + 2.0 * r2_0 + 2.0 * r3_0 + r4_0), p) if mr else z_0
    z_1 = bouc_wen_z(z_1, h6_1 * (r1_1 + 2.0 * r2_1 + 2.0 * r3_1 + r4_1), p) if mr else z_1
    z_2 = bouc_wen_z(z_2, h6_2 * (r1_2 + 2.0 * r2_2 + 2.0 * r3_2 + r4_2), p) if mr else z_2
    z_3 = bouc_wen_z(z_3, h6_3 * (r1_3 + 2.0 * r2_3 + 2.0 * r3_3 + r4_3), p) if mr else z_3
    ab_0, aw_0, yd_0, r_0, fd_0 = _rates(xb_0, vb_0, xw_0, vw_0, y_0, z_0, coef_end_0, xr1_0, p)
    ab_1, aw_1, yd_1, r_1, fd_1 = _rates(xb_1, vb_1, xw_1, vw_1, y_1, z_1, coef_end_1, xr1_1, p)
    ab_2, aw_2, yd_2, r_2, fd_2 = _rates(xb_2, vb_2, xw_2, vw_2, y_2, z_2, coef_end_2, xr1_2, p)
    ab_3, aw_3, yd_3, r_3, fd_3 = _rates(xb_3, vb_3, xw_3, vw_3, y_3, z_3, coef_end_3, xr1_3, p)
    return (xb_0, vb_0, xw_0, vw_0, y_0, z_0, u_end_0, ab_0, aw_0, yd_0, r_0, fd_0), (xb_1, vb_1, xw_1, vw_1, y_1, z_1, u_end_1, ab_1, aw_1, yd_1, r_1, fd_1), (xb_2, vb_2, xw_2, vw_2, y_2, z_2, u_end_2, ab_2, aw_2, yd_2, r_2, fd_2), (xb_3, vb_3, xw_3, vw_3, y_3, z_3, u_end_3, ab_3, aw_3, yd_3, r_3, fd_3)  # noqa: E501


@njit(cache=True, error_model="numpy", inline="always")
def _advance4(states, rates, fds, volts, road, offsets, i, c, kk, b, h, e_half, mr, p):
    """Advance cars i..i+3 (block slots c..c+3) one substep; b = 2·(substep index) (generated)."""
    res = _substep4(
        states[i + 0, 0],
        states[i + 0, 1],
        states[i + 0, 2],
        states[i + 0, 3],
        states[i + 0, 4],
        states[i + 0, 5],
        states[i + 0, 6],
        rates[c + 0, 0],
        rates[c + 0, 1],
        rates[c + 0, 2],
        rates[c + 0, 3],
        volts[i + 0, kk],
        road[i + 0, offsets[i + 0] + b + 1],
        road[i + 0, offsets[i + 0] + b + 2],
        states[i + 1, 0],
        states[i + 1, 1],
        states[i + 1, 2],
        states[i + 1, 3],
        states[i + 1, 4],
        states[i + 1, 5],
        states[i + 1, 6],
        rates[c + 1, 0],
        rates[c + 1, 1],
        rates[c + 1, 2],
        rates[c + 1, 3],
        volts[i + 1, kk],
        road[i + 1, offsets[i + 1] + b + 1],
        road[i + 1, offsets[i + 1] + b + 2],
        states[i + 2, 0],
        states[i + 2, 1],
        states[i + 2, 2],
        states[i + 2, 3],
        states[i + 2, 4],
        states[i + 2, 5],
        states[i + 2, 6],
        rates[c + 2, 0],
        rates[c + 2, 1],
        rates[c + 2, 2],
        rates[c + 2, 3],
        volts[i + 2, kk],
        road[i + 2, offsets[i + 2] + b + 1],
        road[i + 2, offsets[i + 2] + b + 2],
        states[i + 3, 0],
        states[i + 3, 1],
        states[i + 3, 2],
        states[i + 3, 3],
        states[i + 3, 4],
        states[i + 3, 5],
        states[i + 3, 6],
        rates[c + 3, 0],
        rates[c + 3, 1],
        rates[c + 3, 2],
        rates[c + 3, 3],
        volts[i + 3, kk],
        road[i + 3, offsets[i + 3] + b + 1],
        road[i + 3, offsets[i + 3] + b + 2],
        h,
        e_half,
        mr,
        p,
    )
    r0 = res[0]
    for q in range(7):
        states[i + 0, q] = r0[q]
    for q in range(4):
        rates[c + 0, q] = r0[7 + q]
    fds[c + 0] = r0[11]
    r1 = res[1]
    for q in range(7):
        states[i + 1, q] = r1[q]
    for q in range(4):
        rates[c + 1, q] = r1[7 + q]
    fds[c + 1] = r1[11]
    r2 = res[2]
    for q in range(7):
        states[i + 2, q] = r2[q]
    for q in range(4):
        rates[c + 2, q] = r2[7 + q]
    fds[c + 2] = r2[11]
    r3 = res[3]
    for q in range(7):
        states[i + 3, q] = r3[q]
    for q in range(4):
        rates[c + 3, q] = r3[7 + q]
    fds[c + 3] = r3[11]


# fmt: on
# --- END GENERATED ---


@njit(cache=True, error_model="numpy", inline="always")
def _advance1(states, rates, fds, volts, road, offsets, i, c, kk, b, h, e_half, mr, p):
    """Advance car i (block slot c) one substep; b = 2·(substep index)."""
    base = offsets[i] + b
    xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = _substep(
        states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4], states[i, 5], states[i, 6],
        rates[c, 0], rates[c, 1], rates[c, 2], rates[c, 3], volts[i, kk], road[i, base + 1], road[i, base + 2],
        h, e_half, mr, p,
    )
    states[i, 0], states[i, 1], states[i, 2], states[i, 3] = xb, vb, xw, vw
    states[i, 4], states[i, 5], states[i, 6] = y, z, u
    rates[c, 0], rates[c, 1], rates[c, 2], rates[c, 3] = ab, aw, yd, r
    fds[c] = fd


@njit(cache=True, error_model="numpy", inline="always")
def _finish_interval(states, rates, fds, start, road, offsets, out, bad, i, c, kk, b, p):
    """End of a control interval for car i: flag it if non-finite (restoring its last finite state),
    else write its output record."""
    xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4],
                               states[i, 5], states[i, 6])
    ab, aw = rates[c, 0], rates[c, 1]
    if not (math.isfinite(xb) and math.isfinite(vb) and math.isfinite(xw) and math.isfinite(vw)
            and math.isfinite(y) and math.isfinite(z) and math.isfinite(ab) and math.isfinite(aw)):
        bad[i] = kk
        states[i] = start[c]  # report the last finite state
        return
    _record(out[i, kk], xb, vb, ab, xw, vw, aw, fds[c], y, z, u, road[i, offsets[i] + b + 2], p)


@njit(cache=True, error_model="numpy")
def _rollout_block(i0, i1, states, volts, road, offsets, h, m, p, out, bad):
    """Advance cars i0..i1−1 over all intervals; bad[i] = first non-finite interval of car i, or −1.

    Cars are the innermost loop, four at a time with their substeps interleaved (``_advance4``):
    their dependency chains are independent, so the processor overlaps them.
    """
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    mr = p[P_KIND] == KIND_MR
    nb = i1 - i0
    rates = np.empty((nb, 4))  # (a_B, a_W, ẏ, r) at each car's current state
    fds = np.empty(nb)  # damper force at each car's current state
    start = np.empty((nb, N_STATE))  # state at the start of the interval, kept for a failure report
    for c in range(nb):
        i = i0 + c
        bad[i] = -1
        ab, aw, yd, r, _ = _rates(states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4],
                                  states[i, 5], _coefficients(states[i, 6], p), road[i, offsets[i]], p)
        rates[c, 0], rates[c, 1], rates[c, 2], rates[c, 3] = ab, aw, yd, r
    for kk in range(volts.shape[1]):
        for c in range(nb):
            start[c] = states[i0 + c]
        for j in range(m):
            b = 2 * (kk * m + j)
            last = j == m - 1
            c = 0
            while c < nb:
                i = i0 + c
                if c + 4 <= nb and bad[i] < 0 and bad[i + 1] < 0 and bad[i + 2] < 0 and bad[i + 3] < 0:
                    _advance4(states, rates, fds, volts, road, offsets, i, c, kk, b, h, e_half, mr, p)
                    if last:
                        for q in range(4):
                            _finish_interval(states, rates, fds, start, road, offsets, out, bad, i + q, c + q, kk, b, p)
                    c += 4
                    continue
                if bad[i] < 0:
                    _advance1(states, rates, fds, volts, road, offsets, i, c, kk, b, h, e_half, mr, p)
                    if last:
                        _finish_interval(states, rates, fds, start, road, offsets, out, bad, i, c, kk, b, p)
                c += 1


# --- blocks of many cars: structure of arrays -------------------------------------------------------
# Rows of a block's scratch array W (one column per car). All of a block's data sit behind one
# pointer, so the compiler can prove the loops over cars free of aliasing and emit SIMD code.
(_XB, _VB, _XW, _VW, _Y, _Z, _U, _AB, _AW, _YD, _R, _FD, _XRM, _XR1, _V, _UM, _UE, _ZS, _DS, _RARE,
 _SVB, _SVW, _SAB, _SAW, _SYD, _SR, _KVB, _KVW, _KAB, _KAW, _KYD, _KR, _G0, _G1, _G2) = range(35)
_ROWS = 35
_SOA_CARS = 256  # columns of W: a compile-time constant, so the compiler sees fixed row offsets


@njit(cache=True, error_model="numpy", inline="always")
def _z_common(z0, ds, kpos, wpos):
    """``bouc_wen_z`` where z and ds share a sign (the β+γ branch), as SIMD lanes need it, and whether
    they do not (then ``_fix_z`` finishes the car). ``bouc_wen_z``'s last line, with ``_exp_small``."""
    sign = math.copysign(1.0, ds)
    zs = z0 * sign
    return sign * kpos * _riccati_lanes(zs / kpos, wpos * (ds * sign)), zs < 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _soa_rates(xb, vb, xw, vw, y, z, u, xr, q):
    """``_rates`` of an MR car at filtered voltage u, the parameters in the tuple q (``_rollout_soa``)."""
    c0 = q[0] + q[1] * u
    c1 = q[2] + q[3] * u
    return _rates_mr(xb, vb, xw, vw, y, z, c0, c1, q[4] + q[5] * u, 1.0 / (c0 + c1), xr, q[6], q[7], q[8], q[9],
                     q[10], q[11])


@njit(cache=True, error_model="numpy", inline="always")
def _middle_stage(W, nb, h2, h_next, kpos, wpos, q):
    """RK4's stage 2 or 3 for every car of a block: the rates half a substep on along the previous
    stage's slopes (rows _S*), which they then replace; the weighted sums (rows _K*) gain twice them;
    the next stage's z is mapped over ``h_next`` times the new stroke rate."""
    for c in range(nb):
        vb, vw = W[_VB, c], W[_VW, c]
        vbn = vb + h2 * W[_SAB, c]
        vwn = vw + h2 * W[_SAW, c]
        ab, aw, yd, r, _ = _soa_rates(W[_XB, c] + h2 * W[_SVB, c], vbn, W[_XW, c] + h2 * W[_SVW, c], vwn,
                                      W[_Y, c] + h2 * W[_SYD, c], W[_ZS, c], W[_UM, c], W[_XRM, c], q)
        W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c], W[_SR, c] = vbn, vwn, ab, aw, yd, r
        W[_KVB, c] = W[_KVB, c] + 2.0 * vbn
        W[_KVW, c] = W[_KVW, c] + 2.0 * vwn
        W[_KAB, c] = W[_KAB, c] + 2.0 * ab
        W[_KAW, c] = W[_KAW, c] + 2.0 * aw
        W[_KYD, c] = W[_KYD, c] + 2.0 * yd
        W[_KR, c] = W[_KR, c] + 2.0 * r
        ds = h_next * r
        zs, rare = _z_common(W[_Z, c], ds, kpos, wpos)
        W[_ZS, c], W[_DS, c], W[_RARE, c] = zs, ds, 1.0 if rare else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _fix_z(W, lanes, nb, p):
    """The cars whose stage z is against its stroke (z·ds < 0, about one in five on a rough road):
    gathered into the first columns of rows _G*, mapped there in one loop (SIMD) when β > γ, and
    written back; for β ≤ γ by ``bouc_wen_z`` one at a time."""
    n = 0
    for c in range(nb):
        if W[_RARE, c] != 0.0:
            lanes[n] = c
            n += 1
    if p[P_BNEG_KIND] > 0.0:
        for j in range(n):
            c = lanes[j]
            ds = W[_DS, c]
            sign = math.copysign(1.0, ds)
            W[_G0, j] = W[_Z, c] * sign
            W[_G1, j] = ds * sign
            W[_G2, j] = sign
        k, w, kpos, wpos = p[P_KNEG], p[P_WNEG], p[P_KPOS], p[P_WPOS]
        for j in range(n):
            W[_G0, j] = _z_against_lanes(W[_G0, j], W[_G1, j], W[_G2, j], k, w, kpos, wpos)
        for j in range(n):
            W[_ZS, lanes[j]] = W[_G0, j]
    else:
        for j in range(n):
            c = lanes[j]
            W[_ZS, c] = bouc_wen_z(W[_Z, c], W[_DS, c], p)


@njit(cache=True, error_model="numpy")
def _rollout_soa(i0, i1, states, volts, road, offsets, h, m, p, out, bad):
    """``_rollout_block`` for MR cars with the cars in the innermost loops (SIMD): each RK4 stage is
    one loop over the block's cars, then ``_fix_z`` maps the cars whose z runs against their stroke.
    ``_substep``'s operations in ``_substep``'s order, with the branch-free exp, log and atanh."""
    W = np.empty((_ROWS, _SOA_CARS))
    lanes = np.empty(_SOA_CARS, dtype=np.int64)
    for c0 in range(i0, i1, _SOA_CARS):
        _rollout_soa_chunk(c0, min(c0 + _SOA_CARS, i1), states, volts, road, offsets, h, m, p, out, bad, W, lanes)


@njit(cache=True, error_model="numpy", inline="always")
def _rollout_soa_chunk(i0, i1, states, volts, road, offsets, h, m, p, out, bad, W, lanes):
    """``_rollout_soa`` on at most ``_SOA_CARS`` cars, with the scratch array W."""
    nb = i1 - i0
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    h2 = 0.5 * h
    h6 = h / 6.0
    q = (p[P_C0A], p[P_C0B], p[P_C1A], p[P_C1B], p[P_ALA], p[P_ALB], p[P_K0], p[P_K1], p[P_KS], p[P_KT],
         p[P_INV_MB], p[P_INV_MW])  # parameters hoisted out of the loops
    kpos, wpos = p[P_KPOS], p[P_WPOS]
    for c in range(nb):
        i = i0 + c
        bad[i] = -1
        for k in range(N_STATE):
            W[k, c] = states[i, k]
    for c in range(nb):
        u = W[_U, c]
        ab, aw, yd, r, fd = _soa_rates(
            W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c], W[_Z, c], u, road[i0 + c, offsets[i0 + c]], q
        )
        W[_AB, c], W[_AW, c], W[_YD, c], W[_R, c], W[_FD, c] = ab, aw, yd, r, fd
    for kk in range(volts.shape[1]):
        for j in range(m):
            b = 2 * (kk * m + j)
            for c in range(nb):
                i = i0 + c
                W[_XRM, c] = road[i, offsets[i] + b + 1]
                W[_XR1, c] = road[i, offsets[i] + b + 2]
                W[_V, c] = volts[i, kk]
            for c in range(nb):  # stage 2's z; stage 1 as the "previous stage" and the sums' first terms
                v = W[_V, c]
                um = v + (W[_U, c] - v) * e_half
                W[_UM, c] = um
                W[_UE, c] = v + (um - v) * e_half
                W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c] = (W[_VB, c], W[_VW, c], W[_AB, c],
                                                                              W[_AW, c], W[_YD, c])
                W[_KVB, c], W[_KVW, c], W[_KAB, c] = W[_VB, c], W[_VW, c], W[_AB, c]
                W[_KAW, c], W[_KYD, c], W[_KR, c] = W[_AW, c], W[_YD, c], W[_R, c]
                ds = h2 * W[_R, c]
                zs, rare = _z_common(W[_Z, c], ds, kpos, wpos)
                W[_ZS, c], W[_DS, c], W[_RARE, c] = zs, ds, 1.0 if rare else 0.0
            _fix_z(W, lanes, nb, p)
            _middle_stage(W, nb, h2, h2, kpos, wpos, q)  # stage 2's rates, stage 3's z
            _fix_z(W, lanes, nb, p)
            _middle_stage(W, nb, h2, h, kpos, wpos, q)  # stage 3's rates, stage 4's z
            _fix_z(W, lanes, nb, p)
            for c in range(nb):  # stage 4's rates, the new state, its z
                vb, vw, ue = W[_VB, c], W[_VW, c], W[_UE, c]
                vb4 = vb + h * W[_SAB, c]
                vw4 = vw + h * W[_SAW, c]
                ab4, aw4, yd4, r4, _ = _soa_rates(
                    W[_XB, c] + h * W[_SVB, c],
                    vb4,
                    W[_XW, c] + h * W[_SVW, c],
                    vw4,
                    W[_Y, c] + h * W[_SYD, c],
                    W[_ZS, c],
                    ue,
                    W[_XR1, c],
                    q,
                )
                W[_XB, c] = W[_XB, c] + h6 * (W[_KVB, c] + vb4)
                W[_XW, c] = W[_XW, c] + h6 * (W[_KVW, c] + vw4)
                W[_VB, c] = vb + h6 * (W[_KAB, c] + ab4)
                W[_VW, c] = vw + h6 * (W[_KAW, c] + aw4)
                W[_Y, c] = W[_Y, c] + h6 * (W[_KYD, c] + yd4)
                W[_U, c] = ue
                ds = h6 * (W[_KR, c] + r4)
                zs, rare = _z_common(W[_Z, c], ds, kpos, wpos)
                W[_ZS, c], W[_DS, c], W[_RARE, c] = zs, ds, 1.0 if rare else 0.0
            _fix_z(W, lanes, nb, p)
            for c in range(nb):  # rates at the new state (first-same-as-last)
                W[_Z, c] = W[_ZS, c]
                ue = W[_U, c]
                ab, aw, yd, r, fd = _soa_rates(
                    W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c], W[_Z, c], ue, W[_XR1, c], q
                )
                W[_AB, c], W[_AW, c], W[_YD, c], W[_R, c], W[_FD, c] = ab, aw, yd, r, fd
        for c in range(nb):  # end of the interval: keep the finite cars, flag the others
            i = i0 + c
            if bad[i] >= 0:
                continue
            ok = True
            for k in (_XB, _VB, _XW, _VW, _Y, _Z, _AB, _AW):
                ok = ok and math.isfinite(W[k, c])
            if not ok:
                bad[i] = kk  # states[i] still holds the interval's start: the last finite state
                continue
            for k in range(N_STATE):
                states[i, k] = W[k, c]
            _record(out[i, kk], W[_XB, c], W[_VB, c], W[_AB, c], W[_XW, c], W[_VW, c], W[_AW, c], W[_FD, c],
                    W[_Y, c], W[_Z, c], W[_U, c], road[i, offsets[i] + 2 * (kk + 1) * m], p)


@njit(cache=True, error_model="numpy")
def _rollout_car(i, states, volts, road, offsets, h, m, p, out):
    """Advance car i over all intervals with its state in registers (the few-car path: one trajectory
    is a serial chain, so the lanes of ``_rollout_block`` cannot help it). Returns the first non-finite
    interval, or −1; the car's state then stays at the start of that interval."""
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    mr = p[P_KIND] == KIND_MR
    xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4],
                               states[i, 5], states[i, 6])
    ab, aw, yd, r, fd = _rates(xb, vb, xw, vw, y, z, _coefficients(u, p), road[i, offsets[i]], p)
    for kk in range(volts.shape[1]):
        for j in range(m):
            base = offsets[i] + 2 * (kk * m + j)
            xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = _substep(
                xb, vb, xw, vw, y, z, u, ab, aw, yd, r, volts[i, kk], road[i, base + 1], road[i, base + 2], h, e_half,
                mr, p,
            )
        if not (math.isfinite(xb) and math.isfinite(vb) and math.isfinite(xw) and math.isfinite(vw)
                and math.isfinite(y) and math.isfinite(z) and math.isfinite(ab) and math.isfinite(aw)):
            return kk
        states[i, 0], states[i, 1], states[i, 2], states[i, 3] = xb, vb, xw, vw
        states[i, 4], states[i, 5], states[i, 6] = y, z, u
        _record(out[i, kk], xb, vb, ab, xw, vw, aw, fd, y, z, u, road[i, offsets[i] + 2 * (kk + 1) * m], p)
    return -1


@njit(cache=True, error_model="numpy")
def _rollout_serial(states, volts, road, offsets, h, m, p, out, bad):
    for i in range(states.shape[0]):
        bad[i] = _rollout_car(i, states, volts, road, offsets, h, m, p, out)


@njit(cache=True, error_model="numpy", parallel=True)
def _rollout_parallel(states, volts, road, offsets, h, m, p, out, bad, n_blocks):
    n = states.shape[0]
    mr = p[P_KIND] == KIND_MR
    for b in prange(n_blocks):
        if mr:
            _rollout_soa(b * n // n_blocks, (b + 1) * n // n_blocks, states, volts, road, offsets, h, m, p, out, bad)
        else:
            _rollout_block(b * n // n_blocks, (b + 1) * n // n_blocks, states, volts, road, offsets, h, m, p, out, bad)


# Below this many cars the thread start-up of the parallel loop costs more than it saves.
PARALLEL_MIN_CARS = 64
# Cars per block of the parallel loop: small enough that a block's states stay in the L1 cache.
BLOCK_CARS = 256


def rollout(
    states: np.ndarray,
    volts: np.ndarray,
    road: np.ndarray,
    h: float,
    m: int,
    params: np.ndarray,
    out: np.ndarray | None = None,
    offsets: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Advance N cars in place over K control intervals of ``m`` substeps of ``h`` seconds each.

    states: (N, 7) float64, updated in place. volts: (N, K) command held over each interval.
    road: (N, L) road height at every half substep; car i reads from column ``offsets[i]`` (default 0)
    on, so L ≥ offsets[i] + 2·m·K + 1. params: the packed vector of ``QuarterCar.packed``.
    Returns ``(out, bad)``: out (N, K, 13) holds :data:`OUTPUT_NAMES` at the end of every interval;
    ``bad[i]`` is the first interval where car i went non-finite (its state then stays at the start of
    that interval), or −1.
    """
    n, k = volts.shape
    offsets = np.zeros(n, dtype=np.int64) if offsets is None else np.asarray(offsets, dtype=np.int64)
    need = 2 * m * k + 1
    if road.ndim != 2 or road.shape[0] != n or offsets.shape != (n,) or (offsets < 0).any():
        raise ValueError(f"road must have shape ({n}, L) and offsets shape ({n},), got {road.shape}, {offsets.shape}")
    if (offsets + need > road.shape[1]).any():
        raise ValueError(f"road must have shape {(n, 2 * m * k + 1)} past each offset, got {road.shape}")
    if out is None:
        out = np.empty((n, k, N_OUT))
    bad = np.empty(n, dtype=np.int64)
    step_unchecked(states, volts, road, offsets, h, m, params, out, bad)
    return out, bad


def step_unchecked(states, volts, road, offsets, h, m, params, out, bad) -> None:
    """:func:`rollout` without argument checks or allocation, for the environments' hot path."""
    n = states.shape[0]
    if n >= PARALLEL_MIN_CARS:
        n_blocks = max(numba.get_num_threads(), -(-n // BLOCK_CARS))
        _rollout_parallel(states, volts, road, offsets, float(h), int(m), params, out, bad, n_blocks)
    else:
        _rollout_serial(states, volts, road, offsets, float(h), int(m), params, out, bad)


@njit(cache=True, error_model="numpy")
def observe(states, road_now, p, out):
    """Output record (:data:`OUTPUT_NAMES`) of each car's current state, into ``out`` (N, 13)."""
    for i in range(states.shape[0]):
        xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3],
                                   states[i, 4], states[i, 5], states[i, 6])
        ab, aw, _, _, fd = _rates(xb, vb, xw, vw, y, z, _coefficients(u, p), road_now[i], p)
        _record(out[i], xb, vb, ab, xw, vw, aw, fd, y, z, u, road_now[i], p)
    return out
