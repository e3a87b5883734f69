"""Same seed, same run, bit for bit; another seed, another track."""
import numpy as np

from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short


def test_same_seed_bit_identical_other_seed_differs():
    case = load_case(CASES / "chongqing_baseline.yaml", short())
    a = simulate_run(case, 60.0).response
    b = simulate_run(case, 60.0).response
    c = simulate_run(case.with_overrides({"track.seed": 2}), 60.0).response
    for name in a.channels:
        assert np.array_equal(a[name], b[name]), name
    assert not np.allclose(a["carbody_front_z"], c["carbody_front_z"])
