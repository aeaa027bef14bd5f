"""Output between substeps (``simulate()`` sampling finer than it integrates): RK4's continuous extension.

Within a substep (or each piece of a split one) of length h_p from state S to state E, the states with a
rate in the record — x_B (ẋ_B = v_B), v_B (a_B), x_W (v_W), v_W (a_W) and y (ẏ) — are cubic Hermite
interpolants through their values and rates at both ends: C¹ across substeps, error O(h⁴) like the
step itself. z is not interpolated: it is mapped exactly (``stroke_map``) from its start value over the
interpolated internal stroke x_B − y, U is exact under the held command, and the accelerations and the
damper force come from the rates at the interpolated state, so every output is the model's own
function of a state. The substep's last output is its end state itself, bit for bit what the
rollouts give.

The substeps are a serial chain (latency-bound); the outputs between them do not depend on each other.
So the substeps of a chunk are taken first, their ends kept in the columns of a scratch array, and the
outputs at each fraction i/k of a substep are then computed for the whole chunk by loops over its
substeps that compile to SIMD instructions, as ``blocks`` steps many cars (the z map's common branch by
``stroke_map.z_common``, the rare lanes where z runs against its stroke by ``bouc_wen_z``). Substeps
split at a kink then have their outputs written again, piece by piece (:func:`_emit_substep`).
Measured on the benchmark's 5 s harmonic run (``benchmarks/bench_integrator.py``): the 4000 outputs
between the 1000 substeps took 0.124 ms written one at a time after each substep, about 0.05 ms so.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import KIND_MR, P_KIND, P_KPOS, P_SIGMA, P_WPOS, P_ZSPLIT, is_scratch
from .one_car import split_point, substep, two_pieces
from .rates import coefficients, finite, hoisted, rates, record, road_quadratic, road_rates
from .stroke_map import bouc_wen_z, z_common

# Rows of the scratch array W, one column per substep of a chunk. _XB … _R: the state and rates (x_B,
# v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, r) at the start of substep c (column c + 1: its end); _H1: the
# length of its first piece (the substep's own if it is not split) and _M: the state and rates at the
# split; _I*: the output at one fraction of every substep (interpolated state, z's stroke _DS from the
# substep's start and whether z runs against it, U, the road and its rate, the rates).
(_XB, _VB, _XW, _VW, _Y, _Z, _U, _AB, _AW, _YD, _R, _H1) = range(12)
_M = _H1 + 1
(_IXB, _IVB, _IXW, _IVW, _IY, _IZ, _DS, _RARE, _IU, _IXR, _IVR, _IAB, _IAW, _IFD) = range(_M + 11, _M + 25)
_ROWS = _IFD + 1
CHUNK = 256  # substeps per chunk: a compile-time constant, so the compiler sees fixed row offsets


@njit(cache=True, error_model="numpy", inline="always")
def _hermite(x0, d0, x1, d1, hp, th):
    """Cubic Hermite interpolant at fraction th of [0, hp] through values x0, x1 and slopes d0, d1."""
    th2 = th * th
    th3 = th2 * th
    return ((2.0 * th3 - 3.0 * th2 + 1.0) * x0 + (th3 - 2.0 * th2 + th) * hp * d0
            + (3.0 * th2 - 2.0 * th3) * x1 + (th3 - th2) * hp * d1)


@njit(cache=True, error_model="numpy")
def _called_bouc_wen_z(z0, ds, p):
    """``bouc_wen_z`` as a called function for the rare paths (lanes where z runs against its stroke,
    split substeps): inlined there, its branches cost compile time."""
    return bouc_wen_z(z0, ds, p)


@njit(cache=True, error_model="numpy", inline="always")
def _emit(s, e, hp, th, v, decay, road, mr, q, p, o):
    """Record into ``o`` the output at fraction th of a piece of length hp from state s to e (each as
    (x_B, v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, ...)); decay = e^(−σ·th·hp), U's filter over it; road
    = (x_r, ẋ_r) there."""
    xb = _hermite(s[0], s[1], e[0], e[1], hp, th)
    vb = _hermite(s[1], s[7], e[1], e[7], hp, th)
    xw = _hermite(s[2], s[3], e[2], e[3], hp, th)
    vw = _hermite(s[3], s[8], e[3], e[8], hp, th)
    y = _hermite(s[4], s[9], e[4], e[9], hp, th)
    z = _called_bouc_wen_z(s[5], (xb - y) - (s[0] - s[4]), p) if mr else s[5]
    u = v + (s[6] - v) * decay
    ab, aw, _, _, fd = rates(mr, xb, vb, xw, vw, y, z, coefficients(u, q), road, q)
    record(o, xb, vb, ab, xw, vw, aw, fd, y, z, u, road, q)


@njit(cache=True, error_model="numpy", inline="always")
def _column(W, row, c):
    """The state and rates kept in rows row … row + 10 of column c of W."""
    return (W[row, c], W[row + 1, c], W[row + 2, c], W[row + 3, c], W[row + 4, c], W[row + 5, c],
            W[row + 6, c], W[row + 7, c], W[row + 8, c], W[row + 9, c], W[row + 10, c])


@njit(cache=True, error_model="numpy", inline="always")
def _keep(W, row, c, x):
    """Rows row … row + 10 of column c of W hold the state and rates x (as ``one_car.substep`` returns
    them)."""
    W[row, c], W[row + 1, c], W[row + 2, c], W[row + 3, c], W[row + 4, c], W[row + 5, c] = x[:6]
    W[row + 6, c], W[row + 7, c], W[row + 8, c], W[row + 9, c], W[row + 10, c] = x[6:11]


@njit(cache=True, error_model="numpy")  # called, not inlined: rare, and it would bloat the hot loop
def _emit_substep(W, c, j, volts, road, road_out, h, k, decay, mr, q, p, out):
    """The outputs inside substep j (column c of W) one at a time, in its two pieces if it is split."""
    inv_h = 1.0 / h
    hk = h / k
    sigma = p[P_SIGMA]
    h1 = W[_H1, c]
    start, mid, end = _column(W, _XB, c), _column(W, _M, c), _column(W, _XB, c + 1)
    if h1 >= h:
        mid = end
    b, a = road_quadratic(road[2 * j], road[2 * j + 1], road[2 * j + 2])
    for i in range(1, k):
        ti = i * hk
        rd = (road_out[j * k + i], (b + 2.0 * a * i / k) * inv_h if q[17] else 0.0)
        if ti <= h1:
            _emit(start, mid, h1, ti / h1, volts[j], decay[i], rd, mr, q, p, out[j * k + i - 1])
        else:
            _emit(mid, end, h - h1, (ti - h1) / (h - h1), volts[j], math.exp(-sigma * (ti - h1)), rd, mr, q,
                  p, out[j * k + i - 1])


@njit(cache=True, error_model="numpy", inline="always")
def _interpolate(W, c, h, th):
    """Rows _I* of column c: the Hermite interpolants at fraction th of substep c; returns (x_B, y)."""
    xb = _hermite(W[_XB, c], W[_VB, c], W[_XB, c + 1], W[_VB, c + 1], h, th)
    y = _hermite(W[_Y, c], W[_YD, c], W[_Y, c + 1], W[_YD, c + 1], h, th)
    W[_IXB, c], W[_IY, c] = xb, y
    W[_IVB, c] = _hermite(W[_VB, c], W[_AB, c], W[_VB, c + 1], W[_AB, c + 1], h, th)
    W[_IXW, c] = _hermite(W[_XW, c], W[_VW, c], W[_XW, c + 1], W[_VW, c + 1], h, th)
    W[_IVW, c] = _hermite(W[_VW, c], W[_AW, c], W[_VW, c + 1], W[_AW, c + 1], h, th)
    return xb, y


@njit(cache=True, error_model="numpy", inline="always")
def _lanes(W, nb, j0, volts, road, road_out, h, k, decay, mr, q, p, out):
    """The outputs inside substeps j0 … j0 + nb − 1 (columns 0 … nb − 1 of W), each substep as one
    piece; ``mr`` a constant. Every loop but two (the rare lanes' z map, the stores of the records) is
    free of conditions, so it compiles to SIMD instructions."""
    kpos, wpos = p[P_KPOS], p[P_WPOS]
    inv_h = 1.0 / h
    for i in range(1, k):
        th = i / k
        if mr:
            for c in range(nb):
                xb, y = _interpolate(W, c, h, th)
                ds = (xb - y) - (W[_XB, c] - W[_Y, c])
                zs, rare = z_common(W[_Z, c], ds, kpos, wpos)
                W[_IZ, c], W[_DS, c], W[_RARE, c] = zs, ds, 1.0 if rare else 0.0
            for c in range(nb):  # z against its stroke: the full map, one at a time
                if W[_RARE, c] != 0.0:
                    W[_IZ, c] = _called_bouc_wen_z(W[_Z, c], W[_DS, c], p)
        else:
            for c in range(nb):
                _interpolate(W, c, h, th)
                W[_IZ, c] = W[_Z, c]
        for c in range(nb):  # apart from the loops above: its reads across outputs would keep those scalar
            j = j0 + c
            v = volts[j]
            W[_IU, c] = v + (W[_U, c] - v) * decay[i]
            W[_IXR, c] = road_out[j * k + i]
        if q[17]:  # the road's rate (only the tire damping reads it), from its quadratic over the substep
            for c in range(nb):
                j = j0 + c
                b, a = road_quadratic(road[2 * j], road[2 * j + 1], road[2 * j + 2])
                W[_IVR, c] = (b + 2.0 * a * i / k) * inv_h
        else:
            for c in range(nb):
                W[_IVR, c] = 0.0
        for c in range(nb):
            ab, aw, _, _, fd = rates(mr, W[_IXB, c], W[_IVB, c], W[_IXW, c], W[_IVW, c], W[_IY, c], W[_IZ, c],
                                     coefficients(W[_IU, c], q), (W[_IXR, c], W[_IVR, c]), q)
            W[_IAB, c], W[_IAW, c], W[_IFD, c] = ab, aw, fd
        for c in range(nb):
            record(out[(j0 + c) * k + i - 1], W[_IXB, c], W[_IVB, c], W[_IAB, c], W[_IXW, c], W[_IVW, c],
                   W[_IAW, c], W[_IFD, c], W[_IY, c], W[_IZ, c], W[_IU, c], (W[_IXR, c], W[_IVR, c]), q)


# _lanes for each damper, compiled on their own (inlined into rollout_dense, they doubled its compile
# time).
@njit(cache=True, error_model="numpy")
def _lanes_mr(W, nb, j0, volts, road, road_out, h, k, decay, q, p, out):
    if is_scratch(W, _ROWS, CHUNK + 1):
        _lanes(W, nb, j0, volts, road, road_out, h, k, decay, True, q, p, out)


@njit(cache=True, error_model="numpy")
def _lanes_passive(W, nb, j0, volts, road, road_out, h, k, decay, q, p, out):
    if is_scratch(W, _ROWS, CHUNK + 1):
        _lanes(W, nb, j0, volts, road, road_out, h, k, decay, False, q, p, out)


@njit(cache=True, error_model="numpy")
def rollout_dense(state, volts, road, road_out, h, k, p, out):
    """One car over ``volts.size`` substeps of h, command volts[j] held over substep j, recording the
    output every h/k: out[j·k + i − 1] at h·(j + i/k), i = 1…k.

    road: the height at every half substep (2·len(volts) + 1 samples); road_out: at every output time
    from 0 (k·len(volts) + 1). ``state`` (7,) is updated in place. Returns the first non-finite substep,
    or −1; the state then stays at the start of that substep (whose outputs are not written).
    """
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    mr = p[P_KIND] == KIND_MR
    split = p[P_ZSPLIT] != 0.0
    q = hoisted(p)
    xb, vb, xw, vw, y, z, u = state[0], state[1], state[2], state[3], state[4], state[5], state[6]
    inv_h = 1.0 / h
    ab, aw, yd, r, fd = rates(mr, xb, vb, xw, vw, y, z, coefficients(u, q),
                              (road[0], road_rates(road[0], road[1], road[2], inv_h)[0]), q)
    decay = np.empty(k)  # U's filter over i/k of a substep
    for i in range(k):
        decay[i] = math.exp(-p[P_SIGMA] * i * (h / k))
    W = np.empty((_ROWS, CHUNK + 1))
    n = volts.size
    for j0 in range(0, n, CHUNK):
        _keep(W, _XB, 0, (xb, vb, xw, vw, y, z, u, ab, aw, yd, r))
        bad = -1
        n_split = 0
        for j in range(j0, min(j0 + CHUNK, n)):
            c = j - j0
            v = volts[j]
            x0, xm, x1 = road[2 * j], road[2 * j + 1], road[2 * j + 2]
            vr0, vrm, vr1 = road_rates(x0, xm, x1, inv_h) if q[17] else (0.0, 0.0, 0.0)
            start = (xb, vb, xw, vw, y, z, u, ab, aw, yd, r)
            end = substep(xb, vb, xw, vw, y, z, u, ab, aw, yd, r, v, (xm, vrm), (x1, vr1), h, e_half, mr, q, p)
            t = split_point(start, x0, vr0, end[0], end[2], end[3], end[10], x1, vr1, q) if split else 2.0
            W[_H1, c] = h
            if t < 1.0:  # the substep crosses a kink: two pieces
                mid, end = two_pieces(start, t, v, x0, xm, x1, h, mr, q, p)
                W[_H1, c] = t * h
                _keep(W, _M, c, mid)
                n_split += 1
            xb, vb, xw, vw, y, z, u, ab, aw, yd, r, fd = end
            if not finite(xb, vb, xw, vw, y, z, ab, aw):
                bad = j
                break
            state[0], state[1], state[2], state[3], state[4], state[5], state[6] = xb, vb, xw, vw, y, z, u
            _keep(W, _XB, c + 1, end)
            record(out[j * k + k - 1], xb, vb, ab, xw, vw, aw, fd, y, z, u, (x1, vr1), q)
        nb = (bad if bad >= 0 else min(j0 + CHUNK, n)) - j0
        if mr:
            _lanes_mr(W, nb, j0, volts, road, road_out, h, k, decay, q, p, out)
        else:
            _lanes_passive(W, nb, j0, volts, road, road_out, h, k, decay, q, p, out)
        for c in range(nb if n_split > 0 else 0):  # the split substeps again, piece by piece
            if W[_H1, c] < h:
                _emit_substep(W, c, j0 + c, volts, road, road_out, h, k, decay, mr, q, p, out)
        if bad >= 0:
            return bad
    return -1
