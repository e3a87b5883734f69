"""The tyre element's analytic Jacobians against central finite differences of its exact forces."""
import numpy as np
import pytest

from monorail_exu.config.case import load_case
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.linearize import linearize
from monorail_exu.model.tyres import RollingTyreSet
from tests import tyre_differences
from tests.conftest import CASES

RELAXATION = {f"overrides.{k}_tyre.relaxation_length": s for k, s in (("driving", 0.4), ("guide", 0.3),
                                                                      ("stabilizing", 0.2))}
VARIANTS = {
    "reference": {},
    "method_2": {"wheels.method": "radius_deviation"},
    "relaxation": RELAXATION,
    "reservoir": {"overrides.air_spring.model": "reservoir"},
    "worn_tyre": {"wheels.radius_offset_mm": {"driving_front_1_left": -8.0}},
    "radius_gain": {"overrides.driving_tyre.effective_radius_gain": 0.6, **RELAXATION},
}
TOLERANCE = 1e-6   # relative to the matrix's largest entry; measured 4e-8 at most


def relative_error(analytic, reference):
    return np.abs(analytic - reference).max() / np.abs(reference).max()


@pytest.mark.parametrize("name", VARIANTS)
def test_jacobians_equal_finite_differences(name):
    tyres = model_for_case(load_case(CASES / "chongqing_oor.yaml", VARIANTS[name]), 60.0).tyres
    analytic = [*tyres.linearization(), *tyres.input_matrices(), *tyres.input_matrices(radius=True)]
    reference = [*tyre_differences.stiffness_damping(tyres), *tyre_differences.input_matrices(tyres),
                 *tyre_differences.input_matrices(tyres, radius=True)]
    for label, a, r in zip(("K", "C", "B", "Bd", "B_radius", "Bd_radius"), analytic, reference):
        assert relative_error(a, r) < TOLERANCE, (name, label, relative_error(a, r))


def test_system_matrices_with_reservoir_equal_those_from_finite_differences(monkeypatch):
    case = load_case(CASES / "chongqing_oor.yaml", VARIANTS["reservoir"])
    analytic = linearize(model_for_case(case, 60.0))
    monkeypatch.setattr(RollingTyreSet, "linearization", tyre_differences.stiffness_damping)
    reference = linearize(model_for_case(case, 60.0))
    for a, r in ((analytic.K, reference.K), (analytic.C, reference.C), (analytic.M, reference.M)):
        assert relative_error(a, r) < TOLERANCE
