"""The multi-corner tasks' configuration: the quarter car's layering and validators over their own keys."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import asdict, fields
from typing import Any

from ..config import _check_road_sampler, _check_term_scale, _merge_into, _number, default_config
from ..params import SWS_LIMIT, V1_LIMITS, ChassisLimits, MRDamperParams
from .car import Vehicle
from .params import AxleParams, FullCarParams, HalfCarParams

# Reward terms of the multi-corner tasks, each weight·(quantity/scale)²; the corner terms are means over
# the corners. "pitch" (and "roll") are the body's angular accelerations times ISO 2631-1's multiplying
# factors for rotation on a seat surface (0.40 m/rad pitch, 0.63 m/rad roll), as equivalent m/s², all
# comfort terms at weight 1. The travel and road-holding weights follow the quarter car's rule: on the
# training roads (64 episodes, seed 7) the passive car's weighted sws and dtl terms each equal its
# comfort terms together (half car: heave 1.19 + pitch 0.09 = 1.28 per step against raw sws 0.032 and
# dtl 0.054; full car: 0.84 + 0.06 + roll 0.75 = 1.65 against 0.030 and 0.053; tests/vehicles checks it).
REWARD_WEIGHTS = {
    "HalfCarParams": {"heave": 1.0, "pitch": 1.0, "sws": 40.0, "dtl": 24.0},
    "FullCarParams": {"heave": 1.0, "pitch": 1.0, "roll": 1.0, "sws": 55.0, "dtl": 31.0},
}
ROTATION_FACTORS = {"pitch": 0.40, "roll": 0.63}  # m/rad, ISO 2631-1:1997 Table 1 (r_y, r_x), seat surface


def vehicle_defaults(params_class: type[HalfCarParams] | type[FullCarParams]) -> dict[str, Any]:
    """Every key of a multi-corner task's config with its default."""
    quarter = default_config("v0")
    body = {f.name: getattr(params_class(), f.name) for f in fields(params_class) if f.name not in ("front", "rear")}
    weights = dict(REWARD_WEIGHTS[params_class.__name__])
    return {
        "damper": "mr",  # "mr" or "passive" at every corner (the passive car ignores the action)
        "control_frequency": 100.0,  # Hz
        "substeps": 2,  # 5 ms substeps at 100 Hz (the Radau test's setting)
        "episode_duration": 10.0,  # s
        "road": None,  # None: draw from road_sampler; else a road spec (VehicleBatch.road_from_spec)
        "road_sampler": copy.deepcopy(quarter["road_sampler"]),
        "reward": {"weights": weights, "a_ref": 1.0, "sws_limit": SWS_LIMIT},
        "initial_voltage": 0.0,  # V at every damper
        "body": body,  # overrides of the car's body fields (masses, inertias, geometry)
        "front_axle": asdict(params_class().front),  # AxleParams of each front corner
        "rear_axle": asdict(params_class().rear),
        "mr_damper": {},  # overrides of MRDamperParams fields
        "limits": {f.name: getattr(V1_LIMITS, f.name) for f in fields(ChassisLimits)},  # MRQuarterCar-v1's
        "split_reversals": True,  # substeps crossing a corner's kink taken in pieces split there (kernel)
    }


def merge_vehicle_config(base: Mapping[str, Any], overrides: Mapping[str, Any] | None,
                         params_class: type[HalfCarParams] | type[FullCarParams]) -> dict[str, Any]:
    """``base`` with ``overrides`` layered on, validated; errors name the dotted key."""
    merged = copy.deepcopy(dict(base))
    if overrides:
        _merge_into(merged, overrides, "")
    build_vehicle(merged, params_class)  # the dataclasses check their fields
    if merged["damper"] not in ("mr", "passive"):
        raise ValueError(f"config 'damper' must be 'mr' or 'passive', got {merged['damper']!r}")
    _number(merged, "control_frequency", positive=True)
    _number(merged, "substeps", positive=True, integer=True)
    _number(merged, "episode_duration", positive=True)
    _number(merged, "initial_voltage", non_negative=True)
    for name in ("a_ref", "sws_limit"):
        _number(merged, f"reward.{name}", positive=True)
    weights = merged["reward"]["weights"]
    if not isinstance(weights, Mapping) or set(weights) != set(base["reward"]["weights"]):
        raise ValueError(f"config 'reward.weights' must give exactly {sorted(base['reward']['weights'])}, "
                         f"got {weights!r}")
    for name in weights:
        _number(merged, f"reward.weights.{name}", non_negative=True)
        scale = "sws_limit" if name == "sws" else "a_ref" if name != "dtl" else None  # dtl: the static loads
        if scale is not None:
            _check_term_scale(merged, name, scale)
    _check_road_sampler(merged)
    v = build_vehicle(merged, params_class)
    if not v.v_min <= merged["initial_voltage"] <= v.v_max:
        raise ValueError(f"config 'initial_voltage' ({merged['initial_voltage']!r}) must be within "
                         f"[{v.v_min}, {v.v_max}] V")
    for corner in v.corners:  # RK4 must resolve every corner's modes at this substep
        corner.check_substep(1.0 / (merged["control_frequency"] * merged["substeps"]),
                             f"config 'substeps' ({merged['substeps']} at control_frequency "
                             f"{merged['control_frequency']!r} Hz)")
    return merged


def build_vehicle(cfg: Mapping[str, Any], params_class: type[HalfCarParams] | type[FullCarParams]) -> Vehicle:
    """The car of a validated (or being validated) config; a bad field raises naming its section."""
    try:
        front, rear = AxleParams(**cfg["front_axle"]), AxleParams(**cfg["rear_axle"])
    except (TypeError, ValueError) as exc:
        raise ValueError(f"config 'front_axle'/'rear_axle': {exc}") from None
    sections = (("body", lambda: params_class(**cfg["body"], front=front, rear=rear)),
                ("mr_damper", lambda: MRDamperParams(**cfg["mr_damper"])),
                ("limits", lambda: ChassisLimits(**cfg["limits"])))
    built = {}
    for name, make in sections:
        try:
            built[name] = make()
        except (TypeError, ValueError) as exc:
            raise ValueError(f"config {name!r}: {exc}") from None
    try:
        return Vehicle(built["body"], cfg["damper"], built["mr_damper"], built["limits"], cfg["split_reversals"])
    except ValueError as exc:
        raise ValueError(f"config: {exc}") from None
