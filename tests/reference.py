"""Reference solutions by scipy's Radau on the plain-Python right-hand side (no stiffness tricks)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

import numpy as np
from scipy.integrate import solve_ivp

from mr_suspension_env import QuarterCar, Road

T = TypeVar("T")


def at_stage_times(fn: Callable[[float], T]) -> Callable[[float], T]:
    """``fn(t)`` remembered for the last few distinct times: Radau's Newton iterations evaluate the
    right-hand side at the same stage times again and again (~2.4 calls per time here), and a road's
    vectorised ``position`` on one time costs more than the whole right-hand side. Same values, fewer calls."""
    return functools.lru_cache(maxsize=16)(fn)


def road_at(fn: Callable[[np.ndarray], np.ndarray]) -> Callable[[float], float]:
    """A road's ``position`` or ``velocity`` on one time, as a float, :func:`at_stage_times`."""
    return at_stage_times(lambda t: float(fn(t)))


def radau_outputs(
    car: QuarterCar, road: Road, volts: np.ndarray, control_dt: float, dt: float, rtol=1e-10, atol=1e-12
) -> dict[str, np.ndarray]:
    """Output channels on the grid 0, dt, …, len(volts)·control_dt, the command held over each control
    interval (each interval integrated on its own, so the solver never steps across a command jump)."""
    per = round(control_dt / dt)
    rate = road_at(road.velocity) if car.vehicle.tire_damping else None  # only tire damping reads it
    position = road_at(road.position)
    state = car.initial_state(volts[0])
    states = [state]
    for k, v in enumerate(volts):
        t0 = k * control_dt
        t_eval = t0 + np.arange(1, per + 1) * dt
        f = car.reference_rhs(lambda t, v=v: v, position, rate)
        sol = solve_ivp(f, (t0, t0 + control_dt), state, method="Radau", rtol=rtol, atol=atol, t_eval=t_eval)
        assert sol.success, sol.message
        states.extend(sol.y.T)
        state = sol.y[:, -1]
    t = np.arange(len(states)) * dt
    cmd = np.append(np.repeat(volts, per), volts[-1])
    return car.outputs(np.asarray(states), cmd, road.position(t), road.velocity(t) if rate else None)
