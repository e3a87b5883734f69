"""The model the linear path builds (``build_model(linear_only=True)``, what
``model_for_case(case, v)`` returns) is the time-domain model without its sensors and
pre-step: every matrix the linearization reads is bit-identical to the full model's."""
import numpy as np
import pytest

from monorail_exu.config.case import load_case
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.linearize import channel_matrix, input_matrices, linearize
from monorail_exu.model.solver import SolverSettings, solve
from tests.conftest import CASES

CHANNELS = ["carbody_front_z", "carbody_centre_y", "bogie_rear_z"]

# the builder's optional parts that add sensors of their own
VARIANTS = {
    "reference": {},
    "bending": {"overrides.car_body.bending.enabled": True},
    "reservoir": {"overrides.air_spring.model": "reservoir"},
}


@pytest.mark.parametrize("name", VARIANTS)
def test_linear_only_model_has_the_full_models_matrices(name):
    case = load_case(CASES / "chongqing_oor.yaml", VARIANTS[name])
    lean, full = model_for_case(case, 60.0), model_for_case(case, 60.0, duration_s=0.1)
    assert lean.pre_step is None and lean.sensors == {} and lean.spring_sensors == {}
    assert full.pre_step is not None and set(full.sensors) == set(case.vehicle.sensors)
    a, b = linearize(lean), linearize(full)
    assert a.labels == b.labels
    pairs = [(a.M, b.M), (a.C, b.C), (a.K, b.K), (channel_matrix(lean, CHANNELS), channel_matrix(full, CHANNELS))]
    for radius in (False, True):
        pairs += zip(input_matrices(lean, radius), input_matrices(full, radius))
    for x, y in pairs:
        np.testing.assert_array_equal(x, y)


def test_linear_only_model_is_not_integrated():
    lean = model_for_case(load_case(CASES / "chongqing_oor.yaml"), 60.0)
    with pytest.raises(ValueError, match="linear_only"):
        solve(lean, SolverSettings(), 0.01)
