"""The study's figures, each a matplotlib Figure (no pyplot state)."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from monorail_exu.analysis.plots import plot_stft
from monorail_exu.analysis.spectra import amplitude_spectrum, stft
from monorail_exu.analysis.sperling import sperling_weight_function
from monorail_exu.config.case import Case
from monorail_exu.model.from_case import track_surfaces_for
from monorail_exu.paper.settings import ECCENTRICITIES_MM, SCALED_KEYS, SPEEDS_KMH
from monorail_exu.paper.two_dof import two_dof_response
from monorail_exu.simulation.run import RunResult


def _fig(rows=1, cols=1, size=(8, 5)):
    fig = Figure(figsize=size, constrained_layout=True)
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def fig02_irregularity(case: Case) -> tuple[Figure, dict]:
    speed = 60 / 3.6
    surfaces = track_surfaces_for(case.with_overrides({"track.start_position_m": 0.0}), speed, 12.0)
    x = np.linspace(0.0, 150.0, 3001)
    names = [("guide_upper_left", "(a) upper left guide surface"),
             ("guide_upper_right", "(c) upper right guide surface"),
             ("guide_lower_left", "(b) lower left guide surface"),
             ("guide_lower_right", "(d) lower right guide surface"),
             ("running_left", "(e) left running surface"), ("running_right", "(f) right running surface")]
    fig, axes = _fig(3, 2, (10, 8))
    data = {"position_m": x}
    for ax, (name, title) in zip(axes.ravel(), names):
        z, _ = surfaces.displacement(name, x)
        data[f"{name}_mm"] = z * 1e3
        ax.plot(x, z * 1e3, lw=0.7)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("mm")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("track position [m]")
    fig.suptitle("Fig. 2: irregularity of the six beam surfaces (modified FRA class 6, 0.5-10 m; "
                 "displacement along each surface's outward normal)", fontsize=10)
    return fig, data


def spectra_panels(responses: dict, channel: str, title: str, fmax=20.0) -> Figure:
    fig, axes = _fig(2, 2, (10, 7))
    for ax, (v, r) in zip(axes.ravel(), responses.items()):
        f, a = amplitude_spectrum(r[channel], r.sample_rate_hz, window="hann")
        keep = f <= fmax
        ax.plot(f[keep], a[keep], lw=0.8)
        ax.set_title(f"{v:g} km/h", fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude [m/s²]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return fig


def fig04_compare(field_test: dict, baseline: dict) -> Figure:
    fig, axes = _fig(1, 2, (11, 4))
    for ax, (r, title) in zip(axes[0], ((field_test[60.0], "(a) synthetic field test"),
                                        (baseline[60.0].response, "(b) simulation, round wheels"))):
        f, a = amplitude_spectrum(r["carbody_front_z"], r.sample_rate_hz, window="hann")
        keep = f <= 20
        ax.plot(f[keep], a[keep], lw=0.8)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude [m/s²]")
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 4: vertical car-body acceleration (front floor), 60 km/h", fontsize=10)
    return fig


def fig05_weight() -> tuple[Figure, dict]:
    f = np.linspace(0.5, 40.0, 2000)
    w = sperling_weight_function(f, "vertical")
    fig, axes = _fig(1, 1, (7, 4))
    ax = axes[0, 0]
    ax.plot(f, w, label="vertical F(f)/f")
    ax.plot(f, sperling_weight_function(f, "lateral"), label="lateral F(f)/f", alpha=0.7)
    i = int(np.argmax(w))
    ax.axvline(f[i], color="k", ls=":", lw=0.8)
    ax.annotate(f"maximum at {f[i]:.2f} Hz", (f[i], w[i]), xytext=(12, w[i] * 0.9))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("F(f) / f [1/Hz]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 5: weight function of the Sperling index (GB 5599)", fontsize=10)
    return fig, {"frequency_hz": f, "vertical_f_over_f": w}


def fig06_stft(field_test: dict) -> Figure:
    r = field_test[60.0]
    t, f, a = stft(r["carbody_front_z"], r.sample_rate_hz, window_s=2.0, overlap=0.75)
    fig = plot_stft(t, f, a, fmax=20.0)
    fig.suptitle("Fig. 6: STFT of the vertical car-body acceleration, synthetic field test, 60 km/h", fontsize=10)
    return fig


def fig09_methods(oor60: RunResult, method2: RunResult) -> Figure:
    fig, axes = _fig(1, 2, (11, 4))
    for ax, channel in zip(axes[0], ("carbody_front_z", "bogie_front_z")):
        for run, label in ((oor60, "method 1: equivalent irregularity"), (method2, "method 2: radius deviation")):
            r = run.response
            f, a = amplitude_spectrum(r[channel], r.sample_rate_hz, window="hann")
            keep = f <= 20
            ax.plot(f[keep], a[keep], lw=0.8, label=label)
        ax.set_title(channel, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude [m/s²]")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 9: the two out-of-round methods, 6 mm, 60 km/h", fontsize=10)
    return fig


def fig10_plot(rows: list[dict], liftoff: dict) -> Figure:
    """Amplitude against eccentricity; the dashed extension to the marked point is the
    linear growth up to where the driving tyres start to lift off (linear estimate)."""
    fig, axes = _fig(1, 1, (7.5, 4.5))
    ax = axes[0, 0]
    x_max = max(ECCENTRICITIES_MM)
    for v in SPEEDS_KMH:
        sel = [r for r in rows if r["speed_kmh"] == v]
        e = np.array([r["eccentricity_mm"] for r in sel])
        a = np.array([r["carbody_front_z_amplitude"] for r in sel])
        e_off = liftoff.get(v)
        label = f"{v:g} km/h" + (f", lift-off from {e_off:.1f} mm" if e_off is not None else "")
        line, = ax.plot(e, a, "o-", ms=3, label=label)
        if e_off is not None and e_off <= 2 * x_max:
            slope = a[-1] / e[-1] if e[-1] > 0 else 0.0
            ax.plot([e[-1], e_off], [a[-1], slope * e_off], "--", color=line.get_color(), lw=0.8)
            ax.plot([e_off], [slope * e_off], "x", color=line.get_color(), ms=9, mew=2)
    ax.set_xlabel("eccentricity [mm]")
    ax.set_ylabel("car-body amplitude at v/C [m/s²]")
    ax.set_title("x: the driving tyres start to lift off (linear estimate); computed points 0-10 mm", fontsize=8)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 10: car-body vertical acceleration at the out-of-round frequency against eccentricity",
                 fontsize=10)
    return fig


def fig11_plot(rows: list[dict]) -> Figure:
    fig, axes = _fig(1, 1, (7, 4))
    ax = axes[0, 0]
    v = [r["speed_kmh"] for r in rows]
    ax.plot(v, [r["measured_frequency_hz"] for r in rows], "o", label="synthetic field test")
    ax.plot(v, [r["simulated_frequency_hz"] for r in rows], "x", ms=9, label="simulation, 6 mm")
    ax.plot(v, [r["v_over_c_hz"] for r in rows], "-", lw=0.8, label="v / C, C = 2.974 m")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("dominant frequency [Hz]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 11: dominant frequency of the car-body vertical acceleration", fontsize=10)
    return fig


def fig12_plot(rows: list[dict]) -> Figure:
    fig, axes = _fig(1, 1, (7, 4))
    ax = axes[0, 0]
    v = [r["speed_kmh"] for r in rows]
    ax.plot(v, [r["sperling_with_oor"] for r in rows], "o-", label="with 6 mm out-of-round")
    ax.plot(v, [r["sperling_without_oor"] for r in rows], "s-", label="round wheels")
    for level, name in ((2.5, "excellent"), (2.75, "good"), (3.0, "qualified")):
        ax.axhline(level, color="grey", lw=0.6, ls="--")
        ax.text(v[0], level + 0.02, name, fontsize=7, color="grey")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("vertical Sperling index W (front floor)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 12: vertical Sperling index with and without wheel out-of-round (simulation)", fontsize=10)
    return fig


def fig13_plot(params: list[dict], case: Case, speed_kmh: float) -> Figure:
    from matplotlib.patches import Rectangle

    from monorail_exu.linear.path import transfer_function

    fig = Figure(figsize=(11, 4.5), constrained_layout=True)
    ax0, ax1 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.6]})
    ax0.set_xlim(0, 10)
    ax0.set_ylim(0, 10)
    ax0.axis("off")
    for y, label in ((6.2, "m_c  (car body / bogie)"), (3.2, "m_b  (bogie frame)")):
        ax0.add_patch(Rectangle((2.5, y), 5, 1.4, fill=False, lw=1.5))
        ax0.text(5, y + 0.7, label, ha="center", va="center", fontsize=9)

    def spring(x, y0, y1, label):
        ys = np.linspace(y0, y1, 13)
        xs = x + 0.25 * np.array([0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 1, 0, 0])
        ax0.plot(xs, ys, "k", lw=1)
        ax0.text(x + 0.45, (y0 + y1) / 2, label, fontsize=8, va="center")

    spring(3.5, 4.6, 6.2, "k_s")
    spring(6.2, 4.6, 6.2, "c_s")
    spring(3.5, 1.0, 3.2, "k_t")
    spring(6.2, 1.0, 3.2, "c_t + c_g")
    ax0.plot([2.5, 7.5], [1.0, 1.0], "k", lw=2)
    ax0.text(5, 0.4, "z_w: irregularity + out-of-round under the driving tyres", ha="center", fontsize=8)
    ax0.text(0.0, 9.8, "(9)  m_c z_c'' + c_s (z_c' - z_b') + k_s (z_c - z_b) = 0", fontsize=7.5)
    ax0.text(0.0, 9.3, "(10) m_b z_b'' + c_s (z_b' - z_c') + k_s (z_b - z_c) + (c_t + c_g) z_b' + k_t z_b"
             "\n       = k_t z_w + c_t z_w'", fontsize=7.5, va="top")
    f = np.linspace(0.3, 20, 400)
    car2, bog2 = two_dof_response(params, f)
    car_full = transfer_function(case, speed_kmh, f, "carbody_front_z", tyres="bogie_front")
    bog_full = transfer_function(case, speed_kmh, f, "bogie_front_z", tyres="bogie_front")
    ax1.semilogy(f, np.abs(car2), label="car body, 2-DOF (9)-(10)")
    ax1.semilogy(f, np.abs(car_full), "--", label="car body floor, full model")
    ax1.semilogy(f, np.abs(bog2), label="bogie, 2-DOF")
    ax1.semilogy(f, np.abs(bog_full), "--", label="bogie, full model")
    ax1.set_xlabel("frequency [Hz]")
    ax1.set_ylabel("acceleration per input displacement [(m/s²)/m]")
    ax1.set_title(f"in-phase input under the front bogie's driving tyres, {speed_kmh:g} km/h", fontsize=9)
    ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    fig.suptitle("Fig. 13: the study's two-degree-of-freedom vertical model beside the full model", fontsize=10)
    return fig


def fig14_plot(rows: list[dict]) -> Figure:
    fig, axes = _fig(1, 3, (13, 4))
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    titles = {"car_body.mass": "car-body mass", "bogie.mass": "bogie-frame mass",
              "air_spring.vertical_stiffness": "air-spring vertical stiffness"}
    for ax, key in zip(axes[0], SCALED_KEYS):
        for v in SPEEDS_KMH:
            sel = sorted((r for r in rows if r["parameter"] == key and r["speed_kmh"] == v), key=lambda r: r["factor"])
            ax.plot([100 * r["factor"] for r in sel], [r["relative_amplitude"] for r in sel], "o-", ms=3,
                    label=f"{v:g} km/h")
        ax.set_title(titles[key], fontsize=9)
        ax.set_xlabel("scaling [%]")
        ax.set_ylabel("amplitude at v/C relative to nominal")
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 14: car-body vertical amplitude at the out-of-round frequency, parameters scaled 20-200 % "
                 "(each variant at its own rolling circumference)", fontsize=10)
    return fig


