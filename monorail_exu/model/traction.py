"""Traction and braking in a run at varying speed: the drive torque the speed profile needs.

The vehicle runs in a frame that moves with its car centre; when that frame accelerates at
a(t) (:mod:`monorail_exu.inputs.motion`), every body carries the frame's inertial load
-m_i a(t) along x, and the driving tyres' spin, measured as a deviation phi from the
nominal rolling angle s(t) / R, carries the nominal spin's inertia -J a(t) / R.

The drive torque is feed-forward from the profile: per driving tyre (loaded radius R_j,
spin inertia J, n_d driving tyres, M the car body's and bogies' mass)

    T_j(t) = a(t) (R_j M / n_d + J / R_j),

the torque that accelerates the vehicle's mass through the tyre's longitudinal force
f_x = M a / n_d and its own spin. It reaches the bogies only through the tyres' slip (the
Fiala law, :mod:`monorail_exu.model.tyres`): in a steady acceleration the spin's equation
J phi'' = T_j - J a / R_j - R_j f_x - (soft restraint) holds phi'' = 0 at
sum f_x = M a, and the longitudinal forces at the running surface against the inertial
loads at the bodies' heights pitch the car body and move load between the axles.
"""
from __future__ import annotations

import numpy as np


def drive_torque_per_acceleration(vehicle, tyres) -> np.ndarray:
    """Drive torque per unit acceleration of each driving tyre, N m / (m/s^2).

    Parameters
    ----------
    vehicle : Vehicle
    tyres : RollingTyreSet

    Returns
    -------
    ndarray, shape (n_driving,)
        R_j M / n_d + J / R_j (module docstring).
    """
    r = tyres.r_roll[tyres.driving]
    return r * vehicle.total_mass / len(r) + vehicle.driving_tyre.spin_inertia / r


def spin_load_per_acceleration(vehicle, tyres) -> np.ndarray:
    """Generalized force on each driving tyre's spin deviation per unit acceleration, N m / (m/s^2).

    The drive torque less the nominal spin's inertia J / R_j: what the step kernel adds to
    the spin coordinates' force, a(t) times this (:mod:`monorail_exu.model.step_kernel`).
    """
    r = tyres.r_roll[tyres.driving]
    return drive_torque_per_acceleration(vehicle, tyres) - vehicle.driving_tyre.spin_inertia / r
