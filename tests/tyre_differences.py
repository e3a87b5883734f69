"""Central finite differences of the tyre element's exact generalized forces: the
independent answer that the analytic Jacobians of ``model/tyre_jacobians.py`` are checked
against (the step 1e-7 of the toolkit's 0.1.0 linearization)."""
from __future__ import annotations

import numpy as np

EPS = 1e-7


def stiffness_damping(tyres, eps: float = EPS) -> tuple[np.ndarray, np.ndarray]:
    """K, C with Q(q, q') ~ Q0 - K q - C q' about q = 0, q' = 0, no input."""
    nq = tyres.n_q
    z, zu = np.zeros(nq), np.zeros(tyres.n)
    K, C = np.zeros((nq, nq)), np.zeros((nq, nq))
    step = np.full(nq, eps)
    step[tyres.lag] *= tyres._lag_sigma   # a lag state enters as the slip e / sigma
    for j in range(nq):
        e = np.zeros(nq)
        e[j] = step[j]
        K[:, j] = -(tyres.forces(e, z, zu, zu) - tyres.forces(-e, z, zu, zu)) / (2 * step[j])
        C[:, j] = -(tyres.forces(z, e, zu, zu) - tyres.forces(z, -e, zu, zu)) / (2 * step[j])
    return K, C


def input_matrices(tyres, radius: bool = False, eps: float = EPS) -> tuple[np.ndarray, np.ndarray]:
    """B, Bd: generalized force per unit surface input (or radius deviation) and its rate."""
    z, zu = np.zeros(tyres.n_q), np.zeros(tyres.n)

    def force(x, xd):
        return tyres.forces(z, z, zu, zu, x, xd) if radius else tyres.forces(z, z, x, xd)

    B, Bd = np.zeros((tyres.n_q, tyres.n)), np.zeros((tyres.n_q, tyres.n))
    for i in range(tyres.n):
        e = np.zeros(tyres.n)
        e[i] = eps
        B[:, i] = (force(e, zu) - force(-e, zu)) / (2 * eps)
        Bd[:, i] = (force(zu, e) - force(zu, -e)) / (2 * eps)
    return B, Bd
