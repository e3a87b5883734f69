"""monorail-exu: vehicle dynamics of straddle-type monorails on Exudyn.

Entry for notebooks: :func:`run`, :func:`study` and :func:`diagnose` (``import monorail_exu as mx``;
``mx.run("case.yaml", speeds=[60])``), returning results that summarise themselves and give
tables (``to_dataframe()``) and figures (``plot_*``). Below them three levels: functions on
arrays (:mod:`monorail_exu.analysis`), records and builders (:func:`load_vehicle`,
:func:`build_model`, :func:`solve`, :func:`linearize`), and orchestrators (:func:`run_case`,
:func:`simulate_run`).

Every name is imported on first use (PEP 562), so ``import monorail_exu`` loads neither
Exudyn, numba, scipy nor matplotlib.
"""
from __future__ import annotations

import importlib

__version__ = "0.3.0"

#: Public name -> module that defines it (imported on first access).
_LAZY = {
    "run": "monorail_exu.api", "study": "monorail_exu.api", "monitor": "monorail_exu.api",
    "MonitorResult": "monorail_exu.monitoring.run", "synthesize_fleet": "monorail_exu.monitoring.synth_fleet",
    "RunResults": "monorail_exu.api", "StudyResults": "monorail_exu.api",
    "diagnose": "monorail_exu.api_diagnose", "DiagnosisResults": "monorail_exu.api_diagnose",
    "Case": "monorail_exu.config.case", "load_case": "monorail_exu.config.case",
    "Vehicle": "monorail_exu.config.vehicle", "load_vehicle": "monorail_exu.config.vehicle",
    "CaseError": "monorail_exu.errors", "MeasurementError": "monorail_exu.errors",
    "SolverError": "monorail_exu.errors", "MonorailError": "monorail_exu.errors",
    "Measurement": "monorail_exu.files.measurement", "read_measurement": "monorail_exu.files.measurement",
    "write_measurement": "monorail_exu.files.measurement",
    "provenance": "monorail_exu.files.provenance",
    "modes": "monorail_exu.linear.modes",
    "build_model": "monorail_exu.model.builder",
    "linearize": "monorail_exu.model.linearize",
    "SolverSettings": "monorail_exu.model.solver", "solve": "monorail_exu.model.solver",
    "Response": "monorail_exu.response",
    "CaseResult": "monorail_exu.simulation.run", "RunResult": "monorail_exu.simulation.run",
    "run_case": "monorail_exu.simulation.run", "simulate_run": "monorail_exu.simulation.run",
}
#: The array functions of :mod:`monorail_exu.analysis` (``sperling_index``, ...) are re-exported too.
_ANALYSIS = "monorail_exu.analysis"
__all__ = ["__version__", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
    elif not name.startswith("_") and name in getattr(importlib.import_module(_ANALYSIS), "__all__", ()):
        value = getattr(importlib.import_module(_ANALYSIS), name)
    else:
        raise AttributeError(f"module 'monorail_exu' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | set(importlib.import_module(_ANALYSIS).__all__))
