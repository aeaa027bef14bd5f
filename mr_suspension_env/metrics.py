"""Ride-comfort, suspension-travel and road-holding metrics: numpy arrays in, numbers out.

Body acceleration is assessed as ISO 2631-1:1997 prescribes for vertical whole-body vibration of a
seated person: frequency weighting Wk (Annex A: band limiting 0.4–100 Hz, acceleration–velocity
transition at 12.5 Hz, upward step at 2.37/3.35 Hz), then RMS (a_w), the fourth-power vibration dose
value (VDV) and the crest factor, and the Annex C comfort reactions of public transport. Rotational
vibration (the half and full car's pitch and roll) takes the standard's We weighting.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .params import SWS_LIMIT

# ISO 2631-1 Annex A, Wk: (f1, f2) band limits; f3, f4, Q4 transition; f5, Q5, f6, Q6 upward step.
WK_F1, WK_F2, WK_Q1 = 0.4, 100.0, 1.0 / math.sqrt(2.0)
WK_F3, WK_F4, WK_Q4 = 12.5, 12.5, 0.63
WK_F5, WK_Q5, WK_F6, WK_Q6 = 2.37, 0.91, 3.35, 0.91

# Below this rate the bilinear transform warps Wk's band noticeably; filter at a multiple instead.
WK_MIN_FILTER_RATE = 2000.0  # Hz

DEFAULT_RATTLE_LIMIT = SWS_LIMIT  # m, ± suspension travel to the bump stops

# ISO 2631-1 Annex C: likely reactions to a_w in public transport (the bands overlap on purpose).
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


# ISO 2631-1 Annex A, We (rotational vibration, all directions): the same band limiting, an
# acceleration–velocity transition at 1 Hz (Q 0.63) and no upward step.
WE_F3, WE_F4, WE_Q4 = 1.0, 1.0, 0.63
WEIGHTINGS = ("wk", "we")


def _analog_ba(kind: str = "wk") -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of Wk(s) or We(s) as polynomials in s (descending powers)."""
    if kind not in WEIGHTINGS:
        raise ValueError(f"weighting must be one of {', '.join(WEIGHTINGS)}, got {kind!r}")
    f3, f4, q4 = (WK_F3, WK_F4, WK_Q4) if kind == "wk" else (WE_F3, WE_F4, WE_Q4)
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (WK_F1, WK_F2, f3, f4, WK_F5, WK_F6))
    factors = [
        ([1.0, 0.0, 0.0], [1.0, w1 / WK_Q1, w1**2]),  # high-pass, 2nd-order Butterworth
        ([w2**2], [1.0, w2 / WK_Q1, w2**2]),  # low-pass, 2nd-order Butterworth
        ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (q4 * w4), 1.0]),  # acceleration–velocity transition
    ]
    if kind == "wk":  # upward step, normalised to (ω5/ω6)² at low frequency and 1 at high frequency
        factors.append(([w5**2 / w6**2 / w5**2, w5**2 / w6**2 / (WK_Q5 * w5), w5**2 / w6**2],
                        [1.0 / w6**2, 1.0 / (WK_Q6 * w6), 1.0]))
    num, den = np.array([1.0]), np.array([1.0])
    for b, a in factors:
        num, den = np.polymul(num, b), np.polymul(den, a)
    return num, den


def weighting_gain(frequency_hz: float | np.ndarray, kind: str = "wk") -> float | np.ndarray:
    """|W(j2πf)| of ISO 2631-1's Wk (0.482 at 1 Hz, 1.054 at 6.3 Hz) or We (0.880 at 1 Hz, 0.160 at 6.3 Hz)."""
    f = np.asarray(frequency_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ValueError(f"frequency_hz must be finite and non-negative, got {frequency_hz!r}")
    from scipy import signal  # here, not at import: scipy.signal costs ~1 s to import (see roads.spatial_psd)

    num, den = _analog_ba(kind)
    _, h = signal.freqs(num, den, worN=2 * np.pi * np.atleast_1d(f))
    g = np.abs(h)
    return float(g[0]) if f.ndim == 0 else g


def wk_gain(frequency_hz: float | np.ndarray) -> float | np.ndarray:
    """|Wk(j2πf)| from the standard's filter definition (0.482 at 1 Hz, 1.054 at 6.3 Hz)."""
    return weighting_gain(frequency_hz, "wk")


@lru_cache(maxsize=32)
def weighting_sos(fs: float, kind: str = "wk") -> np.ndarray:
    """Digital Wk or We as second-order sections at sampling rate ``fs`` (bilinear transform of the
    analog filter). Only accurate where fs is well above the band; :func:`weight` resamples for you
    below :data:`WK_MIN_FILTER_RATE`."""
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    from scipy import signal  # here, not at import (see weighting_gain)

    num, den = _analog_ba(kind)
    z, p, k = signal.tf2zpk(num, den)
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs)
    return signal.zpk2sos(zd, pd, kd)


def wk_sos(fs: float) -> np.ndarray:
    """Digital Wk at ``fs`` (:func:`weighting_sos`); the env's causal reward filter uses it at its rate."""
    return weighting_sos(fs, "wk")


def weight(acceleration: np.ndarray, fs: float, kind: str = "wk") -> np.ndarray:
    """Wk- or We-weighted acceleration (causal, as a measuring instrument filters), same length and rate.

    Below :data:`WK_MIN_FILTER_RATE` the signal is band-limited-upsampled (``scipy.signal.resample_poly``),
    filtered there and decimated back, so the bilinear warping stays negligible.
    """
    from scipy import signal  # here, not at import (see weighting_gain)

    a = _series(acceleration, "acceleration")
    fs = _rate(fs)
    factor = max(1, math.ceil(WK_MIN_FILTER_RATE / fs))
    if factor == 1:
        return signal.sosfilt(weighting_sos(fs, kind), a)
    up = signal.resample_poly(a, factor, 1)
    return signal.sosfilt(weighting_sos(fs * factor, kind), up)[::factor]


def weight_wk(acceleration: np.ndarray, fs: float) -> np.ndarray:
    """Wk-weighted acceleration (:func:`weight`)."""
    return weight(acceleration, fs, "wk")


def comfort_band(a_w: float) -> str:
    """ISO 2631-1 Annex C reaction for a_w (m/s²); where bands overlap both are named ("a / b")."""
    if not (math.isfinite(a_w) and a_w >= 0):
        raise ValueError(f"a_w must be a finite non-negative acceleration, got {a_w!r}")
    names = [name for lo, hi, name in COMFORT_BANDS if lo <= a_w < hi]
    return " / ".join(names)


def _series(x: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values (first at index {int(np.argmin(np.isfinite(a)))})")
    return a


def _rate(fs: float) -> float:
    if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    return float(fs)


def rms(x: np.ndarray) -> float:
    a = _series(x, "signal")
    return float(np.sqrt(np.mean(a * a)))


def vdv(weighted_acceleration: np.ndarray, fs: float) -> float:
    """Vibration dose value (∫a_w⁴ dt)^(1/4), m/s^1.75."""
    a = _series(weighted_acceleration, "weighted_acceleration")
    return float((np.sum(a**4) / _rate(fs)) ** 0.25)


def body_acceleration_metrics(acceleration: np.ndarray, fs: float) -> dict[str, float | str]:
    """RMS, peak, a_w (Wk RMS), VDV, crest factor (peak/RMS of the weighted signal), comfort band."""
    a = _series(acceleration, "acceleration")
    aw_t = weight_wk(a, fs)
    a_w = rms(aw_t)
    return {
        "acc_rms": rms(a),
        "acc_peak": float(np.max(np.abs(a))),
        "acc_aw": a_w,
        "acc_vdv": vdv(aw_t, fs),
        "acc_crest_factor": float(np.max(np.abs(aw_t)) / a_w) if a_w > 0 else 0.0,
        "comfort": comfort_band(a_w),
    }


def sws_metrics(sws: np.ndarray, limit: float = DEFAULT_RATTLE_LIMIT) -> dict[str, float]:
    """RMS and peak |SWS| (m), and the fraction of samples beyond ±limit (bump-stop contact)."""
    x = _series(sws, "sws")
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"limit must be a positive travel in m, got {limit!r}")
    return {
        "sws_rms": rms(x),
        "sws_peak": float(np.max(np.abs(x))),
        "sws_beyond_limit_fraction": float(np.mean(np.abs(x) > limit)),
    }


def dtl_metrics(dtl: np.ndarray, static_load: float) -> dict[str, float]:
    """RMS and peak |DTL| over the static tire load, and the fraction of time the wheel lifts off.

    Lift-off: the total tire force static_load + DTL (compression positive) reaches zero.
    """
    x = _series(dtl, "dtl")
    if not (math.isfinite(static_load) and static_load > 0):
        raise ValueError(f"static_load must be a positive force in N, got {static_load!r}")
    return {
        "dtl_rms_ratio": rms(x) / static_load,
        "dtl_peak_ratio": float(np.max(np.abs(x))) / static_load,
        "lift_off_fraction": float(np.mean(x <= -static_load)),
    }


def damper_metrics(voltage: np.ndarray, force: np.ndarray, velocity: np.ndarray) -> dict[str, float]:
    """Mean command (V), RMS damper force (N), mean dissipated power f_d·(ẋ_B − ẋ_W) (W)."""
    v, f, dv = _series(voltage, "voltage"), _series(force, "force"), _series(velocity, "velocity")
    if not (v.shape == f.shape == dv.shape):
        raise ValueError(f"voltage, force and velocity must have one length, got {v.size}, {f.size}, {dv.size}")
    return {"voltage_mean": float(np.mean(v)), "force_rms": rms(f), "power_dissipated": float(np.mean(f * dv))}


def episode_metrics(
    a_body: np.ndarray,
    sws: np.ndarray,
    dtl: np.ndarray,
    voltage: np.ndarray,
    damper_force: np.ndarray,
    sws_rate: np.ndarray,
    fs: float,
    static_load: float,
    rattle_limit: float = DEFAULT_RATTLE_LIMIT,
    airborne: np.ndarray | None = None,
    stop_force: np.ndarray | None = None,
) -> dict[str, float | str]:
    """Every metric of this module for one episode (equal-length series sampled at ``fs``); with the
    ``airborne`` and ``stop_force`` histories (the env's info), :func:`limit_metrics` too."""
    out = (
        body_acceleration_metrics(a_body, fs)
        | sws_metrics(sws, rattle_limit)
        | dtl_metrics(dtl, static_load)
        | damper_metrics(voltage, damper_force, sws_rate)
    )
    if airborne is not None and stop_force is not None:
        out |= limit_metrics(airborne, stop_force)
    return out


def limit_metrics(airborne: np.ndarray, stop_force: np.ndarray) -> dict[str, float]:
    """Share of the samples with the tire off the road (``airborne_share``; in the paper's car, where its
    two-sided tire pulls) and with the suspension on its stops (``stops_share``), and the stops' peak
    force (N)."""
    airborne, stop_force = np.asarray(airborne, dtype=float), np.asarray(stop_force, dtype=float)
    return {"airborne_share": float(np.mean(airborne > 0.5)), "stops_share": float(np.mean(stop_force != 0.0)),
            "stop_force_peak": float(np.max(np.abs(stop_force), initial=0.0))}


def result_metrics(result, static_load: float, rattle_limit: float = DEFAULT_RATTLE_LIMIT) -> dict[str, float | str]:
    """:func:`episode_metrics` of a :class:`~mr_suspension_env.simulate.SimulationResult`."""
    fs = 1.0 / float(result.t[1] - result.t[0])
    return episode_metrics(result.a_body, result.sws, result.dtl, result.voltage_command, result.damper_force,
                           result.sws_rate, fs, static_load, rattle_limit)
