"""The picket-fence bias of GB 5599's W at a line between DFT lines, against the Dirichlet
kernel's closed form."""
import numpy as np
import pytest

from monorail_exu.analysis.sperling import sperling_weight_function
from monorail_exu.paper.picket_fence import pure_line_bias


def dirichlet_bias(f0: float, segment_s: float, fs: float) -> float:
    """W of a unit sine at f0 over W on the nearest line: a rectangular window of n samples
    gives line k the peak amplitude |sin(pi d) / (n sin(pi d / n))|, d = f0 T - k, and
    W = 0.896 (sum A_k^3 F(f_k) / f_k)^(1/10)."""
    n = int(round(segment_s * fs))
    k = np.arange(1, int(40 * segment_s) + 1)
    f_k = k / segment_s

    def total(f):
        d = f * segment_s - k
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.where(np.abs(d) < 1e-12, 1.0, np.abs(np.sin(np.pi * d) / (n * np.sin(np.pi * d / n))))
        return np.sum(a ** 3 * sperling_weight_function(f_k, "vertical"))

    return (total(f0) / total(round(f0 * segment_s) / segment_s)) ** 0.1 - 1


@pytest.mark.parametrize("f0, segment_s", [(5.9, 5.0), (3.7354, 5.0), (4.6693, 20.0), (6.537, 5.0)])
def test_pure_line_bias_is_the_dirichlet_kernels(f0, segment_s):
    expected = dirichlet_bias(f0, segment_s, 200.0)
    assert pure_line_bias(f0, segment_s, 200.0) == pytest.approx(expected, abs=2e-3)


def test_half_a_bin_loses_about_six_percent():
    assert -0.065 < pure_line_bias(5.9, 5.0) < -0.055
    assert abs(pure_line_bias(5.6, 5.0)) < 1e-9
