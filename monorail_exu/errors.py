"""Exceptions of monorail-exu, named after the domain.

Every exception of the toolkit is a :class:`MonorailError` and carries a message
that names the file and the key path (or line and column) it concerns, so that the
command line can print it as one line. Each also derives from the built-in
exception a caller would expect (``ValueError`` for bad input, ``OSError`` for a
folder that cannot be written, ``RuntimeError`` for a failed integration).
"""


class MonorailError(Exception):
    """Base of every error the toolkit raises on purpose."""


class CaseError(MonorailError, ValueError):
    """A case, study or vehicle file is invalid (unknown key, wrong type, bad value)."""


class MeasurementError(MonorailError, ValueError):
    """A measured data set violates the monorail-measurement/1 format."""


class UsageError(MonorailError, ValueError):
    """A command-line flag or argument is invalid (unknown name, bad value, bad combination)."""


class OutputError(MonorailError, OSError):
    """An output folder or file cannot be written (a path through a file, no permission)."""


class SolverError(MonorailError, RuntimeError):
    """The time integration did not converge or the model could not be solved."""
