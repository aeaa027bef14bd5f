"""Simulate a half or full car on a road: each corner's road from the car's tracks and wheelbase, then the
multi-corner kernel over control intervals with the commands held (zero-order hold)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..checks import finite_number
from ..roads import CompositeRoad, Road, fill_samples
from ..simulate import SimulationDiverged
from . import kernel
from .car import Vehicle


def road_speed(road: Road) -> float | None:
    """The travel speed a road was made for (m/s), or None for a road given in time only (harmonic,
    step, sweep); a composite road's parts must agree."""
    if isinstance(road, CompositeRoad):
        speeds = {s for s in (road_speed(p) for p in road.parts) if s is not None}
        if len(speeds) > 1:
            raise ValueError(f"the parts of a composite road run at different speeds {sorted(speeds)}")
        return speeds.pop() if speeds else None
    speed = getattr(road, "speed", None)
    return None if speed is None else float(speed)


@dataclass(frozen=True)
class CornerRoads:
    """What each corner of a car runs on: a wheel track per corner and the delay after the front axle.

    ``tracks``: one road (every corner on it) or one per wheel track (the full car: left, right).
    The rear corners see their track ``wheelbase / speed`` seconds after the front ones: the road's
    time is the front axle's, and at t < delay the rear wheels are on the stretch behind the start
    (a road's height at negative times: its periodic extension, or 0 before a step or bump).
    """

    tracks: tuple[Road, ...]
    delays: tuple[float, ...]  # s, per corner
    track_of: tuple[int, ...]  # per corner

    @classmethod
    def for_vehicle(cls, vehicle: Vehicle, road: Road | Sequence[Road], speed: float | None = None,
                    default_speed: float | None = None) -> CornerRoads:
        """``speed`` (m/s) sets the rear's delay; by default the roads' own, else ``default_speed`` for a
        road given in time only (the envs: the sampler's mean speed)."""
        tracks = (road,) if isinstance(road, Road) else tuple(road)
        n_tracks = int(vehicle.params.corner_tracks.max()) + 1
        if len(tracks) not in (1, n_tracks) or not all(isinstance(t, Road) for t in tracks):
            raise ValueError(f"road must be one Road or {n_tracks} (one per wheel track), got {road!r}")
        if speed is None:
            found = {s for s in (road_speed(t) for t in tracks) if s is not None}
            if not found and default_speed is not None:
                found = {default_speed}
            if len(found) != 1:
                raise ValueError("speed is needed (m/s) for a road given in time only, or tracks at several speeds: "
                                 f"found {sorted(found)}; pass speed=")
            speed = found.pop()
        speed = finite_number(speed, "speed", positive=True)
        delays = tuple(float(d) / speed for d in vehicle.params.corner_delays_m)
        track_of = tuple(int(t) if len(tracks) > 1 else 0 for t in vehicle.params.corner_tracks)
        return cls(tracks, delays, track_of)

    def heights(self, t: np.ndarray) -> np.ndarray:
        """(corners × len(t)) road heights under each wheel."""
        t = np.asarray(t, dtype=float)
        return np.stack([self.tracks[k].position(t - d) for k, d in zip(self.track_of, self.delays, strict=True)])

    def rates(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.stack([self.tracks[k].velocity(t - d) for k, d in zip(self.track_of, self.delays, strict=True)])

    def fill(self, out: np.ndarray, t0: float, dt: float) -> None:
        """``out`` (corners × n) gets the heights at t0, t0 + dt, …"""
        tracks, starts = self.corner_roads(t0)
        fill_samples(tracks, range(len(tracks)), dt, out, starts)

    def corner_roads(self, t0: float) -> tuple[list[Road], list[float]]:
        """Each corner's road and the time it reads it from at t0 (the rear a wheelbase later): the
        arguments of ``roads.fill_samples``, which fills many cars' corners in one call."""
        return [self.tracks[k] for k in self.track_of], [t0 - d for d in self.delays]


@dataclass(frozen=True)
class VehicleResult:
    """``t`` (s, the control instants after each interval) and the record's columns by name."""

    t: np.ndarray
    outputs: dict[str, np.ndarray]
    vehicle: Vehicle

    def __getitem__(self, name: str) -> np.ndarray:
        return self.outputs[name]


def simulate_vehicle(vehicle: Vehicle, road: Road | Sequence[Road], duration: float, voltages=0.0, *,
                     control_dt: float = 0.01, substeps: int = 2, speed: float | None = None,
                     state: np.ndarray | None = None) -> VehicleResult:
    """Run ``vehicle`` over ``road`` (one track, or one per wheel track) for ``duration`` s.

    ``voltages``: a number (every corner, all the time), an array of shape (corners,) or (intervals,
    corners), the commands held over each control interval of ``control_dt``; ``substeps`` kernel
    substeps per interval. ``state``: the start (default: at rest in static equilibrium on the road's
    heights at t = 0, the command's first value in the filter).
    """
    finite_number(duration, "duration", positive=True)
    finite_number(control_dt, "control_dt", positive=True)
    finite_number(substeps, "substeps", positive=True, integer=True)
    roads = road if isinstance(road, CornerRoads) else CornerRoads.for_vehicle(vehicle, road, speed)
    n_int = max(1, round(duration / control_dt))
    nc = vehicle.n_corners
    volts = np.asarray(voltages, dtype=float)
    if volts.shape not in ((), (nc,), (n_int, nc)):
        raise ValueError(f"voltages must be a number, {nc} voltages or an array of shape ({n_int}, {nc}) (intervals × "
                         f"corners), got shape {volts.shape}")
    volts = np.broadcast_to(volts, (n_int, nc))
    if not np.all(np.isfinite(volts)) or volts.min() < vehicle.v_min or volts.max() > vehicle.v_max:
        raise ValueError(f"voltages must be finite and within [{vehicle.v_min}, {vehicle.v_max}] V")
    m = int(substeps)
    h = control_dt / m
    road_buf = np.empty((1, nc, 2 * m * n_int + 1))
    roads.fill(road_buf[0], 0.0, 0.5 * h)
    if state is None:
        state = vehicle.initial_state(volts[0], road_buf[0, :, 0])
    states = np.array(state, dtype=float).reshape(1, vehicle.n_state)
    names = vehicle.output_names()
    out = np.empty((1, n_int, len(names)))
    bad = np.empty(1, dtype=np.int64)
    if kernel.rollout(states, np.ascontiguousarray(volts[None]), road_buf, np.zeros(1, dtype=np.int64), h, m,
                      vehicle.geometry, vehicle.inv_inertia, vehicle.packed, out, bad):
        raise SimulationDiverged(f"the state became non-finite in control interval {int(bad[0])} "
                                 f"(t = {bad[0] * control_dt:.4g} s)")
    t = control_dt * np.arange(1, n_int + 1)
    return VehicleResult(t, {name: out[0, :, j] for j, name in enumerate(names)}, vehicle)

