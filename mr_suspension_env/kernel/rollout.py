"""The kernel's entry points: :func:`rollout` (checked), :func:`step_unchecked` (the environments' hot
path) and :func:`observe`; they pick the one-car or the block path by the number of cars."""

from __future__ import annotations

import numba
import numpy as np
from numba import njit

from .blocks import rollout_parallel
from .layout import KIND_MR, N_OUT, P_KIND, one_signature
from .one_car import rollout_serial
from .rates import coefficients, hoisted, rates, record, road_rates

# Below this many cars the thread start-up of the parallel loop costs more than it saves.
PARALLEL_MIN_CARS = 64
# Cars per block of the parallel loop: small enough that a block's states stay in the L1 cache.
BLOCK_CARS = 256


def rollout(
    states: np.ndarray,
    volts: np.ndarray,
    road: np.ndarray,
    h: float,
    m: int,
    params: np.ndarray,
    out: np.ndarray | None = None,
    offsets: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Advance N cars in place over K control intervals of ``m`` substeps of ``h`` seconds each.

    states: (N, 7) float64, updated in place. volts: (N, K) command held over each interval.
    road: (N, L) road height at every half substep; car i reads from column ``offsets[i]`` (default 0)
    on, so L ≥ offsets[i] + 2·m·K + 1. params: the packed vector of ``QuarterCar.packed``.
    Returns ``(out, bad)``: out (N, K, 13) holds :data:`OUTPUT_NAMES` at the end of every interval;
    ``bad[i]`` is the first interval where car i went non-finite (its state then stays at the start of
    that interval), or −1.
    """
    n, k = volts.shape
    offsets = np.zeros(n, dtype=np.int64) if offsets is None else np.asarray(offsets, dtype=np.int64)
    need = 2 * m * k + 1
    if road.ndim != 2 or road.shape[0] != n or offsets.shape != (n,) or (offsets < 0).any():
        raise ValueError(f"road must have shape ({n}, L) and offsets shape ({n},), got {road.shape}, {offsets.shape}")
    if (offsets + need > road.shape[1]).any():
        raise ValueError(f"road must have shape {(n, 2 * m * k + 1)} past each offset, got {road.shape}")
    if out is None:
        out = np.empty((n, k, N_OUT))
    bad = np.empty(n, dtype=np.int64)
    volts, road = one_signature(volts, read_only=False), one_signature(road, read_only=False)
    step_unchecked(states, volts, road, offsets, h, m, params, out, bad)
    return out, bad


def step_unchecked(states, volts, road, offsets, h, m, params, out, bad) -> None:
    """:func:`rollout` without argument checks or allocation."""
    n = states.shape[0]
    if params.flags.writeable:  # a deep-copied env's: see layout.one_signature
        params = one_signature(params, read_only=True)
    if n >= PARALLEL_MIN_CARS:
        n_blocks = max(numba.get_num_threads(), -(-n // BLOCK_CARS))
        rollout_parallel(states, volts, road, offsets, float(h), int(m), params, out, bad, n_blocks)
    else:
        rollout_serial(states, volts, road, offsets, float(h), int(m), params, out, bad)


@njit(cache=True, error_model="numpy")
def observe(states, road, h, p, out):
    """Output record (:data:`OUTPUT_NAMES`) of each car's current state, into ``out`` (N, N_OUT); road
    (N, ≥ 3): each car's road from now at the half-substep grid of substep h (its rate, which only the
    tire damping reads, from the first three samples, as the rollouts take it)."""
    mr = p[P_KIND] == KIND_MR
    q = hoisted(p)
    inv_h = 1.0 / h
    for i in range(states.shape[0]):
        xb, vb, xw, vw, y, z, u = (states[i, 0], states[i, 1], states[i, 2], states[i, 3],
                                   states[i, 4], states[i, 5], states[i, 6])
        now = (road[i, 0], road_rates(road[i, 0], road[i, 1], road[i, 2], inv_h)[0])
        ab, aw, _, _, fd = rates(mr, xb, vb, xw, vw, y, z, coefficients(u, q), now, q)
        record(out[i], xb, vb, ab, xw, vw, aw, fd, y, z, u, now, q)
    return out
