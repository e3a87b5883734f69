"""Running a case: one simulation per speed, results written whole.

``run_case(case)`` is the orchestrator behind ``monorail-exu run``; ``simulate_run``
is its unit of work (one speed), also used by parameter studies.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from monorail_exu.analysis.running_safety import running_safety_metrics
from monorail_exu.config.case import Case
from monorail_exu.files.inputs import case_inputs
from monorail_exu.files.measurement import write_measurement
from monorail_exu.files.plain import write_json, write_yaml
from monorail_exu.files.provenance import provenance
from monorail_exu.files.result_tables import force_unit, write_table
from monorail_exu.files.results import check_target, staged_folder
from monorail_exu.files.tables import write_columns
from monorail_exu.inputs.motion import Motion
from monorail_exu.model.from_case import model_for_case, track_surfaces_for
from monorail_exu.model.solver import SolverSettings, solve, to_response
from monorail_exu.response import Response
from monorail_exu.simulation.metrics import line_share_by_channel, run_metrics
from monorail_exu.simulation.standstill import moving_part, moving_samples, refuse_standstill_inside

log = logging.getLogger(__name__)

#: Extra simulated time after the record, s: room for the resampling filter's edge.
TAIL_S = 0.5

#: Share of the record beyond which a tyre off the beam flags the run. Short lift-offs
#: are physical (a large out-of-round, a local defect) and only reported; a tyre that is
#: off the beam for more than half the record leaves a vehicle bouncing over the beam,
#: not rolling on it, which is almost always an input error (``track.scale``, units).
LIFTOFF_WARNING_SHARE = 0.5


@dataclass
class RunResult:
    """One simulated run at one speed.

    Attributes
    ----------
    response : Response
        Sensor accelerations at the output rate, m/s^2.
    forces : dict of str to ndarray
        ``time`` (s) and per tyre its normal force (N), per air spring its vertical
        deflection from static equilibrium (m, compression positive), at the output rate.
    liftoff_s : dict of str to float
        Seconds of the record during which each tyre was off the beam (only tyres
        that lifted off).
    rolling_circumference_m : float
        2 pi times the driving tyres' loaded radius under the actual static load, m.
    solver_wall_s : float
        Wall time of the time integration alone, s.
    simulated_s : float
        Simulated time including run-in, s.
    safety : dict
        Running-safety indicators of
        :func:`monorail_exu.analysis.running_safety.running_safety_metrics` over the record
        (empty when the tyre forces were not recorded).
    """

    response: Response
    forces: dict
    liftoff_s: dict
    rolling_circumference_m: float
    solver_wall_s: float
    simulated_s: float
    safety: dict = field(default_factory=dict)
    force_components: dict = field(default_factory=dict)   # <tyre>_fx/_fy/_fz on the output grid, N
    curve: dict | None = None   # the steady-curve metrics of a curved route (None: none reached)
    along_route: dict | None = None   # curved route: position_m (m) and carbody_roll_rad on the output grid
    curved_route: bool = False  # side tyres unloading in a curve is physics, not an input error
    guideway: dict | None = None          # a flexible guideway's mid-span table (guideway/results.py)
    guideway_metrics: dict | None = None  # and its metrics
    train_cars: int | None = None         # a train: its cars (simulation/train_results.py)
    couplers: list | None = None          # and its couplers' force metrics over the record

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second of the time integration."""
        return self.simulated_s / self.solver_wall_s

    @property
    def name(self) -> str:
        return self.response.name

    @property
    def liftoff_share(self) -> dict:
        """Share of the record (0..1) each tyre of :attr:`liftoff_s` was off the beam."""
        record_s = self.response.duration_s
        return {k: v / record_s for k, v in self.liftoff_s.items()}

    @property
    def tyres_off_beam(self) -> list[str]:
        """Tyres off the beam for more than :data:`LIFTOFF_WARNING_SHARE` of the record (on a curved
        route driving tyres only: its side tyres are judged by :attr:`side_tyres_unloaded`)."""
        return [k for k, share in self.liftoff_share.items() if share > LIFTOFF_WARNING_SHARE
                and (not self.curved_route or k.startswith("driving_"))]

    @property
    def side_tyres_unloaded(self) -> list[str]:
        """On a curved route, the guide and stabilizing tyres that lost contact with the beam at any
        time of the record (empty on a straight beam): a straddle car's side tyres hold it on the
        beam only while they keep some of their preload."""
        if not self.curved_route:
            return []
        return [k for k in self.liftoff_s if not k.startswith("driving_")]


@dataclass
class CaseResult:
    """All runs of a case, their metrics, and the folder they were written to."""

    case: Case
    runs: list[RunResult]
    metrics: dict = field(default_factory=dict)
    out: Path | None = None

    @property
    def responses(self) -> list[Response]:
        return [r.response for r in self.runs]


def progress_bar(total_s: float, desc: str, enabled: bool):
    """A progress bar of simulated seconds on stderr (tqdm).

    It stays silent unless ``enabled`` and stderr is a terminal (a log file or a
    pipe gets no progress lines).
    """
    return tqdm(total=round(total_s), unit="s sim", desc=desc, leave=False, disable=None if enabled else True)


#: CSV file name of the one run of a case with ``run.speed_profile``.
PROFILE_RUN_NAME = "run_profile.csv"


def run_file_name(speed_kmh: float | None) -> str:
    """CSV file name of the run at one speed: ``run_60kmh.csv``; None (the speed profile): ``run_profile.csv``."""
    return PROFILE_RUN_NAME if speed_kmh is None else f"run_{speed_kmh:g}kmh.csv"


def run_speeds(case: Case) -> list[float | None]:
    """The speeds of a case's runs, km/h: ``run.speeds_kmh``, or ``[None]``, the one run of its speed profile."""
    return list(case.run.speeds_kmh) if case.run.speeds_kmh is not None else [None]


def check_case(case: Case) -> None:
    """Refuse, before any work, what a run of ``case`` would refuse once under way.

    On top of the checks of :class:`~monorail_exu.config.case.Case` (ranges, the
    memory budget): a speed profile must not stand still inside its record
    (:func:`~monorail_exu.simulation.standstill.refuse_standstill_inside`), and a measured
    track profile must read cleanly and cover the beam every tyre runs over at every speed.

    Raises
    ------
    CaseError
        One line naming the file and the problem.
    """
    refuse_standstill_inside(case)
    if case.track.profile_csv is None:
        return
    total = case.run.run_in_s + case.run.duration_s + TAIL_S
    if case.run.speeds_kmh is None:
        run = Motion.from_profile(case.run.speed_profile, np.array([total]), start_s=case.run.run_in_s,
                                  jerk_limit=case.run.jerk_limit_m_s3)
        track_surfaces_for(case, run.reference_speed, total, distance_m=float(run.distance[0]))
        return
    for speed in case.run.speeds_kmh:
        track_surfaces_for(case, speed / 3.6, total)


def simulate_run(case: Case, speed_kmh: float | None, progress=None) -> RunResult:
    """Simulate one speed of a case from static equilibrium.

    Parameters
    ----------
    case : Case
    speed_kmh : float or None
        Constant running speed, km/h; None: the case's ``run.speed_profile`` (the run-in at its
        first speed, the record spanning the profile). The response's ``speed_kmh`` is then the
        record's mean speed and ``speed_samples_kmh`` the speed at each output sample, km/h.
    progress : callable, optional
        Called with the simulated time (s) about once per simulated second.
    """
    run, sol = case.run, case.solver
    settings = SolverSettings(sol.step_s, sol.spectral_radius, sol.newton, sol.newton_tolerance)
    total = run.run_in_s + run.duration_s + TAIL_S
    n_steps = int(round(total / settings.step_s))
    model = model_for_case(case, speed_kmh, duration_s=total)
    model.progress = progress
    log.info("%s: %s, %d steps of %g s", case.name, "speed profile" if speed_kmh is None else f"{speed_kmh:g} km/h",
             n_steps, settings.step_s)
    solution = solve(model, settings, n_steps * settings.step_s, record_start_s=run.run_in_s,
                     record_s=run.duration_s)
    circumference = float(np.mean(model.rolling_circumference))
    name = run_file_name(speed_kmh)
    metadata = {"rolling_circumference_m": circumference,
                "rolling_circumferences_m": [float(c) for c in model.rolling_circumference]}
    speed_samples, moving = None, None
    if speed_kmh is None:   # a start from rest or a stop: the record is the part in motion (simulation/standstill.py)
        speed_samples = _record_speed_kmh(model.motion, run)
        moving = moving_samples(speed_samples)
        speed_kmh, metadata["speed_profile"] = float(np.mean(speed_samples[moving])), True
    metadata["start_position_m"] = case.track.start_position_m + (
        speed_kmh / 3.6 * run.run_in_s if model.motion is None else model.motion.distance_at(run.run_in_s))
    if case.route is not None:
        solution.accelerations = body_fixed_accelerations(case, model, solution)
    response = to_response(solution, speed_kmh, run.sample_rate_hz, run.run_in_s, run.duration_s, name, metadata)
    response.speed_samples_kmh = speed_samples
    if model.motion is not None and case.route is None:
        _add_frame_acceleration(response, model.motion, run.run_in_s)
        response = moving_part(response, moving)
    forces, liftoff = _forces_at_output(model, solution, run.sample_rate_hz, run.run_in_s, run.duration_s)
    safety = _running_safety(model, solution, run.run_in_s, run.duration_s)
    result = RunResult(response, forces, liftoff, circumference, solution.wall_s, n_steps * settings.step_s, safety)
    _add_curve_results(case, model, solution, result)
    _add_guideway_results(model, result, run)
    _add_train_results(model, solution, result, run)
    _warn_tyres_off_beam(case, result)
    _warn_side_tyres_unloaded(case, result)
    return result


def _record_speed_kmh(motion, run) -> np.ndarray:
    """The speed of a run at varying speed at each output sample of the record, km/h."""
    t_out = run.run_in_s + np.arange(int(round(run.duration_s * run.sample_rate_hz))) / run.sample_rate_hz
    return np.interp(t_out, motion.time, motion.speed) * 3.6


def _add_frame_acceleration(response: Response, motion, t_start: float) -> None:
    """A speed profile on a straight beam: make the longitudinal channels absolute accelerations, as an
    accelerometer measures them: the sensors give them relative to the moving frame, which accelerates
    at a(t) along x (on a curved route :func:`body_fixed_accelerations` includes it)."""
    a = np.interp(t_start + response.time, motion.time, motion.acceleration)
    for name in response.channels:
        if name.endswith("_x"):
            response.channels[name] = response.channels[name] + a


def _body_angles(model, time) -> dict:
    """Each body's Tait-Bryan angles relative to its frame at ``time`` (s), rad: ``carbody``, ``bogie_<i>``."""
    sensors = {"carbody": model.carbody_roll_sensor}
    sensors.update({f"bogie_{b}": s for b, s in enumerate(model.bogie_rotation_sensors)})
    out = {}
    for key, sensor in sensors.items():
        data = np.asarray(model.mbs.GetSensorStoredData(sensor))
        out[key] = np.column_stack([np.interp(time, data[:, 0], data[:, 1 + k]) for k in range(3)])
    return out


def body_fixed_accelerations(case: Case, model, solution) -> dict:
    """On a curved route every sensor's channels as a body-fixed accelerometer reads them, on the
    solver's time grid (:mod:`monorail_exu.simulation.accelerometers`).

    Parameters
    ----------
    case : Case
        A case with a curved route.
    model : Model
        Its model, solved (:func:`~monorail_exu.model.from_case.model_for_case` with a duration).
    solution : Solution
        The integration's result (:func:`~monorail_exu.model.solver.solve`).

    Returns
    -------
    dict of str to ndarray (n, 3)
        Per sensor x, y, z at ``solution.time``, m/s^2.
    """
    from monorail_exu.inputs.excitation import ramp
    from monorail_exu.model.from_case import ramp_duration
    from monorail_exu.simulation.accelerometers import body_fixed_channels

    motion = model.motion if model.motion is not None else Motion.constant(model.speed, model.inputs.time)
    s_c = case.track.start_position_m + motion.distance
    fade, _ = ramp(motion.time, ramp_duration(case))
    return body_fixed_channels(case.vehicle, case.route, motion, s_c, solution.time, solution.accelerations,
                               _body_angles(model, solution.time), fade)


def _add_curve_results(case: Case, model, solution, result: RunResult) -> None:
    """The tyre force components of every run and, on a curved route, its steady-curve metrics
    (:mod:`monorail_exu.simulation.curve_results`)."""
    if solution.side_force is None:
        return
    from monorail_exu.model.from_case import ramp_duration
    from monorail_exu.simulation.curve_results import curve_metrics, tyre_force_components

    run = case.run
    t_rel = result.forces["time"]
    t_out = run.run_in_s + t_rel
    t_sim = solution.time[: min(len(solution.time), len(solution.normal_force))]
    n = len(t_sim)

    def on_output(a):
        return np.column_stack([np.interp(t_out, t_sim, a[:n, i]) for i in range(a.shape[1])])

    route = case.route
    motion = model.motion
    if motion is None:   # constant speed
        speed = model.speed
        s_c = case.track.start_position_m + speed * t_out
    else:                # a speed profile: the curve metrics at the record's mean speed
        speed = float(np.mean(np.interp(t_out, motion.time, motion.speed)))
        s_c = case.track.start_position_m + np.interp(t_out, motion.time, motion.distance)
    result.force_components = tyre_force_components(
        model, route, s_c, on_output(solution.normal_force), on_output(solution.side_force),
        on_output(solution.longitudinal_force))
    if route is None:
        return
    result.curved_route = True
    angles = _body_angles(model, t_out)["carbody"]
    result.along_route = {"position_m": s_c, "carbody_roll_rad": angles[:, 0]}
    result.curve = curve_metrics(route, case.vehicle, result.forces, t_out, s_c, speed, angles[:, 0],
                                 _floor_specific_force(case, model, result.response, t_out, s_c, angles),
                                 ramp_duration(case))


def _add_guideway_results(model, result: RunResult, run) -> None:
    """A flexible guideway's mid-span table and metrics (:mod:`monorail_exu.guideway.results`)."""
    coupling = model.guideway
    if coupling is None:
        return
    from monorail_exu.guideway.results import guideway_metrics, midspan_channels, static_midspan_deflection

    t_out = run.run_in_s + result.forces["time"]
    result.guideway = midspan_channels(coupling, t_out, run.run_in_s, run.duration_s)
    spans = [int(k.split("_")[1]) for k in result.guideway if k.endswith("_twist_rad")]
    longest = max(float(coupling.guideway.chain.span_length(k)) for k in spans)
    static = static_midspan_deflection(coupling, model.tyres, spans)
    result.guideway_metrics = guideway_metrics(result.guideway, static, longest)


def _add_train_results(model, solution, result: RunResult, run) -> None:
    """A train's coupler forces: their metrics over the record and their columns of the forces table
    (:mod:`monorail_exu.simulation.train_results`)."""
    if model.train is None:
        return
    from monorail_exu.simulation.train_results import coupler_columns, coupler_metrics

    result.train_cars = model.train.cars
    result.couplers = coupler_metrics(solution.time, solution.coupler_force, run.run_in_s, run.duration_s)
    result.forces.update(coupler_columns(solution.time, solution.coupler_force, run.run_in_s + result.forces["time"]))


def _worst_off(result: RunResult, tyres: list[str]) -> tuple[str, float]:
    """The tyre of ``tyres`` off the beam for the largest share of the record, and that share."""
    share = result.liftoff_share
    worst = max(tyres, key=share.get)
    return worst, share[worst]


def _floor_specific_force(case: Case, model, response: Response, t_out, s_c, angles) -> np.ndarray:
    """Lateral and normal specific force at the car-body centre floor in the track frame (n, 2), m/s^2: the
    ``carbody_centre`` channels (a body-fixed reading) turned back into the track frame; without that
    sensor, the reading of a sensor there that moves with the frame (its relative acceleration 0)."""
    from monorail_exu.simulation.accelerometers import frame_axes_specific_force, frame_specific_force

    channels = response.channels
    g = case.vehicle.gravity
    if all(f"carbody_centre_{a}" in channels for a in "xyz"):
        reading = np.column_stack([channels[f"carbody_centre_{a}"] for a in "xyz"])
        return frame_axes_specific_force(reading, angles, g)[:, 1:]
    from monorail_exu.model.frame_loads import frame_kinematics

    motion = model.motion
    v_out = model.speed if motion is None else np.interp(t_out, motion.time, motion.speed)
    a_out = 0.0 if motion is None else np.interp(t_out, motion.time, motion.acceleration)
    kin = frame_kinematics(case.route, s_c, v_out, a_out, 1.0 / case.run.sample_rate_hz)
    return frame_specific_force(kin, [0.0, 0.0, case.vehicle.car_body.floor_height], g)[:, 1:]


def _warn_tyres_off_beam(case: Case, result: RunResult) -> None:
    off = result.tyres_off_beam
    if not off:
        return
    worst, share = _worst_off(result, off)
    n_tyres = sum(k.endswith("_normal_force") for k in result.forces)
    log.warning("%s: %g km/h: %d of %d tyres were off the beam for more than %.0f %% of the record (%s: %.0f %%); "
                "the results do not describe a vehicle rolling on its beam (check track.scale and the inputs)",
                case.source, result.response.speed_kmh, len(off), n_tyres, 100 * LIFTOFF_WARNING_SHARE, worst,
                100 * share)


def _warn_side_tyres_unloaded(case: Case, result: RunResult) -> None:
    """One warning line for a curved run in which a side tyre lost contact with the beam."""
    lost = result.side_tyres_unloaded
    if not lost:
        return
    worst, share = _worst_off(result, lost)
    n_side = sum(k.endswith("_normal_force") and not k.startswith("driving_") for k in result.forces)
    a_u = "" if result.curve is None else (
        f"; the steady curve's unbalanced lateral acceleration is "
        f"{result.curve['unbalanced_lateral_acceleration_m_s2']:.2f} m/s^2")
    log.warning("%s: %g km/h: %d of %d side tyres lost contact with the beam on the curved route (%s: off for "
                "%.0f %% of the record%s); the car is then held on the beam by its other side tyres alone (check "
                "the speed against the curve's radius and cant)", case.source, result.response.speed_kmh, len(lost),
                n_side, worst, 100 * share, a_u)


def _running_safety(model, solution, t_start, duration) -> dict:
    """Running-safety indicators from the tyre forces of every solver step (a train's per car, keyed
    ``car<k>``).

    The forces of the whole simulated time (run-in, record, tail) are put on a uniform
    grid at the mean step and filtered; the indicators cover the record only.
    """
    if solution.normal_force is None:
        return {}
    n = min(len(solution.time), len(solution.normal_force))
    t_sim, nf = solution.time[:n], solution.normal_force[:n]
    h = float(np.median(np.diff(t_sim)))
    t = t_sim[0] + h * np.arange(int(round((t_sim[-1] - t_sim[0]) / h)) + 1)
    q = np.column_stack([np.interp(t, t_sim, nf[:, i]) for i in range(nf.shape[1])])
    record = (t >= t_start - 1e-9) & (t < t_start + duration - 1e-9)
    static = np.array([spec.preload for spec in model.tyres.tyres])
    if model.train is None:
        return running_safety_metrics(q, 1.0 / h, model.tyres.names, static, record)
    per_car = model.tyres.n // model.train.cars   # a train: each car's indicators, keyed car<k>, its tyres unprefixed
    out = {}
    for k in range(model.train.cars):
        cols = slice(k * per_car, (k + 1) * per_car)
        names = [name.removeprefix(f"car{k + 1}_") for name in model.tyres.names[cols]]
        out[f"car{k + 1}"] = running_safety_metrics(q[:, cols], 1.0 / h, names, static[cols], record)
    return out


def _forces_at_output(model, solution, fs, t_start, duration):
    """Tyre normal forces and air-spring deflections on the output time grid."""
    n_out = int(round(duration * fs))
    t_out = t_start + np.arange(n_out) / fs
    t_sim = solution.time
    if solution.normal_force is not None:   # the sensors may store one row more or less
        n = min(len(t_sim), len(solution.normal_force))
        t_sim = t_sim[:n]
    forces = {"time": t_out - t_start}
    liftoff = {}
    record = (t_sim >= t_start - 1e-9) & (t_sim < t_start + duration - 1e-9)
    h = float(np.median(np.diff(t_sim)))
    if solution.normal_force is not None:
        nf = solution.normal_force[: len(t_sim)]
        for i, name in enumerate(model.tyres.names):
            forces[f"{name}_normal_force"] = np.interp(t_out, t_sim, nf[:, i])
            off = float(np.count_nonzero(nf[record, i] <= 0.0) * h)
            if off > 0:
                liftoff[name] = off
    for name, d in solution.spring_displacement.items():
        forces[f"{name}_deflection"] = np.interp(t_out, solution.time, -(d[:, 2] - d[0, 2]))
    return forces, liftoff


def case_metrics(case: Case, runs: list[RunResult]) -> dict:
    """The content of ``metrics.json``.

    Per run: ``tyre_liftoff_s`` (s) and ``tyre_liftoff_share`` (share of the record, 0..1)
    of every tyre that lifted off, ``tyres_off_beam_warning``: true when a tyre was off
    the beam for more than :data:`LIFTOFF_WARNING_SHARE` of the record (on a curved route driving
    tyres only), on a curved route ``side_tyres_unloaded_warning``: true when a guide or stabilizing
    tyre lost contact with the beam at any time of the record, and ``safety``:
    the running-safety indicators of :attr:`RunResult.safety` plus ``sperling_line_share``
    per car-body vertical channel
    (:func:`monorail_exu.simulation.metrics.line_share_by_channel`); on a curved route also
    ``curve``: the steady-curve metrics of :func:`monorail_exu.simulation.curve_results.curve_metrics`
    (null where the record never reaches a steady curve); on a flexible guideway (``track.guideway``)
    also ``guideway``: :func:`monorail_exu.guideway.results.guideway_metrics`; of a train (``train``) also
    ``train``: :func:`monorail_exu.simulation.train_results.train_metrics` (its couplers' forces, each car's
    car-body vertical Sperling index and the worst car).

    A run of ``run.speed_profile`` (``run_profile.csv``): ``speed_kmh`` is the record's mean
    speed, ``speed_min_kmh`` / ``speed_max_kmh`` its extremes and ``speed_profile`` true; the
    comfort metrics cover the whole record as recorded, and the out-of-round line quantities
    (and on a curved route the curve metrics) are taken at the mean speed.
    """
    out = {"case": case.name, "provenance": provenance(dated=False), "runs": {}}
    for r in runs:
        entry = {"speed_kmh": r.response.speed_kmh,
                 "rolling_circumference_m": round(r.rolling_circumference_m, 5),
                 "tyre_liftoff_s": {k: round(v, 4) for k, v in r.liftoff_s.items()},
                 "tyre_liftoff_share": {k: round(v, 4) for k, v in r.liftoff_share.items()},
                 "tyres_off_beam_warning": bool(r.tyres_off_beam)}
        if r.response.metadata.get("speed_profile"):
            speed = r.response.speed_samples_kmh
            entry.update({"speed_profile": True, "speed_min_kmh": round(float(np.min(speed)), 4),
                          "speed_max_kmh": round(float(np.max(speed)), 4)})
        entry.update(run_metrics(r.response))
        entry["safety"] = {**r.safety,
                           "sperling_line_share": line_share_by_channel(r.response, r.rolling_circumference_m)}
        if case.route is not None:
            entry["side_tyres_unloaded_warning"] = bool(r.side_tyres_unloaded)
            entry["curve"] = r.curve
        if r.guideway_metrics is not None:
            entry["guideway"] = r.guideway_metrics
        if r.train_cars is not None:
            from monorail_exu.simulation.train_results import train_metrics

            entry["train"] = train_metrics(r.couplers, entry["channels"], r.train_cars)
        out["runs"][r.name] = entry
    return out


def case_timings(case: Case, runs: list[RunResult]) -> dict:
    """Content of ``timings.json``: per run the solver's wall time (s) and the real-time
    factor, which measure the computer, not the vehicle (kept out of ``metrics.json`` so
    that a rerun writes it byte for byte again), and the dated provenance of the run."""
    return {"case": case.name, "provenance": provenance(),
            "runs": {r.name: {"solver_wall_s": round(r.solver_wall_s, 4),
                              "real_time_factor": round(r.real_time_factor, 3)} for r in runs}}


def write_case_results(result: CaseResult, folder: Path) -> None:
    """Write a case's results into ``folder`` (which must be empty)."""
    case = result.case
    write_measurement(folder, result.responses, vehicle=case.vehicle.name,
                      description=f"simulated by monorail-exu, case {case.name}",
                      extra_manifest={"source": "simulation", "case": case.name,
                                      **({"train_cars": case.n_cars} if case.train is not None else {}),
                                      "provenance": provenance(dated=False)})
    write_yaml(folder / "case.resolved.yaml", {**case.resolved(), "provenance": provenance(dated=False)})
    write_json(folder / "metrics.json", result.metrics)
    write_json(folder / "timings.json", case_timings(case, result.runs))
    if case.output.forces:
        (folder / "forces").mkdir()
        for r in result.runs:
            columns = {**r.forces, **r.force_components}
            write_table(folder / "forces" / r.name.replace("run_", "forces_").removesuffix(".csv"), columns,
                        {c: force_unit(c) for c in columns}, case.output.format)
    guideway = [r for r in result.runs if r.guideway is not None]
    if guideway:
        (folder / "guideway").mkdir()
        for r in guideway:
            write_columns(folder / "guideway" / r.name.replace("run_", "guideway_"), r.guideway, fmt="%.9g")
    if case.output.plots:
        from monorail_exu.simulation.run_figures import write_run_figures

        write_run_figures(result, folder / "plots")


def default_out(case: Case) -> Path:
    """``results/<case name>/``."""
    return Path("results") / case.name


def run_case(case: Case, out: str | Path | None = None, force: bool = False, progress: bool = False,
             write: bool = True) -> CaseResult:
    """Simulate every speed of a case and write its results folder.

    Parameters
    ----------
    case : Case
    out : path, optional
        Results folder (default ``results/<case name>/``). It is created if missing; an
        existing empty folder is fine, a non-empty one is refused unless ``force``; the
        working folder, a parent of it, a symbolic link and a folder that holds one of
        the case's files are refused (:func:`~monorail_exu.files.results.check_target`).
    progress : bool
        Show a progress bar (simulated seconds) on stderr, if stderr is a terminal.
    write : bool
        False: return the results without writing anything.

    Returns
    -------
    CaseResult
    """
    out = Path(out) if out is not None else default_out(case)
    check_case(case)
    inputs = case_inputs(case)
    if write:
        check_target(out, force, inputs)
    speeds = run_speeds(case)
    total = len(speeds) * (case.run.run_in_s + case.run.duration_s + TAIL_S)
    runs = []
    with progress_bar(total, case.name, progress) as bar:
        for speed in speeds:
            bar.set_postfix_str("speed profile" if speed is None else f"{speed:g} km/h")
            done_before = bar.n
            runs.append(simulate_run(case, speed, progress=lambda t, b=bar, d=done_before: b.update(
                max(0, round(d + t) - b.n))))
    result = CaseResult(case, runs, case_metrics(case, runs), out if write else None)
    if write:
        with staged_folder(out, force, inputs) as tmp:
            write_case_results(result, tmp)
    return result
