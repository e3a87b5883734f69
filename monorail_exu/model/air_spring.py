"""The air spring's surge reservoir: a three-element vertical model and its Exudyn branch.

``air_spring.model: reservoir`` adds, in parallel with the air spring's vertical
stiffness ``k_0`` (``vertical_stiffness``, the bellows or effective-area stiffness, which
is the static stiffness) and its parallel damper ``vertical_damping``, a reservoir branch:
the volume stiffness ``k_v`` in series with the orifice damping ``c_o`` (the
three-element model of Berg 1999 without its friction part, the linear model of
Nishimura's kind; docs/references.md §6). ``vertical_damping`` stays a parallel damper
(§6 says why). Its dynamic stiffness is

    K(omega) = k_0 + i omega c + k_v i omega tau / (1 + i omega tau),   tau = c_o / k_v,

static ``k_0``, high-frequency ``k_inf = k_0 + k_v`` (orifice closed). The user gives the
ratio ``r = k_inf / k_0`` and the frequency ``f_max`` of the branch's largest loss angle
(without the parallel damper): ``tan(phi) = k_v omega tau / (k_0 + k_inf (omega tau)^2)``
is largest at ``omega tau = 1 / sqrt(r)``, so

    k_v = (r - 1) k_0,   tau = 1 / (2 pi f_max sqrt(r)),   tan(phi_max) = (r - 1) / (2 sqrt(r)).

In the model the branch's midpoint (between volume spring and orifice) is one vertical
coordinate per spring with a small mass ``m_e = c_o / (2 pi f_e)``, ``f_e =``
:data:`INTERNAL_POLE_HZ`, so that M stays invertible for the linear path. The branch
then has the overdamped poles ``-1/tau`` (the reservoir's relaxation) and ``-c_o/m_e``
(2 pi f_e); the mass changes the branch force by a share of about ``f / f_e`` (1e-3 at
20 Hz). The mass has no weight (the branch carries no static load). The branch acts
along the vertical axis of the bogie frame and the car body at the spring's point, in
small-rotation kinematics about the reference pose (as the car-body bending mode);
lateral and longitudinal air-spring behaviour stay as in ``kelvin_voigt``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2

from monorail_exu.model.layout import BOGIES, air_spring_points, bogie_cogs, carbody_cog, vertical_row

#: Frequency of the internal mass's fast pole c_o / m_e, Hz (far above the 20 Hz band
#: of interest; the branch force is off by about f / INTERNAL_POLE_HZ).
INTERNAL_POLE_HZ = 2.0e4


@dataclass(frozen=True)
class ReservoirBranch:
    """Parameters of one spring's reservoir branch.

    Attributes
    ----------
    volume_stiffness : float
        k_v = (r - 1) k_0, N/m.
    orifice_damping : float
        c_o = k_v tau, N s/m.
    internal_mass : float
        m_e = c_o / (2 pi INTERNAL_POLE_HZ), kg.
    """

    volume_stiffness: float
    orifice_damping: float
    internal_mass: float

    @property
    def time_constant(self) -> float:
        """tau = c_o / k_v, s."""
        return self.orifice_damping / self.volume_stiffness


def reservoir_branch(static_stiffness: float, stiffness_ratio: float, max_loss_frequency_hz: float) -> ReservoirBranch:
    """The branch of a spring with static stiffness k_0, ratio k_inf/k_0 and loss peak frequency.

    Parameters
    ----------
    static_stiffness : float
        k_0, N/m.
    stiffness_ratio : float
        r = k_inf / k_0 (> 1).
    max_loss_frequency_hz : float
        f_max, Hz (> 0).
    """
    if not stiffness_ratio > 1.0:
        raise ValueError(f"stiffness_ratio must be > 1, got {stiffness_ratio!r}")
    if not max_loss_frequency_hz > 0.0:
        raise ValueError(f"max_loss_frequency_hz must be > 0, got {max_loss_frequency_hz!r}")
    k_v = (stiffness_ratio - 1.0) * static_stiffness
    tau = 1.0 / (2 * np.pi * max_loss_frequency_hz * np.sqrt(stiffness_ratio))
    c_o = k_v * tau
    return ReservoirBranch(k_v, c_o, c_o / (2 * np.pi * INTERNAL_POLE_HZ))


def dynamic_stiffness(frequency_hz, static_stiffness: float, stiffness_ratio: float, max_loss_frequency_hz: float,
                      parallel_damping: float = 0.0) -> np.ndarray:
    """Closed-form complex dynamic stiffness of the three-element model, N/m.

    ``K = k_0 + i omega c + k_v i omega tau / (1 + i omega tau)`` (force per displacement
    for x(t) = Re(X exp(i omega t))); its magnitude is the dynamic stiffness, its angle the
    loss angle. Berg 1999, the linear, friction-free part (docs/references.md §6).

    Parameters
    ----------
    frequency_hz : array_like
        Hz.
    static_stiffness, stiffness_ratio, max_loss_frequency_hz :
        As :func:`reservoir_branch`.
    parallel_damping : float
        c, the parallel viscous damper, N s/m.
    """
    br = reservoir_branch(static_stiffness, stiffness_ratio, max_loss_frequency_hz)
    iw = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    tau = br.time_constant
    return static_stiffness + iw * parallel_damping + br.volume_stiffness * iw * tau / (1 + iw * tau)


def add_reservoir_branches(mbs, vehicle, carbody_node: int, bogie_nodes: list[int], bending: dict | None) -> dict:
    """The reservoir branch of every air spring as one ObjectGenericODE2 (constant matrices).

    Per spring: volume spring k_v between the bogie point's vertical displacement and the
    internal coordinate e, orifice damper c_o between e and the car body point's vertical
    displacement (including the bending mode's phi(x) when it is modelled), mass m_e on e.

    Returns
    -------
    dict
        ``node`` (the internal coordinates' node), ``names`` (one label per coordinate,
        ``air_spring_<bogie>_<side>_reservoir``) and ``branch`` (:class:`ReservoirBranch`).
    """
    from monorail_exu.model.bending import mode_shape

    a = vehicle.air_spring
    br = reservoir_branch(a.vertical_stiffness, a.reservoir.stiffness_ratio, a.reservoir.max_loss_frequency_hz)
    points = air_spring_points(vehicle)
    n_s = len(points)
    node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n_s, initialCoordinates=[0.0] * n_s,
                                       initialCoordinates_t=[0.0] * n_s, numberOfODE2Coordinates=n_s))
    n_b = len(bogie_nodes)
    n_body = 6 + 6 * n_b + (1 if bending is not None else 0)
    n = n_body + n_s
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    c_pos, b_pos = carbody_cog(vehicle), bogie_cogs(vehicle)
    names = []
    for j, (b, point) in enumerate(points):
        spring = np.zeros(n)   # bogie point minus e: the volume spring's compression
        spring[6 + 6 * b:12 + 6 * b] = vertical_row(point, b_pos[b])
        spring[n_body + j] = -1.0
        orifice = np.zeros(n)  # e minus car body point: the orifice's stroke
        orifice[n_body + j] = 1.0
        orifice[0:6] = -vertical_row(point, c_pos)
        if bending is not None:
            orifice[n_body - 1] = -float(mode_shape(point[0], vehicle.car_body.length))
        K += br.volume_stiffness * np.outer(spring, spring)
        C += br.orifice_damping * np.outer(orifice, orifice)
        M[n_body + j, n_body + j] = br.internal_mass
        names.append(f"air_spring_{BOGIES[b]}_{'left' if point[1] > 0 else 'right'}_reservoir")
    nodes = [carbody_node, *bogie_nodes] + ([bending["node"]] if bending is not None else []) + [node]
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=M, stiffnessMatrix=K, dampingMatrix=C,
                                    forceVector=[0.0] * n))
    return {"node": node, "names": names, "branch": br}
