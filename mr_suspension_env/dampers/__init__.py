"""Phenomenological ER/MR damper models of the paper's section 2, behind one interface."""

from __future__ import annotations

from .base import DamperModel
from .bingham import Bingham, HerschelBulkley
from .bouc_wen import (
    BoucWen,
    BoucWenMass,
    BoucWenVariableDamping,
    ModifiedBoucWen,
    ModifiedBoucWenFriction,
    ModifiedBoucWenMass,
    ModifiedBoucWenVoltage,
)
from .hysteretic_bingham import HystereticBingham, HystereticBinghamMass

MODELS: dict[str, type[DamperModel]] = {
    m.name: m
    for m in (
        Bingham,
        HerschelBulkley,
        HystereticBingham,
        HystereticBinghamMass,
        BoucWen,
        BoucWenMass,
        ModifiedBoucWen,
        ModifiedBoucWenMass,
        ModifiedBoucWenVoltage,
        BoucWenVariableDamping,
        ModifiedBoucWenFriction,
    )
}


def make_damper(name: str, **params: float) -> DamperModel:
    """A damper model by name with the paper's parameters, overridden by ``params``."""
    if name not in MODELS:
        raise ValueError(f"unknown damper model {name!r}; choose one of {', '.join(MODELS)}")
    try:
        return MODELS[name](**params)
    except TypeError as exc:
        raise ValueError(f"{name}: {exc}") from None


__all__ = [
    "MODELS",
    "Bingham",
    "BoucWen",
    "BoucWenMass",
    "BoucWenVariableDamping",
    "DamperModel",
    "HerschelBulkley",
    "HystereticBingham",
    "HystereticBinghamMass",
    "ModifiedBoucWen",
    "ModifiedBoucWenFriction",
    "ModifiedBoucWenMass",
    "ModifiedBoucWenVoltage",
    "make_damper",
]
