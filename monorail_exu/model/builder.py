"""The monorail vehicle as an Exudyn multibody system (Exudyn lives only here).

Bodies: the car body and two bogie frames, rigid with 6 degrees of freedom each
(Tait-Bryan nodes; the vehicle stays near its reference pose in a frame that moves
with it at the running speed). Per bogie: two air springs and a traction link
(Cartesian spring-dampers between the bodies, preloaded to carry the car body,
:mod:`monorail_exu.model.connectors`; with ``air_spring.model: reservoir`` also a
reservoir branch per spring, see :mod:`monorail_exu.model.air_spring`) and the tyres,
all of them in one :class:`~monorail_exu.model.tyres.RollingTyreSet` element. On a
curved route each body lives in the track frame at its own route position, and the
connectors' forces are turned between the car body's and the bogies' frames
(:mod:`monorail_exu.model.connectors`).

How the tyres are integrated: their linearization about static equilibrium (radial
spring and damper, slip damping C/v, steering terms) is a constant stiffness and
damping matrix of an ``ObjectGenericODE2`` that the implicit generalized-alpha
solver treats exactly; a pre-step function sets that object's force vector to the
preload, the tabulated surface inputs at the end of the step and the nonlinear
remainder (lift-off, Fiala saturation, radius deviation) of the exact contact law.
With a relaxation length the slip lag states are further (massless) coordinates of
that element, integrated implicitly with it.
In the linear regime the scheme is exact; beyond it the remainder lags by one step.
This keeps Python to one compiled kernel call per step.

A run at varying speed (:mod:`monorail_exu.inputs.motion`) keeps the same matrices, taken
at the profile's highest speed; the kernel evaluates the law at v(t) and the remainder
carries the difference. The drive torque of the profile's acceleration and running
resistance acts on the spin coordinates (one per axle, :mod:`monorail_exu.model.traction`),
and the bodies carry the moving frame's inertial load -m a(t) and the car body's drag with a
curved route's loads (:mod:`monorail_exu.model.frame_loads`).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    LoadMassProportional,
    MarkerBodyMass,
    MarkerBodyPosition,
    NodeGenericODE2,
    NodeRigidBodyRxyz,
    ObjectConnectorCartesianSpringDamper,
    ObjectGenericODE2,
    ObjectGround,
    ObjectRigidBody,
    SensorBody,
    SensorNode,
    SensorObject,
)

from monorail_exu.config.vehicle import Vehicle
from monorail_exu.inputs.excitation import TyreInputs, grid_row
from monorail_exu.inputs.wheels import Harmonic
from monorail_exu.model.air_spring import add_reservoir_branches
from monorail_exu.model.connectors import connector_step, connectors, pack_connector_constants
from monorail_exu.model.layout import (
    air_spring_points,
    bogie_cogs,
    carbody_cog,
    sensor_body,
    tyre_layout,
    vertical_row,
)
from monorail_exu.model.step_kernel import pack_step_constants, tyre_step
from monorail_exu.model.traction import holding_brake_damping, resistance_torques, spin_load_per_acceleration
from monorail_exu.model.train import car_prefix
from monorail_exu.model.tyres import RollingTyreSet

log = logging.getLogger(__name__)


@dataclass
class Model:
    """A built, assembled Exudyn model of one vehicle at one speed.

    Attributes
    ----------
    mbs : exudyn.MainSystem
    vehicle : Vehicle
    speed : float
        m/s: the running speed, or in a run at varying speed the reference speed of the tyres'
        constant linearization (:attr:`~monorail_exu.inputs.motion.Motion.reference_speed`).
    tyres : RollingTyreSet
    sensors : dict
        Sensor name (``carbody_front``...) -> Exudyn sensor index (acceleration); empty
        for a model built ``linear_only``.
    spring_sensors : dict
        Air spring name -> sensor index of its relative displacement (empty ``linear_only``).
    pre_step : callable or None
        The pre-step function set on ``mbs``; None for a model built ``linear_only``.
    """

    system_container: object
    mbs: object
    vehicle: Vehicle
    speed: float
    tyres: RollingTyreSet
    tyre_object: int
    tyre_coordinates: np.ndarray
    K_lin: np.ndarray
    C_lin: np.ndarray
    inputs: TyreInputs
    sensors: dict
    spring_sensors: dict
    body_nodes: dict
    bending: dict | None = None   # node, sensor, shape {sensor: phi} of the car-body bending mode
    harmonics: list = field(default_factory=list)
    radius_deviation: bool = False
    ramp_s: float = 0.0
    normal_force: np.ndarray | None = None
    deflection: np.ndarray | None = None
    last_time: float = 0.0
    progress: object = None   # callable(t) called about once per simulated second
    reservoir: dict | None = None  # node, names, branch of the air springs' reservoir branches
    pre_step: object = None        # the pre-step function set on mbs
    pre_step_error: BaseException | None = None  # what the pre-step raised (Exudyn reports it as its own error)
    force_vector: np.ndarray | None = None  # the tyre element's force vector the pre-step last set
    motion: object = None          # Motion of a run at varying speed (None: constant speed)
    # the moving frame (model/frame_loads.py): the frame loads' element and its table; the tyre force components
    frame_object: int | None = None
    frame_table: np.ndarray | None = None
    side_force: np.ndarray | None = None          # recorded slip-axis force per grid time and tyre, N
    longitudinal_force: np.ndarray | None = None  # recorded longitudinal force (driving tyres), N
    carbody_roll_sensor: int | None = None        # sensor of the car body's node rotation (frame loads)
    # a curved route (model/connectors.py): the frames' relative rotation table, the kernel's constants
    # (floats, ints), and a sensor of each bogie's node rotation
    connector_rotation: np.ndarray | None = None
    connector_constants: tuple | None = None
    bogie_rotation_sensors: list = field(default_factory=list)
    # a flexible guideway (guideway/coupling.py): its modes integrated with the car, step by step
    guideway: object = None
    # a train (model/train.py): its cars' nodes (one dict per car, as body_nodes) and couplers' force sensors
    train: object = None
    car_nodes: list = field(default_factory=list)
    coupler_sensors: dict = field(default_factory=dict)   # (k, k + 1) -> sensor of the coupler's force
    slack_object: int | None = None          # couplers with slack (model/coupler_slack.py): the remainders' carrier
    slack_record: np.ndarray | None = None   # and each coupler's remainder per grid time, N

    @property
    def n_cars(self) -> int:
        """Number of cars of the model (1 without a train)."""
        return 1 if self.train is None else self.train.cars

    @property
    def step(self) -> float:
        return self.inputs.step

    @property
    def rolling_circumference(self) -> np.ndarray:
        """The circumference each driving tyre's wheel turns on, m: 2 pi times its axle's loaded
        free-rolling radius under the actual load (:attr:`RollingTyreSet.rolling_circumference`)."""
        return self.tyres.rolling_circumference


def _rigid_body(mbs, mass, inertia, position, gravity):
    """A rigid body (Tait-Bryan node) at its centre of gravity, with its weight."""
    node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[*position, 0.0, 0.0, 0.0]))
    body = mbs.AddObject(ObjectRigidBody(mass=mass, inertia=[*inertia, 0.0, 0.0, 0.0], nodeNumber=node))
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)),
                                     loadVector=[0.0, 0.0, -gravity]))
    return node, body


def _spring(mbs, body0, pos0, body1, pos1, point, stiffness, damping, offset=(0.0, 0.0, 0.0)):
    """Cartesian spring-damper between two body points that coincide at ``point``."""
    m0 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body0, localPosition=list(point - pos0)))
    m1 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body1, localPosition=list(point - pos1)))
    return mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[m0, m1], stiffness=list(stiffness), damping=list(damping), offset=list(offset)))


def build_model(vehicle: Vehicle, speed_kmh: float, inputs: TyreInputs, harmonics: list[Harmonic] = (),
                radius_deviation: bool = False, ramp_s: float = 0.0, record_forces: bool = True,
                tyre_specs=None, motion=None, frame_table: np.ndarray | None = None,
                connector_rotation: np.ndarray | None = None, linear_only: bool = False,
                guideway=None, train=None) -> Model:
    """Build and assemble the vehicle at one speed, in static equilibrium.

    Parameters
    ----------
    vehicle : Vehicle
    speed_kmh : float
        Constant running speed, km/h.
    inputs : TyreInputs
        Tabulated surface inputs (see :func:`~monorail_exu.inputs.excitation.tabulate_inputs`).
    harmonics : list of Harmonic
        Wheel out-of-round applied as a radius deviation when ``radius_deviation``
        (method 2; method 1 is already part of ``inputs``).
    ramp_s : float
        Fade-in of the radius deviation, s (the same as the inputs').
    tyre_specs : list of TyreSpec, optional
        The tyres (default :func:`~monorail_exu.model.layout.tyre_layout`); pass them to give
        single tyres another radius (a worn tyre).
    motion : Motion, optional
        A run at varying speed (:class:`~monorail_exu.inputs.motion.Motion` on the inputs' grid):
        the tyres are linearized at its reference speed and read v(t) and s(t) per step, the
        drive torque follows a(t). ``speed_kmh`` is then ignored.
    frame_table : ndarray, shape (n_t, 6 (1 + n_bogies)), optional
        The moving frame's loads on the car body and bogie nodes per grid time: a curved route's
        and a speed profile's acceleration (:func:`~monorail_exu.model.frame_loads.frame_load_table`);
        None: a straight beam at constant speed, no element.
    connector_rotation : ndarray, shape (n_t, 4 + 4 n_bogies), optional
        A curved route: the car-body and bogie frames' relative rotation per grid time
        (:func:`~monorail_exu.model.connectors.rotation_table`, with ``frame_table``): the
        connectors' forces are turned between the frames each step
        (:func:`~monorail_exu.model.connectors.connector_step`).
    guideway : BeamCoupling, optional
        A flexible guideway (:class:`~monorail_exu.guideway.coupling.BeamCoupling`): its modes are
        integrated with the car in the pre-step and the tyre forces are recorded. None: the rigid beam.
    train : Train, optional
        A train (:class:`~monorail_exu.model.train.Train`): its cars, each the full vehicle with its bodies
        at its own offset along x, coupled end to end; ``tyre_specs`` are then all cars' tyres
        (:func:`~monorail_exu.model.train.train_tyres`) and the sensors and air springs are named
        ``car<k>_<name>``. None: one car, named as ever.
    linear_only : bool
        Build only what the linearization reads (:mod:`monorail_exu.model.linearize`): the
        same bodies, connectors and tyre element, but no sensors and no pre-step, so the
        model cannot be integrated in time (:func:`~monorail_exu.model.solver.solve`
        refuses it). Its system matrices equal those of the full model.
    """
    if motion is not None and not motion.varying:
        motion = None
    speed = speed_kmh / 3.6 if motion is None else motion.reference_speed
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    cb = vehicle.car_body
    offsets = [0.0] if train is None else [float(x) for x in train.offsets]
    prefixes = [""] if train is None else [car_prefix(k + 1) for k in range(train.cars)]
    cars = []   # per car: car-body node and body, bogie nodes and bodies
    spring_sensors = {}
    for x, prefix in zip(offsets, prefixes):
        shift = np.array([x, 0.0, 0.0])
        nC, oC = _rigid_body(mbs, cb.mass, cb.inertia, c_pos + shift, vehicle.gravity)
        bogies = [_rigid_body(mbs, vehicle.bogie.mass, vehicle.bogie.inertia, p + shift, vehicle.gravity)
                  for p in b_pos]
        cars.append({"carbody": nC, "carbody_body": oC, "bogies": [n for n, _ in bogies],
                     "bogie_bodies": [o for _, o in bogies]})
        spring_sensors.update(_add_air_springs(mbs, vehicle, oC, cars[-1]["bogie_bodies"],
                                               with_sensors=not linear_only, prefix=prefix))
        _add_traction_links(mbs, vehicle, oC, cars[-1]["bogie_bodies"])
        _add_mean_position_restraint(mbs, vehicle, oC, shift)
    nC, oC = cars[0]["carbody"], cars[0]["carbody_body"]
    bogie_nodes = [n for car in cars for n in car["bogies"]]
    cogs = np.vstack([b_pos + np.array([x, 0.0, 0.0]) for x in offsets]) if train is not None else b_pos
    specs = tyre_specs if tyre_specs is not None else tyre_layout(vehicle)
    tyres = RollingTyreSet(specs, n_bogies=len(bogie_nodes), cog=cogs, speed=speed)
    oT, nS, K_lin, C_lin = _add_tyres(mbs, vehicle, tyres, bogie_nodes, sparse=train is not None and train.cars > 1)
    bending = _add_bending_mode(mbs, vehicle, nC, bogie_nodes, not linear_only) if cb.bending.enabled else None
    reservoir = (add_reservoir_branches(mbs, vehicle, nC, bogie_nodes, bending)
                 if vehicle.air_spring.model == "reservoir" else None)
    sensors = {}
    if not linear_only:
        for car, prefix in zip(cars, prefixes):
            sensors.update(_add_sensors(mbs, vehicle, car["carbody_body"], car["bogie_bodies"], prefix))
    coupler_sensors = _add_couplers(mbs, vehicle, train, cars, not linear_only) if train is not None else {}
    slack = train is not None and train.cars > 1 and train.coupler.slack_mm > 0 and not linear_only
    if slack:
        from monorail_exu.model.frame_loads import add_frame_load_element

        slack_object = add_frame_load_element(mbs, [car["carbody"] for car in cars])
    bogie_nodes = cars[0]["bogies"]
    frame = (_add_frame_loads(mbs, nC, bogie_nodes, [[car["carbody"], *car["bogies"]] for car in cars])
             if frame_table is not None else (None, None))
    turned = connector_rotation is not None and frame_table is not None and not linear_only
    bogie_rotations = [_rotation_sensor(mbs, n) for n in bogie_nodes] if turned else []

    mbs.Assemble()
    ltg = np.array(mbs.systemData.GetObjectLTGODE2(oT), dtype=int)
    model = Model(SC, mbs, vehicle, speed, tyres, oT, ltg, K_lin, C_lin, inputs, sensors, spring_sensors,
                  {"carbody": nC, "bogies": bogie_nodes, "spin": nS}, bending, list(harmonics),
                  radius_deviation, ramp_s, reservoir=reservoir, motion=motion, guideway=guideway, train=train,
                  car_nodes=cars, coupler_sensors=coupler_sensors)
    model.frame_object, model.carbody_roll_sensor = frame
    model.frame_table = frame_table
    if turned:
        model.connector_rotation = np.ascontiguousarray(connector_rotation)
        model.bogie_rotation_sensors = bogie_rotations
        ltg_frame = np.array(mbs.systemData.GetObjectLTGODE2(model.frame_object), dtype=int)
        model.connector_constants = pack_connector_constants(connectors(vehicle), vehicle, ltg_frame, inputs.step,
                                                             len(frame_table), len(bogie_nodes))
    if not linear_only:
        model.pre_step = _make_pre_step(model, record_forces or guideway is not None)
        if slack:
            model.slack_object = slack_object
            model.pre_step = _with_coupler_slack(model, model.pre_step)
        mbs.SetPreStepUserFunction(model.pre_step)
    return model


def _add_air_springs(mbs, vehicle: Vehicle, carbody, bogie_bodies, with_sensors: bool = True,
                     prefix: str = "") -> dict:
    """Air springs, preloaded to carry the car body; returns their deflection sensors (named ``prefix`` plus
    the spring's name)."""
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    sensors = {}
    for conn in connectors(vehicle):
        if not conn.name.startswith("air_spring"):
            continue
        obj = _spring(mbs, bogie_bodies[conn.bogie], b_pos[conn.bogie], carbody, c_pos, conn.point,
                      conn.stiffness, conn.damping, offset=conn.offset)
        if with_sensors:
            sensors[prefix + conn.name] = mbs.AddSensor(SensorObject(
                objectNumber=obj, outputVariableType=exu.OutputVariableType.Displacement,
                storeInternal=True, writeToFile=False))
    return sensors


def _add_traction_links(mbs, vehicle: Vehicle, carbody, bogie_bodies) -> None:
    """Traction rubbers: longitudinal spring-dampers between car body and bogies."""
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    for conn in connectors(vehicle):
        if conn.name.startswith("traction_link"):
            _spring(mbs, bogie_bodies[conn.bogie], b_pos[conn.bogie], carbody, c_pos, conn.point,
                    conn.stiffness, conn.damping)


def _add_mean_position_restraint(mbs, vehicle: Vehicle, carbody, shift=None) -> None:
    """A very soft restraint of the car's mean longitudinal position (far below 0.1 Hz); ``shift`` (m) is
    the car's place in a train."""
    w_r = 2 * np.pi * vehicle.mean_position_restraint_hz
    c_pos = carbody_cog(vehicle) if shift is None else carbody_cog(vehicle) + shift
    ground = mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
    _spring(mbs, ground, np.zeros(3), carbody, c_pos, c_pos, (vehicle.total_mass * w_r**2, 0.0, 0.0),
            (0.0, 0.0, 0.0))


def _add_couplers(mbs, vehicle: Vehicle, train, cars: list[dict], with_sensors: bool) -> dict:
    """The couplers of a train (:mod:`monorail_exu.model.train`): a Cartesian spring-damper between the car
    bodies of each adjacent pair, car k's marker first, both at the middle of the gap between them.
    Returns (k, k + 1) -> the sensor of its force (N, global axes; Exudyn's k e + c e' with e the
    rear car's end less the front car's), or -1 without sensors."""
    from monorail_exu.model.train import coupler_point, coupler_stiffness

    c_pos = carbody_cog(vehicle)
    stiffness, damping = coupler_stiffness(train)
    out = {}
    for k, k1 in train.couplers:
        front, rear = cars[k - 1], cars[k1 - 1]
        pos0 = c_pos + np.array([train.offsets[k - 1], 0.0, 0.0])
        pos1 = c_pos + np.array([train.offsets[k1 - 1], 0.0, 0.0])
        obj = _spring(mbs, front["carbody_body"], pos0, rear["carbody_body"], pos1, coupler_point(vehicle, train, k),
                      stiffness, damping)
        out[(k, k1)] = (mbs.AddSensor(SensorObject(objectNumber=obj, outputVariableType=exu.OutputVariableType.Force,
                                                   storeInternal=True, writeToFile=False)) if with_sensors else -1)
    return out


def _sparse_container(a: np.ndarray):
    """A matrix as Exudyn's sparse matrix container (its nonzero triplets)."""
    container = exu.MatrixContainer()
    container.SetWithDenseMatrix(a, useDenseMatrix=False)
    return container


def _add_tyres(mbs, vehicle: Vehicle, tyres: RollingTyreSet, bogie_nodes, sparse: bool = False):
    """All tyres as one ObjectGenericODE2 on the bogie nodes and the spin coordinates (one per axle,
    or per driving tyre with independent wheels): spin inertia (each coordinate's tyres' together),
    the tyre set's linearization, the preload as force vector. ``sparse``: its matrices as sparse
    containers (a train's; one car keeps the dense matrices it always had)."""
    nS = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * tyres.n_spin,
                                     initialCoordinates=[0.0] * tyres.n_spin,
                                     initialCoordinates_t=[0.0] * tyres.n_spin,
                                     numberOfODE2Coordinates=tyres.n_spin))
    nodes = [*bogie_nodes, nS]
    if tyres.n_lag:   # the slip lag states: massless coordinates of the same element
        nodes.append(mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * tyres.n_lag,
                                                 initialCoordinates=[0.0] * tyres.n_lag,
                                                 initialCoordinates_t=[0.0] * tyres.n_lag,
                                                 numberOfODE2Coordinates=tyres.n_lag)))
    K_lin, C_lin = tyres.linearization()
    M = np.zeros((tyres.n_q, tyres.n_q))
    K_restraint = np.zeros_like(M)
    spin = tyres.spin
    w_r = 2 * np.pi * vehicle.mean_position_restraint_hz
    M[spin, spin] = np.diag(tyres.spin_inertia)
    K_restraint[spin, spin] = np.diag(tyres.spin_inertia) * w_r**2
    zero = np.zeros(tyres.n_q)
    f0 = tyres.forces(zero, zero, np.zeros(tyres.n), np.zeros(tyres.n), resistance=0.0)
    matrices = [M, K_lin + K_restraint, C_lin]
    if sparse:   # a train's tyre element is block diagonal, car by car: Exudyn then skips its zeros
        matrices = [_sparse_container(a) for a in matrices]
    oT = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=matrices[0],
                                         stiffnessMatrix=matrices[1], dampingMatrix=matrices[2],
                                         forceVector=list(f0)))
    return oT, nS, K_lin, C_lin


def _add_frame_loads(mbs, carbody_node, bogie_nodes, cars=None):
    """A moving frame (a curved route, a speed profile): the carrier of its frame loads and a
    sensor of the car body's rotation (its roll relative to the beam). Returns (object, sensor).
    ``cars`` (a train): every car's nodes (car body, bogies), car after car, all on the one carrier
    (its table then holds each car's columns in turn); the sensor is car 1's."""
    from monorail_exu.model.frame_loads import add_frame_load_element

    nodes = [carbody_node, *bogie_nodes] if cars is None or len(cars) == 1 else [n for car in cars for n in car]
    obj = add_frame_load_element(mbs, nodes)
    return obj, _rotation_sensor(mbs, carbody_node)


def _rotation_sensor(mbs, node) -> int:
    """A sensor of a rigid-body node's rotation (its Tait-Bryan angles x, y, z in its frame, rad)."""
    return mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=exu.OutputVariableType.Rotation,
                                    storeInternal=True, writeToFile=False))


def _add_sensors(mbs, vehicle: Vehicle, carbody, bogie_bodies, prefix: str = "") -> dict:
    """Acceleration sensors at the positions of the vehicle's ``sensors`` section (named ``prefix`` plus the
    sensor's name)."""
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    sensors = {}
    for name, position in vehicle.sensors.items():
        body, b = sensor_body(name)
        obj, ref = (carbody, c_pos) if body == "carbody" else (bogie_bodies[b], b_pos[b])
        sensors[prefix + name] = mbs.AddSensor(SensorBody(
            bodyNumber=obj, localPosition=list(np.asarray(position) - ref),
            outputVariableType=exu.OutputVariableType.Acceleration, storeInternal=True, writeToFile=False))
    return sensors


def _add_bending_mode(mbs, vehicle: Vehicle, carbody_node, bogie_nodes, with_sensor: bool = True) -> dict:
    """The car body's first vertical bending mode as one modal coordinate.

    The air springs act on the flexible car body at phi(x_i): their vertical stiffness
    and damping couple the modal coordinate to car body and bogies. These terms are
    linear in the coordinates and enter as constant matrices of an ObjectGenericODE2
    (on top of the rigid-body spring-dampers). The mode is taken about static
    equilibrium (its static deflection is not modelled).
    """
    from monorail_exu.model.bending import modal_mass, mode_shape

    cb, a = vehicle.car_body, vehicle.air_spring
    m = cb.bending.modal_mass or modal_mass(cb.mass, cb.length)
    w = 2 * np.pi * cb.bending.frequency_hz
    node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                       initialCoordinates_t=[0.0], numberOfODE2Coordinates=1))
    n_b = len(bogie_nodes)
    n = 6 + 6 * n_b + 1
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    M = np.zeros((n, n))
    M[-1, -1], K[-1, -1], C[-1, -1] = m, m * w * w, 2 * cb.bending.damping_ratio * m * w
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    for b, point in air_spring_points(vehicle):
        row = np.zeros(n)   # compression of the spring from rigid motion: z_bogie - z_carbody
        row[6 + 6 * b:12 + 6 * b] = vertical_row(point, b_pos[b])
        row[0:6] -= vertical_row(point, c_pos)
        phi = float(mode_shape(point[0], cb.length))
        for mat, coef in ((K, a.vertical_stiffness), (C, a.vertical_damping)):
            mat[-1, -1] += coef * phi * phi
            mat[:-1, -1] -= coef * phi * row[:-1]
            mat[-1, :-1] -= coef * phi * row[:-1]
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[carbody_node, *bogie_nodes, node], massMatrix=M,
                                    stiffnessMatrix=K, dampingMatrix=C, forceVector=[0.0] * n))
    sensor = (mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=exu.OutputVariableType.Coordinates_tt,
                                       storeInternal=True, writeToFile=False)) if with_sensor else None)
    shape = {name: float(mode_shape(pos[0], cb.length)) for name, pos in vehicle.sensors.items()
             if name.startswith("carbody")}
    return {"node": node, "sensor": sensor, "shape": shape, "modal_mass": m}


def _make_pre_step(model: Model, record: bool):
    """The once-per-step update of the tyre element's force vector.

    Exudyn calls the pre-step with t = t_{n+1} while the state is still at t_n. The
    exact contact law is evaluated at the end-of-step state predicted by a Taylor step,
    q* = q + h q' + h^2/2 q'', q*' = q' + h q'', with the inputs at t_{n+1}; the force
    vector is Q(q*, q*', u) + K q* + C q*', so that with the implicit -K q - C q' the
    tyre forces are exact in the linear regime and their nonlinear part is off only by
    the predictor's O(h^3) error (kinks such as lift-off fall at the right time).

    All of this is one call of the compiled :func:`~monorail_exu.model.step_kernel.tyre_step`
    (the numpy law of :class:`RollingTyreSet` is its reference); Python reads the state,
    calls it and sets the force vector.
    """
    mbs, tyres, obj = model.mbs, model.tyres, model.tyre_object
    inputs = model.inputs
    sd = mbs.systemData
    set_parameter = mbs.SetObjectParameter
    n_t = len(inputs.time)
    # Q(q*) + K q* + C q*' as one product over (f_n, f_s, f_x, q*, q*')
    force_map = np.hstack([tyres.force_matrix, model.K_lin, model.C_lin])
    motion = model.motion
    spin_load = resistance = None
    if motion is not None and model.train is not None:   # the motored cars' traction for the whole train
        from monorail_exu.model.train import train_traction

        spin_load, resistance = train_traction(model.vehicle, tyres, model.train, tyres.n // model.train.cars)
    elif motion is not None:
        spin_load = spin_load_per_acceleration(model.vehicle, tyres)
        resistance = resistance_torques(model.vehicle, tyres)
    hold = holding_brake_damping(tyres, inputs.step) if motion is not None else None
    floats, ints = pack_step_constants(tyres, force_map, model.tyre_coordinates, inputs.step, model.ramp_s,
                                       model.harmonics, model.radius_deviation, n_t, record, spin_load,
                                       slip_input=inputs.slip is not None, resistance=resistance, hold=hold)
    blocks = [inputs.u, inputs.ud] + inputs.slip_blocks(len(tyres.driving))
    table = np.ascontiguousarray(np.hstack(blocks + ([motion.table()] if motion is not None else [])))
    recorded = np.zeros((4, n_t, tyres.n)) if record else np.zeros((2, 1, 1))
    if record:
        zero = np.zeros(tyres.n_q)
        v0 = None if motion is None else float(motion.speed[0])
        f_n0, f_s0, f_x0, delta0 = tyres.contact_forces(zero, zero, *inputs.at(0.0), v=v0,
                                                        slip_input=inputs.slip_at(0.0), slip_x=inputs.slip_x_at(0.0))
        recorded[0, 0], recorded[1, 0], recorded[2, 0] = f_n0, delta0, f_s0
        recorded[3, 0, tyres.driving] = f_x0
        model.normal_force, model.deflection = recorded[0], recorded[1]
        model.side_force, model.longitudinal_force = recorded[2], recorded[3]
    force = np.zeros(tyres.n_q)
    model.force_vector = force
    # the state is at the end of the previous call's step, unless that step was
    # rejected and is now retried with a smaller one (t not beyond the last call);
    # and the grid row the last call recorded
    clock = np.array([0.0, 0.0, -1.0])
    next_report = [1.0]
    # on a flexible guideway the beam's step wraps the tyre kernel's (guideway/coupling.py)
    coupled = (None if model.guideway is None else
               model.guideway.step_function(floats, ints, table, inputs.u, inputs.ud, inputs.slip, force, recorded,
                                            clock))

    state = [None, None, None]   # q, q', q'' of the system at the step's start

    def pre_step(mbs_, t):
        try:
            state[:] = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), sd.GetODE2Coordinates_tt()
            if coupled is None:
                tyre_step(state[0], state[1], state[2], t, clock, floats, ints, table, force, recorded)
            else:
                coupled(state[0], state[1], state[2], t)
            set_parameter(obj, "forceVector", force)
            model.last_time = t
            if t >= next_report[0] and model.progress is not None:
                next_report[0] += 1.0
                model.progress(t)
        except BaseException as exc:   # Exudyn turns it into its own error: kept for solve() to re-raise
            model.pre_step_error = what_was_raised(exc)
            raise
        return True

    pre_step.state = state   # the step's start state as read, for a pre-step that follows (frame loads)
    if model.frame_object is None:
        return pre_step
    return _with_frame_loads(model, pre_step)


def _with_coupler_slack(model: Model, pre_step):
    """The pre-step of a train whose couplers have slack: ``pre_step``, then every coupler's dead-band
    remainder in one compiled call (:func:`~monorail_exu.model.coupler_slack.slack_step`) and one more
    force vector set; the remainders are recorded in ``model.slack_record``."""
    from monorail_exu.model.coupler_slack import pack_slack_constants, slack_step
    from monorail_exu.model.train import coupler_point

    train, vehicle, mbs = model.train, model.vehicle, model.mbs
    c_pos = carbody_cog(vehicle)
    arms = []
    for k, k1 in train.couplers:
        point = coupler_point(vehicle, train, k)
        arms.append((point - (c_pos + np.array([train.offsets[k - 1], 0.0, 0.0])),
                     point - (c_pos + np.array([train.offsets[k1 - 1], 0.0, 0.0]))))
    ltg = np.array(mbs.systemData.GetObjectLTGODE2(model.slack_object), dtype=int)
    n_t = len(model.inputs.time)
    cp = train.coupler
    floats, ints = pack_slack_constants(arms, ltg, cp.longitudinal_stiffness, cp.longitudinal_damping,
                                        cp.slack_mm * 1e-3, model.inputs.step, n_t)
    model.slack_record = np.zeros((n_t, len(arms)))
    record, obj = model.slack_record, model.slack_object
    force = np.zeros(6 * train.cars)
    clock = np.zeros(2)
    set_parameter = mbs.SetObjectParameter
    state = pre_step.state

    def slack(t):
        slack_step(state[0], state[1], state[2], t, clock, floats, ints, force, record)
        set_parameter(obj, "forceVector", force)

    return _followed_by(model, pre_step, slack)


def _followed_by(model: Model, first, then):
    """The pre-step ``first`` followed by ``then(t)`` (one more compiled step and its force vector,
    from the state ``first`` read); an exception of ``then`` is kept for :func:`solve` as the
    tyres' is."""
    def pre_step(mbs_, t):
        first(mbs_, t)
        try:
            then(t)
        except BaseException as exc:   # Exudyn turns it into its own error: kept for solve() to re-raise
            model.pre_step_error = what_was_raised(exc)
            raise
        return True

    pre_step.state = first.state
    return pre_step


def what_was_raised(exc: BaseException) -> BaseException:
    """The exception a pre-step really met.

    A signal handler's exception (Ctrl-C's KeyboardInterrupt) raised while Python waits in one
    of Exudyn's bound calls comes out of that call as a SystemError ("returned a result with an
    exception set") chained to it: the chained exception is the one to report.
    """
    seen = exc
    while isinstance(seen, SystemError) and (seen.__cause__ or seen.__context__) is not None:
        seen = seen.__cause__ or seen.__context__
    return seen if isinstance(seen, KeyboardInterrupt) else exc


def _with_frame_loads(model: Model, tyre_pre_step):
    """The pre-step of a moving frame (a curved route, a speed profile): the tyres' step, then
    the frame loads of the step's end (:mod:`monorail_exu.model.frame_loads`), one more force vector
    set; on a curved route with the connectors' forces turned between the frames at the predicted
    end-of-step state (:func:`~monorail_exu.model.connectors.connector_step`)."""
    table, step, obj = model.frame_table, model.inputs.step, model.frame_object
    set_parameter = model.mbs.SetObjectParameter
    if model.connector_constants is None:
        return _followed_by(model, tyre_pre_step,
                            lambda t: set_parameter(obj, "forceVector", grid_row(table, t, step)))
    floats, ints = model.connector_constants
    rotation = model.connector_rotation
    loads = np.ascontiguousarray(table)
    force = np.zeros(loads.shape[1])
    clock = np.zeros(2)
    state = tyre_pre_step.state   # the state the tyres' step read

    def turned(t):
        connector_step(state[0], state[1], state[2], t, clock, floats, ints, loads, rotation, force)
        set_parameter(obj, "forceVector", force)

    return _followed_by(model, tyre_pre_step, turned)
