"""The couplers' free play (``coupler.slack_mm``): the draft gear's dead band as a once-per-step remainder.

A coupler with slack s carries no force along the train while its ends' relative displacement e
(the rear car's end less the front car's, m) stays within +-s/2; beyond, its draft gear is a
spring-damper from the edge of the band:

    f = k (e - sign(e) s/2) + c e'   for |e| > s/2,      f = 0   within,

in Exudyn's connector sign (f on the front car's end, -f on the rear car's). Exudyn's connector gives
the linear k e + c e' implicitly; the compiled :func:`slack_step` adds the remainder

    r = f - (k e + c e') = -k clip(e, -s/2, s/2) - c e' [|e| <= s/2]

at the end-of-step state of the tyres' Taylor predictor (:func:`~monorail_exu.model.step_kernel.tyre_step`),
+r along x at the front car's coupler point and -r at the rear car's, once per step for all couplers
(it lags one step, as the tyres' nonlinear part does; the explicit stiffness k with the cars' masses,
sqrt(2 k / M) h = 0.05 at the default 1e7 N/m, 34 t and 2 ms, is far inside its stability bound).
The bodies' motion enters in small rotations, u = x + theta x r at the arm r of the coupler point
from the car body's centre of gravity. The remainder of every step is recorded, so that the
coupler's reported force is f, not Exudyn's linear part.
"""
from __future__ import annotations

import numpy as np

from monorail_exu.model.jit import njit
from monorail_exu.model.step_kernel import predicted_state


def pack_slack_constants(arms: list[tuple[np.ndarray, np.ndarray]], ltg, stiffness: float, damping: float,
                         slack_m: float, step: float, n_t: int):
    """The constants of :func:`slack_step` as one float and one integer array.

    Parameters
    ----------
    arms : list of (ndarray, ndarray)
        Per coupler the arms (m) of its point from the front and the rear car body's centre of gravity.
    ltg : ndarray of int
        System coordinates of the carrier element: every car body's node (6 each), car after car.
    stiffness, damping : float
        The coupler's longitudinal stiffness (N/m) and damping (N s/m).
    slack_m : float
        The free play s, m.
    step : float
        Step of the recording grid, s.
    n_t : int
        Rows of the recording.
    """
    floats = np.concatenate([[stiffness, damping, 0.5 * slack_m, step], *[np.concatenate(a) for a in arms]])
    ints = np.concatenate([[len(arms), n_t], np.asarray(ltg, dtype=np.int64)])
    return floats.astype(np.float64), ints.astype(np.int64)


@njit(cache=True)
def dead_band_remainder(e, e_rate, k, c, half_slack):
    """r = f - (k e + c e') of a dead band +-half_slack (m) on a spring-damper k (N/m), c (N s/m), N."""
    if e > half_slack:
        return -k * half_slack
    if e < -half_slack:
        return k * half_slack
    return -k * e - c * e_rate


@njit(cache=True)
def slack_step(q_all, qd_all, qdd_all, t, clock, fc, ic, force, record):
    """One step's slack remainders of every coupler: set ``force`` (generalized forces on the car-body nodes,
    N, N m) for the step ending at ``t`` and record each remainder (N) at its grid time.

    The state, the step's end and the clock are read as by the tyres' kernel
    (:func:`~monorail_exu.model.step_kernel.tyre_step`; this kernel keeps its own clock).
    """
    n_c, n_t = ic[0], ic[1]
    nq = 6 * (n_c + 1)
    q, qd = predicted_state(q_all, qd_all, qdd_all, t, clock, ic, 2, nq)
    k, c, half = fc[0], fc[1], fc[2]
    for j in range(nq):
        force[j] = 0.0
    i = int(np.rint(t / fc[3]))
    for m in range(n_c):
        r0 = fc[4 + 6 * m:7 + 6 * m]
        r1 = fc[7 + 6 * m:10 + 6 * m]
        a, b = 6 * m, 6 * (m + 1)   # the front and the rear car body's coordinates
        # x of theta x r: theta_y r_z - theta_z r_y
        u0 = q[a] + q[a + 4] * r0[2] - q[a + 5] * r0[1]
        u1 = q[b] + q[b + 4] * r1[2] - q[b + 5] * r1[1]
        v0 = qd[a] + qd[a + 4] * r0[2] - qd[a + 5] * r0[1]
        v1 = qd[b] + qd[b + 4] * r1[2] - qd[b + 5] * r1[1]
        rem = dead_band_remainder(u1 - u0, v1 - v0, k, c, half)
        # +rem along x at the front car's point, -rem at the rear car's: forces and moments r x F
        force[a] += rem
        force[a + 4] += r0[2] * rem
        force[a + 5] -= r0[1] * rem
        force[b] -= rem
        force[b + 4] -= r1[2] * rem
        force[b + 5] += r1[1] * rem
        if 0 <= i < n_t:
            record[i, m] = rem
