"""Fit damper models to measured (t, x, ẋ, F) records: simulate the model on the measured motion and
minimise the force error with ``scipy.optimize.least_squares``.

Scope of this first version: the stateless models (Bingham, Herschel-Bulkley, hysteretic Bingham ±
mass) and the Bouc-Wen family with n = 2 (Bouc-Wen ± mass, with variable damping, modified
Bouc-Wen ± mass), whose z follows the measured stroke through the kernel's exact n = 2 Riccati map
(the form of the paper's Table 1 fit); A is held at 1 (it only rescales z against α). Positive
parameters are fitted in log space, f0 in units of the RMS force; a few seeded starts.
NRMSE = RMS(F_model − F_measured) / RMS(F_measured).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numba import njit
from scipy.optimize import least_squares

from . import kernel
from .dampers import MODELS, make_damper

DATA_DIR = Path(__file__).resolve().parent / "data" / "mr_damper_sine_tests"
UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2}
FORCE_UNITS = {"N": 1.0, "kN": 1e3}
_NAME = re.compile(r"(?P<amp>[0-9x]+)mm(?P<freq>[0-9x]+)Hz(?P<cur>[0-9x]+)A")


@dataclass(frozen=True)
class Record:
    """One measured test in SI units: time (s), stroke (m), stroke velocity (m/s), force (N)."""

    name: str
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    force: np.ndarray
    current: float | None = None  # A, when known

    @property
    def a(self) -> np.ndarray:
        """Stroke acceleration by differentiating the measured velocity (for mass elements)."""
        return np.gradient(self.v, self.t)


def _check(arrays: dict[str, np.ndarray], source: str) -> None:
    lengths = {k: v.size for k, v in arrays.items()}
    if len(set(lengths.values())) != 1 or next(iter(lengths.values())) < 10:
        raise ValueError(f"{source}: columns must have one length of at least 10 samples, got {lengths}")
    for k, v in arrays.items():
        if not np.all(np.isfinite(v)):
            raise ValueError(
                f"{source}: column {k!r} has non-finite values (first at row {int(np.argmin(np.isfinite(v)))})"
            )
    if not np.all(np.diff(arrays["t"]) > 0):
        raise ValueError(f"{source}: time must increase strictly")


def load_sine_test(path: str | Path) -> Record:
    """A file of the shipped format: whitespace columns t (s), x (mm), ẋ (mm/s), F (N), no header."""
    path = Path(path)
    try:
        data = np.loadtxt(path, ndmin=2)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable numeric table ({exc})") from None
    if data.shape[1] != 4:
        raise ValueError(f"{path}: expected 4 columns (t, x mm, v mm/s, F N), got {data.shape[1]}")
    t, x, v, f = data.T
    _check({"t": t, "x": x, "v": v, "force": f}, str(path))
    m = _NAME.search(path.stem)
    current = float(m.group("cur").replace("x", ".")) if m else None
    return Record(path.stem, t, x * 1e-3, v * 1e-3, f, current)


def load_csv(path: str | Path, x_unit: str = "m", force_unit: str = "N", columns=("t", "x", "v", "force")) -> Record:
    """A CSV with a header naming the columns (default t, x, v, force); units set by flags."""
    path = Path(path)
    if x_unit not in UNITS:
        raise ValueError(f"unknown displacement unit {x_unit!r}; choose one of {', '.join(UNITS)}")
    if force_unit not in FORCE_UNITS:
        raise ValueError(f"unknown force unit {force_unit!r}; choose one of {', '.join(FORCE_UNITS)}")
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    names = data.dtype.names or ()
    missing = [c for c in columns if c not in names]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; found {list(names)}")
    t, x, v, f = (np.asarray(data[c], dtype=float) for c in columns)
    _check({"t": t, "x": x, "v": v, "force": f}, str(path))
    s = UNITS[x_unit]
    return Record(path.stem, t, x * s, v * s, f * FORCE_UNITS[force_unit])


def shipped_records() -> list[Path]:
    return sorted(DATA_DIR.glob("*.txt"))


# --- model forces along a record -----------------------------------------------------------------------
STATELESS = ("bingham", "herschel_bulkley", "hysteretic_bingham", "hysteretic_bingham_mass")
BOUC_WEN_Z = ("bouc_wen", "bouc_wen_mass", "bouc_wen_variable_damping")
MODIFIED = ("modified_bouc_wen", "modified_bouc_wen_mass")
FITTABLE = STATELESS + BOUC_WEN_Z + MODIFIED
FIXED = {"A": 1.0, "n": 2.0}
SIGNED = {"f0"}


def _riccati_params(A: float, beta: float, gamma: float) -> np.ndarray:
    p = np.zeros(kernel.N_PARAMS)
    b_pos, b_neg = beta + gamma, beta - gamma
    p[kernel.P_A] = A
    p[kernel.P_KPOS], p[kernel.P_WPOS] = math.sqrt(A / b_pos), math.sqrt(A * b_pos)
    if b_neg != 0.0:
        p[kernel.P_KNEG], p[kernel.P_WNEG] = math.sqrt(A / abs(b_neg)), math.sqrt(A * abs(b_neg))
    p[kernel.P_BNEG_KIND] = math.copysign(1.0, b_neg) if b_neg != 0.0 else 0.0
    return p


@njit(cache=True)
def _z_along_stroke(x, p):
    """z of eq. 9 (n = 2) along the measured stroke, exactly: dz/dx is free of time."""
    z = np.zeros(x.size)
    for k in range(1, x.size):
        z[k] = kernel.bouc_wen_z(z[k - 1], x[k] - x[k - 1], p)
    return z


@njit(cache=True)
def _modified_states(t, x, v, c0, c1, k0, alpha, p):
    """(y, z) of eqs. 11–12 (n = 2) along the measured motion: RK4 on y and the internal stroke s per
    sample interval, z from the exact stroke map at every stage (the kernel's scheme)."""
    n = t.size
    y = np.zeros(n)
    z = np.zeros(n)
    inv = 1.0 / (c0 + c1)
    for k in range(n - 1):
        h = t[k + 1] - t[k]
        xm, vm = 0.5 * (x[k] + x[k + 1]), 0.5 * (v[k] + v[k + 1])
        y0, z0 = y[k], z[k]
        yd1 = (alpha * z0 + c0 * v[k] + k0 * (x[k] - y0)) * inv
        r1 = v[k] - yd1
        z2 = kernel.bouc_wen_z(z0, 0.5 * h * r1, p)
        yd2 = (alpha * z2 + c0 * vm + k0 * (xm - y0 - 0.5 * h * yd1)) * inv
        r2 = vm - yd2
        z3 = kernel.bouc_wen_z(z0, 0.5 * h * r2, p)
        yd3 = (alpha * z3 + c0 * vm + k0 * (xm - y0 - 0.5 * h * yd2)) * inv
        r3 = vm - yd3
        z4 = kernel.bouc_wen_z(z0, h * r3, p)
        yd4 = (alpha * z4 + c0 * v[k + 1] + k0 * (x[k + 1] - y0 - h * yd3)) * inv
        r4 = v[k + 1] - yd4
        y[k + 1] = y0 + h / 6.0 * (yd1 + 2 * yd2 + 2 * yd3 + yd4)
        z[k + 1] = kernel.bouc_wen_z(z0, h / 6.0 * (r1 + 2 * r2 + 2 * r3 + r4), p)
    return y, z


def model_force(model, rec: Record) -> np.ndarray:
    """The model's force along the measured motion of ``rec``."""
    name = model.name
    if name in STATELESS:
        return np.asarray(model.force(rec.x, rec.v, rec.a, None), dtype=float)
    p = _riccati_params(model.A, model.beta, model.gamma)
    if name in BOUC_WEN_Z:
        z = _z_along_stroke(rec.x, p)
        return np.asarray(model.force(rec.x, rec.v, rec.a, z[None, :]), dtype=float)
    if name in MODIFIED:
        y, z = _modified_states(rec.t, rec.x, rec.v, model.c0, model.c1, model.k0, model.alpha, p)
        return np.asarray(model.force(rec.x, rec.v, rec.a, np.stack([y, z])), dtype=float)
    raise ValueError(f"fitting supports {', '.join(FITTABLE)}; got {name!r}")


def nrmse(model, records: list[Record]) -> list[float]:
    return [float(np.sqrt(np.mean((model_force(model, r) - r.force) ** 2)) / np.sqrt(np.mean(r.force**2)))
            for r in records]


# --- fitting -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FitResult:
    model: object
    params: dict[str, float]
    nrmse: list[float]
    records: list[str]
    cost: float


def _initial_guess(name: str, records: list[Record]) -> dict[str, float]:
    """Scales from a linear Bingham-like fit F ≈ c·ẋ + Fy·sgn ẋ + k·x + f0 over all records."""
    x = np.concatenate([r.x for r in records])
    v = np.concatenate([r.v for r in records])
    f = np.concatenate([r.force for r in records])
    design = np.stack([v, np.sign(v), x, np.ones_like(v)], axis=1)
    c, fy, k, f0 = np.linalg.lstsq(design, f, rcond=None)[0]
    c, fy, k = max(abs(c), 1.0), max(abs(fy), 1.0), max(abs(k), 1.0)
    x_amp = float(np.max(np.abs(x)))
    z_max = 0.05 * x_amp  # yield after about 5 % of the stroke amplitude
    bpg = FIXED["A"] / z_max**2  # β + γ giving that z_max with A = 1
    guess = {
        "bingham": {"c0": c, "Fy": fy, "f0": f0},
        "herschel_bulkley": {"k": c, "Fy": fy, "f0": f0, "M": 1.0},
        "hysteretic_bingham": {
            "c0": c,
            "k0": k,
            "Fy": fy,
            "f0": f0,
            "lambda1": 1.0,
            "lambda2": 10.0 / max(float(np.max(np.abs(v))), 1e-6),
        },
        "bouc_wen": {"c0": c, "k0": k, "alpha": fy / z_max, "gamma": 0.5 * bpg, "beta": 0.5 * bpg, "f0": f0},
        "bouc_wen_variable_damping": {
            "a1": c,
            "k": k,
            "alpha": fy / z_max,
            "gamma": 0.5 * bpg,
            "beta": 0.5 * bpg,
            "f0": f0,
            "a2": 1.0,
            "m": 1.0,
            "p1": 0.5,
        },
        "modified_bouc_wen": {
            "c0": c,
            "k0": k,
            "alpha": fy / z_max,
            "gamma": 0.5 * bpg,
            "beta": 0.5 * bpg,
            "f0": f0,
            "k1": k,
            "c1": 20.0 * c,
        },
    }
    base = name.replace("_mass", "") if name != "bouc_wen_variable_damping" else name
    g = dict(guess[base])
    if name.endswith("_mass"):
        g["m"] = 1.0
    return g


class _Parameters:
    """Fitted parameters as one vector: positive ones as logarithms, the signed (f0) in RMS-force units.

    Bounds: e^±12 (≈1.6e5×) around each scale guess, |f0| within 10 RMS forces — wide, and no overflow.
    """

    def __init__(self, guess: dict[str, float], f_scale: float) -> None:
        self.keys = list(guess)
        self.f_scale = f_scale
        self.signed = np.array([k in SIGNED for k in self.keys])
        self.theta0 = np.array([guess[k] / f_scale if k in SIGNED else math.log(guess[k]) for k in self.keys])
        self.lower = np.where(self.signed, -10.0, self.theta0 - 12.0)
        self.upper = np.where(self.signed, 10.0, self.theta0 + 12.0)

    def unpack(self, theta: np.ndarray) -> dict[str, float]:
        return {k: (th * self.f_scale if k in SIGNED else math.exp(th)) for k, th in zip(self.keys, theta, strict=True)}

    def solve(self, residual, seed: int, starts: int, max_nfev: int):
        """The best of ``starts`` least-squares runs: the guess, then seeded log-normal perturbations."""
        rng = np.random.default_rng(seed)
        best = None
        for s in range(starts):
            jitter = np.where(self.signed, 0.1, 1.0) * rng.normal(size=self.theta0.size)
            start = self.theta0 if s == 0 else np.clip(self.theta0 + jitter, self.lower + 1e-9, self.upper - 1e-9)
            sol = least_squares(residual, start, bounds=(self.lower, self.upper), method="trf", x_scale="jac",
                                max_nfev=max_nfev)
            if best is None or sol.cost < best.cost:
                best = sol
        return best


def _capped(res: np.ndarray) -> np.ndarray:
    """A wild trial point (a force 10⁶ RMS forces off, or non-finite) only has to be rejected; capping keeps
    the optimiser's sum of squares from overflowing."""
    return np.clip(np.where(np.isfinite(res), res, 1e6), -1e6, 1e6)


def fit(name: str, records: list[Record], seed: int = 0, starts: int = 3, max_nfev: int = 400) -> FitResult:
    """Least-squares fit of model ``name`` to ``records`` (all at one coil current)."""
    if name not in MODELS:
        raise ValueError(f"unknown damper model {name!r}; choose one of {', '.join(MODELS)}")
    if name not in FITTABLE:
        raise ValueError(f"fitting supports {', '.join(FITTABLE)}; {name!r} is not fitted yet")
    if not records:
        raise ValueError("fit needs at least one record")
    g = _initial_guess(name, records)
    f_scale = float(np.sqrt(np.mean(np.concatenate([r.force for r in records]) ** 2)))
    space = _Parameters(g, f_scale)
    fixed = {k: v for k, v in FIXED.items() if k in {f.name for f in MODELS[name].__dataclass_fields__.values()}}
    template = make_damper(name, **{**g, **fixed})
    weights = [1.0 / math.sqrt(r.force.size) for r in records]  # each record counts equally

    def residual(theta):
        try:
            model = replace(template, **space.unpack(theta))
        except ValueError:
            return np.full(sum(r.force.size for r in records), 1e3)
        parts = [w * (model_force(model, r) - r.force) / f_scale for w, r in zip(weights, records, strict=True)]
        return _capped(np.concatenate(parts))

    best = space.solve(residual, seed, starts, max_nfev)
    params = space.unpack(best.x)
    model = replace(template, **params)
    return FitResult(model, params, nrmse(model, records), [r.name for r in records], float(best.cost))


# --- ranking and plots ---------------------------------------------------------------------------------
def rank_models(records: list[Record], models: list[str] | None = None, seed: int = 0) -> dict[str, dict]:
    """Every model fitted to each record alone (in-sample NRMSE), and leave-one-motion-out: fitted to
    the other records, predicting the held-out one (cross-validated NRMSE)."""
    out = {}
    for name in models or list(FITTABLE):
        own = {r.name: fit(name, [r], seed=seed) for r in records}
        cv = {}
        if len(records) > 1:
            for r in records:
                rest = [q for q in records if q is not r]
                cv[r.name] = nrmse(fit(name, rest, seed=seed).model, [r])[0]
        out[name] = {"fits": own, "nrmse": {k: v.nrmse[0] for k, v in own.items()}, "cv_nrmse": cv}
    return out


def plot_fit(model, records: list[Record], path, title: str) -> None:
    """Measured and predicted loops, force against displacement and against velocity."""
    from .plots import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(len(records), 2, figsize=(11, 3.2 * len(records)), squeeze=False)
    for row, r in zip(axes, records, strict=True):
        f = model_force(model, r)
        row[0].plot(1e3 * r.x, r.force, "k", lw=0.8, label="measured")
        row[0].plot(1e3 * r.x, f, "tab:red", lw=0.8, label="model")
        row[1].plot(r.v, r.force, "k", lw=0.8)
        row[1].plot(r.v, f, "tab:red", lw=0.8)
        row[0].set_ylabel(f"{r.name}\nforce (N)")
        for ax in row:
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    axes[-1][0].set_xlabel("displacement (mm)")
    axes[-1][1].set_xlabel("velocity (m/s)")
    fig.suptitle(title)
    save_figure(fig, path)


# --- current-dependent modified Bouc-Wen (eqs. 14–16 with the coil current as the input) ---------------
CURRENT_PARAMS = ("c0a", "c0b", "c1a", "c1b", "alpha_a", "alpha_b", "k0", "k1", "beta", "gamma", "f0")


@dataclass(frozen=True)
class CurrentFit:
    params: dict[str, float]
    nrmse: dict[str, float]  # record name → NRMSE

    def model_at(self, current: float):
        """The modified Bouc-Wen model at a coil current (A)."""
        p = self.params
        return make_damper("modified_bouc_wen", c0=p["c0a"] + p["c0b"] * current, c1=p["c1a"] + p["c1b"] * current,
                           alpha=p["alpha_a"] + p["alpha_b"] * current, k0=p["k0"], k1=p["k1"], beta=p["beta"],
                           gamma=p["gamma"], f0=p["f0"], A=FIXED["A"], n=FIXED["n"])


def fit_current_dependent(records: list[Record], seed: int = 0, starts: int = 2, max_nfev: int = 300) -> CurrentFit:
    """One modified Bouc-Wen model for records at several coil currents: α, c0, c1 affine in the current
    (eqs. 14–16, the current standing in for the voltage), the other parameters shared."""
    if any(r.current is None for r in records):
        raise ValueError("every record needs its coil current (shipped file names carry it)")
    if len({r.current for r in records}) < 2:
        raise ValueError("a current-dependent fit needs records at two or more currents")
    lo, hi = min(records, key=lambda r: r.current), max(records, key=lambda r: r.current)
    g_lo = _initial_guess("modified_bouc_wen", [lo])
    g_hi = _initial_guess("modified_bouc_wen", [hi])
    span = hi.current - lo.current
    g = {"k0": g_hi["k0"], "k1": g_hi["k1"], "beta": g_hi["beta"], "gamma": g_hi["gamma"], "f0": g_hi["f0"]}
    for name, key in (("c0", "c0"), ("c1", "c1"), ("alpha", "alpha")):
        slope = max((g_hi[key] - g_lo[key]) / span, 1e-3 * g_hi[key])
        g[f"{name}a" if name != "alpha" else "alpha_a"] = max(g_lo[key] - slope * lo.current, 1e-3 * g_hi[key])
        g[f"{name}b" if name != "alpha" else "alpha_b"] = slope
    f_scale = float(np.sqrt(np.mean(np.concatenate([r.force for r in records]) ** 2)))
    space = _Parameters({k: g[k] for k in CURRENT_PARAMS}, f_scale)

    def residual(theta):
        cf = CurrentFit(space.unpack(theta), {})
        parts = []
        for r in records:
            try:
                f = model_force(cf.model_at(r.current), r)
            except ValueError:
                f = np.full(r.force.size, np.nan)
            parts.append((f - r.force) / (f_scale * math.sqrt(r.force.size)))
        return _capped(np.concatenate(parts))

    cf = CurrentFit(space.unpack(space.solve(residual, seed, starts, max_nfev).x), {})
    return CurrentFit(cf.params, {r.name: nrmse(cf.model_at(r.current), [r])[0] for r in records})
