"""monorail-exu: vehicle dynamics of straddle-type monorails on Exudyn.

Three levels of entry: functions on arrays (:mod:`monorail_exu.analysis`), records and
builders (:func:`load_vehicle`, :func:`build_model`, :func:`solve`, :func:`linearize`),
and orchestrators (:func:`run_case`, :func:`simulate_run`).
"""
__version__ = "0.3.0"

from monorail_exu.analysis import *  # noqa: F401,F403  (sperling_index, amplitude_spectrum, ...)
from monorail_exu.config.case import Case, load_case
from monorail_exu.config.vehicle import Vehicle, load_vehicle
from monorail_exu.errors import CaseError, MeasurementError, SolverError
from monorail_exu.files.measurement import Measurement, read_measurement, write_measurement
from monorail_exu.linear.modes import modes
from monorail_exu.model.builder import build_model
from monorail_exu.model.linearize import linearize
from monorail_exu.model.solver import SolverSettings, solve
from monorail_exu.response import Response
from monorail_exu.simulation.run import CaseResult, RunResult, run_case, simulate_run
