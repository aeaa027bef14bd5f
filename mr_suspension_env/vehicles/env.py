"""``MRHalfCar-v0`` and ``MRFullCar-v0``: semi-active control of a half car (two MR dampers) and of a full
car (four), on the quarter car's physics core."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..env import NO_ROAD, reset_options
from ..fast_box import FastBox
from ..simulate import SimulationDiverged
from .batch import VehicleBatch, check_actions, clip_voltages
from .config import merge_vehicle_config, vehicle_defaults
from .params import FullCarParams, HalfCarParams

RESET_CONFIG_KEYS = frozenset({"road", "road_sampler", "reward", "initial_voltage"})


class MRHalfCarEnv(gym.Env):
    """
    ## Description

    A pitch-plane half car (4 DOF: body heave z and pitch θ, a front and a rear wheel) with a
    magneto-rheological damper at each axle: the modified Bouc-Wen model of Table 1 (Lord RD-1005-1),
    the same damper code as `MRQuarterCar-v0` (exact z map, RK4, nothing clipped). Vehicle: the
    pitch plane of the sedan of Ikenaga et al. (ACC 2000): 730 kg and 1230 kg·m² of body on springs of
    19960 / 17500 N/m, wheels of 40 / 35.5 kg on 175.5 kN/m tires, CG 1.011 m behind the front axle and
    1.803 m ahead of the rear (`mr_suspension_env.vehicles.params`). The tires only push and the
    suspension has stops at ±0.08 m (`MRQuarterCar-v1`'s limits); a substep that crosses a corner's kink
    (a stroke reversal, lift-off or touchdown, a stop) is taken in pieces split there. The rear wheel runs
    on the front's road a wheelbase later (2.814 m / speed): a free preview that only coordination of the
    two dampers can use.

    ## Action Space

    `Box(0, v_max, (2,), float32)`: the commanded voltages of the front and the rear damper, V, held over
    each control step. Out-of-range values are clipped to the box; a non-finite action, or one of
    another shape, raises `ValueError`. `config={"damper": "passive"}` runs the passive car (dampers of
    1290 / 1620 N·s/m) and ignores the action.

    ## Observation Space

    `Box(low, high, (12,), float32)`: per corner (front, then rear, for each entry): the body's vertical
    acceleration at the corner (m/s², ±2000), SWS = x_B,c − x_W (m, ± the stroke plus the penetration
    at which the stops hold 1000 g), SWS rate (m/s, ±200), the body's vertical velocity at the corner
    (m/s, ±100), the wheel's acceleration (m/s², ±20000), the filtered voltage U (V, [0, v_max]). The
    env's `observation_names` lists them.

    ## Rewards

    Named terms, returned in `info["reward_terms"]` and combined with `config["reward"]["weights"]`:

        reward = −(w_heave·(z̈/a_ref)² + w_pitch·(0.40 m/rad·θ̈/a_ref)²
                   + w_sws·mean_c (SWS_c/sws_limit)² + w_dtl·mean_c (DTL_c/F_static,c)²)

    a_ref = 1 m/s², sws_limit = 0.08 m, F_static,c each tire's static load; 0.40 m/rad is ISO 2631-1's
    multiplying factor for pitch on a seat surface. Weights heave 1, pitch 1, sws 40, dtl 24 by default:
    on the training roads the passive car's weighted travel and road-holding terms each equal its two
    comfort terms together (1.28 per step), the quarter car's rule (`vehicles.config.REWARD_WEIGHTS`).

    ## Starting State

    At rest in static equilibrium on the road heights under the two wheels at t = 0 (the rear wheel on
    the stretch of road behind the start), z = 0, U = `initial_voltage` (0 V). The road is drawn each
    episode from the training sampler (the quarter car's: ISO 8608 classes A–D at 10–30 m/s, a bump with
    probability 0.2) unless `config["road"]` or `reset(options={"road": ...})` names one (a `Road` or
    a spec dict; a road given in time only, such as `"paper-harmonic"`, needs no speed here: the rear
    then follows at the sampler's mean speed, 20 m/s).

    ## Episode End

    Truncation after `episode_duration × control_frequency` steps (1000 by default), by the env itself.
    No termination. A diverged simulation raises `SimulationDiverged`.

    ## Arguments

    `gym.make("MRHalfCar-v0", config={...}, render_mode=None | "rgb_array")` (a side view of car and
    road); config keys: `damper`, `control_frequency`, `substeps`, `episode_duration`, `road`,
    `road_sampler`, `reward`, `initial_voltage`, `body` (HalfCarParams' scalar fields), `front_axle`,
    `rear_axle` (AxleParams), `mr_damper`, `limits` (ChassisLimits), `split_reversals`. Unknown keys
    raise `ValueError` naming them; `reset(options={"road": ..., "config": {...}})` changes the road or
    the keys in `RESET_CONFIG_KEYS`. The native vector env: `gym.make_vec("MRHalfCar-v0", num_envs=N,
    vectorization_mode="vector_entry_point")`.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}  # noqa: RUF012
    ENV_ID = "MRHalfCar-v0"
    PARAMS = HalfCarParams

    def __init__(self, config: dict[str, Any] | None = None, render_mode: str | None = None) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._renderer = None
        self.config = merge_vehicle_config(self.default_config(), config, self.PARAMS)
        self._setup()

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        return vehicle_defaults(cls.PARAMS)

    def _setup(self) -> None:
        self.batch = b = VehicleBatch(self.config, self.PARAMS, 1)
        self.vehicle = b.vehicle
        self.max_episode_steps = b.max_steps
        self.action_space = FastBox(np.float32(b.vehicle.v_min), np.float32(b.vehicle.v_max), (b.vehicle.n_corners,),
                                    np.float32)
        self.observation_space = spaces.Box(b.obs_low, b.obs_high, dtype=np.float32)
        self.observation_names = b.obs_names

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        changes, spec = reset_options(options, RESET_CONFIG_KEYS)
        if changes is not None:
            self.config = merge_vehicle_config(self.config, changes, self.PARAMS)
            self._setup()
        if spec is NO_ROAD:
            spec = self.config["road"]
        self.road = self.batch.draw_road(self.np_random) if spec is None else self.batch.road_from_spec(spec)
        self.batch.reset_cars([0], [self.road])
        return self.batch.observations()[0], self.batch.info(0)

    def step(self, action):
        b = self.batch
        volts = clip_voltages(check_actions(action, (b.vehicle.n_corners,)), b.vehicle.v_min, b.vehicle.v_max)
        if b.step(volts[None, :]).size:
            raise SimulationDiverged(f"{self.ENV_ID}: the state became non-finite at step {int(b.steps[0]) - 1}")
        truncated = bool(b.steps[0] >= b.max_steps)
        return b.observations()[0], float(b.reward[0]), False, truncated, b.info(0)

    def render(self):
        """An RGB frame of car and road (``vehicles.rendering``): a side view, and for the full car a rear
        view beside it."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to gym.make")
            return None
        from .rendering import VehicleRenderer

        if self._renderer is None or self._renderer.vehicle is not self.vehicle:
            self._renderer = VehicleRenderer(self.vehicle)
        b = self.batch
        return self._renderer.draw(b.record[0, 0], b.road[0, :, b.offsets[0]], float(b.steps[0] * b.dt))


class MRFullCarEnv(MRHalfCarEnv):
    """
    ## Description

    A full car (7 DOF: body heave z, pitch θ and roll φ, four wheels) with a magneto-rheological damper
    at each corner (Table 1's modified Bouc-Wen model, the quarter car's damper code), the sedan of
    Ikenaga et al. (ACC 2000): 1460 kg, pitch inertia 2460 kg·m², roll inertia 460 kg·m², tracks
    1.522 / 1.510 m, the half car's axles at each corner. Roll is positive left side up. The tires only
    push; stops at ±0.08 m. The rear wheels run in the front wheels' paths a wheelbase later.

    ## Action Space

    `Box(0, v_max, (4,), float32)`: the commanded voltages, front left, front right, rear left, rear
    right. Clipping and errors as `MRHalfCar-v0`.

    ## Observation Space

    `Box(low, high, (24,), float32)`: the half car's six sensor entries at each of the four corners
    (entry by entry, corners in the action's order); `observation_names` lists them.

    ## Rewards

    `MRHalfCar-v0`'s terms plus roll: w_roll·(0.63 m/rad·φ̈/a_ref)² (0.63 m/rad: ISO 2631-1's factor for
    roll on a seat surface); the corner terms are means over the four corners. Default weights heave 1,
    pitch 1, roll 1, sws 55, dtl 31 (the half car's rule: passive's weighted sws and dtl terms each equal
    its comfort terms together, 1.65 per step).

    ## Starting State

    At rest in static equilibrium on the road heights under the four wheels at t = 0. Training roads
    have two wheel paths: the sampler draws the class, speed and bump as `MRHalfCar-v0`'s does, and the
    two paths are that stretch of a two-track ISO 8608 bank whose left and right profiles have an
    isotropic surface's coherence, 1.516 m apart (`vehicles.roads`: `two_track_bank`, `TrackBankRoad`;
    a bump spans both). `config["road"]`: a `Road` or road spec (both paths the same: no roll input), a
    pair of roads (left, right), a `TwoTrackISO8608Road`, or `{"type": "two-track", "road_class": "C",
    "speed": 20, "seed": 1}` (an independent two-track road of that seed).

    ## Episode End

    As `MRHalfCar-v0`: truncation after `episode_duration × control_frequency` steps.

    ## Arguments

    As `MRHalfCar-v0`, with `body` holding FullCarParams' scalar fields (roll inertia, tracks too);
    `render_mode="rgb_array"` draws the left side and, beside it, the car seen from behind.

    ## Version History

    * v0: initial version.
    """

    ENV_ID = "MRFullCar-v0"
    PARAMS = FullCarParams
