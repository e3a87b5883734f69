"""Known answers of monorail_exu.analysis.sperling_expectation (its Monte-Carlo check against
sperling_index is in tests/integration/test_frequency.py)."""
import numpy as np
import pytest

from monorail_exu.analysis.sperling_expectation import _rice_moments, sperling_expectation


def test_sperling_expectation_limits():
    f = np.array([1.0, 5.0])
    # a pure line: W of GB 5599 of that line, whatever the statistic
    for statistic in ("mean", "of_mean"):
        w = sperling_expectation(f, [0.0, 0.0], [1.0, 0.0], statistic=statistic)
        assert w == pytest.approx(0.896 * (100.0**3 * 0.325) ** 0.1, rel=1e-12)
    # Rayleigh: E[A^3] = 1.329 E[A^2]^1.5
    w = sperling_expectation(f, [1.0, 0.0], 0.0, statistic="of_mean")
    assert w == pytest.approx(0.896 * (1.32934 * 100.0**3 * 0.325) ** 0.1, rel=1e-5)
    m3, m6 = _rice_moments(np.array([0.0, 2.0, 3.0]), np.array([1.0, 1.0, 0.0]))
    np.testing.assert_allclose(m3, [1.329340388, 12.64420584, 27.0], rtol=1e-8)
    np.testing.assert_allclose(m6, [6.0, 286.0, 729.0])
    assert sperling_expectation(f, [0.0, 0.0]) == 0.0


def test_bad_line_statistics_are_refused():
    with pytest.raises(ValueError, match="frequency_hz must be > 0"):
        sperling_expectation([0.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="statistic must be"):
        sperling_expectation([1.0], [1.0], statistic="median")


def test_expected_share_of_lines():
    from monorail_exu.analysis.sperling_expectation import sperling_expected_share

    f = np.array([2.0, 5.0, 12.0])
    near = np.array([False, True, False])
    # deterministic lines: nu^3 F(f) / f per line
    nu = np.array([0.2, 0.3, 0.5])
    terms = nu ** 3 * np.array([0.325 * 4 / 2, 0.325 * 25 / 5, 400 / 144 / 12])
    assert sperling_expected_share(f, 0.0, nu, near) == pytest.approx(terms[1] / terms.sum(), rel=1e-12)
    # random lines: E[A^3] = Gamma(5/2) ms^1.5, the Gamma factor cancels
    ms = np.array([0.04, 0.09, 0.25])
    terms = ms ** 1.5 * np.array([0.325 * 4 / 2, 0.325 * 25 / 5, 400 / 144 / 12])
    assert sperling_expected_share(f, ms, 0.0, near) == pytest.approx(terms[1] / terms.sum(), rel=1e-12)
    assert sperling_expected_share(f, 0.0, 0.0, near) == 0.0
