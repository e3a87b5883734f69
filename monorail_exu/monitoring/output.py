"""The monitor's files: ``monitor.json``, ``fleet.csv``, ``plots/`` and ``report.md``.

Each file is written atomically (a temporary file, then a rename), so a reader never
sees half a file; ``monitor.json`` holds no wall times or absolute paths of the
machine, so two runs over the same recordings write the same bytes.
"""
from __future__ import annotations

from pathlib import Path

from monorail_exu.files.atomic import atomic_write_text
from monorail_exu.files.plain import json_text

FLEET_COLUMNS = ("train", "car", "bogie", "state", "eccentricity_mm", "trend_mm_per_30d", "alarm_expected",
                 "recordings", "last_recorded_at")


def fleet_rows(document: dict) -> list[dict]:
    """One row per wheel set with the columns of ``fleet.csv``."""
    rows = []
    for w in document["wheels"]:
        row = {k: w.get(k) for k in FLEET_COLUMNS[:-1]}
        row["last_recorded_at"] = w["history"][-1]["recorded_at"] if w["history"] else None
        rows.append(row)
    return rows


def _cell(v) -> str:
    if v is None:
        return ""
    text = str(v)
    return f'"{text}"' if any(c in text for c in ',"\n') else text


def fleet_csv(document: dict) -> str:
    """``fleet.csv``'s text (empty cells for None)."""
    lines = [",".join(FLEET_COLUMNS)]
    for row in fleet_rows(document):
        lines.append(",".join(_cell(row[c]) for c in FLEET_COLUMNS))
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, document: dict) -> list[Path]:
    """Write ``monitor.json``, ``fleet.csv``, the plots and ``report.md``; return the paths."""
    from monorail_exu.monitoring.plots import write_plots
    from monorail_exu.monitoring.report import report_text

    out.mkdir(parents=True, exist_ok=True)
    paths = [atomic_write_text(out / "monitor.json", json_text(document) + "\n"),
             atomic_write_text(out / "fleet.csv", fleet_csv(document)),
             atomic_write_text(out / "report.md", report_text(document))]
    paths += write_plots(out / "plots", document)
    return paths
