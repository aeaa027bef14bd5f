"""Batches of cars (from ``rollout.PARALLEL_MIN_CARS`` on), by blocks on all cores, each block in
structure-of-arrays form so every RK4 stage is one loop over up to ``SOA_CARS`` cars that compiles to
SIMD instructions.

The loops need exp, log and atanh without library calls or branches (``branch_free``, within 4 ulp of
the library's), so an MR car's trajectory differs from the one-car path's by rounding only; the cars
whose z runs against their stroke (about one in five on a rough road) are gathered and mapped in a
second SIMD loop (:func:`fix_z`). Passive cars take no z map and no exp: bit-identical to the one-car
path. Substeps that cross a kink (v1) are redone in two pieces for the cars that need it, gathered
and stepped together (:func:`_split_pieces`) by the same SIMD substep as the whole block.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .layout import (
    KIND_MR,
    N_STATE,
    P_BNEG_KIND,
    P_KIND,
    P_KNEG,
    P_KPOS,
    P_SIGMA,
    P_WNEG,
    P_WPOS,
    P_ZSPLIT,
    ZSPLIT_REFINED,
    is_scratch,
)
from .one_car import split_point
from .rates import coefficients, finite, hoisted, rates, record, road_quadratic, road_rates
from .rk4 import add_twice, increment, stage
from .stroke_map import bouc_wen_z, z_against_lanes, z_common

# Rows of a block's scratch array W (one column per car). All of a block's data sit behind one
# pointer, so the compiler can prove the loops over cars free of aliasing and emit SIMD code.
# _S*: the previous stage's slopes; _K*: the weighted sums K1 + 2K2 + 2K3; _G*: gathered rare lanes.
# _X0 on: a substep's start (x_B, v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, r), kept where substeps that
# cross a kink are redone in two pieces (``one_car.in_two_pieces``). _VRM, _VR1: the road's rate at the
# substep's middle and end, filled only for a car beyond the paper's (q[17]: only tire damping reads it).
(_XB, _VB, _XW, _VW, _Y, _Z, _U, _AB, _AW, _YD, _R, _FD, _XRM, _XR1, _V, _UM, _UE, _ZS, _DS, _RARE,
 _SVB, _SVW, _SAB, _SAW, _SYD, _KVB, _KVW, _KAB, _KAW, _KYD, _KR, _G0, _G1, _G2, _VRM, _VR1, _X0) = range(37)
# _HH, _EH: a column's own substep and U's factor over half of it (the pieces of split substeps); _T:
# where its substep is split, as a fraction of it
_HH, _EH, _T = _X0 + 11, _X0 + 12, _X0 + 13
_ROWS = _T + 1
SOA_CARS = 256  # columns of W: a compile-time constant, so the compiler sees fixed row offsets


@njit(cache=True, error_model="numpy", inline="always")
def _map_z(W, c, ds, kpos, wpos):
    """The stage z of car c over stroke ds on the common branch; flags the car if it needs ``fix_z``."""
    zs, rare = z_common(W[_Z, c], ds, kpos, wpos)
    W[_ZS, c], W[_DS, c], W[_RARE, c] = zs, ds, 1.0 if rare else 0.0


# fix_z is called, not inlined: it runs once per stage of a whole block (the call costs nothing there),
# and inlined at its call sites it made the block path take ~55 s to compile instead of ~20 s; same
# arithmetic, same bits.
@njit(cache=True, error_model="numpy")
def fix_z(W, lanes, nb, p):
    """The cars whose stage z is against its stroke (z·ds < 0): gathered into the first columns of rows
    _G*, mapped there in one loop (SIMD) when β > γ, and written back; for β ≤ γ by ``bouc_wen_z`` one
    at a time."""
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
            W[_G0, j] = z_against_lanes(W[_G0, j], W[_G1, j], W[_G2, j], k, w, kpos, wpos)
        for j in range(n):
            W[_ZS, lanes[j]] = W[_G0, j]
    else:
        for j in range(n):
            c = lanes[j]
            W[_ZS, c] = bouc_wen_z(W[_Z, c], W[_DS, c], p)


@njit(cache=True, error_model="numpy", inline="always")
def _middle_stage(W, nb, h, next_full, per_lane, kpos, wpos, q, mr):
    """RK4's stage 2 or 3 for every car of a block: the slopes half a substep on along the previous
    stage's (rows _S*), which they then replace; the sums (rows _K*) gain twice them; the next stage's
    z is mapped over half the substep (or the whole one: ``next_full``) times the new stroke rate. The
    substep is h, or each column's own (row _HH) with ``per_lane``; both flags are constants."""
    for c in range(nb):
        hc = W[_HH, c] if per_lane else h
        h2 = 0.5 * hc
        vbn, vwn, ab, aw, yd, r = stage(mr, W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c],
                                        (W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c]), h2,
                                        W[_ZS, c], coefficients(W[_UM, c], q), (W[_XRM, c], W[_VRM, c]), q)
        W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c] = vbn, vwn, ab, aw, yd
        W[_KVB, c] = add_twice(W[_KVB, c], vbn)
        W[_KVW, c] = add_twice(W[_KVW, c], vwn)
        W[_KAB, c] = add_twice(W[_KAB, c], ab)
        W[_KAW, c] = add_twice(W[_KAW, c], aw)
        W[_KYD, c] = add_twice(W[_KYD, c], yd)
        W[_KR, c] = add_twice(W[_KR, c], r)
        if mr:
            _map_z(W, c, (hc if next_full else h2) * r, kpos, wpos)


# Called, not inlined: it runs for the whole block (the call costs nothing there), and inlined into the
# block path and into _split_pieces it made the block path take 56 s to compile instead of 30 s.
@njit(cache=True, error_model="numpy")
def _substep_lanes(W, nb, h, e_half, per_lane, kpos, wpos, q, mr, p, lanes):
    """One RK4 substep (``one_car.substep``'s operations in its order) for columns 0 … nb − 1 of W: from
    the state and rates in rows _XB … _R, with the command (_V) and the road at the substep's middle
    and end (_XRM, _XR1; _VRM, _VR1 for tire damping) in place; to the new state and its rates (rows
    _XB … _FD). Of length h with U's factor e_half over half of it, or with ``per_lane`` each column's
    own (rows _HH, _EH)."""
    if not is_scratch(W, _ROWS, SOA_CARS):  # never: see layout.is_scratch
        return
    for c in range(nb):  # stage 1 as the "previous stage" and the sums' first terms; stage 2's z
        v = W[_V, c]
        eh = W[_EH, c] if per_lane else e_half
        um = v + (W[_U, c] - v) * eh
        W[_UM, c] = um
        W[_UE, c] = v + (um - v) * eh
        W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c] = (W[_VB, c], W[_VW, c], W[_AB, c],
                                                                      W[_AW, c], W[_YD, c])
        W[_KVB, c], W[_KVW, c], W[_KAB, c] = W[_VB, c], W[_VW, c], W[_AB, c]
        W[_KAW, c], W[_KYD, c], W[_KR, c] = W[_AW, c], W[_YD, c], W[_R, c]
        if mr:
            _map_z(W, c, (0.5 * (W[_HH, c] if per_lane else h)) * W[_R, c], kpos, wpos)
    if mr:
        fix_z(W, lanes, nb, p)
    _middle_stage(W, nb, h, False, per_lane, kpos, wpos, q, mr)  # stage 2's slopes, stage 3's z
    if mr:
        fix_z(W, lanes, nb, p)
    _middle_stage(W, nb, h, True, per_lane, kpos, wpos, q, mr)  # stage 3's slopes, stage 4's z
    if mr:
        fix_z(W, lanes, nb, p)
    for c in range(nb):  # stage 4's slopes, the new state, its z
        hc = W[_HH, c] if per_lane else h
        h6 = hc / 6.0
        vb, vw, ue = W[_VB, c], W[_VW, c], W[_UE, c]
        vb4, vw4, ab4, aw4, yd4, r4 = stage(
            mr, W[_XB, c], vb, W[_XW, c], vw, W[_Y, c],
            (W[_SVB, c], W[_SVW, c], W[_SAB, c], W[_SAW, c], W[_SYD, c]), hc, W[_ZS, c],
            coefficients(ue, q), (W[_XR1, c], W[_VR1, c]), q,
        )
        W[_XB, c] = W[_XB, c] + increment(W[_KVB, c], vb4, h6)
        W[_XW, c] = W[_XW, c] + increment(W[_KVW, c], vw4, h6)
        W[_VB, c] = vb + increment(W[_KAB, c], ab4, h6)
        W[_VW, c] = vw + increment(W[_KAW, c], aw4, h6)
        W[_Y, c] = W[_Y, c] + increment(W[_KYD, c], yd4, h6)
        W[_U, c] = ue
        if mr:
            _map_z(W, c, increment(W[_KR, c], r4, h6), kpos, wpos)
    if mr:
        fix_z(W, lanes, nb, p)
    for c in range(nb):  # rates at the new state (first-same-as-last)
        W[_Z, c] = W[_ZS, c]
        ab, aw, yd, r, fd = rates(mr, W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c], W[_Z, c],
                                  coefficients(W[_U, c], q), (W[_XR1, c], W[_VR1, c]), q)
        W[_AB, c], W[_AW, c], W[_YD, c], W[_R, c], W[_FD, c] = ab, aw, yd, r, fd


@njit(cache=True, error_model="numpy")
def _split_pieces(W, nb, i0, road, offsets, b, h, mr, p, lanes):
    """The block's cars whose substep just taken crossed a kink (``one_car.split_point``), redone from
    its start (rows _X0 on) in two pieces split there, as ``one_car.two_pieces`` does: gathered into a
    scratch array of their own, both pieces taken for all of them at once by :func:`_substep_lanes`
    (SIMD), and written back. On the training roads a fifth of v1's substeps cross a kink; redone one car
    at a time they made v1's block path 1.8× as slow as without the split, 1.55× so (the two pieces
    alone cost what 0.4 substeps of every car do)."""
    q = hoisted(p)
    inv_h = 1.0 / h
    sigma = p[P_SIGMA]
    kpos, wpos = p[P_KPOS], p[P_WPOS]
    G = np.empty((_ROWS, SOA_CARS))  # its own: the compiler then sees the rows at fixed offsets
    for c in range(nb):  # the road at each substep's start, kept in G (its rows _X0 on are free)
        i = i0 + c
        G[_X0, c] = road[i, offsets[i] + b]
    for c in range(nb):  # where each substep crosses a kink, if it does (SIMD: selects, no branches)
        start = (W[_X0, c], W[_X0 + 1, c], W[_X0 + 2, c], W[_X0 + 3, c], W[_X0 + 4, c], W[_X0 + 5, c],
                 W[_X0 + 6, c], W[_X0 + 7, c], W[_X0 + 8, c], W[_X0 + 9, c], W[_X0 + 10, c])
        xr0 = G[_X0, c]
        vr0, _, vr1 = road_rates(xr0, W[_XRM, c], W[_XR1, c], inv_h)
        G[_T, c] = split_point(start, xr0, vr0, W[_XB, c], W[_XW, c], W[_VW, c], W[_R, c], W[_XR1, c], vr1, q)
    n = 0
    for c in range(nb):  # gathered into the first columns of G (n ≤ c: column c is read before written)
        t = G[_T, c]
        if t < 1.0:
            lanes[n] = c
            for k in range(11):
                G[k, n] = W[_X0 + k, c]  # rows _XB … _R: the state and rates at the substep's start
            G[_ZS, n] = G[_Z, n]  # a passive car's z never changes
            G[_V, n] = W[_V, c]
            G[_T, n] = t
            G[_X0, n] = G[_X0, c]  # the road at the start
            n += 1
    if n == 0:
        return
    scratch = np.empty(SOA_CARS, dtype=np.int64)  # fix_z's (``lanes`` holds the cars redone)
    for j in range(n):  # the road at the substep's middle and end, kept in rows _X0 + 1, _X0 + 2
        c = lanes[j]
        G[_X0 + 1, j], G[_X0 + 2, j] = W[_XRM, c], W[_XR1, c]
    for piece in range(2):
        # Each piece's length, U's factor over half of it and its road (the quadratic through the
        # samples), as one_car.two_pieces takes them.
        if piece == 0:
            for j in range(n):
                t, xr0 = G[_T, j], G[_X0, j]
                bq, aq = road_quadratic(xr0, G[_X0 + 1, j], G[_X0 + 2, j])
                G[_HH, j] = t * h
                G[_EH, j] = math.exp(-sigma * 0.5 * (t * h))
                G[_XRM, j], G[_VRM, j] = xr0 + 0.5 * t * (bq + 0.5 * t * aq), (bq + t * aq) * inv_h
                G[_XR1, j], G[_VR1, j] = xr0 + t * (bq + t * aq), (bq + 2.0 * t * aq) * inv_h
        else:
            for j in range(n):
                t, xr0 = G[_T, j], G[_X0, j]
                bq, aq = road_quadratic(xr0, G[_X0 + 1, j], G[_X0 + 2, j])
                tm = 0.5 * (1.0 + t)
                G[_HH, j] = h - t * h
                G[_EH, j] = math.exp(-sigma * 0.5 * (h - t * h))
                G[_XRM, j], G[_VRM, j] = xr0 + tm * (bq + tm * aq), (bq + 2.0 * tm * aq) * inv_h
                G[_XR1, j], G[_VR1, j] = G[_X0 + 2, j], (bq + 2.0 * aq) * inv_h
        _substep_lanes(G, n, h, 0.0, True, kpos, wpos, q, mr, p, scratch)
    for j in range(n):  # the new state and its rates (rows _XB … _FD) back in the cars' columns
        for k in range(_FD + 1):
            W[k, lanes[j]] = G[k, j]


# The refined split (one_car.in_refined) as a worklist per car: each car redone holds a stack of the
# pieces still to take, each piece a (from, to) fraction of the substep and what to check once it is
# taken. All cars' next pieces are taken together by one SIMD substep (_substep_lanes), then each car
# accepts its piece or replaces it by two: the order of pieces, and their arithmetic, are in_refined's.
_TOP_CHECK, _TOP, _HALF, _PLAIN = 0.0, 1.0, 2.0, 3.0  # kinks and swings checked / swings / kinks / nothing
# Rows of the worklist Q (one column per car redone): the start of its next piece (x_B … r) and the
# accepted piece's f_d; the substep's road quadratic x0 + b·τ + a·τ² and command; the car's column in W;
# the stack's depth and its entries (from, to, check), at most four deep.
_QS, _QFD, _QX0, _QB, _QA, _QV, _QCOL, _QSP, _QSTACK = 0, 11, 12, 13, 14, 15, 16, 17, 18
_QROWS = _QSTACK + 12


@njit(cache=True, error_model="numpy", inline="always")
def _push(Q, j, lo, hi, check):
    k = int(Q[_QSP, j])
    Q[_QSTACK + 3 * k, j], Q[_QSTACK + 3 * k + 1, j], Q[_QSTACK + 3 * k + 2, j] = lo, hi, check
    Q[_QSP, j] = k + 1


@njit(cache=True, error_model="numpy")
def _refined_pieces(W, nb, i0, road, offsets, b, h, mr, p):
    """:func:`_split_pieces` for a refined split: the block's cars whose substep just taken crossed a kink
    or in which z swung (``one_car._swings``), redone from its start as ``one_car.in_refined`` does,
    every round of pieces for all of them at once by :func:`_substep_lanes` (SIMD)."""
    q = hoisted(p)
    inv_h = 1.0 / h
    sigma = p[P_SIGMA]
    kpos, wpos = p[P_KPOS], p[P_WPOS]
    Q = np.empty((_QROWS, SOA_CARS))
    n = 0
    for c in range(nb):
        i = i0 + c
        xr0 = road[i, offsets[i] + b]
        start = (W[_X0, c], W[_X0 + 1, c], W[_X0 + 2, c], W[_X0 + 3, c], W[_X0 + 4, c], W[_X0 + 5, c],
                 W[_X0 + 6, c], W[_X0 + 7, c], W[_X0 + 8, c], W[_X0 + 9, c], W[_X0 + 10, c])
        vr0, _, vr1 = road_rates(xr0, W[_XRM, c], W[_XR1, c], inv_h)
        t = split_point(start, xr0, vr0, W[_XB, c], W[_XW, c], W[_VW, c], W[_R, c], W[_XR1, c], vr1, q)
        if t >= 1.0 and abs(W[_Z, c] - start[5]) <= kpos:
            continue
        for k in range(11):
            Q[_QS + k, n] = start[k]
        Q[_QX0, n] = xr0
        Q[_QB, n], Q[_QA, n] = road_quadratic(xr0, W[_XRM, c], W[_XR1, c])
        Q[_QV, n], Q[_QCOL, n], Q[_QSP, n] = W[_V, c], c, 0.0
        if t < 1.0:  # two pieces split at the kink, each checked for a swing
            _push(Q, n, t, 1.0, _TOP)
            _push(Q, n, 0.0, t, _TOP)
        else:  # two halves, each checked for a kink and a swing
            _push(Q, n, 0.5, 1.0, _TOP_CHECK)
            _push(Q, n, 0.0, 0.5, _TOP_CHECK)
        n += 1
    if n == 0:
        return
    G = np.empty((_ROWS, SOA_CARS))  # the round's pieces, one column per car with a piece to take
    scratch = np.empty(SOA_CARS, dtype=np.int64)  # fix_z's
    act = np.empty(SOA_CARS, dtype=np.int64)
    while True:
        na = 0
        for j in range(n):
            k = int(Q[_QSP, j]) - 1
            if k < 0:
                continue
            lo, hi = Q[_QSTACK + 3 * k, j], Q[_QSTACK + 3 * k + 1, j]
            x0, bq, aq = Q[_QX0, j], Q[_QB, j], Q[_QA, j]
            for r in range(11):
                G[r, na] = Q[_QS + r, j]
            G[_ZS, na] = G[_Z, na]  # a passive car's z never changes
            G[_V, na] = Q[_QV, j]
            hp = (hi - lo) * h
            f = 0.5 * (lo + hi)
            G[_HH, na], G[_EH, na] = hp, math.exp(-sigma * 0.5 * hp)
            G[_XRM, na], G[_VRM, na] = x0 + f * (bq + f * aq), (bq + 2.0 * f * aq) * inv_h
            G[_XR1, na], G[_VR1, na] = x0 + hi * (bq + hi * aq), (bq + 2.0 * hi * aq) * inv_h
            act[na] = j
            na += 1
        if na == 0:
            break
        _substep_lanes(G, na, h, 0.0, True, kpos, wpos, q, mr, p, scratch)
        for g in range(na):  # each car: accept its piece, or replace it by two (in_refined's order)
            j = act[g]
            k = int(Q[_QSP, j]) - 1
            lo, hi, check = Q[_QSTACK + 3 * k, j], Q[_QSTACK + 3 * k + 1, j], Q[_QSTACK + 3 * k + 2, j]
            Q[_QSP, j] = k
            if check == _TOP_CHECK or check == _HALF:
                x0, bq, aq = Q[_QX0, j], Q[_QB, j], Q[_QA, j]
                start = (Q[_QS, j], Q[_QS + 1, j], Q[_QS + 2, j], Q[_QS + 3, j], Q[_QS + 4, j], Q[_QS + 5, j],
                         Q[_QS + 6, j], Q[_QS + 7, j], Q[_QS + 8, j], Q[_QS + 9, j], Q[_QS + 10, j])
                xa = x0 + lo * (bq + lo * aq)
                va = (bq + 2.0 * lo * aq) * inv_h if q[17] else 0.0
                vb = G[_VR1, g] if q[17] else 0.0
                t = split_point(start, xa, va, G[_XB, g], G[_XW, g], G[_VW, g], G[_R, g], G[_XR1, g], vb, q)
                if t < 1.0:
                    cut = lo + t * (hi - lo)
                    _push(Q, j, cut, hi, _PLAIN)
                    _push(Q, j, lo, cut, _PLAIN)
                    continue
            if (check == _TOP_CHECK or check == _TOP) and abs(G[_Z, g] - Q[_QS + 5, j]) > kpos:
                mid = 0.5 * (lo + hi)
                _push(Q, j, mid, hi, _HALF)
                _push(Q, j, lo, mid, _HALF)
                continue
            for r in range(11):
                Q[_QS + r, j] = G[r, g]
            Q[_QFD, j] = G[_FD, g]
    for j in range(n):  # the new state and its rates (rows _XB … _FD) back in the cars' columns
        c = int(Q[_QCOL, j])
        for k in range(11):
            W[k, c] = Q[_QS + k, j]
        W[_FD, c] = Q[_QFD, j]


@njit(cache=True, error_model="numpy")
def rollout_soa(i0, i1, states, volts, road, offsets, h, m, p, out, bad):
    """Advance cars i0..i1−1 over all intervals, ``SOA_CARS`` at a time; bad[i] = first non-finite
    interval of car i (its state then stays at the start of it), or −1."""
    W = np.empty((_ROWS, SOA_CARS))
    lanes = np.empty(SOA_CARS, dtype=np.int64)
    for c0 in range(i0, i1, SOA_CARS):
        _rollout_chunk(c0, min(c0 + SOA_CARS, i1), states, volts, road, offsets, h, m, p, out, bad, W, lanes)


@njit(cache=True, error_model="numpy", inline="always")
def _rollout_chunk(i0, i1, states, volts, road, offsets, h, m, p, out, bad, W, lanes):
    """:func:`rollout_soa` on at most ``SOA_CARS`` cars, with the scratch array W: ``one_car.substep``'s
    operations in its order, one loop over the cars per stage."""
    nb = i1 - i0
    mr = p[P_KIND] == KIND_MR
    split = p[P_ZSPLIT] != 0.0
    refine = p[P_ZSPLIT] == ZSPLIT_REFINED
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    q = hoisted(p)
    inv_h = 1.0 / h
    kpos, wpos = p[P_KPOS], p[P_WPOS]
    for c in range(nb):
        i = i0 + c
        bad[i] = -1
        for k in range(N_STATE):
            W[k, c] = states[i, k]
        W[_ZS, c] = W[_Z, c]  # a passive car's z never changes
        o = offsets[i]
        W[_VR1, c] = road_rates(road[i, o], road[i, o + 1], road[i, o + 2], inv_h)[0]
    for c in range(nb):
        ab, aw, yd, r, fd = rates(mr, W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c], W[_Z, c],
                                  coefficients(W[_U, c], q), (road[i0 + c, offsets[i0 + c]], W[_VR1, c]), q)
        W[_AB, c], W[_AW, c], W[_YD, c], W[_R, c], W[_FD, c] = ab, aw, yd, r, fd
    for kk in range(volts.shape[1]):
        for j in range(m):
            b = 2 * (kk * m + j)
            for c in range(nb):
                i = i0 + c
                W[_XRM, c] = road[i, offsets[i] + b + 1]
                W[_XR1, c] = road[i, offsets[i] + b + 2]
                W[_V, c] = volts[i, kk]
            if q[17]:  # the road's rates, for the tire damping
                for c in range(nb):
                    i = i0 + c
                    _, W[_VRM, c], W[_VR1, c] = road_rates(road[i, offsets[i] + b], W[_XRM, c], W[_XR1, c], inv_h)
            if split:  # keep the start (x_B … U, then a_B, a_W, ẏ, r) for _split_pieces
                for k in range(11):
                    src = k if k < N_STATE else _AB + k - N_STATE
                    for c in range(nb):
                        W[_X0 + k, c] = W[src, c]
            _substep_lanes(W, nb, h, e_half, False, kpos, wpos, q, mr, p, lanes)
            if refine:
                _refined_pieces(W, nb, i0, road, offsets, b, h, mr, p)
            elif split:
                _split_pieces(W, nb, i0, road, offsets, b, h, mr, p, lanes)
        for c in range(nb):  # end of the interval: keep the finite cars, flag the others
            i = i0 + c
            if bad[i] >= 0:
                continue
            if not finite(W[_XB, c], W[_VB, c], W[_XW, c], W[_VW, c], W[_Y, c], W[_Z, c], W[_AB, c], W[_AW, c]):
                bad[i] = kk  # states[i] still holds the interval's start: the last finite state
                continue
            for k in range(N_STATE):
                states[i, k] = W[k, c]
            record(out[i, kk], W[_XB, c], W[_VB, c], W[_AB, c], W[_XW, c], W[_VW, c], W[_AW, c], W[_FD, c],
                   W[_Y, c], W[_Z, c], W[_U, c], (road[i, offsets[i] + 2 * (kk + 1) * m], W[_VR1, c]), q)


@njit(cache=True, error_model="numpy", parallel=True)
def rollout_parallel(states, volts, road, offsets, h, m, p, out, bad, n_blocks):
    """:func:`rollout_soa` on ``n_blocks`` contiguous blocks of cars, one per thread at a time."""
    n = states.shape[0]
    for b in prange(n_blocks):
        rollout_soa(b * n // n_blocks, (b + 1) * n // n_blocks, states, volts, road, offsets, h, m, p, out, bad)
