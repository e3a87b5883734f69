"""The study's two-degree-of-freedom vertical model (its equations (9)-(10), Table 5)."""
from __future__ import annotations

import numpy as np

from monorail_exu.config.case import Case

STUDY = "the study's 2-DOF model"
ADDITION = "this project's addition to the study's 2-DOF model"


def two_dof_parameters(case: Case, speed_kmh: float) -> list[dict]:
    """Table 5: the study's vertical 2-DOF model (one bogie and its half car body).

    Every row names its ``source``: the study's model has the first six; the side tyres'
    vertical slip damping ``c_g`` is this project's addition to it (the guide and
    stabilizing tyres' C_alpha / v, which the full model has).
    """
    v = case.vehicle
    speed = speed_kmh / 3.6
    c_g = (v.guide_tyre.per_bogie * v.guide_tyre.cornering_stiffness
           + v.stabilizing_tyre.per_bogie * v.stabilizing_tyre.cornering_stiffness) / speed
    return [
        {"symbol": "m_c", "parameter": "car body mass per bogie",
         "value": v.car_body.mass / v.bogie.count, "unit": "kg", "source": STUDY},
        {"symbol": "m_b", "parameter": "bogie frame mass", "value": v.bogie.mass, "unit": "kg", "source": STUDY},
        {"symbol": "k_s", "parameter": "air-spring vertical stiffness, 2 springs",
         "value": 2 * v.air_spring.vertical_stiffness, "unit": "N/m", "source": STUDY},
        {"symbol": "c_s", "parameter": "air-spring vertical damping, 2 springs",
         "value": 2 * v.air_spring.vertical_damping, "unit": "N s/m", "source": STUDY},
        {"symbol": "k_t", "parameter": "driving-tyre radial stiffness, 4 tyres",
         "value": 4 * v.driving_tyre.vertical_stiffness, "unit": "N/m", "source": STUDY},
        {"symbol": "c_t", "parameter": "driving-tyre radial damping, 4 tyres",
         "value": 4 * v.driving_tyre.vertical_damping, "unit": "N s/m", "source": STUDY},
        {"symbol": "c_g",
         "parameter": f"guide/stabilizing tyre vertical slip damping 6 C_alpha/v at {speed_kmh:g} km/h",
         "value": round(c_g, 1), "unit": "N s/m", "source": ADDITION},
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
    """Undamped natural frequencies of equations (9)-(10), Hz (c_s, c_t, c_g set to zero)."""
    p = {r["symbol"]: r["value"] for r in params}
    a, b, c = p["m_c"] * p["m_b"], -(p["m_c"] * (p["k_s"] + p["k_t"]) + p["m_b"] * p["k_s"]), p["k_s"] * p["k_t"]
    w2 = np.sort(np.roots([a, b, c]).real)
    return tuple(float(x) for x in np.sqrt(w2) / (2 * np.pi))

