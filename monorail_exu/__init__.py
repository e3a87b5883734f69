"""monorail-exu: vehicle dynamics of straddle-type monorails on Exudyn.

Three levels of entry: functions on arrays (:mod:`monorail_exu.analysis`), records and
builders (:func:`load_vehicle`, :func:`build_model`, :func:`solve`, :func:`linearize`),
and orchestrators (:func:`run_case`, :func:`simulate_run`).
"""
__version__ = "0.1.0"

from .analysis import *  # noqa: F401,F403  (sperling_index, amplitude_spectrum, ...)
from .case import Case, load_case
from .errors import CaseError, MeasurementError, SolverError
from .linear import linearize, modes
from .measurement import Measurement, read_measurement, write_measurement
from .model import build_model
from .response import Response
from .run import CaseResult, RunResult, run_case, simulate_run
from .solve import SolverSettings, solve
from .vehicle import Vehicle, load_vehicle
