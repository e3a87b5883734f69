"""Exceptions of monorail-exu, named after the domain.

Every exception carries a message that names the file and the key path (or line
and column) it concerns, so that the command line can print it as one line.
"""


class CaseError(ValueError):
    """A case, study or vehicle file is invalid (unknown key, wrong type, bad value)."""


class MeasurementError(ValueError):
    """A measured data set violates the monorail-measurement/1 format."""


class SolverError(RuntimeError):
    """The time integration did not converge or the model could not be solved."""
