"""A fit on disk and back: every parameter the model needs (fixed ones too, with which were fitted),
the model, the data it was fitted on and the package version; reloaded exactly, and predictions."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..dampers import make_damper
from .along_record import FITTABLE, FIXED, model_force
from .fitting import CURRENT_PARAMS, FRICTION, FRICTION_PARAMS, CurrentFit, FitResult
from .records import Record

FORMAT = 1  # version of the JSON layout below


def _version() -> str:
    from .. import __version__

    return __version__


def fit_to_json(fit: FitResult | CurrentFit, *, data: Sequence[str | Path] = (), seed: int | None = None) -> dict:
    """The JSON record of a fit. ``make_damper(j["model"], **j["params"])`` rebuilds a single-current fit
    exactly; a current-dependent one is rebuilt at a current by :func:`load_fit`."""
    common = {"format": FORMAT, "package_version": _version(), "data": [str(p) for p in data], "seed": seed}
    if isinstance(fit, CurrentFit):
        return {**common, "model": fit.model_name, "current_dependent": True, "dependence": fit.dependence,
                "params": dict(fit.params),
                "fixed": {k: v for k, v in FIXED.items() if k not in fit.params}, "fitted": list(fit.params),
                "nrmse": dict(fit.nrmse),
                "records": list(fit.nrmse), "currents": sorted(set(fit.currents.values()))}
    model = fit.model
    params = {f.name: float(getattr(model, f.name)) for f in fields(model)}  # type: ignore[arg-type]
    return {**common, "model": model.name, "current_dependent": False, "params": params,
            "fitted": sorted(fit.params), "fixed": {k: v for k, v in params.items() if k not in fit.params},
            "nrmse": dict(zip(fit.records, fit.nrmse, strict=True)), "records": list(fit.records)}


@dataclass(frozen=True)
class SavedFit:
    """A fit as read back: the model for a record (at its coil current, for a current-dependent fit)."""

    model_name: str
    params: dict[str, float]
    current_dependent: bool
    source: str

    def model(self, current: float | None = None):
        if not self.current_dependent:
            return make_damper(self.model_name, **self.params)
        if current is None:
            raise ValueError(f"{self.source}: a current-dependent fit needs the coil current (--current, or a "
                             "record whose file name carries it)")
        return CurrentFit(dict(self.params), {}).model_at(float(current))


def load_fit(fit: str | Path | Mapping[str, Any], source: str | None = None) -> SavedFit:
    """A fit JSON (a path or the parsed mapping), checked: format, model, every parameter present.
    ``source`` names it in errors (default: the path)."""
    source = source or (str(fit) if not isinstance(fit, Mapping) else "fit")
    fit = load_fit_json(fit)
    if not isinstance(fit, Mapping) or fit.get("format") != FORMAT:
        found, version = (fit.get("format"), fit.get("package_version")) if isinstance(fit, Mapping) else (None, None)
        raise ValueError(f"{source}: not a fit of format {FORMAT} (written by `mr-suspension fit --out`; found "
                         f"format {found!r}, package {version!r})")
    name, params = fit.get("model"), fit.get("params")
    if name not in FITTABLE:
        raise ValueError(f"{source}: model {name!r} is not one this package fits ({', '.join(FITTABLE)})")
    if not isinstance(params, Mapping) or not all(isinstance(v, (int, float)) for v in params.values()):
        raise ValueError(f"{source}: 'params' must map parameter names to numbers")
    saved = SavedFit(str(name), {k: float(v) for k, v in params.items()}, bool(fit.get("current_dependent")), source)
    if saved.current_dependent:
        cf = CurrentFit(saved.params, {})
        missing = cf.missing(name)
        if name not in ("modified_bouc_wen", FRICTION) or missing or cf.model_name != name:
            raise ValueError(f"{source}: a current-dependent fit is a modified_bouc_wen with {list(CURRENT_PARAMS)} "
                             f"(and {list(FRICTION_PARAMS)} for {FRICTION}), or the same tabulated at its currents "
                             f"('alpha@0.5', …); missing {missing}"
                             + (f", and its parameters are a {cf.model_name}'s" if cf.model_name != name else ""))
        saved.model(cf.knots[0] if cf.knots else 0.0)
    else:
        model = saved.model()  # unknown or missing fields fail here, naming them
        expected = {f.name for f in fields(model)}  # type: ignore[arg-type]
        if set(saved.params) != expected:
            raise ValueError(f"{source}: params must give every field of {name}: missing "
                             f"{sorted(expected - set(saved.params))}")
    return saved


MEASURED_FIT = Path(__file__).resolve().parent.parent / "data" / "measured_damper_fit.json"


def mr_damper_params(fit: str | Path | Mapping[str, Any]) -> dict[str, float]:
    """The car's MR damper (``MRDamperParams`` fields) from a current-dependent modified Bouc-Wen fit, or
    ``"measured"`` for the shipped fit of the measured damper.

    The fit's coil current takes the place of the paper's voltage (its c0, c1, α are affine in it, as
    eqs. 25–27 are in U), so the env's action is then the commanded current in A over the fitted range.
    Not identified by constant-current tests, and so Table 1's: the filter rate σ (the coil's lag); the
    accumulator preload f0 is carried by the static equilibrium and does not enter the car (x0 = 0)."""
    from ..params import MRDamperParams

    path = MEASURED_FIT if fit == "measured" else fit
    data = load_fit_json(path)
    saved = load_fit(data, source=str(path) if not isinstance(path, Mapping) else "fit")
    if not saved.current_dependent:
        raise ValueError(f"{saved.source}: the car's damper needs a current-dependent fit (`mr-suspension fit "
                         "--model modified_bouc_wen --current-dependent`), this one holds one current")
    p = saved.params
    if CurrentFit(p, {}).dependence != "affine":  # the kernel's c0, c1, α are affine in U (eqs. 25–27)
        raise ValueError(f"{saved.source}: the car's damper takes c0, c1 and α affine in the current; this fit "
                         "tabulates them — refit with --dependence affine for the car")
    if saved.model_name == FRICTION:  # the kernel's damper force is Table 1's form
        raise ValueError(f"{saved.source}: the car's damper has no friction branch; refit with --model "
                         "modified_bouc_wen --current-dependent for the car")
    if p.get("n", FIXED["n"]) != FIXED["n"]:  # the car's kernel integrates z by the exact n = 2 map
        raise ValueError(f"{saved.source}: the car's damper takes n = 2 (its exact stroke map); this fit has "
                         f"n = {p['n']:g} — refit without --free-n for the car")
    currents = data.get("currents")
    if not (isinstance(currents, list) and len(currents) >= 2 and all(isinstance(c, (int, float)) for c in currents)):
        raise ValueError(f"{saved.source}: the fit does not say which coil currents it was fitted on ('currents'); "
                         "refit it with this version")
    currents = sorted(float(c) for c in currents)
    return {"c0a": p["c0a"], "c0b": p["c0b"], "c1a": p["c1a"], "c1b": p["c1b"], "alpha_a": p["alpha_a"],
            "alpha_b": p["alpha_b"], "k0": p["k0"], "k1": p["k1"], "x0": 0.0, "gamma": p["gamma"], "beta": p["beta"],
            "A": FIXED["A"], "n": FIXED["n"], "sigma": MRDamperParams.sigma, "v_min": currents[0],
            "v_max": currents[-1]}


def load_fit_json(fit: str | Path | Mapping[str, Any]) -> Mapping[str, Any]:
    if isinstance(fit, Mapping):
        return fit
    try:
        return json.loads(Path(fit).read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{fit}: not a readable fit JSON ({exc})") from None


@dataclass(frozen=True)
class Prediction:
    record: str
    force: np.ndarray  # N, the model's force along the record's measured motion
    nrmse: float


def predict(fit: SavedFit | FitResult | CurrentFit | str | Path | Mapping[str, Any], record: Record,
            current: float | None = None) -> Prediction:
    """The fitted model's force on a record it may not have seen, and its NRMSE against the measured force.
    ``current`` (A) overrides the record's for a current-dependent fit."""
    if isinstance(fit, FitResult):
        model = fit.model
    elif isinstance(fit, CurrentFit):
        model = SavedFit(fit.model_name, dict(fit.params), True, "fit").model(
            current if current is not None else record.current)
    else:
        saved = fit if isinstance(fit, SavedFit) else load_fit(fit)
        model = saved.model(current if current is not None else record.current)
    force = model_force(model, record)
    error = float(np.sqrt(np.mean((force - record.force) ** 2)) / np.sqrt(np.mean(record.force**2)))
    return Prediction(record.name, force, error)
