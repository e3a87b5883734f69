"""Time integration of a built model: implicit generalized-alpha, results as Response."""
from __future__ import annotations

import logging
import time as _time
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction

import exudyn as exu
import numpy as np
from scipy.signal import resample_poly

from monorail_exu.errors import SolverError
from monorail_exu.model.builder import Model
from monorail_exu.response import Response

log = logging.getLogger(__name__)


@dataclass
class SolverSettings:
    """How a model is integrated.

    Parameters
    ----------
    step_s : float
        Time step, s.
    spectral_radius : float
        Numerical damping rho_infinity of generalized-alpha (1: none).
    newton : str
        ``modified`` (Jacobian kept while it converges; fast) or ``full``.
    newton_tolerance : float
        Relative tolerance of Newton's residual in each step (Exudyn's
        ``newton.relativeTolerance``), dimensionless; default 1e-6, the loosest for
        which the step-accuracy bands hold unchanged (Exudyn's own 1e-8 changes the main
        case's accelerations by about 1e-5 of their rms and its metrics by about 5e-6,
        and costs about 1.25 times a step: more modified-Newton iterations).
    newton_absolute_tolerance : float, optional
        Absolute tolerance of Newton's residual (Exudyn's ``newton.absoluteTolerance``), N;
        default None: :func:`newton_absolute_tolerance` of the model's weight.
    """

    step_s: float = 0.002
    spectral_radius: float = 0.9
    newton: str = "modified"
    newton_tolerance: float = 1e-6
    newton_absolute_tolerance: float | None = None


#: Newton's absolute tolerance in units of the round-off of the model's force scale, eps * M g.
#: Newton's residual is a sum of forces of the order of the weight (tyre loads, air-spring
#: preloads): it cannot be computed more accurately than a few eps * M g (about 7e-11 N for the
#: reference car; a smooth run after a local dip stalls at 2e-10 to 5e-10 N, where Exudyn's own
#: 1e-10 N can never be met). 100 eps * M g = 7.4e-9 N for the reference car.
ROUND_OFF_MARGIN = 100.0


def newton_absolute_tolerance(force_scale_n: float) -> float:
    """Newton's absolute residual tolerance for a model whose forces are of the order of ``force_scale_n``.

    Parameters
    ----------
    force_scale_n : float
        The model's force scale, N: its weight M g (car body and bogies).

    Returns
    -------
    float
        :data:`ROUND_OFF_MARGIN` times the round-off of that force, ``eps * force_scale_n``, N.
        Newton stops at this residual whatever the relative tolerance asks: below it the
        residual is round-off, which no iteration reduces. It lies far below the residual the
        relative tolerance accepts in a moving car (of the order of 1e-6 of the inertial
        forces, 1e-2 N), so it only takes over when the car runs almost without excitation.
    """
    return ROUND_OFF_MARGIN * float(np.finfo(float).eps) * float(force_scale_n)


@dataclass
class Solution:
    """Raw result of one integration."""

    time: np.ndarray            # s, every step
    accelerations: dict         # sensor name -> (n, 3) m/s^2
    spring_displacement: dict   # air spring name -> (n, 3) m
    normal_force: np.ndarray | None
    deflection: np.ndarray | None
    wall_s: float               # SolveDynamic only, s
    end_time: float
    side_force: np.ndarray | None = None          # slip-axis force per grid time and tyre, N
    longitudinal_force: np.ndarray | None = None  # longitudinal force (driving tyres; 0 others), N
    carbody_rotation: np.ndarray | None = None    # (n, 3) rad, curved routes: the car body's rotation in its frame
    coupler_force: dict | None = None   # a train: (k, k + 1) -> (n, 3) the coupler's force k e + c e', N


def simulation_settings(settings: SolverSettings, end_time: float,
                        force_scale_n: float | None = None, sparse: bool = False) -> exu.SimulationSettings:
    """Exudyn settings for a batch run: no solution file, sensors stored every step.

    Parameters
    ----------
    settings : SolverSettings
    end_time : float
        Simulated time, s.
    force_scale_n : float, optional
        The model's weight, N: Newton's absolute tolerance is :func:`newton_absolute_tolerance`
        of it (unless ``settings.newton_absolute_tolerance`` is given); None keeps Exudyn's.
    sparse : bool
        Solve the linear systems with Exudyn's sparse solver (EigenSparse) instead of the dense one: a
        train's (its cars are coupled only at their ends; 6 cars: about 25 % less a step,
        benchmarks/bench_train.py); one car is faster dense.
    """
    ss = exu.SimulationSettings()
    n = int(round(end_time / settings.step_s))
    ss.timeIntegration.numberOfSteps = n
    ss.timeIntegration.endTime = n * settings.step_s
    ss.timeIntegration.generalizedAlpha.spectralRadius = settings.spectral_radius
    ss.timeIntegration.newton.useModifiedNewton = settings.newton == "modified"
    ss.timeIntegration.newton.relativeTolerance = settings.newton_tolerance
    if settings.newton_absolute_tolerance is not None:
        ss.timeIntegration.newton.absoluteTolerance = settings.newton_absolute_tolerance
    elif force_scale_n is not None:
        ss.timeIntegration.newton.absoluteTolerance = newton_absolute_tolerance(force_scale_n)
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.adaptiveStep = True
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = settings.step_s
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse if sparse else exu.LinearSolverType.EXUdense
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


@contextmanager
def exudyn_silenced():
    """Keep Exudyn from printing to the console (its failure banner included) inside the block."""
    before = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = before


def where_in_run(t: float, record_start_s: float | None, record_s: float | None) -> str:
    """Where a simulated time lies: ``in the run-in``, ``4.2 s into the record`` or after it."""
    if record_start_s is None:
        return ""
    if t < record_start_s:
        return f", in the run-in (run.run_in_s = {record_start_s:g} s)"
    into = t - record_start_s
    if record_s is not None and into >= record_s:
        return f", after the record (in the {into - record_s:.3f} s simulated past its end)"
    return f", {into:.3f} s into the record (after run.run_in_s = {record_start_s:g} s)"


#: What to try when Newton does not converge, from trials: a run whose residual stalled at round-off
#: (a smooth beam after a 5 mm dip at 70 km/h, under Exudyn's absolute tolerance of 1e-10 N) finished
#: with newton_tolerance 1e-4, but failed again with a step of 0.5, 1 or 4 ms, with full Newton and
#: with 1e-8; 1e-4 moves the main case's metrics by up to 0.3 % (1e-5: 0.01 %). Tyres that lift off
#: (30 mm runout, 50 mm dips, a track 300 times too rough, all at 80 km/h) did not stop a run.
NOT_CONVERGED_REMEDY = ("try a looser solver.newton_tolerance, e.g. 1e-5 or 1e-4 (it lets a run whose Newton "
                        "residual stalls at round-off finish; 1e-4 moves the main case's metrics by up to 0.3 %); "
                        "a smaller solver.step_s or newton: full did not help in such runs")


def not_converged_message(reached: float, end_time: float, speed: float, where: str) -> str:
    """The one line of a run whose time integration stopped.

    Parameters
    ----------
    reached, end_time : float
        Simulated time reached and asked for, s.
    speed : float
        Running speed at ``reached``, m/s.
    where : str
        :func:`where_in_run` of ``reached``.
    """
    return (f"time integration did not converge at t = {reached:.3f} s of {end_time:.3f} s "
            f"(speed {speed * 3.6:g} km/h){where}; Newton failed even at the reduced steps Exudyn tried; "
            f"{NOT_CONVERGED_REMEDY}")


def _speed_at(model: Model, t: float) -> float:
    """The running speed at time t, m/s (a speed profile's at t)."""
    return model.speed if model.motion is None else float(np.interp(t, model.motion.time, model.motion.speed))


def solve(model: Model, settings: SolverSettings, end_time: float, record_start_s: float | None = None,
          record_s: float | None = None) -> Solution:
    """Integrate ``model`` from t = 0 to ``end_time``.

    Exudyn prints nothing during the integration; a failure is reported by the
    :class:`SolverError` alone.

    Parameters
    ----------
    end_time : float
        Simulated time, s.
    record_start_s, record_s : float, optional
        Start (the run-in) and length of the record, s: a failure then says whether
        it happened in the run-in or in the record.

    Raises
    ------
    SolverError
        If Newton does not converge; the message gives the time reached, where it
        lies in the run, and what to try.
    BaseException
        Whatever the pre-step raised (a KeyboardInterrupt stays one), and any other
        error of Exudyn's, as what it is: only a failed Newton iteration is a
        SolverError.
    ValueError
        A model built ``linear_only`` (it has no pre-step and no sensors).
    """
    if model.pre_step is None:
        raise ValueError("this model was built linear_only (for the linearization): it has no tyre pre-step "
                         "and no sensors; build it with model_for_case(case, speed_kmh, duration_s) to solve it")
    ss = simulation_settings(settings, end_time,
                             force_scale_n=model.n_cars * model.vehicle.total_mass * model.vehicle.gravity,
                             sparse=model.n_cars > 1)
    if model.tyres.n_lag:   # massless lag states: M is singular; the start is static equilibrium
        ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    mbs = model.mbs
    start = _time.perf_counter()
    model.pre_step_error = None
    try:
        with exudyn_silenced():
            ok = exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.GeneralizedAlpha,
                                  showHints=False, showCausingItems=False)
    except Exception as exc:
        if model.pre_step_error is not None:   # raised in the pre-step (Ctrl-C, out of memory, a bug)
            raise model.pre_step_error from None
        if not isinstance(exc, exu.SolverError):   # not Newton's failure: reported as what it is
            raise
        ok = False
        log.debug("SolveDynamic raised %r", exc)
    finally:
        # The system holds the pre-step, whose closure holds the model, which holds the system: a
        # cycle through Exudyn's C++ side that Python's collector cannot see. Releasing the
        # function lets the model and its input tables go when the caller drops them (a study
        # worker ran out of memory after a thousand tasks without it: 11 MB a task).
        mbs.SetPreStepUserFunction(0)
    wall = _time.perf_counter() - start
    reached = model.last_time
    if not ok or reached < ss.timeIntegration.endTime - 1.5 * settings.step_s:
        raise SolverError(not_converged_message(reached, end_time, _speed_at(model, reached),
                                                where_in_run(reached, record_start_s, record_s)))
    acc = {}
    time = None
    for name, s in model.sensors.items():
        data = np.asarray(mbs.GetSensorStoredData(s))
        time = data[:, 0]
        acc[name] = data[:, 1:4]
    if model.bending is not None:
        eta_dd = np.asarray(mbs.GetSensorStoredData(model.bending["sensor"]))[:, 1]
        for name, phi in model.bending["shape"].items():
            acc[name] = acc[name].copy()
            acc[name][:, 2] += phi * eta_dd
    springs = {name: np.asarray(mbs.GetSensorStoredData(s))[:, 1:4] for name, s in model.spring_sensors.items()}
    rotation = (np.asarray(mbs.GetSensorStoredData(model.carbody_roll_sensor))[:, 1:4]
                if model.carbody_roll_sensor is not None else None)
    couplers = ({pair: np.asarray(mbs.GetSensorStoredData(s))[:, 1:4] for pair, s in model.coupler_sensors.items()}
                if model.train is not None else None)
    if couplers and model.slack_record is not None:   # the dead band's remainder: the force the coupler carries
        for m, pair in enumerate(sorted(couplers)):
            rows = np.clip(np.rint(time / model.step).astype(int), 0, len(model.slack_record) - 1)
            couplers[pair] = couplers[pair].copy()
            couplers[pair][:, 0] += model.slack_record[rows, m]
    return Solution(time, acc, springs, model.normal_force, model.deflection, wall, reached,
                    model.side_force, model.longitudinal_force, rotation, couplers)


def to_response(solution: Solution, speed_kmh: float, sample_rate_hz: float, t_start: float,
                duration_s: float, name: str = "", metadata: dict | None = None) -> Response:
    """Resample the sensor accelerations to the output rate and cut the record.

    Anti-aliased polyphase resampling (scipy.signal.resample_poly) from the solver's
    step rate; the record starts at ``t_start`` (after the run-in) and holds
    ``duration_s * sample_rate_hz`` samples.
    """
    t = solution.time
    h = float(np.median(np.diff(t)))
    ratio = Fraction(sample_rate_hz * h).limit_denominator(1000)
    n_out = int(round(duration_s * sample_rate_hz))
    channels = {}
    for sensor, a in solution.accelerations.items():
        for k, axis in enumerate("xyz"):
            y = resample_poly(a[:, k], ratio.numerator, ratio.denominator)
            i0 = int(round(t_start * sample_rate_hz))
            seg = y[i0:i0 + n_out]
            if len(seg) < n_out:
                raise SolverError(f"record too short: {len(seg)} of {n_out} samples")
            channels[f"{sensor}_{axis}"] = seg
    time = np.arange(n_out) / sample_rate_hz
    return Response(time, channels, speed_kmh, source="simulation", name=name, metadata=metadata or {})
