"""Measured damper records: the shipped sine tests and user CSVs, loaded and checked."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "mr_damper_sine_tests"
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
