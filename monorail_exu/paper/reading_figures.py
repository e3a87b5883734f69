"""Figs. 10, 12 and 14 under every reading of the runout (mean, with the seeds' min-max
band where a reading has several seeds)."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from monorail_exu.paper.reading_sweeps import READING_SCALED_KEYS
from monorail_exu.paper.readings import READINGS
from monorail_exu.paper.settings import SPEEDS_KMH

TITLES = {"car_body.mass": "car-body mass", "bogie.mass": "bogie-frame mass",
          "air_spring.vertical_stiffness": "air-spring stiffness", "air_spring.vertical_damping": "air-spring damping"}


def _band(ax, x, rows, column, style, label):
    x = np.asarray(x)
    mean = np.array([r[f"{column}_mean"] for r in rows])
    line, = ax.plot(x, mean, style, ms=3, label=label)
    if rows and rows[0]["n_seeds"] > 1:
        ax.fill_between(x, [r[f"{column}_min"] for r in rows], [r[f"{column}_max"] for r in rows],
                        color=line.get_color(), alpha=0.15, lw=0)


def fig10_readings_plot(rows: list[dict]) -> Figure:
    fig = Figure(figsize=(5 * len(READINGS), 4.2), constrained_layout=True)
    axes = np.atleast_1d(fig.subplots(1, len(READINGS), sharey=True))
    for ax, rd in zip(axes, READINGS):
        for v in SPEEDS_KMH:
            sel = sorted((r for r in rows if r["reading"] == rd.name and r["speed_kmh"] == v),
                         key=lambda r: r["eccentricity_mm"])
            _band(ax, [r["eccentricity_mm"] for r in sel], sel, "carbody_front_z_amplitude", "o-", f"{v:g} km/h")
        ax.set_title(f"{rd.name} ({len(rd.seeds)} seed{'s' if len(rd.seeds) > 1 else ''})", fontsize=9)
        ax.set_xlabel("eccentricity [mm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("car-body amplitude at v/C [m/s²]")
    fig.suptitle("Fig. 10 under every reading of the runout (band: min-max over the seeds)", fontsize=10)
    return fig


def fig12_readings_plot(rows: list[dict]) -> Figure:
    fig = Figure(figsize=(7, 4.2), constrained_layout=True)
    ax = fig.subplots()
    for rd in READINGS:
        sel = sorted((r for r in rows if r["reading"] == rd.name), key=lambda r: r["speed_kmh"])
        _band(ax, [r["speed_kmh"] for r in sel], sel, "sperling_with_oor", "o-", f"6 mm, {rd.name}")
    sel = sorted((r for r in rows if r["reading"] == READINGS[0].name), key=lambda r: r["speed_kmh"])
    ax.plot([r["speed_kmh"] for r in sel], [r["sperling_without_oor"] for r in sel], "s--k", ms=3, label="round wheels")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("vertical Sperling index W (front floor)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("Fig. 12 under every reading of the runout (band: min-max over the seeds)", fontsize=10)
    return fig


def fig14_readings_plot(rows: list[dict]) -> Figure:
    fig = Figure(figsize=(13, 3.3 * len(READINGS)), constrained_layout=True)
    axes = fig.subplots(len(READINGS), len(READING_SCALED_KEYS), squeeze=False, sharey="row")
    for i, rd in enumerate(READINGS):
        for ax, key in zip(axes[i], READING_SCALED_KEYS):
            for v in SPEEDS_KMH:
                sel = sorted((r for r in rows if r["reading"] == rd.name and r["parameter"] == key
                              and r["speed_kmh"] == v), key=lambda r: r["factor"])
                _band(ax, [100 * r["factor"] for r in sel], sel, "relative_amplitude", "o-", f"{v:g} km/h")
            ax.set_title(f"{TITLES[key]}, {rd.name}", fontsize=9)
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3, which="both")
        axes[i, 0].set_ylabel("line relative to nominal")
        axes[i, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("scaling [%]")
    fig.suptitle("Fig. 14 under every reading of the runout, four factors scaled 20-200 % "
                 "(band: min-max over the seeds)", fontsize=10)
    return fig
