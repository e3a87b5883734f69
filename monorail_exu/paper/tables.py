"""The study's tables computed from the runs: Sperling indices, wavelengths, dominant
frequencies, and the linear lift-off estimate of Fig. 10."""
from __future__ import annotations

import numpy as np

from monorail_exu.analysis.spectra import amplitude_spectrum, dominant_peak, wavelength
from monorail_exu.analysis.sperling import sperling_grade, sperling_index
from monorail_exu.config.case import Case
from monorail_exu.paper.settings import SPEEDS_KMH
from monorail_exu.response import Response
from monorail_exu.simulation.metrics import oor_frequency_hz


def abnormal_frequency(response: Response, channel: str = "carbody_front_z", band=(2.5, 12.0)) -> float:
    """Frequency of the strongest line of a channel in ``band`` (Hz)."""
    f, a = amplitude_spectrum(response[channel], response.sample_rate_hz, window="hann")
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
        rows.append({"speed_kmh": v, "frequency_hz": round(f, 4),
                     "wavelength_m": round(float(wavelength(v / 3.6, f)), 4)})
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


def liftoff_eccentricity_mm(case: Case, speed_kmh: float) -> float:
    """Eccentricity (mm, in phase on all driving tyres) at which the dynamic normal force of
    the most loaded-off driving tyre reaches its static load, from the linear model (the
    track's contribution neglected)."""
    from monorail_exu.model.from_case import model_for_case
    from monorail_exu.model.linearize import input_matrices, linearize

    model = model_for_case(case, speed_kmh)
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


