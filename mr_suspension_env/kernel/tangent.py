"""Derivatives of the kernel's own discrete steps (forward mode), for gradients of a return with respect
to the commands (``agents/oracle.py``).

Each ``*_jvp`` function mirrors one function of ``rates``, ``stroke_map``, ``rk4`` and ``one_car`` line by
line: it returns that function's values, computed by the function itself (so they are the kernel's
bit for bit), and their directional derivatives along the tangents passed beside the inputs; the
substep's two (``substep_tangent``, ``two_pieces_tangent``) take its values from the caller instead, which
steps the car once for all eight directions of a Jacobian. Nothing
is approximated: branches take the branch the values take, the exact z map is differentiated in the
form it is evaluated in (the Riccati addition formula's d/du = 4E/D², d/dx = 4E(1−u²)/D²), a split
substep (``one_car.two_pieces``) is differentiated through the place of its split too. Where the
model has a kink (a stroke reversal at a substep's end, a tire exactly at lift-off) the derivative is
the one-sided derivative of the branch taken.

:func:`rollout_jacobians` runs one car over K control intervals as ``one_car.rollout_car`` does and
stores, per interval, the derivatives of the end state and of the reward channels (a_B, SWS, DTL) with
respect to the interval's start state and its command: an adjoint pass over them (``oracle``) gives
the gradient of any return built from those channels with respect to all K commands.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import (
    KIND_MR,
    N_OUT,
    N_STATE,
    OUTPUT_INDEX,
    P_A,
    P_BNEG_KIND,
    P_KIND,
    P_KNEG,
    P_KPOS,
    P_SIGMA,
    P_WNEG,
    P_WPOS,
    P_ZSPLIT,
)
from .one_car import split_point, substep, two_pieces
from .rates import coefficients, contact, finite, hoisted, internal_rate, rates, record, road_quadratic, road_rates
from .stroke_map import bouc_wen_z

# Tangent rows carried through a control interval: the state (x_B, v_B, x_W, v_W, y, z, U) and its
# first-same-as-last rates (a_B, a_W, ẏ, r).
N_CARRY = N_STATE + 4
# Directions of one interval's derivatives: the 7 start states, then the command.
N_DIR = N_STATE + 1
# Reward channels whose derivatives are stored (record columns of ``layout.OUTPUT_NAMES``), in this order.
CHANNELS = ("a_body", "sws", "dtl")
N_CHANNELS = len(CHANNELS)
_CHANNEL_COLS = (OUTPUT_INDEX["a_body"], OUTPUT_INDEX["sws"], OUTPUT_INDEX["dtl"])


@njit(cache=True, error_model="numpy", inline="always")
def _riccati_partials(u, x):
    """(∂/∂u, ∂/∂x) of ``stroke_map._riccati_step(u, x)`` as it is evaluated."""
    if x > 20.0:
        return 0.0, 0.0
    e = math.exp(2.0 * x)
    d = e + 1.0 + u * (e - 1.0)
    g = 4.0 * e / (d * d)
    return g, g * (1.0 - u * u)


@njit(cache=True, error_model="numpy", inline="always")
def _flow_partials(e, u, k, w):
    """(∂F/∂z0, ∂F/∂ds) of F = k·(u(E+1) + E − 1)/(E + 1 + u(E − 1)), u = z0/k, E = e^(2w·ds)."""
    d = e + 1.0 + u * (e - 1.0)
    g = 4.0 * e / (d * d)
    return g, k * w * g * (1.0 - u * u)


@njit(cache=True, error_model="numpy", inline="always")
def bouc_wen_z_partials(z0, ds, p):
    """(z, ∂z/∂z0, ∂z/∂ds) of ``stroke_map.bouc_wen_z(z0, ds, p)``, branch by branch.

    The odd symmetry cancels in the partials (z = s·F(s·z0, s·ds) with s = ±1). Where z crosses 0 on
    its way from the b₋ to the b₊ branch at the stroke s0(z0), ∂/∂z0 carries −∂F/∂ds·ds0/dz0.
    """
    z = bouc_wen_z(z0, ds, p)
    sign = math.copysign(1.0, ds)
    z0 *= sign
    ds *= sign
    dcross = 0.0  # ds0/dz0 where z crosses 0 first
    if z0 < 0.0:
        kind = p[P_BNEG_KIND]
        k = p[P_KNEG]
        w = p[P_WNEG]
        if kind > 0.0:
            u = z0 / k
            e = math.exp(2.0 * w * ds)
            if e - 1.0 < -u * (e + 1.0):
                pz, ps = _flow_partials(e, u, k, w)
                return z, pz, ps
            s0 = math.atanh(-u) / w
            dcross = -1.0 / (p[P_A] * (1.0 - u * u))
        elif kind < 0.0:
            s0 = math.atan(-z0 / k) / w
            u = z0 / k
            if ds < s0:
                t = math.tan(w * ds)
                den = 1.0 - u * t
                return z, (1.0 + t * t) / (den * den), k * (1.0 + u * u) / (den * den) * w * (1.0 + t * t)
            dcross = -1.0 / (p[P_A] * (1.0 + u * u))
        else:
            s0 = -z0 / p[P_A]
            if ds < s0:
                return z, 1.0, p[P_A]
            dcross = -1.0 / p[P_A]
        ds -= s0
        z0 = 0.0
    kpos = p[P_KPOS]
    gu, gx = _riccati_partials(z0 / kpos, p[P_WPOS] * ds)
    ps = kpos * p[P_WPOS] * gx
    if dcross != 0.0:
        return z, -ps * dcross, ps
    return z, gu, ps


@njit(cache=True, error_model="numpy", inline="always")
def coefficients_jvp(u, du, q):
    """:func:`rates.coefficients` and its tangent along du."""
    c0, c1, alpha, inv = coefficients(u, q)
    dc0, dc1 = q[1] * du, q[3] * du
    return (c0, c1, alpha, inv), (dc0, dc1, q[5] * du, -inv * inv * (dc0 + dc1))


@njit(cache=True, error_model="numpy", inline="always")
def contact_jvp(sws, xr, vr, xw, vw, q, dsws, dxr, dvr, dxw, dvw):
    """:func:`rates.contact` and its tangent."""
    stop, tire = contact(sws, xr, vr, xw, vw, q)
    over = abs(sws) - q[15]
    dstop = -2.0 * q[16] * over * dsws if over > 0.0 else 0.0
    raw = q[9] * (xr - xw) + q[18] * (vr - vw)
    dtire = q[9] * (dxr - dxw) + q[18] * (dvr - dvw)
    if q[13] and not raw > -q[14]:  # lifted off: the tire force is the constant −F_static
        dtire = 0.0
    return stop, tire, dstop, dtire


@njit(cache=True, error_model="numpy", inline="always")
def rates_jvp(mr, xb, vb, xw, vw, y, z, coef, road, q, dxb, dvb, dxw, dvw, dy, dz, dcoef, droad):
    """:func:`rates.rates` (a_B, a_W, ẏ, r, f_d) and its tangent; droad = (dx_r, dẋ_r)."""
    out = rates(mr, xb, vb, xw, vw, y, z, coef, road, q)
    xr, vr = road
    dxr, dvr = droad
    sws = xb - xw
    dsws = dxb - dxw
    if mr:
        c0, c1, alpha, inv = coef
        dc0, dc1, dalpha, dinv = dcoef
        num = (internal_rate(xb, vb, vw, y, z, c0, c1, alpha, q[6], 1.0))
        dnum = dalpha * z + alpha * dz + dc0 * vb + c0 * dvb + dc1 * vw + c1 * dvw + q[6] * (dxb - dy)
        yd = out[2]
        dyd = dnum * inv + num * dinv
        dfd = dc1 * (yd - vw) + c1 * (dyd - dvw) + q[7] * dsws
        dr = dvb - dyd
    else:
        dfd = q[12] * (dvb - dvw)
        dyd = 0.0
        dr = 0.0
    if q[17]:
        _, _, dstop, dtire = contact_jvp(sws, xr, vr, xw, vw, q, dsws, dxr, dvr, dxw, dvw)
        dab = (-q[8] * dsws - dfd + dstop) * q[10]
        daw = (q[8] * dsws + dfd - dstop + dtire) * q[11]
    else:
        dab = (-q[8] * dsws - dfd) * q[10]
        daw = (q[8] * dsws + dfd + q[9] * (dxr - dxw)) * q[11]
    return out, (dab, daw, dyd, dr, dfd)


@njit(cache=True, error_model="numpy", inline="always")
def stage_jvp(mr, xb, vb, xw, vw, y, slopes, dt, z, coef, road, q, d_start, d_slopes, ddt, dz, dcoef, droad):
    """``rk4.stage`` and its tangent: d_start = tangents of (x_B, v_B, x_W, v_W, y), d_slopes of
    ``slopes``, ddt of ``dt``."""
    svb, svw, sab, saw, syd = slopes
    dxb, dvb, dxw, dvw, dy = d_start
    dsvb, dsvw, dsab, dsaw, dsyd = d_slopes
    vbn = vb + dt * sab
    vwn = vw + dt * saw
    out, dout = rates_jvp(
        mr, xb + dt * svb, vbn, xw + dt * svw, vwn, y + dt * syd, z, coef, road, q,
        dxb + ddt * svb + dt * dsvb, dvb + ddt * sab + dt * dsab, dxw + ddt * svw + dt * dsvw,
        dvw + ddt * saw + dt * dsaw, dy + ddt * syd + dt * dsyd, dz, dcoef, droad,
    )
    dvbn = dvb + ddt * sab + dt * dsab
    dvwn = dvw + ddt * saw + dt * dsaw
    ab, aw, yd, r, _ = out
    dab, daw, dyd, dr, _ = dout
    return (vbn, vwn, ab, aw, yd, r), (dvbn, dvwn, dab, daw, dyd, dr)


@njit(cache=True, error_model="numpy", inline="always")
def _z_jvp(mr, z, dz, ds, dds, p):
    """The stage's z from ``bouc_wen_z(z, ds)`` and its tangent (z unchanged for the passive car)."""
    if not mr:
        return z, dz
    zn, pz, ps = bouc_wen_z_partials(z, ds, p)
    return zn, pz * dz + ps * dds


@njit(cache=True, error_model="numpy", inline="always")
def _sum_jvp(k1, k2, k3, k4, h6, d1, d2, d3, d4, dh6):
    """h/6·(K1 + 2K2 + 2K3 + K4) in ``rk4``'s order, and its tangent."""
    acc = (k1 + 2.0 * k2) + 2.0 * k3
    dacc = (d1 + 2.0 * d2) + 2.0 * d3
    return dh6 * (acc + k4) + h6 * (dacc + d4)


@njit(cache=True, error_model="numpy")
def substep_tangent(res, start, v, rm, r1_road, h, e_half, mr, q, p, dstart, dv, drm, dr1_road, dh, de_half):
    """The tangent of ``one_car.substep``: start = (x_B, v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, r) as the
    substep reads them, dstart its tangent (length ``N_CARRY``), ``res`` the substep's result for these
    arguments (taken once by the caller for all directions of a Jacobian); returns the tangent of the
    result's first 11 entries."""
    xb, vb, xw, vw, y, z, u, ab1, aw1, yd1, r1 = start
    dxb, dvb, dxw, dvw, dy, dz, du, dab1, daw1, dyd1, dr1 = dstart
    h2, dh2 = 0.5 * h, 0.5 * dh
    u_mid = v + (u - v) * e_half
    du_mid = dv + (du - dv) * e_half + (u - v) * de_half
    du_end = dv + (du_mid - dv) * e_half + (u_mid - v) * de_half
    u_end = v + (u_mid - v) * e_half
    coef_mid, dcoef_mid = coefficients_jvp(u_mid, du_mid, q)
    coef_end, dcoef_end = coefficients_jvp(u_end, du_end, q)
    d0 = (dxb, dvb, dxw, dvw, dy)
    z2, dz2 = _z_jvp(mr, z, dz, h2 * r1, dh2 * r1 + h2 * dr1, p)
    s2, ds2 = stage_jvp(mr, xb, vb, xw, vw, y, (vb, vw, ab1, aw1, yd1), h2, z2, coef_mid, rm, q,
                        d0, (dvb, dvw, dab1, daw1, dyd1), dh2, dz2, dcoef_mid, drm)
    z3, dz3 = _z_jvp(mr, z, dz, h2 * s2[5], dh2 * s2[5] + h2 * ds2[5], p)
    s3, ds3 = stage_jvp(mr, xb, vb, xw, vw, y, s2[:5], h2, z3, coef_mid, rm, q, d0, ds2[:5], dh2, dz3, dcoef_mid, drm)
    z4, dz4 = _z_jvp(mr, z, dz, h * s3[5], dh * s3[5] + h * ds3[5], p)
    s4, ds4 = stage_jvp(mr, xb, vb, xw, vw, y, s3[:5], h, z4, coef_end, r1_road, q, d0, ds3[:5], dh, dz4, dcoef_end,
                        dr1_road)
    h6, dh6 = h / 6.0, dh / 6.0
    dxb_n = dxb + _sum_jvp(vb, s2[0], s3[0], s4[0], h6, dvb, ds2[0], ds3[0], ds4[0], dh6)
    dxw_n = dxw + _sum_jvp(vw, s2[1], s3[1], s4[1], h6, dvw, ds2[1], ds3[1], ds4[1], dh6)
    dvb_n = dvb + _sum_jvp(ab1, s2[2], s3[2], s4[2], h6, dab1, ds2[2], ds3[2], ds4[2], dh6)
    dvw_n = dvw + _sum_jvp(aw1, s2[3], s3[3], s4[3], h6, daw1, ds2[3], ds3[3], ds4[3], dh6)
    dy_n = dy + _sum_jvp(yd1, s2[4], s3[4], s4[4], h6, dyd1, ds2[4], ds3[4], ds4[4], dh6)
    ds_z = h6 * ((r1 + 2.0 * s2[5]) + 2.0 * s3[5] + s4[5])
    dds_z = _sum_jvp(r1, s2[5], s3[5], s4[5], h6, dr1, ds2[5], ds3[5], ds4[5], dh6)
    _, dz_n = _z_jvp(mr, z, dz, ds_z, dds_z, p)
    xb_n, vb_n, xw_n, vw_n, y_n, z_n = res[0], res[1], res[2], res[3], res[4], res[5]
    _, dend = rates_jvp(mr, xb_n, vb_n, xw_n, vw_n, y_n, z_n, coef_end, r1_road, q,
                        dxb_n, dvb_n, dxw_n, dvw_n, dy_n, dz_n, dcoef_end, dr1_road)
    return (dxb_n, dvb_n, dxw_n, dvw_n, dy_n, dz_n, du_end, dend[0], dend[1], dend[2], dend[3])


@njit(cache=True, error_model="numpy")
def split_point_jvp(start, xr0, vr0, end_xb, end_xw, end_vw, end_r, xr1, vr1, q, dstart, dend):
    """``one_car.split_point`` (t) and its tangent; dstart the tangent of ``start``, dend that of the
    unsplit substep's end (x_B, v_B, x_W, v_W, y, z, U, a_B, a_W, ẏ, r)."""
    t = split_point(start, xr0, vr0, end_xb, end_xw, end_vw, end_r, xr1, vr1, q)
    best, dbest = 2.0, 0.0
    r0 = start[10]
    if r0 * end_r < 0.0:
        den = r0 - end_r
        best, dbest = r0 / den, (r0 * dend[10] - end_r * dstart[10]) / (den * den)
    if q[13]:
        g0 = q[14] + q[9] * (xr0 - start[2]) + q[18] * (vr0 - start[3])
        g1 = q[14] + q[9] * (xr1 - end_xw) + q[18] * (vr1 - end_vw)
        if g0 * g1 < 0.0:
            dg0 = -q[9] * dstart[2] - q[18] * dstart[3]
            dg1 = -q[9] * dend[2] - q[18] * dend[3]
            den = g0 - g1
            if g0 / den < best:
                best, dbest = g0 / den, (g0 * dg1 - g1 * dg0) / (den * den)
    s0, s1 = start[0] - start[2], end_xb - end_xw
    e0 = abs(s0) - q[15]
    e1 = abs(s1) - q[15]
    if e0 * e1 < 0.0:
        de0 = math.copysign(1.0, s0) * (dstart[0] - dstart[2])
        de1 = math.copysign(1.0, s1) * (dend[0] - dend[2])
        den = e0 - e1
        if e0 / den < best:
            best, dbest = e0 / den, (e0 * de1 - e1 * de0) / (den * den)
    return t, dbest


@njit(cache=True, error_model="numpy")
def two_pieces_tangent(pieces, start, t, v, xr0, xrm, xr1, h, mr, q, p, dstart, dt, dv):
    """The tangent of the end of ``one_car.two_pieces`` (as ``in_two_pieces`` returns it), the split's place
    t moving by dt; ``pieces`` is ``two_pieces`` for these arguments (the state at the split and at the
    end), taken once by the caller for all directions."""
    b, a = road_quadratic(xr0, xrm, xr1)
    inv_h = 1.0 / h
    sigma = p[P_SIGMA]
    h1, dh1 = t * h, dt * h
    e1 = math.exp(-sigma * 0.5 * h1)
    r = pieces[0]
    dr = substep_tangent(
        r, start, v, (xr0 + 0.5 * t * (b + 0.5 * t * a), (b + t * a) * inv_h),
        (xr0 + t * (b + t * a), (b + 2.0 * t * a) * inv_h), h1, e1, mr, q, p,
        dstart, dv, ((0.5 * b + 0.5 * t * a) * dt, a * inv_h * dt), ((b + 2.0 * t * a) * dt, 2.0 * a * inv_h * dt),
        dh1, -sigma * 0.5 * dh1 * e1,
    )
    h2 = h - h1
    e2 = math.exp(-sigma * 0.5 * h2)
    tm, dtm = 0.5 * (1.0 + t), 0.5 * dt
    return substep_tangent(
        pieces[1], r[:11], v, (xr0 + tm * (b + tm * a), (b + 2.0 * tm * a) * inv_h), (xr1, (b + 2.0 * a) * inv_h),
        h2, e2, mr, q, p, dr, dv, ((b + 2.0 * tm * a) * dtm, 2.0 * a * inv_h * dtm), (0.0, 0.0), -dh1,
        sigma * 0.5 * dh1 * e2,
    )


@njit(cache=True, error_model="numpy")
def rollout_jacobians(state, volts, road, h, m, p, states_out, channels, jac_state, jac_channels):
    """One car from ``state`` (7,) over K = len(volts) intervals of m substeps of h on ``road``
    (2·m·K + 1 half-substep samples), as ``one_car.rollout_car`` advances it.

    Fills states_out (K + 1, 7) with the state at every interval boundary, channels (K, 3) with a_B, SWS
    and DTL at each interval's end (the record's values), jac_state (K, 7, 8) with ∂(end state)/∂(start
    state, command) of each interval and jac_channels (K, 3, 8) with ∂(channels)/∂(start state, command).
    Returns the first non-finite interval, or −1.
    """
    mr = p[P_KIND] == KIND_MR
    split = p[P_ZSPLIT] != 0.0
    q = hoisted(p)
    inv_h = 1.0 / h
    e_half = math.exp(-p[P_SIGMA] * 0.5 * h)
    s = state.copy()
    states_out[0] = s
    tan = np.zeros((N_DIR, N_CARRY))
    nxt = np.zeros((N_DIR, N_CARRY))
    rec = np.empty(N_OUT)
    for k in range(volts.shape[0]):
        o = 2 * m * k
        vr_start = road_rates(road[o], road[o + 1], road[o + 2], inv_h)[0]
        if k > 0 and q[17]:  # the rollouts carry the previous substep's end rate of the road
            vr_start = road_rates(road[o - 2], road[o - 1], road[o], inv_h)[2]
        coef, _ = coefficients_jvp(s[6], 0.0, q)
        cur = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], 0.0, 0.0, 0.0, 0.0)
        for d in range(N_DIR):
            tan[d, :] = 0.0
            if d < N_STATE:
                tan[d, d] = 1.0
            dcoef = coefficients_jvp(s[6], tan[d, 6], q)[1]
            out, dout = rates_jvp(mr, s[0], s[1], s[2], s[3], s[4], s[5], coef, (road[o], vr_start), q,
                                  tan[d, 0], tan[d, 1], tan[d, 2], tan[d, 3], tan[d, 4], tan[d, 5], dcoef, (0.0, 0.0))
            cur = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], out[0], out[1], out[2], out[3])
            tan[d, 7], tan[d, 8], tan[d, 9], tan[d, 10] = dout[0], dout[1], dout[2], dout[3]
        v = volts[k]
        vr1 = vr_start
        for j in range(m):
            base = o + 2 * j
            x0, xm, x1 = road[base], road[base + 1], road[base + 2]
            vr0, vrm, vr1 = road_rates(x0, xm, x1, inv_h) if q[17] else (0.0, 0.0, 0.0)
            # the primal substep (and its split) once; then each direction's tangent along it
            res = substep(cur[0], cur[1], cur[2], cur[3], cur[4], cur[5], cur[6], cur[7], cur[8], cur[9], cur[10],
                          v, (xm, vrm), (x1, vr1), h, e_half, mr, q, p)
            t = split_point(cur, x0, vr0, res[0], res[2], res[3], res[10], x1, vr1, q) if split else 2.0
            pieces = two_pieces(cur, t, v, x0, xm, x1, h, mr, q, p) if t < 1.0 else (res, res)
            for d in range(N_DIR):
                t_ = tan[d]
                dstart = (t_[0], t_[1], t_[2], t_[3], t_[4], t_[5], t_[6], t_[7], t_[8], t_[9], t_[10])
                dv = 1.0 if d == N_STATE else 0.0
                dres = substep_tangent(res, cur, v, (xm, vrm), (x1, vr1), h, e_half, mr, q, p, dstart, dv, (0.0, 0.0),
                                       (0.0, 0.0), 0.0, 0.0)
                if t < 1.0:
                    dts = split_point_jvp(cur, x0, vr0, res[0], res[2], res[3], res[10], x1, vr1, q, dstart, dres)[1]
                    dres = two_pieces_tangent(pieces, cur, t, v, x0, xm, x1, h, mr, q, p, dstart, dts, dv)
                for i in range(N_CARRY):
                    nxt[d, i] = dres[i]
            res = pieces[1]
            tan[:, :] = nxt
            cur = (res[0], res[1], res[2], res[3], res[4], res[5], res[6], res[7], res[8], res[9], res[10])
        xb, vb, xw, vw, y, z, u, ab, aw = cur[0], cur[1], cur[2], cur[3], cur[4], cur[5], cur[6], cur[7], cur[8]
        if not finite(xb, vb, xw, vw, y, z, ab, aw):
            return k
        s[0], s[1], s[2], s[3], s[4], s[5], s[6] = xb, vb, xw, vw, y, z, u
        states_out[k + 1] = s
        xr_end = road[o + 2 * m]
        record(rec, xb, vb, ab, xw, vw, aw, res[11], y, z, u, (xr_end, vr1), q)  # the rollouts' own record
        for c in range(N_CHANNELS):
            channels[k, c] = rec[_CHANNEL_COLS[c]]
        for d in range(N_DIR):
            for i in range(N_STATE):
                jac_state[k, i, d] = tan[d, i]
            jac_channels[k, 0, d] = tan[d, 7]
            jac_channels[k, 1, d] = tan[d, 0] - tan[d, 2]
            if q[17]:
                jac_channels[k, 2, d] = contact_jvp(xb - xw, xr_end, vr1, xw, vw, q, 0.0, 0.0, 0.0,
                                                    tan[d, 2], tan[d, 3])[3]
            else:
                jac_channels[k, 2, d] = -q[9] * tan[d, 2]
    return -1


@njit(cache=True, error_model="numpy")
def adjoint(jac_state, jac_channels, g_channels, grad):
    """grad[k] = d(return)/d(command k) for a return whose derivative with respect to each interval's
    channels is g_channels (K, 3), by the adjoint recursion over :func:`rollout_jacobians`' Jacobians:
    λ_K = 0, (λ_k, grad_k) = J_kᵀ·λ_(k+1) + C_kᵀ·g_k, with λ_k the return's derivative by the state at
    the start of interval k."""
    lam = np.zeros(N_STATE)
    tot = np.zeros(N_DIR)
    for k in range(jac_state.shape[0] - 1, -1, -1):
        for d in range(N_DIR):
            acc = 0.0
            for i in range(N_STATE):
                acc += jac_state[k, i, d] * lam[i]
            for c in range(N_CHANNELS):
                acc += jac_channels[k, c, d] * g_channels[k, c]
            tot[d] = acc
        grad[k] = tot[N_STATE]
        for i in range(N_STATE):
            lam[i] = tot[i]
    return lam
