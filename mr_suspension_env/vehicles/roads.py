"""Two-track ISO 8608 roads for the full car: left and right wheel paths with the coherence of an
isotropic road surface.

Coherence model: the isotropic surface of Robson ("Road surface description and vehicle response",
Int. J. Vehicle Design 1, 1979; Kamash & Robson, J. Sound Vib. 57, 1978): a 2-D random surface whose
statistics are the same in every direction, sampled along two parallel tracks a distance B apart.
For a profile PSD G(n) = G(n0)·(n/n0)^(−w), its 2-D spectrum is ∝ |k|^(−w−1), and the cross-spectrum of
the two tracks over the auto-spectrum is real and

    ρ(n) = 2/Γ(ν) · (x/2)^ν · K_ν(x),  x = 2π·n·B,  ν = w/2     (w = 2: ρ = x·K₁(x)),

K_ν the modified Bessel function of the second kind; the (magnitude-squared) coherence is ρ². Long
waves are shared by both tracks (ρ → 1), short ones independent (ρ → 0): ρ = 0.5 at n ≈ 0.13 cycle/m
(a 7.7 m wave) for B = 1.5 m. Construction (Liu, Wang, Shan & He, Mech. Syst. Signal Process. 2015): each track is a
common profile with PSD ρ·G plus its own independent one with PSD (1 − ρ)·G, so each has PSD G and
their cross-spectrum is ρ·G. Measured roads are often somewhat less coherent than isotropy predicts at
long wavelengths (Bogsjö, Vehicle System Dynamics 2008); the model is the standard's-era default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy import special
from scipy.interpolate import CubicSpline

from ..checks import finite_number
from ..roads import (
    BANK_POINTS,
    BANK_SEED,
    BANK_SPACING,
    ISO8608_BAND,
    ISO8608_CLASSES,
    ISO8608_N0,
    MAX_SPEED,
    ISO8608BankRoad,
    Road,
    check_profile_points,
    check_road_class,
)


def isotropic_correlation(n: np.ndarray, track_width: float, waviness: float = 2.0) -> np.ndarray:
    """ρ(n): the two tracks' cross-spectrum over their auto-spectrum (module docstring); coherence is ρ²."""
    x = 2 * np.pi * np.asarray(n, dtype=float) * track_width
    nu = 0.5 * waviness
    with np.errstate(invalid="ignore", over="ignore"):
        rho = 2.0 / special.gamma(nu) * (0.5 * x) ** nu * special.kv(nu, x)
    return np.where(x > 0, np.nan_to_num(rho, nan=0.0), 1.0)  # x → 0: ρ → 1; x large: K_ν underflows to 0


@dataclass(frozen=True)
class ProfileRoad(Road):
    """A road from a periodic profile (distance, height), read at distance speed·t by a C² cubic spline."""

    distance: np.ndarray = field(repr=False)
    height: np.ndarray = field(repr=False)
    speed: float = 20.0
    _spline: CubicSpline = field(init=False, repr=False, compare=False)
    _slope: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        finite_number(self.speed, "speed", positive=True, at_most=MAX_SPEED)
        spline = CubicSpline(self.distance, self.height, bc_type="periodic")
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "_slope", spline.derivative())

    def position(self, t: np.ndarray) -> np.ndarray:
        return self._spline(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.speed * self._slope(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")


@dataclass(frozen=True)
class TwoTrackISO8608Road:
    """Left and right wheel paths of an ISO 8608 road, ``track_width`` apart, coherent as an isotropic
    surface (module docstring). ``left`` and ``right`` are roads; both start at height 0 at t = 0 and
    repeat past the profile's end, as ``ISO8608Road`` does."""

    road_class: str = "C"
    speed: float = 20.0  # m/s
    duration: float = 10.0  # s of travel the profile must cover
    seed: int = 0
    track_width: float = 1.516  # m (the sedan's mean track)
    waviness: float = 2.0
    spacing: float = 0.05  # m
    left: ProfileRoad = field(init=False, repr=False, compare=False)
    right: ProfileRoad = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_road_class(self.road_class)
        finite_number(self.speed, "speed", positive=True, at_most=MAX_SPEED)
        finite_number(self.duration, "duration", positive=True)
        finite_number(self.track_width, "track_width", non_negative=True)
        finite_number(self.waviness, "waviness", positive=True)
        finite_number(self.spacing, "spacing", positive=True)
        check_profile_points("a two-track ISO 8608 profile", self._length, self.spacing, "duration or speed")
        x, left, right = self.profiles()
        object.__setattr__(self, "left", ProfileRoad(x, left, self.speed))
        object.__setattr__(self, "right", ProfileRoad(x, right, self.speed))

    @property
    def _length(self) -> float:
        """The generated profile's length, m: the travel plus one band's longest wavelength."""
        return self.speed * self.duration + 1.0 / ISO8608_BAND[0]

    @property
    def tracks(self) -> tuple[ProfileRoad, ProfileRoad]:
        return (self.left, self.right)

    def psd(self, n: np.ndarray) -> np.ndarray:
        """Each track's one-sided displacement PSD G_d(n), m³."""
        return ISO8608_CLASSES[self.road_class] * (np.asarray(n, dtype=float) / ISO8608_N0) ** (-self.waviness)

    def profiles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(distance, left height, right height) on the generation grid, periodic, heights 0 at 0."""
        length = self._length
        n_pts = int(2 ** math.ceil(math.log2(length / self.spacing)))
        dx = length / n_pts
        freqs = np.fft.rfftfreq(n_pts, d=dx)
        band = (freqs >= ISO8608_BAND[0]) & (freqs <= ISO8608_BAND[1])
        rho = isotropic_correlation(freqs, self.track_width, self.waviness)
        amp = np.zeros(freqs.size)
        amp[band] = np.sqrt(2.0 * self.psd(freqs[band]) * freqs[1])  # a harmonic of variance amp²/2 per bin
        rng = np.random.default_rng(self.seed)
        common, own_left, own_right = (np.exp(1j * rng.uniform(0.0, 2 * np.pi, freqs.size)) for _ in range(3))

        def track(own: np.ndarray) -> np.ndarray:
            spectrum = amp * (np.sqrt(rho) * common + np.sqrt(1.0 - rho) * own) * (n_pts / 2.0)
            h = np.fft.irfft(spectrum, n=n_pts)
            return np.append(h - h[0], 0.0)

        return np.arange(n_pts + 1) * dx, track(own_left), track(own_right)


@lru_cache(maxsize=4)
def two_track_bank(track_width: float, waviness: float = 2.0) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """((height, slope) left, (height, slope) right): two long periodic unit profiles (G_d(n0) = 1 m³)
    on the quarter car's bank grid, coherent as the isotropic surface's tracks ``track_width`` apart (the
    module docstring's construction). Built once per process by FFTs, like ``roads.unit_profile_bank``;
    the full car's training roads read windows of it (:class:`TrackBankRoad`)."""
    n_pts, dx = BANK_POINTS, BANK_SPACING
    freqs = np.fft.rfftfreq(n_pts, d=dx)
    band = (freqs >= ISO8608_BAND[0]) & (freqs <= ISO8608_BAND[1])
    amp = np.zeros(freqs.size)
    amp[band] = np.sqrt(2.0 * (freqs[band] / ISO8608_N0) ** (-waviness) * freqs[1])
    rho = isotropic_correlation(freqs, track_width, waviness)
    rng = np.random.default_rng(BANK_SEED + 1)
    common, *own = (np.exp(1j * rng.uniform(0.0, 2 * np.pi, freqs.size)) for _ in range(3))
    out = []
    for phases in own:
        spectrum = amp * (np.sqrt(rho) * common + np.sqrt(1.0 - rho) * phases) * (n_pts / 2.0)
        height = np.fft.irfft(spectrum, n=n_pts)
        slope = np.fft.irfft(2j * np.pi * freqs * spectrum, n=n_pts)  # exact slopes for the Hermite interpolation
        height.setflags(write=False)
        slope.setflags(write=False)
        out.append((height, slope))
    return tuple(out)


@dataclass(frozen=True)
class TrackBankRoad(ISO8608BankRoad):
    """One wheel path (``side`` 0 left, 1 right) of the two-track bank (:func:`two_track_bank`) at
    ``offset`` m, read as ``roads.ISO8608BankRoad`` reads its one-track bank: x_r(t) =
    √G_d(n0)·(H(offset + speed·t) − H(offset)); the two sides at one offset are the two paths of one road."""

    side: int = 0
    track_width: float = 1.516  # m

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.side not in (0, 1):
            raise ValueError(f"side must be 0 (left) or 1 (right), got {self.side!r}")
        finite_number(self.track_width, "track_width", non_negative=True)

    def profile_bank(self) -> tuple[np.ndarray, np.ndarray]:
        return two_track_bank(self.track_width, self.waviness)[self.side]
