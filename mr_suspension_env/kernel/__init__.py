"""The one physics kernel: a batch of quarter cars advanced over control intervals (numba).

``simulate()``, the single env and the vector env all call :func:`rollout`; nothing else
re-implements the equations (the plain-Python right-hand side in ``quarter_car`` exists only as the
reference for scipy's solvers and is compared against this kernel in the tests).

State of one car (float64, 7 entries, coordinates about static equilibrium, upward positive)::

    0 x_B  body displacement, m          4 y  internal node of the modified Bouc-Wen model
    1 v_B  body velocity, m/s                 (absolute coordinate, eq. 23), m
    2 x_W  wheel displacement, m         5 z  Bouc-Wen evolutionary variable, m
    3 v_W  wheel velocity, m/s           6 U  filtered voltage (eq. 28), V

Numerics. The z equation (eq. 24) is stiff: its eigenvalue ≈ −2A|ẋ−ẏ|/z_max passes 10⁵ s⁻¹ on a
road step. It is rate independent, though: with r = ẋ_B − ẏ the internal stroke rate,
ż = r·g(z, sign r), so along the internal stroke s = ∫r dt, dz/ds = A − β|z|^n − γ·sign(ds)·z|z|^(n−1)
is free of time. For n = 2 that is a Riccati equation solved exactly (tanh/tan/coth forms, with the
coefficient β+γ where z and ds share a sign and β−γ where they do not). So the kernel integrates the
non-stiff states (x_B, v_B, x_W, v_W, y) together with s by classic RK4, and at every stage evaluates
z *exactly* from the substep's stroke increment. U is advanced exactly too: the command is held
constant over the control interval (zero-order hold), so U(τ) = v + (U₀ − v)·e^(−στ).
No state is ever clipped; a non-finite state is reported to the caller, which raises.
Every function uses numba's ``error_model="numpy"``: a float division by zero gives inf or nan (which
the finiteness check reports) instead of a per-division test that keeps loops from vectorising.

Modules, one job each:

- ``layout``: the packed parameter vector, the state and the output record.
- ``branch_free``: exp, log and atanh without calls or branches, for SIMD loops.
- ``stroke_map``: the exact z map, the one-car form beside the SIMD form.
- ``rates``: the equations of motion, the output record, the finiteness test.
- ``rk4``: the RK4 stages and weights, written once for every path.
- ``one_car``: few cars, one at a time in registers.
- ``blocks``: many cars, structure-of-arrays blocks on all cores.
- ``dense``: output between substeps for ``simulate()`` (RK4's continuous extension).
- ``tangent``: derivatives of the one-car steps (forward mode) and the adjoint pass, for gradients of a
  return with respect to the commands (``agents/oracle.py``, ``agents/mpc.py``).
- ``rollout``: the entry points, which pick the path.
"""

from .layout import N_OUT, N_STATE, OUTPUT_INDEX, OUTPUT_NAMES
from .rollout import BLOCK_CARS, PARALLEL_MIN_CARS, observe, rollout, step_unchecked
from .stroke_map import bouc_wen_z

__all__ = [
    "BLOCK_CARS", "N_OUT", "N_STATE", "OUTPUT_INDEX", "OUTPUT_NAMES", "PARALLEL_MIN_CARS", "bouc_wen_z", "observe",
    "rollout", "step_unchecked",
]
