"""A ``gymnasium.spaces.Box`` whose ``sample()`` is fast for fully bounded float boxes.

Gymnasium's generic ``Box.sample`` classifies every coordinate (bounded, half-bounded, unbounded) on
each call, which costs more than a whole step of this env (README's speed table, benchmarks/). For a
float box bounded on both sides it draws ``np_random.uniform(low, high)``: this class draws exactly
that, from the same generator in the same order, so samples are identical; with the same bound on
every coordinate (as here) it passes the bounds as scalars, which numpy's ``Generator.uniform``
handles several times faster than arrays.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


class FastBox(spaces.Box):
    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._uniform = self.dtype.kind == "f" and self.is_bounded("both")  # fixed at construction
        same = self._uniform and np.all(self.low == self.low.flat[0]) and np.all(self.high == self.high.flat[0])
        self._bounds = (float(self.low.flat[0]), float(self.high.flat[0])) if same else (self.low, self.high)

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None or not self._uniform:
            return super().sample(mask, probability)
        lo, hi = self._bounds
        return self.np_random.uniform(lo, hi, size=self.shape).astype(self.dtype)
