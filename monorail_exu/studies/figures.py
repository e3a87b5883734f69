"""A study's own figures (the study file's ``figures:`` key), beside its sensitivity plots.

``curve_tyre_forces`` (a time-mode study on curved routes): ``plots/curve_tyre_forces.png``, the
mean steady force per tyre of the outer and inner guide and stabilizing tyres against speed, one
colour per curve, and below it the least-loaded single tyre of the group that unloads first, with
a star where the first side tyre unloads; and ``plots/curve_unload_speeds.csv``, per curve its
radius, superelevation, balance speed, ``unload_speed_kmh``, ``unloading_tyre``, ``status`` and
``note`` (:func:`monorail_exu.analysis.unloading.unload_speed`).

``guideway_speed`` (a time-mode study with variants on a flexible guideway): the dynamic
amplification, deck accelerations and ride against speed, rigid and flexible side by side
(:mod:`monorail_exu.studies.guideway_figure`).

The functions take the rows of :class:`monorail_exu.studies.run.StudyResult` (the task metrics
with their ``curve.<key>`` columns) and build figures without pyplot.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path

from matplotlib import colormaps
from matplotlib.figure import Figure

from monorail_exu.analysis.unloading import Unloading, balance_speed_kmh, unload_speed
from monorail_exu.files.atomic import save_figure
from monorail_exu.files.tables import write_rows

log = logging.getLogger(__name__)

#: The groups of side tyres: (kind, face).
GROUPS = tuple((kind, face) for kind in ("guide", "stabilizing") for face in ("outer", "inner"))
#: Columns of ``curve_unload_speeds.csv``.
UNLOAD_COLUMNS = ("radius_m", "superelevation", "balance_speed_kmh", "unload_speed_kmh", "unloading_tyre",
                  "status", "note")


def _number(value) -> float | None:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def curves_of(rows: Sequence[dict]) -> dict[tuple[float, float], list[dict]]:
    """The rows of each curve, (radius m, superelevation) -> rows sorted by speed; rows that failed or
    never reached a steady curve are left out."""
    out: dict[tuple[float, float], list[dict]] = {}
    for row in rows:
        radius, e = _number(row.get("curve.radius_m")), _number(row.get("curve.superelevation"))
        if row.get("error") or radius is None or e is None or _number(row.get("speed_kmh")) is None:
            continue
        out.setdefault((radius, e), []).append(row)
    return {key: sorted(group, key=lambda r: float(r["speed_kmh"])) for key, group in sorted(out.items())}


def _least(rows: list[dict], kind: str, face: str) -> tuple[list[float], list[float], list[bool], list[str]]:
    """Speeds, the least-loaded tyre's mean steady force, whether it kept contact, its name."""
    speeds, forces, loaded, tyres = [], [], [], []
    for row in rows:
        key = f"curve.least_{kind}_tyre_force_{face}"
        force, lowest = _number(row.get(f"{key}_n")), _number(row.get(f"{key}_min_n"))
        if force is not None:
            speeds.append(float(row["speed_kmh"]))
            forces.append(force)
            loaded.append(force > 0 and (lowest is None or lowest > 0))
            tyres.append(str(row.get(f"{key}_tyre", "")))
    return speeds, forces, loaded, tyres


def first_unloading(rows: list[dict]) -> tuple[Unloading, tuple[str, str], str]:
    """The first side tyre to unload on one curve: its :class:`Unloading`, its group (kind, face) and
    its name (at the last speed it was loaded; where none unloads, the least-loaded tyre at the
    highest speed)."""
    def rank(item):
        unloading = item[0]
        if unloading.status == "at_lowest":
            return -math.inf
        return math.inf if unloading.status == "never" else unloading.speed_kmh

    found = []
    for kind, face in GROUPS:
        speeds, forces, kept, tyres = _least(rows, kind, face)
        if not speeds:
            continue
        unloading = unload_speed(speeds, forces, kept)
        loaded = [i for i, k in enumerate(kept) if k]
        at = 0 if not loaded or unloading.status == "at_lowest" else loaded[-1]
        found.append((unloading, (kind, face), tyres[at], min(forces)))
    if not found:
        raise ValueError("no rows with the least-loaded side tyres of a steady curve")
    unloading, group, tyre, _ = min(found, key=lambda item: (rank(item), item[3]))
    return unloading, group, tyre


def curve_unload_speeds(rows: Sequence[dict]) -> list[dict]:
    """The rows of ``curve_unload_speeds.csv``: one per curve (see the module docstring)."""
    out = []
    for (radius, e), group in curves_of(rows).items():
        unloading, _, tyre = first_unloading(group)
        out.append({"radius_m": radius, "superelevation": e, "balance_speed_kmh": balance_speed_kmh(radius, e),
                    "unload_speed_kmh": unloading.speed_kmh, "unloading_tyre": tyre, "status": unloading.status,
                    "note": unloading.note})
    return out


def plot_curve_tyre_forces(rows: Sequence[dict]) -> Figure:
    """The side tyres' mean steady forces against speed, per curve (see the module docstring)."""
    fig = Figure(figsize=(7.5, 9.5), layout="constrained")
    ax_guide, ax_stab, ax_least = fig.subplots(3, 1, sharex=True)
    curves = curves_of(rows)
    for n, ((radius, e), group) in enumerate(curves.items()):
        colour = colormaps["viridis"](0.9 * n / max(1, len(curves) - 1))
        label = f"R = {radius:g} m, e = {e:.3g}"
        speeds = [float(r["speed_kmh"]) for r in group]
        for ax, kind in ((ax_guide, "guide"), (ax_stab, "stabilizing")):
            for face, style in (("outer", "-"), ("inner", "--")):
                force = [_number(r.get(f"curve.{kind}_tyre_force_{face}_n")) for r in group]
                ax.plot(speeds, [math.nan if f is None else f / 1e3 for f in force], style, color=colour,
                        marker="o", markersize=3, label=f"{label}, {face}" if kind == "guide" else None)
        unloading, (kind, face), tyre = first_unloading(group)
        least_v, least_f, _, _ = _least(group, kind, face)
        ax_least.plot(least_v, [f / 1e3 for f in least_f], "-", color=colour, marker="o", markersize=3,
                      label=f"{label}: {tyre} ({kind}, {face})")
        if unloading.status in ("crossing", "at_most"):
            ax_least.plot([unloading.speed_kmh], [0.0], "*" if unloading.status == "crossing" else "v",
                          color=colour, markersize=13, markeredgecolor="black", zorder=5)
    ax_guide.set_ylabel("guide tyre, mean per tyre (kN)")
    ax_stab.set_ylabel("stabilizing tyre, mean per tyre (kN)")
    ax_least.set_ylabel("least-loaded single tyre (kN)")
    ax_least.set_xlabel("speed (km/h)")
    ax_guide.set_title("Side tyres in a steady curve (solid: outer face, dashed: inner face)", fontsize="medium")
    ax_least.set_title("The group that unloads first: its least-loaded tyre (star: the first side tyre unloads)",
                       fontsize="medium")
    for ax in (ax_guide, ax_stab, ax_least):
        ax.axhline(0.0, color="grey", linewidth=0.8)
        ax.grid(True, alpha=0.3)
    ax_guide.legend(fontsize="x-small", ncol=2)
    ax_least.legend(fontsize="x-small")
    return fig


def write_curve_tyre_forces(rows: Sequence[dict], folder: str | Path, dpi: int = 120) -> list[Path]:
    """Write ``curve_tyre_forces.png`` and ``curve_unload_speeds.csv`` into ``folder``; return their paths
    (none, with a warning, when no task reached a steady curve)."""
    if not curves_of(rows):
        log.warning("curve_tyre_forces: no task reached a steady curve; the figure is not written")
        return []
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    table = write_rows(folder / "curve_unload_speeds.csv",
                       [{c: r[c] for c in UNLOAD_COLUMNS} for r in curve_unload_speeds(rows)], float_format="%.6g")
    figure = folder / "curve_tyre_forces.png"
    save_figure(plot_curve_tyre_forces(rows), figure, dpi=dpi)
    return [figure, table]


def _write_curve_tyre_forces(rows: Sequence[dict], folder: str | Path, study) -> list[Path]:
    return write_curve_tyre_forces(rows, folder)


def _write_guideway_speed(rows: Sequence[dict], folder: str | Path, study) -> list[Path]:
    from monorail_exu.studies.guideway_figure import write_guideway_speed

    return write_guideway_speed(rows, folder, study)


#: The figures a study file may name under ``figures:``: each writer takes the study's rows,
#: the plots folder and the :class:`~monorail_exu.studies.study.Study`.
STUDY_FIGURES = {"curve_tyre_forces": _write_curve_tyre_forces,
                 "guideway_speed": _write_guideway_speed}


def write_study_figures(rows: Sequence[dict], names: Sequence[str], folder: str | Path, study) -> list[Path]:
    """Write the named figures of :data:`STUDY_FIGURES` into ``folder``; return the files written."""
    written = []
    for name in names:
        written += STUDY_FIGURES[name](rows, folder, study)
    return written
