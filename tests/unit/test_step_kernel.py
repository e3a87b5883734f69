"""The compiled per-step kernel against the numpy contact law (the reference implementation):
the same force vector and recorded normal, side and longitudinal force and deflection to 1e-10,
on random states that include lift-off and slip saturation, with and without relaxation,
method 2, a gain, a curved beam's slip input, a worn tyre on a shared axle, independent wheels,
rolling resistance and speeds down to standstill."""
import numpy as np
import pytest

from monorail_exu.config.vehicle import load_vehicle
from monorail_exu.inputs.excitation import TyreInputs, ramp
from monorail_exu.inputs.wheels import Harmonic, harmonic_sum
from monorail_exu.model.layout import bogie_cogs, tyre_layout
from monorail_exu.model.step_kernel import pack_step_constants, tyre_step
from monorail_exu.model.tyres import RollingTyreSet, rolling_startup

V = 60 / 3.6
STEP = 0.002
N_T = 40
HARMONICS = [Harmonic(0, 1, 0.006, 0.3), Harmonic(3, 2, 0.004, -1.0), Harmonic(0, 3, 0.002, 2.0)]


def tyre_set(sigma=0.0, gain=1.0, worn=False, independent=False, rolling=0.0):
    """The reference car's tyres; ``worn``: the front bogie's leading left tyre 8 mm smaller (a force
    pair on its axle), ``rolling``: that rolling resistance coefficient on every tyre."""
    keys = {f"{k}_tyre.relaxation_length": sigma for k in ("driving", "guide", "stabilizing")} if sigma else {}
    if gain != 1.0:
        keys["driving_tyre.effective_radius_gain"] = gain
    if independent:
        keys["driving_tyre.independent_wheels"] = True
    v = load_vehicle(overrides=keys or None)
    specs = tyre_layout(v)
    if worn:
        specs[0].radius -= 0.008
    for t in specs:
        t.rolling_resistance = rolling
    return RollingTyreSet(specs, 2, bogie_cogs(v), V)


def random_state(tyres, rng):
    """Bogie motion of some mm and mrad, spin-rate and lag-state slips up to a few tenths."""
    nq = tyres.n_q
    scale = np.tile([0.005, 0.005, 0.005, 0.003, 0.003, 0.003], tyres.n_bogies)
    spin_scale = np.full(tyres.n_spin, 0.5)
    lag_scale = 0.5 * tyres._lag_sigma if tyres.n_lag else np.zeros(0)
    q = rng.normal(size=nq) * np.concatenate([scale, spin_scale, lag_scale])
    qd = rng.normal(size=nq) * np.concatenate([200 * scale, 8 * spin_scale, 3 * lag_scale])
    qdd = rng.normal(size=nq) * np.concatenate([2000 * scale, 100 * spin_scale, 50 * lag_scale])
    return q, qd, qdd


def reference(tyres, K, C, q, qd, u, ud, dR, dRd, slip=None, resistance=1.0, slip_x=None):
    law = tyres.forces_and_slips(q, qd, u, ud, dR, dRd, slip_input=slip, slip_x=slip_x)
    return (tyres.forces(q, qd, u, ud, dR, dRd, slip_input=slip, resistance=resistance, slip_x=slip_x)
            + K @ q + C @ qd,
            law[0], law[3])


def step_at_random_state(tyres, rng, trial, time, floats, ints, table, force, record):
    """One kernel call from a random state (at a grid time every other trial, else between grid
    times), behind three other coordinates. Returns t, the clock and the predicted end state."""
    q, qd, qdd = random_state(tyres, rng)
    t = float(rng.uniform(0.0, time[-1])) if trial % 2 else float(time[trial % N_T])
    t_n = t - STEP * rng.uniform(0.2, 1.0)
    clock = np.array([t_n, t_n, -1.0])
    pad = rng.normal(size=3)
    tyre_step(np.concatenate([pad, q]), np.concatenate([pad, qd]), np.concatenate([pad, qdd]), t, clock,
              floats, ints, table, force, record)
    h = t - t_n
    return t, t_n, clock, q + h * qd + (0.5 * h * h) * qdd, qd + h * qdd


def radius_deviation(tyres, t, ramp_s, travelled, speed, q_p, qd_p):
    """Method 2's radius deviation (m) and its rate (m/s) at the wheels' angle travelled / R_a + phi_a
    (R_a, phi_a: the free-rolling radius and spin of each tyre's axle)."""
    w, wd = ramp(np.array([t]), ramp_s)
    r_spin = tyres.spin_radius[tyres.spin_of]
    phi, phi_rate = q_p[tyres.spin][tyres.spin_of], qd_p[tyres.spin][tyres.spin_of]
    r, rt = harmonic_sum(HARMONICS, len(tyres.driving), travelled / r_spin + phi)
    dR, dRd = np.zeros(tyres.n), np.zeros(tyres.n)
    dR[tyres.driving] = w[0] * r
    dRd[tyres.driving] = wd[0] * r + w[0] * rt * (speed / r_spin + phi_rate)
    return dR, dRd


@pytest.mark.parametrize("sigma, gain, method2, slip_input, variant", [
    (0.0, 1.0, False, False, {}), (0.0, 0.6, True, False, {}), (0.25, 1.0, False, False, {}),
    (0.25, 0.6, True, False, {}), (0.0, 1.0, False, True, {}), (0.25, 0.6, True, True, {}),
    (0.0, 1.0, True, False, {"worn": True}), (0.25, 1.0, True, False, {"independent": True}),
    (0.0, 1.0, False, False, {"rolling": 0.02, "worn": True})])
def test_kernel_equals_numpy_law(sigma, gain, method2, slip_input, variant):
    tyres = tyre_set(sigma, gain, **variant)
    rng = np.random.default_rng(7)
    K, C = tyres.linearization()
    force_map = np.hstack([tyres.force_matrix, K, C])
    ltg = np.arange(3, 3 + tyres.n_q)   # the element's coordinates behind three others
    time = np.arange(N_T) * STEP
    u_table = rng.normal(size=(N_T, tyres.n)) * 0.012
    ud_table = rng.normal(size=(N_T, tyres.n)) * 0.3
    # a curved beam's slip input (steer of each tyre), up to a few tenths: into saturation
    slip_table = rng.normal(size=(N_T, tyres.n)) * 0.2 if slip_input else None
    # and each driving tyre's ground speed over v less 1 (a curve's path length), into sliding too
    slip_x_table = rng.normal(size=(N_T, len(tyres.driving))) * 0.05 if slip_input else None
    inputs = TyreInputs(time, STEP, u_table, ud_table, slip_table, slip_x_table)
    ramp_s = 0.03
    floats, ints = pack_step_constants(tyres, force_map, ltg, STEP, ramp_s, HARMONICS, method2, N_T, True,
                                       slip_input=slip_input)
    table = np.hstack([u_table, ud_table] + inputs.slip_blocks(len(tyres.driving)))
    record = np.zeros((4, N_T, tyres.n))
    force = np.zeros(tyres.n_q)
    lifted = saturated = sliding = 0
    for trial in range(60):
        t, t_n, clock, q_p, qd_p = step_at_random_state(tyres, rng, trial, time, floats, ints, table, force, record)
        u, ud = inputs.at(t)
        dR, dRd = radius_deviation(tyres, t, ramp_s, V * t, V, q_p, qd_p) if method2 else (None, None)
        slip, slip_x = inputs.slip_at(t), inputs.slip_x_at(t)
        fade = ramp(np.array([t]), ramp_s)[0][0]
        expected, f_n, delta = reference(tyres, K, C, q_p, qd_p, u, ud, dR, dRd, slip, fade, slip_x)
        assert np.max(np.abs(force - expected)) <= 1e-10 * np.max(np.abs(expected))
        assert clock[0] == t and clock[1] == t_n
        i = int(round(t / STEP))
        np.testing.assert_allclose(record[0, i], f_n, rtol=1e-10, atol=1e-10 * f_n.max())
        np.testing.assert_allclose(record[1, i], delta, rtol=1e-10, atol=1e-16)
        # what the sample covers: lift-off, lateral and longitudinal saturation
        _, f_s, f_x, *_ = tyres.forces_and_slips(q_p, qd_p, u, ud, dR, dRd, slip_input=slip, slip_x=slip_x)
        scale = np.abs(f_n).max()
        np.testing.assert_allclose(record[2, i], f_s, rtol=1e-10, atol=1e-10 * scale)
        np.testing.assert_allclose(record[3, i, tyres.driving], f_x, rtol=1e-10, atol=1e-10 * scale)
        side = ~tyres.has_spin   # a side tyre's longitudinal force: its rolling resistance
        np.testing.assert_allclose(record[3, i, side], -tyres.rolling_resistance(f_n, weight=fade)[side],
                                   rtol=1e-10, atol=1e-10 * scale)
        lifted += np.sum(f_n == 0.0)
        on = f_n > 0
        saturated += np.sum(np.abs(f_s[on]) >= 0.999 * f_n[on] * tyres.u_min[on])
        sliding += np.sum(np.abs(f_x) >= 0.999 * f_n[tyres.driving] * tyres.u_min[tyres.driving])
    assert lifted > 20 and saturated > 20 and sliding > 20


def test_a_retried_step_restarts_from_the_state_time():
    """A rejected step is retried with t not beyond the last call's: the step runs from the
    state's time, as in the Python pre-step before."""
    tyres = tyre_set()
    K, C = tyres.linearization()
    floats, ints = pack_step_constants(tyres, np.hstack([tyres.force_matrix, K, C]), np.arange(tyres.n_q),
                                       STEP, 0.0, [], False, N_T, False)
    table = np.zeros((N_T, 2 * tyres.n))
    q, qd, qdd = random_state(tyres, np.random.default_rng(3))
    first, retried = np.zeros(tyres.n_q), np.zeros(tyres.n_q)
    clock = np.array([0.010, 0.008, -1.0])
    tyre_step(q, qd, qdd, 0.012, clock, floats, ints, table, first, np.zeros((2, 1, 1)))   # h = 2 ms
    tyre_step(q, qd, qdd, 0.011, clock, floats, ints, table, retried, np.zeros((2, 1, 1)))  # retry, h = 1 ms
    h = 0.011 - 0.010
    zero = np.zeros(tyres.n)
    q_p, qd_p = q + h * qd + (0.5 * h * h) * qdd, qd + h * qdd
    expected = reference(tyres, K, C, q_p, qd_p, zero, zero, None, None)[0]
    assert np.max(np.abs(retried - expected)) <= 1e-10 * np.max(np.abs(expected))
    assert not np.allclose(first, retried)


def test_a_rejected_step_leaves_no_row_of_the_record_unwritten():
    """The calls of a run whose step at 10 ms was rejected, retried at 9 ms and then lengthened
    again to 2 ms (9, 11, 13, 15 ms: rows rint(t / step) = 4, 6, 6, 8): every row up to the last
    holds the static forces of the tyres in contact (the rejected call's lifted driving tyres at
    row 5 are written over, rows 5 and 7 are filled between their neighbours): no false lift-off."""
    tyres = tyre_set()
    K, C = tyres.linearization()
    floats, ints = pack_step_constants(tyres, np.hstack([tyres.force_matrix, K, C]), np.arange(tyres.n_q),
                                       STEP, 0.0, [], False, N_T, True)
    table = np.zeros((N_T, 2 * tyres.n))
    record = np.zeros((2, N_T, tyres.n))
    zero = np.zeros(tyres.n_q)
    lifted = zero.copy()
    lifted[[2, 8]] = 0.05                   # both bogies 50 mm up: every driving tyre off the beam
    clock = np.array([0.0, 0.0, -1.0])
    force = np.zeros(tyres.n_q)
    calls = [(k * STEP, zero) for k in range(1, 5)] + [(0.010, lifted)] + [(t, zero) for t in
                                                                           (0.009, 0.011, 0.013, 0.015)]
    for t, q in calls:
        tyre_step(q, zero, zero, t, clock, floats, ints, table, force, record)
        if q is lifted:
            assert np.all(record[0, 5, tyres.driving] == 0.0)    # what the rejected call wrote
    static = record[0, 1]
    assert np.all(static > 0)
    for row in range(1, 9):
        np.testing.assert_allclose(record[0, row], static, rtol=1e-12, err_msg=f"row {row}")
    assert np.all(record[0, 9:] == 0.0) and clock[2] == 8


@pytest.mark.parametrize("sigma, gain, method2, slip_input, variant, speeds", [
    (0.0, 1.0, True, False, {}, (0.5, 1.3)), (0.25, 0.6, True, True, {}, (0.5, 1.3)),
    (0.25, 1.0, False, False, {}, (0.5, 1.3)),
    (0.25, 1.0, True, False, {"rolling": 0.01, "worn": True}, (0.5, 1.3)),
    (0.25, 1.0, True, True, {"rolling": 0.01}, (0.0, 0.05))], ids=str)
def test_kernel_equals_numpy_law_at_varying_speed(sigma, gain, method2, slip_input, variant, speeds):
    """A run at varying speed: the kernel reads v(t), s(t) and a(t) from the table's last columns
    (after a curved route's slip input, where there is one); the numpy law at v(t), the radius
    deviation at the angle s(t) / R_a, the spin load a(t) times its gain and the running resistance's
    drive torque; the last set crawls at 0 to 3 km/h (every tyre relaxed; at a standstill row v = 0)."""
    tyres = tyre_set(sigma, gain, **variant)
    rng = np.random.default_rng(11)
    K, C = tyres.linearization()
    ltg = np.arange(3, 3 + tyres.n_q)
    time = np.arange(N_T) * STEP
    u_table = rng.normal(size=(N_T, tyres.n)) * 0.012
    ud_table = rng.normal(size=(N_T, tyres.n)) * 0.3
    speed = V * rng.uniform(*speeds, N_T)
    speed[::4] *= speeds[0] > 0   # standstill rows in the crawling set
    motion = np.column_stack([speed, 40.0 + rng.uniform(0, 3, N_T).cumsum(), rng.normal(size=N_T)])
    spin_load = rng.uniform(1e4, 2e4, tyres.n_spin)
    drag, rolling = rng.uniform(1.0, 3.0, tyres.n_spin), rng.uniform(100.0, 300.0, tyres.n_spin)
    ramp_s = 0.03
    floats, ints = pack_step_constants(tyres, np.hstack([tyres.force_matrix, K, C]), ltg, STEP, ramp_s, HARMONICS,
                                       method2, N_T, True, spin_load, slip_input=slip_input,
                                       resistance=(drag, rolling))
    slip_table = rng.normal(size=(N_T, tyres.n)) * 0.01 if slip_input else None
    slip_x_table = rng.normal(size=(N_T, len(tyres.driving))) * 0.01 if slip_input else None
    inputs = TyreInputs(time, STEP, u_table, ud_table, slip_table, slip_x_table)
    table = np.hstack([u_table, ud_table] + inputs.slip_blocks(len(tyres.driving)) + [motion])
    along = TyreInputs(time, STEP, motion, motion)   # the same interpolation for v, s, a
    record = np.zeros((2, N_T, tyres.n))
    force = np.zeros(tyres.n_q)
    for trial in range(40):
        t, _, _, q_p, qd_p = step_at_random_state(tyres, rng, trial, time, floats, ints, table, force, record)
        u, ud = inputs.at(t)
        v, s, a = along.at(t)[0]
        dR, dRd = radius_deviation(tyres, t, ramp_s, s, v, q_p, qd_p) if method2 else (None, None)
        slip, slip_x = inputs.slip_at(t), inputs.slip_x_at(t)
        fade = ramp(np.array([t]), ramp_s)[0][0]
        expected = tyres.forces(q_p, qd_p, u, ud, dR, dRd, v=v, slip_input=slip, resistance=fade,
                                slip_x=slip_x) + K @ q_p + C @ qd_p
        expected[tyres.spin] += a * spin_load + fade * (drag * v * v + rolling * rolling_startup(v))
        assert np.all(np.isfinite(force))
        assert np.max(np.abs(force - expected)) <= 1e-10 * np.max(np.abs(expected))
        f_n = tyres.forces_and_slips(q_p, qd_p, u, ud, dR, dRd, v=v, slip_input=slip, slip_x=slip_x)[0]
        np.testing.assert_allclose(record[0, int(round(t / STEP))], f_n, rtol=1e-10, atol=1e-10 * f_n.max())
        # the speed matters: the law at the reference speed differs
        assert np.max(np.abs(force - expected)) < 1e-3 * np.max(np.abs(
            tyres.forces(q_p, qd_p, u, ud, dR, dRd, slip_input=slip, slip_x=slip_x) + K @ q_p + C @ qd_p - expected))
