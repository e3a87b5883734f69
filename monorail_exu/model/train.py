"""A train of cars: where each car sits, its tyres among the train's, and the couplers (no Exudyn here).

A train is N cars of one vehicle, car 1 leading. Every car is the full vehicle built by the same
builder (:func:`~monorail_exu.model.builder.build_model`), its bodies placed at its own position
along the beam: car k's centre is (k - 1) d behind car 1's (d the car spacing, centre to centre), so
each of its tyres reads the track (:func:`~monorail_exu.inputs.excitation.tabulate_inputs`) at its
own position, (k - 1) d / v later than the same tyre of car 1. All cars' tyres form one
:class:`~monorail_exu.model.tyres.RollingTyreSet`, car after car (bogie b of car k is the set's bogie
2 (k - 1) + b, its spin coordinates follow car k - 1's), so that one call of the compiled tyre
kernel per step serves the whole train.

A coupler joins the rear end of car k to the front end of car k + 1: a spring-damper per axis
(longitudinal, lateral, vertical: Exudyn's Cartesian spring-damper) at the middle of the gap
between the two car bodies, at the coupler height, each car body holding its end on a rigid arm.
Its force is k e + c e' with e the relative displacement of the two arm ends; along the train it
is reported positive in tension (draft), negative in compression (buff).

In a run at varying speed the motored cars (``train.powered``, default all) share the train's
traction (:func:`train_traction`); the others are pulled and pushed through the couplers.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from monorail_exu.config.vehicle import Coupler, Vehicle
from monorail_exu.model.tyres import TyreSpec


@dataclass(frozen=True)
class Train:
    """The cars and couplers of a train.

    Attributes
    ----------
    cars : int
        Number of cars, car 1 leading.
    spacing : float
        Distance between adjacent car centres, m.
    coupler : Coupler
        The couplers' stiffness (N/m), damping (N s/m), height (m) and slack (mm), all alike.
    powered : tuple of int, optional
        The motored cars (1-based) that share a speed profile's traction; None: every car.
    """

    cars: int
    spacing: float
    coupler: Coupler
    powered: tuple[int, ...] | None = None

    @property
    def powered_cars(self) -> list[int]:
        """The motored cars, 1-based (default every car)."""
        return list(self.powered) if self.powered is not None else list(range(1, self.cars + 1))

    @property
    def offsets(self) -> np.ndarray:
        """Longitudinal position of each car's centre relative to car 1's, m: 0, -d, -2 d, ..."""
        return -self.spacing * np.arange(self.cars)

    @property
    def couplers(self) -> list[tuple[int, int]]:
        """The coupled pairs, 1-based: (1, 2), (2, 3), ..."""
        return [(k, k + 1) for k in range(1, self.cars)]


def train_of(vehicle: Vehicle, section) -> Train:
    """A case's ``train`` section resolved against its vehicle (:class:`Train`): the spacing defaults to
    ``car_body.length + coupler.gap``, each coupler key absent from the section to the vehicle's."""
    spacing = section.car_spacing_m or vehicle.car_body.length + vehicle.coupler.gap
    changes = {k: v for k, v in section.coupler.model_dump().items() if v is not None}
    powered = tuple(section.powered) if section.powered is not None else None
    return Train(section.cars, float(spacing), vehicle.coupler.model_copy(update=changes), powered)


def car_prefix(k: int | None) -> str:
    """The channel prefix of car k (1-based) of a train, ``car<k>_`` (the measurement format's Trains
    section); "" for the one car of a case without a train (k None)."""
    return "" if k is None else f"car{k}_"


def train_tyres(car_tyres: list[list[TyreSpec]], offsets, n_bogies: int) -> list[TyreSpec]:
    """All cars' tyres as one list, car after car, each car's as in its own layout.

    Parameters
    ----------
    car_tyres : list of list of TyreSpec
        Each car's tyres (:func:`~monorail_exu.model.layout.tyre_layout`, with the case's worn tyres).
    offsets : array_like, shape (cars,)
        Each car's centre relative to car 1's, m (:attr:`Train.offsets`).
    n_bogies : int
        Bogies per car.

    Returns
    -------
    list of TyreSpec
        Copies: car k's tyres named ``car<k>_<name>``, their contact points moved by its offset along x,
        their bogie indices raised by (k - 1) n_bogies and their spin indices by the spin coordinates of
        the cars ahead.
    """
    out: list[TyreSpec] = []
    spin0 = 0
    for k, (tyres, x) in enumerate(zip(car_tyres, offsets)):
        n_spin = 1 + max((t.spin_index for t in tyres), default=-1)
        for t in tyres:
            out.append(replace(t, name=f"{car_prefix(k + 1)}{t.name}", bogie=t.bogie + k * n_bogies,
                               contact=np.asarray(t.contact, dtype=float) + np.array([x, 0.0, 0.0]),
                               spin_index=t.spin_index + spin0 if t.spin_index >= 0 else t.spin_index))
        spin0 += n_spin
    return out


def coupler_point(vehicle: Vehicle, train: Train, k: int) -> np.ndarray:
    """Where the coupler behind car k (1-based) acts, m, in the frame of car 1's centre: the middle of the
    gap between car k's and car k + 1's car bodies, at the coupler height."""
    x = train.offsets[k - 1] - train.spacing / 2
    return np.array([x, 0.0, train.coupler.height])


def coupler_stiffness(train: Train) -> tuple[np.ndarray, np.ndarray]:
    """The couplers' stiffness (N/m) and damping (N s/m) along x, y, z."""
    c = train.coupler
    return (np.array([c.longitudinal_stiffness, c.lateral_stiffness, c.vertical_stiffness]),
            np.array([c.longitudinal_damping, c.lateral_damping, c.vertical_damping]))


def powered_driving_tyres(tyres, train: Train, n_per_car: int) -> np.ndarray:
    """Which of a train's driving tyres (``tyres``: its :class:`~monorail_exu.model.tyres.RollingTyreSet`) are
    on a motored car (:attr:`Train.powered`), bool per driving tyre, shape (n_driving,); ``n_per_car``: tyres
    per car."""
    car = tyres.driving // n_per_car + 1
    return np.isin(car, train.powered_cars)


def train_traction(vehicle: Vehicle, tyres, train: Train, n_per_car: int):
    """The drive torque of a train's motored cars in a run at varying speed, as the step kernel takes it
    (:func:`~monorail_exu.model.traction.spin_load_per_acceleration`, ``resistance_torques``, one car's
    counterparts).

    The motored cars' driving tyres (n_p of them, loaded radii R_i) share the traction of the whole
    train: per unit acceleration the torque sum_i R_i (N M + sum_u J_u / R_u^2) / n_p on each motored
    spin coordinate (beside its own J_a / R_a, which cancels its nominal spin's inertia), N M the
    train's mass and J_u / R_u^2 the surge mass of each unmotored spin coordinate, whose wheels the
    motored cars also spin up through the couplers and the unmotored tyres' slip (those coordinates
    carry -J_u a / R_u alone). The running resistance likewise: the motored tyres carry the drag of
    every car, the rolling resistance of every side tyre and of the unmotored driving tyres, and their
    own rolling moments c_rr F_i R_i.

    Returns
    -------
    spin_load : ndarray, shape (n_spin,)
        N m / (m/s^2).
    (drag, rolling) : (ndarray, ndarray), shape (n_spin,) each
        N m / (m/s)^2 and N m at full rolling start-up.
    """
    from monorail_exu.model.resistance import drag_per_speed_squared, side_tyre_rolling_load, static_loads

    d = tyres.driving
    powered = powered_driving_tyres(tyres, train, n_per_car)
    r = tyres.r_roll[d]
    n_p = int(np.count_nonzero(powered))
    spin_powered = np.zeros(tyres.n_spin, dtype=bool)
    spin_powered[tyres.spin_of[powered]] = True
    unpowered_surge = float(np.sum((tyres.spin_inertia / tyres.spin_radius**2)[~spin_powered]))
    mass = train.cars * vehicle.total_mass + unpowered_surge

    def shared(total):   # sum_i R_i total / n_p over each spin's motored tyres (as one car's, r * total / n)
        return np.bincount(tyres.spin_of, np.where(powered, r * total / n_p, 0.0), minlength=tyres.n_spin)

    spin_load = shared(mass) - np.where(spin_powered, 0.0, tyres.spin_inertia / tyres.spin_radius)
    own = tyres.c_rr[d] * static_loads(tyres)[d]
    carried = side_tyre_rolling_load(tyres) + float(np.sum(own[~powered]))
    drag = shared(train.cars * drag_per_speed_squared(vehicle))
    rolling = shared(carried) + np.bincount(tyres.spin_of, np.where(powered, own * r, 0.0), minlength=tyres.n_spin)
    return spin_load, (drag, rolling)
