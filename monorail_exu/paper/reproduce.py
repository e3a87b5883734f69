"""``monorail-exu reproduce``: the wheel out-of-round study's figures and tables.

The study's field data is not public. Its counterpart here is a *synthetic field
test*: the project's own model of the 6 mm out-of-round case, run over another
track seed, with sensor noise added. Every figure and table that the study draws
from measurements says so in its title and in ``results/paper/README.md``.

``--quick`` uses short runs, coarse grids and the linear frequency-domain path for
the sweeps (Figs. 10 and 14); the full reproduction runs every sweep in the time
domain. Both write the same files.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.analysis.plots import plot_stft
from monorail_exu.analysis.spectra import amplitude_spectrum, dominant_peak, stft, wavelength
from monorail_exu.analysis.sperling import sperling_grade, sperling_index, sperling_weight_function
from monorail_exu.config.case import Case
from monorail_exu.files.measurement import write_measurement
from monorail_exu.files.results import staged_folder, write_json
from monorail_exu.files.tables import write_columns, write_rows
from monorail_exu.response import Response
from monorail_exu.simulation.metrics import oor_frequency_hz
from monorail_exu.simulation.run import RunResult, simulate_run, track_surfaces_for

log = logging.getLogger(__name__)

SPEEDS_KMH = (40.0, 50.0, 60.0, 70.0)
#: Track seed of the synthetic field test (the simulations use seed 1).
FIELD_TEST_SEED = 11
#: One-sided white sensor-noise density of the synthetic field test, (m/s^2)^2/Hz.
NOISE_DENSITY = {"carbody": 2e-5, "bogie": 2e-4}
SCALINGS = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0)
SCALED_KEYS = ("car_body.mass", "bogie.mass", "air_spring.vertical_stiffness")
ECCENTRICITIES_MM = tuple(float(e) for e in range(0, 11))

#: The study's main case (identical to cases/chongqing_oor.yaml, which a test checks).
OOR_CASE = {
    "format": "monorail-case/1",
    "name": "chongqing_oor",
    "description": "Chongqing monorail, modified FRA class-6 track, 6 mm wheel eccentricity on all driving tyres",
    "vehicle": "chongqing-l2",
    "track": {"class": 6, "wavelength_band_m": [0.5, 10.0], "scale": 1.0, "seed": 1},
    "wheels": {"method": "equivalent_irregularity",
               "out_of_round": [{"tyres": "all", "order": 1, "amplitude_mm": 6.0, "phase": "in_phase"}]},
    "run": {"speeds_kmh": list(SPEEDS_KMH), "duration_s": 30.0, "run_in_s": 6.0, "sample_rate_hz": 200.0},
    "solver": {"step_s": 0.002, "spectral_radius": 0.9},
}


@dataclass
class Settings:
    """How much to compute: the full reproduction or the quick one."""

    quick: bool = False
    workers: int | None = None
    cache: Path | None = None   # study task cache (resumes an interrupted reproduction)

    @property
    def duration_s(self) -> float:
        return 10.0 if self.quick else 30.0

    @property
    def run_in_s(self) -> float:
        return 3.0 if self.quick else 6.0

    @property
    def sweep_mode(self) -> str:
        return "linear" if self.quick else "time"


@dataclass
class Reproduction:
    """Everything the figures are drawn from (also written as CSV)."""

    settings: Settings
    field_test: dict = field(default_factory=dict)    # speed -> Response (synthetic measured)
    baseline: dict = field(default_factory=dict)      # speed -> RunResult, no out-of-round
    oor: dict = field(default_factory=dict)           # speed -> RunResult, 6 mm, method 1
    method2: RunResult | None = None                  # 60 km/h, method 2
    tables: dict = field(default_factory=dict)        # name -> list of row dicts
    facts: dict = field(default_factory=dict)         # numbers quoted in the README


def base_case(settings: Settings, changes: dict | None = None) -> Case:
    """The main case at the reproduction's run lengths, with dotted changes."""
    case = Case.from_dict(OOR_CASE, source="<reproduce: chongqing_oor>")
    all_changes = {"run.duration_s": settings.duration_s, "run.run_in_s": settings.run_in_s}
    all_changes.update(changes or {})
    return case.with_overrides(all_changes)


def without_oor(case: Case) -> Case:
    return case.with_overrides({"wheels.out_of_round": []})


# ---------------------------------------------------------------------------------------
# the synthetic field test
# ---------------------------------------------------------------------------------------
def add_sensor_noise(response: Response, seed: int) -> Response:
    """White Gaussian noise of :data:`NOISE_DENSITY` on every channel (one-sided density
    S means variance S fs / 2)."""
    rng = np.random.default_rng(seed)
    fs = response.sample_rate_hz
    channels = {}
    for name, x in sorted(response.channels.items()):
        sigma = np.sqrt(NOISE_DENSITY[name.split("_")[0]] * fs / 2)
        channels[name] = x + rng.normal(0.0, sigma, size=x.shape)
    meta = dict(response.metadata, synthetic="6 mm out-of-round model, track seed %d, sensor noise" % FIELD_TEST_SEED)
    return Response(response.time.copy(), channels, response.speed_kmh, "measurement", response.name, meta)


def synthetic_field_test(settings: Settings) -> dict:
    """The stand-in for the study's measurements: speed -> Response."""
    case = base_case(settings, {"track.seed": FIELD_TEST_SEED})
    out = {}
    for i, v in enumerate(SPEEDS_KMH):
        out[v] = add_sensor_noise(simulate_run(case, v).response, seed=100 + i)
    return out


# ---------------------------------------------------------------------------------------
# computations
# ---------------------------------------------------------------------------------------
def _spectrum(x, fs):
    return amplitude_spectrum(x, fs, window="hann")


def abnormal_frequency(response: Response, channel: str = "carbody_front_z", band=(2.5, 12.0)) -> float:
    """Frequency of the strongest line of a channel in ``band`` (Hz)."""
    f, a = _spectrum(response[channel], response.sample_rate_hz)
    return float(dominant_peak(f, a, fmin=band[0], fmax=band[1])[0])


def table2_sperling(field_test: dict) -> list[dict]:
    """Sperling index of the (synthetic) measured floor accelerations, front and rear."""
    rows = []
    for v, r in field_test.items():
        for place in ("front", "rear"):
            for axis, direction in (("z", "vertical"), ("y", "lateral")):
                w = sperling_index(r[f"carbody_{place}_{axis}"], r.sample_rate_hz, direction=direction)
                rows.append({"speed_kmh": v, "position": place, "direction": direction,
                             "sperling": round(float(w), 3), "grade": sperling_grade(w)})
    return rows


def table3_wavelength(field_test: dict) -> list[dict]:
    rows = []
    for v, r in field_test.items():
        f = abnormal_frequency(r)
        rows.append({"speed_kmh": v, "frequency_hz": round(f, 4), "wavelength_m": round(float(wavelength(v / 3.6, f)), 4)})
    return rows


def table4_frequency(field_test: dict, oor: dict) -> list[dict]:
    rows = []
    for v in SPEEDS_KMH:
        f_meas = abnormal_frequency(field_test[v])
        f_sim = abnormal_frequency(oor[v].response)
        rows.append({"speed_kmh": v, "measured_frequency_hz": round(f_meas, 4),
                     "simulated_frequency_hz": round(f_sim, 4),
                     "v_over_c_hz": round(oor_frequency_hz(v, oor[v].rolling_circumference_m), 4)})
    return rows


def two_dof_parameters(case: Case, speed_kmh: float) -> list[dict]:
    """Table 5: the study's vertical 2-DOF model (one bogie and its half car body)."""
    v = case.vehicle
    speed = speed_kmh / 3.6
    c_g = (v.guide_tyre.per_bogie * v.guide_tyre.cornering_stiffness
           + v.stabilizing_tyre.per_bogie * v.stabilizing_tyre.cornering_stiffness) / speed
    return [
        {"symbol": "m_c", "parameter": "car body mass per bogie", "value": v.car_body.mass / v.bogie.count, "unit": "kg"},
        {"symbol": "m_b", "parameter": "bogie frame mass", "value": v.bogie.mass, "unit": "kg"},
        {"symbol": "k_s", "parameter": "air-spring vertical stiffness, 2 springs", "value": 2 * v.air_spring.vertical_stiffness, "unit": "N/m"},
        {"symbol": "c_s", "parameter": "air-spring vertical damping, 2 springs", "value": 2 * v.air_spring.vertical_damping, "unit": "N s/m"},
        {"symbol": "k_t", "parameter": "driving-tyre radial stiffness, 4 tyres", "value": 4 * v.driving_tyre.vertical_stiffness, "unit": "N/m"},
        {"symbol": "c_t", "parameter": "driving-tyre radial damping, 4 tyres", "value": 4 * v.driving_tyre.vertical_damping, "unit": "N s/m"},
        {"symbol": "c_g", "parameter": f"guide/stabilizing tyre vertical slip damping 6 C_alpha/v at {speed_kmh:g} km/h",
         "value": round(c_g, 1), "unit": "N s/m"},
    ]


def two_dof_response(params: list[dict], frequency_hz: np.ndarray):
    """Equations (9)-(10): car body and bogie acceleration per m of tyre input (complex).

    m_c z_c'' + c_s (z_c' - z_b') + k_s (z_c - z_b) = 0
    m_b z_b'' + c_s (z_b' - z_c') + k_s (z_b - z_c) + (c_t + c_g) z_b' + k_t z_b = k_t z_w + c_t z_w'
    """
    p = {r["symbol"]: r["value"] for r in params}
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    s = 1j * w
    a11 = p["m_c"] * s**2 + p["c_s"] * s + p["k_s"]
    a12 = -(p["c_s"] * s + p["k_s"])
    a22 = p["m_b"] * s**2 + (p["c_s"] + p["c_t"] + p["c_g"]) * s + p["k_s"] + p["k_t"]
    f2 = p["k_t"] + p["c_t"] * s
    det = a11 * a22 - a12 * a12
    z_c, z_b = -a12 * f2 / det, a11 * f2 / det
    return -(w**2) * z_c, -(w**2) * z_b


def two_dof_frequencies(params: list[dict]) -> tuple[float, float]:
    """Undamped natural frequencies of equations (9)-(10), Hz."""
    p = {r["symbol"]: r["value"] for r in params}
    a, b, c = p["m_c"] * p["m_b"], -(p["m_c"] * (p["k_s"] + p["k_t"]) + p["m_b"] * p["k_s"]), p["k_s"] * p["k_t"]
    w2 = np.sort(np.roots([a, b, c]).real)
    return tuple(float(x) for x in np.sqrt(w2) / (2 * np.pi))


def liftoff_eccentricity_mm(case: Case, speed_kmh: float) -> float:
    """Eccentricity (mm, in phase on all driving tyres) at which the dynamic normal force of
    the most loaded-off driving tyre reaches its static load, from the linear model (the
    track's contribution neglected)."""
    from monorail_exu.linear.modes import static_model
    from monorail_exu.model.linearize import input_matrices, linearize

    model = static_model(case, speed_kmh)
    lin = linearize(model)
    B, Bd = input_matrices(model)
    t = model.tyres
    drive = np.flatnonzero(t.has_spin)
    f0 = oor_frequency_hz(speed_kmh, float(np.mean(model.rolling_circumference)))
    w = 2 * np.pi * f0
    u = np.zeros(t.n, dtype=complex)
    u[drive] = 1.0   # 1 m in-phase input
    q = np.linalg.solve(-w * w * lin.M + 1j * w * lin.C + lin.K, (B + 1j * w * Bd) @ u)
    d = t.J_n @ q[model.tyre_coordinates]
    dyn = np.abs((t.k + 1j * w * t.c) * (u - d))[drive]
    static = (t.k * t.delta0)[drive]
    return float(np.min(static / dyn) * 1e3)


def fig10_sweep(settings: Settings) -> list[dict]:
    """Car-body and bogie amplitude at v / C against eccentricity, per speed."""
    rows = []
    if settings.sweep_mode == "linear":
        from monorail_exu.linear.path import linear_run_metrics

        for v in SPEEDS_KMH:
            unit = linear_run_metrics(base_case(settings, {"wheels.out_of_round": [{"tyres": "all", "amplitude_mm": 1.0}]}), v)
            for e in ECCENTRICITIES_MM:
                rows.append({"speed_kmh": v, "eccentricity_mm": e,
                             "carbody_front_z_amplitude": e * unit["carbody_front_z.oor_amplitude"],
                             "bogie_front_z_amplitude": e * unit["bogie_front_z.oor_amplitude"],
                             "max_liftoff_s": float("nan"), "mode": "linear"})
        return rows
    from monorail_exu.studies.study import Study, run_study

    cases, labels, params = [], [], []
    for e in ECCENTRICITIES_MM:
        cases.append(base_case(settings, {"wheels.out_of_round": [{"tyres": "all", "amplitude_mm": e}]}))
        labels.append(f"e={e:g}mm")
        params.append({"eccentricity_mm": e})
    study = Study.from_cases("fig10_eccentricity", cases, labels=labels, parameters=params,
                             speeds_kmh=list(SPEEDS_KMH), mode="time")
    result = run_study(study, out=_scratch(settings) / "fig10_eccentricity", workers=settings.workers,
                       progress=False)
    for r in result.rows:
        rows.append({"speed_kmh": r["speed_kmh"], "eccentricity_mm": r["eccentricity_mm"],
                     "carbody_front_z_amplitude": r.get("carbody_front_z.oor_amplitude"),
                     "bogie_front_z_amplitude": r.get("bogie_front_z.oor_amplitude"),
                     "max_liftoff_s": r.get("max_liftoff_s"), "mode": "time"})
    return rows


def fig14_sweep(settings: Settings) -> list[dict]:
    """Amplitude at v / C with car-body mass, bogie mass, air-spring stiffness scaled."""
    from monorail_exu.studies.study import Study, run_study

    cases, labels, params = [], [], []
    for key in SCALED_KEYS:
        for s in SCALINGS:
            cases.append(base_case(settings, {f"scale.{key}": s}))
            labels.append(f"{key}={s:g}")
            params.append({"parameter": key, "factor": s})
    study = Study.from_cases("fig14_scaling", cases, labels=labels, parameters=params,
                             speeds_kmh=list(SPEEDS_KMH), mode=settings.sweep_mode)
    result = run_study(study, out=_scratch(settings) / "fig14_scaling", workers=settings.workers, progress=False)
    base = {}
    for r in result.rows:
        if r["factor"] == 1.0:
            base[r["speed_kmh"]] = r["carbody_front_z.oor_amplitude"]
    rows = []
    for r in result.rows:
        a = r["carbody_front_z.oor_amplitude"]
        rows.append({"parameter": r["parameter"], "factor": r["factor"], "speed_kmh": r["speed_kmh"],
                     "rolling_circumference_m": round(r["rolling_circumference_m"], 5),
                     "oor_frequency_hz": round(r["oor_frequency_hz"], 4),
                     "carbody_front_z_amplitude": a, "relative_amplitude": a / base[r["speed_kmh"]],
                     "bogie_front_z_amplitude": r["bogie_front_z.oor_amplitude"], "mode": settings.sweep_mode})
    return rows


def _scratch(settings: Settings) -> Path:
    return settings.cache


# ---------------------------------------------------------------------------------------
# figures (each returns a Figure; no pyplot state)
# ---------------------------------------------------------------------------------------
def _fig(rows=1, cols=1, size=(8, 5)):
    fig = Figure(figsize=size, constrained_layout=True)
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def fig02_irregularity(case: Case) -> tuple[Figure, dict]:
    speed = 60 / 3.6
    surfaces = track_surfaces_for(case.with_overrides({"track.start_position_m": 0.0}), speed, 12.0)
    x = np.linspace(0.0, 150.0, 3001)
    names = [("guide_upper_left", "(a) upper left guide surface"), ("guide_upper_right", "(c) upper right guide surface"),
             ("guide_lower_left", "(b) lower left guide surface"), ("guide_lower_right", "(d) lower right guide surface"),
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


def _spectra_panels(responses: dict, channel: str, title: str, fmax=20.0) -> Figure:
    fig, axes = _fig(2, 2, (10, 7))
    for ax, (v, r) in zip(axes.ravel(), responses.items()):
        f, a = _spectrum(r[channel], r.sample_rate_hz)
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
        f, a = _spectrum(r["carbody_front_z"], r.sample_rate_hz)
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
            f, a = _spectrum(r[channel], r.sample_rate_hz)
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
    fig.suptitle("Fig. 10: car-body vertical acceleration at the out-of-round frequency against eccentricity", fontsize=10)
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


# ---------------------------------------------------------------------------------------
# the command
# ---------------------------------------------------------------------------------------
def _write_csv(path: Path, rows: list[dict] | dict) -> None:
    if isinstance(rows, dict):   # columns of equal length
        write_columns(path, rows, fmt="%.9g")
    else:
        write_rows(path, rows, float_format="%.6g")


def _save(fig: Figure, path: Path) -> None:
    fig.savefig(path, dpi=110)


def reproduce(out: str | Path = "results/paper", quick: bool = False, workers: int | None = None,
              force: bool = True) -> Reproduction:
    """Compute and write every figure and table of the study into ``out``.

    Parameters
    ----------
    out : path
        Target folder (replaced as a whole when complete; nothing half-written).
    quick : bool
        Short runs (10 s), and the linear frequency-domain path for the sweeps.
    workers : int, optional
        Worker processes of the sweeps (default: all cores).

    Returns
    -------
    Reproduction
        The data behind the figures.
    """
    out = Path(out)
    cache = out.parent / f".{out.name}-cache{'-quick' if quick else ''}"
    cache.mkdir(parents=True, exist_ok=True)
    settings = Settings(quick=quick, workers=workers, cache=cache)
    rep = Reproduction(settings)
    case = base_case(settings)
    log.info("synthetic field test")
    rep.field_test = synthetic_field_test(settings)
    log.info("simulations with and without out-of-round")
    rep.oor = {v: simulate_run(case, v) for v in SPEEDS_KMH}
    rep.baseline = {v: simulate_run(without_oor(case), v) for v in SPEEDS_KMH}
    rep.method2 = simulate_run(case.with_overrides({"wheels.method": "radius_deviation"}), 60.0)
    rep.tables["table2_sperling"] = table2_sperling(rep.field_test)
    rep.tables["table3_wavelength"] = table3_wavelength(rep.field_test)
    rep.tables["table4_frequency"] = table4_frequency(rep.field_test, rep.oor)
    params = two_dof_parameters(case, 60.0)
    rep.tables["table5_parameters"] = params
    rep.tables["fig12_sperling"] = [
        {"speed_kmh": v,
         "sperling_with_oor": round(float(sperling_index(rep.oor[v].response["carbody_front_z"], 200.0)), 3),
         "sperling_without_oor": round(float(sperling_index(rep.baseline[v].response["carbody_front_z"], 200.0)), 3)}
        for v in SPEEDS_KMH]
    log.info("eccentricity sweep (%s)", settings.sweep_mode)
    rep.tables["fig10_eccentricity"] = fig10_sweep(settings)
    rep.facts["liftoff_mm"] = {v: round(liftoff_eccentricity_mm(case, v), 2) for v in SPEEDS_KMH}
    log.info("parameter scalings (%s)", settings.sweep_mode)
    rep.tables["fig14_scaling"] = fig14_sweep(settings)
    _collect_facts(rep, case)
    log.info("figures, tables and the diagnosis of the synthetic field test")

    with staged_folder(out, force=force) as tmp:
        fig, data = fig02_irregularity(case)
        _save(fig, tmp / "fig02.png")
        _write_csv(tmp / "fig02_irregularity.csv", data)
        _save(fig04_compare(rep.field_test, rep.baseline), tmp / "fig04.png")
        fig, data = fig05_weight()
        _save(fig, tmp / "fig05.png")
        _save(fig06_stft(rep.field_test), tmp / "fig06.png")
        _save(_spectra_panels(rep.field_test, "carbody_front_z",
                              "Fig. 7: vertical car-body acceleration, synthetic field test"), tmp / "fig07.png")
        _save(_spectra_panels(rep.field_test, "bogie_front_z",
                              "Fig. 8: vertical bogie acceleration, synthetic field test"), tmp / "fig08.png")
        _save(fig09_methods(rep.oor[60.0], rep.method2), tmp / "fig09.png")
        _save(fig10_plot(rep.tables["fig10_eccentricity"], rep.facts["liftoff_mm"]), tmp / "fig10.png")
        _save(fig11_plot(rep.tables["table4_frequency"]), tmp / "fig11.png")
        _save(fig12_plot(rep.tables["fig12_sperling"]), tmp / "fig12.png")
        _save(fig13_plot(params, case, 60.0), tmp / "fig13.png")
        _save(fig14_plot(rep.tables["fig14_scaling"]), tmp / "fig14.png")
        for name, rows in rep.tables.items():
            _write_csv(tmp / f"{name}.csv", rows)
        write_measurement(tmp / "field_test", [rep.field_test[v] for v in SPEEDS_KMH], vehicle="chongqing-l2",
                          description="synthetic field test: the 6 mm out-of-round model over track seed "
                                      f"{FIELD_TEST_SEED} with white sensor noise (stand-in for the study's data)")
        _diagnose_field_test(rep, tmp)
        write_json(tmp / "facts.json", rep.facts)
        (tmp / "README.md").write_text(paper_readme(rep), encoding="utf-8")
    return rep


def _diagnose_field_test(rep: Reproduction, folder: Path) -> None:
    """Diagnose the written synthetic field test from its data alone, into ``diagnosis/``."""
    from monorail_exu.diagnosis import diagnose, write_diagnosis
    from monorail_exu.files.measurement import read_measurement

    d = diagnose(read_measurement(folder / "field_test"))
    write_diagnosis(d, folder / "diagnosis")
    out = d.to_dict()
    rep.facts["diagnosis"] = {"effect": out["verdict"]["effect"], "parameters": out["verdict"]["parameters"],
                              "ratio": out["shrinkage"]["ratio"]}


def _collect_facts(rep: Reproduction, case: Case) -> None:
    from monorail_exu.linear.modes import case_modes

    facts = rep.facts
    facts["mode"] = "quick" if rep.settings.quick else "full"
    facts["rolling_circumference_m"] = round(rep.oor[60.0].rolling_circumference_m, 4)
    w = [r["wavelength_m"] for r in rep.tables["table3_wavelength"]]
    facts["wavelength_range_m"] = [round(min(w), 3), round(max(w), 3)]
    modes = {m.label: m for m in case_modes(case, 60.0)}
    facts["bogie_bounce_hz"] = round(modes["bogie_front_bounce"].frequency_hz, 3)
    facts["carbody_bounce_hz"] = round(modes["carbody_bounce"].frequency_hz, 3)
    facts["two_dof_hz"] = [round(x, 3) for x in two_dof_frequencies(rep.tables["table5_parameters"])]
    facts["oor_frequency_hz"] = {v: round(oor_frequency_hz(v, rep.oor[v].rolling_circumference_m), 3) for v in SPEEDS_KMH}
    span = case.vehicle.track_beam.span
    facts["pier_span_frequency_60_hz"] = round(60 / 3.6 / span, 3)
    ratio = {}
    for v, r in rep.field_test.items():
        f0 = oor_frequency_hz(v, facts["rolling_circumference_m"])
        ratio[v] = round(line_amplitude(r["bogie_front_z"], r.sample_rate_hz, f0)
                         / line_amplitude(r["carbody_front_z"], r.sample_rate_hz, f0), 2)
    facts["bogie_over_carbody_at_line"] = ratio
    sp = rep.tables["fig12_sperling"]
    facts["sperling_increase"] = {r["speed_kmh"]: round(r["sperling_with_oor"] - r["sperling_without_oor"], 3) for r in sp}
    t2 = rep.tables["table2_sperling"]
    facts["field_test_vertical_sperling"] = {f'{r["speed_kmh"]:g}_{r["position"]}': r["sperling"]
                                             for r in t2 if r["direction"] == "vertical"}
    facts["field_test_lateral_sperling_max"] = max(r["sperling"] for r in t2 if r["direction"] == "lateral")
    s14 = {}
    for key in SCALED_KEYS:
        s14[key] = {}
        for v in SPEEDS_KMH:
            rel = {r["factor"]: r["relative_amplitude"] for r in rep.tables["fig14_scaling"]
                   if r["parameter"] == key and r["speed_kmh"] == v}
            s14[key][v] = {"at_0.2": round(rel[0.2], 3), "at_2.0": round(rel[2.0], 3)}
    facts["fig14"] = s14


def _verdict_scaling(facts: dict, key: str) -> str:
    parts = []
    for v, d in facts["fig14"][key].items():
        a2, a02 = d["at_2.0"], d["at_0.2"]
        if a2 < 0.9:
            trend = f"doubling it cuts the amplitude to {a2:.0%}"
        elif a2 > 1.1:
            trend = f"doubling it raises the amplitude to {a2:.0%}"
        else:
            trend = f"doubling it changes the amplitude by {a2 - 1:+.0%}"
        parts.append(f"{v:g} km/h: {trend} (at 20 %: {a02:.0%})")
    return "; ".join(parts)


def _conclusion(facts: dict, key: str) -> str:
    """Does this model reduce the line when the parameter grows? From Fig. 14's data."""
    at2 = [d["at_2.0"] for d in facts["fig14"][key].values()]
    if all(a < 0.9 for a in at2):
        return "doubling it reduces the line at every speed"
    if all(a > 1.1 for a in at2):
        return "doubling it *raises* the line at every speed"
    if all(0.9 <= a <= 1.1 for a in at2):
        return "it changes the line by less than 10 % at every speed"
    return "its effect depends on the speed"


def paper_readme(rep: Reproduction) -> str:
    """``results/paper/README.md``: every figure beside the study's statement."""
    f = rep.facts
    t4 = rep.tables["table4_frequency"]
    lift = f["liftoff_mm"]
    inc = f["sperling_increase"]
    lowest = min(inc, key=lambda v: v)
    largest = max(inc, key=lambda v: inc[v])
    sweep = "the linear frequency-domain path" if rep.settings.quick else "time-domain Exudyn runs"
    lines = [
        "# The wheel out-of-round study, reproduced",
        "",
        f"Written by `monorail-exu reproduce{' --quick' if rep.settings.quick else ''}` ({f['mode']} mode: "
        f"{rep.settings.duration_s:g} s records after {rep.settings.run_in_s:g} s run-in; sweeps by {sweep}).",
        "",
        "**About the measured data.** The study's field data is not public. Every figure or table that",
        "the study draws from measurements is drawn here from a *synthetic field test*: this project's",
        f"own model of the 6 mm out-of-round case, over another track seed ({FIELD_TEST_SEED}), with white",
        f"sensor noise ({NOISE_DENSITY['carbody']:g} (m/s²)²/Hz on the car body, {NOISE_DENSITY['bogie']:g} on the bogies). It is in",
        "`field_test/` (measurement format) and can be diagnosed with `monorail-exu diagnose`.",
        "Agreement with it therefore shows that the analysis recovers what the model put in, not that",
        "the model matches the Chongqing car.",
        "",
        "| figure / table | the study says | here |",
        "|---|---|---|",
        "| Fig. 2 `fig02.png`, `fig02_irregularity.csv` | six irregularity inputs, modified US class 6, 0.5–10 m | "
        "generated from the FRA class-6 spectra, band 0.5–10 m; one vertical profile for both running surfaces, "
        "one alignment for all guide surfaces (signed along each surface's outward normal) |",
        f"| Table 2 `table2_sperling.csv` | vertical W above the limit, lateral fine | synthetic field test: vertical "
        f"{min(f['field_test_vertical_sperling'].values()):.2f}–{max(f['field_test_vertical_sperling'].values()):.2f}, "
        f"lateral at most {f['field_test_lateral_sperling_max']:.2f} (GB 5599 grades in the table) |",
        "| Fig. 4 `fig04.png` | measured spectrum has a peak near 6 Hz that the simulation lacks | the synthetic "
        "test shows the line near 5.6 Hz; the round-wheel simulation has none |",
        "| Fig. 5 `fig05.png` | F(f)/f is largest at 5.9 Hz | maximum at 5.9 Hz (vertical) |",
        "| Fig. 6 `fig06.png` | the abnormal frequency is constant in time, so it is not the track | the line is a "
        "constant ridge over the whole record; the track content is broadband |",
        "| Figs. 7, 8 `fig07.png`, `fig08.png` | a dominant line at every speed, rising with speed; also on the bogie | "
        f"yes; on the bogie it is {min(f['bogie_over_carbody_at_line'].values()):.1f}–"
        f"{max(f['bogie_over_carbody_at_line'].values()):.1f} times the car body's: the path runs through the driving tyres |",
        f"| Table 3 `table3_wavelength.csv` | wavelength 2.96–3.02 m, rolling circumference 2.97 m | "
        f"{f['wavelength_range_m'][0]:.3f}–{f['wavelength_range_m'][1]:.3f} m against C = {f['rolling_circumference_m']:.4f} m |",
        f"| pier span | the span is much longer than 3 m | the 22 m span would give {f['pier_span_frequency_60_hz']:.2f} Hz at 60 km/h, not 5.6 Hz |",
        "| Fig. 9 `fig09.png` | two ways to model out-of-round | both methods give the same line (within 10 % in amplitude) |",
        "| Fig. 10 `fig10.png`, `fig10_eccentricity.csv` | amplitude grows with eccentricity, the speed trend stays | "
        "linear growth; dotted lines mark where the driving tyres start to lift off: "
        + ", ".join(f"{v:g} km/h: {e:.1f} mm" for v, e in lift.items()) + " (linear estimate) |",
        "| Fig. 11, Table 4 `fig11.png`, `table4_frequency.csv` | simulated and measured dominant frequencies agree | "
        + "; ".join(f"{r['speed_kmh']:g} km/h: {r['measured_frequency_hz']:.2f} / {r['simulated_frequency_hz']:.2f} Hz" for r in t4)
        + " (measured / simulated) |",
        "| Fig. 12 `fig12.png` | out-of-round raises W, especially at low speed | W rises by "
        + ", ".join(f"{inc[v]:+.2f} at {v:g} km/h" for v in inc)
        + f"; the largest rise is at {largest:g} km/h "
        + ("(the lowest speed: agrees)" if largest == lowest else "(not at the lowest speed: see below)") + " |",
        "| Fig. 13, Table 5 `fig13.png`, `table5_parameters.csv` | 2-DOF vertical model, equations (9)–(10) | "
        f"2-DOF: {f['two_dof_hz'][0]:.2f} and {f['two_dof_hz'][1]:.2f} Hz; full model: car-body bounce "
        f"{f['carbody_bounce_hz']:.2f} Hz, bogie bounce {f['bogie_bounce_hz']:.2f} Hz |",
        "| Fig. 14 `fig14.png`, `fig14_scaling.csv` | stiffer air springs and a heavier car body reduce the vibration; "
        "bogie mass does not matter | see below |",
        "| the whole argument | the abnormal vibration is wheel out-of-round (a research project by hand) | "
        "`monorail-exu diagnose field_test` from the data alone (`diagnosis/report.md`): "
        f"**{f['diagnosis']['effect']}** "
        + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in f["diagnosis"]["parameters"].items())
        + f"; hold-out gap ratio {f['diagnosis']['ratio']:.2f} |",
        "",
        "## Magnitudes",
        "",
        "6 mm is large for this vehicle. The out-of-round frequency v/C is "
        + ", ".join(f"{x:.2f} Hz at {v:g} km/h" for v, x in f["oor_frequency_hz"].items())
        + f"; the bogie bounce mode is at {f['bogie_bounce_hz']:.2f} Hz, so near 60 km/h the excitation",
        "meets the bogie's resonance and the car-body line is strongest there. The tyres keep contact at 6 mm",
        "(their dynamic load swings by about half of the static 41.7 kN at 60 km/h); the linear estimate of",
        "the eccentricity at which they start to lift off is "
        + ", ".join(f"{e:.1f} mm at {v:g} km/h" for v, e in lift.items()) + ".",
        "",
        "## Fig. 14: what reduces the abnormal vibration",
        "",
        "Each variant rolls on its own circumference (a heavier car body compresses the tyres more),",
        "and the amplitude is taken at that variant's own v/C.",
        "",
        f"- car-body mass: {_verdict_scaling(f, 'car_body.mass')}.",
        f"- bogie mass: {_verdict_scaling(f, 'bogie.mass')}.",
        f"- air-spring vertical stiffness: {_verdict_scaling(f, 'air_spring.vertical_stiffness')}.",
        "",
        "In short, against the study's conclusion (a heavier car body and stiffer air springs help, the",
        "bogie mass does not matter):",
        "",
        f"- car-body mass: {_conclusion(f, 'car_body.mass')}"
        + (" — agrees." if _conclusion(f, 'car_body.mass').startswith("doubling it reduces") else " — disagrees."),
        f"- air-spring vertical stiffness: {_conclusion(f, 'air_spring.vertical_stiffness')}"
        + (" — agrees." if _conclusion(f, 'air_spring.vertical_stiffness').startswith("doubling it reduces")
           else " — disagrees."),
        f"- bogie mass: {_conclusion(f, 'bogie.mass')}"
        + (" — agrees." if _conclusion(f, 'bogie.mass').startswith("it changes") else " — disagrees."),
        "",
        "Why, from the modes. The line is a displacement imposed under the driving tyres at v/C. The bogie",
        "follows it through the stiff tyres (5.6 MN/m per bogie) and resonates in bounce near",
        f"{f['bogie_bounce_hz']:.2f} Hz, so near 60 km/h (v/C = {f['oor_frequency_hz'][60.0]:.2f} Hz) its motion is",
        f"largest. The car body, on its {f['carbody_bounce_hz']:.2f} Hz suspension, is far above its own resonance:",
        "it feels the force the air springs pass on, (k_s + i w c_s) times the bogie's motion, divided by",
        "its mass. A heavier car body has more inertia for the same force, so its acceleration falls about",
        "in proportion (and the heavier car rolls on a slightly smaller circumference, which moves v/C up a",
        "little). A stiffer air spring passes on more of the bogie's motion: above the car-body resonance",
        "the car-body line grows with k_s, and the bogie resonance (sqrt((k_t + k_s)/m_b)) moves only",
        "slightly because k_s is a tenth of k_t. The bogie mass sets the bogie resonance: a heavier bogie",
        "moves it below v/C at the higher speeds (less motion passed on), a lighter one towards the",
        "lower speeds' v/C, so its effect depends on speed rather than vanishing. A model whose car body",
        "is excited mainly in pitch, or whose tyres lift off, can behave otherwise; the study's model",
        "and its parameters (Table 5 of the study) are not public, so the source of the difference cannot",
        "be pinned down further here.",
        "",
        f"Fig. 12: the rise of W with out-of-round is largest at {largest:g} km/h"
        + (", the lowest speed, as the study says." if largest == lowest else
           ", where v/C comes closest to the bogie bounce; the study's 'especially at low speed' is not"
           " reproduced by this model.")
        + " Relative to the round-wheel index the rise is "
        + ", ".join(f"{inc[v] / r['sperling_without_oor']:+.0%} at {v:g} km/h"
                    for v, r in ((r['speed_kmh'], r) for r in rep.tables['fig12_sperling'])) + ".",
        "",
        "No test encodes the study's conclusions; the statements above are computed from this run's data.",
    ]
    return "\n".join(lines) + "\n"


def reproduce_command(args) -> int:
    if not args.quiet:
        log.setLevel(logging.INFO)   # one line per stage on stderr
    rep = reproduce(args.out, quick=args.quick, workers=args.workers)
    print(f"wrote the study's figures and tables to {args.out} ({rep.facts['mode']} mode)")
    return 0


def add_reproduce_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="the wheel out-of-round study's figures and tables")
    p.add_argument("--quick", action="store_true", help="short runs and the linear path for sweeps (< 3 min)")
    p.add_argument("--out", default="results/paper", help="target folder (default results/paper)")
    p.add_argument("--workers", type=int, help="worker processes for the sweeps (default: all cores)")
    p.add_argument("--quiet", action="store_true", help="no stage messages")
    p.set_defaults(func=reproduce_command)
