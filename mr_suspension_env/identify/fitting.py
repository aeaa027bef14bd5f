"""Fitting the section-2 models to records with ``scipy.optimize.least_squares``: parameter space,
seeded multistart, and the current-dependent modified Bouc-Wen across records."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import differential_evolution, least_squares

from ..dampers import MODELS, make_damper
from ..threads import one_blas_thread
from .along_record import FITTABLE, FIXED, N_RANGE, SIGNED, model_force, nrmse
from .records import Record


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
    base = name.replace("_mass", "").replace("_friction", "") if name != "bouc_wen_variable_damping" else name
    g = dict(guess[base])
    if name.endswith("_mass"):
        g["m"] = 1.0
    if name.endswith("_friction"):  # a fifth of the yield force, building over a tenth of the peak velocity
        g["f_s"], g["v_s"] = 0.2 * fy, 0.1 * float(np.max(np.abs(v)))
    return g


GLOBAL_SPAN = 3.0  # the global stage searches e^±3 (20×) around each scale guess, f0 within ±1 RMS force
GLOBAL_GENERATIONS = 30
GLOBAL_POPULATION = 8  # × the number of parameters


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
        if "n" in self.keys:  # the exponent within the range the z map takes, not e^±12 around 2
            i = self.keys.index("n")
            self.lower[i], self.upper[i] = math.log(N_RANGE[0]), math.log(N_RANGE[1])
            self.theta0[i] = min(max(self.theta0[i], self.lower[i] + 1e-6), self.upper[i] - 1e-6)

    def unpack(self, theta: np.ndarray) -> dict[str, float]:
        return {k: (th * self.f_scale if k in SIGNED else math.exp(th)) for k, th in zip(self.keys, theta, strict=True)}

    def solve(self, residual, seed: int, starts: int, max_nfev: int, global_stage: bool = False):
        """The best of ``starts`` least-squares runs: the guess, then seeded log-normal perturbations; with
        ``global_stage`` one more, started from the best point of a differential evolution over
        ``GLOBAL_SPAN`` around the guess (a global search over the whole e^±12 box would take hours)."""
        rng = np.random.default_rng(seed)
        begins = [self.theta0]
        for _ in range(1, starts):
            jitter = np.where(self.signed, 0.1, 1.0) * rng.normal(size=self.theta0.size)
            begins.append(np.clip(self.theta0 + jitter, self.lower + 1e-9, self.upper - 1e-9))
        with one_blas_thread():  # small LAPACK calls on every iteration: see ..threads
            return self._solve(residual, begins, seed, max_nfev, global_stage)

    def _solve(self, residual, begins: list[np.ndarray], seed: int, max_nfev: int, global_stage: bool):
        if global_stage:
            lo = np.maximum(self.lower, self.theta0 - np.where(self.signed, 1.0, GLOBAL_SPAN))
            hi = np.minimum(self.upper, self.theta0 + np.where(self.signed, 1.0, GLOBAL_SPAN))
            de = differential_evolution(lambda th: float(np.sum(residual(th) ** 2)), list(zip(lo, hi, strict=True)),
                                        seed=seed, maxiter=GLOBAL_GENERATIONS, popsize=GLOBAL_POPULATION, tol=1e-6,
                                        polish=False, init="sobol")
            begins.append(de.x)
        best = None
        for start in begins:
            sol = least_squares(residual, start, bounds=(self.lower, self.upper), method="trf", x_scale="jac",
                                max_nfev=max_nfev)
            if best is None or sol.cost < best.cost:
                best = sol
        return best


def _capped(res: np.ndarray) -> np.ndarray:
    """A wild trial point (a force 10⁶ RMS forces off, or non-finite) only has to be rejected; capping keeps
    the optimiser's sum of squares from overflowing."""
    return np.clip(np.where(np.isfinite(res), res, 1e6), -1e6, 1e6)


def record_weights(records: list[Record]) -> list[float]:
    """Each record's residual weight, 1/(RMS force · √samples): the summed squares are then the sum of the
    records' squared NRMSEs, so a long record or a large force does not outvote the others (a 0 A test's
    forces are about an eighth of a 1 A test's)."""
    return [1.0 / (float(np.sqrt(np.mean(r.force**2))) * math.sqrt(r.force.size)) for r in records]


def fit(name: str, records: list[Record], seed: int = 0, starts: int = 3, max_nfev: int = 400,
        free_n: bool = False, global_stage: bool = False) -> FitResult:
    """Least-squares fit of model ``name`` to ``records`` (all at one coil current), each record weighted
    by ``record_weights``; ``free_n`` fits the Bouc-Wen exponent n too (within ``N_RANGE``), else n = 2;
    ``global_stage`` adds a differential-evolution start (``_Parameters.solve``)."""
    if name not in MODELS:
        raise ValueError(f"unknown damper model {name!r}; choose one of {', '.join(MODELS)}")
    if name not in FITTABLE:
        raise ValueError(f"fitting supports {', '.join(FITTABLE)}; {name!r} is not fitted yet")
    if not records:
        raise ValueError("fit needs at least one record")
    g = _initial_guess(name, records)
    f_scale = float(np.sqrt(np.mean(np.concatenate([r.force for r in records]) ** 2)))
    fixed = {k: v for k, v in FIXED.items() if k in {f.name for f in MODELS[name].__dataclass_fields__.values()}}
    if free_n:
        if "n" not in fixed:
            raise ValueError(f"free_n: {name} has no Bouc-Wen exponent n to fit")
        g["n"] = fixed.pop("n")
    space = _Parameters(g, f_scale)
    template = make_damper(name, **{**g, **fixed})
    weights = record_weights(records)

    def residual(theta):
        try:
            model = replace(template, **space.unpack(theta))
            parts = [w * (model_force(model, r, general=free_n) - r.force)
                     for w, r in zip(weights, records, strict=True)]
        except ValueError:  # parameters the model refuses, or a z map beyond any damper's
            return np.full(sum(r.force.size for r in records), 1e3)
        return _capped(np.concatenate(parts))

    best = space.solve(residual, seed, starts, max_nfev, global_stage)
    params = space.unpack(best.x)
    model = replace(template, **params)
    return FitResult(model, params, nrmse(model, records), [r.name for r in records], float(best.cost))


CURRENT_PARAMS = ("c0a", "c0b", "c1a", "c1b", "alpha_a", "alpha_b", "k0", "k1", "beta", "gamma", "f0")
FRICTION_PARAMS = ("fs_a", "fs_b", "v_s")  # the friction branch's f_s affine in the current, v_s shared
FRICTION = "modified_bouc_wen_friction"
DEPENDENCES = ("affine", "table")
# The parameters that depend on the current, each with its affine pair (value at 0 A, slope per A);
# f_s only with the friction branch. A tabulated fit holds "<name>@<current>" for each knot instead.
AFFINE = {"c0": ("c0a", "c0b"), "c1": ("c1a", "c1b"), "alpha": ("alpha_a", "alpha_b"), "f_s": ("fs_a", "fs_b")}
SHARED = ("k0", "k1", "beta", "gamma", "f0")


def knot_key(name: str, current: float) -> str:
    """A tabulated fit's parameter ``name`` at the knot ``current`` (A): e.g. "alpha@0.25" (the current's
    shortest exact form, so the knot reads back as the record's current)."""
    return f"{name}@{float(current)!r}"


@dataclass(frozen=True)
class CurrentFit:
    """One modified Bouc-Wen model over coil currents: c0, c1, α (and f_s with the friction branch) affine
    in the current (``dependence`` "affine": eqs. 14–16) or tabulated at the fitted currents and linear in
    between ("table"), the other parameters shared."""

    params: dict[str, float]
    nrmse: dict[str, float]  # record name → NRMSE
    currents: dict[str, float] = field(default_factory=dict)  # record name → coil current, A

    @property
    def model_name(self) -> str:
        friction = any(k in ("fs_a", "fs_b", "v_s") or k.startswith("f_s@") for k in self.params)
        return FRICTION if friction else "modified_bouc_wen"

    @property
    def knots(self) -> tuple[float, ...]:
        """The coil currents (A) a tabulated fit holds its parameters at; () for an affine fit."""
        return tuple(sorted(float(k.split("@", 1)[1]) for k in self.params if k.startswith("alpha@")))

    @property
    def dependence(self) -> str:
        return "table" if self.knots else "affine"

    def missing(self, model_name: str | None = None) -> list[str]:
        """The parameters :meth:`model_at` needs that ``params`` lacks (for ``model_name``, default the
        one the parameters imply)."""
        friction = (model_name or self.model_name) == FRICTION
        dependent = [k for k in AFFINE if k != "f_s" or friction]
        if self.knots:
            needs = [knot_key(k, c) for k in dependent for c in self.knots]
        else:
            needs = [key for k in dependent for key in AFFINE[k]]
        needs += [*SHARED, *(("v_s",) if friction else ())]
        return [k for k in needs if k not in self.params]

    def model_at(self, current: float):
        """The modified Bouc-Wen model (with its friction branch, if fitted) at a coil current (A); n is 2
        unless the fit freed it. A table does not extrapolate: a current outside its knots is refused."""
        p, knots = self.params, self.knots
        if knots:
            if not knots[0] <= current <= knots[-1]:
                raise ValueError(f"coil current {current:g} A is outside the tabulated fit's currents "
                                 f"{knots[0]:g}–{knots[-1]:g} A (a table does not extrapolate)")

            def at(name: str) -> float:
                return float(np.interp(current, knots, [p[knot_key(name, c)] for c in knots]))
        else:
            def at(name: str) -> float:
                return p[AFFINE[name][0]] + p[AFFINE[name][1]] * current
        friction = {"f_s": at("f_s"), "v_s": p["v_s"]} if self.model_name == FRICTION else {}
        return make_damper(self.model_name, c0=at("c0"), c1=at("c1"), alpha=at("alpha"), k0=p["k0"], k1=p["k1"],
                           beta=p["beta"], gamma=p["gamma"], f0=p["f0"], A=FIXED["A"], n=p.get("n", FIXED["n"]),
                           **friction)


def fit_current_dependent(records: list[Record], seed: int = 0, starts: int = 2, max_nfev: int = 300,
                          free_n: bool = False, global_stage: bool = False, friction: bool = False,
                          dependence: str = "affine") -> CurrentFit:
    """One modified Bouc-Wen model for records at several coil currents: α, c0, c1 affine in the current
    (eqs. 14–16, the current standing in for the voltage), the other parameters shared (n too, when
    ``free_n``); records weighted by ``record_weights``. ``friction``: with the low-velocity friction
    branch of ``modified_bouc_wen_friction``, f_s affine in the current, v_s shared.

    ``dependence="table"``: the current-dependent parameters held at each current of the records (knots)
    and linear in between, started from the affine fit (a special case of it); the shared ones as before.
    A table fits the measured currents more closely but does not extrapolate beyond them."""
    if dependence not in DEPENDENCES:
        raise ValueError(f"dependence must be one of {', '.join(DEPENDENCES)}; got {dependence!r}")
    if any(r.current is None for r in records):
        raise ValueError("every record needs its coil current (shipped file names carry it)")
    if len({r.current for r in records}) < 2:
        raise ValueError("a current-dependent fit needs records at two or more currents")
    lo, hi = min(records, key=lambda r: r.current), max(records, key=lambda r: r.current)
    g_lo = _initial_guess(FRICTION, [lo])
    g_hi = _initial_guess(FRICTION, [hi])
    span = hi.current - lo.current
    g = {"k0": g_hi["k0"], "k1": g_hi["k1"], "beta": g_hi["beta"], "gamma": g_hi["gamma"], "f0": g_hi["f0"],
         "v_s": g_hi["v_s"]}
    for name, key in (("c0a", "c0"), ("c1a", "c1"), ("alpha_a", "alpha"), ("fs_a", "f_s")):
        slope = max((g_hi[key] - g_lo[key]) / span, 1e-3 * g_hi[key])
        g[name] = max(g_lo[key] - slope * lo.current, 1e-3 * g_hi[key])
        g[name[:-1] + "b"] = slope
    keys = CURRENT_PARAMS + (FRICTION_PARAMS if friction else ())
    guess = {**{k: g[k] for k in keys}, **({"n": FIXED["n"]} if free_n else {})}
    params = _solve_current_fit(records, guess, seed, starts, max_nfev, free_n, global_stage)
    if dependence == "table":
        affine = CurrentFit(params, {})
        knots = sorted({float(r.current) for r in records})
        table = {knot_key(k, c): float(getattr(affine.model_at(c), k))
                 for k in AFFINE if k != "f_s" or friction for c in knots}
        shared = {k: v for k, v in params.items() if k in (*SHARED, "v_s", "n")}
        params = _solve_current_fit(records, {**table, **shared}, seed, starts, max_nfev, free_n, global_stage)
    cf = CurrentFit(params, {})
    return CurrentFit(params, {r.name: nrmse(cf.model_at(r.current), [r])[0] for r in records},
                      {r.name: float(r.current) for r in records})


def _solve_current_fit(records: list[Record], guess: dict[str, float], seed: int, starts: int, max_nfev: int,
                       free_n: bool, global_stage: bool) -> dict[str, float]:
    """The least-squares parameters of a :class:`CurrentFit` over ``records``, started from ``guess``."""
    f_scale = float(np.sqrt(np.mean(np.concatenate([r.force for r in records]) ** 2)))
    space = _Parameters(guess, f_scale)
    weights = record_weights(records)

    def residual(theta):
        cf = CurrentFit(space.unpack(theta), {})
        parts = []
        for w, r in zip(weights, records, strict=True):
            try:
                f = model_force(cf.model_at(r.current), r, general=free_n)
            except ValueError:
                f = np.full(r.force.size, np.nan)
            parts.append(w * (f - r.force))
        return _capped(np.concatenate(parts))

    return space.unpack(space.solve(residual, seed, starts, max_nfev, global_stage).x)
