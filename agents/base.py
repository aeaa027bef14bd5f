"""The policy interface shared with Stable-Baselines3 models, so evaluation treats both alike."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from mr_suspension_env.config import default_config
from mr_suspension_env.contract import OBSERVATION_CHANNELS, observation_names
from mr_suspension_env.params import MRDamperParams

# The env's default observation: its sensor channels (``mr_suspension_env.contract``).
DEFAULT_OBSERVATION = observation_names(default_config()["observation"])
# Every name an observation entry can have (the road previews under any preview_steps aside).
KNOWN_ENTRIES = frozenset(c.name for c in OBSERVATION_CHANNELS)


class Controller:
    """A fixed control law: ``predict`` maps observations to voltages like an SB3 model does.

    ``uses`` names the observation entries the law reads; ``observation_config`` is the env
    ``config["observation"]`` it needs (default: the sensors a car has); ``damper`` the damper it drives.
    """

    name: ClassVar[str] = "controller"
    uses: ClassVar[tuple[str, ...]] = ()
    damper: ClassVar[str] = "mr"
    observation_config: ClassVar[Mapping[str, Any]] = {}
    params: ClassVar[tuple[str, ...]] = ()  # tunable parameters, in order

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        unknown = [u for u in cls.uses if u not in KNOWN_ENTRIES and not u.startswith("road_preview_")]
        if unknown:  # a typo in a law's inputs fails when the law is defined, not on its first episode
            raise TypeError(f"{cls.__name__}.uses names {unknown}, which are not observation channels "
                            f"({', '.join(sorted(KNOWN_ENTRIES))}; see mr_suspension_env.contract)")

    def __init__(self, v_max: float = MRDamperParams.v_max, observation_names: Sequence[str] = DEFAULT_OBSERVATION,
                 **params: float) -> None:
        self.v_max = float(v_max)
        self.observation_names = tuple(observation_names)
        missing = [u for u in self.uses if u not in self.observation_names]
        if missing:
            raise ValueError(f"{self.name} needs observation entries {missing}; enable them with "
                             f"config['observation'] = {dict(self.observation_config)}")
        self._idx = {u: self.observation_names.index(u) for u in self.uses}
        unknown = set(params) - set(self.params)
        if unknown:
            raise ValueError(f"{self.name} has no parameter(s) {sorted(unknown)}; its parameters: {list(self.params)}")
        for key, value in params.items():
            if not np.isfinite(value):
                raise ValueError(f"{self.name}.{key} must be finite, got {value!r}")
        self.values = {k: float(params.get(k, self.defaults()[k])) for k in self.params}

    @classmethod
    def defaults(cls) -> dict[str, float]:
        return {}

    def __repr__(self) -> str:
        return f"{self.name}({', '.join(f'{k}={v:g}' for k, v in self.values.items())})"

    def _get(self, obs: np.ndarray, name: str) -> np.ndarray:
        return obs[:, self._idx[name]].astype(np.float64)

    def voltage(self, obs: np.ndarray) -> np.ndarray:
        """Voltages (n,) for observations (n, d). Subclasses implement the law."""
        raise NotImplementedError

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3's signature: one observation (d,) gives an action (1,); a batch (n, d) gives (n, 1)."""
        obs = np.asarray(observation)
        single = obs.ndim == 1
        batch = obs[None, :] if single else obs
        v = np.clip(self.voltage(batch), 0.0, self.v_max).astype(np.float32)[:, None]
        return (v[0] if single else v), state


def heaviside(x: np.ndarray) -> np.ndarray:
    """1 where x > 0, else 0 (the switching function of the on-off laws)."""
    return (x > 0).astype(np.float64)


def load_yaml(path, error: type[Exception] = ValueError):
    """Parse a YAML file; a missing or malformed file raises ``error`` naming it."""
    from pathlib import Path

    import yaml

    path = Path(path)
    if not path.exists():
        raise error(f"{path} does not exist")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise error(f"{path} is not valid YAML: {exc}") from None
