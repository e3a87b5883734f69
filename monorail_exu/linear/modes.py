"""Modes of a case's vehicle at one speed (the ``modes`` command)."""
from __future__ import annotations

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.inputs.excitation import tabulate_inputs
from monorail_exu.model.builder import build_model
from monorail_exu.model.linearize import LinearModel, Mode, linearize, modes


def static_model(case: Case, speed_kmh: float):
    """The case's vehicle built at one speed without excitation (static equilibrium)."""
    from monorail_exu.simulation.run import case_tyres

    step = case.solver.step_s
    time = np.arange(3) * step
    tyres = case_tyres(case)
    inputs = tabulate_inputs(tyres, speed_kmh / 3.6, time, step)
    return build_model(case.vehicle, speed_kmh, inputs, record_forces=False, tyre_specs=tyres)


def case_linear_model(case: Case, speed_kmh: float) -> LinearModel:
    """Linear model (M, C, K) of the case's vehicle at one speed."""
    return linearize(static_model(case, speed_kmh))


def case_modes(case: Case, speed_kmh: float) -> list[Mode]:
    """Modes of the case's vehicle at one speed, lowest first."""
    return modes(case_linear_model(case, speed_kmh))
