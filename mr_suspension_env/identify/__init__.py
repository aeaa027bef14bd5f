"""Identification: fit the damper models to measured (t, x, ẋ, F) records.

Each model is simulated on the measured motion and the force error minimised with
``scipy.optimize.least_squares``.

Models: the stateless ones (Bingham, Herschel-Bulkley, hysteretic Bingham ± mass) and the Bouc-Wen
family (Bouc-Wen ± mass, with variable damping, modified Bouc-Wen ± mass), whose z follows the measured
stroke through the kernel's exact n = 2 Riccati map (the form of the paper's Table 1 fit), or for a
free n through the same map integrated numerically; A is held at 1 (it only rescales z against α).
Positive parameters are fitted in log space, f0 in units of the RMS force; a few seeded starts and
optionally a differential-evolution one; records weighted so each counts by its NRMSE.
NRMSE = RMS(F_model − F_measured) / RMS(F_measured).

Modules: ``records`` (loading), ``along_record`` (a model driven by a record), ``fitting``, ``report``,
``saved`` (a fit on disk and predictions from it).
"""

from .along_record import BOUC_WEN_Z, FITTABLE, FIXED, MODIFIED, SIGNED, STATELESS, model_force, nrmse
from .fitting import CURRENT_PARAMS, CurrentFit, FitResult, fit, fit_current_dependent
from .records import DATA_DIR, FORCE_UNITS, UNITS, Record, load_csv, load_sine_test, shipped_records
from .report import plot_fit, rank_models, write_ranking
from .saved import MEASURED_FIT, Prediction, SavedFit, fit_to_json, load_fit, mr_damper_params, predict

__all__ = [
           "BOUC_WEN_Z",
           "CURRENT_PARAMS",
           "DATA_DIR",
           "FITTABLE",
           "FIXED",
           "FORCE_UNITS",
           "MEASURED_FIT",
           "MODIFIED",
           "SIGNED",
           "STATELESS",
           "UNITS",
           "CurrentFit",
           "FitResult",
           "Prediction",
           "Record",
           "SavedFit",
           "fit",
           "fit_current_dependent",
           "fit_to_json",
           "load_csv",
           "load_fit",
           "load_sine_test",
           "model_force",
           "mr_damper_params",
           "nrmse",
           "plot_fit",
           "predict",
           "rank_models",
           "shipped_records",
           "write_ranking",
]
