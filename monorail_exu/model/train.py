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
    """

    cars: int
    spacing: float
    coupler: Coupler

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
    return Train(section.cars, float(spacing), vehicle.coupler.model_copy(update=changes))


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
