"""The linearized vehicle of one case at one speed, ready for cheap frequency sweeps.

``M q'' + C q' + K q = B u + Bd u'`` about static equilibrium
(:func:`monorail_exu.model.linearize.linearize`,
:func:`monorail_exu.model.linearize.input_matrices`) with ``u`` the surface input
under every tyre along its outward normal, and the displacement rows ``R`` of the
output channels (:func:`monorail_exu.model.linearize.channel_matrix`). A channel's
acceleration per unit input is ``H = -omega^2 R (-omega^2 M + i omega C + K)^-1
(B + i omega Bd)`` for complex amplitudes ``x(t) = Re(X exp(i omega t))``.

Used by the linear path (:mod:`monorail_exu.linear.path`) and the diagnosis
(:mod:`monorail_exu.diagnosis`).
"""
from __future__ import annotations

import logging
from functools import cached_property

import numpy as np

from monorail_exu.config.case import Case
from monorail_exu.inputs.wheels import Harmonic
from monorail_exu.linear.modes import first_order_eig, first_order_eig_massless, massless
from monorail_exu.model.from_case import case_harmonics, model_for_case
from monorail_exu.model.linearize import channel_matrix, input_matrices, linearize, tyre_input_matrices

log = logging.getLogger(__name__)

__all__ = ["LinearSystem", "MAX_CONDITION"]

_AXES = "xyz"

#: Largest 1-norm condition number of the modal matrix for the modal sweep; above it the
#: decomposition is (nearly) defective and every frequency is solved directly.
MAX_CONDITION = 1e10

#: Largest m n k of one complex matrix product in the modal sweep. OpenBLAS runs zgemm
#: single-threaded up to 2^16 = 65536; threaded products of this size took up to 100
#: times longer on a loaded 2-core machine (threads waiting for a busy core), so the
#: frequency axis is cut into blocks that stay below it.
_MAX_MNK = 65536

#: Frequencies per batched solve of the direct method.
_DIRECT_BLOCK = 256


class LinearSystem:
    """The linearized vehicle of one case at one speed: transfer from every tyre input.

    Parameters
    ----------
    case : Case
        Its vehicle (with overrides and worn tyres) is linearized.
    speed_kmh : float
        km/h (> 0; the tyre slip damping C_alpha / v depends on it).
    channels : list of str, optional
        Output channels ``<sensor>_<x|y|z>``; default every sensor's x, y, z.
    method : {"modal", "direct"}
        ``modal``: complex modes of the first-order form once, then
        ``H = -omega^2 L diag(1 / (i omega - lambda)) (P + i omega Pd)`` per frequency;
        ``direct``: a batched solve per frequency (the reference). ``modal`` falls back
        to ``direct`` when the modal matrix is singular or its condition number exceeds
        :data:`MAX_CONDITION`; :attr:`method` tells which one is used. Massless
        coordinates (tyre slip lag states) are first-order states of the modal form.

    Attributes
    ----------
    tyre_names, kinds, surfaces : list of str
        Every tyre (driving first), its kind and the beam surface it runs on.
    a : ndarray
        Longitudinal contact position of every tyre, m (front positive).
    driving : ndarray of int
        Indices of the driving tyres.
    rolling_circumference : ndarray
        The circumference every driving tyre's wheel turns on, m: ``2 pi`` times its axle's loaded
        free-rolling radius (one shaft per axle; its own with independent wheels).
    linear : LinearModel
        M, C, K and the coordinate labels.
    B, Bd : ndarray, shape (n, n_tyres)
        Generalized force per m and per m/s of surface input.
    BR, BdR : ndarray, shape (n, n_tyres)
        The same per m and per m/s of each tyre's radius deviation (method 2 of the
        wheel out-of-round).
    R : ndarray, shape (n_ch, n)
        Displacement of every channel per coordinate, m/m.

    Raises
    ------
    ValueError
        A speed that is not positive, an unknown method or channel.
    """

    def __init__(self, case: Case, speed_kmh: float, channels=None, method: str = "modal"):
        if not speed_kmh > 0:
            raise ValueError(f"speed_kmh must be > 0, got {speed_kmh!r}")
        if method not in ("modal", "direct"):
            raise ValueError(f"method must be 'modal' or 'direct', got {method!r}")
        self.case = case
        self.speed_kmh = float(speed_kmh)
        self.speed = self.speed_kmh / 3.6
        if case.train is not None:
            from monorail_exu.errors import CaseError

            raise CaseError(f"{case.source}: train: the linear path's frequency responses (a linear study, "
                            "diagnose) are of one car so far; a train's modes are (monorail-exu modes), and a train "
                            "runs in the time domain (monorail-exu run)")
        model = model_for_case(case, speed_kmh)
        tyres = model.tyres
        self.tyre_names = list(tyres.names)
        self.kinds = [t.kind for t in tyres.tyres]
        self.surfaces = [t.surface for t in tyres.tyres]
        self.a = np.array([t.contact[0] for t in tyres.tyres])
        self.driving = np.asarray(tyres.driving)
        self.rolling_circumference = tyres.rolling_circumference
        self.linear = linearize(model)
        self.M, self.C, self.K = self.linear.M, self.linear.C, self.linear.K
        self.B, self.Bd = input_matrices(model)
        self._tyres, self._tyre_coordinates = tyres, model.tyre_coordinates   # for BR, BdR on demand
        if channels is None:
            channels = [f"{s}_{ax}" for s in model.vehicle.sensors for ax in _AXES]
        self.channels = list(channels)
        self.R = channel_matrix(model, self.channels)
        self.method = method
        if method == "modal":
            self._decompose()

    def _decompose(self) -> None:
        """Modal load and output matrices of the first-order form.

        ``q = V_q diag(1 / (i omega - lambda)) V^-1 [0; M^-1 (B + i omega Bd)] u``.
        """
        n = self.M.shape[0]
        z = massless(self.linear)
        if z.size:   # slip lag states: x = (q, q' of the massive coordinates)
            lam, V, G = first_order_eig_massless(self.linear, z)
        else:
            lam, V, Minv = first_order_eig(self.linear)
        try:
            Vinv = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            Vinv = None
        if Vinv is None or np.linalg.norm(V, 1) * np.linalg.norm(Vinv, 1) > MAX_CONDITION:
            log.debug("%s at %g km/h: modal matrix (nearly) defective, solving per frequency",
                      self.case.source, self.speed_kmh)
            self.method = "direct"
            return
        self.lam = lam
        self.L = self.R @ V[:n]                              # (n_ch, 2n)
        load = Vinv @ G if z.size else Vinv[:, n:] @ Minv    # (2n, n)
        self._load = load
        self.P0, self.P1 = load @ self.B, load @ self.Bd     # (2n, n_tyres)

    @cached_property
    def _radius_inputs(self) -> tuple[np.ndarray, np.ndarray]:
        return tyre_input_matrices(self._tyres, self._tyre_coordinates, self.M.shape[0], radius=True)

    @property
    def BR(self) -> np.ndarray:
        """Generalized force per m of each tyre's radius deviation (computed on first use)."""
        return self._radius_inputs[0]

    @property
    def BdR(self) -> np.ndarray:
        """Generalized force per m/s of each tyre's radius deviation rate."""
        return self._radius_inputs[1]

    @cached_property
    def _radius_loads(self) -> tuple[np.ndarray, np.ndarray]:
        return self._load @ self.BR, self._load @ self.BdR

    # the vehicle -------------------------------------------------------------------------
    def rolling_circumference_m(self) -> float:
        """Mean of 2 pi times the driving tyres' loaded radius, m (as ``simulate_run``)."""
        return float(np.mean(self.rolling_circumference))

    def harmonics(self) -> list[Harmonic]:
        """The case's wheel out-of-round per driving tyre (``Harmonic.tyre`` indexes ``driving``)."""
        return case_harmonics(self.case, self._tyres.tyres)

    def driving_names(self) -> list[str]:
        """Names of the driving tyres, in layout order (an axle's two tyres side by side, left first)."""
        return [self.tyre_names[i] for i in self.driving]

    def delays(self, frequency_hz) -> np.ndarray:
        """``exp(i omega a_i / v)`` per frequency and tyre, shape (n_f, n_tyres): a track
        feature reaches tyre i a_i / v earlier than the car centre."""
        f = np.asarray(frequency_hz, dtype=float).ravel()
        return np.exp(1j * 2 * np.pi * f[:, None] * self.a[None, :] / self.speed)

    # responses ---------------------------------------------------------------------------
    def transfer(self, frequency_hz) -> np.ndarray:
        """Acceleration of every channel per m of input under every tyre.

        Parameters
        ----------
        frequency_hz : array_like, shape (n_f,)
            Hz (> 0).

        Returns
        -------
        ndarray of complex, shape (n_f, n_ch, n_tyres)
            ``-omega^2 R (-omega^2 M + i omega C + K)^-1 (B + i omega Bd)``, (m/s^2)/m.
        """
        return self.pattern_transfer(frequency_hz, np.eye(len(self.tyre_names)))

    def pattern_transfer(self, frequency_hz, gains, delayed: bool = False, radius: bool = False) -> np.ndarray:
        """Acceleration of every channel per input pattern.

        Parameters
        ----------
        frequency_hz : array_like, shape (n_f,)
            Hz (> 0).
        gains : ndarray, shape (n_tyres, n_pat)
            Surface input under every tyre per pattern (real or complex), m.
        delayed : bool
            Multiply tyre i's input by ``exp(i omega a_i / v)``: a track feature that
            tyre i at longitudinal position a_i meets a_i / v earlier than the car centre.
        radius : bool
            The gains are radius deviations of the tyres (``BR``, ``BdR``), not surface inputs.

        Returns
        -------
        ndarray of complex, shape (n_f, n_ch, n_pat)
            m/s^2 per pattern.
        """
        f = np.asarray(frequency_hz, dtype=float).ravel()
        G = np.asarray(gains)
        G = G.astype(complex if np.iscomplexobj(G) else float)
        if self.method == "direct":
            H = self._direct(f, radius)
            if delayed:
                H = H * self.delays(f)[:, None, :]
            return np.einsum("fct,tp->fcp", H, G)
        n_t, n_p = G.shape
        w = 2 * np.pi * f
        # the tyres at one longitudinal position share their delay: aggregate them
        if delayed:
            pos, where = np.unique(np.round(self.a, 9), return_inverse=True)
            S = np.zeros((pos.size, n_t))
            S[where, np.arange(n_t)] = 1.0
        else:
            pos, S = np.zeros(1), np.ones((1, n_t))
        # (2n, n_pat, n_pos) per load matrix
        P0, P1 = self._radius_loads if radius else (self.P0, self.P1)
        n2, n_ch = self.lam.size, len(self.channels)
        # one matrix product per block, not one per mode: (2n n_pat, n_pos)
        Q0 = np.einsum("rt,jt,tp->rpj", P0, S, G).reshape(n2 * n_p, pos.size)
        Q1 = np.einsum("rt,jt,tp->rpj", P1, S, G).reshape(n2 * n_p, pos.size)
        out = np.empty((f.size, n_ch, n_p), dtype=complex)
        block = max(1, _MAX_MNK // max(n2 * n_p * pos.size, n_ch * n2 * n_p))
        for lo in range(0, f.size, block):
            wb = w[lo:lo + block]
            iw = 1j * wb
            E = np.exp(iw[None, :] * pos[:, None] / self.speed)                      # (n_pos, n_b)
            Z = ((Q0 @ E) + iw * (Q1 @ E)).reshape(n2, n_p, -1)                      # (2n, n_p, n_b)
            Z *= (-(wb ** 2) / (iw[None, :] - self.lam[:, None]))[:, None, :]
            out[lo:lo + block] = (self.L @ Z.reshape(n2, -1)).reshape(n_ch, n_p, -1).transpose(2, 0, 1)
        return out

    def _direct(self, f: np.ndarray, radius: bool = False) -> np.ndarray:
        """``-omega^2 R (-omega^2 M + i omega C + K)^-1 (B + i omega Bd)`` by batched solves,
        shape (n_f, n_ch, n_tyres)."""
        w = 2 * np.pi * f
        iw = 1j * w
        B, Bd = (self.BR, self.BdR) if radius else (self.B, self.Bd)
        out = np.empty((f.size, len(self.channels), B.shape[1]), dtype=complex)
        for lo in range(0, f.size, _DIRECT_BLOCK):
            wb, iwb = w[lo:lo + _DIRECT_BLOCK], iw[lo:lo + _DIRECT_BLOCK]
            D = -(wb ** 2)[:, None, None] * self.M + iwb[:, None, None] * self.C + self.K
            F = B[None, :, :] + iwb[:, None, None] * Bd[None, :, :]
            try:
                q = np.linalg.solve(D, F)
            except np.linalg.LinAlgError:
                raise ValueError(f"{self.case.source}: the linear model at {self.speed_kmh:g} km/h is singular "
                                 f"between {f[lo]:g} and {f[lo:lo + _DIRECT_BLOCK][-1]:g} Hz "
                                 "(an undamped mode at an evaluated frequency)") from None
            out[lo:lo + _DIRECT_BLOCK] = -(wb ** 2)[:, None, None] * np.matmul(self.R[None], q)
        return out
