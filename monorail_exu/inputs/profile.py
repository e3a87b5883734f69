"""An irregularity profile along the track (generated or measured) as a C2 cubic spline."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline


@dataclass(eq=False)
class Profile:
    """An irregularity profile along the track with a C2 cubic spline.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Track position in m, strictly increasing (uniform for generated
        profiles, any spacing for measured ones).
    z : ndarray, shape (n,)
        Irregularity in m at ``x`` (a deviation, not an absolute elevation).
    period : float or None
        Period in m of a periodic profile (generated profiles: one full period
        of the synthesis, ``x[0] + period`` would repeat ``x[0]``).  A periodic
        profile is continued periodically outside ``x``; a non-periodic one
        raises :class:`ValueError` for queries outside ``[x[0], x[-1]]``.
    name : str
        Where the profile comes from (file name or ``"fra6 vertical seed=1"``);
        used in messages.

    Notes
    -----
    The spline is :class:`scipy.interpolate.CubicSpline` (periodic end
    conditions for periodic profiles, not-a-knot otherwise), so ``slope`` is
    continuous: the road velocity ``v * slope`` enters tyre dampers.
    """

    x: np.ndarray
    z: np.ndarray
    period: float | None = None
    name: str = ""
    _spline: CubicSpline = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.x = np.asarray(self.x, dtype=float)
        self.z = np.asarray(self.z, dtype=float)
        if self.x.ndim != 1 or self.x.shape != self.z.shape or self.x.size < 2:
            raise ValueError("Profile needs 1-D x and z of equal length >= 2")
        if not (np.all(np.isfinite(self.x)) and np.all(np.isfinite(self.z))):
            raise ValueError("Profile x and z must be finite")
        if np.any(np.diff(self.x) <= 0):
            raise ValueError("Profile x must be strictly increasing")
        if self.period is not None:
            self.period = float(self.period)
            if not self.period > self.x[-1] - self.x[0]:
                raise ValueError("Profile period must exceed x[-1] - x[0]")
            xs = np.append(self.x, self.x[0] + self.period)
            zs = np.append(self.z, self.z[0])
            self._spline = CubicSpline(xs, zs, bc_type="periodic", extrapolate="periodic")
        else:
            self._spline = CubicSpline(self.x, self.z, bc_type="not-a-knot")

    def _check_range(self, xq: np.ndarray) -> None:
        if self.period is not None:
            return
        tol = 1e-9 * max(1.0, abs(self.x[-1]))
        if np.any(xq < self.x[0] - tol) or np.any(xq > self.x[-1] + tol):
            raise ValueError(
                f"profile {self.name or '(unnamed)'} covers {self.x[0]:g}..{self.x[-1]:g} m; "
                f"queried {np.min(xq):g}..{np.max(xq):g} m"
            )

    def _eval(self, xq, nu: int):
        xa = np.asarray(xq, dtype=float)
        self._check_range(xa)
        out = self._spline(xa, nu)
        return float(out) if out.ndim == 0 else out

    def value(self, xq):
        """Irregularity in m at track position(s) ``xq`` in m (float for a scalar)."""
        return self._eval(xq, 0)

    def slope(self, xq):
        """Derivative dz/dx (dimensionless) at ``xq`` in m (float for a scalar)."""
        return self._eval(xq, 1)


