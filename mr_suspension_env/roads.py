"""Road inputs: each road gives the height x_r(t) and its rate ẋ_r(t), vectorised over time.

Roads are frozen dataclasses; random ones build their profile once from their seed (reproducible).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit, prange
from scipy.interpolate import CubicSpline

from .checks import finite_number

ISO8608_CLASSES = {  # class → geometric-mean G_d(n0), m³ (n0 = 0.1 cycle/m, waviness 2)
    c: g * 1e-6 for c, g in zip("ABCDEFGH", (16, 64, 256, 1024, 4096, 16384, 65536, 262144), strict=True)
}
ISO8608_N0 = 0.1  # cycle/m, reference spatial frequency
ISO8608_BAND = (0.011, 2.83)  # cycle/m, the band the standard's classification covers


_GRID_BLOCK = 64  # samples per anchor of HarmonicRoad.output_samples


@njit(cache=True, error_model="numpy")
def _angle_addition(t0, dt, w, a, out):
    """out[b·m + i] = a·sin(θ_b + iφ) = a·sin θ_b·cos iφ + a·cos θ_b·sin iφ, θ_b = w·(t0 + b·m·dt), φ = w·dt,
    m = :data:`_GRID_BLOCK`: a loop over i that compiles to SIMD."""
    m = _GRID_BLOCK
    c, s = np.empty(m), np.empty(m)
    for i in range(m):
        c[i], s[i] = math.cos(i * dt * w), math.sin(i * dt * w)
    for b in range(out.size // m):
        theta = (b * (m * dt) + t0) * w
        sb, cb = a * math.sin(theta), a * math.cos(theta)
        for i in range(m):
            out[b * m + i] = sb * c[i] + cb * s[i]


# Sizes beyond any road a car drives: refused up front, so an absurd value gets a message naming it
# instead of an overflow, a hang in a stiff solver, or an allocation of terabytes.
MAX_ROAD_HEIGHT = 10.0  # m, |amplitude| or |height| of a road feature
MAX_SPEED = 200.0  # m/s
MAX_PROFILE_POINTS = 2**24  # samples of one generated ISO 8608 profile (840 km at the 5 cm grid)


class Road:
    """Base class: ``position(t)`` in m and ``velocity(t)`` in m/s, for arrays of times in s."""

    def position(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def velocity(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        """Heights at t0, t0 + dt, …, t0 + (n−1)·dt (roads with a faster path override this)."""
        return self.position(t0 + np.arange(n) * dt)

    def output_samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        """The heights of :meth:`samples` for a record, not for the integrator, as a new array the caller
        may write into: a road may give them faster to within rounding (``HarmonicRoad``); by default they
        are :meth:`samples`' own (copied, should a road hand out an array it keeps)."""
        return np.array(self.samples(t0, dt, n), dtype=float)


def fill_samples(roads: Sequence[Road], rows: Sequence[int], dt: float, out: np.ndarray,
                 t0: float | Sequence[float] = 0.0) -> None:
    """``out[rows[k]] = roads[k].samples(t0, dt, out.shape[1])`` for every k, with the same bits; ``t0``
    one start for all or one per road (a multi-corner car's rear wheels read their track a wheelbase
    later). The training sampler's roads (a bank road, maybe with a bump on it) are interpolated in
    one parallel call instead of one call per road."""
    n = out.shape[1]
    starts = [float(t0)] * len(roads) if np.ndim(t0) == 0 else [float(t) for t in t0]  # type: ignore[union-attr]
    bank: dict[int, tuple[tuple[np.ndarray, np.ndarray], list[tuple[int, ISO8608BankRoad, float]]]] = {}
    rest: list[tuple[int, Road, float]] = []
    for row, road, start in zip(rows, roads, starts, strict=True):
        head, tail = (road.parts[0], road.parts[1:]) if isinstance(road, CompositeRoad) else (road, ())
        if isinstance(head, ISO8608BankRoad) and _one_turn(head.speed * dt, n):
            profile = head.profile_bank()  # grouped by the bank they read (one per waviness, per track)
            bank.setdefault(id(profile[0]), (profile, []))[1].append((int(row), head, start))
            rest += [(int(row), part, start) for part in tail]  # added below: (0 + bank) + part, as samples() sums
        else:
            out[row] = road.samples(start, dt, n)
    for (height, slope), group in bank.values():
        fill = _bank_rows if len(group) >= PARALLEL_MIN_ROADS else _bank_rows_serial
        fill(height, slope, BANK_SPACING, np.array([r.offset + 0.0 for _, r, _ in group]),
             np.array([r.speed * t for _, r, t in group]), np.array([r.speed * dt for _, r, _ in group]),
             np.array([math.sqrt(r.level) for _, r, _ in group]),
             np.array([row for row, _, _ in group], dtype=np.int64), out)
    for row, part, start in rest:
        out[row] += part.samples(start, dt, n)


@dataclass(frozen=True)
class HarmonicRoad(Road):
    """x_r = a·sin(2πft): the paper's sinusoidal excitation (0.1 m, 1 Hz)."""

    amplitude: float = 0.1  # m
    frequency: float = 1.0  # Hz

    def __post_init__(self) -> None:
        finite_number(self.amplitude, "amplitude", at_most=MAX_ROAD_HEIGHT)
        finite_number(self.frequency, "frequency", positive=True)

    def position(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t, dtype=float))

    def samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        # position() on the same times, bit for bit, in one array instead of five temporaries
        x = np.arange(n, dtype=float)
        x *= dt
        x += t0
        x *= 2 * np.pi * self.frequency
        np.sin(x, out=x)
        x *= self.amplitude
        return x

    def output_samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        """:meth:`samples` by angle addition, to within the rounding of the phase θ = 2πf·t (a few ulp of
        θ times the amplitude; each way rounds θ differently): sin(θ_b + iφ) = sin θ_b·cos iφ + cos θ_b·sin iφ
        over blocks of :data:`_GRID_BLOCK` samples, so that 2·(n / block + block) sines replace n. ``simulate()``'s 1 ms
        output between its 5 ms substeps reads its road heights here; the integrator's stay those of
        :meth:`samples`, bit for bit."""
        out = np.empty(-(-n // _GRID_BLOCK) * _GRID_BLOCK)
        _angle_addition(float(t0), float(dt), 2 * np.pi * self.frequency, self.amplitude, out)
        return out[:n]

    def velocity(self, t: np.ndarray) -> np.ndarray:
        w = 2 * np.pi * self.frequency
        return self.amplitude * w * np.cos(w * np.asarray(t, dtype=float))


@dataclass(frozen=True)
class StepRoad(Road):
    """x_r = height for t ≥ time, else 0: the paper's step (0.1 m at t = 0)."""

    height: float = 0.1  # m
    time: float = 0.0  # s

    def __post_init__(self) -> None:
        finite_number(self.height, "height", at_most=MAX_ROAD_HEIGHT)
        finite_number(self.time, "time", non_negative=True)

    def position(self, t: np.ndarray) -> np.ndarray:
        return np.where(np.asarray(t, dtype=float) >= self.time, self.height, 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))  # the jump itself is a Dirac, not sampled



def check_profile_points(what: str, length: float, spacing: float, shorten: str) -> None:
    """Refuse a generated profile of more than :data:`MAX_PROFILE_POINTS` samples, naming what to shorten."""
    points = length / spacing
    if points > MAX_PROFILE_POINTS:
        raise ValueError(f"{what} of {length:.4g} m at {spacing:g} m spacing needs {points:.3g} samples, above the "
                         f"limit of {MAX_PROFILE_POINTS}: shorten {shorten}")


def check_road_class(road_class: str) -> None:
    """Raise ``ValueError`` naming ``road_class`` unless it is one of ISO 8608's classes A–H."""
    if road_class not in ISO8608_CLASSES:
        raise ValueError(f"unknown ISO 8608 road class {road_class!r}; choose one of A–H")

@dataclass(frozen=True)
class ISO8608Road(Road):
    """Random road of ISO 8608: G_d(n) = G_d(n0)·(n/n0)^(−w) over the standard's band.

    The profile is built in space (random-phase harmonics on a 1/length frequency grid, by inverse
    FFT), interpolated by a C² cubic spline, and read at distance speed·t, so x_r is smooth. It is
    offset so that x_r(0) = 0: the car starts at rest on it. ``gd_n0`` (m³) overrides the class's
    geometric mean when given; ``length`` (m) overrides the travel speed·duration. Past the profile's
    end the road repeats (it is periodic by construction).
    """

    road_class: str = "C"
    speed: float = 20.0  # m/s
    duration: float = 10.0  # s of travel the profile must cover
    seed: int = 0
    length: float | None = None  # m of travel the profile must cover (instead of speed·duration)
    waviness: float = 2.0  # w, dimensionless
    gd_n0: float | None = None  # m³
    spacing: float = 0.05  # m, grid of the generated profile (Nyquist 10 cycle/m, above the band)
    _spline: CubicSpline = field(init=False, repr=False, compare=False)
    _slope: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.gd_n0 is None:
            check_road_class(self.road_class)
        if self.gd_n0 is not None:
            finite_number(self.gd_n0, "gd_n0", positive=True)
        finite_number(self.speed, "speed", positive=True, at_most=MAX_SPEED)
        finite_number(self.duration, "duration", positive=True)
        finite_number(self.waviness, "waviness", positive=True)
        finite_number(self.spacing, "spacing", positive=True)
        if self.length is not None:
            finite_number(self.length, "length", positive=True)
        check_profile_points("an ISO 8608 profile", self.profile_length, self.spacing, "duration, speed or length")
        x, profile = self.profile()
        spline = CubicSpline(x, profile, bc_type="periodic")
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "_slope", spline.derivative())

    @property
    def level(self) -> float:
        """G_d(n0) in m³."""
        return self.gd_n0 if self.gd_n0 is not None else ISO8608_CLASSES[self.road_class]

    @property
    def profile_length(self) -> float:
        """Length of the generated profile, m: the travel plus one band's longest wavelength."""
        travel = self.length if self.length is not None else self.speed * self.duration
        return travel + 1.0 / ISO8608_BAND[0]

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD G_d(n), m³, at spatial frequencies n (cycle/m)."""
        return self.level * (np.asarray(n, dtype=float) / ISO8608_N0) ** (-self.waviness)

    def profile(self) -> tuple[np.ndarray, np.ndarray]:
        """(distance, height) on the generation grid, periodic (closing point included), height 0 at 0."""
        n_pts = int(2 ** math.ceil(math.log2(self.profile_length / self.spacing)))
        dx = self.profile_length / n_pts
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
        heights -= heights[0]  # a constant offset: no change to G_d(n) for n > 0
        x = np.arange(n_pts + 1) * dx
        return x, np.append(heights, heights[0])

    def position(self, t: np.ndarray) -> np.ndarray:
        return self._spline(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.speed * self._slope(self.speed * np.asarray(t, dtype=float), extrapolate="periodic")


BANK_POINTS = 2**20  # samples of the shared unit profile (52 km at 0.05 m)
BANK_SPACING = 0.05  # m
BANK_SEED = 8608


@lru_cache(maxsize=4)
def unit_profile_bank(waviness: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """(height, slope) of one long periodic ISO 8608 profile with G_d(n0) = 1 m³, on the bank grid.

    Shared by every :class:`ISO8608BankRoad` of that waviness in this process (built once, by an FFT):
    a class only scales it by √G_d(n0), and an episode reads a window of it at its own offset.
    Slopes come from the same spectrum, exactly, for the Hermite interpolation.
    """
    n_pts, dx = BANK_POINTS, BANK_SPACING
    freqs = np.fft.rfftfreq(n_pts, d=dx)
    lo, hi = ISO8608_BAND
    band = (freqs >= lo) & (freqs <= hi)
    amp = np.zeros(freqs.size)
    amp[band] = np.sqrt(2.0 * (freqs[band] / ISO8608_N0) ** (-waviness) * freqs[1])
    phases = np.random.default_rng(BANK_SEED).uniform(0.0, 2 * np.pi, size=freqs.size)
    spectrum = amp * np.exp(1j * phases) * (n_pts / 2.0)
    height = np.fft.irfft(spectrum, n=n_pts)
    slope = np.fft.irfft(2j * np.pi * freqs * spectrum, n=n_pts)
    height.setflags(write=False)
    slope.setflags(write=False)
    return height, slope


@njit(cache=True, error_model="numpy", inline="always")
def _hermite_into(height, slope, dx, d0, dd, out, derivative):
    """Cubic Hermite interpolation (C¹, exact slopes) of a periodic gridded profile at distances
    d0, d0 + dd, …, d0 + (len(out)−1)·dd, into ``out``; its derivative along d instead when
    ``derivative``. The samples may wrap round the profile once (``_hermite_checked`` splits longer runs)."""
    m = height.size
    g0 = (d0 % (m * dx)) / dx  # position in grid units, wrapped once
    dg = dd / dx
    for k in range(out.size):
        g = g0 + k * dg
        j = int(g)
        u = g - j
        j = j - m if j >= m else j
        j1 = j + 1 if j + 1 < m else 0
        u2 = u * u
        if derivative:
            out[k] = ((6 * u2 - 6 * u) * (height[j] - height[j1]) / dx + (3 * u2 - 4 * u + 1) * slope[j]
                      + (3 * u2 - 2 * u) * slope[j1])
        else:
            u3 = u2 * u
            out[k] = ((2 * u3 - 3 * u2 + 1) * height[j] + (u3 - 2 * u2 + u) * dx * slope[j]
                      + (-2 * u3 + 3 * u2) * height[j1] + (u3 - u2) * dx * slope[j1])


@njit(cache=True, error_model="numpy")
def _hermite(height, slope, dx, d0, dd, n, derivative):
    out = np.empty(n)
    _hermite_into(height, slope, dx, d0, dd, out, derivative)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _bank_row(height, slope, dx, d0, start, dd, scale, row):
    """A bank road's samples from ``start`` m past its offset d0 every dd, relative to its height at d0
    and scaled: the body of ``ISO8608BankRoad.samples``, with the same operations."""
    _hermite_into(height, slope, dx, d0 + start, dd, row, False)
    if start == 0.0:
        first = row[0]
    else:  # a window that starts elsewhere (before the episode: a pre-roll) is still relative to d0
        at = np.empty(1)
        _hermite_into(height, slope, dx, d0, 0.0, at, False)
        first = at[0]
    for k in range(row.size):
        row[k] = (row[k] - first) * scale


@njit(cache=True, error_model="numpy", parallel=True)
def _bank_rows(height, slope, dx, d0, start, dd, scale, rows, out):
    """Rows ``rows`` of ``out`` for many bank roads (parameters per road in d0, start, dd, scale), on all cores."""
    for q in prange(rows.size):
        _bank_row(height, slope, dx, d0[q], start[q], dd[q], scale[q], out[rows[q]])


@njit(cache=True, error_model="numpy")
def _bank_rows_serial(height, slope, dx, d0, start, dd, scale, rows, out):
    """``_bank_rows`` on the calling thread: few roads do not repay the thread start-up, and a process
    that never starts numba's threads stays safe to fork (gymnasium's async vector env forks)."""
    for q in range(rows.size):
        _bank_row(height, slope, dx, d0[q], start[q], dd[q], scale[q], out[rows[q]])


PARALLEL_MIN_ROADS = 64


def _one_turn(dd: float, n: int) -> bool:
    """Whether n samples dd m apart stay within one turn of the bank (one wrap at most)."""
    return dd * (n - 1) < BANK_POINTS * BANK_SPACING


def _hermite_checked(height, slope, dx, d0, dd, n, derivative):
    """``_hermite``, in pieces when the samples run more than once round the bank (a very long road:
    the profile then repeats)."""
    if _one_turn(dd, n):
        return _hermite(height, slope, dx, d0, dd, n, derivative)
    per = max(1, int(height.size * dx / dd))  # samples within one turn
    return np.concatenate([_hermite(height, slope, dx, d0 + k0 * dd, dd, min(per, n - k0), derivative)
                           for k0 in range(0, n, per)])


@dataclass(frozen=True)
class ISO8608BankRoad(Road):
    """ISO 8608 road read from the shared unit profile (:func:`unit_profile_bank`): fast to make.

    x_r(t) = √G_d(n0)·(H(offset + speed·t) − H(offset)), H by cubic Hermite interpolation with exact
    slopes, so x_r starts at 0 and is C¹. Different offsets are different stretches of one 52 km
    realisation (the training sampler's roads); :class:`ISO8608Road` builds an independent one per seed.
    """

    road_class: str = "C"
    speed: float = 20.0  # m/s
    offset: float = 0.0  # m into the bank
    waviness: float = 2.0

    def __post_init__(self) -> None:
        check_road_class(self.road_class)
        finite_number(self.speed, "speed", positive=True, at_most=MAX_SPEED)
        finite_number(self.offset, "offset", non_negative=True)
        finite_number(self.waviness, "waviness", positive=True)

    @property
    def level(self) -> float:
        return ISO8608_CLASSES[self.road_class]

    def profile_bank(self) -> tuple[np.ndarray, np.ndarray]:
        """(height, slope) of the shared unit profile this road reads (:func:`unit_profile_bank`)."""
        return unit_profile_bank(self.waviness)

    def _grid(self, d0: float, dd: float, n: int, derivative: bool) -> np.ndarray:
        height, slope = self.profile_bank()
        x = _hermite_checked(height, slope, BANK_SPACING, self.offset + d0, dd, n, derivative)
        if not derivative:  # relative to H(offset): that is x[0] itself when the grid starts there
            x -= x[0] if d0 == 0.0 else _hermite(height, slope, BANK_SPACING, self.offset, 0.0, 1, False)[0]
        x *= math.sqrt(self.level)
        return x

    def _at(self, t: np.ndarray, derivative: bool) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        if flat.size > 1 and np.allclose(np.diff(flat), flat[1] - flat[0], rtol=0, atol=1e-12):  # a uniform grid
            out = self._grid(self.speed * flat[0], self.speed * (flat[1] - flat[0]), flat.size, derivative)
        else:
            out = np.array([self._grid(self.speed * ti, 0.0, 1, derivative)[0] for ti in flat])
        return out.reshape(t.shape)

    def position(self, t: np.ndarray) -> np.ndarray:
        return self._at(t, False)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.speed * self._at(t, True)

    def samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        return self._grid(self.speed * t0, self.speed * dt, n, False)


@dataclass(frozen=True)
class BumpRoad(Road):
    """Haversine bump: x_r = (h/2)·(1 − cos(2π·d/L)) over the bump, d = speed·(t − start) in [0, L].

    Height and slope are continuous (the slope is 0 at both ends).
    """

    height: float = 0.05  # m
    length: float = 2.0  # m, bump length along the road
    speed: float = 10.0  # m/s
    start: float = 0.5  # s, time the wheel reaches the bump

    def __post_init__(self) -> None:
        finite_number(self.height, "height", at_most=MAX_ROAD_HEIGHT)
        finite_number(self.length, "length", positive=True)
        finite_number(self.speed, "speed", positive=True, at_most=MAX_SPEED)
        finite_number(self.start, "start", non_negative=True)

    def _phase(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = self.speed * (np.asarray(t, dtype=float) - self.start)
        on = (d >= 0.0) & (d <= self.length)
        return 2 * np.pi * d / self.length, on

    def position(self, t: np.ndarray) -> np.ndarray:
        phase, on = self._phase(t)
        return np.where(on, 0.5 * self.height * (1.0 - np.cos(phase)), 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        phase, on = self._phase(t)
        return np.where(on, 0.5 * self.height * np.sin(phase) * 2 * np.pi * self.speed / self.length, 0.0)

    def samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        out = np.zeros(n)  # evaluate only where the bump is
        k0 = max(0, math.floor((self.start - t0) / dt))
        k1 = min(n, math.ceil((self.start + self.length / self.speed - t0) / dt) + 1)
        if k1 > k0:
            out[k0:k1] = self.position(t0 + np.arange(k0, k1) * dt)
        return out


@dataclass(frozen=True)
class SweepRoad(Road):
    """Sine sweep x_r = a·sin φ(t), instantaneous frequency from f0 to f1 over ``duration``.

    ``method`` "linear": f(t) = f0 + (f1 − f0)·t/T; "log": f(t) = f0·(f1/f0)^(t/T). After T the sine
    goes on at f1, so x_r stays smooth.
    """

    amplitude: float = 0.01  # m
    f0: float = 0.5  # Hz
    f1: float = 20.0  # Hz
    duration: float = 20.0  # s
    method: str = "log"

    def __post_init__(self) -> None:
        finite_number(self.amplitude, "amplitude", at_most=MAX_ROAD_HEIGHT)
        finite_number(self.f0, "f0", positive=True)
        finite_number(self.f1, "f1", positive=True)
        finite_number(self.duration, "duration", positive=True)
        if self.method not in ("linear", "log"):
            raise ValueError(f"unknown sweep method {self.method!r}; choose linear or log")

    def frequency(self, t: np.ndarray) -> np.ndarray:
        """Instantaneous frequency, Hz."""
        tau = np.clip(np.asarray(t, dtype=float), 0.0, self.duration) / self.duration  # ends of the sweep
        if self.method == "linear":
            return self.f0 + (self.f1 - self.f0) * tau
        return self.f0 * (self.f1 / self.f0) ** tau

    def phase(self, t: np.ndarray) -> np.ndarray:
        """φ(t) = 2π∫f dt, rad."""
        t = np.asarray(t, dtype=float)
        tc = np.clip(t, 0.0, self.duration)
        T, f0, f1 = self.duration, self.f0, self.f1
        if self.method == "linear" or f0 == f1:
            inside = f0 * tc + (f1 - f0) * tc**2 / (2 * T)
        else:
            k = math.log(f1 / f0)
            inside = f0 * T / k * (np.exp(k * tc / T) - 1.0)
        return 2 * np.pi * (inside + f1 * np.maximum(t - T, 0.0))

    def position(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * np.sin(self.phase(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * np.cos(self.phase(t)) * 2 * np.pi * self.frequency(t)


@dataclass(frozen=True)
class CompositeRoad(Road):
    """The sum of several roads (for example a random road with a bump on it)."""

    parts: tuple[Road, ...]

    def __post_init__(self) -> None:
        if not self.parts:
            raise ValueError("CompositeRoad needs at least one part")

    def position(self, t: np.ndarray) -> np.ndarray:
        return sum(p.position(t) for p in self.parts)  # type: ignore[return-value]

    def velocity(self, t: np.ndarray) -> np.ndarray:
        return sum(p.velocity(t) for p in self.parts)  # type: ignore[return-value]

    def samples(self, t0: float, dt: float, n: int) -> np.ndarray:
        return sum(p.samples(t0, dt, n) for p in self.parts)  # type: ignore[return-value]


@dataclass(frozen=True)
class RoadSampler:
    """A seeded distribution of training roads: ISO 8608 class and speed, and an optional bump.

    ``sample(rng)`` draws a class (with ``class_weights``), a speed uniform in ``speed_range``, a stretch
    of the shared profile bank (:class:`ISO8608BankRoad`, cheap to make), and with probability
    ``bump_probability`` a haversine bump (height uniform in ``bump_height_range``, length in
    ``bump_length_range``) at a uniform time inside the episode.
    """

    classes: tuple[str, ...] = ("A", "B", "C", "D")
    class_weights: tuple[float, ...] | None = None
    speed_range: tuple[float, float] = (10.0, 30.0)  # m/s
    duration: float = 10.0  # s, the episode length the roads must cover
    bump_probability: float = 0.2  # the training mix (the env config's road_sampler defaults are these)
    bump_height_range: tuple[float, float] = (0.02, 0.06)  # m
    bump_length_range: tuple[float, float] = (1.0, 3.0)  # m

    def __post_init__(self) -> None:
        if not self.classes:
            raise ValueError("RoadSampler.classes must name at least one ISO 8608 class")
        for c in self.classes:
            if c not in ISO8608_CLASSES:
                raise ValueError(f"RoadSampler.classes: unknown ISO 8608 road class {c!r}; choose from A–H")
        if self.class_weights is not None:
            w = np.asarray(self.class_weights, dtype=float)
            if w.shape != (len(self.classes),) or not np.all(np.isfinite(w)) or (w < 0).any() or w.sum() <= 0:
                raise ValueError(f"RoadSampler.class_weights must be {len(self.classes)} non-negative weights, "
                                 f"got {self.class_weights!r}")
        for name in ("speed_range", "bump_height_range", "bump_length_range"):
            lo, hi = getattr(self, name)
            finite_number(lo, f"RoadSampler.{name}[0]", positive=name != "bump_height_range")
            finite_number(hi, f"RoadSampler.{name}[1]", positive=name != "bump_height_range")
            if hi < lo:
                raise ValueError(f"RoadSampler.{name} must be (low, high) with low <= high, got {(lo, hi)!r}")
        finite_number(self.duration, "RoadSampler.duration", positive=True)
        if not 0.0 <= self.bump_probability <= 1.0:
            raise ValueError(f"RoadSampler.bump_probability must be in [0, 1], got {self.bump_probability!r}")
        w = [1.0] * len(self.classes) if self.class_weights is None else [float(x) for x in self.class_weights]
        object.__setattr__(self, "_cumulative", tuple(np.cumsum(w) / sum(w)))

    def sample(self, rng: np.random.Generator) -> Road:
        # Plain rng.random() draws: Generator.choice/uniform cost µs each, and a vector env of 1024 cars
        # draws 1024 roads at once.
        u = rng.random()
        road_class = self.classes[-1]
        for c, edge in zip(self.classes, self._cumulative, strict=True):
            if u < edge:
                road_class = c
                break
        lo, hi = self.speed_range
        speed = lo + (hi - lo) * rng.random()
        road: Road = ISO8608BankRoad(road_class, speed, rng.random() * BANK_POINTS * BANK_SPACING)
        if rng.random() < self.bump_probability:
            (hlo, hhi), (llo, lhi) = self.bump_height_range, self.bump_length_range
            u = rng.random(3)
            bump = BumpRoad(hlo + (hhi - hlo) * u[0], llo + (lhi - llo) * u[1], speed, 0.8 * self.duration * u[2])
            road = CompositeRoad((road, bump))
        return road


def spatial_psd(road: ISO8608Road, segment_length: float = 200.0) -> tuple[np.ndarray, np.ndarray]:
    """Welch estimate (Hann, 50 % overlap) of the one-sided displacement PSD of ``road``'s profile.

    Returns (n in cycle/m, G_d in m³). ``segment_length`` (m) sets the resolution 1/segment_length.
    """
    # imported here, not with the package: scipy.signal takes ~1 s to import, two thirds of
    # `import mr_suspension_env` (and of every CLI's start), and only the PSD and Wk paths need it
    from scipy import signal

    x, h = road.profile()
    dx = x[1] - x[0]
    nperseg = min(h.size - 1, round(segment_length / dx))
    return signal.welch(h[:-1], fs=1.0 / dx, window="hann", nperseg=nperseg, detrend="constant")


ROAD_TYPES = {
    "harmonic": HarmonicRoad,
    "step": StepRoad,
    "bump": BumpRoad,
    "sweep": SweepRoad,
    "iso8608": ISO8608Road,
}


# The paper's two section-4 roads (0.1 m at 1 Hz; a 0.1 m step at t = 0), by name.
PAPER_ROADS: dict[str, Road] = {"harmonic": HarmonicRoad(0.1, 1.0), "step": StepRoad(0.1, 0.0)}


def make_road(kind: str, **kwargs: object) -> Road:
    """A road by type name (see :data:`ROAD_TYPES`) and its fields; unknown fields raise ``ValueError``."""
    if kind not in ROAD_TYPES:
        raise ValueError(f"unknown road {kind!r}; choose one of {', '.join(ROAD_TYPES)}")
    try:
        return ROAD_TYPES[kind](**kwargs)  # type: ignore[arg-type]
    except TypeError as exc:  # an unknown keyword: name it
        raise ValueError(f"{kind} road: {exc}") from None
