"""The connectors between the car body and the bogies (air springs, traction links), and how their
forces pass between the two bodies' frames on a curved route.

Each body has its coordinates in the track frame at its own route position
(:mod:`monorail_exu.model.frame_loads`): the car body's at s_c, a bogie's at s_b = s_c + x_b. On a
curved route the two frames differ by a rigid-frame transform, the rotation

    R = R_b^T R_c = Rx(phi_b) Rz(psi_c - psi_b) Rx(-phi_c)

(the track frames R(s) = Rz(psi) Rx(-phi) of :mod:`monorail_exu.inputs.route`: a roll by the cant
difference, a yaw by the heading difference; the route is horizontal) and a translation t. A
connector (a Cartesian spring-damper with stiffness k, damping c and preload deflection o per
axis) joins the car-body point P + u_1 (car-body frame) and the bogie point P + u_0 (bogie frame),
P its nominal place. In the bogie's frame the car-body point sits at R (P + u_1) + t, so there the
connector's deflection and its rate are

    e = d + R u_1 - u_0 - o,        e' = d' + R u_1' + R' u_1 - u_0',

with d = R P + t - P the chord offset of its nominal point
(:func:`~monorail_exu.model.frame_loads.connector_offset`). The connector pulls the bogie with
f = k e + c e' (bogie frame) and the car body with -R^T f (car-body frame), each at its own point:
a force the car body's frame holds reaches the bogie turned by R, and the bogie's reaction
reaches the car body turned back. Exudyn's connector element knows one frame only: it gives
f_E = k (u_1 - u_0 - o) + c (u_1' - u_0') to the bogie and -f_E to the car body. The model adds the
rest, to the bogie

    f - f_E = k d + c d' + k (R - I) u_1 + c ((R - I) u_1' + R' u_1),

and to the car body -R^T f + f_E = -(f - f_E) - (R - I)^T f. The route-only part (k d + c d' on the
bogie, -R^T (k d + c d') on the car body) is tabulated with the frame loads
(:func:`~monorail_exu.model.frame_loads.frame_load_table`); the part that depends on the state is
evaluated once per step by the compiled :func:`connector_step`, at the end-of-step state of the
same Taylor predictor as the tyres'. The largest of it is the preload: the car body's weight,
which the air springs hold in the car body's frame at its cant, reaches each bogie turned into
the bogie's own cant (in a cant transition the roll difference over x_b = 4.8 m is 7 mrad on a
6 % ramp of 40 m: 0.8 kN laterally per bogie); in a curve the relative yaw kappa x_b turns the
springs' lateral force (the car body's unbalanced centripetal load) and the traction links'
longitudinal force (a speed profile's) into each other.

The bodies' own motion enters in small-rotation kinematics, u = x + theta x r at the arm r of the
connector point from the body's centre of gravity (Exudyn's element itself uses the exact
rotation; the difference is second order in the bodies' rotation and is multiplied by R - I
here). Not turned: the reservoir branches of ``air_spring.model: reservoir`` and the couplings of
the car body's bending mode, vertical forces that carry no static load (their dynamic part times
the relative rotation, at most 0.05 rad on R = 100 m, is of the order of the Coriolis terms the
frame loads neglect, 1e-2 N/kg). A straight beam has R = I and none of this: the connectors are Exudyn's alone.

The fade-in of the route's effects (:func:`monorail_exu.inputs.excitation.ramp`, weight w) scales
R - I and R' like the other route inputs, exact once w = 1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from monorail_exu.config.vehicle import Vehicle
from monorail_exu.model.jit import njit
from monorail_exu.model.layout import BOGIES, SIDES, air_spring_points, bogie_cogs, carbody_cog, traction_link_points
from monorail_exu.model.step_kernel import predicted_state


@dataclass(frozen=True)
class Connector:
    """One spring-damper between the car body and a bogie.

    Attributes
    ----------
    name : str
        ``air_spring_<bogie>_<side>`` or ``traction_link_<bogie>``.
    bogie : int
        Index of its bogie (0 front).
    point : ndarray, shape (3,)
        Its nominal place in the model's frame (the car at x = 0), m.
    stiffness, damping : ndarray, shape (3,)
        Per axis x, y, z: N/m and N s/m.
    offset : ndarray, shape (3,)
        Preload deflection, m: the connector carries -stiffness * offset on the bogie at the reference
        pose (the air springs the car body's weight, the traction links nothing).
    """

    name: str
    bogie: int
    point: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    offset: np.ndarray


def connectors(vehicle: Vehicle) -> list[Connector]:
    """The vehicle's connectors, air springs first (in :func:`air_spring_points` order), then the
    traction links, preloaded so that the air springs carry the car body in static equilibrium."""
    a, tl = vehicle.air_spring, vehicle.traction_link
    spring_load = vehicle.car_body.mass * vehicle.gravity / (vehicle.bogie.count * a.per_bogie)
    k_s = np.array([a.longitudinal_stiffness, a.lateral_stiffness, a.vertical_stiffness])
    c_s = np.array([a.longitudinal_damping, a.lateral_damping, a.vertical_damping])
    out = []
    for b, point in air_spring_points(vehicle):
        side = SIDES[0][0] if point[1] > 0 else SIDES[1][0]
        out.append(Connector(f"air_spring_{BOGIES[b]}_{side}", b, point, k_s, c_s,
                             np.array([0.0, 0.0, spring_load / a.vertical_stiffness])))
    for b, point in traction_link_points(vehicle):
        out.append(Connector(f"traction_link_{BOGIES[b]}", b, point,
                             np.array([tl.longitudinal_stiffness, 0.0, 0.0]),
                             np.array([tl.longitudinal_damping, 0.0, 0.0]), np.zeros(3)))
    return out


def rotation_table(route, s_carbody, bogie_x: list[float], speed, fade=None) -> np.ndarray:
    """The frames' relative rotation on the step grid: what :func:`relative_rotations` and the kernel read.

    Parameters
    ----------
    route : Route
    s_carbody : ndarray, shape (n_t,)
        Route position of the car body's frame, m (bogie b's at s_carbody + bogie_x[b]).
    bogie_x : list of float
        Longitudinal position of each bogie centre on the car, m.
    speed : ndarray, shape (n_t,) or float
        Speed along the beam, m/s (the angles' rates are speed times their slopes along s).
    fade : (w, w') of ndarray, optional
        Fade-in weight and its rate; default 1 and 0.

    Returns
    -------
    ndarray, shape (n_t, 4 + 4 n_bogies)
        Columns w, w' (1/s), phi_c (rad), phi_c' (rad/s), then per bogie phi_b, phi_b', the heading
        difference psi_c - psi_b (rad) and its rate (rad/s).
    """
    s_carbody = np.asarray(s_carbody, dtype=float)
    n_t = len(s_carbody)
    v = np.broadcast_to(np.asarray(speed, dtype=float), (n_t,))
    w, wd = (np.ones(n_t), np.zeros(n_t)) if fade is None else fade
    gc = route.geometry(s_carbody)
    columns = [w, wd, gc["phi"], v * gc["dphi"]]
    for x in bogie_x:
        gb = route.geometry(s_carbody + x)
        columns += [gb["phi"], v * gb["dphi"], gc["psi"] - gb["psi"], v * (gc["kappa"] - gb["kappa"])]
    return np.ascontiguousarray(np.column_stack(columns))


@njit(cache=True)
def _rx_into(a, r, d):
    """Rx(a) into ``r`` and its derivative d Rx / da into ``d`` (3 x 3 each)."""
    c, s = math.cos(a), math.sin(a)
    r[:] = 0.0
    d[:] = 0.0
    r[0, 0], r[1, 1], r[1, 2], r[2, 1], r[2, 2] = 1.0, c, -s, s, c
    d[1, 1], d[1, 2], d[2, 1], d[2, 2] = -s, -c, c, -s


@njit(cache=True)
def _rz_into(a, r, d):
    """Rz(a) into ``r`` and d Rz / da into ``d`` (3 x 3 each)."""
    c, s = math.cos(a), math.sin(a)
    r[:] = 0.0
    d[:] = 0.0
    r[0, 0], r[0, 1], r[1, 0], r[1, 1], r[2, 2] = c, -s, s, c, 1.0
    d[0, 0], d[0, 1], d[1, 0], d[1, 1] = -s, -c, c, -s


@njit(cache=True)
def _mm_into(a, b, out):
    """out = a b for 3 x 3 matrices (written out: no BLAS call, no allocation)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@njit(cache=True)
def _scaled_into(f, a, out, add):
    """out = f a, or out += f a with ``add``, for 3 x 3 matrices."""
    for i in range(3):
        for j in range(3):
            out[i, j] = (out[i, j] if add else 0.0) + f * a[i, j]


#: 3 x 3 work matrices of :func:`_faded_rotation_into`.
_WORK_MATRICES = 10


@njit(cache=True)
def _faded_rotation_into(row_a, row_b, w_b, b, excess, rate, work):
    """R - I (faded: w (R - I)) and R' = w' (R - I) + w R_t' of bogie b into ``excess`` and ``rate``,
    from the rows ``row_a`` and ``row_b`` of :func:`rotation_table` weighted 1 - w_b and w_b.

    ``work``: :data:`_WORK_MATRICES` 3 x 3 matrices, overwritten.
    """
    def at(j):
        return (1.0 - w_b) * row_a[j] + w_b * row_b[j]

    w, wd, phi_c, phi_c_rate = at(0), at(1), at(2), at(3)
    phi_b, phi_b_rate, dpsi, dpsi_rate = at(4 + 4 * b), at(5 + 4 * b), at(6 + 4 * b), at(7 + 4 * b)
    xb, xb_d, z, z_d, xc, xc_d = work[0], work[1], work[2], work[3], work[4], work[5]
    p, rot, tmp, term = work[6], work[7], work[8], work[9]
    _rx_into(phi_b, xb, xb_d)
    _rz_into(dpsi, z, z_d)
    _rx_into(-phi_c, xc, xc_d)
    _mm_into(xb, z, p)
    _mm_into(p, xc, rot)
    _mm_into(xb_d, z, tmp)
    _mm_into(tmp, xc, term)
    _scaled_into(phi_b_rate, term, rate, False)
    _mm_into(xb, z_d, tmp)
    _mm_into(tmp, xc, term)
    _scaled_into(dpsi_rate, term, rate, True)
    _mm_into(p, xc_d, term)
    _scaled_into(-phi_c_rate, term, rate, True)
    for i in range(3):
        for j in range(3):
            e = rot[i, j] - (1.0 if i == j else 0.0)
            excess[i, j] = w * e
            rate[i, j] = wd * e + w * rate[i, j]


@njit(cache=True)
def relative_rotations(table, n_bogies):
    """R (faded) and R' of every bogie at every row of :func:`rotation_table`, shape (n_t, n_b, 3, 3) each:
    a vector given in the car body's frame has the components R x in the bogie's (1/s for R')."""
    n_t = table.shape[0]
    rotation = np.empty((n_t, n_bogies, 3, 3))
    rate = np.empty((n_t, n_bogies, 3, 3))
    work = np.empty((_WORK_MATRICES, 3, 3))
    for i in range(n_t):
        for b in range(n_bogies):
            _faded_rotation_into(table[i], table[i], 0.0, b, rotation[i, b], rate[i, b], work)
            for a in range(3):
                rotation[i, b, a, a] += 1.0
    return rotation, rate


def pack_connector_constants(conns: list[Connector], vehicle: Vehicle, ltg, step: float, n_t: int, n_bogies: int):
    """The constants of :func:`connector_step` as one float and one integer array.

    Parameters
    ----------
    conns : list of Connector
    ltg : ndarray of int
        System coordinates of the frame-load element: car body, then each bogie (6 each).
    step : float
        Step of the tables, s.
    n_t : int
        Rows of the tables.
    """
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    per = [np.concatenate([c.point - c_pos, c.point - b_pos[c.bogie], c.stiffness, c.damping, c.offset])
           for c in conns]
    floats = np.concatenate([[step], *per]).astype(np.float64)
    ints = np.concatenate([[n_bogies, len(conns), n_t], np.asarray(ltg, dtype=np.int64),
                           [c.bogie for c in conns]]).astype(np.int64)
    return floats, ints


@njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def connector_step(q_all, qd_all, qdd_all, t, clock, fc, ic, loads, rotation, force):
    """One step's frame loads with the connectors' turned forces: set ``force`` for the step ending at ``t``.

    The state, the step's end and the clock are read as by the tyres' kernel
    (:func:`~monorail_exu.model.step_kernel.tyre_step`: the same Taylor predictor of the end-of-step state,
    the tables exact on the grid and linear between grid points).

    Parameters
    ----------
    q_all, qd_all, qdd_all, t, clock
        As :func:`~monorail_exu.model.step_kernel.tyre_step`'s (this kernel keeps its own clock).
    fc, ic : ndarray
        :func:`pack_connector_constants`.
    loads : ndarray, shape (n_t, 6 (1 + n_b))
        The frame loads' table (:func:`~monorail_exu.model.frame_loads.frame_load_table`), N and N m.
    rotation : ndarray, shape (n_t, 4 + 4 n_b)
        :func:`rotation_table`.
    force : ndarray, shape (6 (1 + n_b),)
        Output: the table's row at t plus each connector's f - f_E on its bogie and -R^T f + f_E on
        the car body, as generalized forces on the nodes (N, N m).
    """
    n_b, n_c, n_t = ic[0], ic[1], ic[2]
    nq = 6 * (1 + n_b)
    q, qd = predicted_state(q_all, qd_all, qdd_all, t, clock, ic, 3, nq)
    x = t / fc[0]
    i = int(np.rint(x))
    if abs(x - i) < 1e-6:
        i0 = min(max(i, 0), n_t - 1)
        i1, w = i0, 0.0
    else:
        i0 = min(max(int(math.floor(x)), 0), n_t - 2)
        i1, w = i0 + 1, min(max(x - i0, 0.0), 1.0)
    for j in range(nq):
        force[j] = (1.0 - w) * loads[i0, j] + w * loads[i1, j]
    excess = np.empty((n_b, 3, 3))   # R - I of each bogie, and R'
    rate = np.empty((n_b, 3, 3))
    work = np.empty((_WORK_MATRICES, 3, 3))
    for b in range(n_b):
        _faded_rotation_into(rotation[i0], rotation[i1], w, b, excess[b], rate[b], work)
    extra = np.empty(3)   # per connector: k (R - I) u_1 + c ((R - I) u_1' + R' u_1)
    full = np.empty(3)    # and f, Exudyn's f_E plus the extra
    for m in range(n_c):
        b = ic[3 + nq + m]
        base = 1 + 15 * m
        ob = 6 + 6 * b
        ex, ra = excess[b], rate[b]
        # the car-body point's and the bogie point's displacements (u = q + theta x r) and rates
        r1x, r1y, r1z = fc[base], fc[base + 1], fc[base + 2]
        r0x, r0y, r0z = fc[base + 3], fc[base + 4], fc[base + 5]
        u1x = q[0] + q[4] * r1z - q[5] * r1y
        u1y = q[1] + q[5] * r1x - q[3] * r1z
        u1z = q[2] + q[3] * r1y - q[4] * r1x
        v1x = qd[0] + qd[4] * r1z - qd[5] * r1y
        v1y = qd[1] + qd[5] * r1x - qd[3] * r1z
        v1z = qd[2] + qd[3] * r1y - qd[4] * r1x
        u0x = q[ob] + q[ob + 4] * r0z - q[ob + 5] * r0y
        u0y = q[ob + 1] + q[ob + 5] * r0x - q[ob + 3] * r0z
        u0z = q[ob + 2] + q[ob + 3] * r0y - q[ob + 4] * r0x
        v0x = qd[ob] + qd[ob + 4] * r0z - qd[ob + 5] * r0y
        v0y = qd[ob + 1] + qd[ob + 5] * r0x - qd[ob + 3] * r0z
        v0z = qd[ob + 2] + qd[ob + 3] * r0y - qd[ob + 4] * r0x
        u1 = (u1x, u1y, u1z)
        v1 = (v1x, v1y, v1z)
        d = (u1x - u0x, u1y - u0y, u1z - u0z)
        dd = (v1x - v0x, v1y - v0y, v1z - v0z)
        for a in range(3):
            e = ex[a, 0] * u1[0] + ex[a, 1] * u1[1] + ex[a, 2] * u1[2]
            ed = (ex[a, 0] * v1[0] + ex[a, 1] * v1[1] + ex[a, 2] * v1[2]
                  + ra[a, 0] * u1[0] + ra[a, 1] * u1[1] + ra[a, 2] * u1[2])
            k, c, o = fc[base + 6 + a], fc[base + 9 + a], fc[base + 12 + a]
            extra[a] = k * e + c * ed
            full[a] = k * (d[a] - o) + c * dd[a] + extra[a]
        # on the car body: -(R - I)^T f - extra; its moment r_1 x that; the bogie's r_0 x extra
        cx = -(ex[0, 0] * full[0] + ex[1, 0] * full[1] + ex[2, 0] * full[2]) - extra[0]
        cy = -(ex[0, 1] * full[0] + ex[1, 1] * full[1] + ex[2, 1] * full[2]) - extra[1]
        cz = -(ex[0, 2] * full[0] + ex[1, 2] * full[1] + ex[2, 2] * full[2]) - extra[2]
        force[0] += cx
        force[1] += cy
        force[2] += cz
        force[3] += r1y * cz - r1z * cy
        force[4] += r1z * cx - r1x * cz
        force[5] += r1x * cy - r1y * cx
        force[ob] += extra[0]
        force[ob + 1] += extra[1]
        force[ob + 2] += extra[2]
        force[ob + 3] += r0y * extra[2] - r0z * extra[1]
        force[ob + 4] += r0z * extra[0] - r0x * extra[2]
        force[ob + 5] += r0x * extra[1] - r0y * extra[0]
