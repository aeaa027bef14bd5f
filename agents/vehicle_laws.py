"""Classic laws on the multi-corner tasks (``MRHalfCar-v0``, ``MRFullCar-v0``): every quarter-car law of
``baselines`` run at each corner on that corner's sensors, and modal skyhook.

A corner's six sensor entries (``<entry>_<corner>``) are the quarter car's sensor entries, so a law
written for the quarter car reads them unchanged: ``PerCorner(law)`` gives each damper the voltage the
law gives its corner. ``ModalSkyhook`` is the one law here that couples the corners: it splits the body's
motion into heave, pitch and roll and damps each with its own gain.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mr_suspension_env.contract import sensor_channels
from mr_suspension_env.params import MRDamperParams

from .base import heaviside
from .baselines import CONTROLLERS, PRESETS, make_controller

QUARTER_SENSORS = sensor_channels()  # a_body, sws, sws_rate, v_body, a_wheel, voltage_filtered


def corner_columns(observation_names: Sequence[str], corner_names: Sequence[str]) -> np.ndarray:
    """(corners × 6) columns of each corner's sensor entries, in the quarter car's order."""
    names = list(observation_names)
    try:
        return np.array([[names.index(f"{s}_{c}") for s in QUARTER_SENSORS] for c in corner_names])
    except ValueError as exc:
        raise ValueError(f"the observation lacks a corner's sensor entry: {exc}") from None


class PerCorner:
    """A quarter-car law at every corner: ``predict`` maps (n, 6·corners) observations to (n, corners)."""

    def __init__(self, law: Any, observation_names: Sequence[str], corner_names: Sequence[str]) -> None:
        self.law = law
        self.name = law.name
        self.damper = law.damper
        self.values = dict(law.values)
        self.v_max = law.v_max
        self._cols = corner_columns(observation_names, corner_names)

    def __repr__(self) -> str:
        return f"per-corner {self.law!r}"

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        batch = obs[None, :] if obs.ndim == 1 else obs
        out = np.empty((batch.shape[0], self._cols.shape[0]), np.float32)
        for c, cols in enumerate(self._cols):
            out[:, c] = np.clip(self.law.voltage(batch[:, cols]), 0.0, self.v_max)
        return (out[0] if obs.ndim == 1 else out), state


class ModalSkyhook:
    """Modal skyhook (e.g. Karnopp's skyhook per body mode, as in full-car semi-active studies): the body's
    heave, pitch and roll rates q̇ from the corners' body velocities (least squares through the geometry
    G, v_B = G·q̇), a skyhook demand per corner d_c = Σ_j G[c, j]·g_j·q̇_j with one gain g_j per mode
    (V·s/m), and each damper at |d_c| (clipped to v_max) where it can push that way (d_c·v_rel,c > 0),
    else at ``v_off``. Equal gains give the per-corner hybrid law at α = 1 (pure skyhook)."""

    name = "modal_skyhook"
    damper = "mr"

    def __init__(self, geometry: np.ndarray, body_dofs: Sequence[str], observation_names: Sequence[str],
                 corner_names: Sequence[str], v_max: float = MRDamperParams.v_max, **gains: float) -> None:
        self.params = (*(f"g_{d}" for d in body_dofs), "v_off")
        unknown = set(gains) - set(self.params)
        if unknown:
            raise ValueError(f"modal_skyhook has no parameter(s) {sorted(unknown)}; "
                             f"its parameters: {list(self.params)}")
        self.values = {k: float(gains.get(k, 0.0 if k == "v_off" else 2.0)) for k in self.params}
        for key, value in self.values.items():
            if not np.isfinite(value):
                raise ValueError(f"modal_skyhook.{key} must be finite, got {value!r}")
        self.v_max = float(v_max)
        self._g = np.asarray(geometry, dtype=float)
        self._pinv = np.linalg.pinv(self._g)
        cols = corner_columns(observation_names, corner_names)
        self._v_body = cols[:, QUARTER_SENSORS.index("v_body")]
        self._v_rel = cols[:, QUARTER_SENSORS.index("sws_rate")]
        self._gains = np.array([self.values[f"g_{d}"] for d in body_dofs])

    def __repr__(self) -> str:
        return f"modal_skyhook({', '.join(f'{k}={v:g}' for k, v in self.values.items())})"

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=float)
        batch = obs[None, :] if obs.ndim == 1 else obs
        rates = batch[:, self._v_body] @ self._pinv.T  # (n, body DOFs)
        demand = (rates * self._gains) @ self._g.T  # (n, corners)
        v_rel = batch[:, self._v_rel]
        on = heaviside(demand * v_rel)
        out = np.where(on > 0, np.minimum(np.abs(demand), self.v_max), self.values["v_off"]).astype(np.float32)
        return (out[0] if obs.ndim == 1 else out), state


def vehicle_law_names() -> list[str]:
    """The laws a multi-corner task takes: the quarter car's (per corner), its presets, modal skyhook."""
    return sorted({*CONTROLLERS, *PRESETS, ModalSkyhook.name} - {"clipped_optimal", "inverse_model"})


def make_vehicle_controller(name: str, env: Any, params: Mapping[str, float] | None = None) -> Any:
    """A law by name for the multi-corner env ``env`` (single or vector: its batch's vehicle and its
    observation names), with ``params`` (untuned defaults for whatever they leave open). The quarter
    car's LQR (clipped optimal) and inverse damper model are quarter-car designs and are refused."""
    params = dict(params or {})
    v = env.batch.vehicle
    if name not in vehicle_law_names():
        raise ValueError(f"unknown law {name!r} for {env.ENV_ID}; choose one of {', '.join(vehicle_law_names())}")
    if name == ModalSkyhook.name:
        return ModalSkyhook(v.geometry, v.params.body_dofs, env.observation_names, v.params.corner_names,
                            v_max=v.v_max, **params)
    law = make_controller(name, v_max=v.v_max, observation_names=QUARTER_SENSORS, tuned=False, **params)
    return PerCorner(law, env.observation_names, v.params.corner_names)
