"""Per wheel set (train, car, bogie): its history, robust trend, state and expected alarm date.

- Trend: the Theil-Sen line of ``eccentricity_mm`` over time (the median of the slopes
  of every pair of recordings, the intercept the median of ``e - slope t``; P. K. Sen,
  J. Am. Stat. Assoc. 63, 1968): a third of the recordings can be far off without moving
  it. ``trend_mm_per_30d`` is its slope times 30 days; None with fewer than two recordings
  or all of them at one time.
- Level: the trend line's value at the latest recording (with at least
  :data:`MIN_FOR_LINE` recordings), else the median of the recordings.
- State (the rule of ``docs/monitoring.md``): ``alarm`` when the level is at least
  ``alarm_mm``, ``watch`` when it is at least ``watch_mm``, else ``ok``. A single
  recording above a threshold among lower ones moves the Theil-Sen line little, so it
  does not change the state; a steady rise does as soon as the line crosses.
- ``alarm_expected``: the calendar date (in the latest recording's time zone) at which
  the trend line reaches ``alarm_mm``; None where the trend does not grow or the level is
  already at or past it.
"""
from __future__ import annotations

import datetime as _dt

import numpy as np

from monorail_exu.monitoring.discover import parse_time

#: Recordings from which the level is the trend line's value rather than their median.
MIN_FOR_LINE = 3
DAY_S = 86400.0


def theil_sen(t_days: np.ndarray, e: np.ndarray) -> tuple[float, float] | None:
    """``(slope per day, intercept)`` of the Theil-Sen line; None without two distinct times.

    Known answer: points on ``e = 0.1 + 0.02 t`` give ``(0.02, 0.1)`` whatever one
    outlier among five.
    """
    t = np.asarray(t_days, dtype=float)
    e = np.asarray(e, dtype=float)
    i, j = np.triu_indices(t.size, 1)
    dt = t[j] - t[i]
    ok = dt > 0
    if not ok.any():
        return None
    slope = float(np.median((e[j] - e[i])[ok] / dt[ok]))
    return slope, float(np.median(e - slope * t))


def state_of(level: float, watch_mm: float, alarm_mm: float) -> str:
    """``alarm``, ``watch`` or ``ok`` for a level (mm)."""
    if level >= alarm_mm:
        return "alarm"
    if level >= watch_mm:
        return "watch"
    return "ok"


def summarise(history: list[dict], watch_mm: float, alarm_mm: float) -> dict:
    """State, latest eccentricity, trend and expected alarm date of one wheel set.

    Parameters
    ----------
    history : list of dict
        Entries of ``monitor.json`` in time order (``recorded_at``, ``eccentricity_mm``
        None where not estimated).
    watch_mm, alarm_mm : float
        Thresholds, mm.

    Returns
    -------
    dict
        ``state``, ``eccentricity_mm``, ``trend_mm_per_30d``, ``alarm_expected``
        (``YYYY-MM-DD`` or None), ``level_mm``.
    """
    valid = [h for h in history if h.get("eccentricity_mm") is not None]
    if not valid:
        return {"state": "ok", "eccentricity_mm": None, "trend_mm_per_30d": None, "alarm_expected": None,
                "level_mm": None}
    times = [parse_time(h["recorded_at"]) for h in valid]
    t0 = times[0]
    t = np.array([(x - t0).total_seconds() / DAY_S for x in times])
    e = np.array([float(h["eccentricity_mm"]) for h in valid])
    line = theil_sen(t, e) if len(valid) >= 2 else None
    if line is not None and len(valid) >= MIN_FOR_LINE:
        level = line[0] * t[-1] + line[1]
    else:
        level = float(np.median(e))
    trend = None if line is None else round(30.0 * line[0], 4)
    expected = None
    if line is not None and line[0] > 0 and level < alarm_mm:
        days = (alarm_mm - level) / line[0]
        when = times[-1] + _dt.timedelta(days=float(days))
        expected = when.date().isoformat()
    return {"state": state_of(level, watch_mm, alarm_mm), "eccentricity_mm": round(float(e[-1]), 4),
            "trend_mm_per_30d": trend, "alarm_expected": expected, "level_mm": round(float(level), 4)}
