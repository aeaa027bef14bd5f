"""Environment configuration: a nested dict in the HighwayEnv style, validated on every merge.

``default_config()`` gives every key; ``merge_config(base, overrides)`` layers a partial dict on top and
raises ``ValueError`` naming the dotted key of anything unknown or out of range.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

from . import contract
from .checks import finite_number
from .params import SWS_LIMIT, ChassisLimits, MRDamperParams, PassiveDamperParams, VehicleParams
from .quarter_car import DAMPER_NAMES, QuarterCar
from .roads import ISO8608_CLASSES, RoadSampler

_SAMPLER = RoadSampler()  # its field defaults are the env's default training mix

def episode_steps(cfg: Mapping[str, Any]) -> int:
    """Control steps in one episode: ``episode_duration × control_frequency``, the one source of the step
    limit (the env truncates itself there; the vector env, the SB3 adapter, training and evaluation read
    it from here)."""
    return max(1, round(cfg["episode_duration"] * cfg["control_frequency"]))


# s of road driven before t = 0 in v1 (config pre_roll): the slowest transient, the body mode at 0 V, has
# then decayed to a few % of the state's RMS (README, "MRQuarterCar-v1"); v0 starts at rest (0).
V1_PRE_ROLL = 2.0


def default_config(model: str = "v0") -> dict[str, Any]:
    """Every configuration key with its default value, for ``MRQuarterCar-v0`` (the paper's car) or
    ``-v1`` (tire lift-off, suspension stops, substeps split at kinks: ``ChassisLimits``)."""
    cfg = _defaults()
    cfg.update(model_overrides(model))
    return cfg


def model_overrides(model: str) -> dict[str, Any]:
    """The config keys in which ``MRQuarterCar-<model>`` differs from v0's defaults: layered under a
    user's config, they make any env (or the agents' vector envs) run that model's car."""
    car = QuarterCar.for_model(model)  # the one statement of each model's car
    if model == "v0":
        return {}
    return {"limits": {f.name: getattr(car.limits, f.name) for f in fields(ChassisLimits)},
            "split_reversals": car.split_reversals, "pre_roll": V1_PRE_ROLL}


def _defaults() -> dict[str, Any]:
    return {
        "damper": "mr",  # "mr" or "passive" (the passive car ignores the action)
        "control_frequency": 100.0,  # Hz, policy rate; the command is held over each control step
        "substeps": 2,  # physics substeps per control step (5 ms at 100 Hz: the accuracy-tested default)
        "episode_duration": 10.0,  # s per episode: the env truncates after episode_steps(config) steps
        "road": None,  # None: draw from road_sampler each episode; else a road spec (see roads_from_spec)
        "road_sampler": {  # RoadSampler's own defaults: classes A–D, 10–30 m/s, bumps 2–6 cm with p 0.2
            "classes": list(_SAMPLER.classes),
            "class_weights": _SAMPLER.class_weights,
            "speed_range": list(_SAMPLER.speed_range),  # m/s
            "bump_probability": _SAMPLER.bump_probability,
            "bump_height_range": list(_SAMPLER.bump_height_range),  # m
            "bump_length_range": list(_SAMPLER.bump_length_range),  # m
        },
        "reward": {
            "weights": contract.default_reward_weights(),  # contract.REWARD_TERMS
            "a_ref": 1.0,  # m/s², body-acceleration scale
            "sws_limit": SWS_LIMIT,  # m, rattle space (also the bump-stop termination limit)
            "acc_weighting": "none",  # "none" or "wk" (ISO 2631-1 Wk, a causal filter in the env state)
        },
        "observation": {
            "full_state": False,  # add x_B, x_W, v_W, y, z and the road height
            "preview_steps": 0,  # add the road height at the next K control steps
            "damper_force": False,  # add the measured damper force (for force-tracking laws)
            "noise_std": None,  # None or one std per sensor entry (contract.sensor_channels(), same units)
        },
        "initial_voltage": 0.0,  # V, command the damper starts at rheological equilibrium with
        "pre_roll": 0.0,  # s of the episode's own road driven before t = 0 at initial_voltage (0: start at rest)
        "terminate_on_bump_stop": False,  # end the episode when |SWS| exceeds reward.sws_limit
        "vehicle": {},  # overrides of VehicleParams fields
        "mr_damper": {},  # overrides of MRDamperParams fields, or "measured" / a current-dependent fit JSON
        "passive_damper": {},  # overrides of PassiveDamperParams fields
        "limits": {},  # overrides of ChassisLimits fields (tire lift-off, stops); none in v0
        "split_reversals": False,  # substeps crossing a kink (stroke reversal, lift-off, stop) taken in two pieces
        "refine_transits": False,  # with split_reversals: pieces where z swings redone in halves (QuarterCar)
    }


_PARAM_SECTIONS = {"vehicle": VehicleParams, "mr_damper": MRDamperParams, "passive_damper": PassiveDamperParams,
                   "limits": ChassisLimits}
_FREE_FORM = {"road"}  # validated by roads_from_spec when used


def merge_config(base: Mapping[str, Any], overrides: Mapping[str, Any] | None) -> dict[str, Any]:
    """``base`` with ``overrides`` layered on (nested dicts merged key by key), validated."""
    merged = copy.deepcopy(dict(base))
    if overrides:
        _merge_into(merged, overrides, "")
    validate_config(merged)
    return merged


def _merge_into(target: dict[str, Any], overrides: Mapping[str, Any], prefix: str) -> None:
    if not isinstance(overrides, Mapping):
        raise ValueError(f"config{' ' + prefix.rstrip('.') if prefix else ''} must be a mapping, got {overrides!r}")
    for key, value in overrides.items():
        path = f"{prefix}{key}"
        if key not in target:
            known = ", ".join(sorted(target))
            raise ValueError(f"config key {path!r} is unknown; known keys here: {known}")
        if key == "mr_damper" and isinstance(value, (str, Path)):  # a fitted damper: "measured" or a fit JSON
            from .identify import mr_damper_params

            try:
                value = mr_damper_params(value)
            except ValueError as exc:
                raise ValueError(f"config {path!r}: {exc}") from None
            target[key] = dict(value)  # the whole damper, not overrides of Table 1
            continue
        if key in _PARAM_SECTIONS:
            names = {f.name for f in fields(_PARAM_SECTIONS[key])}
            if not isinstance(value, Mapping):
                raise ValueError(f"config {path!r} must be a mapping of parameter overrides, got {value!r}")
            for name in value:
                if name not in names:
                    raise ValueError(f"config key '{path}.{name}' is unknown; known: {', '.join(sorted(names))}")
            target[key] = {**target[key], **value}
        elif isinstance(target[key], dict) and key not in _FREE_FORM:
            _merge_into(target[key], value, path + ".")
        else:
            target[key] = copy.deepcopy(value)


def _number(cfg: Mapping[str, Any], path: str, *, positive=False, non_negative=False, integer=False) -> float:
    node: Any = cfg
    for part in path.split("."):
        node = node[part]
    return finite_number(node, f"config {path!r}", positive=positive, non_negative=non_negative, integer=integer)


def _range(cfg: Mapping[str, Any], path: str, *, positive: bool) -> None:
    section, key = path.split(".")
    value = cfg[section][key]
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise ValueError(f"config {path!r} must be [low, high], got {value!r}")
    lo, hi = value
    for v in value:
        if not (isinstance(v, (int, float)) and math.isfinite(v) and (v > 0 if positive else v >= 0)):
            raise ValueError(f"config {path!r} must hold finite {'positive' if positive else 'non-negative'} "
                             f"numbers, got {value!r}")
    if hi < lo:
        raise ValueError(f"config {path!r} must be [low, high] with low <= high, got {value!r}")


def _check_term_scale(cfg: Mapping[str, Any], name: str, scale: str) -> None:
    """A reward term is weight·(x/scale)²: refuse a ``reward.<scale>`` that makes it or its weight overflow."""
    w, s = cfg["reward"]["weights"][name], cfg["reward"][scale]
    if not (math.isfinite(w / s**2) if s**2 > 0 else w == 0):
        raise ValueError(f"config 'reward.{scale}' ({s!r}) with reward.weights.{name} ({w!r}) overflows the reward "
                         f"term: weight/{scale}² must be a finite number")


def _check_road_sampler(cfg: Mapping[str, Any]) -> None:
    """The ``road_sampler`` section (every task's training roads)."""
    rs = cfg["road_sampler"]
    if not (isinstance(rs["classes"], (list, tuple)) and rs["classes"]):
        raise ValueError(f"config 'road_sampler.classes' must list ISO 8608 classes, got {rs['classes']!r}")
    for c in rs["classes"]:
        if c not in ISO8608_CLASSES:
            raise ValueError(f"config 'road_sampler.classes' has unknown class {c!r}; choose from A–H")
    _range(cfg, "road_sampler.speed_range", positive=True)
    _range(cfg, "road_sampler.bump_height_range", positive=False)
    _range(cfg, "road_sampler.bump_length_range", positive=True)
    p = rs["bump_probability"]
    if not (isinstance(p, (int, float)) and 0 <= p <= 1):
        raise ValueError(f"config 'road_sampler.bump_probability' must be in [0, 1], got {p!r}")


def validate_config(cfg: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` naming the first bad field."""
    if cfg["damper"] not in DAMPER_NAMES:
        raise ValueError(f"config 'damper' must be one of {', '.join(DAMPER_NAMES)}, got {cfg['damper']!r}")
    _number(cfg, "control_frequency", positive=True)
    _number(cfg, "substeps", positive=True, integer=True)
    _number(cfg, "episode_duration", positive=True)
    _number(cfg, "initial_voltage", non_negative=True)
    _number(cfg, "pre_roll", non_negative=True)
    for name in ("a_ref", "sws_limit"):
        _number(cfg, f"reward.{name}", positive=True)
    weights = cfg["reward"]["weights"]
    names = [t.name for t in contract.REWARD_TERMS]
    if not isinstance(weights, Mapping) or set(weights) != set(names):
        raise ValueError(f"config 'reward.weights' must give exactly {sorted(names)}, got {weights!r}")
    for name in names:
        _number(cfg, f"reward.weights.{name}", non_negative=True)
    for name, scale in ((t.name, t.normaliser) for t in contract.REWARD_TERMS if t.normaliser in cfg["reward"]):
        _check_term_scale(cfg, name, scale)
    if cfg["reward"]["acc_weighting"] not in ("none", "wk"):
        raise ValueError(
            f"config 'reward.acc_weighting' must be 'none' or 'wk', got {cfg['reward']['acc_weighting']!r}"
        )
    obs = cfg["observation"]
    for name in ("full_state", "damper_force"):
        if not isinstance(obs[name], bool):
            raise ValueError(f"config 'observation.{name}' must be true or false, got {obs[name]!r}")
    _number(cfg, "observation.preview_steps", non_negative=True, integer=True)
    noise, sensors = obs["noise_std"], contract.sensor_channels()
    if noise is not None and not (
        isinstance(noise, (list, tuple)) and len(noise) == len(sensors)
        and all(isinstance(x, (int, float)) and math.isfinite(x) and x >= 0 for x in noise)
    ):
        raise ValueError(f"config 'observation.noise_std' must be null or {len(sensors)} non-negative numbers "
                         f"(one per sensor: {', '.join(sensors)}), got {noise!r}")
    if not isinstance(cfg["terminate_on_bump_stop"], bool):
        raise ValueError(
            f"config 'terminate_on_bump_stop' must be true or false, got {cfg['terminate_on_bump_stop']!r}"
        )
    _check_road_sampler(cfg)
    for section, cls in _PARAM_SECTIONS.items():
        try:
            cls(**cfg[section])
        except (TypeError, ValueError) as exc:
            raise ValueError(f"config {section!r}: {exc}") from None
    for key in ("split_reversals", "refine_transits"):
        if not isinstance(cfg[key], bool):
            raise ValueError(f"config {key!r} must be true or false, got {cfg[key]!r}")
    if cfg["refine_transits"] and not cfg["split_reversals"]:
        raise ValueError("config 'refine_transits' needs 'split_reversals': true (it refines the split scheme)")
    car = QuarterCar(vehicle=VehicleParams(**cfg["vehicle"]), damper=cfg["damper"],
                     mr=MRDamperParams(**cfg["mr_damper"]), passive=PassiveDamperParams(**cfg["passive_damper"]),
                     limits=ChassisLimits(**cfg["limits"]), split_reversals=cfg["split_reversals"],
                     refine_transits=cfg["refine_transits"])
    m = int(cfg["substeps"])
    car.check_substep(1.0 / (cfg["control_frequency"] * m),
                      f"config 'substeps' ({m} at control_frequency {cfg['control_frequency']!r} Hz)")
    damper = car.mr
    if cfg["damper"] == "mr" and not damper.v_min <= cfg["initial_voltage"] <= damper.v_max:
        raise ValueError(f"config 'initial_voltage' ({cfg['initial_voltage']!r}) must be within the damper's "
                         f"[{damper.v_min}, {damper.v_max}] V")
