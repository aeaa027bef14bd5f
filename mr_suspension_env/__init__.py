"""mr-suspension-env: a quarter car with a magneto-rheological damper, as physics and as a benchmark."""

from .params import GRAVITY, MRDamperParams, PassiveDamperParams, VehicleParams
from .quarter_car import QuarterCar
from .roads import HarmonicRoad, ISO8608Road, Road, StepRoad, make_road
from .simulate import SimulationDiverged, SimulationResult, simulate

__version__ = "0.1.0"

__all__ = [
    "GRAVITY",
    "HarmonicRoad",
    "ISO8608Road",
    "MRDamperParams",
    "PassiveDamperParams",
    "QuarterCar",
    "Road",
    "SimulationDiverged",
    "SimulationResult",
    "StepRoad",
    "VehicleParams",
    "make_road",
    "simulate",
]
