"""The registered tasks: each env id's car and the config keys in which it differs from that car's
defaults (kept apart from ``config``, whose text is part of the physics hash of the oracle's cache)."""

from __future__ import annotations

from typing import Any

from .config import default_config, merge_config

# Road heights the preview task observes ahead of the wheel, in control steps (10–250 ms at 100 Hz: 0.1–7.5 m of
# road at 10–30 m/s), as a look-ahead sensor would give; also the preview MPC's horizon in the imitation config.
PREVIEW_STEPS = 25

# The registered tasks: env id → (the car, config keys that differ from that car's defaults).
TASKS: dict[str, tuple[str, dict[str, Any]]] = {
    "MRQuarterCar-v0": ("v0", {}),
    "MRQuarterCar-v1": ("v1", {}),
    "MRQuarterCarPreview-v0": ("v0", {"observation": {"preview_steps": PREVIEW_STEPS}}),
    "MRQuarterCarPreview-v1": ("v1", {"observation": {"preview_steps": PREVIEW_STEPS}}),
}


def task_config(env_id: str) -> dict[str, Any]:
    """Every configuration key with its default for a registered task (:data:`TASKS`)."""
    if env_id not in TASKS:
        raise ValueError(f"unknown env id {env_id!r}; choose one of {', '.join(TASKS)}")
    model, extra = TASKS[env_id]
    return merge_config(default_config(model), extra)
