"""Linearization of the Exudyn model about static equilibrium.

Mass, damping and stiffness, the generalized forces of the tyre surface inputs, the
sensor (channel) rows and a label per coordinate: everything that needs the Exudyn
system. The frequency response and the modes built on them are in
:mod:`monorail_exu.linear`.

The tyre slip forces make the damping depend on speed (C_alpha / v per tyre), so a
linear model belongs to one speed.
"""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np

from monorail_exu.model.builder import Model
from monorail_exu.model.layout import BOGIES
from monorail_exu.model.solver import SolverSettings, simulation_settings

DOF_NAMES = ("surge", "lateral", "bounce", "roll", "pitch", "yaw")


@dataclass
class LinearModel:
    """M q'' + C q' + K q = f about static equilibrium, all coordinates of the model.

    Attributes
    ----------
    M, C, K : ndarray, shape (n, n)
        kg (kg m^2), N s/m, N/m and their rotational counterparts.
    labels : list of str
        ``carbody_bounce``, ``bogie_front_pitch``, ``spin_3`` ... per coordinate (a train's
        ``car<k>_carbody_bounce``, ``car<k>_spin_3``).
    speed : float
        m/s.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    labels: list[str]
    speed: float


def coordinate_labels(model: Model) -> list[str]:
    """A label for every ODE2 coordinate of the model's system."""
    mbs = model.mbs
    n = mbs.systemData.ODE2Size()
    labels = [""] * n
    cars = model.car_nodes if model.train is not None else [model.body_nodes]
    for c, car in enumerate(cars):   # a train's bodies named car<k>_<body>_<motion>
        prefix = "" if model.train is None else f"car{c + 1}_"
        nodes = [("carbody", car["carbody"])]
        nodes += [(f"bogie_{BOGIES[i]}", node) for i, node in enumerate(car["bogies"])]
        for body, node in nodes:
            start = mbs.GetNodeODE2Index(node)
            for k, dof in enumerate(DOF_NAMES):
                labels[start + k] = f"{prefix}{body}_{dof}"
    start = mbs.GetNodeODE2Index(model.body_nodes["spin"])
    per_car = model.tyres.n_spin // model.n_cars
    for k in range(model.tyres.n_spin):
        labels[start + k] = f"spin_{k}" if model.train is None else f"car{k // per_car + 1}_spin_{k % per_car}"
    tyres = model.tyres
    lag_names = [f"lag_{tyres.names[i]}" for i in tyres.lag_lat] + [f"lag_x_{tyres.names[i]}" for i in tyres.lag_lon]
    for k, name in zip(np.asarray(model.tyre_coordinates)[tyres.lag], lag_names):
        labels[int(k)] = name
    if model.bending is not None:
        labels[mbs.GetNodeODE2Index(model.bending["node"])] = "carbody_bending"
    if model.reservoir is not None:
        start = mbs.GetNodeODE2Index(model.reservoir["node"])
        for k, name in enumerate(model.reservoir["names"]):
            labels[start + k] = name
    return labels


def linearize(model: Model) -> LinearModel:
    """Mass, damping and stiffness of the model about its current (static) state.

    Uses Exudyn's ``ComputeLinearizedSystem``; the tyre element contributes its
    linearization (radial springs, slip damping, steering terms).
    """
    ss = simulation_settings(SolverSettings(), 1.0)
    M, K, D = exu.ComputeLinearizedSystem(model.mbs, ss)[:3]
    return LinearModel(np.asarray(M), np.asarray(D), np.asarray(K), coordinate_labels(model), model.speed)


def input_matrices(model: Model, radius: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Generalized force per unit surface input (or, with ``radius``, per unit radius
    deviation, see :meth:`~monorail_exu.model.tyres.RollingTyreSet.input_matrices`) under
    each tyre, in system coordinates.

    Returns
    -------
    B, Bd : ndarray, shape (n, n_tyres)
        Force per m of surface displacement and per m/s of its rate along each tyre's
        outward normal (tyre order of ``model.tyres.names``), linearized about static
        equilibrium: M q'' + C q' + K q = B u + Bd u'.
    """
    return tyre_input_matrices(model.tyres, model.tyre_coordinates, model.mbs.systemData.ODE2Size(), radius)


def tyre_input_matrices(tyres, coordinates, n: int, radius: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """:func:`input_matrices` from the tyre set, its system coordinates and the system size n."""
    b, bd = tyres.input_matrices(radius)
    B = np.zeros((n, tyres.n))
    Bd = np.zeros((n, tyres.n))
    B[coordinates] = b
    Bd[coordinates] = bd
    return B, Bd


def sensor_matrix(model: Model, sensor: str) -> np.ndarray:
    """Displacement (x, y, z) of a sensor point per system coordinate, shape (3, n).

    Small-rotation rigid-body kinematics: u_p = u + theta x r, with r the sensor's
    arm from its body's centre of gravity. Accelerations follow as -omega^2 times it.
    """
    from monorail_exu.model.layout import bogie_cogs, carbody_cog, sensor_body

    mbs = model.mbs
    n = mbs.systemData.ODE2Size()
    body, b = sensor_body(sensor)
    if body == "carbody":
        node, cog = model.body_nodes["carbody"], carbody_cog(model.vehicle)
    else:
        node, cog = model.body_nodes["bogies"][b], bogie_cogs(model.vehicle)[b]
    r = np.asarray(model.vehicle.sensors[sensor]) - cog
    start = mbs.GetNodeODE2Index(node)
    out = np.zeros((3, n))
    out[:, start:start + 3] = np.eye(3)
    # theta x r = -r x theta: the skew matrix of -r
    out[:, start + 3:start + 6] = -np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    if model.bending is not None and sensor in model.bending["shape"]:
        out[2, mbs.GetNodeODE2Index(model.bending["node"])] = model.bending["shape"][sensor]
    return out


def channel_matrix(model: Model, channels: list[str]) -> np.ndarray:
    """Displacement per system coordinate of each channel ``<sensor>_<axis>``, (n_ch, n).

    Raises
    ------
    ValueError
        A channel that is not an axis of one of the vehicle's sensors.
    """
    rows = {}
    out = []
    for ch in channels:
        sensor, _, axis = ch.rpartition("_")
        if sensor not in model.vehicle.sensors or axis not in "xyz" or len(axis) != 1:
            raise ValueError(f"unknown channel '{ch}' (sensors: {', '.join(model.vehicle.sensors)})")
        if sensor not in rows:
            rows[sensor] = sensor_matrix(model, sensor)
        out.append(rows[sensor]["xyz".index(axis)])
    return np.array(out)
