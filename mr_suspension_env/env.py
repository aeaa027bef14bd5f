"""``MRQuarterCar-v0``: semi-active suspension control of a quarter car with an MR damper."""

from __future__ import annotations

import math
import textwrap
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import contract, kernel
from .batch import CarBatch, build_sampler, road_from_spec
from .config import episode_steps, merge_config
from .contract import INFO_CHANNELS
from .fast_box import FastBox
from .simulate import SimulationDiverged
from .tasks import task_config

_INFO_COLUMNS = tuple(zip(INFO_CHANNELS, (kernel.OUTPUT_INDEX[k] for k in INFO_CHANNELS), strict=True))
_U = kernel.OUTPUT_INDEX["voltage_filtered"]
# Config keys a reset may change: the rest fix the spaces or the physics the env was built with.
RESET_CONFIG_KEYS = frozenset({"road", "road_sampler", "reward", "initial_voltage", "terminate_on_bump_stop"})


NO_ROAD = object()  # reset_options: no "road" option given


def reset_options(options: dict[str, Any] | None, allowed: frozenset[str]) -> tuple[dict[str, Any] | None, Any]:
    """A single env's reset options checked: (the config changes or None, the road spec or ``NO_ROAD``).
    Config keys outside ``allowed`` and unknown options are named."""
    options = dict(options or {})
    changes = options.pop("config", None)
    if changes is not None:
        bad = set(changes) - allowed
        if bad:
            raise ValueError(f"reset config may change only {sorted(allowed)}; got {sorted(bad)}")
    road = options.pop("road", NO_ROAD)
    if options:
        raise ValueError(f"unknown reset options {sorted(options)}; known: road, config")
    return changes, road


class MRQuarterCarEnv(gym.Env):
    """
    ## Description

    The quarter car of El-Demerdash et al. (section 4, eqs. 20–28): a 240 kg body on a 16 kN/m spring
    and a magneto-rheological damper (modified Bouc-Wen model, Table 1: Lord RD-1005-1), over a 36 kg
    wheel on a 160 kN/m tire, driven by a road. The agent commands the damper voltage at the control
    rate (100 Hz); the fluid follows through a first-order filter (σ = 190 s⁻¹), so the damping force
    lags the command by ~5 ms. Low voltage gives a soft, comfortable ride; high voltage nearly locks
    the suspension (2 V), which cuts suspension travel but passes road shocks to the body. Physics run
    at 5 ms substeps by the package's one kernel (exact Bouc-Wen stroke map, RK4), float64 inside.

    ## Action Space

    `Box(0, v_max, (1,), float32)`: the commanded voltage in V (v_max = 2 by default, from the damper
    parameters). Out-of-range actions are clipped to the box; a non-finite action raises `ValueError`.
    With `config={"damper": "passive"}` the same env runs the passive car (c = 1080 N·s/m) and ignores
    the action, so baselines share one code path.

    ## Observation Space

    `Box(low, high, (6 + options,), float32)`: the sensor entries (what a car measures), then what
    `config["observation"]` adds, in the order of this table (from `mr_suspension_env.contract`, the
    one declaration of the env's observation channels and reward terms):

    {contract_tables}
    `noise_std` adds Gaussian sensor noise to the sensor entries (one std each, same units, drawn
    from the env's seeded RNG). The bounds are envelopes about 3× the largest values seen over 10⁶
    random bang-bang steps on class H at 40 m/s and ±0.2 m steps (an absurdly rough road: 1.6 m of
    suspension travel); normal roads stay far inside. The env's `observation_names` lists the entries.

    ## Rewards

    Named terms (the second table above), returned in `info["reward_terms"]` and combined with
    `config["reward"]["weights"]`:

        reward = −(w_acc·(a_B/a_ref)² + w_sws·(SWS/sws_limit)² + w_dtl·(DTL/(M_B+M_W)·g)²)

    with a_ref = 1 m/s², sws_limit = 0.08 m and weights acc 1, sws 100, dtl 30 by default: on the
    training roads the passive car's three weighted terms are about equal (2.4, 2.3, 2.2 per step),
    0 V costs 8.1 and 2 V 15.1 per step against 6.9 passive, and the best constant voltage (0.25 V,
    6.9) only ties the passive car: there is a real comfort / travel / road-holding trade-off to learn
    (`benchmarks/reward_terms.py` prints the table). `acc_weighting: "wk"`
    uses the ISO 2631-1 Wk-weighted body acceleration instead (a causal filter carried in the env
    state; at 100 Hz its bilinear design deviates from Wk near the Nyquist rate).

    ## Starting State

    At rest at static equilibrium on a new road: all displacements and velocities 0, y = x_B, z = 0,
    U = `initial_voltage` (0 V). The road is drawn each episode from the training sampler (ISO 8608
    classes A–D at 10–30 m/s, a haversine bump with probability 0.2) unless `config["road"]` or
    `reset(options={"road": ...})` names one: a `Road`, `"paper-harmonic"`, `"paper-step"`, or a dict
    such as `{"type": "iso8608", "road_class": "C", "speed": 20, "seed": 1}`.

    ## Episode End

    Truncation after `episode_duration × control_frequency` steps (1000 = 10 s at 100 Hz), by the env
    itself (no `TimeLimit` wrapper), so another control rate keeps the episode's duration; the
    env's `max_episode_steps` holds the number. Termination only if
    `terminate_on_bump_stop` is set and |SWS| exceeds `sws_limit`. A diverged simulation (never seen;
    guarded anyway) raises `SimulationDiverged`.

    ## Arguments

    `gym.make("MRQuarterCar-v0", config={...}, render_mode=None | "rgb_array" | "human")`, where
    `config` layers over `MRQuarterCarEnv.default_config()` (unknown keys raise `ValueError` naming
    them). Keys: `damper`, `control_frequency`, `substeps`, `episode_duration`, `road`, `road_sampler`,
    `reward`, `observation`, `initial_voltage`, `pre_roll`, `terminate_on_bump_stop`, `vehicle`,
    `mr_damper`, `passive_damper`, `limits`, `split_reversals`, `refine_transits`.
    `reset(options={"road": ..., "config": {...}})` changes the road or the keys in `RESET_CONFIG_KEYS`
    for the coming episodes.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}  # noqa: RUF012
    ENV_ID = "MRQuarterCar-v0"  # the task: its car and defaults are tasks.TASKS[ENV_ID]

    def __init__(self, config: dict[str, Any] | None = None, render_mode: str | None = None) -> None:
        self.config = merge_config(task_config(self.ENV_ID), config)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self._setup()
        self._renderer = None

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        return task_config(cls.ENV_ID)

    def _setup(self) -> None:
        self._batch = CarBatch(self.config, 1)
        self._sampler = build_sampler(self.config)
        car = self._batch.car
        self.v_min, self.v_max = float(car.v_min), float(car.v_max)
        self.action_space = FastBox(np.float32(car.v_min), np.float32(self.v_max), (1,), np.float32)
        self.observation_space = spaces.Box(self._batch.obs_low, self._batch.obs_high, dtype=np.float32)
        self.observation_names = self._batch.obs_names
        self._volts = np.zeros(1)
        self._sws_limit = float(self.config["reward"]["sws_limit"])
        self._terminate_on_bump_stop = bool(self.config["terminate_on_bump_stop"])
        self.max_episode_steps = episode_steps(self.config)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        changes, road_spec = reset_options(options, RESET_CONFIG_KEYS)
        if changes is not None:
            self.config = merge_config(self.config, changes)
            self._setup()
        if road_spec is NO_ROAD:
            road_spec = self.config["road"]
        road = (
            self._sampler.sample(self.np_random)
            if road_spec is None
            else road_from_spec(road_spec, self.config["episode_duration"])
        )
        self.road = road
        self._batch.reset_cars([0], [road], float(self.config["initial_voltage"]))
        return self._batch.observations(self.np_random)[0], self._info(None)

    def step(self, action):
        v = _single_action(action)
        self._volts[0] = min(max(v, self.v_min), self.v_max)
        bad = self._batch.step(self._volts)
        if bad.size:
            raise SimulationDiverged(self._batch.divergence_message(0).removeprefix("car 0: "))
        info = self._info(float(self._batch._volts[0, 0]))
        terminated = self._terminate_on_bump_stop and abs(info["sws"]) > self._sws_limit
        obs = self._batch.observations(self.np_random)[0]
        if self.render_mode == "human":
            self.render()
        truncated = bool(self._batch.steps[0] >= self.max_episode_steps) and not terminated
        return obs, float(self._batch.reward[0]), terminated, truncated, info

    def _info(self, voltage: float | None) -> dict[str, Any]:
        b = self._batch
        rec = b.record[0, 0].tolist()
        info: dict[str, Any] = {"time": int(b.steps[0]) * b.dt}
        for name, col in _INFO_COLUMNS:
            info[name] = rec[col]
        info["voltage"] = voltage if voltage is not None else rec[_U]
        info["reward_terms"] = dict(zip(b.term_names, b.terms[0].tolist(), strict=True))
        return info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to gym.make")
            return None
        from .rendering import CarRenderer

        if self._renderer is None:
            self._renderer = CarRenderer(self._batch.car, self.render_mode)
        return self._renderer.draw(self._batch.record[0, 0], self._batch.road_buf[0, self._batch.offsets[0]],
                                   float(self._volts[0]), float(self._batch.steps[0] * self._batch.dt))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class MRQuarterCarV1Env(MRQuarterCarEnv):
    """``MRQuarterCar-v1``: ``MRQuarterCar-v0`` with a car that can leave the road and hit its stops.

    The same spaces, reward and arguments as v0 (below), with these defaults (``config.default_config("v1")``,
    ``params.ChassisLimits``): the tire only pushes (its force max(0, (M_B + M_W)·g + k_t·(x_r − x_W));
    DTL ≥ −(M_B + M_W)·g, the wheel flies when it leaves the road); progressive stops k·δ² past ±0.08 m of
    suspension travel (the rattle limit of the reward); a substep crossing a kink of the model (a stroke
    reversal of the damper, lift-off or touchdown, a stop) is taken in two pieces split at the kink.
    `info` adds nothing new: `stop_force` (the stops' force on the body) and `airborne` (1 while the
    tire is off the road) are there in v0 too, where `airborne` marks the instants the paper's
    two-sided tire pulls the wheel down harder than the static load, states a real car cannot have.
    The sensor entry `sws` is bounded by the stops: ±(stroke + the penetration at which they hold
    1000 g on the body), 0.85 m by default, 2.4× the most seen on class H at 40 m/s; the full-state
    displacements by ±200 m, since a steep road launches a car that can leave it (56 m high on class H
    at 40 m/s).

    Starting state: v1 episodes start in the road's steady state. Each car first drives the
    `pre_roll` seconds (2 s by default) of its episode's own road before t = 0 with the command held at
    `initial_voltage`, from rest at equilibrium on the road's height there, and the episode starts
    where that left it (the Wk filter, with `acc_weighting: wk`, runs over the pre-roll too). After 2 s
    the start-up transient is down to a few % of the state's spread (the body mode at 0 V decays
    slowest); v0 starts at rest (`pre_roll: 0`). The pre-roll is not part of the episode: no steps,
    rewards or time.

    ## Version History

    * v1: one-sided tire, suspension stops, substeps split at kinks, a pre-roll start.
    * v0: the paper's car.
    """

    ENV_ID = "MRQuarterCar-v1"


class MRQuarterCarPreviewEnv(MRQuarterCarEnv):
    """``MRQuarterCarPreview-v0``: ``MRQuarterCar-v0`` whose observation adds the road ahead.

    The same car, roads, action, reward and episodes as v0 (below); the observation appends the road
    height x_r at the wheel's contact point at each of the next 25 control steps (`preview_steps: 25`,
    `tasks.PREVIEW_STEPS`: 10–250 ms ahead, i.e. 0.1–2.5 m at 10 m/s and 0.3–7.5 m at 30 m/s), what a
    look-ahead sensor (a camera or lidar scanning the road in front of the wheel) would give. It is a
    task of its own so that results with and without preview are never mixed: a controller that reads
    the road ahead can do what no causal law can (see "Headroom" in README). Returns are v0's returns,
    on the same roads, so they compare directly with v0's classic laws.

    ## Version History

    * v0: v0's car with 25 preview steps.
    """

    ENV_ID = "MRQuarterCarPreview-v0"


class MRQuarterCarPreviewV1Env(MRQuarterCarV1Env):
    """``MRQuarterCarPreview-v1``: ``MRQuarterCar-v1`` whose observation adds the road ahead, as
    ``MRQuarterCarPreview-v0`` adds it to v0 (25 control steps of road height at the wheel)."""

    ENV_ID = "MRQuarterCarPreview-v1"


# The spaces' tables come from the contract, so the docstring cannot drift from the env.
MRQuarterCarEnv.__doc__ = MRQuarterCarEnv.__doc__.replace(
    "{contract_tables}", textwrap.indent(contract.markdown(), "    ").lstrip()
)
MRQuarterCarV1Env.__doc__ += "\n    ---\n" + MRQuarterCarEnv.__doc__
MRQuarterCarPreviewEnv.__doc__ += "\n    ---\n" + MRQuarterCarEnv.__doc__
MRQuarterCarPreviewV1Env.__doc__ += "\n    ---\n" + MRQuarterCarV1Env.__doc__


def _single_action(action) -> float:
    """The one voltage of an action (scalar or shape (1,)); non-finite raises naming it."""
    try:
        arr = np.asarray(action)
    except (TypeError, ValueError):
        raise ValueError(f"action must be a number (volts), got {action!r}") from None
    if arr.dtype.kind not in "iuf":  # True or "1.5" would pass as numbers under a float conversion
        raise ValueError(f"action must be a number (volts), got {action!r}")
    if arr.size != 1:
        raise ValueError(f"action must hold one voltage, got shape {arr.shape}")
    v = float(arr.item())
    if not math.isfinite(v):
        raise ValueError(f"action must be finite, got {action!r}")
    return v
