"""The beam's route in plan and its cant: straights, curves and clothoid transitions.

A route is a list of segments laid end to end from route position s = 0; before
s = 0 and beyond the last segment the beam runs straight (with the curvature and cant
zero). Per segment:

* ``straight``: curvature kappa = 0, cant phi = 0;
* ``curve``: constant kappa = 1 / R (R signed, positive to the left) and constant cant
  phi = sign(kappa) atan(e), e the superelevation (tangent of the cant angle): the beam
  is banked toward the curve's centre;
* ``transition``: a clothoid, kappa and the superelevation tan(phi) change linearly in
  s from the end values of the segment before to the start values of the segment
  after (the cant *height* ramps linearly, as on a real beam; phi = atan of it).

Sign of the cant: phi > 0 lowers the left side of the running surface (the track
frame is the heading frame turned by -phi about its x axis), so a left curve has
phi > 0. Track frame at s: x along the beam, y to the left in the running surface, z
normal to it; its origin is the centre of the running surface, on a horizontal curve
(no grade): the cant turns the beam about its running-surface centre line.

Heading psi(s) = integral of kappa (exact: piecewise quadratic); plane position by
integrating (cos psi, sin psi): closed form on straights and arcs, 16-point
Gauss-Legendre on clothoids (psi is quadratic there; the error is below 1e-12 m for
any transition a route accepts).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Gauss-Legendre nodes and weights on [0, 1] for the clothoid quadrature.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X, _GL_W = 0.5 * (_GL_X + 1.0), 0.5 * _GL_W


@dataclass(frozen=True)
class Segment:
    """One segment: ``kind`` straight / transition / curve, its length (m) and the
    curvature (1/m, signed) and superelevation (signed like the curvature) at its start and end."""

    kind: str
    start_m: float
    length_m: float
    kappa0: float
    kappa1: float
    tan0: float
    tan1: float


class Route:
    """A validated route (see the module docstring), evaluated at many positions at once.

    Parameters
    ----------
    segments : list of dict
        ``{type, length_m, radius_m, superelevation}`` as in the case file (already
        validated by :func:`route_problems`).
    """

    def __init__(self, segments: list[dict]):
        ends = []
        for seg in segments:
            if seg["type"] == "curve":
                kappa = 1.0 / seg["radius_m"]
                ends.append((kappa, np.sign(kappa) * seg.get("superelevation", 0.0)))
            else:
                ends.append((0.0, 0.0) if seg["type"] == "straight" else None)
        self.segments: list[Segment] = []
        s = 0.0
        for i, seg in enumerate(segments):
            if ends[i] is None:   # transition: from the neighbours' ends (straight beyond the route)
                before = ends[i - 1] if i > 0 else (0.0, 0.0)
                after = ends[i + 1] if i + 1 < len(segments) else (0.0, 0.0)
            else:
                before = after = ends[i]
            self.segments.append(Segment(seg["type"], s, float(seg["length_m"]), before[0], after[0],
                                         before[1], after[1]))
            s += float(seg["length_m"])
        self.length_m = s
        self._starts = np.array([g.start_m for g in self.segments])
        # heading and position at each segment start (exact over each segment)
        psi, xy = [0.0], [np.zeros(2)]
        for g in self.segments:
            end = np.array([g.start_m + g.length_m])
            psi.append(float(self._segment_heading(g, end)[0]) + psi[-1])
            xy.append(xy[-1] + self._segment_advance(g, end, psi[-2])[0])
        self._psi0 = np.array(psi)
        self._xy0 = np.array(xy)

    @property
    def is_straight(self) -> bool:
        """True when the route has no curvature and no cant anywhere."""
        return all(g.kappa0 == g.kappa1 == g.tan0 == g.tan1 == 0.0 for g in self.segments)

    # -- per-segment closed forms -------------------------------------------------------
    @staticmethod
    def _local(g: Segment, s):
        return np.clip(s - g.start_m, 0.0, g.length_m)

    def _segment_heading(self, g: Segment, s):
        """Heading gained from the segment's start to s (rad)."""
        u = self._local(g, s)
        return g.kappa0 * u + 0.5 * (g.kappa1 - g.kappa0) / g.length_m * u * u

    def _segment_advance(self, g: Segment, s, psi0):
        """Plane displacement from the segment's start to s, shape (len(s), 2), m."""
        u = self._local(g, s)
        if g.kappa0 == g.kappa1:
            k = g.kappa0
            if k == 0.0:
                return np.column_stack([u * np.cos(psi0), u * np.sin(psi0)])
            return np.column_stack([(np.sin(psi0 + k * u) - np.sin(psi0)) / k,
                                    (np.cos(psi0) - np.cos(psi0 + k * u)) / k])
        nodes = u[:, None] * _GL_X[None, :]
        psi = psi0 + g.kappa0 * nodes + 0.5 * (g.kappa1 - g.kappa0) / g.length_m * nodes * nodes
        return np.column_stack([(np.cos(psi) @ _GL_W) * u, (np.sin(psi) @ _GL_W) * u])

    def _index(self, s):
        """Segment index of each position (-1 before the route, len beyond it)."""
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(self._starts, s, side="right") - 1
        i[s >= self.length_m] = len(self.segments)
        return i

    # -- evaluation ---------------------------------------------------------------------
    def geometry(self, s) -> dict:
        """Curvature and cant and their derivatives at route positions ``s`` (m).

        Returns
        -------
        dict of ndarray, each shaped like ``s``
            ``kappa`` (1/m), ``dkappa`` (1/m^2), ``phi`` (rad), ``dphi`` (rad/m),
            ``ddphi`` (rad/m^2; within segments, the jumps of dphi at their ends are
            not included), ``psi`` (heading, rad), ``x`` and ``y`` (plane position, m).
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = {k: np.zeros_like(s) for k in ("kappa", "dkappa", "tan", "dtan", "psi")}
        xy = np.column_stack([s, np.zeros_like(s)])   # straight before the route
        idx = self._index(s)
        for i, g in enumerate(self.segments):
            m = idx == i
            if not np.any(m):
                continue
            u = s[m] - g.start_m
            slope_k = (g.kappa1 - g.kappa0) / g.length_m
            slope_t = (g.tan1 - g.tan0) / g.length_m
            out["kappa"][m] = g.kappa0 + slope_k * u
            out["dkappa"][m] = slope_k
            out["tan"][m] = g.tan0 + slope_t * u
            out["dtan"][m] = slope_t
            out["psi"][m] = self._psi0[i] + self._segment_heading(g, s[m])
            xy[m] = self._xy0[i] + self._segment_advance(g, s[m], self._psi0[i])
        beyond = idx == len(self.segments)
        if np.any(beyond):
            u = s[beyond] - self.length_m
            out["psi"][beyond] = self._psi0[-1]
            xy[beyond] = self._xy0[-1] + np.column_stack([u * np.cos(self._psi0[-1]), u * np.sin(self._psi0[-1])])
        e, de = out.pop("tan"), out.pop("dtan")
        out["phi"] = np.arctan(e)
        out["dphi"] = de / (1.0 + e * e)
        out["ddphi"] = -2.0 * e * de * de / (1.0 + e * e) ** 2
        out["x"], out["y"] = xy[:, 0], xy[:, 1]
        return out

    def frames(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Track frames at ``s``: origins (n, 3) and rotation matrices (n, 3, 3), columns the
        frame's x, y, z axes in the plane (ground) frame, m."""
        g = self.geometry(s)
        return frames_from_geometry(g)

    def steady_curves(self) -> list[Segment]:
        """The curve segments (constant curvature), in route order."""
        return [g for g in self.segments if g.kind == "curve"]


def frames_from_geometry(g: dict) -> tuple[np.ndarray, np.ndarray]:
    """Origins and rotations R = Rz(psi) Rx(-phi) of the track frames of :meth:`Route.geometry`."""
    cp, sp = np.cos(g["psi"]), np.sin(g["psi"])
    cf, sf = np.cos(g["phi"]), np.sin(g["phi"])
    R = np.zeros((len(cp), 3, 3))
    R[:, :, 0] = np.column_stack([cp, sp, np.zeros_like(cp)])
    R[:, :, 1] = np.column_stack([-sp * cf, cp * cf, -sf])
    R[:, :, 2] = np.column_stack([-sp * sf, cp * sf, cf])
    origin = np.column_stack([g["x"], g["y"], np.zeros_like(cp)])
    return origin, R


def relative_points(route: Route, s_from, s_to, points) -> np.ndarray:
    """Points given in the track frame at ``s_to``, expressed in the track frame at ``s_from``.

    Parameters
    ----------
    s_from, s_to : ndarray, shape (n,)
        Route positions of the two frames, m.
    points : ndarray, shape (3,) or (n, 3)
        Coordinates in the frame at ``s_to``, m.

    Returns
    -------
    ndarray, shape (n, 3)
        ``R_from^T (o_to + R_to p - o_from)``, m: exact rigid-frame geometry.
    """
    o0, R0 = route.frames(s_from)
    o1, R1 = route.frames(s_to)
    p = np.broadcast_to(np.asarray(points, dtype=float), o0.shape)
    world = o1 + np.einsum("nij,nj->ni", R1, p) - o0
    return np.einsum("nji,nj->ni", R0, world)


#: Largest superelevation a route accepts (tan of the cant angle).
MAX_SUPERELEVATION = 0.15


def route_problems(segments: list[dict], min_radius_m: float, where: str) -> list[str]:
    """One line per problem of a route's segments (empty: valid).

    Parameters
    ----------
    segments : list of dict
        ``{type, length_m, radius_m, superelevation}`` (types and numbers already parsed).
    min_radius_m : float
        The vehicle's smallest curve radius, m.
    where : str
        Prefix of each line: the file and ``track.route``.
    """
    problems = []
    for i, seg in enumerate(segments):
        at = f"{where}[{i}]"
        kind, length = seg["type"], seg["length_m"]
        radius, e = seg.get("radius_m"), seg.get("superelevation")
        if not length > 0:
            problems.append(f"{at}.length_m: {length:g} m is not positive")
        if kind == "curve":
            if radius is None:
                problems.append(f"{at}.radius_m: a curve needs a radius (signed, m, positive to the left)")
            elif abs(radius) < min_radius_m:
                problems.append(f"{at}.radius_m: |{radius:g}| m is below the vehicle's min_curve_radius_m "
                                f"{min_radius_m:g} m")
            if e is not None and not 0.0 <= e <= MAX_SUPERELEVATION:
                problems.append(f"{at}.superelevation: {e:g} is outside 0-{MAX_SUPERELEVATION:g} "
                                "(tan of the cant angle, banked toward the curve's centre)")
        else:
            for key, value in (("radius_m", radius), ("superelevation", e)):
                if value is not None:
                    problems.append(f"{at}.{key}: belongs to a curve, not to a {kind}")
        if kind == "transition":
            before = segments[i - 1]["type"] if i > 0 else "straight"
            after = segments[i + 1]["type"] if i + 1 < len(segments) else "straight"
            if "transition" in (before, after):
                problems.append(f"{at}: a transition next to another transition (it joins a straight "
                                "and a curve, or two curves)")
            elif before == after == "straight":
                problems.append(f"{at}: a transition between two straights (it joins a straight and a curve, "
                                "or two curves)")
    return problems
