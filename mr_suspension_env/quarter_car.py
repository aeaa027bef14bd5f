"""The 2-DOF quarter car of the paper's section 4 (eqs. 20–29) with an MR or a passive damper.

Conventions (README, "Conventions"): upward positive; coordinates about static equilibrium, so gravity and the
accumulator preload k1·x0 are balanced before t = 0 and cause no start-up transient;
SWS = x_B − x_W (extension positive); DTL = k_t·(x_r − x_W) (tire force change, compression positive);
the damper force f_d is the change about equilibrium and acts on the body downward when positive
(eq. 20: M_B·ẍ_B + k_s·(x_B − x_W) + f_d = 0).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from . import kernel
from .kernel import layout
from .kernel.layout import pack_stroke_map
from .params import V1_LIMITS, ChassisLimits, MRDamperParams, PassiveDamperParams, VehicleParams

DAMPER_NAMES = ("mr", "passive")
MODELS = ("v0", "v1")  # the paper's car; with tire lift-off, stops and substeps split at kinks
DEFAULT_MAX_SUBSTEP = 0.005  # s; the accuracy tests hold at this substep (see tests/test_accuracy.py)


@dataclass(frozen=True)
class QuarterCar:
    """A quarter car: vehicle parameters and one damper (``"mr"`` or ``"passive"``).

    ``limits``: tire lift-off and suspension stops (default: none, the paper's linear car, v0).
    ``split_reversals``: take a substep whose internal stroke reverses inside it in two pieces, split at
    the reversal (``kernel.one_car.in_two_pieces``): every sample within 1 % of its channel's peak on a
    rough road with a bang-bang command (8 % without), at some cost in speed. v0 keeps the one-piece
    scheme, so its trajectories stay bit-for-bit what they were; v1 splits.
    ``refine_transits`` (with ``split_reversals``): besides, a substep that crosses no kink but in which z
    moves by more than its saturation value (the Bouc-Wen transit after a reversal, well under 1 ms)
    is redone in two halves (``kernel.one_car.in_refined``; in SIMD batches ``kernel.blocks._refined_pieces``):
    every sample of that test within 0.5 % of its peak (v1 1.3 % without). Opt-in for now: off in v0 and
    v1, whose published numbers it would move; ``simulate`` integrates a car that refines at the output
    interval (no dense output), and the oracle refuses it.
    """

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    damper: str = "mr"
    mr: MRDamperParams = field(default_factory=MRDamperParams)
    passive: PassiveDamperParams = field(default_factory=PassiveDamperParams)
    limits: ChassisLimits = field(default_factory=ChassisLimits)
    split_reversals: bool = False
    refine_transits: bool = False

    def __post_init__(self) -> None:
        if self.damper not in DAMPER_NAMES:
            raise ValueError(f"unknown damper {self.damper!r}; choose one of {', '.join(DAMPER_NAMES)}")
        if not isinstance(self.split_reversals, bool):
            raise ValueError(f"split_reversals must be true or false, got {self.split_reversals!r}")
        if not isinstance(self.refine_transits, bool):
            raise ValueError(f"refine_transits must be true or false, got {self.refine_transits!r}")
        if self.refine_transits and not self.split_reversals:
            raise ValueError("refine_transits refines the split substeps' scheme: it needs split_reversals=True")
        if self.damper == "mr" and self.mr.n != 2.0:
            # The exact stroke map of the kernel is the n = 2 Riccati solution (Table 1 has n = 2).
            raise ValueError(f"the quarter-car kernel supports Bouc-Wen n = 2 (Table 1), got n={self.mr.n!r}")

    @classmethod
    def for_model(cls, model: str = "v0", **fields: object) -> QuarterCar:
        """The car of ``MRQuarterCar-<model>``: ``"v0"`` the paper's, ``"v1"`` with ``V1_LIMITS`` and split
        substeps; ``fields`` (vehicle, damper, mr, passive) as for the constructor."""
        if model not in MODELS:
            raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
        if model == "v1":
            return cls(limits=V1_LIMITS, split_reversals=True, **fields)  # type: ignore[arg-type]
        return cls(**fields)  # type: ignore[arg-type]

    @cached_property
    def packed(self) -> np.ndarray:
        """Parameters packed for :mod:`kernel` (read-only float64; layout in ``kernel.layout.P_*``)."""
        v, d, c = self.vehicle, self.mr, self.passive
        p = np.zeros(layout.N_PARAMS)
        p[layout.P_MB] = v.body_mass
        p[layout.P_MW] = v.wheel_mass
        p[layout.P_KS] = v.spring_stiffness
        p[layout.P_KT] = v.tire_stiffness
        p[layout.P_INV_MB], p[layout.P_INV_MW] = 1.0 / v.body_mass, 1.0 / v.wheel_mass
        p[layout.P_KIND] = layout.KIND_MR if self.damper == "mr" else layout.KIND_PASSIVE
        p[layout.P_C] = c.damping
        p[layout.P_C0A], p[layout.P_C0B], p[layout.P_K0] = d.c0a, d.c0b, d.k0
        p[layout.P_C1A], p[layout.P_C1B], p[layout.P_K1] = d.c1a, d.c1b, d.k1
        p[layout.P_ALA], p[layout.P_ALB] = d.alpha_a, d.alpha_b
        pack_stroke_map(p, d.A, d.beta, d.gamma)
        p[layout.P_SIGMA] = d.sigma
        p[layout.P_ZSPLIT] = (layout.ZSPLIT_REFINED if self.refine_transits else 1.0) if self.split_reversals else 0.0
        lim = self.limits
        p[layout.P_LIFTOFF] = 1.0 if lim.tire_lift_off else 0.0
        p[layout.P_FSTATIC] = v.static_tire_load
        p[layout.P_STROKE], p[layout.P_KSTOP] = lim.stop_stroke, lim.stop_stiffness
        p[layout.P_CT] = v.tire_damping
        p.setflags(write=False)
        return p

    @property
    def v_max(self) -> float:
        return self.mr.v_max

    @property
    def v_min(self) -> float:
        return self.mr.v_min

    def initial_state(self, voltage: float = 0.0) -> np.ndarray:
        """At rest at equilibrium: y = x_B (no k0 spring force), z = 0, U = the initial command.

        Starting U at the command puts the fluid at rheological equilibrium at t = 0.
        """
        state = np.zeros(kernel.N_STATE)
        state[6] = voltage
        return state

    # --- can the fixed-step integrator resolve this car? ------------------------------------------
    def linear_rates(self) -> np.ndarray:
        """Eigenvalues (1/s) of the car linearised about rest, over x_B, v_B, x_W, v_W and y, at the
        lowest and the highest voltage. z is left out: the kernel maps it exactly (it never limits the
        step), and so is the voltage filter; so are the chassis limits, idle about rest (a unit step
        would lift the wheel off or reach the stops, and the difference would measure those instead)."""
        volts = (self.v_min, self.v_max) if self.damper == "mr" else (0.0,)
        linear = dataclasses.replace(self, limits=ChassisLimits())
        rates = []
        for u in volts:
            rest = linear.initial_state(u)
            jac = np.empty((5, 5))
            for j in range(5):
                step = np.zeros(kernel.N_STATE)
                step[j] = 1.0  # the rhs is linear in these states once z is frozen: an exact difference
                jac[:, j] = (linear.rhs(rest + step, u, 0.0) - linear.rhs(rest, u, 0.0))[:5]
            rates.append(np.linalg.eigvals(jac))
        return np.concatenate(rates)

    @cached_property
    def _stability(self) -> tuple[float, float]:
        """:func:`_stability_limit` kept on the car: ``simulate()`` asks for it on every call, and hashing
        the frozen dataclass for the shared cache took as long as the rest of its checks."""
        return _stability_limit(self)

    def check_substep(self, h: float, knob: str) -> None:
        """Raise ``ValueError`` when RK4 with substep ``h`` is unstable on one of :meth:`linear_rates`
        (it would blow up to inf within a few steps), naming the parameters of that mode and the
        substep that would do; ``knob`` says how the caller sets the substep. The limit is computed once
        per car (``simulate()`` calls this every time, and it must stay cheap)."""
        ok, worst = self._stability
        if h <= ok:
            return
        v = self.vehicle
        modes = {  # rough size of each mode, to name the parameters behind the stiffest one
            f"vehicle.tire_stiffness={v.tire_stiffness!r} on vehicle.wheel_mass={v.wheel_mass!r}":
                math.sqrt((v.spring_stiffness + v.tire_stiffness) / v.wheel_mass),
            f"vehicle.spring_stiffness={v.spring_stiffness!r} on vehicle.body_mass={v.body_mass!r}":
                math.sqrt(v.spring_stiffness / v.body_mass) + math.sqrt(v.spring_stiffness / v.wheel_mass),
            self._damping_description(): self._damping_rate(),
        }
        if v.tire_damping > 0.0:
            modes[f"vehicle.tire_damping={v.tire_damping!r} on vehicle.wheel_mass={v.wheel_mass!r}"] = (
                v.tire_damping / v.wheel_mass)
        if DEFAULT_MAX_SUBSTEP <= ok:  # the car is ordinary: the substep is what is off
            raise ValueError(f"{knob} gives {h * 1e3:.4g} ms substeps, too long for RK4 on the car's stiffest mode "
                             f"({worst:.4g} 1/s); they must be at most {ok * 1e3:.3g} ms")
        culprit = min(modes, key=lambda k: abs(math.log(modes[k] / worst)))
        raise ValueError(
            f"{culprit} gives a mode of {worst:.4g} 1/s that RK4 with {h * 1e3:.4g} ms substeps cannot "
            f"resolve (unstable); {knob} must give substeps of at most {ok * 1e3:.3g} ms"
        )

    def _damping_rate(self) -> float:
        v = self.vehicle
        if self.damper == "passive":
            c = self.passive.damping
        else:
            c0, c1 = self.mr.c0(self.v_max), self.mr.c1(self.v_max)
            c = c0 * c1 / (c0 + c1) + c0  # the series c0–c1 path and the internal c0 branch
        return c / v.wheel_mass + c / v.body_mass

    def _damping_description(self) -> str:
        if self.damper == "passive":
            return f"passive_damper.damping={self.passive.damping!r} on vehicle.wheel_mass={self.vehicle.wheel_mass!r}"
        d = self.mr
        return (f"mr_damper c0a={d.c0a!r}, c0b={d.c0b!r}, c1a={d.c1a!r}, c1b={d.c1b!r} on vehicle.wheel_mass="
                f"{self.vehicle.wheel_mass!r}")

    # --- reference right-hand side (plain Python; for scipy's solvers and the tests) -----------------
    def rhs(self, state: np.ndarray, voltage: float, x_road: float, v_road: float = 0.0) -> np.ndarray:
        """d/dt of the 7-entry state, written straight from eqs. 20–29 (no stiffness tricks); ``v_road``,
        the road's rate, matters only with tire damping."""
        xb, vb, xw, vw, y, z, u = state
        v, d = self.vehicle, self.mr
        sws = xb - xw
        if self.damper == "mr":
            c0, c1, alpha = d.c0(u), d.c1(u), d.alpha(u)
            yd = (alpha * z + c0 * vb + c1 * vw + d.k0 * (xb - y)) / (c0 + c1)  # eq. 23
            r = vb - yd
            zd = -d.gamma * abs(r) * z * abs(z) ** (d.n - 1) - d.beta * r * abs(z) ** d.n + d.A * r  # eq. 24
            fd = c1 * (yd - vw) + d.k1 * sws  # eq. 22 about equilibrium
            ud = -d.sigma * (u - voltage)  # eq. 28
        else:
            yd = zd = 0.0
            fd = self.passive.damping * (vb - vw)  # eq. 29
            ud = -d.sigma * (u - voltage)
        stop, tire = self.contact_forces(sws, x_road - xw, v_road - vw)
        ab = (-v.spring_stiffness * sws - fd + stop) / v.body_mass  # eq. 20 (+ the stops)
        aw = (v.spring_stiffness * sws + fd - stop + tire) / v.wheel_mass  # eq. 21 (the tire's change, the stops)
        return np.array([vb, ab, vw, aw, yd, zd, ud])

    def contact_forces(self, sws: float, deflection: float, deflection_rate: float = 0.0) -> tuple[float, float]:
        """(stop force on the body, upward positive; tire force's change about static) at a suspension
        travel ``sws``, a tire deflection change x_r − x_W and its rate (``ChassisLimits``, the tire
        damping of ``VehicleParams``)."""
        lim, v = self.limits, self.vehicle
        over = abs(sws) - lim.stop_stroke
        stop = -math.copysign(lim.stop_stiffness * over * over, sws) if over > 0.0 else 0.0
        tire = v.tire_stiffness * deflection + v.tire_damping * deflection_rate
        return stop, max(tire, -v.static_tire_load) if lim.tire_lift_off else tire

    def reference_rhs(
        self, voltage: Callable[[float], float], road: Callable[[float], float],
        road_rate: Callable[[float], float] | None = None,
    ) -> Callable[[float, np.ndarray], np.ndarray]:
        """``f(t, state)`` for ``scipy.integrate.solve_ivp`` with a voltage schedule and a road (its rate
        too, which the tire damping needs)."""
        if road_rate is None:
            if self.vehicle.tire_damping != 0.0:
                raise ValueError("a car with tire damping needs the road's rate (road_rate)")
            return lambda t, s: self.rhs(s, voltage(t), road(t))
        return lambda t, s: self.rhs(s, voltage(t), road(t), road_rate(t))

    def outputs(self, states: np.ndarray, voltages: np.ndarray, x_road: np.ndarray,
                v_road: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Output channels (as :data:`kernel.OUTPUT_NAMES`) for states of shape (T, 7), by :meth:`rhs`;
        ``v_road``, the road's rate at each, for tire damping."""
        cols: dict[str, list[float]] = {name: [] for name in kernel.OUTPUT_NAMES}
        v = self.vehicle
        v_road = np.zeros(len(states)) if v_road is None else v_road
        for s, volt, xr, vr in zip(states, voltages, x_road, v_road, strict=True):
            d = self.rhs(s, volt, xr, vr)
            stop, tire = self.contact_forces(s[0] - s[2], xr - s[2], vr - s[3])
            fd = -v.body_mass * d[1] - v.spring_stiffness * (s[0] - s[2]) + stop
            row = (s[0], s[1], d[1], s[2], s[3], d[3], s[0] - s[2], s[1] - s[3], tire, fd, s[4], s[5], s[6], stop,
                   1.0 if tire <= -v.static_tire_load else 0.0)
            for name, value in zip(kernel.OUTPUT_NAMES, row, strict=True):
                cols[name].append(value)
        return {name: np.asarray(values) for name, values in cols.items()}


def stable_substep(car: QuarterCar) -> float:
    """The longest substep RK4 is stable with on ``car``'s linearised modes (s; inf if it has none)."""
    return car._stability[0]


@functools.lru_cache(maxsize=256)
def _stability_limit(car: QuarterCar) -> tuple[float, float]:
    """(largest stable RK4 substep, |stiffest rate|) of ``car``'s :meth:`~QuarterCar.linear_rates`."""
    rates = car.linear_rates()
    # only decaying or oscillating modes: a growing one (not possible with positive parameters) would
    # be the physics' own instability, which no substep cures
    rates = rates[rates.real <= 1e-9 * np.abs(rates).max(initial=1.0)]
    worst = float(np.abs(rates).max(initial=0.0))
    if worst == 0.0:
        return math.inf, 0.0
    lo, hi = 0.0, 3.0 / worst  # RK4's region reaches |λh| ≈ 2.8 at most
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rk4_stable(rates * mid) else (lo, mid)
    return lo, worst


def _rk4_stable(w: np.ndarray) -> bool:
    """Whether every ``w = λh`` lies in RK4's stability region |1 + w + w²/2 + w³/6 + w⁴/24| ≤ 1."""
    r = 1 + w + w**2 / 2 + w**3 / 6 + w**4 / 24
    return bool(np.all(np.abs(r) <= 1.0 + 1e-12))
