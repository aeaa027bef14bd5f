"""Many multi-corner cars (from ``kernel.PARALLEL_MIN_CARS`` on), by blocks on all cores, each block in
structure-of-arrays form: every operation of a substep is one loop over the block's ``SOA_CARS`` cars
that compiles to SIMD instructions, as the quarter car's ``kernel.blocks`` does.

The same numerics as the one-car path of ``kernel`` (RK4, each corner's z mapped exactly, U exact,
``kernel.rates.suspension_forces`` for every corner, the kink split), operation for operation in its
order; the z map's common branch takes the branch-free exp (``stroke_map.z_common``, within 2 ulp of
the library's), so a car's trajectory differs from the one-car path's by rounding only. Its rare lanes
(z against its stroke) are gathered and mapped by ``stroke_map.z_against_lanes`` or ``bouc_wen_z``.

Layout: the scratch array W has one column per car and one row per quantity, laid out for the full
car (``NB`` = 3 body DOFs, ``NC`` = 4 corners); a half car leaves the third DOF's and the last two
corners' rows unused (its geometry and inverse inertia padded with zeros). The corners' forces, the
bulk of the work, are one loop per corner compiled for that corner (:func:`_eval_corner`: its row
indices constants, its parameters read before the loop, scalars into the inlined corner code), so
the compiler can prove the rows apart and vectorize; each of those three was needed, measured on the
compiler's vectorization remarks. A substep that crosses a kink is redone, for all such cars of a block at
once, in a second scratch array G of the same layout: the cars are gathered there, stepped to the
kink and on (SIMD over the gathered cars), searched for a further kink, and written back when none
is left, as the one-car path does each car in turn.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from ..kernel.layout import (
    KIND_MR,
    P_BNEG_KIND,
    P_FSTATIC,
    P_KIND,
    P_KNEG,
    P_KPOS,
    P_LIFTOFF,
    P_SIGMA,
    P_STROKE,
    P_WNEG,
    P_WPOS,
    P_ZSPLIT,
    is_scratch,
)
from ..kernel.rates import coefficients, contact, hoisted, road_quadratic, road_rates, suspension_forces
from ..kernel.stroke_map import bouc_wen_z, z_against_lanes, z_common

NB, NC = 3, 4  # the layout's body DOFs and corners (the full car's)
NX = 2 * NB + 3 * NC  # the non-stiff state: q, q̇, x_W, v_W, y
NS = NX + NC  # its slopes and the corners' stroke rates r
SOA_CARS = 64  # columns of W (~270 rows: 140 KB); 128 and 256 measured no faster
N_CORNER_OUT = 14  # car.CORNER_OUTPUTS

# Rows of W, in four groups. A car's own: the non-stiff state (q at _Q, q̇ at _QD, then x_W, v_W, y
# per corner), _Z and _U per corner, _S1 the slopes there (NX rows, then r per corner), _FD, _STOP,
# _TIRE the corners' forces there. Its inputs: _V the command, _RX0, _RB, _RA the road's quadratic
# over the substep. Its piece: _T0, _T1, the piece [T0, T1] of the substep; from _X0 on, the piece's
# start (the rows _X … _S1 + NS − 1, each corner's tire load and travel past the stops) and the kinks
# already split at (_DONE, 3 per corner). Then a stage's scratch: _XS, _ZS its point, _SN the slopes
# _eval computes there, _SP the previous stage's slopes, _K the sums S1 + 2S2 + 2S3, …
_X = 0
_Q, _QD, _XW, _VW, _Y = 0, NB, 2 * NB, 2 * NB + NC, 2 * NB + 2 * NC
_Z, _U = NX, NX + NC
_S1 = _U + NC
_FD, _STOP, _TIRE = _S1 + NS, _S1 + NS + NC, _S1 + NS + 2 * NC
_OWN = _TIRE + NC  # rows _X … _OWN − 1: what a car redone in G brings back
_V = _OWN
_RX0, _RB, _RA = _V + NC, _V + 2 * NC, _V + 3 * NC
_T0, _T1 = _RA + NC, _RA + NC + 1
_X0 = _T1 + 1
_S10 = _X0 + _S1  # the slopes at the piece's start
_ST, _SW = _X0 + _S1 + NS, _X0 + _S1 + NS + NC
_DONE = _SW + NC
_CARRIED = _DONE + 3 * NC  # rows _X … _CARRIED − 1: what a car takes into G and moves with there
_XS = _CARRIED
_ZS = _XS + NX
_SN = _ZS + NC
_SP = _SN + NS
_K = _SP + NS
_UM, _UE, _UC = _K + NS, _K + NS + NC, _K + NS + 2 * NC  # U at a piece's middle, its end, the stage's
_XRM, _VRM, _XR1, _VR1, _XRC, _VRC = (_UC + NC * k for k in range(1, 7))  # road: middle, end, stage
_HP, _EH = _VRC + NC, _VRC + NC + 1  # the piece's length, U's factor over half of it
_DS, _RARE = _EH + 1, _EH + 1 + NC  # the z map's stroke increments and its rare lanes
_G0, _G1, _G2 = _RARE + NC, _RARE + NC + 1, _RARE + NC + 2  # gathered rare lanes
_KT, _KW = _G2 + 1, _G2 + 2  # the first kink of a column's substep: where (fraction of it), which
_ROWS = _KW + 1


@njit(cache=True, error_model="numpy", inline="always")
def _q(p, c, limits):
    """Corner c's hoisted parameters with one flag for the limits of all corners (q[17]): the loops then
    branch on one loop-invariant value, which the compiler takes out of them."""
    q = hoisted(p[c])
    return q[:17] + (limits,) + q[18:]  # noqa: RUF005  (numba builds tuples by concatenation)


@njit(cache=True, error_model="numpy", inline="always")
def _corner(xq, vq, xw, vw, y, z, u, xr, vr, gc, q, mr):
    """One corner at a stage point from its numbers: (its force on the body, a_W, ẏ, r, f_d, stop force,
    tire's change). gc: its row of the geometry; xq, vq: the body's q and q̇; q: :func:`_q`. Scalars in
    and out: an array passed into an inlined function with branches keeps its reference counting in
    the loop (a call), and the loop scalar."""
    xb = gc[0] * xq[0] + gc[1] * xq[1] + gc[2] * xq[2]
    vb = gc[0] * vq[0] + gc[1] * vq[1] + gc[2] * vq[2]
    fb, fw, yd, r, fd = suspension_forces(mr, xb, vb, xw, vw, y, z, coefficients(u, q), (xr, vr), q)
    stop, tire = contact(xb - xw, xr, vr, xw, vw, q)
    return fb, fw * q[11], yd, r, fd, stop, tire


@njit(cache=True, error_model="numpy", inline="always")
def _row(g, c):
    return g[c, 0], g[c, 1], g[c, 2]


@njit(cache=True, error_model="numpy")
def _eval_corner(W, n, c, g, p, mr, limits):
    """Corner c's slopes and forces at the stage point of columns 0 … n − 1 (rows _XS, _ZS, _UC, _XRC,
    _VRC) into rows _SN, _FD, _STOP, _TIRE, and its share of the body's Gᵀ·F (rows _SN + _QD …, summed
    over the corners in their order, as the one-car path sums them). Compiled for each corner (c a
    literal): every row index is then a constant, and the compiler proves the rows apart and
    vectorizes; with c a variable it gave up (too many runtime checks)."""
    numba.literally(c)
    if not is_scratch(W, _ROWS, SOA_CARS):  # never: see layout.is_scratch
        return
    gc = _row(g, c)
    q = _q(p, c, limits)  # read before the loop: loads from other arrays inside it would keep it scalar
    for j in range(n):
        xq = (W[_XS + _Q, j], W[_XS + _Q + 1, j], W[_XS + _Q + 2, j])
        vq = (W[_XS + _QD, j], W[_XS + _QD + 1, j], W[_XS + _QD + 2, j])
        vw = W[_XS + _VW + c, j]
        f, aw, yd, r, fd, stop, tire = _corner(xq, vq, W[_XS + _XW + c, j], vw, W[_XS + _Y + c, j], W[_ZS + c, j],
                                               W[_UC + c, j], W[_XRC + c, j], W[_VRC + c, j], gc, q, mr)
        W[_SN + _XW + c, j], W[_SN + _VW + c, j], W[_SN + _Y + c, j], W[_SN + NX + c, j] = vw, aw, yd, r
        W[_FD + c, j], W[_STOP + c, j], W[_TIRE + c, j] = fd, stop, tire
        if c == 0:
            W[_SN + _QD, j], W[_SN + _QD + 1, j] = 0.0 + gc[0] * f, 0.0 + gc[1] * f
            W[_SN + _QD + 2, j] = 0.0 + gc[2] * f
        else:
            W[_SN + _QD, j] += gc[0] * f
            W[_SN + _QD + 1, j] += gc[1] * f
            W[_SN + _QD + 2, j] += gc[2] * f


@njit(cache=True, error_model="numpy")
def _eval(W, n, g, inv_inertia, p, mr, limits, four):
    """The slopes at the stage point of columns 0 … n − 1 (rows _SN): the corners', then the body's
    M⁻¹·Gᵀ·F."""
    if not is_scratch(W, _ROWS, SOA_CARS):
        return
    _eval_corner(W, n, 0, g, p, mr, limits)
    _eval_corner(W, n, 1, g, p, mr, limits)
    if four:
        _eval_corner(W, n, 2, g, p, mr, limits)
        _eval_corner(W, n, 3, g, p, mr, limits)
    i0, i1, i2 = inv_inertia[0], inv_inertia[1], inv_inertia[2]
    for j in range(n):
        for k in range(NB):
            W[_SN + _Q + k, j] = W[_XS + _QD + k, j]
        W[_SN + _QD, j] = W[_SN + _QD, j] * i0
        W[_SN + _QD + 1, j] = W[_SN + _QD + 1, j] * i1
        W[_SN + _QD + 2, j] = W[_SN + _QD + 2, j] * i2


@njit(cache=True, error_model="numpy")
def _map_z(W, n, nc, p, lanes):
    """Each corner's stage z (rows _ZS) from z (rows _Z) over its stroke increment (rows _DS): the common
    branch for all columns in one loop, then the columns where z runs against its stroke gathered and
    mapped (``kernel.blocks.fix_z``'s scheme, corner by corner)."""
    if not is_scratch(W, _ROWS, SOA_CARS):
        return
    for c in range(nc):
        kpos, wpos = p[c, P_KPOS], p[c, P_WPOS]
        for j in range(n):
            zs, rare = z_common(W[_Z + c, j], W[_DS + c, j], kpos, wpos)
            W[_ZS + c, j], W[_RARE + c, j] = zs, 1.0 if rare else 0.0
        m = 0
        for j in range(n):
            if W[_RARE + c, j] != 0.0:
                lanes[m] = j
                m += 1
        if m == 0:
            continue
        if p[c, P_BNEG_KIND] > 0.0:
            for k in range(m):
                j = lanes[k]
                ds = W[_DS + c, j]
                sign = math.copysign(1.0, ds)
                W[_G0, k], W[_G1, k], W[_G2, k] = W[_Z + c, j] * sign, ds * sign, sign
            kk, ww = p[c, P_KNEG], p[c, P_WNEG]
            for k in range(m):
                W[_G0, k] = z_against_lanes(W[_G0, k], W[_G1, k], W[_G2, k], kk, ww, kpos, wpos)
            for k in range(m):
                W[_ZS + c, lanes[k]] = W[_G0, k]
        else:
            for k in range(m):
                j = lanes[k]
                W[_ZS + c, j] = bouc_wen_z(W[_Z + c, j], W[_DS + c, j], p[c])


@njit(cache=True, error_model="numpy")
def _piece(W, n, nc, h, sigma, g, inv_inertia, p, mr, limits, lanes):
    """RK4 over the fraction [T0, T1] of the substep of h (each column its own: rows _T0, _T1), the one-car
    path's ``_piece`` in its order: from the state and slopes in rows _X … _S1 + NS − 1 to those at the
    piece's end; rows _FD, _STOP, _TIRE then hold the end's."""
    if not is_scratch(W, _ROWS, SOA_CARS):
        return
    four = nc == 4
    inv_h = 1.0 / h
    for j in range(n):
        W[_HP, j] = (W[_T1, j] - W[_T0, j]) * h
    for j in range(n):  # library exp, in a loop of its own (a call keeps a loop scalar)
        W[_EH, j] = math.exp(-sigma * 0.5 * W[_HP, j])
    for c in range(nc):
        for j in range(n):  # U exact under the held command; the road at the piece's middle and end
            v, e = W[_V + c, j], W[_EH, j]
            um = v + (W[_U + c, j] - v) * e
            W[_UM + c, j] = um
            W[_UE + c, j] = v + (um - v) * e
            x0, b, a = W[_RX0 + c, j], W[_RB + c, j], W[_RA + c, j]
            tm, t1 = 0.5 * (W[_T0, j] + W[_T1, j]), W[_T1, j]
            W[_XRM + c, j] = x0 + tm * (b + tm * a)
            W[_VRM + c, j] = (b + 2.0 * a * tm) * inv_h
            W[_XR1 + c, j] = x0 + t1 * (b + t1 * a)
            W[_VR1 + c, j] = (b + 2.0 * a * t1) * inv_h
    for k in range(NS):
        for j in range(n):
            W[_K + k, j] = W[_S1 + k, j]
            W[_SP + k, j] = W[_S1 + k, j]
    for stage in range(3):  # stages 2, 3, 4: along the previous stage's slopes by ½, ½, 1 of the piece
        frac = 1.0 if stage == 2 else 0.5
        for k in range(NX):
            for j in range(n):
                W[_XS + k, j] = W[_X + k, j] + (frac * W[_HP, j]) * W[_SP + k, j]
        for c in range(nc):
            for j in range(n):
                W[_DS + c, j] = (frac * W[_HP, j]) * W[_SP + NX + c, j]
                W[_UC + c, j] = W[_UE + c, j] if stage == 2 else W[_UM + c, j]
                W[_XRC + c, j] = W[_XR1 + c, j] if stage == 2 else W[_XRM + c, j]
                W[_VRC + c, j] = W[_VR1 + c, j] if stage == 2 else W[_VRM + c, j]
        if mr:
            _map_z(W, n, nc, p, lanes)
        else:
            for c in range(nc):
                for j in range(n):
                    W[_ZS + c, j] = W[_Z + c, j]
        _eval(W, n, g, inv_inertia, p, mr, limits, four)
        if stage < 2:
            for k in range(NS):
                for j in range(n):
                    W[_K + k, j] = W[_K + k, j] + 2.0 * W[_SN + k, j]
                    W[_SP + k, j] = W[_SN + k, j]
    for k in range(NX):  # the piece's end, then its slopes there (first same as last)
        for j in range(n):
            x = W[_X + k, j] + (W[_HP, j] / 6.0) * (W[_K + k, j] + W[_SN + k, j])
            W[_X + k, j] = x
            W[_XS + k, j] = x
    for c in range(nc):
        for j in range(n):
            W[_DS + c, j] = (W[_HP, j] / 6.0) * (W[_K + NX + c, j] + W[_SN + NX + c, j])
            W[_U + c, j] = W[_UE + c, j]
            W[_UC + c, j] = W[_UE + c, j]
            W[_XRC + c, j] = W[_XR1 + c, j]
            W[_VRC + c, j] = W[_VR1 + c, j]
    if mr:
        _map_z(W, n, nc, p, lanes)
        for c in range(nc):
            for j in range(n):
                W[_Z + c, j] = W[_ZS + c, j]
    else:
        for c in range(nc):
            for j in range(n):
                W[_ZS + c, j] = W[_Z + c, j]
    _eval(W, n, g, inv_inertia, p, mr, limits, four)
    for k in range(NS):
        for j in range(n):
            W[_S1 + k, j] = W[_SN + k, j]


@njit(cache=True, error_model="numpy", inline="always")
def _sws(W, j, c, gc):
    """Corner c's suspension travel in column j; gc its row of the geometry."""
    xb = gc[0] * W[_Q, j] + gc[1] * W[_Q + 1, j] + gc[2] * W[_Q + 2, j]
    return xb - W[_XW + c, j]


@njit(cache=True, error_model="numpy")
def _save(W, n, nc, g, p):
    """Keep each column's piece start (state, slopes, tire load, travel past the stops) in rows _X0 on."""
    for k in range(_S1 + NS):
        for j in range(n):
            W[_X0 + k, j] = W[_X + k, j]
    for c in range(nc):
        fs, stroke, gc = p[c, P_FSTATIC], p[c, P_STROKE], _row(g, c)
        for j in range(n):
            W[_ST + c, j] = fs + W[_TIRE + c, j]
            W[_SW + c, j] = abs(_sws(W, j, c, gc)) - stroke


@njit(cache=True, error_model="numpy", inline="always")
def earlier_kink(q0, q1, best, which, code):
    """The earlier of the kink found so far (fraction ``best`` of the piece, ``which``) and the zero of a
    quantity that goes from q0 at the piece's start to q1 at its end, taken as linear in time, if it
    changes sign there (then ``code`` names it). Selects, no branches: the block path's loops stay SIMD."""
    t = q0 / (q0 - q1)
    first = q0 * q1 < 0.0 and t < best
    return (t if first else best), (code if first else which)


@njit(cache=True, error_model="numpy")
def _first_kink(W, j, nc, g, p, lift_off):
    """(fraction of the piece, which) of the first kink column j's piece crosses, or (2, −1): the one-car
    path's ``_first_kink``, in its order (a corner's stroke reversal, tire lift-off or touch-down, stop)."""
    best, which = 2.0, -1
    for c in range(nc):
        gc = _row(g, c)
        for kind in range(3):
            if W[_DONE + 3 * c + kind, j] != 0.0:
                continue
            if kind == 0:
                q0, q1 = W[_S10 + NX + c, j], W[_S1 + NX + c, j]
            elif kind == 1:
                if not lift_off:
                    continue
                q0, q1 = W[_ST + c, j], p[c, P_FSTATIC] + W[_TIRE + c, j]
            else:
                q0, q1 = W[_SW + c, j], abs(_sws(W, j, c, gc)) - p[c, P_STROKE]
            best, which = earlier_kink(q0, q1, best, which, 3 * c + kind)
    return best, which


@njit(cache=True, error_model="numpy")
def _kinks(W, n, nc, g, p, lift_off):
    """:func:`_first_kink` of every column of a whole substep (none split at yet) into rows _KT, _KW,
    in loops over the columns (SIMD: selects, no branches), in the same order of comparisons."""
    if not is_scratch(W, _ROWS, SOA_CARS):
        return
    for j in range(n):
        W[_KT, j], W[_KW, j] = 2.0, -1.0
    for c in range(nc):
        fs, stroke, gc = p[c, P_FSTATIC], p[c, P_STROKE], _row(g, c)
        for kind in range(3):
            if kind == 1 and not lift_off:
                continue
            for j in range(n):
                if kind == 0:
                    q0, q1 = W[_S10 + NX + c, j], W[_S1 + NX + c, j]
                elif kind == 1:
                    q0, q1 = W[_ST + c, j], fs + W[_TIRE + c, j]
                else:
                    q0, q1 = W[_SW + c, j], abs(_sws(W, j, c, gc)) - stroke
                W[_KT, j], W[_KW, j] = earlier_kink(q0, q1, W[_KT, j], W[_KW, j], 3.0 * c + kind)


@njit(cache=True, error_model="numpy")
def _split(W, G, n, nc, h, sigma, g, inv_inertia, p, mr, limits, lift_off, lanes, glanes):
    """The columns of W whose substep just taken crossed a kink: redone in G from their start, piece by
    piece split at each kink (each kink of each corner once per substep, as the one-car path splits),
    all such cars of the block stepped together; written back when no kink is left."""
    for k in range(3 * NC):
        for j in range(n):
            W[_DONE + k, j] = 0.0
    _kinks(W, n, nc, g, p, lift_off)
    m = 0
    for j in range(n):
        t, which = W[_KT, j], int(W[_KW, j])
        if t < 1.0:  # gathered: its start as the state, the piece [0, t]
            for k in range(_S1 + NS, _CARRIED):
                G[k, m] = W[k, j]
            for k in range(_S1 + NS):
                G[_X + k, m] = W[_X0 + k, j]
            G[_T0, m], G[_T1, m] = 0.0, t
            G[_DONE + which, m] = 1.0
            glanes[m] = j
            m += 1
    while m > 0:
        _piece(G, m, nc, h, sigma, g, inv_inertia, p, mr, limits, lanes)  # to the kink
        _save(G, m, nc, g, p)
        for j in range(m):
            G[_T0, j], G[_T1, j] = G[_T1, j], 1.0
        _piece(G, m, nc, h, sigma, g, inv_inertia, p, mr, limits, lanes)  # on to the substep's end
        left = 0
        for j in range(m):
            t, which = _first_kink(G, j, nc, g, p, lift_off)
            if t >= 1.0:  # done: back into its column
                for k in range(_OWN):
                    W[k, glanes[j]] = G[k, j]
                continue
            t0 = G[_T0, j]
            # kept, in column `left` ≤ j, and taken again from the start of the piece with the kink
            for k in range(_S1 + NS, _CARRIED):
                G[k, left] = G[k, j]
            for k in range(_S1 + NS):
                G[_X + k, left] = G[_X0 + k, j]
            G[_T1, left] = t0 + t * (1.0 - t0)
            G[_DONE + which, left] = 1.0
            glanes[left] = glanes[j]
            left += 1
        m = left


@njit(cache=True, error_model="numpy", inline="always")
def _record(o, W, j, g, p, nb, nc):
    """Column j's record of ``car.Vehicle.output_names`` (the one-car path's ``_record``)."""
    for k in range(nb):
        o[3 * k], o[3 * k + 1], o[3 * k + 2] = W[_Q + k, j], W[_QD + k, j], W[_S1 + _QD + k, j]
    b = 3 * nb
    for c in range(nc):
        xb = 0.0
        vb = 0.0
        ab = 0.0
        for k in range(nb):
            xb += g[c, k] * W[_Q + k, j]
            vb += g[c, k] * W[_QD + k, j]
            ab += g[c, k] * W[_S1 + _QD + k, j]
        corner_record(o, b, nc, c, (ab, vb, xb), (W[_XW + c, j], W[_VW + c, j], W[_S1 + _VW + c, j]),
                      W[_TIRE + c, j], W[_FD + c, j], W[_STOP + c, j], p[c, P_FSTATIC], W[_U + c, j], W[_Z + c, j],
                      W[_Y + c, j])


@njit(cache=True, error_model="numpy", inline="always")
def corner_record(o, b, nc, c, body, wheel, tire, fd, stop, f_static, u, z, y):
    """Corner c's entries of the record ``o`` (``car.CORNER_OUTPUTS``, from column b, nc corners): body =
    its body point's (a, v, x), wheel = (x_W, v_W, a_W); both kernel paths write it so."""
    ab, vb, xb = body
    xw, vw, aw = wheel
    vals = (ab, vb, xw, vw, aw, xb - xw, vb - vw, tire, fd, stop, 1.0 if tire <= -f_static else 0.0, u, z, y)
    for kk in range(N_CORNER_OUT):
        o[b + kk * nc + c] = vals[kk]


@njit(cache=True, error_model="numpy")
def rollout_blocks(b0, b1, states, volts, road, offsets, h, m, g, inv_inertia, p, out, bad, nb, nc):
    """Blocks b0 … b1 − 1 of ``SOA_CARS`` cars, one after the other, with one pair of scratch arrays.
    Rows a car leaves unused (a half car's third DOF and last two corners) stay zero throughout: they
    are zeroed here, and nothing writes them but with zero slopes."""
    W = np.empty((_ROWS, SOA_CARS))
    W[:_S1 + NS] = 0.0  # the state and its slopes, the stage point and its slopes: the rows that pass on zeros
    W[_XS:_SP] = 0.0
    G = np.empty((_ROWS, SOA_CARS))  # its cars' own rows always come from W's
    G[_XS:_SP] = 0.0
    lanes = np.empty(SOA_CARS, dtype=np.int64)
    glanes = np.empty(SOA_CARS, dtype=np.int64)
    for b in range(b0, b1):
        _rollout_block(b * SOA_CARS, min((b + 1) * SOA_CARS, states.shape[0]), states, volts, road, offsets, h, m,
                       g, inv_inertia, p, out, bad, nb, nc, W, G, lanes, glanes)


@njit(cache=True, error_model="numpy")
def _rollout_block(i0, i1, states, volts, road, offsets, h, m, g, inv_inertia, p, out, bad, nb, nc, W, G, lanes,
                   glanes):
    """Advance cars i0 … i1 − 1 (at most ``SOA_CARS``) over all intervals; bad[i] as in ``kernel``.
    g (NC × NB), inv_inertia (NB) and p (NC × parameters): padded to the layout (:func:`padded`)."""
    n = i1 - i0
    mr = p[0, P_KIND] == KIND_MR
    split = p[0, P_ZSPLIT] != 0.0
    lift_off = p[0, P_LIFTOFF] != 0.0
    limits = False
    for c in range(nc):
        limits = limits or hoisted(p[c])[17]
    sigma = p[0, P_SIGMA]
    inv_h = 1.0 / h
    nx = 2 * nb + 3 * nc
    for j in range(n):  # the state into the columns, the slopes there
        i = i0 + j
        bad[i] = -1
        for k in range(nb):
            W[_Q + k, j], W[_QD + k, j] = states[i, k], states[i, nb + k]
        for c in range(nc):
            W[_XW + c, j], W[_VW + c, j] = states[i, 2 * nb + c], states[i, 2 * nb + nc + c]
            W[_Y + c, j], W[_Z + c, j] = states[i, 2 * nb + 2 * nc + c], states[i, nx + c]
            W[_U + c, j] = states[i, nx + nc + c]
            o = offsets[i]
            W[_XRC + c, j] = road[i, c, o]
            W[_VRC + c, j] = road_rates(road[i, c, o], road[i, c, o + 1], road[i, c, o + 2], inv_h)[0]
            W[_UC + c, j] = W[_U + c, j]
    for k in range(NX):
        for j in range(n):
            W[_XS + k, j] = W[_X + k, j]
    for c in range(NC):
        for j in range(n):
            W[_ZS + c, j] = W[_Z + c, j]
    _eval(W, n, g, inv_inertia, p, mr, limits, nc == 4)
    for k in range(NS):
        for j in range(n):
            W[_S1 + k, j] = W[_SN + k, j]
    for kk in range(volts.shape[1]):
        for c in range(nc):
            for j in range(n):
                W[_V + c, j] = volts[i0 + j, kk, c]
        for s in range(m):
            for j in range(n):
                i = i0 + j
                base = offsets[i] + 2 * (kk * m + s)
                for c in range(nc):
                    x0 = road[i, c, base]
                    W[_RX0 + c, j] = x0
                    W[_RB + c, j], W[_RA + c, j] = road_quadratic(x0, road[i, c, base + 1], road[i, c, base + 2])
                W[_T0, j], W[_T1, j] = 0.0, 1.0
            if split:
                _save(W, n, nc, g, p)
            _piece(W, n, nc, h, sigma, g, inv_inertia, p, mr, limits, lanes)
            if split:
                _split(W, G, n, nc, h, sigma, g, inv_inertia, p, mr, limits, lift_off, lanes, glanes)
        for j in range(n):  # the interval's end: keep the finite cars, flag the others
            i = i0 + j
            if bad[i] >= 0:
                continue
            ok = True
            for k in range(NX):
                ok = ok and math.isfinite(W[_X + k, j]) and math.isfinite(W[_S1 + k, j])
            for c in range(nc):
                ok = ok and math.isfinite(W[_Z + c, j])
            if not ok:
                bad[i] = kk  # states[i] still holds the interval's start: the last finite state
                continue
            for k in range(nb):
                states[i, k], states[i, nb + k] = W[_Q + k, j], W[_QD + k, j]
            for c in range(nc):
                states[i, 2 * nb + c], states[i, 2 * nb + nc + c] = W[_XW + c, j], W[_VW + c, j]
                states[i, 2 * nb + 2 * nc + c], states[i, nx + c] = W[_Y + c, j], W[_Z + c, j]
                states[i, nx + nc + c] = W[_U + c, j]
            _record(out[i, kk], W, j, g, p, nb, nc)


@njit(cache=True, error_model="numpy", parallel=True)
def rollout_parallel(states, volts, road, offsets, h, m, g, inv_inertia, p, out, bad, nb, nc, n_threads):
    """The cars in blocks of ``SOA_CARS``, the blocks in ``n_threads`` contiguous runs, one per thread."""
    n_blocks = (states.shape[0] + SOA_CARS - 1) // SOA_CARS
    n_chunks = min(n_blocks, n_threads)
    for t in prange(n_chunks):
        rollout_blocks(t * n_blocks // n_chunks, (t + 1) * n_blocks // n_chunks, states, volts, road, offsets, h, m, g,
                       inv_inertia, p, out, bad, nb, nc)


def padded(g: np.ndarray, inv_inertia: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A car's geometry, inverse inertia and corner parameters padded to the layout (``NB``, ``NC``): zero
    geometry and inertia for the missing DOF, corner 0's parameters for the missing corners (read-only)."""
    gp = np.zeros((NC, NB))
    gp[:g.shape[0], :g.shape[1]] = g
    ip = np.zeros(NB)
    ip[:inv_inertia.shape[0]] = inv_inertia
    pp = np.repeat(p[:1], NC, axis=0)
    pp[:p.shape[0]] = p
    for a in (gp, ip, pp):
        a.setflags(write=False)
    return gp, ip, pp
