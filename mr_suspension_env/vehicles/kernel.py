"""The multi-corner kernel: a batch of half or full cars advanced over control intervals (numba).

The quarter car's numerics, corner by corner: classic RK4 on the non-stiff states (q, q̇, x_W, v_W, y)
and each corner's internal stroke s, every stage's z mapped *exactly* from z0 over that corner's
stroke increment (``kernel.stroke_map.bouc_wen_z``, the n = 2 Riccati solution), U exact under the
held command, nothing clipped. A corner's forces come from the quarter car's own
``kernel.rates.suspension_forces`` (spring, damper, stops, tire) with that corner's packed parameters,
so the damper is the same code in every car. The body sums the corners' suspension forces
through the geometry G: M·q̈ = Gᵀ·F. With ``split_reversals`` (the corners' ``P_ZSPLIT``, on in the
multi-corner tasks) a substep that crosses a kink of any corner (its internal stroke reversing, its
tire lifting off or touching down, a stop) is taken again in pieces split at each kink (each kink of
each corner once per substep), as ``MRQuarterCar-v1`` splits its substeps: the body's angular
accelerations are differences of the dampers' forces, and a z flipped one substep late shows in them
(tests/vehicles/test_physics.py: every 10 ms sample within 1.5 % of its channel's peak against Radau;
5–10 % without the split).

Few cars (below ``PARALLEL_MIN_CARS``: the single env, ``simulate``) run here one at a time; more run in
blocks on all cores (``blocks``: the same operations in structure-of-arrays form, SIMD, to rounding).

Inputs: ``states`` (cars × n_state, see ``car``), ``volts`` (cars × intervals × corners), ``road``
(cars × corners × samples: each corner's road height every half substep, from ``offsets[i]``),
``h`` the substep, ``m`` substeps per interval, ``g`` the geometry, ``inv_inertia``, ``p`` the corners'
packed parameters. ``out`` (cars × intervals × outputs) gets the record at each interval's end
(``car.Vehicle.output_names``); ``bad`` gets, per car, the first non-finite interval or −1 (the state
then stays at that interval's start).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

from ..kernel.layout import KIND_MR, P_FSTATIC, P_KIND, P_LIFTOFF, P_SIGMA, P_STROKE, P_ZSPLIT, one_signature
from ..kernel.rates import coefficients, contact, hoisted, road_quadratic, road_rates, suspension_forces
from ..kernel.stroke_map import bouc_wen_z
from . import blocks
from .blocks import corner_record, earlier_kink

PARALLEL_MIN_CARS = 64  # below this, one car at a time here; from it on, blocks of cars on all cores (``blocks``)


@njit(cache=True, error_model="numpy")
def _rates(x, z, u, xr, vr, g, inv_inertia, p, nb, nc, mr, k, r, fd, stop, tire):
    """The rates of the non-stiff states into ``k`` (q̇, q̈, v_W, a_W, ẏ) and each corner's stroke rate
    into ``r``; f_d, the stop force and the tire's change into their arrays."""
    ow, ov, oy = 2 * nb, 2 * nb + nc, 2 * nb + 2 * nc
    for j in range(nb):
        k[j] = x[nb + j]
        k[nb + j] = 0.0
    for c in range(nc):
        xb = 0.0
        vb = 0.0
        for j in range(nb):
            xb += g[c, j] * x[j]
            vb += g[c, j] * x[nb + j]
        q = hoisted(p[c])
        xw, vw = x[ow + c], x[ov + c]
        fb, fw, yd, rc, f = suspension_forces(mr, xb, vb, xw, vw, x[oy + c], z[c], coefficients(u[c], q),
                                              (xr[c], vr[c]), q)  # the quarter car's corner, force for force
        for j in range(nb):
            k[nb + j] += g[c, j] * fb  # generalised force Gᵀ·F
        k[ow + c] = vw
        k[ov + c] = fw * q[11]
        k[oy + c] = yd
        r[c], fd[c] = rc, f
        stop[c], tire[c] = contact(xb - xw, xr[c], vr[c], xw, vw, q)  # for the record and the kinks
    for j in range(nb):
        k[nb + j] *= inv_inertia[j]


@njit(cache=True, error_model="numpy", inline="always")
def _along(x, k, dt, xs):
    for j in range(x.shape[0]):
        xs[j] = x[j] + dt * k[j]


@njit(cache=True, error_model="numpy", inline="always")
def _map_z(z, r, ds, p, zs, mr, nc):
    for c in range(nc):
        zs[c] = bouc_wen_z(z[c], ds * r[c], p[c]) if mr else z[c]


# Rows of the scratch array of one car (each row as long as the non-stiff state).
# _C*: the car's state (x, z, U) and its rates (k1, r1) while it is stepped.
(_XS, _K2, _K3, _K4, _R2, _R3, _R4, _ZS, _UM, _UE, _DS, _FD, _STOP, _TIRE, _XRM, _VRM, _XR1, _VR1, _RX0, _RB,
 _RA, _SX, _SZ, _SU, _SK, _SR, _ST, _SW, _DONE, _CX, _CZ, _CU, _CK, _CR) = range(34)
N_SCRATCH = 34


@njit(cache=True, error_model="numpy")
def scratch(n, nc):
    """One thread's scratch for :func:`rollout_car` (rows as long as the non-stiff state, or 3 per corner)."""
    return np.zeros((N_SCRATCH, max(n, 3 * nc)))


@njit(cache=True, error_model="numpy", inline="always")
def _road_at(x0, b, a, tau, inv_h, xr, vr, nc):
    """The road under each corner at the fraction ``tau`` of a substep: the quadratic through its samples
    (``kernel.rates.road_quadratic``) and its slope."""
    for c in range(nc):
        xr[c] = x0[c] + tau * (b[c] + tau * a[c])
        vr[c] = (b[c] + 2.0 * a[c] * tau) * inv_h


@njit(cache=True, error_model="numpy")
def _piece(x, z, u, k1, r1, volts, t0, t1, h, sigma, g, inv_inertia, p, nb, nc, mr, w):
    """RK4 over the fraction [t0, t1] of a substep of h, in place: (x, z, u) and their rates (k1, r1)
    go from the piece's start to its end; w's force rows then hold the end's (the module docstring)."""
    n = x.shape[0]
    hp = (t1 - t0) * h
    e = math.exp(-sigma * 0.5 * hp)
    um, ue = w[_UM], w[_UE]
    for c in range(nc):
        v = volts[c]
        um[c] = v + (u[c] - v) * e  # U is exact under the held command
        ue[c] = v + (um[c] - v) * e
    inv_h = 1.0 / h
    _road_at(w[_RX0], w[_RB], w[_RA], 0.5 * (t0 + t1), inv_h, w[_XRM], w[_VRM], nc)
    _road_at(w[_RX0], w[_RB], w[_RA], t1, inv_h, w[_XR1], w[_VR1], nc)
    xs, zs = w[_XS], w[_ZS]
    fd, stop, tire = w[_FD], w[_STOP], w[_TIRE]
    _along(x, k1, 0.5 * hp, xs)
    _map_z(z, r1, 0.5 * hp, p, zs, mr, nc)
    _rates(xs, zs, um, w[_XRM], w[_VRM], g, inv_inertia, p, nb, nc, mr, w[_K2], w[_R2], fd, stop, tire)
    _along(x, w[_K2], 0.5 * hp, xs)
    _map_z(z, w[_R2], 0.5 * hp, p, zs, mr, nc)
    _rates(xs, zs, um, w[_XRM], w[_VRM], g, inv_inertia, p, nb, nc, mr, w[_K3], w[_R3], fd, stop, tire)
    _along(x, w[_K3], hp, xs)
    _map_z(z, w[_R3], hp, p, zs, mr, nc)
    _rates(xs, zs, ue, w[_XR1], w[_VR1], g, inv_inertia, p, nb, nc, mr, w[_K4], w[_R4], fd, stop, tire)
    h6 = hp / 6.0
    k2, k3, k4 = w[_K2], w[_K3], w[_K4]
    for j in range(n):
        x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    ds = w[_DS]
    for c in range(nc):
        ds[c] = r1[c] + 2.0 * w[_R2, c] + 2.0 * w[_R3, c] + w[_R4, c]
        u[c] = ue[c]
    _map_z(z, ds, h6, p, zs, mr, nc)
    for c in range(nc):
        z[c] = zs[c]
    _rates(x, z, u, w[_XR1], w[_VR1], g, inv_inertia, p, nb, nc, mr, k1, r1, fd, stop, tire)  # first same as last


@njit(cache=True, error_model="numpy")
def _save(x, z, u, k1, r1, g, p, nb, nc, w):
    """Keep a piece's start (state, rates, each corner's tire load and travel past the stops) in w."""
    for j in range(x.shape[0]):
        w[_SX, j] = x[j]
        w[_SK, j] = k1[j]
    for c in range(nc):
        w[_SZ, c], w[_SU, c], w[_SR, c] = z[c], u[c], r1[c]
        w[_ST, c] = p[c, P_FSTATIC] + w[_TIRE, c]
        w[_SW, c] = abs(_sws(x, g, nb, nc, c)) - p[c, P_STROKE]


@njit(cache=True, error_model="numpy")
def _restore(x, z, u, k1, r1, nc, w):
    for j in range(x.shape[0]):
        x[j] = w[_SX, j]
        k1[j] = w[_SK, j]
    for c in range(nc):
        z[c], u[c], r1[c] = w[_SZ, c], w[_SU, c], w[_SR, c]


@njit(cache=True, error_model="numpy", inline="always")
def _sws(x, g, nb, nc, c):
    xb = 0.0
    for j in range(nb):
        xb += g[c, j] * x[j]
    return xb - x[2 * nb + c]


@njit(cache=True, error_model="numpy")
def _first_kink(x, r1, g, p, nb, nc, lift_off, w):
    """(fraction, which) of the first kink a piece from w's saved start to (x, r1) crosses, or (2, −1):
    a corner's internal stroke reversing (r changes sign; z(s) has a kink), its tire leaving or touching
    the road, its suspension reaching or leaving a stop; each placed where its quantity, taken as linear
    in time, passes zero. ``which`` = 3·corner + kind; kinks already split at (w[_DONE]) are skipped."""
    best, which = 2.0, -1
    for c in range(nc):
        for kind in range(3):
            if w[_DONE, 3 * c + kind] != 0.0:
                continue
            if kind == 0:
                q0, q1 = w[_SR, c], r1[c]
            elif kind == 1:
                if not lift_off:
                    continue
                q0, q1 = w[_ST, c], p[c, P_FSTATIC] + w[_TIRE, c]
            else:
                q0, q1 = w[_SW, c], abs(_sws(x, g, nb, nc, c)) - p[c, P_STROKE]
            best, which = earlier_kink(q0, q1, best, which, 3 * c + kind)
    return best, which


@njit(cache=True, error_model="numpy")
def rollout_car(i, states, volts, road, offsets, h, m, g, inv_inertia, p, out, w) -> int:
    """Advance car i over all intervals (the module docstring); its first non-finite interval or −1.
    ``w``: scratch (:func:`scratch`), reused from car to car."""
    nb, nc = g.shape[1], g.shape[0]
    n = 2 * nb + 3 * nc
    mr = p[0, P_KIND] == KIND_MR
    split = p[0, P_ZSPLIT] != 0.0
    lift_off = p[0, P_LIFTOFF] != 0.0
    sigma = p[0, P_SIGMA]
    inv_h = 1.0 / h
    x, z, u, k1, r1 = w[_CX, :n], w[_CZ, :nc], w[_CU, :nc], w[_CK, :n], w[_CR, :nc]
    x[:] = states[i, :n]
    z[:] = states[i, n:n + nc]
    u[:] = states[i, n + nc:n + 2 * nc]
    o = offsets[i]
    for c in range(nc):
        w[_XR1, c] = road[i, c, o]
        w[_VR1, c] = road_rates(road[i, c, o], road[i, c, o + 1], road[i, c, o + 2], inv_h)[0]
    _rates(x, z, u, w[_XR1], w[_VR1], g, inv_inertia, p, nb, nc, mr, k1, r1, w[_FD], w[_STOP], w[_TIRE])
    for kk in range(volts.shape[1]):
        v = volts[i, kk]
        for j in range(m):
            base = o + 2 * (kk * m + j)
            for c in range(nc):
                x0 = road[i, c, base]
                b, a = road_quadratic(x0, road[i, c, base + 1], road[i, c, base + 2])
                w[_RX0, c], w[_RB, c], w[_RA, c] = x0, b, a
            if split:
                _save(x, z, u, k1, r1, g, p, nb, nc, w)
                for c in range(3 * nc):
                    w[_DONE, c] = 0.0
            t0 = 0.0
            for _ in range(3 * nc + 1):  # each kink of each corner splits a substep at most once
                _piece(x, z, u, k1, r1, v, t0, 1.0, h, sigma, g, inv_inertia, p, nb, nc, mr, w)
                if not split:
                    break
                t, which = _first_kink(x, r1, g, p, nb, nc, lift_off, w)
                if t >= 1.0:
                    break
                _restore(x, z, u, k1, r1, nc, w)  # again from the start, to the kink, then on from there
                tk = t0 + t * (1.0 - t0)
                _piece(x, z, u, k1, r1, v, t0, tk, h, sigma, g, inv_inertia, p, nb, nc, mr, w)
                t0 = tk
                w[_DONE, which] = 1.0
                _save(x, z, u, k1, r1, g, p, nb, nc, w)
        ok = True
        for jj in range(n):
            ok = ok and math.isfinite(x[jj]) and math.isfinite(k1[jj])
        for c in range(nc):
            ok = ok and math.isfinite(z[c])
        if not ok:
            return kk
        states[i, :n] = x
        states[i, n:n + nc] = z
        states[i, n + nc:n + 2 * nc] = u
        _record(out[i, kk], x, k1, z, u, w[_FD], w[_STOP], w[_TIRE], g, p, nb, nc)
    return -1


@njit(cache=True, error_model="numpy", inline="always")
def _record(o, x, k, z, u, fd, stop, tire, g, p, nb, nc):
    """The record of ``car.Vehicle.output_names`` at an interval's end."""
    for j in range(nb):
        o[3 * j], o[3 * j + 1], o[3 * j + 2] = x[j], x[nb + j], k[nb + j]
    b = 3 * nb
    ow, ov, oy = 2 * nb, 2 * nb + nc, 2 * nb + 2 * nc
    for c in range(nc):
        xb = 0.0
        vb = 0.0
        ab = 0.0
        for j in range(nb):
            xb += g[c, j] * x[j]
            vb += g[c, j] * x[nb + j]
            ab += g[c, j] * k[nb + j]
        corner_record(o, b, nc, c, (ab, vb, xb), (x[ow + c], x[ov + c], k[ov + c]), tire[c], fd[c], stop[c],
                      p[c, P_FSTATIC], u[c], z[c], x[oy + c])


@njit(cache=True, error_model="numpy")
def rollout_serial(states, volts, road, offsets, h, m, g, inv_inertia, p, out, bad) -> bool:
    """Every car in turn; returns whether any diverged."""
    w = scratch(2 * g.shape[1] + 3 * g.shape[0], g.shape[0])
    diverged = False
    for i in range(states.shape[0]):
        bad[i] = rollout_car(i, states, volts, road, offsets, h, m, g, inv_inertia, p, out, w)
        diverged = diverged or bad[i] >= 0
    return diverged


def rollout(states, volts, road, offsets, h, m, g, inv_inertia, p, out, bad) -> bool:
    """Advance every car (module docstring); ``bad`` (cars, int64) gets each car's first non-finite
    interval or −1. Returns whether any car diverged."""
    # One compiled signature (kernel.layout.one_signature); written out, not as a generator: the single
    # env calls this every step, where a few µs count.
    volts = one_signature(volts, read_only=False)
    g, inv_inertia = one_signature(g, read_only=True), one_signature(inv_inertia, read_only=True)
    p = one_signature(p, read_only=True)
    if states.shape[0] >= PARALLEL_MIN_CARS:
        gp, ip, pp = blocks.padded(g, inv_inertia, p)
        blocks.rollout_parallel(states, volts, road, offsets, float(h), int(m), gp, ip, pp, out, bad, g.shape[1],
                                g.shape[0], numba.get_num_threads())
        return bool(bad.max() >= 0)
    return rollout_serial(states, volts, road, offsets, float(h), int(m), g, inv_inertia, p, out, bad)
