"""Few cars (``simulate``, the single env, a small vector env), one at a time with the state in
registers: one trajectory is a serial chain of exp, division and multiply-adds, so latency rules and
the library exp serves best."""

from __future__ import annotations

import math

from numba import njit, prange

from .layout import KIND_MR, P_KIND, P_KPOS, P_SIGMA, P_ZSPLIT, ZSPLIT_REFINED
from .rates import coefficients, finite, hoisted, rates, record, road_quadratic, road_rates
from .rk4 import increment, stage, weighted
from .stroke_map import bouc_wen_z


@njit(cache=True, error_model="numpy", inline="always")
def substep(xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1, v, rm, r1_road, h, e_half, mr, q, p):
    """One RK4 substep of h (``rk4``) with command v held; rm, r1_road the road (x_r, ẋ_r) at its middle
    and end.

    (ab1, aw1, yd1, r1) are the rates at the start (first-same-as-last: the caller passes the rates
    this function returned for the previous substep). Returns the new state and its rates, f_d included.
    """
    h2 = 0.5 * h
    u_mid = v + (u - v) * e_half  # U is exact under the held command: U(τ) = v + (U₀ − v)·e^(−στ)
    u_end = v + (u_mid - v) * e_half
    coef_mid = coefficients(u_mid, q)
    z2 = bouc_wen_z(z, h2 * r1, p) if mr else z
    vb2, vw2, ab2, aw2, yd2, r2 = stage(mr, xb, vb, xw, vw, y, (vb, vw, ab1, aw1, yd1), h2, z2, coef_mid, rm, q)
    z3 = bouc_wen_z(z, h2 * r2, p) if mr else z
    vb3, vw3, ab3, aw3, yd3, r3 = stage(mr, xb, vb, xw, vw, y, (vb2, vw2, ab2, aw2, yd2), h2, z3, coef_mid, rm, q)
    z4 = bouc_wen_z(z, h * r3, p) if mr else z
    coef_end = coefficients(u_end, q)
    vb4, vw4, ab4, aw4, yd4, r4 = stage(mr, xb, vb, xw, vw, y, (vb3, vw3, ab3, aw3, yd3), h, z4, coef_end, r1_road, q)
    h6 = h / 6.0
    xb = xb + increment(weighted(vb, vb2, vb3), vb4, h6)
    xw = xw + increment(weighted(vw, vw2, vw3), vw4, h6)
    vb = vb + increment(weighted(ab1, ab2, ab3), ab4, h6)
    vw = vw + increment(weighted(aw1, aw2, aw3), aw4, h6)
    y = y + increment(weighted(yd1, yd2, yd3), yd4, h6)
    if mr:
        z = bouc_wen_z(z, increment(weighted(r1, r2, r3), r4, h6), p)
    ab, aw, yd, r, fd = rates(mr, xb, vb, xw, vw, y, z, coef_end, r1_road, q)
    return xb, vb, xw, vw, y, z, u_end, ab, aw, yd, r, fd


@njit(cache=True, error_model="numpy")
def called_substep(xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1, v, rm, r1_road, h, e_half, mr, q, p):
    """:func:`substep` as a called function, for the rare paths that take two of them (:func:`two_pieces`):
    inlined there, numba took 50 s to compile the split path alone (5 s this way). Same arithmetic, same
    bits."""
    return substep(xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1, v, rm, r1_road, h, e_half, mr, q, p)


@njit(cache=True, error_model="numpy", inline="always")
def split_point(start, xr0, vr0, end_xb, end_xw, end_vw, end_r, xr1, vr1, q) -> float:
    """Where a substep from ``start`` crosses a kink of the model, as a fraction of it, or 2.0 if it
    crosses none: the internal stroke reversing (the stroke rate r changes sign; the Bouc-Wen branch
    changes, z(s) has a kink), the tire leaving or touching the road (its load changes sign, with
    lift-off) or the suspension reaching or leaving a stop. Each crossing is placed where its
    quantity, taken as linear in time, passes zero; the earliest counts."""
    r0 = start[10]
    t = r0 / (r0 - end_r) if r0 * end_r < 0.0 else 2.0
    if q[13]:
        g0 = q[14] + q[9] * (xr0 - start[2]) + q[18] * (vr0 - start[3])
        g1 = q[14] + q[9] * (xr1 - end_xw) + q[18] * (vr1 - end_vw)
        if g0 * g1 < 0.0:
            t = min(t, g0 / (g0 - g1))
    e0 = abs(start[0] - start[2]) - q[15]  # past the stops (inf: never)
    e1 = abs(end_xb - end_xw) - q[15]
    if e0 * e1 < 0.0:
        t = min(t, e0 / (e0 - e1))
    return t


@njit(cache=True, error_model="numpy", inline="always")
def two_pieces(start, t, v, xr0, xrm, xr1, h, mr, q, p):
    """A substep that crosses a kink (:func:`split_point`) at fraction ``t``, as two substeps split there:
    (the state and rates at the split, at the end), each as :func:`substep` returns them.

    RK4 loses its order across a kink; each piece is smooth. The road in between is the quadratic
    through its samples at the start, middle and end. Both pieces tend to the whole substep as the
    kink nears an end, so the result is continuous in the quantities that place it. ``start``: the
    substep's start (x_B, v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, r).
    """
    xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1 = start
    b, a = road_quadratic(xr0, xrm, xr1)
    inv_h = 1.0 / h
    sigma = p[P_SIGMA]
    h1 = t * h
    r = called_substep(xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1, v,
                       (xr0 + 0.5 * t * (b + 0.5 * t * a), (b + t * a) * inv_h),
                       (xr0 + t * (b + t * a), (b + 2.0 * t * a) * inv_h), h1, math.exp(-sigma * 0.5 * h1), mr, q, p)
    h2 = h - h1
    tm = 0.5 * (1.0 + t)
    return r, called_substep(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], v,
                             (xr0 + tm * (b + tm * a), (b + 2.0 * tm * a) * inv_h), (xr1, (b + 2.0 * a) * inv_h),
                             h2, math.exp(-sigma * 0.5 * h2), mr, q, p)


@njit(cache=True, error_model="numpy")  # not inlined: rare, and it would bloat the hot loop
def in_two_pieces(start, t, v, xr0, xrm, xr1, h, mr, q, p):
    """The end of :func:`two_pieces`: what the rollouts need."""
    return two_pieces(start, t, v, xr0, xrm, xr1, h, mr, q, p)[1]


@njit(cache=True, error_model="numpy", inline="always")
def _piece(start, v, lo, hi, xr0, b, a, h, mr, q, p, kinks):
    """The part [lo, hi] (fractions) of a substep of h as a substep of its own, its road the quadratic
    x0 + b·τ + a·τ² of the whole one; with ``kinks``, split at a kink it crosses. Returns (its result as
    :func:`substep`'s, whether it was split)."""
    hp = (hi - lo) * h
    f = 0.5 * (lo + hi)
    x0, xm, x1 = xr0 + lo * (b + lo * a), xr0 + f * (b + f * a), xr0 + hi * (b + hi * a)
    vr0, vrm, vr1 = road_rates(x0, xm, x1, 1.0 / hp) if q[17] else (0.0, 0.0, 0.0)
    r = called_substep(start[0], start[1], start[2], start[3], start[4], start[5], start[6], start[7], start[8],
                       start[9], start[10], v, (xm, vrm), (x1, vr1), hp, math.exp(-p[P_SIGMA] * 0.5 * hp), mr, q, p)
    t = split_point(start, x0, vr0, r[0], r[2], r[3], r[10], x1, vr1, q) if kinks else 2.0
    return (in_two_pieces(start, t, v, x0, xm, x1, hp, mr, q, p), True) if t < 1.0 else (r, False)


@njit(cache=True, error_model="numpy", inline="always")
def _swings(start, end, p) -> bool:
    """Whether z moved by more than its saturation value k₊ = √(A/(β + γ)) from ``start`` to ``end``."""
    return abs(end[5] - start[5]) > p[P_KPOS]


@njit(cache=True, error_model="numpy")  # not inlined: rare, and it would bloat the hot loop
def in_refined(start, t, v, xr0, xrm, xr1, h, mr, q, p):
    """A substep split at a kink at fraction t < 1 (:func:`two_pieces`), or one that crosses none but in
    which z swings (:func:`_swings`; t ≥ 1) in two halves each split at a kink it crosses; either way a
    piece in which z swings (and, for a half, that crosses no kink) is redone in two halves of its own,
    each split at a kink. Returns what :func:`substep` returns.

    After a stroke reversal z swings from one saturation to the other over a stroke of about 2k₊/A
    (34 µm for Table 1's damper), well within 1 ms on a road: the damper force follows that sigmoid, and
    RK4's stage samples at a 5 ms substep's start, middle and end integrate it poorly. Measured on the
    rough bang-bang test (every 10 ms sample against Radau): v1 1.26 % of its peak off with the kink
    split alone, 0.43 % so; every substep halved would give 0.14 %."""
    b, a = road_quadratic(xr0, xrm, xr1)
    kink = t < 1.0
    cut = t if kink else 0.5
    s = start
    r = start + (0.0,)  # noqa: RUF005 (numba) typed as the substep result; set by the loop below
    for k in range(2):
        lo, hi = (0.0, cut) if k == 0 else (cut, 1.0)
        r, split = _piece(s, v, lo, hi, xr0, b, a, h, mr, q, p, not kink)
        if not split and _swings(s, r, p):
            m = 0.5 * (lo + hi)
            r = _piece(s, v, lo, m, xr0, b, a, h, mr, q, p, True)[0]
            r = _piece((r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10]), v, m, hi, xr0, b, a,
                       h, mr, q, p, True)[0]
        s = (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10])
    return r


@njit(cache=True, error_model="numpy")
def rollout_car(i, states, volts, road, offsets, h, m, p, out):
    """Advance car i over all intervals. Returns the first non-finite interval, or −1; the car's state
    then stays at the start of that interval."""
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    mr = p[P_KIND] == KIND_MR
    split = p[P_ZSPLIT] != 0.0  # substeps that cross a kink go in two pieces (in_two_pieces)
    refine = p[P_ZSPLIT] == ZSPLIT_REFINED  # and pieces where z swings, in halves (in_refined)
    kpos = p[P_KPOS]
    q = hoisted(p)
    inv_h = 1.0 / h
    xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3], states[i, 4],
                               states[i, 5], states[i, 6])
    o = offsets[i]
    vr1 = road_rates(road[i, o], road[i, o + 1], road[i, o + 2], inv_h)[0]
    ab, aw, yd, r, fd = rates(mr, xb, vb, xw, vw, y, z, coefficients(u, q), (road[i, o], vr1), q)
    for kk in range(volts.shape[1]):
        for j in range(m):
            base = o + 2 * (kk * m + j)
            x0, xm, x1 = road[i, base], road[i, base + 1], road[i, base + 2]
            # the road's rates only for a car that reads them (the paper's car keeps its loop as it was)
            vr0, vrm, vr1 = road_rates(x0, xm, x1, inv_h) if q[17] else (0.0, 0.0, 0.0)
            start = (xb, vb, xw, vw, y, z, u, ab, aw, yd, r)
            xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = substep(
                xb, vb, xw, vw, y, z, u, ab, aw, yd, r, volts[i, kk], (xm, vrm), (x1, vr1), h, e_half, mr, q, p,
            )
            if split:
                t = split_point(start, x0, vr0, xb, xw, vw, r, x1, vr1, q)
                if refine and (t < 1.0 or abs(z - start[5]) > kpos):  # a kink, or z swings (_swings)
                    xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = in_refined(
                        start, t, volts[i, kk], x0, xm, x1, h, mr, q, p
                    )
                elif t < 1.0:
                    xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = in_two_pieces(
                        start, t, volts[i, kk], x0, xm, x1, h, mr, q, p
                    )
        if not finite(xb, vb, xw, vw, y, z, ab, aw):
            return kk
        states[i, 0], states[i, 1], states[i, 2], states[i, 3] = xb, vb, xw, vw
        states[i, 4], states[i, 5], states[i, 6] = y, z, u
        record(out[i, kk], xb, vb, ab, xw, vw, aw, fd, y, z, u, (road[i, o + 2 * (kk + 1) * m], vr1), q)
    return -1


@njit(cache=True, error_model="numpy")
def rollout_serial(states, volts, road, offsets, h, m, p, out, bad):
    """:func:`rollout_car` for every car; bad[i] its result."""
    for i in range(states.shape[0]):
        bad[i] = rollout_car(i, states, volts, road, offsets, h, m, p, out)


@njit(cache=True, error_model="numpy", parallel=True)
def rollout_cars_parallel(states, volts, road, offsets, h, m, p, out, bad):
    """:func:`rollout_serial` with the cars shared among the threads: the one-car path at batch sizes, which
    benchmarks/bench_refine.py sets beside the blocks (the env's path)."""
    for i in prange(states.shape[0]):
        bad[i] = rollout_car(i, states, volts, road, offsets, h, m, p, out)
