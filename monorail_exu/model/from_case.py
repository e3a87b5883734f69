"""A case's vehicle as an Exudyn model at one speed: tyres, wheel out-of-round, inputs, build.

The one translation of a :class:`~monorail_exu.config.case.Case` into a
:class:`~monorail_exu.model.builder.Model`, used by the time integration
(:func:`monorail_exu.simulation.run.simulate_run`) and, without excitation, by the
linearization (:mod:`monorail_exu.linear`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.guideway.case_coupling import case_coupling, case_guideway, with_joints
from monorail_exu.inputs.beam import beam_features
from monorail_exu.inputs.excitation import tabulate_inputs
from monorail_exu.inputs.motion import Motion
from monorail_exu.inputs.profile_csv import read_profile_csv
from monorail_exu.inputs.track_surfaces import build_track_surfaces
from monorail_exu.inputs.wheels import Harmonic, resolve_harmonics
from monorail_exu.model.builder import Model, build_model
from monorail_exu.model.layout import tyre_layout
from monorail_exu.model.train import car_prefix, train_tyres
from monorail_exu.model.tyres import spin_radii

#: Time steps tabulated for a model without excitation (the input table needs a few).
STATIC_STEPS = 2


def case_tyres(case: Case, motion: Motion | None = None, car: int | None = None):
    """The vehicle's tyres with the case's per-tyre radius offsets (worn tyres), and in a run at
    varying speed its running resistance and low-speed slip relaxation.

    A worn tyre keeps its share of the static load (the model does not redistribute
    it) and rolls on its own smaller loaded radius. On one shaft with an unworn tyre its wheel
    turns with the axle (its out-of-round line at v over the axle's circumference) and the two
    tyres scrub against each other; with independent wheels it turns on its own, its line at a
    higher frequency than its neighbours'.

    ``car`` (1-based): car k of a train, whose tyre named ``car<k>_<tyre>`` in ``radius_offset_mm`` takes that
    offset in place of the one named ``<tyre>`` (every car's).

    ``motion`` at varying speed: every tyre rolls against the running resistance
    (``running_resistance.rolling_coefficient``, :mod:`monorail_exu.model.resistance`), and where the
    motion goes below the vehicle's lowest speed (``speed_range_kmh``: a start from rest, a stop)
    every tyre is relaxed with at least its ``low_speed_relaxation_length``, so that its slip stays
    finite at v -> 0 (the relaxation form has no division by v).
    """
    tyres = tyre_layout(case.vehicle)
    offsets = case.wheels.radius_offset_mm
    for t in tyres:
        offset = offsets.get(t.name) if car is None else offsets.get(f"car{car}_{t.name}", offsets.get(t.name))
        if offset:
            t.radius += offset * 1e-3
    if motion is not None and motion.varying:
        v = case.vehicle
        low = motion.lowest_speed < v.speed_range_kmh[0] / 3.6
        kinds = {"driving": v.driving_tyre, "guide": v.guide_tyre, "stabilizing": v.stabilizing_tyre}
        for t in tyres:
            t.rolling_resistance = v.running_resistance.rolling_coefficient
            if low:
                t.relaxation_length = max(t.relaxation_length, kinds[t.kind].low_speed_relaxation_length)
    return tyres


def case_harmonics(case: Case, tyres=None) -> list[Harmonic]:
    """The case's wheel out-of-round per driving tyre (:func:`resolve_harmonics`).

    ``tyres`` (default: :func:`case_tyres`) gives each driving tyre's longitudinal
    position and rolling circumference, which ``phase: track_fixed`` needs. A train's
    (:func:`vehicle_tyres`, all cars' tyres) gets per car the out-of-round entries whose
    ``car`` is that car or absent, resolved as for one car of its own (the same phases, the
    positions relative to the car's centre), on that car's driving tyres.
    """
    tyres = case_tyres(case) if tyres is None else tyres
    cars = case.n_cars
    per_car = len(tyres) // cars
    radii = spin_radii(tyres)
    out: list[Harmonic] = []
    for k in range(cars):
        own = tyres[k * per_car:(k + 1) * per_car]
        defects = [d for d in case.wheels.out_of_round if d.car is None or d.car == k + 1]
        if not defects:
            continue
        driving = [t for t in own if t.kind == "driving"]
        first = k * len(driving)   # car k's driving tyres among the train's
        x0 = 0.0 if case.train is None else float(case.train.offsets[k])
        wheels = case.wheels.model_copy(update={"out_of_round": defects})
        prefix = car_prefix(k + 1) if case.train is not None else ""
        local = resolve_harmonics(wheels, [t.name.removeprefix(prefix) for t in driving],
                                  positions=[t.contact[0] - x0 for t in driving],
                                  circumferences=[2 * np.pi * r for r in radii[first:first + len(driving)]])
        out += [replace(h, tyre=h.tyre + first) for h in local]
    return out


def vehicle_tyres(case: Case, motion: Motion | None = None):
    """The tyres of everything the case simulates: :func:`case_tyres` of its one car, or of each car of its
    train, car after car (:func:`~monorail_exu.model.train.train_tyres`)."""
    if case.train is None:
        return case_tyres(case, motion)
    train = case.train
    n_bogies = case.vehicle.bogie.count
    return train_tyres([case_tyres(case, motion, k) for k in range(1, train.cars + 1)], train.offsets, n_bogies)


def track_surfaces_for(case: Case, speed: float, total_s: float, distance_m: float | None = None):
    """Beam surfaces covering every tyre's path during the run (None: smooth beam).

    Parameters
    ----------
    speed : float
        m/s.
    total_s : float
        Simulated time, s.
    distance_m : float, optional
        Distance the car travels in the run, m (default ``speed * total_s``; a speed profile's).
    """
    tr = case.track
    if tr.shaker is not None or (tr.scale == 0 and tr.profile_csv is None):
        return None
    tyres = tyre_layout(case.vehicle)
    xs = [t.contact[0] for t in tyres]
    if case.train is not None:   # the last car's tyres run furthest behind
        xs.append(min(xs) + float(case.train.offsets[-1]))
    start = tr.start_position_m + min(xs) - 1.0
    travelled = speed * total_s if distance_m is None else distance_m
    length = travelled + (max(xs) - min(xs)) + 2.0
    profile = read_profile_csv(case.profile_path) if tr.profile_csv else None
    return build_track_surfaces(length, tr.seed, track_class=tr.track_class,
                                wavelength_band_m=tuple(tr.wavelength_band_m), scale=tr.scale,
                                vertical=tr.vertical, cross_level=tr.cross_level,
                                alignment=tr.alignment, width_variation=tr.width_variation,
                                start_m=start, profile=profile)


def ramp_duration(case: Case) -> float:
    """Fade-in of all inputs, s: half the run-in, at most 2 s."""
    return min(case.run.run_in_s / 2.0, 2.0)


def case_motion(case: Case, time: np.ndarray, speed_kmh: float | None = None) -> Motion:
    """The vehicle's motion on the grid ``time`` (s): constant ``speed_kmh``, or (None) the case's
    ``run.speed_profile`` started after the run-in (:meth:`Motion.from_profile`)."""
    if speed_kmh is not None:
        return Motion.constant(speed_kmh / 3.6, time)
    return Motion.from_profile(case.run.speed_profile, time, start_s=case.run.run_in_s,
                               jerk_limit=case.run.jerk_limit_m_s3)


def model_for_case(case: Case, speed_kmh: float | None, duration_s: float | None = None,
                   guideway=None) -> Model:
    """The case's vehicle (worn tyres included) built at one speed in static equilibrium.

    Parameters
    ----------
    case : Case
    speed_kmh : float or None
        Constant running speed, km/h; None: the case's speed profile (needs ``duration_s``).
    duration_s : float, optional
        Simulated time, s: the case's excitation (track irregularity or measured
        profile, wheel out-of-round by either method, shaker, beam span and local
        defects, all faded in over :func:`ramp_duration`) is tabulated on
        ``round(duration_s / solver.step_s) + 1`` steps and the tyre forces are recorded.
        None (default): the model to linearize, built ``linear_only`` (no excitation, no
        sensors, no pre-step; see :func:`~monorail_exu.model.builder.build_model`); a train's too
        (its modes; the linear path's frequency responses refuse it).
    guideway : Guideway, optional
        A flexible guideway in place of the case's ``track.guideway`` (default: the case's; absent
        there, the rigid beam). Its modes are integrated with the car
        (:mod:`monorail_exu.guideway.coupling`) and its joints add to the driving tyres' inputs.

    Returns
    -------
    Model
    """
    step = case.solver.step_s
    if duration_s is None:
        tyres = vehicle_tyres(case)
        case.refuse_curved_route("the linearized model (the linear path, modes and diagnose)")
        case.refuse_guideway("the linearized model (the linear path, modes and diagnose)")
        speed = speed_kmh / 3.6
        time = np.arange(STATIC_STEPS + 1) * step
        inputs = tabulate_inputs(tyres, speed, time, step)
        return build_model(case.vehicle, speed_kmh, inputs, tyre_specs=tyres, linear_only=True, train=case.train)
    time = np.arange(int(round(duration_s / step)) + 1) * step
    motion = case_motion(case, time, speed_kmh)
    tyres = vehicle_tyres(case, motion)
    speed = motion.reference_speed
    travelled = float(motion.distance[-1]) if motion.varying else None
    harmonics = case_harmonics(case, tyres)
    method1 = case.wheels.method == "equivalent_irregularity"
    shaker = case.track.shaker
    ramp_s = ramp_duration(case)
    guideway = case_guideway(case) if guideway is None else guideway
    inputs = tabulate_inputs(
        tyres, speed, time, step, track_surfaces_for(case, speed, duration_s, travelled),
        x_start=case.track.start_position_m, ramp_s=ramp_s, harmonics=harmonics,
        equivalent_irregularity=method1,
        shaker=(shaker.frequencies_hz, shaker.amplitude_mm * 1e-3) if shaker else None,
        beam=with_joints(beam_features(case.track), guideway, case.vehicle.driving_tyre.radius), motion=motion,
        spin_radii=spin_radii(tyres))
    frame_table, rotation = frame_parts(case, tyres, motion, inputs, ramp_s)
    coupling = case_coupling(case, tyres, motion, step, ramp_s, guideway)
    if coupling is not None and inputs.slip is None:   # the beam's motion enters the tyres' slip too
        inputs.slip = np.zeros_like(inputs.u)
    return build_model(case.vehicle, speed * 3.6 if speed_kmh is None else speed_kmh, inputs, harmonics=harmonics,
                       radius_deviation=not method1, ramp_s=ramp_s, tyre_specs=tyres, motion=motion,
                       frame_table=frame_table, connector_rotation=rotation, guideway=coupling, train=case.train)


def frame_parts(case: Case, tyres, motion: Motion, inputs, ramp_s: float):
    """The moving frame's share of the model: a curved route's beam displacement and slip under
    every tyre (added to ``inputs``), the frame loads' table of the route and of the speed
    profile's acceleration (:mod:`monorail_exu.model.frame_loads`), and on a curved route the
    car-body and bogie frames' relative rotation (:mod:`monorail_exu.model.connectors`).

    Returns (None, None), and leaves ``inputs`` as it is, for a straight beam at constant speed;
    (table, None) on a straight beam at varying speed. The route's effects are faded in over the
    inputs' ``ramp_s``, so a run that starts inside a curve takes them up smoothly (a speed profile
    starts after the run-in: its acceleration is not faded). Beside the frame's own loads the table
    carries :func:`wheel_and_drag_loads`.
    """
    route = case.route
    if route is None and not motion.varying:
        return None, None
    from monorail_exu.inputs.excitation import ramp
    from monorail_exu.inputs.route_inputs import route_tyre_inputs
    from monorail_exu.model.connectors import rotation_table
    from monorail_exu.model.frame_loads import frame_load_table
    from monorail_exu.model.layout import bogie_x

    fade = ramp(inputs.time, ramp_s)
    s_c = case.track.start_position_m + motion.distance
    rotation = None
    if route is not None:
        xb = bogie_x(case.vehicle)
        u, ud, slip, slip_x = route_tyre_inputs(route, tyres, xb, s_c, inputs.step, fade)
        inputs.u = inputs.u + u
        inputs.ud = inputs.ud + ud
        inputs.slip, inputs.slip_x = slip, slip_x
        rotation = rotation_table(route, s_c, xb, motion.speed, fade)
    table = frame_load_table(case.vehicle, route, s_c, motion.speed, motion.acceleration, inputs.step, fade,
                             rotation=rotation)
    wheel_and_drag_loads(case, tyres, motion, s_c, inputs.step, fade[0], table)
    if case.n_cars > 1:   # a train on a straight beam: every car carries the same frame loads and drag
        table = np.tile(table, (1, case.n_cars))
    return table, rotation


def wheel_and_drag_loads(case: Case, tyres, motion: Motion, s_c, step: float, fade, table) -> None:
    """Add to a frame-load table (car body, then bogies) the car body's aerodynamic drag of a run at
    varying speed, -0.5 rho C_D A v(t)^2 along x (:mod:`monorail_exu.model.resistance`), and on a curved
    route the spinning wheels' gyroscopic moment from the track frame's turning: H x Omega on each bogie
    with H = sum_a J_a v / R_a about its y axis, M_x = H Omega_z, M_z = -H Omega_x (the bogie's own
    rates relative to the frame are in the tyre element); both faded in with ``fade`` (n_t,)."""
    from monorail_exu.model.frame_loads import frame_kinematics
    from monorail_exu.model.layout import bogie_x
    from monorail_exu.model.resistance import drag
    from monorail_exu.model.tyres import spin_momentum_per_speed

    if motion.varying:
        table[:, 0] -= fade * drag(case.vehicle, motion.speed)
    route = case.route
    if route is None:
        return
    xb = bogie_x(case.vehicle)
    momentum = spin_momentum_per_speed(tyres, len(xb))
    for b, x in enumerate(xb):
        omega = frame_kinematics(route, s_c + x, motion.speed, motion.acceleration, step)["omega"]
        h = fade * momentum[b] * motion.speed
        table[:, 6 + 6 * b + 3] += h * omega[:, 2]
        table[:, 6 + 6 * b + 5] -= h * omega[:, 0]
