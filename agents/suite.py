"""The benchmark's suite of roads (``configs/eval.yml``): scenarios, evaluation seeds, duration, validated."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mr_suspension_env.batch import road_from_spec

from .base import load_yaml
from .config_files import config_file

DEFAULT_SUITE = config_file("eval.yml")
ISO_PREFIX = "iso-"
SUITE_KEYS = {"scenarios", "seeds", "duration"}


class EvaluationError(ValueError):
    """Bad input to the benchmark (unknown policy or scenario, unusable model file): named in the message."""


@dataclass(frozen=True)
class Suite:
    scenarios: dict[str, dict[str, Any]]
    seeds: tuple[int, ...]
    duration: float

    def road_specs(self, names: Sequence[str] | None = None) -> list[tuple[str, int, dict[str, Any]]]:
        """(scenario, seed, road spec) per episode; ISO roads take the seed as their profile seed."""
        out = []
        for name in names or list(self.scenarios):
            for seed in self.seeds:
                spec = dict(self.scenarios[name])
                if spec["type"] == "iso8608":
                    spec["seed"] = seed
                out.append((name, seed, spec))
        return out


def load_suite(path: str | Path = DEFAULT_SUITE, scenarios: Sequence[str] | None = None,
               seeds: int | None = None) -> Suite:
    path = Path(path)
    data = load_yaml(path, EvaluationError)
    for key in ("scenarios", "seeds"):
        if not isinstance(data, dict) or key not in data:
            raise EvaluationError(f"{path}: missing key {key!r}")
    unknown = set(data) - SUITE_KEYS
    if unknown:
        raise EvaluationError(f"{path}: unknown key(s) {sorted(unknown)}; known: {', '.join(sorted(SUITE_KEYS))}")
    duration = data.get("duration", 10.0)
    if not (isinstance(duration, (int, float)) and not isinstance(duration, bool) and math.isfinite(duration)
            and duration > 0):
        raise EvaluationError(f"{path}: duration must be a positive number of seconds, got {duration!r}")
    if not (isinstance(data["seeds"], list) and data["seeds"]
            and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in data["seeds"])):
        raise EvaluationError(f"{path}: seeds must be a non-empty list of non-negative integers, got {data['seeds']!r}")
    if len(set(data["seeds"])) != len(data["seeds"]):
        raise EvaluationError(f"{path}: seeds has duplicates: {data['seeds']!r}")
    all_scenarios = data["scenarios"]
    if not isinstance(all_scenarios, dict) or not all_scenarios:
        raise EvaluationError(f"{path}: scenarios must map names to road specs, got {all_scenarios!r}")
    for name, spec in all_scenarios.items():
        if not isinstance(spec, dict) or "type" not in spec:
            raise EvaluationError(f"{path}: scenario {name!r} needs a road 'type'")
        try:  # build it once, so a typo fails here and not after minutes of running other policies
            road_from_spec({**spec, **({"seed": data["seeds"][0]} if spec["type"] == "iso8608" else {})},
                           float(duration))
        except ValueError as exc:
            raise EvaluationError(f"{path}: scenario {name!r}: {exc}") from None
    chosen = list(scenarios) if scenarios else list(all_scenarios)
    for name in chosen:
        if name not in all_scenarios:
            raise EvaluationError(f"unknown scenario {name!r}; the suite has: {', '.join(all_scenarios)}")
    seed_list = tuple(int(s) for s in data["seeds"])
    if seeds is not None:
        if seeds < 1 or seeds > len(seed_list):
            raise EvaluationError(f"--seeds must be between 1 and {len(seed_list)}, got {seeds}")
        seed_list = seed_list[:seeds]
    return Suite({k: all_scenarios[k] for k in chosen}, seed_list, float(duration))
