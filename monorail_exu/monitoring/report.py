"""The fleet report (``report.md``): what a maintenance engineer reads first.

In order: the wheel sets in alarm (worst first), those in watch (the soonest expected
alarm first), the wheel sets whose alarm is expected within :data:`HORIZON_DAYS` days
although they are still ``ok``, recordings that gave no number, and what was skipped.
"""
from __future__ import annotations

import datetime as _dt

#: Days ahead the report looks for expected alarms.
HORIZON_DAYS = 60


def _name(w: dict) -> str:
    return f"train {w['train']}, car {w['car']}, {w['bogie']} bogie"


def _num(x, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _line(w: dict) -> str:
    return (f"- **{_name(w)}**: {_num(w['eccentricity_mm'])} mm (latest), trend "
            f"{_num(w['trend_mm_per_30d'], '+.2f')} mm per 30 days, alarm expected {w['alarm_expected'] or '-'}, "
            f"{w['recordings']} recordings, last {w['history'][-1]['recorded_at']}")


def report_text(document: dict) -> str:
    """The report's Markdown text from ``monitor.json``'s document."""
    th = document["thresholds"]
    wheels = document["wheels"]
    alarm = sorted([w for w in wheels if w["state"] == "alarm"], key=lambda w: -(w["level_mm"] or 0))
    watch = sorted([w for w in wheels if w["state"] == "watch"], key=lambda w: w["alarm_expected"] or "9999")
    latest = max((h["recorded_at"][:10] for w in wheels for h in w["history"]), default=None)
    soon = []
    if latest:
        limit = (_dt.date.fromisoformat(latest) + _dt.timedelta(days=HORIZON_DAYS)).isoformat()
        soon = sorted([w for w in wheels if w["state"] == "ok" and w["alarm_expected"]
                       and w["alarm_expected"] <= limit], key=lambda w: w["alarm_expected"])
    lines = [f"# Fleet report: {document['fleet']}", "",
             f"{len(wheels)} wheel sets; {len(alarm)} in alarm, {len(watch)} in watch. Thresholds: watch "
             f"{th['watch_mm']:g} mm, alarm {th['alarm_mm']:g} mm (order-1 runout of a bogie's driving tyres, "
             f"in-phase equivalent).", "", "## In alarm: to be trued", ""]
    lines += [_line(w) for w in alarm] or ["None."]
    lines += ["", "## In watch: next in line", ""]
    lines += [_line(w) for w in watch] or ["None."]
    lines += ["", f"## Still ok, alarm expected within {HORIZON_DAYS} days of the latest recording", ""]
    lines += [_line(w) for w in soon] or ["None."]
    blind = [(w, h) for w in wheels for h in w["history"] if h["eccentricity_mm"] is None]
    lines += ["", "## Recordings without a number", ""]
    lines += [f"- {_name(w)}, {h['path']}: {h.get('note', '')}" for w, h in blind] or ["None."]
    lines += ["", "## Skipped", ""]
    lines += [f"- {s['path']}: {s['reason']}" for s in document["skipped"]] or ["None."]
    lines += ["", f"Basis of the thresholds: {th['basis']}.", ""]
    return "\n".join(lines)
