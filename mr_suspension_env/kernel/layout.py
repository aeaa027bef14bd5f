"""Layouts the kernel shares with its callers: the packed parameter vector, the state, the output record."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Layout of the packed parameter vector (see ``quarter_car.QuarterCar.packed``).
P_MB, P_MW, P_KS, P_KT, P_KIND, P_C, P_C0A, P_C0B, P_K0, P_C1A, P_C1B, P_K1 = range(12)
P_ALA, P_ALB, P_A, P_SIGMA = range(12, 16)
# Riccati constants of the exact z map: k = √(A/|b|), w = √(A·|b|) for b₊ = β+γ and b₋ = β−γ.
P_KPOS, P_WPOS, P_KNEG, P_WNEG, P_BNEG_KIND = range(16, 21)
P_INV_MB, P_INV_MW = 21, 22  # 1/M_B, 1/M_W: multiplications in the hot loop
P_ZSPLIT = 23  # 1: a substep whose internal stroke reverses is taken in two pieces (one_car.in_two_pieces)
ZSPLIT_REFINED = 2.0  # P_ZSPLIT's value when, besides, a substep where z swings goes in halves (one_car.in_halves)
# Chassis limits (params.ChassisLimits): tire lift-off (1/0), the static tire load, the ± stroke to the
# stops (inf: none) and the stops' k of F = k·δ².
P_LIFTOFF, P_FSTATIC, P_STROKE, P_KSTOP = range(24, 28)
P_CT = 28  # the tire's damping c_t, N·s/m (VehicleParams.tire_damping; 0 in the paper)
N_PARAMS = 29
KIND_PASSIVE = 0.0
KIND_MR = 1.0

# State of one car: x_B, v_B, x_W, v_W, y, z, U (see the package docstring).
N_STATE = 7
# Columns of the per-interval output record (values at the end of each interval). dtl: the tire force's
# change about static; stop_force: the stops' force on the body (upward positive); airborne: 1 while the
# tire is off the road.
OUTPUT_NAMES = (
    "x_body", "v_body", "a_body", "x_wheel", "v_wheel", "a_wheel", "sws", "sws_rate",
    "dtl", "damper_force", "y", "z", "voltage_filtered", "stop_force", "airborne",
)
N_OUT = len(OUTPUT_NAMES)
OUTPUT_INDEX = {name: i for i, name in enumerate(OUTPUT_NAMES)}  # column of each output


def pack_stroke_map(p, A: float, beta: float, gamma: float) -> None:
    """Write the exact z map's constants (A, the Riccati k and w of b₊ and b₋, b₋'s sign) into ``p``."""
    b_pos, b_neg = beta + gamma, beta - gamma
    p[P_A] = A
    p[P_KPOS], p[P_WPOS] = math.sqrt(A / b_pos), math.sqrt(A * b_pos)
    if b_neg != 0.0:
        p[P_KNEG], p[P_WNEG] = math.sqrt(A / abs(b_neg)), math.sqrt(A * abs(b_neg))
    p[P_BNEG_KIND] = math.copysign(1.0, b_neg) if b_neg != 0.0 else 0.0


def one_signature(a: np.ndarray, read_only: bool) -> np.ndarray:
    """``a`` as the kernels are compiled for it: C-contiguous and read-only (parameters) or writable
    (commands). numba compiles a function once per argument type, and a writable copy of the parameters
    (a deep-copied env) or a strided command array each cost a fresh compile of ~10–60 s otherwise."""
    if a.flags.c_contiguous and a.flags.writeable != read_only:
        return a
    a = np.array(a, order="C")
    a.flags.writeable = not read_only
    return a


@njit(cache=True, error_model="numpy", inline="always")
def is_scratch(W, rows: int, cols: int) -> bool:
    """Whether the float64 array W is C-contiguous (rows, cols): always, for a scratch array passed into
    a function. Tested first there, it tells the compiler W's strides as constants, so its loops over
    W's columns compile to SIMD instructions as they do where W is allocated (with the strides unknown,
    rows might overlap: the loops then stay scalar, measured 2× as slow in the block path)."""
    return W.shape[0] == rows and W.shape[1] == cols and W.strides[0] == 8 * cols and W.strides[1] == 8
