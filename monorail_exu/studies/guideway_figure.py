"""The ``guideway_speed`` figure of a study (the study file's ``figures:`` key): what a bending
beam does with speed, rigid and flexible side by side.

``plots/guideway_speed.png`` has three panels against speed: the dynamic amplification of the
mid-span deflection of every flexible variant; its deck's largest vertical (solid) and lateral
(dashed) accelerations; and the car body's vertical Sperling index (the largest of its front,
centre and rear places) of every variant, the rigid beam in black. Two kinds of resonance
speed of each span are drawn in the span's colour (``f_1`` its first vertical bending
frequency): dotted, ``v_i = f_1 d / i`` for i up to :data:`MAX_ORDER` (``d`` the spacing of
the car's bogie centres: the two axle groups load a span ``d / v`` apart, in phase with its
first mode when that time is ``i`` periods); dash-dotted, ``v = f_1 C`` (``C`` the driving
tyres' rolling circumference: the out-of-round line ``v / C`` on the span's first mode).
``plots/guideway_speed.csv`` holds the panels' numbers per variant and speed,
``plots/guideway_resonance_speeds.csv`` the resonance speeds inside the study's speed range.

The functions take the study's rows (:class:`monorail_exu.studies.run.StudyResult`) and its
:class:`~monorail_exu.studies.study.Study` (the variants' cases, for each span's frequency and
the car's bogie spacing) and build figures without pyplot.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from monorail_exu.files.atomic import save_figure
from monorail_exu.files.tables import write_rows

log = logging.getLogger(__name__)

#: The car body's vertical Sperling channels, of which the figure takes the largest.
SPERLING_COLUMNS = tuple(f"carbody_{place}_z.sperling" for place in ("front", "centre", "rear"))
#: Columns of ``guideway_speed.csv``.
TABLE_COLUMNS = ("variant", "span_m", "first_vertical_frequency_hz", "speed_kmh", "dynamic_amplification",
                 "midspan_deflection_max_mm", "deck_vertical_acceleration_max_m_s2",
                 "deck_lateral_acceleration_max_m_s2", "carbody_vertical_sperling_max")
#: Columns of ``guideway_resonance_speeds.csv``: ``kind`` is ``bogie_spacing`` (``length_m`` the
#: bogie spacing d, ``i`` the order) or ``out_of_round_line`` (``length_m`` the rolling circumference C).
RESONANCE_COLUMNS = ("span_m", "first_vertical_frequency_hz", "kind", "length_m", "i", "speed_kmh")
#: The highest order i of the bogie-spacing resonances marked (a higher one lets the span's
#: free vibration decay over i periods between the bogies).
MAX_ORDER = 5


@dataclass(frozen=True)
class Beam:
    """One variant's beam: ``span_m`` None on a rigid beam.

    Attributes
    ----------
    label : str
        The variant's label.
    span_m : float or None
        The longest span, m.
    first_vertical_frequency_hz : float or None
        The beam's first vertical bending frequency, Hz.
    bogie_spacing_m : float
        The car's bogie centre spacing, m.
    rolling_circumference_m : float or None
        The driving tyres' rolling circumference of the variant's runs, m (their mean).
    """

    label: str
    span_m: float | None
    first_vertical_frequency_hz: float | None
    bogie_spacing_m: float
    rolling_circumference_m: float | None = None


def beams_of(study, rows: Sequence[dict] = ()) -> dict[str, Beam]:
    """Every variant's :class:`Beam`, by label (its rolling circumference from its ``rows``)."""
    out = {}
    for variant, case in zip(study.variants, study.cases):
        label, g = variant["label"], case.track.guideway
        spacing = float(case.vehicle.bogie.spacing)
        c = [_number(r.get("rolling_circumference_m")) for r in rows if r.get("variant") == label]
        c = float(np.nanmean(c)) if np.any(np.isfinite(c)) else None
        if g is None:
            out[label] = Beam(label, None, None, spacing, c)
        else:
            out[label] = Beam(label, max(g.span_list), g.lowest_frequency_hz(vertical_only=True), spacing, c)
    return out


def resonance_speeds_kmh(frequency_hz: float, spacing_m: float, low_kmh: float, high_kmh: float,
                         max_order: int = MAX_ORDER) -> list[tuple]:
    """``(i, v_i)`` of ``v_i = f_1 d / i`` (km/h) inside ``[low_kmh, high_kmh]``, i = 1 to ``max_order``."""
    top = 3.6 * frequency_hz * spacing_m
    return [(i, top / i) for i in range(1, max_order + 1) if low_kmh <= top / i <= high_kmh]


def _number(value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return math.nan
    return x if math.isfinite(x) else math.nan


def table_rows(rows: Sequence[dict], beams: dict[str, Beam]) -> list[dict]:
    """The rows of ``guideway_speed.csv``: one per variant and speed that ran, rigid beams first,
    then by span and speed."""
    out = []
    for row in rows:
        beam = beams.get(row.get("variant"))
        if beam is None or row.get("error"):
            continue
        sperling = [_number(row.get(c)) for c in SPERLING_COLUMNS]
        out.append({"variant": beam.label, "span_m": beam.span_m,
                    "first_vertical_frequency_hz": beam.first_vertical_frequency_hz,
                    "speed_kmh": float(row["speed_kmh"]),
                    **{key: _number(row.get(f"guideway.{key}")) if beam.span_m is not None else None
                       for key in TABLE_COLUMNS[4:8]},
                    "carbody_vertical_sperling_max": float(np.nanmax(sperling)) if np.any(np.isfinite(sperling))
                    else math.nan})
    return sorted(out, key=lambda r: (r["span_m"] is not None, r["span_m"] or 0.0, r["speed_kmh"]))


def resonance_rows(beams: dict[str, Beam], speeds_kmh: Sequence[float]) -> list[dict]:
    """The rows of ``guideway_resonance_speeds.csv``: every flexible span's resonance speeds
    inside the study's speed range."""
    low, high = min(speeds_kmh), max(speeds_kmh)
    out = []
    for beam in sorted((b for b in beams.values() if b.span_m is not None), key=lambda b: b.span_m):
        f1 = beam.first_vertical_frequency_hz
        for i, v in resonance_speeds_kmh(f1, beam.bogie_spacing_m, low, high):
            out.append({"span_m": beam.span_m, "first_vertical_frequency_hz": f1, "kind": "bogie_spacing",
                        "length_m": beam.bogie_spacing_m, "i": i, "speed_kmh": v})
        if beam.rolling_circumference_m is not None and low <= 3.6 * f1 * beam.rolling_circumference_m <= high:
            out.append({"span_m": beam.span_m, "first_vertical_frequency_hz": f1, "kind": "out_of_round_line",
                        "length_m": beam.rolling_circumference_m, "i": None,
                        "speed_kmh": 3.6 * f1 * beam.rolling_circumference_m})
    return out


def plot_guideway_speed(table: Sequence[dict], resonances: Sequence[dict]) -> Figure:
    """The three panels of the module docstring from :func:`table_rows` and :func:`resonance_rows`."""
    fig = Figure(figsize=(7.5, 9.5), layout="constrained")
    ax_amp, ax_deck, ax_ride = fig.subplots(3, 1, sharex=True)
    spans = sorted({r["span_m"] for r in table if r["span_m"] is not None})
    colour = {s: colormaps["viridis"](0.85 * n / max(1, len(spans) - 1)) for n, s in enumerate(spans)}
    for span in [None, *spans]:
        group = [r for r in table if r["span_m"] == span]
        if not group:
            continue
        v = [r["speed_kmh"] for r in group]
        if span is None:
            ax_ride.plot(v, [r["carbody_vertical_sperling_max"] for r in group], "-", color="black", marker="s",
                         markersize=3, label="rigid beam")
            continue
        c = colour[span]
        label = f"{span:g} m span, f1 = {group[0]['first_vertical_frequency_hz']:.3g} Hz"
        ax_amp.plot(v, [r["dynamic_amplification"] for r in group], "-", color=c, marker="o", markersize=3,
                    label=label)
        ax_deck.plot(v, [r["deck_vertical_acceleration_max_m_s2"] for r in group], "-", color=c, marker="o",
                     markersize=3, label=f"{span:g} m, vertical")
        ax_deck.plot(v, [r["deck_lateral_acceleration_max_m_s2"] for r in group], "--", color=c, marker="^",
                     markersize=3, label=f"{span:g} m, lateral")
        ax_ride.plot(v, [r["carbody_vertical_sperling_max"] for r in group], "-", color=c, marker="o",
                     markersize=3, label=label)
    for res in resonances:
        line = res["kind"] == "out_of_round_line"
        c = colour.get(res["span_m"], "grey")
        for ax in (ax_amp, ax_deck, ax_ride):
            ax.axvline(res["speed_kmh"], color=c, linestyle="-." if line else ":", linewidth=1.0)
        ax_amp.annotate("f1 C" if line else f"i={res['i']}", (res["speed_kmh"], 1.0),
                        xycoords=("data", "axes fraction"), xytext=(2, -10), textcoords="offset points",
                        fontsize="x-small", color=c)
    ax_amp.axhline(1.0, color="grey", linewidth=0.8)
    ax_amp.set_ylabel("dynamic amplification [-]")
    ax_deck.set_ylabel("deck acceleration, max [m/s²]")
    ax_ride.set_ylabel("car body vertical Sperling W [-]")
    ax_ride.set_xlabel("speed [km/h]")
    ax_amp.set_title("Mid-span deflection over the static one\n(dotted: v = f1 d / i, d the bogie spacing; "
                     "dash-dotted: v = f1 C, C the rolling circumference)", fontsize="medium")
    ax_deck.set_title("Deck accelerations at mid-span (solid: vertical, dashed: lateral)", fontsize="medium")
    ax_ride.set_title("Ride: the car body's largest vertical Sperling index", fontsize="medium")
    for ax in (ax_amp, ax_deck, ax_ride):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="x-small", ncol=2)
    return fig


def write_guideway_speed(rows: Sequence[dict], folder: str | Path, study, dpi: int = 120) -> list[Path]:
    """Write ``guideway_speed.png``, ``guideway_speed.csv`` and ``guideway_resonance_speeds.csv``
    into ``folder``; return their paths (none, with a warning, when no flexible variant ran)."""
    beams = beams_of(study, rows)
    table = table_rows(rows, beams)
    if not any(r["span_m"] is not None for r in table):
        log.warning("guideway_speed: no task on a flexible guideway ran; the figure is not written")
        return []
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    resonances = resonance_rows(beams, study.speeds_kmh)
    written = [write_rows(folder / "guideway_speed.csv", table, float_format="%.6g", columns=TABLE_COLUMNS),
               write_rows(folder / "guideway_resonance_speeds.csv", resonances, float_format="%.6g",
                          columns=RESONANCE_COLUMNS)]
    figure = folder / "guideway_speed.png"
    save_figure(plot_guideway_speed(table, resonances), figure, dpi=dpi)
    return [figure, *written]
