"""The road futures a controller without preview may imagine (``PreviewMPC(road="scenarios")``).

Kept apart from :mod:`agents.mpc`: the oracle's cached optima hash that module (their start is the
preview MPC) and never use these futures, so a change here leaves the cache valid.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from mr_suspension_env.roads import BANK_POINTS, BANK_SPACING, CompositeRoad, ISO8608BankRoad, ISO8608Road
from mr_suspension_env.threads import one_blas_thread

from .oracle import OracleError

# how the futures are drawn: random windows of other roads, or the principal shapes of their increments
FUTURES = ("sampled", "principal")
COVARIANCE_WINDOWS = 512  # windows of other roads that estimate the increments' covariance ("principal")


class RoadFutures:
    """Futures of an ISO 8608 road as a controller without preview may imagine them: roads of its class,
    speed and waviness with other seeds (drawn from ``rng``; for a road of the training sampler's bank,
    other stretches of the bank; of a road with a bump on it, its ISO part), read in random windows, each window's
    increments added to the present height, and taken away again for a mirrored future (antithetic
    pairs: a Gaussian road's increments are symmetric, and the pairs' mean is the held road, so few
    futures already centre on the least-squares forecast). A stationary road's increments do not
    depend on where they start, so these have the road's own statistics without its realisation.

    ``kind="principal"``: instead of random windows, the same futures every step, in mirrored pairs
    ±√(K·λ_k)·φ_k about the present height, for the K = ⌈count/2⌉ leading eigenpairs (λ_k, φ_k) of the
    covariance of the increments over the horizon (estimated once from ``COVARIANCE_WINDOWS`` windows of
    those roads): the pairs' mean and covariance are those of the road's increments in the K leading
    directions (a sigma-point set; on ISO 8608 roads 4 directions hold ~96 % of the variance over a
    25-step horizon), without the sampling noise a few random windows carry from one plan to the next."""

    def __init__(self, road: Any, count: int, rng: np.random.Generator, kind: str = "sampled") -> None:
        if kind not in FUTURES:
            raise OracleError(f"mpc futures must be one of {', '.join(FUTURES)}, got {kind!r}")
        iso = road
        if isinstance(road, CompositeRoad):  # a training road: ISO 8608 with a bump no forecast foresees
            parts = [p for p in road.parts if isinstance(p, (ISO8608Road, ISO8608BankRoad))]
            iso = parts[0] if len(parts) == 1 else road
        if not isinstance(iso, (ISO8608Road, ISO8608BankRoad)):
            raise OracleError(f"mpc road 'scenarios' samples futures from an ISO 8608 road's statistics, not from "
                              f"{road!r}; give it ISO 8608 roads only (evaluate.py: --scenarios iso-B-10 …)")
        self.road, self.rng, self.count, self.kind = road, rng, count, kind
        # the increments' second moment over the longest window asked for so far ((n, dt), M), and the
        # shapes of each window length from it: a shorter window's moment is its leading block (the same
        # windows, cut short), so the horizon's last steps cost no new windows
        self._moment: tuple[tuple[int, float], np.ndarray] | None = None
        self._shapes: dict[tuple[int, float], np.ndarray] = {}
        self.pairs = (count + 1) // 2
        self.roads: list[ISO8608Road] = []
        self.bank: ISO8608BankRoad | None = None
        if isinstance(iso, ISO8608BankRoad):  # another stretch of the shared bank per future (cheap)
            self.bank = iso
        else:
            seeds = [int(s) for s in rng.integers(0, 2**31, 2 * self.pairs) if int(s) != iso.seed][: self.pairs]
            self.roads = [dataclasses.replace(iso, seed=s) for s in seeds]

    def _window(self, k: int, n: int, dt: float) -> np.ndarray:
        if self.bank is not None:
            r = dataclasses.replace(self.bank, offset=self.rng.random() * BANK_POINTS * BANK_SPACING)
            return r.samples(0.0, dt, n)
        r = self.roads[k]
        return r.samples(self.rng.uniform(0.0, max(r.duration - (n - 1) * dt, 0.0)), dt, n)

    def _principal(self, n: int, dt: float) -> np.ndarray:
        """(K, n): √(K·λ_k)·φ_k for the K leading eigenpairs of the increments' second moment over n
        samples: the leading n × n block of the moment over the longest window (estimated once, from
        ``COVARIANCE_WINDOWS`` windows; again only for a longer window or another dt)."""
        if (n, dt) in self._shapes:
            return self._shapes[n, dt]
        if self._moment is None or self._moment[0][1] != dt or self._moment[0][0] < n:
            x = np.stack([self._window(j % self.pairs, n, dt) for j in range(COVARIANCE_WINDOWS)])
            x -= x[:, :1]
            self._moment = ((n, dt), x.T @ x / COVARIANCE_WINDOWS)  # mean zero: the futures come in mirrored pairs
            self._shapes = {}
        with one_blas_thread():
            lam, phi = np.linalg.eigh(self._moment[1][:n, :n])
        k = self.pairs
        # An increment's first sample is 0, so a short window (the horizon's last steps) has at most n − 1
        # directions; the pairs then cycle over them, each direction's amplitude shared so it keeps its
        # variance. With as many directions as pairs: one pair each, √(K·λ_k).
        dirs = max(1, min(k, n - 1))
        use = np.arange(k) % dirs
        share = k / np.bincount(use, minlength=dirs)[use]
        lead = np.clip(lam[::-1][:dirs], 0.0, None)[use]
        self._shapes[n, dt] = np.sqrt(share * lead)[:, None] * phi[:, ::-1][:, :dirs].T[use]
        return self._shapes[n, dt]

    def sample(self, present: float, n: int, dt: float) -> np.ndarray:
        """(count, n) heights at dt intervals, each future from ``present``; rows 2j and 2j + 1 mirror
        each other about it."""
        out = np.empty((2 * self.pairs, n))
        shapes = self._principal(n, dt) if self.kind == "principal" else None
        for k in range(self.pairs):
            if shapes is None:
                x = self._window(k, n, dt)
                x -= x[0]
            else:
                x = shapes[k]
            out[2 * k] = present + x
            out[2 * k + 1] = present - x
        return out[: self.count]
