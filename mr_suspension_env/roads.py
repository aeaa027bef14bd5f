"""Road inputs: each road gives the height x_r(t) and its rate ẋ_r(t), vectorised over time.

Roads are frozen dataclasses; random ones build their profile once from their seed (reproducible).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

ISO8608_CLASSES = {  # class → geometric-mean G_d(n0), m³ (n0 = 0.1 cycle/m, waviness 2)
    c: g * 1e-6 for c, g in zip("ABCDEFGH", (16, 64, 256, 1024, 4096, 16384, 65536, 262144), strict=True)
}
ISO8608_N0 = 0.1  # cycle/m, reference spatial frequency
ISO8608_BAND = (0.011, 2.83)  # cycle/m, the band the standard's classification covers


def _finite(value: float, name: str, *, positive: bool = False, non_negative: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x) or (positive and x <= 0) or (non_negative and x < 0):
        kind = "positive" if positive else "non-negative" if non_negative else "finite"
        raise ValueError(f"{name} must be a {kind} finite number, got {value!r}")
    return x


class Road:
    """Base class: ``position(t)`` in m and ``velocity(t)`` in m/s, for arrays of times in s."""

    def position(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def velocity(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError


@dataclass(frozen=True)
class HarmonicRoad(Road):
    """x_r = a·sin(2πft): the paper's sinusoidal excitation (0.1 m, 1 Hz)."""

    amplitude: float = 0.1  # m
    frequency: float = 1.0  # Hz

    def __post_init__(self) -> None:
        _finite(self.amplitude, "amplitude")
        _finite(self.frequency, "frequency", positive=True)

    def position(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t, dtype=float))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        w = 2 * np.pi * self.frequency
        return self.amplitude * w * np.cos(w * np.asarray(t, dtype=float))


@dataclass(frozen=True)
class StepRoad(Road):
    """x_r = height for t ≥ time, else 0: the paper's step (0.1 m at t = 0)."""

    height: float = 0.1  # m
    time: float = 0.0  # s

    def __post_init__(self) -> None:
        _finite(self.height, "height")
        _finite(self.time, "time", non_negative=True)

    def position(self, t: np.ndarray) -> np.ndarray:
        return np.where(np.asarray(t, dtype=float) >= self.time, self.height, 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))  # the jump itself is a Dirac, not sampled


@dataclass(frozen=True)
class ISO8608Road(Road):
    """Random road of ISO 8608: G_d(n) = G_d(n0)·(n/n0)^(−w) over the standard's band.

    The profile is built in space (random-phase harmonics on a 1/length frequency grid, by inverse
    FFT), interpolated by a C² cubic spline, and read at distance speed·t, so x_r is smooth.
    ``gd_n0`` (m³) overrides the class's geometric mean when given.
    """

    road_class: str = "C"
    speed: float = 20.0  # m/s
    duration: float = 10.0  # s of travel the profile must cover
    seed: int = 0
    waviness: float = 2.0  # w, dimensionless
    gd_n0: float | None = None  # m³
    spacing: float = 0.05  # m, grid of the generated profile (Nyquist 10 cycle/m, above the band)
    _spline: CubicSpline = field(init=False, repr=False, compare=False)
    _slope: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.gd_n0 is None and self.road_class not in ISO8608_CLASSES:
            raise ValueError(f"unknown ISO 8608 road class {self.road_class!r}; choose one of A–H")
        if self.gd_n0 is not None:
            _finite(self.gd_n0, "gd_n0", positive=True)
        _finite(self.speed, "speed", positive=True)
        _finite(self.duration, "duration", positive=True)
        _finite(self.waviness, "waviness", positive=True)
        _finite(self.spacing, "spacing", positive=True)
        x, profile = self.profile()
        spline = CubicSpline(x, profile, bc_type="periodic")
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "_slope", spline.derivative())

    @property
    def level(self) -> float:
        """G_d(n0) in m³."""
        return self.gd_n0 if self.gd_n0 is not None else ISO8608_CLASSES[self.road_class]

    @property
    def length(self) -> float:
        """Profile length, m: the travel plus one band's longest wavelength of margin."""
        return self.speed * self.duration + 1.0 / ISO8608_BAND[0]

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD G_d(n), m³, at spatial frequencies n (cycle/m)."""
        return self.level * (np.asarray(n, dtype=float) / ISO8608_N0) ** (-self.waviness)

    def profile(self) -> tuple[np.ndarray, np.ndarray]:
        """(distance, height) on the generation grid, periodic over :attr:`length` (closing point included)."""
        n_pts = int(2 ** math.ceil(math.log2(self.length / self.spacing)))
        dx = self.length / n_pts
        freqs = np.fft.rfftfreq(n_pts, d=dx)
        dn = freqs[1]
        lo, hi = ISO8608_BAND
        band = (freqs >= lo) & (freqs <= hi)
        rng = np.random.default_rng(self.seed)
        phases = rng.uniform(0.0, 2 * np.pi, size=freqs.size)
        amp = np.zeros(freqs.size)
        amp[band] = np.sqrt(2.0 * self.psd(freqs[band]) * dn)  # a harmonic of variance amp²/2 per bin
        spectrum = amp * np.exp(1j * phases) * (n_pts / 2.0)
        heights = np.fft.irfft(spectrum, n=n_pts)
        x = np.arange(n_pts + 1) * dx
        return x, np.append(heights, heights[0])

    def position(self, t: np.ndarray) -> np.ndarray:
        return self._spline(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.speed * self._slope(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")


ROAD_TYPES = {"harmonic": HarmonicRoad, "step": StepRoad, "iso8608": ISO8608Road}


def make_road(kind: str, **kwargs: object) -> Road:
    """A road by type name (``harmonic``, ``step``, ``iso8608``) and its fields."""
    if kind not in ROAD_TYPES:
        raise ValueError(f"unknown road {kind!r}; choose one of {', '.join(ROAD_TYPES)}")
    return ROAD_TYPES[kind](**kwargs)  # type: ignore[arg-type]
