"""The one validator of numbers from users: finite, with a sign, whole, bounded, named in the error."""

from __future__ import annotations

import math
import numbers
from dataclasses import fields
from typing import Any

import numpy as np


def is_number(value: Any) -> bool:
    """A finite real number: int, float or a numpy scalar (not a bool, not a string)."""
    if type(value) is float or type(value) is int:  # the common case first: road draws call this per reset
        return math.isfinite(value)
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) and math.isfinite(value)


def finite_number(value: Any, name: str, *, positive: bool = False, non_negative: bool = False,
                  integer: bool = False, at_most: float | None = None) -> float:
    """``value`` as a float, or ``ValueError`` naming ``name``, the condition and the value."""
    ok = is_number(value) and (not integer or float(value).is_integer())
    ok = ok and (not positive or value > 0) and (not non_negative or value >= 0)
    if not ok:
        sign = "positive " if positive else "non-negative " if non_negative else ""
        kind = "integer" if integer else "finite number"
        raise ValueError(f"{name} must be a {sign}{kind}, got {value!r}")
    if at_most is not None and abs(value) > at_most:
        raise ValueError(f"{name} must be at most {at_most:g} in magnitude, got {value!r}")
    return float(value)


def check_fields(obj: object, positive: tuple[str, ...] = (), non_negative: tuple[str, ...] = (),
                 finite: tuple[str, ...] | None = None) -> None:
    """The named fields of a dataclass checked (``finite``: those that need only be finite numbers;
    default every field not named positive or non-negative). Errors say ``Class.field``."""
    if finite is None:
        finite = tuple(f.name for f in fields(obj) if f.name not in positive and f.name not in non_negative)  # type: ignore[arg-type]
    owner = type(obj).__name__
    for name in finite:
        finite_number(getattr(obj, name), f"{owner}.{name}")
    for name in positive:
        finite_number(getattr(obj, name), f"{owner}.{name}", positive=True)
    for name in non_negative:
        finite_number(getattr(obj, name), f"{owner}.{name}", non_negative=True)
