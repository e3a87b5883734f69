"""Default thresholds of the fleet monitor: where the car body's vertical Sperling index reaches
the GB 5599 grade limits 2.5 and 2.75 (linear model of chongqing-l2, worst service speed)."""
from __future__ import annotations

import pytest

from monorail_exu.analysis.sperling import sperling_grade
from monorail_exu.monitoring.thresholds import ALARM_SPERLING, WATCH_SPERLING, derive_thresholds, worst_sperling

pytestmark = pytest.mark.slow


def test_thresholds_sit_on_the_grade_limits():
    th = derive_thresholds("chongqing-l2")
    assert 0 < th["watch_mm"] < th["alarm_mm"] < 29.6            # below the tyre's static deflection
    assert "2.5" in th["basis"] and "2.75" in th["basis"]
    # round tyres ride 'excellent'; the grade changes exactly at the thresholds (either bogie worse)
    w0 = max(worst_sperling("chongqing-l2", b, 0.0)[0] for b in ("front", "rear"))
    assert sperling_grade(w0) == "excellent"
    for e, limit in ((th["watch_mm"], WATCH_SPERLING), (th["alarm_mm"], ALARM_SPERLING)):
        above = max(worst_sperling("chongqing-l2", b, e + 0.01)[0] for b in ("front", "rear"))
        below = max(worst_sperling("chongqing-l2", b, e - 0.02)[0] for b in ("front", "rear"))
        assert below < limit <= above, (e, below, above)
    # the known answer of the module docstring: 1 mm on a bogie is beyond 'excellent' at 60 km/h
    assert th["watch_mm"] < 1.0
