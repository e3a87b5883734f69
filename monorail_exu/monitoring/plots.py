"""Trend plots of the fleet monitor: ``plots/<train>_car<k>.png``, each bogie's history with the thresholds.

Compute and plot apart: :func:`plot_car` draws one car from ``monitor.json``'s wheel
entries and returns the figure; :func:`write_plots` writes one file per train and car.
"""
from __future__ import annotations

import re
from pathlib import Path

from monorail_exu.monitoring.discover import parse_time

_COLOURS = {"front": "tab:blue", "rear": "tab:orange"}


def plot_car(wheels: list[dict], thresholds: dict, title: str):
    """One car's wheel sets over time: measured eccentricity (points), trend (line), thresholds.

    Parameters
    ----------
    wheels : list of dict
        The car's entries of ``monitor.json`` (one per bogie).
    thresholds : dict
        ``watch_mm`` and ``alarm_mm``, mm.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.0))
    ax = fig.add_subplot()
    for w in wheels:
        pts = [(parse_time(h["recorded_at"]), h["eccentricity_mm"]) for h in w["history"]
               if h["eccentricity_mm"] is not None]
        if not pts:
            continue
        t, e = zip(*pts)
        c = _COLOURS.get(w["bogie"], "k")
        ax.plot(t, e, "o", color=c, label=f"{w['bogie']} bogie ({w['state']})")
        if w.get("trend_mm_per_30d") is not None and w.get("level_mm") is not None and len(t) >= 2:
            days = (t[-1] - t[0]).total_seconds() / 86400.0
            slope = w["trend_mm_per_30d"] / 30.0
            ax.plot([t[0], t[-1]], [w["level_mm"] - slope * days, w["level_mm"]], "-", color=c, lw=1.2)
    ax.axhline(thresholds["watch_mm"], color="goldenrod", ls="--", lw=1, label=f"watch {thresholds['watch_mm']:g} mm")
    ax.axhline(thresholds["alarm_mm"], color="crimson", ls="--", lw=1, label=f"alarm {thresholds['alarm_mm']:g} mm")
    ax.set_ylabel("order-1 runout, in-phase equivalent [mm]")
    ax.set_xlabel("recorded at [date]")
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.autofmt_xdate()
    fig.tight_layout()
    return fig


def plot_name(train: str, car: int) -> str:
    """``<train>_car<k>.png`` (characters a file name cannot hold replaced by ``_``)."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", str(train)) + f"_car{int(car)}.png"


def write_plots(folder: Path, document: dict) -> list[Path]:
    """One trend plot per train and car; return the files written."""
    from monorail_exu.files.atomic import save_figure

    by_car: dict[tuple, list[dict]] = {}
    for w in document["wheels"]:
        by_car.setdefault((w["train"], w["car"]), []).append(w)
    if not by_car:
        return []
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for (train, car), wheels in by_car.items():
        fig = plot_car(wheels, document["thresholds"], f"train {train}, car {car}")
        out.append(save_figure(fig, folder / plot_name(train, car), dpi=100))
    return out
