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

# how the futures are drawn: random windows of other roads, the principal shapes of their increments, or
# those shapes conditioned on the road just driven
FUTURES = ("sampled", "principal", "conditioned")
COVARIANCE_WINDOWS = 512  # windows of other roads that estimate the increments' covariance ("principal")
# "conditioned": the road's last samples the futures are conditioned on (100 ms on the kernel's 2.5 ms grid;
# 10 and 50 ms of it gave the planner 1.2 and 0.3 points less over the law: docs/learned_controllers.md), and
# the windows that estimate the joint moment of past and future (more than "principal": the past adds columns)
PAST_SAMPLES = 40
CONDITIONED_WINDOWS = 2048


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
    25-step horizon), without the sampling noise a few random windows carry from one plan to the next.

    ``kind="conditioned"``: the same sigma-point set for the increments' distribution given the road's
    last ``PAST_SAMPLES`` heights (a causal controller has driven them; :meth:`sample` takes them): about
    the conditional mean Σ_fp·Σ_pp⁻¹·(past − present), in the leading directions of the conditional
    moment Σ_ff − Σ_fp·Σ_pp⁻¹·Σ_pf, from the joint second moment of ``CONDITIONED_WINDOWS`` windows of
    the same other roads. The ISO 8608 profiles are band-limited and interpolated, so their increments
    are not a random walk's at short range: on the suite's roads 50 ms of the past explain 6–24 % of the
    variance of the increments over a 25-step horizon (100 ms: 10–27 %; the more the slower the car), and
    nearly all of it over the next 10 ms: the road's present trend, which the unconditioned shapes
    centre away. ``past_stride`` s conditions on every s-th of those heights only, counted back from the
    present (4: the control steps' on the default grid, what sensors read at the control rate)."""

    def __init__(self, road: Any, count: int, rng: np.random.Generator, kind: str = "sampled",
                 past_stride: int = 1) -> None:
        if kind not in FUTURES:
            raise OracleError(f"mpc futures must be one of {', '.join(FUTURES)}, got {kind!r}")
        self.check_stride(past_stride)
        # the past heights conditioned on: every past_stride-th back from the present (which is index P)
        self.past_rows = np.arange(PAST_SAMPLES - past_stride, -1, -past_stride)[::-1]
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
        self._gains: dict[tuple[int, float], np.ndarray] = {}  # "conditioned": Σ_fp·Σ_pp⁻¹ per window length
        self.pairs = (count + 1) // 2
        self.roads: list[ISO8608Road] = []
        self.bank: ISO8608BankRoad | None = None
        if isinstance(iso, ISO8608BankRoad):  # another stretch of the shared bank per future (cheap)
            self.bank = iso
        else:
            seeds = [int(s) for s in rng.integers(0, 2**31, 2 * self.pairs) if int(s) != iso.seed][: self.pairs]
            self.roads = [dataclasses.replace(iso, seed=s) for s in seeds]

    @staticmethod
    def check_stride(past_stride: Any) -> None:
        if isinstance(past_stride, bool) or not isinstance(past_stride, (int, np.integer)) or not (
                1 <= past_stride <= PAST_SAMPLES):
            raise OracleError(f"mpc past_stride must be an integer from 1 to {PAST_SAMPLES}, got {past_stride!r}")

    def _window(self, k: int, n: int, dt: float) -> np.ndarray:
        if self.bank is not None:
            r = dataclasses.replace(self.bank, offset=self.rng.random() * BANK_POINTS * BANK_SPACING)
            return r.samples(0.0, dt, n)
        r = self.roads[k]
        return r.samples(self.rng.uniform(0.0, max(r.duration - (n - 1) * dt, 0.0)), dt, n)

    def _principal(self, n: int, dt: float) -> np.ndarray:
        """(K, n): √(K·λ_k)·φ_k for the K leading eigenpairs of the increments' second moment over n
        samples ("conditioned": their conditional moment given the past): from the leading block of the
        moment over the longest window (estimated once, from ``COVARIANCE_WINDOWS`` windows, or
        ``CONDITIONED_WINDOWS`` of the past and the future; again only for a longer window or another
        dt). A shorter window's conditional moment and gain are the leading blocks' too: a Gaussian's
        marginal of its conditional is the conditional of its marginal."""
        if (n, dt) in self._shapes:
            return self._shapes[n, dt]
        past = PAST_SAMPLES if self.kind == "conditioned" else 0
        if self._moment is None or self._moment[0][1] != dt or self._moment[0][0] < n:
            count = CONDITIONED_WINDOWS if past else COVARIANCE_WINDOWS
            x = np.stack([self._window(j % self.pairs, past + n, dt) for j in range(count)])
            x -= x[:, past: past + 1]  # increments from the present height (the past's are below it)
            self._moment = ((n, dt), x.T @ x / count)  # mean zero: the futures come in mirrored pairs
            self._shapes, self._gains = {}, {}
        moment = self._moment[1]
        future = moment[past: past + n, past: past + n]
        with one_blas_thread():
            if past:
                rows = self.past_rows
                cross, own = moment[past: past + n, rows], moment[np.ix_(rows, rows)]
                # a smooth road's close samples are nearly collinear: a ridge of 1e-10 of the mean variance
                # keeps the solve well posed without moving the gain
                ridge = 1e-10 * np.trace(own) / rows.size * np.eye(rows.size)
                gain = np.linalg.solve(own + ridge, cross.T).T
                self._gains[n, dt] = gain
                future = future - gain @ cross.T
            lam, phi = np.linalg.eigh(future)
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

    def sample(self, present: float, n: int, dt: float, past: np.ndarray | None = None) -> np.ndarray:
        """(count, n) heights at dt intervals, each future from ``present``; rows 2j and 2j + 1 mirror
        each other about it ("conditioned": about the conditional mean given ``past``, the road's last
        ``PAST_SAMPLES`` heights before ``present`` at the same dt, which it needs)."""
        out = np.empty((2 * self.pairs, n))
        shapes = self._principal(n, dt) if self.kind != "sampled" else None
        if self.kind == "conditioned":
            if past is None or np.shape(past) != (PAST_SAMPLES,):
                raise OracleError(f"mpc futures 'conditioned' need the road's last {PAST_SAMPLES} heights, got "
                                  f"{None if past is None else np.shape(past)}")
            # the pairs mirror each other about the conditional mean (n,) instead of the present height
            centre = present + self._gains[n, dt] @ (np.asarray(past, dtype=float)[self.past_rows] - present)
        else:
            centre = present
        for k in range(self.pairs):
            if shapes is None:
                x = self._window(k, n, dt)
                x -= x[0]
            else:
                x = shapes[k]
            out[2 * k] = centre + x
            out[2 * k + 1] = centre - x
        return out[: self.count]
