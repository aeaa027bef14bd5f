"""``simulate()``: one quarter car over a road, through the shared kernel, as a record of arrays."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import IO

import numpy as np

from . import kernel
from .checks import finite_number
from .kernel.dense import rollout_dense
from .quarter_car import DEFAULT_MAX_SUBSTEP, QuarterCar, stable_substep
from .roads import Road

CSV_COLUMNS = (
    "t", "x_road", "x_body", "v_body", "a_body", "x_wheel", "v_wheel", "sws", "dtl",
    "damper_force", "sws_rate", "voltage_command", "voltage_filtered", "stop_force", "airborne",
)


class SimulationDiverged(FloatingPointError):
    """The state went non-finite; the message gives the time and the last finite state."""


@dataclass(frozen=True)
class SimulationResult:
    """Time histories in SI units, one entry per output sample (t = 0, dt, …, duration).

    sws = x_body − x_wheel; dtl = k_t·(x_road − x_wheel) (compression positive; plus c_t·(ẋ_road − ẋ_wheel)
    with tire damping, at least −(M_B + M_W)·g with lift-off); damper_force is the
    change about static equilibrium; voltage_command is the command held from that sample on.
    ``y`` and ``z`` are the modified Bouc-Wen internal states (zero for the passive damper).
    stop_force is the suspension stops' force on the body (upward positive) and airborne 1 where the
    tire is off the road (``ChassisLimits``; in the paper's car, 1 where its two-sided tire pulls).
    """

    t: np.ndarray
    x_road: np.ndarray
    x_body: np.ndarray
    v_body: np.ndarray
    a_body: np.ndarray
    x_wheel: np.ndarray
    v_wheel: np.ndarray
    sws: np.ndarray
    dtl: np.ndarray
    damper_force: np.ndarray
    sws_rate: np.ndarray
    voltage_command: np.ndarray
    voltage_filtered: np.ndarray
    y: np.ndarray
    z: np.ndarray
    stop_force: np.ndarray
    airborne: np.ndarray

    def to_csv(self, path: str | Path) -> Path:
        """Write the :data:`CSV_COLUMNS` with a header row."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            self.write_csv(fh)
        return path

    def write_csv(self, fh: IO[str]) -> None:
        """The CSV of :meth:`to_csv` into an open text stream (e.g. standard output)."""
        writer = csv.writer(fh)
        writer.writerow(CSV_COLUMNS)
        writer.writerows(zip(*(np.char.mod("%.10g", getattr(self, c)) for c in CSV_COLUMNS), strict=True))

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def substeps(interval: float, max_substep: float) -> int:
    """Number of equal substeps of at most ``max_substep`` that make up ``interval``."""
    return max(1, math.ceil(interval / max_substep - 1e-9))


def outputs_per_substep(volts: np.ndarray, dt: float, longest: float, constant: bool | None = None) -> int:
    """How many output intervals of ``dt`` one substep spans when the output is finer than the substep
    must be: the most k with k·dt ≤ ``longest`` that divides the run into whole substeps over each of
    which the command ``volts`` (one per output interval) is held. 1: a substep per output interval.
    ``constant``: whether the command is one value throughout, when the caller knows (None: tested)."""
    n = volts.size
    if constant is None:
        constant = bool((volts == volts[0]).all())  # one test instead of one per k tried
    for k in range(min(n, int(longest / dt * (1.0 + 1e-9))), 1, -1):
        if n % k == 0 and (constant or (volts.reshape(-1, k) == volts[::k, None]).all()):
            return k
    return 1


def road_samples(road: Road, t0: float, interval: float, m: int, n_intervals: int) -> np.ndarray:
    """Road height at every half substep of ``n_intervals`` intervals from ``t0`` (kernel layout)."""
    return road.samples(t0, interval / (2 * m), 2 * m * n_intervals + 1)


def simulate(
    road: Road,
    car: QuarterCar | None = None,
    voltage: float | np.ndarray = 0.0,
    duration: float = 5.0,
    dt: float = 0.001,
    max_substep: float = DEFAULT_MAX_SUBSTEP,
    model: str | None = None,
) -> SimulationResult:
    """Simulate ``car`` (default: Table 1 MR car) on ``road`` for ``duration`` s, sampled every ``dt`` s.

    ``voltage`` is a constant command or one command per output interval (zero-order hold over each).
    The passive damper ignores it. Substeps are at most ``max_substep`` long; output finer than that
    (the default 1 ms) comes from RK4's continuous extension between the substeps (``kernel.dense``:
    every k-th sample is the substep's end itself), as long as the command is held over each substep;
    a command that changes every output interval is integrated at that interval. ``model``: the car
    when none is given, ``"v0"`` (the paper's, the default) or ``"v1"`` (tire lift-off, stops; see
    ``QuarterCar.for_model``). Raises ``ValueError`` on bad input and :class:`SimulationDiverged` if the
    state goes non-finite.
    """
    if car is not None and model is not None:
        raise ValueError(f"give a car or a model, not both (model={model!r})")
    car = car if car is not None else QuarterCar.for_model(model or "v0")
    duration = finite_number(duration, "duration", positive=True)
    dt = finite_number(dt, "dt", positive=True)
    max_substep = finite_number(max_substep, "max_substep", positive=True)
    n = round(duration / dt)
    if n < 1 or not math.isclose(n * dt, duration, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"duration ({duration!r}) must be a whole number of dt ({dt!r}) intervals")
    # the command held from each output sample on, the last one held at the end: volts is its first n
    constant = car.damper == "passive" or np.ndim(voltage) == 0
    if car.damper == "passive":
        command = np.zeros(n + 1)  # the passive damper ignores the command
    elif constant:
        command = np.full(n + 1, car.mr.check_voltage(voltage))  # type: ignore[arg-type]
    else:
        volts = np.asarray(voltage, dtype=float)
        if volts.shape != (n,):
            raise ValueError(f"voltage must be a number or an array of {n} commands, got shape {volts.shape}")
        bad = ~np.isfinite(volts) | (volts < car.v_min) | (volts > car.v_max)
        if bad.any():
            raise ValueError(f"voltage must be finite and within [{car.v_min}, {car.v_max}] V, got {volts[bad][0]!r}")
        command = np.append(volts, volts[-1])
    volts = command[:n]
    m = substeps(dt, max_substep)
    car.check_substep(dt / m, f"max_substep ({max_substep!r} s, with dt {dt!r} s)")
    # Output finer than the substep needs to be: integrate at the longest stable substep (up to
    # max_substep) and sample in between from RK4's continuous extension (kernel.dense).
    # (kernel.dense has no refined split, one_car.in_refined, yet: a car that refines is integrated at dt)
    dense = m == 1 and not car.refine_transits
    k = outputs_per_substep(volts, dt, min(max_substep, stable_substep(car)), constant) if dense else 1
    params = car.packed
    state = car.initial_state(volts[0])[None, :]
    rec = np.empty((1, n + 1, kernel.N_OUT))
    if k > 1:
        xr = road_samples(road, 0.0, k * dt, 1, n // k)
        x_road = road.output_samples(0.0, dt, n + 1)  # between the substeps; at their ends the integrator's own
        x_road[::k] = xr[::2]
        kernel.observe(state, xr[None, :3], k * dt, params, rec[:, 0])
        bad_at = rollout_dense(state[0], volts[::k], xr, x_road, k * dt, k, params, rec[0, 1:]) * k
    else:
        xr = road_samples(road, 0.0, dt, m, n)
        x_road = xr[:: 2 * m]
        kernel.observe(state, xr[None, :3], dt / m, params, rec[:, 0])
        bad_at = kernel.rollout(state, volts[None, :], xr[None, :], dt / m, m, params, out=rec[:, 1:])[1][0]
    if bad_at >= 0:
        t_bad = bad_at * dt
        raise SimulationDiverged(
            f"state became non-finite between t={t_bad:.6g} s and t={t_bad + k * dt:.6g} s; "
            f"last finite state [x_B, v_B, x_W, v_W, y, z, U] = {state[0].tolist()}"
        )
    out = dict(zip(kernel.OUTPUT_NAMES, rec[0].T, strict=True))
    t = np.arange(n + 1, dtype=float)
    t *= dt  # in place: the bits of np.arange(n + 1) * dt
    return SimulationResult(
        t=t,
        x_road=x_road,
        x_body=out["x_body"],
        v_body=out["v_body"],
        a_body=out["a_body"],
        x_wheel=out["x_wheel"],
        v_wheel=out["v_wheel"],
        sws=out["sws"],
        dtl=out["dtl"],
        damper_force=out["damper_force"],
        sws_rate=out["sws_rate"],
        voltage_command=command,
        voltage_filtered=out["voltage_filtered"],
        y=out["y"],
        z=out["z"],
        stop_force=out["stop_force"],
        airborne=out["airborne"],
    )
