"""A multi-corner car (half or full) with an MR or a passive damper at every corner.

Each corner is a quarter car of the package (``QuarterCar``) whose body mass is the share of the body's
weight that corner carries at rest: its packed parameters feed the kernel's corner equations (the
same damper, tire and stop functions as the quarter car's), and its plain-Python ``rhs`` gives the
reference right-hand side. The body is one rigid body: the corners' suspension forces F_c act on it
through the geometry G (x_B,c = G[c]·q), M·q̈ = Gᵀ·F, small angles.

State of one car (float64; nb body DOFs, nc corners)::

    q (nb), q̇ (nb), x_W (nc), v_W (nc), y (nc), z (nc), U (nc)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..params import GRAVITY, V1_LIMITS, ChassisLimits, MRDamperParams, PassiveDamperParams, VehicleParams
from ..quarter_car import DAMPER_NAMES, QuarterCar
from .params import FullCarParams, HalfCarParams

# The per-interval record, per body DOF then per corner (``Vehicle.output_names`` spells them out).
BODY_OUTPUTS = ("x", "v", "a")
CORNER_OUTPUTS = ("a_body", "v_body", "x_wheel", "v_wheel", "a_wheel", "sws", "sws_rate", "dtl", "damper_force",
                  "stop_force", "airborne", "voltage_filtered", "z", "y")


@dataclass(frozen=True)
class Vehicle:
    """A half or full car (``params``) with ``damper`` ("mr" or "passive") at every corner.

    ``limits``: tire lift-off and suspension stops at every corner; by default those of
    ``MRQuarterCar-v1`` (the tire only pushes, stops at ±0.08 m): the multi-corner tasks start with the
    car a reviewer accepts. ``ChassisLimits()`` gives the paper's linear car. ``split_reversals``: the
    kernel takes a substep that crosses a kink of any corner in pieces split there (``kernel``).
    """

    params: HalfCarParams | FullCarParams = field(default_factory=HalfCarParams)
    damper: str = "mr"
    mr: MRDamperParams = field(default_factory=MRDamperParams)
    limits: ChassisLimits = field(default_factory=lambda: V1_LIMITS)
    split_reversals: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.params, (HalfCarParams, FullCarParams)):
            raise ValueError(f"params must be HalfCarParams or FullCarParams, got {self.params!r}")
        if self.damper not in DAMPER_NAMES:
            raise ValueError(f"unknown damper {self.damper!r}; choose one of {', '.join(DAMPER_NAMES)}")
        self.corners  # noqa: B018  (builds and so checks every corner)

    @property
    def n_body(self) -> int:
        return len(self.params.body_dofs)

    @property
    def n_corners(self) -> int:
        return len(self.params.corner_names)

    @property
    def n_state(self) -> int:
        return 2 * self.n_body + 5 * self.n_corners

    @property
    def v_min(self) -> float:
        return self.mr.v_min

    @property
    def v_max(self) -> float:
        return self.mr.v_max

    @cached_property
    def corners(self) -> tuple[QuarterCar, ...]:
        """Each corner as a quarter car carrying its static share of the body."""
        out = []
        for axle, load in zip(self.params.axles, self.params.static_body_loads, strict=True):
            vehicle = VehicleParams(body_mass=load / GRAVITY, wheel_mass=axle.wheel_mass,
                                    spring_stiffness=axle.spring_stiffness, tire_stiffness=axle.tire_stiffness,
                                    tire_damping=axle.tire_damping)
            out.append(QuarterCar(vehicle=vehicle, damper=self.damper, mr=self.mr,
                                  passive=PassiveDamperParams(axle.damping), limits=self.limits,
                                  split_reversals=self.split_reversals))
        return tuple(out)

    @cached_property
    def packed(self) -> np.ndarray:
        """(corners × ``kernel.layout.N_PARAMS``): each corner's quarter-car parameters, read-only."""
        p = np.stack([c.packed for c in self.corners])
        p.setflags(write=False)
        return p

    @cached_property
    def geometry(self) -> np.ndarray:
        g = np.ascontiguousarray(self.params.geometry, dtype=float)
        g.setflags(write=False)
        return g

    @cached_property
    def inv_inertia(self) -> np.ndarray:
        m = 1.0 / self.params.inertia
        m.setflags(write=False)
        return m

    @cached_property
    def static_tire_loads(self) -> np.ndarray:
        """Each tire's static load, N (what its DTL is compared with)."""
        return np.array([c.vehicle.static_tire_load for c in self.corners])

    def output_names(self) -> tuple[str, ...]:
        """Columns of the kernel's record: ``<dof>_<x|v|a>`` for each body DOF, ``<quantity>_<corner>``
        for each corner quantity (``CORNER_OUTPUTS``)."""
        body = [f"{d}_{k}" for d in self.params.body_dofs for k in BODY_OUTPUTS]
        corners = [f"{k}_{c}" for k in CORNER_OUTPUTS for c in self.params.corner_names]
        return (*body, *corners)

    # --- the linear car about rest -------------------------------------------------------------------
    def _static_stiffness(self) -> np.ndarray:
        """Each corner's suspension stiffness at rest: the spring, plus the MR damper's accumulator k1
        (at rest the damper's k0 branch is relaxed, y = x, and z = 0)."""
        extra = self.mr.k1 if self.damper == "mr" else 0.0
        return np.array([c.vehicle.spring_stiffness + extra for c in self.corners])

    def stiffness_mass(self) -> tuple[np.ndarray, np.ndarray]:
        """(K, M) of the undamped linear car over (q, x_W): springs (with k1 for MR) and tires."""
        g, nb, nc = self.geometry, self.n_body, self.n_corners
        ks = self._static_stiffness()
        kt = np.array([c.vehicle.tire_stiffness for c in self.corners])
        k = np.zeros((nb + nc, nb + nc))
        k[:nb, :nb] = g.T @ np.diag(ks) @ g
        k[:nb, nb:] = -g.T @ np.diag(ks)
        k[nb:, :nb] = -np.diag(ks) @ g
        k[nb:, nb:] = np.diag(ks + kt)
        m = np.diag(np.concatenate([self.params.inertia, [c.vehicle.wheel_mass for c in self.corners]]))
        return k, m

    def natural_frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies of the linear car (Hz, ascending): the body modes, then wheel hop."""
        k, m = self.stiffness_mass()
        w2 = np.linalg.eigvals(np.linalg.solve(m, k)).real
        return np.sort(np.sqrt(w2)) / (2 * np.pi)

    def damped_modes_hz(self, voltage: float = 0.0) -> np.ndarray:
        """Damped natural frequencies (Hz, ascending) of the car linearised about rest at a held voltage:
        |Im λ|/2π of the oscillating eigenvalues of the reference right-hand side's Jacobian (z and U
        frozen: an MR damper is linear in the other states once they are)."""
        rest = self.initial_state(voltage)
        n = 2 * self.n_body + 3 * self.n_corners
        volts = np.full(self.n_corners, voltage)
        zero = np.zeros(self.n_corners)
        f0 = self.rhs(rest, volts, zero, zero)
        jac = np.empty((n, n))
        for j in range(n):
            s = rest.copy()
            s[j] += 1.0  # linear in these states: an exact difference
            jac[:, j] = (self.rhs(s, volts, zero, zero) - f0)[:n]
        lam = np.linalg.eigvals(jac)
        return np.sort(np.abs(lam.imag[lam.imag > 1e-9])) / (2 * np.pi)

    @cached_property
    def _rest_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """(K of :meth:`stiffness_mass`, the tires' stiffnesses), kept: every episode's reset solves with
        them, and building K took half of a vector env's reset."""
        return self.stiffness_mass()[0], np.array([c.vehicle.tire_stiffness for c in self.corners])

    def initial_state(self, voltage: float | np.ndarray = 0.0, road: np.ndarray | None = None) -> np.ndarray:
        """At rest in static equilibrium on road heights ``road`` under the wheels (default all 0): the
        linear springs and tires in balance (K·(q, x_W) = tires·road), y at the corner's body position x_B,c
        (the k0 branch carries nothing), z = 0, U = the command."""
        nb, nc = self.n_body, self.n_corners
        state = np.zeros(self.n_state)
        if road is not None:
            road = np.asarray(road, dtype=float)
            k, kt = self._rest_stiffness
            rhs = np.concatenate([np.zeros(nb), kt * road])
            sol = np.linalg.solve(k, rhs)
            state[:nb] = sol[:nb]
            state[2 * nb:2 * nb + nc] = sol[nb:]
        # eq. 23 at rest: ẏ = 0 needs α·z + k0·(x − y) = 0 with z = 0, so y = x, the corner's stroke end
        state[2 * nb + 2 * nc:2 * nb + 3 * nc] = self.geometry @ state[:nb]
        state[2 * nb + 4 * nc:] = voltage
        return state

    # --- reference right-hand side (plain Python, for scipy's solvers and the tests) ------------------
    def rhs(self, state: np.ndarray, voltages: np.ndarray, x_road: np.ndarray, v_road: np.ndarray) -> np.ndarray:
        """d/dt of the state from each corner's quarter-car ``rhs`` (eqs. 20–29 per corner, no tricks):
        the corner's body acceleration there times its body share is the suspension force on the body."""
        nb, nc, g = self.n_body, self.n_corners, self.geometry
        q, qd = state[:nb], state[nb:2 * nb]
        xw, vw = state[2 * nb:2 * nb + nc], state[2 * nb + nc:2 * nb + 2 * nc]
        y, z = state[2 * nb + 2 * nc:2 * nb + 3 * nc], state[2 * nb + 3 * nc:2 * nb + 4 * nc]
        u = state[2 * nb + 4 * nc:]
        xb, vb = g @ q, g @ qd
        force = np.empty(nc)
        out = np.empty(self.n_state)
        for c, corner in enumerate(self.corners):
            d = corner.rhs(np.array([xb[c], vb[c], xw[c], vw[c], y[c], z[c], u[c]]), voltages[c], x_road[c], v_road[c])
            force[c] = d[1] * corner.vehicle.body_mass
            out[2 * nb + nc + c], out[2 * nb + 2 * nc + c] = d[3], d[4]
            out[2 * nb + 3 * nc + c], out[2 * nb + 4 * nc + c] = d[5], d[6]
        out[:nb] = qd
        out[nb:2 * nb] = (g.T @ force) * self.inv_inertia
        out[2 * nb:2 * nb + nc] = vw
        return out
