"""Reference solutions of the multi-corner cars by scipy's Radau on the plain-Python right-hand side."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from mr_suspension_env.vehicles import CornerRoads, Vehicle

from ..reference import at_stage_times


def radau_vehicle(vehicle: Vehicle, roads: CornerRoads, volts: np.ndarray, control_dt: float,
                  rtol: float = 1e-9, atol: float = 1e-12) -> dict[str, np.ndarray]:
    """Outputs at the end of each control interval (volts: intervals × corners, held over each interval,
    each interval integrated on its own): the body accelerations and each corner's SWS, DTL and damper
    force, named as the kernel's record."""
    state = vehicle.initial_state(volts[0], roads.heights(np.array([0.0]))[:, 0])
    ends = []

    @at_stage_times
    def under_wheels(t):
        tt = np.array([t])
        return roads.heights(tt)[:, 0], roads.rates(tt)[:, 0]

    for k, v in enumerate(volts):
        t0 = k * control_dt

        def f(t, s, v=v):
            return vehicle.rhs(s, v, *under_wheels(t))

        sol = solve_ivp(f, (t0, t0 + control_dt), state, method="Radau", rtol=rtol, atol=atol)
        assert sol.success, sol.message
        state = sol.y[:, -1]
        ends.append(state)
    t = control_dt * np.arange(1, len(volts) + 1)
    return _outputs(vehicle, np.asarray(ends), volts, roads.heights(t), roads.rates(t))


def _outputs(vehicle: Vehicle, states, volts, xr, vr) -> dict[str, np.ndarray]:
    nb, nc, g = vehicle.n_body, vehicle.n_corners, vehicle.geometry
    out: dict[str, np.ndarray] = {}
    acc = np.array([vehicle.rhs(s, v, xr[:, i], vr[:, i])[nb:2 * nb] for i, (s, v) in enumerate(zip(states, volts,
                                                                                                   strict=True))])
    for j, dof in enumerate(vehicle.params.body_dofs):
        out[f"{dof}_a"] = acc[:, j]
        out[f"{dof}_x"] = states[:, j]
    xb, vb = states[:, :nb] @ g.T, states[:, nb:2 * nb] @ g.T
    for c, (name, corner) in enumerate(zip(vehicle.params.corner_names, vehicle.corners, strict=True)):
        cs = np.stack([xb[:, c], vb[:, c], states[:, 2 * nb + c], states[:, 2 * nb + nc + c],
                       states[:, 2 * nb + 2 * nc + c], states[:, 2 * nb + 3 * nc + c], states[:, 2 * nb + 4 * nc + c]],
                      axis=1)
        o = corner.outputs(cs, volts[:, c], xr[c], vr[c])
        for key in ("sws", "dtl", "damper_force", "stop_force"):
            out[f"{key}_{name}"] = o[key]
    return out
