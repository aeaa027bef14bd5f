"""Baselines: the passive car, constant voltages and the classic semi-active laws, by name.

``make_controller(name, **params)`` builds one; ``make_controller(name)`` takes the tuned values of
``configs/baselines.yml`` (written by ``mr-suspension tune-baselines``) when they exist, else the
defaults. Sign conventions are the env's: v_rel = ẋ_B − ẋ_W (the SWS rate, positive in extension),
the damper force f_d > 0 pushes the body down, so a damper dissipates when f_d·v_rel > 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import yaml
from scipy.linalg import solve_continuous_are

from mr_suspension_env.config import default_config
from mr_suspension_env.contract import observation_names
from mr_suspension_env.params import MRDamperParams
from mr_suspension_env.quarter_car import MODELS

from .base import Controller, heaviside
from .config_files import config_file

if TYPE_CHECKING:
    from .policies import TrainedPolicy

BASELINES_FILE = config_file("baselines.yml")


class Passive(Controller):
    """The passive car: viscous damper c = 1080 N·s/m (eq. 29). The env ignores the action."""

    name = "passive"
    damper = "passive"

    def voltage(self, obs):
        return np.zeros(obs.shape[0])


class ConstantVoltage(Controller):
    """A constant command v (the MR damper "passive-on" at any level; presets mr-0V and mr-2V)."""

    name = "constant"
    params = ("voltage",)

    @classmethod
    def defaults(cls):
        return {"voltage": 0.0}

    def voltage(self, obs):
        return np.full(obs.shape[0], self.values["voltage"])


class OnOffLaw(Controller):
    """An on-off law: v = v_on where :meth:`switch` is 1, else v_off."""

    params = ("v_on", "v_off")

    @classmethod
    def defaults(cls):
        return {"v_on": 2.0, "v_off": 0.0}

    def switch(self, obs) -> np.ndarray:
        raise NotImplementedError

    def voltage(self, obs):
        return self.values["v_off"] + (self.values["v_on"] - self.values["v_off"]) * self.switch(obs)


class Skyhook(OnOffLaw):
    """On-off skyhook (Karnopp, Crosby & Harwood 1974): v = v_on if ẋ_B·v_rel > 0 else v_off.

    Emulates a damper to the sky: damp when the damper force can oppose the body velocity.
    Uses v_body and sws_rate.
    """

    name = "skyhook"
    uses = ("v_body", "sws_rate")

    def switch(self, obs):
        return heaviside(self._get(obs, "v_body") * self._get(obs, "sws_rate"))


class ContinuousSkyhook(Controller):
    """Continuous skyhook (e.g. Liu, Waters & Brennan 2005): the damping a skyhook damper needs,
    c_req = c_sky·ẋ_B/v_rel, mapped linearly to voltage: v = gain·ẋ_B/v_rel (clipped to [0, v_max])
    when ẋ_B·v_rel > 0, else v_off. ``gain`` (V) is c_sky over the damper's damping range per volt."""

    name = "skyhook_continuous"
    uses = ("v_body", "sws_rate")
    params = ("gain", "v_off")

    @classmethod
    def defaults(cls):
        return {"gain": 0.5, "v_off": 0.0}

    def voltage(self, obs):
        vb, vr = self._get(obs, "v_body"), self._get(obs, "sws_rate")
        on = vb * vr > 0  # implies v_rel ≠ 0
        ratio = np.divide(np.abs(vb), np.abs(vr), out=np.zeros_like(vb), where=on)
        return np.where(on, np.minimum(self.values["gain"] * ratio, self.v_max), self.values["v_off"])


class Groundhook(OnOffLaw):
    """On-off groundhook (Valášek et al. 1997): v = v_on if −ẋ_W·v_rel > 0 else v_off: a damper from
    the wheel to the ground, for road holding. ẋ_W = v_body − sws_rate."""

    name = "groundhook"
    uses = ("v_body", "sws_rate")

    def switch(self, obs):
        vr = self._get(obs, "sws_rate")
        return heaviside(-(self._get(obs, "v_body") - vr) * vr)


class HybridSkyGround(Controller):
    """Hybrid skyhook–groundhook (Ahmadian & Pare 2000): v = gain·(α·σ_sky + (1 − α)·σ_gnd), with
    σ_sky = |ẋ_B| where ẋ_B·v_rel > 0 (else 0) and σ_gnd = |ẋ_W| where −ẋ_W·v_rel > 0 (else 0);
    α = 1 is skyhook, α = 0 groundhook. ``gain`` in V·s/m."""

    name = "hybrid"
    uses = ("v_body", "sws_rate")
    params = ("alpha", "gain")

    @classmethod
    def defaults(cls):
        return {"alpha": 0.5, "gain": 2.0}

    def voltage(self, obs):
        vb, vr = self._get(obs, "v_body"), self._get(obs, "sws_rate")
        vw = vb - vr
        sky = np.abs(vb) * heaviside(vb * vr)
        gnd = np.abs(vw) * heaviside(-vw * vr)
        a = self.values["alpha"]
        return self.values["gain"] * (a * sky + (1.0 - a) * gnd)


class AccelerationDriven(OnOffLaw):
    """Acceleration-driven damper, ADD (Savaresi et al. 2005): v = v_on if ẍ_B·v_rel > 0 else v_off;
    optimal for comfort in the sense of minimising body acceleration. Uses a_body and sws_rate."""

    name = "add"
    uses = ("a_body", "sws_rate")

    def switch(self, obs):
        return heaviside(self._get(obs, "a_body") * self._get(obs, "sws_rate"))


class MixedSkyhookADD(OnOffLaw):
    """Mixed SH–ADD (Savaresi & Spelta 2007): where ẍ_B² − α²·ẋ_B² ≤ 0 (low frequency) use skyhook's
    switching, else ADD's; α (rad/s) is the crossover frequency. Uses a_body, v_body, sws_rate."""

    name = "sh_add"
    uses = ("a_body", "v_body", "sws_rate")
    params = ("alpha", "v_on", "v_off")

    @classmethod
    def defaults(cls):
        return {"alpha": 2 * np.pi * 2.0, "v_on": 2.0, "v_off": 0.0}

    def switch(self, obs):
        ab, vb, vr = self._get(obs, "a_body"), self._get(obs, "v_body"), self._get(obs, "sws_rate")
        use_sh = ab * ab - (self.values["alpha"] * vb) ** 2 <= 0
        return np.where(use_sh, heaviside(vb * vr), heaviside(ab * vr))


def quarter_car_lqr(
    vehicle: Any, weights: Mapping[str, float], a_ref: float, sws_limit: float, static_load: float, rho: float
) -> np.ndarray:
    """LQR gain K (f_c = −K·x) for the linear quarter car with the damper force as input.

    State x = [x_B − x_W, ẋ_B, x_W − x_r, ẋ_W]; cost ∫ w_acc(ẍ_B/a_ref)² + w_sws(SWS/limit)²
    + w_dtl(k_t(x_W − x_r)/load)² + ρ·(f/load)² dt — the env's reward terms, so the LQR optimises the
    same trade-off (ẍ_B depends on f: a cross term).
    """
    mb, mw, ks, kt = vehicle.body_mass, vehicle.wheel_mass, vehicle.spring_stiffness, vehicle.tire_stiffness
    A = np.array([[0, 1, 0, -1], [-ks / mb, 0, 0, 0], [0, 0, 0, 1], [ks / mw, 0, -kt / mw, 0]], dtype=float)
    B = np.array([[0.0], [-1.0 / mb], [0.0], [1.0 / mw]])
    C = np.array([[-ks / mb, 0.0, 0.0, 0.0]])  # ẍ_B = C·x + D·f
    D = -1.0 / mb
    wa = weights["acc"] / a_ref**2
    Q = wa * C.T @ C + np.diag([weights["sws"] / sws_limit**2, 0.0, weights["dtl"] * (kt / static_load) ** 2, 0.0])
    N = wa * C.T * D
    R = np.array([[wa * D * D + rho / static_load**2]])
    P = solve_continuous_are(A, B, Q, R, s=N)
    return np.linalg.solve(R, B.T @ P + N.T)


class ClippedOptimal(Controller):
    """Clipped-optimal control (Dyke, Spencer, Sain & Carlson 1996): an LQR desired force f_c = −K·x
    from the linear quarter car (weights: the env's reward, see :func:`quarter_car_lqr`), and the
    Heaviside law v = v_on·H((f_c − f_d)·f_d) on the *measured* damper force f_d: raise the voltage
    when the damper force is smaller than desired and of the same sign. Needs the observation options
    ``full_state`` (x_W, x_r) and ``damper_force``."""

    name = "clipped_optimal"
    uses = ("sws", "v_body", "sws_rate", "x_wheel", "x_road", "damper_force")
    observation_config: ClassVar[Mapping[str, Any]] = {"full_state": True, "damper_force": True}
    params = ("v_on", "rho")

    @classmethod
    def defaults(cls):
        return {"v_on": 2.0, "rho": 1e-3}

    def __init__(self, *args, vehicle=None, reward=None, **kw):
        super().__init__(*args, **kw)
        from mr_suspension_env.config import default_config
        from mr_suspension_env.params import VehicleParams

        vehicle = vehicle or VehicleParams()
        rw = reward or default_config()["reward"]
        self.K = quarter_car_lqr(vehicle, rw["weights"], rw["a_ref"], rw["sws_limit"], vehicle.static_tire_load,
                                 self.values["rho"])[0]

    def voltage(self, obs):
        vr = self._get(obs, "sws_rate")
        vb = self._get(obs, "v_body")
        x = np.stack([self._get(obs, "sws"), vb, self._get(obs, "x_wheel") - self._get(obs, "x_road"), vb - vr])
        fc = -(self.K @ x)
        fd = self._get(obs, "damper_force")
        return self.values["v_on"] * heaviside((fc - fd) * fd)


class InverseModel(Controller):
    """Skyhook force tracking through the inverse modified Bouc-Wen model: the desired force
    f_des = c_sky·ẋ_B (skyhook: −c_sky·ẋ_B on the body) is mapped to the voltage whose quasi-static
    post-yield force F(U) = c1/(c0 + c1)·(α·z_max·sgn v_rel + c0·v_rel) + k1·SWS (eqs. 22–27 with
    z = ±z_max and ẏ from eq. 23 without the slow k0 term) is nearest, over U in [0, v_max]. Where
    f_des·v_rel ≤ 0 a damper cannot help, and the law commands the least force. Uses sws, sws_rate, v_body.
    """

    name = "inverse_model"
    uses = ("sws", "sws_rate", "v_body")
    params = ("c_sky",)

    @classmethod
    def defaults(cls):
        return {"c_sky": 2000.0}

    def __init__(self, *args, damper_params=None, grid: int = 81, **kw):
        super().__init__(*args, **kw)
        d = damper_params or MRDamperParams()
        self._u = np.linspace(0.0, self.v_max, grid)
        c0, c1, alpha = d.c0(self._u), d.c1(self._u), d.alpha(self._u)
        self._share = c1 / (c0 + c1)
        self._yield = self._share * alpha * d.z_max
        self._visc = self._share * c0
        self._k1 = d.k1

    def force(self, u_index: np.ndarray, sws: np.ndarray, v_rel: np.ndarray) -> np.ndarray:
        """Quasi-static model force at grid voltages (the law's forward model)."""
        return self._yield[u_index] * np.sign(v_rel) + self._visc[u_index] * v_rel + self._k1 * sws

    def voltage(self, obs):
        sws, vr, vb = self._get(obs, "sws"), self._get(obs, "sws_rate"), self._get(obs, "v_body")
        f_des = self.values["c_sky"] * vb
        f_grid = (self._yield[None, :] * np.sign(vr)[:, None] + self._visc[None, :] * vr[:, None]
                  + self._k1 * sws[:, None])
        target = np.where(f_des * vr > 0, f_des, 0.0)
        return self._u[np.argmin(np.abs(f_grid - target[:, None]), axis=1)]


CONTROLLERS: dict[str, type[Controller]] = {
    c.name: c
    for c in (
        Passive,
        ConstantVoltage,
        Skyhook,
        ContinuousSkyhook,
        Groundhook,
        HybridSkyGround,
        AccelerationDriven,
        MixedSkyhookADD,
        ClippedOptimal,
        InverseModel,
    )
}
PRESETS: dict[str, tuple[str, dict[str, float]]] = {"mr-0V": ("constant", {"voltage": 0.0}),
                                                     "mr-2V": ("constant", {"voltage": 2.0}),
                                                     "mr-max": ("constant", {})}  # at the damper's v_max


def baseline_names() -> list[str]:
    return sorted(set(CONTROLLERS) | set(PRESETS))


def tuning_section(data: Mapping[str, Any], model: str) -> Mapping[str, Any] | None:
    """The part of a loaded ``baselines.yml`` tuned on ``MRQuarterCar-<model>`` (``tuning`` and
    ``controllers``): v0's at the top level, each later model's under its own key (``v1:``)."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    if model == "v0":
        return data if "controllers" in data else None
    section = data.get(model)
    return section if isinstance(section, Mapping) else None


def tuned_values(path: str | Path = BASELINES_FILE, model: str = "v0") -> dict[str, dict[str, float]]:
    """Tuned parameters per controller from ``configs/baselines.yml`` for ``MRQuarterCar-<model>``. A
    missing file or section is an error: the laws would otherwise run untuned without a word
    (``make_controller(name, tuned=False)`` asks for the defaults)."""
    path = Path(path)
    flag = "" if model == "v0" else f" --model {model}"
    if not path.is_file():
        raise FileNotFoundError(f"tuned baseline values {path} not found; write them with "
                                f"`mr-suspension tune-baselines{flag} --out {path}`, or pass tuned=False")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ValueError(f"{path} is not valid YAML: {exc}") from None
    section = tuning_section(data, model)
    if section is None:
        raise ValueError(f"{path} holds no values tuned on MRQuarterCar-{model}; write them with "
                         f"`mr-suspension tune-baselines{flag} --out {path} --force`, or pass tuned=False")
    controllers = section.get("controllers", {})
    if not isinstance(controllers, dict):
        raise ValueError(f"{path}: 'controllers' must map names to parameter dicts")
    out = {}
    for name, entry in controllers.items():
        if name not in CONTROLLERS:
            raise ValueError(f"{path}: unknown controller {name!r}; known: {', '.join(sorted(CONTROLLERS))}")
        out[name] = dict(entry.get("params", {}))
    return out


def make_controller(
    name: str,
    v_max: float = MRDamperParams.v_max,
    observation_names: Sequence[str] | None = None,
    tuned: bool = True,
    model: str = "v0",
    **params: float,
) -> Controller | TrainedPolicy:
    """A baseline by name (see :func:`baseline_names`), or a trained agent by its run folder (e.g.
    ``"models/best_MRQuarterCar-v0"``; see :func:`agents.policies.load_trained`). Parameters: explicit
    ``params`` first, then the values in configs/baselines.yml tuned on ``MRQuarterCar-<model>``
    (``tuned=True``), then the law's defaults."""
    if name not in PRESETS and name not in CONTROLLERS and Path(name).is_dir():
        if params:
            raise ValueError(f"{name}: a trained agent takes no law parameters (got {', '.join(params)})")
        from .policies import load_trained  # policies imports this module

        return load_trained(name)
    if name in PRESETS:
        preset_name = name
        name, preset = PRESETS[name]
        params = {**preset, **({"voltage": v_max} if preset_name == "mr-max" else {}), **params}
    elif name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(baseline_names())}")
    cls = CONTROLLERS[name]
    # the file is read only for what the call leaves open (the passive car and mr-0V fix everything)
    open_params = set(cls.defaults()) - set(params)
    values = {**(tuned_values(model=model).get(name, {}) if tuned and open_params else {}), **params}
    if observation_names is None:
        observation_names = observation_names_for(cls)
    return cls(v_max=v_max, observation_names=observation_names, **values)


def observation_names_for(cls: type[Controller]) -> tuple[str, ...]:
    """The env's observation names under the controller's ``observation_config`` (``contract``)."""
    return observation_names({**default_config()["observation"], **cls.observation_config})


def env_config_for(controller: Controller, base: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The env config (over ``base``) that gives this controller its damper and observations."""
    cfg = dict(base or {})
    cfg["damper"] = controller.damper
    obs = dict(cfg.get("observation", {}))
    obs.update(controller.observation_config)
    cfg["observation"] = obs
    return cfg
