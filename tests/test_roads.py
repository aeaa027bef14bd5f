"""ISO 8608 roads, bumps and the training road sampler."""

import itertools

import numpy as np
import pytest
from scipy import signal

from mr_suspension_env import QuarterCar, simulate
from mr_suspension_env.roads import (
    ISO8608_BAND,
    ISO8608_CLASSES,
    BumpRoad,
    CompositeRoad,
    HarmonicRoad,
    ISO8608Road,
    RoadSampler,
    StepRoad,
    SweepRoad,
    make_road,
    spatial_psd,
)


def test_class_levels_are_the_geometric_means():
    assert ISO8608_CLASSES["A"] == 16e-6 and ISO8608_CLASSES["C"] == 256e-6 and ISO8608_CLASSES["H"] == 262144e-6


def test_class_c_spatial_psd_matches_iso_line_with_slope_minus_w():
    # Tolerance: ±10 % on each octave band's mean PSD, slope within ±0.05 of −w. The profile's harmonic
    # amplitudes are deterministic (random phases only), so the Welch estimate scatters little.
    road = ISO8608Road("C", speed=20.0, length=20000.0, seed=11)
    n, g = spatial_psd(road)
    edges = np.geomspace(0.02, ISO8608_BAND[1], 8)
    for lo, hi in itertools.pairwise(edges):
        m = (n >= lo) & (n < hi)
        assert g[m].mean() / road.psd(n[m]).mean() == pytest.approx(1.0, abs=0.10), (lo, hi)
    m = (n >= 0.02) & (n <= ISO8608_BAND[1])
    slope = np.polyfit(np.log(n[m]), np.log(g[m]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.05)
    # Nothing outside the band: above 2.83 cycle/m the PSD is orders of magnitude down.
    above = n > 1.2 * ISO8608_BAND[1]
    assert g[above].max() < 1e-3 * road.psd(ISO8608_BAND[1])


def test_waviness_and_explicit_level():
    road = ISO8608Road(speed=20.0, length=20000.0, seed=2, waviness=2.5, gd_n0=1e-4)
    n, g = spatial_psd(road)
    m = (n >= 0.02) & (n <= 2.5)
    assert np.polyfit(np.log(n[m]), np.log(g[m]), 1)[0] == pytest.approx(-2.5, abs=0.05)
    near_n0 = (n > 0.08) & (n < 0.125)
    assert g[near_n0].mean() / road.psd(n[near_n0]).mean() == pytest.approx(1.0, abs=0.15)


def test_temporal_psd_scales_with_speed():
    # x(t) = h(v·t): G_t(f) = G_d(f/v)/v, so at a fixed f the temporal PSD goes as v^(w−1) = v for w = 2.
    fs, f_probe = 200.0, (1.0, 4.0)
    psds = {}
    for v in (10.0, 30.0):
        road = ISO8608Road("C", speed=v, duration=600.0, seed=5)
        t = np.arange(int(600 * fs)) / fs
        f, g = signal.welch(road.position(t), fs=fs, nperseg=4096)
        psds[v] = [g[(f > fp * 0.8) & (f < fp * 1.25)].mean() for fp in f_probe]
        for fp, gi in zip(f_probe, psds[v], strict=True):
            assert gi == pytest.approx(road.psd(fp / v) / v, rel=0.2)
    for g10, g30 in zip(psds[10.0], psds[30.0], strict=True):
        assert g30 / g10 == pytest.approx(3.0, rel=0.2)


def test_seeds_reproduce_and_differ():
    t = np.linspace(0, 10, 1001)
    a = ISO8608Road("D", 20.0, 10.0, seed=3).position(t)
    np.testing.assert_array_equal(a, ISO8608Road("D", 20.0, 10.0, seed=3).position(t))
    assert np.abs(a - ISO8608Road("D", 20.0, 10.0, seed=4).position(t)).max() > 1e-3


def test_iso_road_is_smooth_and_starts_at_zero():
    road = ISO8608Road("C", 25.0, 5.0, seed=1)
    t = np.arange(0, 5, 1e-4)
    x, v = road.position(t), road.velocity(t)
    assert x[0] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(np.gradient(x, t)[1:-1], v[1:-1], atol=2e-3 * np.abs(v).max())
    assert np.abs(np.diff(x)).max() < 1e-4 * 25 * 2  # no jumps: bounded by max slope · v · dt


def test_bump_shape():
    b = BumpRoad(height=0.05, length=2.0, speed=10.0, start=0.5)
    t = np.array([0.0, 0.5, 0.6, 0.7, 0.9])
    np.testing.assert_allclose(b.position(t), [0, 0, 0.05, 0, 0], atol=1e-15)
    assert b.velocity(np.array([0.55]))[0] == pytest.approx(0.025 * 2 * np.pi * 10 / 2.0)


def test_sweep_frequency_and_derivative():
    for method in ("linear", "log"):
        s = SweepRoad(0.01, 0.5, 20.0, 10.0, method)
        assert s.frequency(np.array([0.0, 10.0, 15.0])) == pytest.approx([0.5, 20.0, 20.0])
        t = np.linspace(0, 12, 200001)
        np.testing.assert_allclose(np.gradient(s.position(t), t)[1:-1], s.velocity(t)[1:-1], atol=1e-4)


def test_sampler_is_seeded_and_covers_its_distribution():
    sampler = RoadSampler(classes=("B", "C", "D"), speed_range=(10, 30), bump_probability=0.5)
    a = [repr(sampler.sample(np.random.default_rng(9))) for _ in range(2)]
    assert a[0] == a[1]
    roads = [sampler.sample(rng) for rng in [np.random.default_rng(0)] for _ in range(60)]
    isos = [r.parts[0] if isinstance(r, CompositeRoad) else r for r in roads]
    assert {r.road_class for r in isos} == {"B", "C", "D"}
    assert all(10 <= r.speed <= 30 for r in isos)
    assert 15 < sum(isinstance(r, CompositeRoad) for r in roads) < 45


@pytest.mark.parametrize(
    "kind,kwargs,match",
    [
        ("iso8608", {"road_class": "Z"}, "'Z'"),
        ("iso8608", {"speed": -1.0}, "speed"),
        ("iso8608", {"duration": 0.0}, "duration"),
        ("iso8608", {"length": 0.0}, "length"),
        ("bump", {"length": 0.0}, "length"),
        ("sweep", {"method": "cubic"}, "cubic"),
        ("harmonic", {"colour": 1}, "colour"),
        ("gravel", {}, "gravel"),
    ],
)
def test_bad_road_input_names_it(kind, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_road(kind, **kwargs)


def test_bad_sampler_input():
    with pytest.raises(ValueError, match="'Q'"):
        RoadSampler(classes=("C", "Q"))
    with pytest.raises(ValueError, match="speed_range"):
        RoadSampler(speed_range=(20, 10))
    with pytest.raises(ValueError, match="bump_probability"):
        RoadSampler(bump_probability=1.5)


@pytest.mark.parametrize(
    "road",
    [HarmonicRoad(), StepRoad(), BumpRoad(), SweepRoad(duration=3.0), ISO8608Road("C", 20.0, 3.0)],
    ids=lambda r: type(r).__name__,
)
def test_every_road_drives_the_simulator(road):
    r = simulate(road, QuarterCar(), 1.0, 3.0, 0.01)
    assert np.isfinite(r.a_body).all() and np.abs(r.sws).max() > 0


@pytest.mark.parametrize("t0", [0.0, -2.0, "each"])  # an episode's road, a pre-roll's, one start per road
@pytest.mark.parametrize("n_roads", [3, 100])  # the serial and the parallel fill
def test_filling_many_roads_at_once_gives_the_bits_of_each_roads_samples(n_roads, t0):
    from mr_suspension_env.roads import HarmonicRoad, ISO8608BankRoad, fill_samples

    sampler = RoadSampler(bump_probability=0.5)
    rng = np.random.default_rng(3)
    roads = [sampler.sample(rng) for _ in range(n_roads)]
    roads[1] = HarmonicRoad(0.1, 1.0)  # not a bank road: filled one by one
    roads[-1] = ISO8608BankRoad("E", 40.0, 12.0, waviness=2.5)  # another profile bank
    roads[0] = CompositeRoad((ISO8608BankRoad("D", 15.0, 99.0), BumpRoad(0.05, 2.0, 15.0, 3.0)))
    out = np.full((n_roads + 2, 4001), np.nan)
    rows = np.arange(n_roads) + 1
    # "each": a multi-corner car's wheels, each reading its track from its own time (the rear ones later)
    starts = -rng.random(n_roads) if t0 == "each" else [t0] * n_roads
    fill_samples(roads, rows, 0.0025, out, starts if t0 == "each" else t0)
    for row, road, start in zip(rows, roads, starts, strict=True):
        np.testing.assert_array_equal(out[row], road.samples(start, 0.0025, 4001))
    assert np.isnan(out[0]).all() and np.isnan(out[-1]).all()  # other rows untouched


def test_a_bank_road_longer_than_the_bank_repeats_it():
    from mr_suspension_env.roads import BANK_POINTS, BANK_SPACING, ISO8608BankRoad

    bank = BANK_POINTS * BANK_SPACING
    road = ISO8608BankRoad("C", 50.0, 0.0)
    dt = 1.0
    n = int(2.5 * bank / (50.0 * dt))
    x = road.samples(0.0, dt, n)
    per = int(bank / (50.0 * dt))
    assert np.isfinite(x).all()
    np.testing.assert_allclose(x[per + 5], road.samples((per + 5) * dt, dt, 1)[0], atol=1e-12)


@pytest.mark.parametrize(("t0", "dt", "n"),
                         [(0.0, 0.001, 5001), (3.3, 0.0007, 777), (0.0, 0.001, 1), (12.5, 0.01, 129)])
def test_harmonic_output_samples_are_its_samples_to_the_rounding_of_the_phase(t0, dt, n):
    road = HarmonicRoad(0.1, 1.7)
    exact = road.samples(t0, dt, n)
    fast = road.output_samples(t0, dt, n)
    phase = 2 * np.pi * road.frequency * (t0 + (n - 1) * dt)
    assert fast.shape == (n,)
    np.testing.assert_allclose(fast, exact, rtol=0, atol=8 * np.finfo(float).eps * (phase + 1) * road.amplitude)
