"""First vertical bending mode of the car body (free-free uniform beam).

The car body's rigid motion is an Exudyn rigid body; its first vertical bending
mode adds one modal coordinate eta (m, the deflection at the car ends). A point at
longitudinal position x moves vertically by phi(x) eta on top of the rigid motion.
The mode couples to the bogies through the air springs' vertical stiffness and
damping, so the linear coupling terms are constant matrices.

Mode shape: phi(s) = [cosh(b s) + cos(b s) - sigma (sinh(b s) + sin(b s))] / 2 with
s = x + L/2 in [0, L], b L = 4.7300 and sigma = 0.98250 (free-free beam, Blevins,
Formulas for Natural Frequency and Mode Shape, Table 8-1), normalised to 1 at the
ends: phi(0) = phi(L) = 1, phi at mid-car = -0.607, nodes at 0.224 L and 0.776 L.
For a uniform beam of mass m the modal mass is m / 4 with this normalisation.
"""
from __future__ import annotations

import numpy as np

BETA_L = 4.730040745
SIGMA = 0.982502215


def mode_shape(x, length: float):
    """phi(x) of the first free-free bending mode, x from mid-car in m, 1 at the ends."""
    s = np.asarray(x, dtype=float) + length / 2
    b = BETA_L / length
    return 0.5 * (np.cosh(b * s) + np.cos(b * s) - SIGMA * (np.sinh(b * s) + np.sin(b * s)))


def modal_mass(car_body_mass: float, length: float, samples: int = 2001) -> float:
    """m / L * integral of phi^2 over the length, kg (m / 4 for the uniform beam)."""
    x = np.linspace(-length / 2, length / 2, samples)
    return float(car_body_mass / length * np.trapezoid(mode_shape(x, length) ** 2, x))
