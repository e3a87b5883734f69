"""The tyre element's once-per-step work as one compiled (numba) kernel.

:func:`tyre_step` does in one call what the model's pre-step needs each step (see
:func:`monorail_exu.model.builder._make_pre_step`): the Taylor predictor of the
end-of-step state, the look-up of the tabulated surface inputs, method 2's radius
deviation on the spin angle, the whole contact law of
:meth:`monorail_exu.model.tyres.RollingTyreSet.forces_and_slips` (lift-off, Fiala
saturation, effective radius gain, the lagged slips and the lag states' rows), the map
to the element's force vector and the recording of normal force and deflection. The
numpy law in :mod:`monorail_exu.model.tyres` is the reference implementation; the
kernel follows it operation by operation. In a run at varying speed the kernel reads the
speed v(t), the distance s(t) and the acceleration a(t) from the table (like the surface
inputs) and evaluates every speed-dependent term at v(t) (the slips' reference speed, the
nominal spin v / R, the lag rows' v / sigma, the spin angle at s(t) / R), and adds the drive
torque's part on the spin coordinates (:mod:`monorail_exu.model.traction`).

The constants travel as two packed arrays (floats and integers, :func:`pack_step_constants`):
unboxing an argument is most of a small kernel's call cost. Sections of the packed
arrays are addressed by the offsets stored at the head of the integer array. The three
matrices (kinematics and force map) are stored sparse, row by row (compressed sparse
rows: values among the floats, row starts and columns among the integers); skipping
their zeros leaves every sum as it is.
"""
from __future__ import annotations

import math

import numpy as np

from monorail_exu.model.jit import njit

# integer header: sizes and flags, then offsets of the sections
(N, ND, NQ, NLAG, NLAT, NT, NH, RADIUS_DEV, GAIN, RECORD, SPIN0, LAG0,
 I_LTG, I_DRIVING, I_LAT, I_LON, I_HTYRE, I_RATES, I_DISP, I_MAP,
 F_RATES, F_DISP, F_MAP, F_TYRE, F_DRIVE, F_LAG, F_HARM, VARYING, SLIP_IN,
 NSPIN, I_SPIN_OF, I_SPIN_BOGIE, F_SPIN, OFFSET, GYRO, ROLLING, I_SIDE, F_SIDE, HEADER) = range(39)
# float header: scalars
SPEED, STEP, RAMP = range(3)
# per-tyre rows of the F_TYRE section (each n long)
DELTA0, K, C, U_MAX, DU, THIRD_C_ALPHA, C_RR, TYRE_ROWS = range(8)
# per-driving-tyre rows of the F_DRIVE section (each nd long)
V_OVER_R, SAFE_C_SLIP, HAS_SLIP, GAIN_D, R_SPIN, SLIP0, R_ROLL, DRIVE_ROWS = range(8)
# per-spin-coordinate rows of the F_SPIN section (each n_spin long)
SPIN_J, SPIN_R, SPIN_LOAD, RES_DRAG, RES_ROLL, HOLD, SPIN_ROWS = range(7)


def pack_step_constants(tyres, force_map, ltg, step, ramp_s, harmonics, radius_deviation, n_t, record,
                        spin_load=None, slip_input=False, resistance=None, hold=None):
    """The kernel's constants as one float and one integer array.

    Parameters
    ----------
    tyres : RollingTyreSet
    force_map : ndarray, shape (n_q, 2 n + n_driving + 2 n_q)
        Force vector per (f_n, f_s, f_x, q*, q*'): the tyre forces' generalized forces and K, C.
    ltg : ndarray of int
        The element's coordinates among the system's ODE2 coordinates.
    step : float
        Step of the input tables, s.
    ramp_s : float
        Fade-in of the radius deviation and of the running resistance, s.
    harmonics : list of Harmonic
        Out-of-round applied as radius deviation (used if ``radius_deviation``).
    n_t : int
        Rows of the input tables.
    record : bool
        Whether the kernel records normal force and deflection.
    spin_load : ndarray, shape (n_spin,), optional
        A run at varying speed (:mod:`monorail_exu.model.traction`): generalized force on each
        spin coordinate per unit acceleration, N m / (m/s^2); the kernel then reads speed,
        distance and acceleration from the table's last three columns.
    slip_input : bool
        Whether the table carries a third block of n columns after the surface inputs, a
        curved beam's slip input per tyre, and then a block of n_driving columns, each driving
        tyre's longitudinal slip input (its ground speed over v less 1;
        :mod:`monorail_exu.inputs.route_inputs`).
    resistance : (ndarray, ndarray), optional
        With ``spin_load``: the drive torque's share of the running resistance on each spin
        coordinate, per (m/s)^2 of speed and at full rolling start-up, N m
        (:func:`monorail_exu.model.traction.resistance_torques`).
    hold : ndarray, shape (n_spin,), optional
        With ``spin_load``: the holding brake's damping of each spin coordinate while the motion
        stands still (v = 0), N m s (:func:`monorail_exu.model.traction.holding_brake_damping`).

    Returns
    -------
    floats : ndarray of float64
    ints : ndarray of int64
    """
    n, nq, ns = tyres.n, tyres.n_q, tyres.n_spin
    d = tyres.driving
    nd = len(d)
    gain = np.array([x.effective_radius_gain for x in tyres.tyres])[d] if nd else np.zeros(0)
    per_tyre = np.vstack([tyres.delta0, tyres.k, tyres.c, tyres.u_max, tyres._du, tyres._third_c_alpha, tyres.c_rr])
    per_driving = np.vstack([tyres._v_over_r, tyres._safe_c_slip, tyres._has_slip, gain, tyres._r_spin_d,
                             tyres._slip0, tyres.r_roll[d]])
    zero = np.zeros(ns)
    drag, rolling = resistance if resistance is not None else (zero, zero)
    per_spin = np.vstack([tyres.spin_inertia, tyres.spin_radius, zero if spin_load is None else spin_load,
                          drag, rolling, zero if hold is None else hold])
    per_lag = np.concatenate([tyres._lag_sigma, tyres._lag_scale])
    used = list(harmonics) if radius_deviation else []
    harm = np.array([[h.order, h.amplitude, h.phase] for h in used], dtype=float).reshape(-1, 3)
    side = np.where(tyres.has_spin, 0.0, 1.0)
    side_map = -(tyres.J_x * side[:, None]).T   # generalized force of the side tyres' rolling resistance
    rates, disp, fmap, smap = (_sparse_rows(a) for a in (tyres._rates, tyres._displacements, force_map, side_map))
    float_sections = [np.array([tyres.speed, step, ramp_s]), rates[0], disp[0], fmap[0],
                      per_tyre, per_driving, per_lag, harm, per_spin, smap[0]]
    int_sections = [np.asarray(ltg, dtype=np.int64), d, tyres.lag_lat, tyres._lon_in_d,
                    np.array([h.tyre for h in used], dtype=np.int64), rates[1], disp[1], fmap[1],
                    tyres.spin_of, tyres.spin_bogie, smap[1]]
    ints = np.zeros(HEADER, dtype=np.int64)
    ints[[N, ND, NQ, NLAG, NLAT, NT, NH, NSPIN]] = n, nd, nq, tyres.n_lag, len(tyres.lag_lat), n_t, len(used), ns
    ints[[RADIUS_DEV, GAIN, RECORD, VARYING]] = bool(used), not np.all(gain == 1.0), record, spin_load is not None
    ints[[OFFSET, GYRO, ROLLING]] = tyres._offset, tyres._gyro, tyres._rr
    ints[SPIN0], ints[LAG0], ints[SLIP_IN] = tyres.spin.start, tyres.lag.start, slip_input
    floats = []
    at = 0
    for key, part in zip((None, F_RATES, F_DISP, F_MAP, F_TYRE, F_DRIVE, F_LAG, F_HARM, F_SPIN, F_SIDE),
                         float_sections):
        if key is not None:
            ints[key] = at
        floats.append(np.ravel(part))
        at += part.size
    int_parts = [ints]
    at = HEADER
    for key, part in zip((I_LTG, I_DRIVING, I_LAT, I_LON, I_HTYRE, I_RATES, I_DISP, I_MAP, I_SPIN_OF,
                          I_SPIN_BOGIE, I_SIDE), int_sections):
        ints[key] = at
        int_parts.append(np.asarray(part, dtype=np.int64).ravel())
        at += np.asarray(part).size
    return np.concatenate(floats).astype(np.float64), np.concatenate(int_parts)


def _sparse_rows(a):
    """A matrix as (values, row starts and column indices): its nonzeros row by row, in column order."""
    rows, cols = np.nonzero(a)
    starts = np.searchsorted(rows, np.arange(a.shape[0] + 1))
    return a[rows, cols], np.concatenate([starts, cols]).astype(np.int64)


@njit(cache=True)
def _matvec(fc, at, ic, structure, rows, x, out):
    """out = A x, A stored sparse: values from fc[at], row starts and columns from ic[structure]."""
    columns = structure + rows + 1
    for r in range(rows):
        s = 0.0
        for k in range(ic[structure + r], ic[structure + r + 1]):
            s += fc[at + k] * x[ic[columns + k]]
        out[r] = s


@njit(cache=True)
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True)
def _fade(t, duration):
    """Raised-cosine fade-in weight and its rate at t (:func:`monorail_exu.inputs.excitation.ramp`)."""
    if duration <= 0:
        return 1.0, 0.0
    tau = min(max(t / duration, 0.0), 1.0)
    w = 0.5 * (1.0 - math.cos(math.pi * tau))
    wd = 0.5 * math.pi / duration * math.sin(math.pi * tau) if 0 < t < duration else 0.0
    return w, wd


@njit(cache=True)
def _startup(v):
    """:func:`monorail_exu.model.tyres.rolling_startup` of one speed."""
    x = min(max((v - 0.125) / 0.375, 0.0), 1.0)
    return x - math.sin(2.0 * math.pi * x) / (2.0 * math.pi)


@njit(cache=True)
def _read_inputs(table, t, step, last, n, mo, varying, slip_input, speed, u, ud, a_in, a_x):
    """The surface inputs, the slip inputs (lateral, longitudinal) and the motion (v, s, a) at t: exact on
    the grid, linear between."""
    s = t / step
    i = int(np.rint(s))
    travelled, accel = speed * t, 0.0
    if abs(s - i) < 1e-6:
        i = min(max(i, 0), last)
        for k in range(n):
            u[k] = table[i, k]
            ud[k] = table[i, n + k]
        if varying:
            speed, travelled, accel = table[i, mo], table[i, mo + 1], table[i, mo + 2]
        if slip_input:
            for k in range(n):
                a_in[k] = table[i, 2 * n + k]
            for j in range(len(a_x)):
                a_x[j] = table[i, 3 * n + j]
        return speed, travelled, accel
    i0 = min(max(int(math.floor(s)), 0), last - 1)
    w = min(max(s - i0, 0.0), 1.0)
    for k in range(n):
        u[k] = (1 - w) * table[i0, k] + w * table[i0 + 1, k]
        ud[k] = (1 - w) * table[i0, n + k] + w * table[i0 + 1, n + k]
    if varying:
        speed = (1 - w) * table[i0, mo] + w * table[i0 + 1, mo]
        travelled = (1 - w) * table[i0, mo + 1] + w * table[i0 + 1, mo + 1]
        accel = (1 - w) * table[i0, mo + 2] + w * table[i0 + 1, mo + 2]
    if slip_input:
        for k in range(n):
            a_in[k] = (1 - w) * table[i0, 2 * n + k] + w * table[i0 + 1, 2 * n + k]
        for j in range(len(a_x)):
            a_x[j] = (1 - w) * table[i0, 3 * n + j] + w * table[i0 + 1, 3 * n + j]
    return speed, travelled, accel


@njit(cache=True)
def _radius_deviation(fc, ic, t, travelled, speed, q, qd, dR, dRd):
    """Method 2: each driving tyre's radius deviation at its wheel's angle s / R_a + phi_a, faded in."""
    nd, fd, drv, sp = ic[ND], ic[F_DRIVE], ic[I_DRIVING], ic[I_SPIN_OF]
    w, wd = _fade(t, fc[RAMP])
    r = np.zeros(nd)
    rt = np.zeros(nd)
    for m in range(ic[NH]):
        j = ic[ic[I_HTYRE] + m]
        order, amplitude, phase = fc[ic[F_HARM] + 3 * m], fc[ic[F_HARM] + 3 * m + 1], fc[ic[F_HARM] + 3 * m + 2]
        arg = order * (travelled / fc[fd + R_SPIN * nd + j] + q[ic[SPIN0] + ic[sp + j]]) + phase
        r[j] += amplitude * math.cos(arg)
        rt[j] -= amplitude * order * math.sin(arg)
    for j in range(nd):
        r_spin = fc[fd + R_SPIN * nd + j]
        dR[ic[drv + j]] = w * r[j]
        dRd[ic[drv + j]] = wd * r[j] + w * rt[j] * (speed / r_spin + qd[ic[SPIN0] + ic[sp + j]])


@njit(cache=True)
def _spin_loads(fc, ic, speed, accel, w, startup, q, qd, force):
    """The axles' gyroscopic moments on their bogies and, at varying speed, the drive torque and the
    holding brake at a standstill."""
    ns, f0, s0 = ic[NSPIN], ic[F_SPIN], ic[SPIN0]
    if ic[GYRO]:
        for a in range(ns):
            h = fc[f0 + SPIN_J * ns + a] * (speed / fc[f0 + SPIN_R * ns + a])
            b = 6 * ic[ic[I_SPIN_BOGIE] + a]
            force[b + 3] += h * qd[b + 5]
            force[b + 5] -= h * qd[b + 3]
    if ic[VARYING]:   # traction or braking: the drive torque less the nominal spin's inertia
        for a in range(ns):
            force[s0 + a] += accel * fc[f0 + SPIN_LOAD * ns + a] + w * (
                fc[f0 + RES_DRAG * ns + a] * speed * speed + fc[f0 + RES_ROLL * ns + a] * startup)
        if speed <= 0.0:   # at a standstill the holding brake damps the spins
            for a in range(ns):
                force[s0 + a] -= fc[f0 + HOLD * ns + a] * qd[s0 + a]


@njit(cache=True)
def _rolling_resistance(fc, ic, weight, f_n, f_rr, force):
    """Rolling resistance c_rr f_n: the side tyres' at their contacts, the driving tyres' moments on spin and pitch."""
    n, nd, nq, ft, fd = ic[N], ic[ND], ic[NQ], ic[F_TYRE], ic[F_DRIVE]
    for k in range(n):
        f_rr[k] = weight * fc[ft + C_RR * n + k] * f_n[k]
    side = np.empty(nq)
    _matvec(fc, ic[F_SIDE], ic, ic[I_SIDE], nq, f_rr, side)
    for c in range(nq):
        force[c] += side[c]
    for j in range(nd):
        moment = f_rr[ic[ic[I_DRIVING] + j]] * fc[fd + R_ROLL * nd + j]
        a = ic[ic[I_SPIN_OF] + j]
        force[ic[SPIN0] + a] -= moment
        force[6 * ic[ic[I_SPIN_BOGIE] + a] + 4] -= moment


@njit(cache=True)
def _slips(fc, ic, speed, rates, disp, u, a_in, a_x, dR):
    """Slip velocities (v_lat = v tan(alpha), v_sx = -v kappa: no division by v) and the instantaneous
    slips tan(alpha), kappa (0 where v = 0: only relaxed tyres run there)."""
    n, nd, fd, drv = ic[N], ic[ND], ic[F_DRIVE], ic[I_DRIVING]
    inv_v = 1.0 / speed if speed > 0 else 0.0
    same = speed == fc[SPEED]
    v_lat = np.empty(n)
    tan_a0 = np.empty(n)
    for k in range(n):
        heading = disp[n + k] + a_in[k] if ic[SLIP_IN] else disp[n + k]
        v_lat[k] = rates[n + k] * fc[SPEED] + speed * heading
        tan_a0[k] = rates[n + k] + heading if same else v_lat[k] * inv_v
    v_sx = np.empty(nd)
    kappa0 = np.empty(nd)
    for j in range(nd):
        dj = ic[drv + j]
        radius = disp[dj] - u[dj]
        if ic[GAIN]:
            radius = fc[fd + GAIN_D * nd + j] * radius
            if ic[RADIUS_DEV]:
                radius += (1.0 - fc[fd + GAIN_D * nd + j]) * dR[dj]
        v_over_r = fc[fd + V_OVER_R * nd + j] if same else speed / fc[fd + R_SPIN * nd + j]
        vs = rates[2 * n + j] - (v_over_r + rates[2 * n + nd + j]) * radius
        if ic[OFFSET]:
            vs = vs + speed * fc[fd + SLIP0 * nd + j]
        if ic[SLIP_IN]:   # against the tyre's own ground speed v (1 + a_x)
            vs = vs + speed * a_x[j]
        v_sx[j] = vs
        kappa0[j] = vs * -inv_v
    return v_lat, tan_a0, v_sx, kappa0


@njit(cache=True)
def _fiala(fc, ic, f_n, tan_a, kappa, f_s, f_x):
    """The Fiala slip forces: lateral f_s of every tyre, longitudinal f_x of the driving tyres (N)."""
    n, nd, ft, fd, drv = ic[N], ic[ND], ic[F_TYRE], ic[F_DRIVE], ic[I_DRIVING]
    slip = np.empty(n)
    for k in range(n):
        slip[k] = tan_a[k] * tan_a[k]
    for j in range(nd):
        slip[ic[drv + j]] += kappa[j] * kappa[j]
    uf = np.empty(n)
    for k in range(n):
        sl = min(math.sqrt(slip[k]), 1.0)
        uf[k] = f_n[k] * (fc[ft + U_MAX * n + k] - fc[ft + DU * n + k] * sl)
        y = 1.0 - min(fc[ft + THIRD_C_ALPHA * n + k] * abs(tan_a[k]) / (uf[k] + 1e-30), 1.0)
        f_s[k] = -uf[k] * (1.0 - y * y * y) * _sign(tan_a[k])
    for j in range(nd):
        ufd = uf[ic[drv + j]]
        r = 2.0 * fc[fd + SAFE_C_SLIP * nd + j] * abs(kappa[j]) / (ufd + 1e-30)
        g = 1.0 - 0.5 / r if r >= 1.0 else 0.5 * r
        f_x[j] = _sign(kappa[j]) * ufd * g * fc[fd + HAS_SLIP * nd + j]


@njit(cache=True)
def predicted_state(q_all, qd_all, qdd_all, t, clock, ic, first, nq):
    """The Taylor predictor of a step's end state that every compiled pre-step uses: the
    coordinates ``ic[first:first + nq]`` of the system's q, q', q'' at the step's start carried
    to its end ``t`` (q + h q' + h^2/2 q'', q' + h q''), with ``clock`` (time of the last call,
    time of the state then) updated as :func:`tyre_step` does (a retried, smaller step comes
    with t not beyond the last call's). Returns (q, q')."""
    t_n = clock[0] if t > clock[0] else clock[1]
    clock[0], clock[1] = t, t_n
    h = t - t_n
    q = np.empty(nq)
    qd = np.empty(nq)
    for j in range(nq):
        g = ic[first + j]
        q[j] = q_all[g] + h * qd_all[g] + 0.5 * h * h * qdd_all[g]
        qd[j] = qd_all[g] + h * qdd_all[g]
    return q, qd


@njit(cache=True)
def _fill_skipped_rows(record, last, i, n):
    """Rows of the grid between the last call's row ``last`` and this call's ``i`` that no call
    wrote, linearly interpolated between the two.

    After a rejected step the solver retries a shorter one and then lengthens it again, so
    that its steps end between grid times and ``rint(t / step)`` can jump a row (``t`` at
    4.5 and 5.5 steps: rows 4 and 6). Such a row kept a zero normal force (a false lift-off)
    or what the rejected step's diverging state wrote there; a retried step never reaches
    beyond the rejected one, so every row a rejected step wrote is written again, by a call
    or by this fill, once the run passes it.
    """
    if last < 0 or i <= last + 1:
        return
    for j in range(last + 1, i):
        w = (j - last) / (i - last)
        for r in range(record.shape[0]):
            for k in range(n):
                record[r, j, k] = (1.0 - w) * record[r, last, k] + w * record[r, i, k]


@njit(cache=True)
def tyre_step(q_all, qd_all, qdd_all, t, clock, fc, ic, table, force, record):
    """One step's tyre work: set ``force`` (the element's force vector) for the step ending at ``t``.

    Parameters
    ----------
    q_all, qd_all, qdd_all : ndarray
        The system's ODE2 coordinates, velocities and accelerations at the start of the step.
    t : float
        End of the step, s (Exudyn's pre-step time).
    clock : ndarray, shape (3,)
        Time of the last call and the time of the state then, s, and the grid row the last
        call recorded (-1 before any); updated here (a retried, smaller step comes with t not
        beyond the last call's; :func:`_fill_skipped_rows`).
    fc, ic : ndarray
        Packed constants (:func:`pack_step_constants`).
    table : ndarray, shape (n_t, 2 n), (n_t, 3 n + n_d), (n_t, 2 n + 3) or (n_t, 3 n + n_d + 3)
        Surface displacement (m) and its rate (m/s) along each tyre's normal on the step grid;
        optionally a slip input tan(alpha) per tyre added to its instantaneous slip and a
        longitudinal slip input per driving tyre (its ground speed over v less 1: the route's,
        on a curved beam); last, in a run at varying speed, the speed v (m/s), the distance
        travelled s (m) and the acceleration a (m/s^2) (:meth:`monorail_exu.inputs.motion.Motion.table`).
    force : ndarray, shape (n_q,)
        Output: Q(q*, q*', u) + K q* + C q*' (N, N m), and at varying speed the drive torque.
    record : ndarray, shape (2, n_t, n) or (4, n_t, n)
        Output, if recording: normal force (N) and deflection (m) at each grid time; with four
        rows also the slip-axis force (N) and the longitudinal force (N: the driving tyres' slip
        force, the side tyres' rolling resistance).
    """
    n, nd, nq, n_lag, n_lat = ic[N], ic[ND], ic[NQ], ic[NLAG], ic[NLAT]
    speed, step = fc[SPEED], fc[STEP]
    varying = ic[VARYING]
    t_n = clock[0] if t > clock[0] else clock[1]
    clock[0], clock[1] = t, t_n
    h = t - t_n
    # Taylor predictor of the end-of-step state
    x = np.empty(2 * n + nd + 2 * nq)   # (f_n, f_s, f_x, q*, q*') for the force map
    q = x[2 * n + nd:2 * n + nd + nq]
    qd = x[2 * n + nd + nq:]
    hh = 0.5 * h * h
    for j in range(nq):
        g = ic[ic[I_LTG] + j]
        q[j] = q_all[g] + h * qd_all[g] + hh * qdd_all[g]
        qd[j] = qd_all[g] + h * qdd_all[g]
    # surface inputs at t; a curved beam's slip inputs (a block of n, one of n_d columns); the motion last
    u = np.empty(n)
    ud = np.empty(n)
    a_in = np.zeros(n)
    a_x = np.zeros(nd)
    slip_input = ic[SLIP_IN]
    mo = 3 * n + nd if slip_input else 2 * n
    speed, travelled, accel = _read_inputs(table, t, step, ic[NT] - 1, n, mo, varying, slip_input, speed,
                                           u, ud, a_in, a_x)
    drv = ic[I_DRIVING]
    dR = np.zeros(n)
    dRd = np.zeros(n)
    if ic[RADIUS_DEV]:
        _radius_deviation(fc, ic, t, travelled, speed, q, qd, dR, dRd)
    # kinematics: rates (normal, slip axis / v, rolling slip, spin) and displacements
    rates = np.empty(2 * n + 2 * nd)
    disp = np.empty(2 * n)
    _matvec(fc, ic[F_RATES], ic, ic[I_RATES], 2 * n + 2 * nd, qd, rates)
    _matvec(fc, ic[F_DISP], ic, ic[I_DISP], 2 * n, q, disp)
    ft = ic[F_TYRE]
    f_n = x[:n]
    f_s = x[n:2 * n]
    f_x = x[2 * n:2 * n + nd]
    delta = np.empty(n)
    for k in range(n):
        dk = fc[ft + DELTA0 * n + k] + u[k] - disp[k]
        ddk = ud[k] - rates[k]
        if ic[RADIUS_DEV]:
            dk = dk + dR[k]
            ddk = ddk + dRd[k]
        fk = fc[ft + K * n + k] * dk
        fk += fc[ft + C * n + k] * ddk
        f_n[k] = 0.0 if (fk < 0.0 or dk <= 0.0) else fk
        delta[k] = dk
    # slip velocities (v_lat = v tan(alpha), v_sx = -v kappa: no division by v), the instantaneous
    # slips (tan_a0, kappa0) and those entering the law (lagged where sigma > 0)
    v_lat, tan_a0, v_sx, kappa0 = _slips(fc, ic, speed, rates, disp, u, a_in, a_x, dR)
    tan_a = tan_a0.copy()
    kappa = kappa0.copy()
    fl = ic[F_LAG]
    for m in range(n_lag):
        e = q[ic[LAG0] + m] / fc[fl + m]
        if m < n_lat:
            tan_a[ic[ic[I_LAT] + m]] = e
        else:
            kappa[ic[ic[I_LON] + m - n_lat]] = e
    _fiala(fc, ic, f_n, tan_a, kappa, f_s, f_x)
    # force vector, then the lag rows' input part: C / sigma (v slip - e' - (v / sigma) e)
    _matvec(fc, ic[F_MAP], ic, ic[I_MAP], nq, x, force)
    for m in range(n_lag):
        c = ic[LAG0] + m
        sl = v_lat[ic[ic[I_LAT] + m]] if m < n_lat else -v_sx[ic[ic[I_LON] + m - n_lat]]
        sigma = fc[fl + m]
        force[c] += fc[fl + n_lag + m] * (sl - qd[c] - (speed / sigma) * q[c])
    # the running resistance fades in with the inputs
    weight, startup = 0.0, 0.0
    if ic[ROLLING] or varying:
        weight = _fade(t, fc[RAMP])[0]
        startup = _startup(speed)
    f_rr = np.zeros(n)
    if ic[ROLLING]:
        _rolling_resistance(fc, ic, weight * startup, f_n, f_rr, force)
    _spin_loads(fc, ic, speed, accel, weight, startup, q, qd, force)
    if ic[RECORD]:
        i = int(np.rint(t / step))
        if 0 <= i < ic[NT]:
            for k in range(n):
                record[0, i, k] = f_n[k]
                record[1, i, k] = delta[k]
            if record.shape[0] > 2:   # the force components: slip-axis and longitudinal forces
                for k in range(n):
                    record[2, i, k] = f_s[k]
                    record[3, i, k] = -f_rr[k]
                for j in range(nd):
                    record[3, i, ic[drv + j]] = f_x[j]
            _fill_skipped_rows(record, int(clock[2]), i, n)
            clock[2] = i
