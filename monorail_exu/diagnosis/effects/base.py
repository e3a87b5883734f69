"""The record of one catalogue effect and the checks its parameters share.

An :class:`Effect` holds what the toolkit knows of one unmodelled effect: the
parameters a synthetic field test takes (names with units, defaults), the parameters
``diagnosis.json`` reports (``docs/diagnosis-output.md``, the contract), how it changes
a :class:`~monorail_exu.config.case.Case` (dotted-key changes, one function used by
``synth``, the fitters and the time-domain confirmation) and its fitter.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from monorail_exu.errors import CaseError

#: Marks a parameter without a default.
REQUIRED = object()


@dataclass(frozen=True)
class Parameter:
    """One input parameter of an effect.

    Attributes
    ----------
    name : str
        Its key (the unit in the name, as in ``docs/diagnosis-output.md``).
    default : object
        Its default; :data:`REQUIRED` for none, None for "left to the vehicle".
    help : str
        One phrase for the command line (unit and default).
    """

    name: str
    default: Any
    help: str


@dataclass(frozen=True)
class Effect:
    """One effect of the catalogue.

    Attributes
    ----------
    name : str
        ``wheel_oor``, ``beam_span``, ...
    parameters : tuple of Parameter
        What a synthetic field test with this effect takes.
    reported : tuple of str
        The parameters ``diagnosis.json`` reports for it (the output contract); what
        a fit finds beyond them goes to the top-level ``details``.
    fit : callable
        ``Context -> Fit``: the effect fitted on the FIT records.
    check : callable
        ``(effect name, parameters with defaults) -> parameters``: validated and
        normalised; raises :class:`~monorail_exu.errors.CaseError` naming the flag.
    """

    name: str
    parameters: tuple[Parameter, ...]
    reported: tuple[str, ...]
    fit: Callable
    check: Callable

    def with_defaults(self, given: dict | None) -> dict:
        """The given parameters (None values count as not given) checked and completed
        with the defaults; one-line CaseError naming the flag otherwise."""
        given = {k: v for k, v in (given or {}).items() if v is not None}
        names = [q.name for q in self.parameters]
        for key in given:
            if key not in names:
                known = ", ".join(flag(k) for k in names) or "none"
                raise CaseError(f"--effect {self.name}: {flag(key)} does not apply (its parameters: {known})")
        p = {}
        for q in self.parameters:
            if q.name in given:
                p[q.name] = given[q.name]
            elif q.default is REQUIRED:
                raise CaseError(f"--effect {self.name}: {flag(q.name)} is required")
            elif q.default is not None:
                p[q.name] = q.default
        return self.check(self.name, p)


def flag(name: str) -> str:
    """The command-line flag of a parameter: ``eccentricity_mm`` -> ``--eccentricity-mm``."""
    return "--" + name.replace("_", "-")


def is_finite_number(value) -> bool:
    """A finite int or float (not a bool)."""
    return (not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, float, np.integer, np.floating))
            and math.isfinite(float(value)))


def number(effect: str, name: str, value) -> float:
    """An effect parameter as a float; CaseError naming the effect and the flag."""
    if not is_finite_number(value):
        raise CaseError(f"--effect {effect}: {flag(name)} must be a finite number (got {value!r})")
    return float(value)


def positive(effect: str, p: dict, name: str) -> None:
    """``p[name]`` as a float > 0, in place; CaseError naming the flag otherwise."""
    p[name] = number(effect, name, p[name])
    if not p[name] > 0:
        raise CaseError(f"--effect {effect}: {flag(name)} must be > 0 (got {p[name]:g})")


def no_check(effect: str, p: dict) -> dict:
    """Parameters of an effect without any (``none``)."""
    return p
