"""Exp, log and atanh without library calls or branches, so loops over cars compile to SIMD code."""

from __future__ import annotations

from numba import njit

# e^y by Cody-Waite reduction, y = k·ln 2 + r with |r| ≤ ln 2 / 2, a degree-13 Taylor polynomial of e^r
# (truncation < 1e-17) and 2^k built from k's bits: no library call and no branch, so the loop over a
# block's cars compiles to SIMD instructions (a call to exp would keep it scalar). Within 2 ulp of exp.
LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that k·LN2_HI is exact for k < 2^11
LN2_LO = 1.90821492927058770002e-10
INV_LN2 = 1.4426950408889634
EXP_Y_MAX = 40.0  # the callers need e^y only up to y = 40 (tanh(20) = 1 in double precision)


@njit(cache=True, error_model="numpy", inline="always")
def exp_small(y: float) -> float:
    """e^y for 0 ≤ y ≤ 40."""
    k = int(y * INV_LN2 + 0.5)
    r = (y - k * LN2_HI) - k * LN2_LO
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
def log_ge1(x: float) -> float:
    """ln x for 1 ≤ x < 2^64, branch-free like ``exp_small``: x = 2^e·f with f in (√½, √2] by exact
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
    return e * LN2_HI + (e * LN2_LO + 2.0 * t * atanh_series(t * t))


@njit(cache=True, error_model="numpy", inline="always")
def atanh_series(t2: float) -> float:
    """(atanh t)/t = Σ t^(2j)/(2j + 1), j ≤ 10, for t² = t2 ≤ 0.03 (truncation < 1e-17)."""
    q = 1.0 / 21.0
    for d in (19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0):
        q = q * t2 + 1.0 / d
    return q * t2 + 1.0


@njit(cache=True, error_model="numpy", inline="always")
def atanh_unit(a: float) -> float:
    """atanh a for 0 ≤ a < 1, branch-free (4 ulp): its series near 0, ½·ln((1 + a)/(1 − a)) beyond."""
    near = a * atanh_series(a * a)
    far = 0.5 * log_ge1(max((1.0 + a) / (1.0 - a), 1.0))
    return near if a < 0.17 else far
