"""Track irregularities of the six surfaces of a straddle-type monorail beam.

The track beam has six surfaces, each excited by its own tyres (the study's
Fig. 2): the left and right running surfaces on top of the beam (driving tyres),
the upper-left and upper-right guide surfaces (guide tyres) and the lower-left
and lower-right guide surfaces (stabilising tyres); see :data:`SURFACES`.
Their irregularities are built from the FRA spectra
(:mod:`monorail_exu.inputs.fra_spectra`) by
:func:`~monorail_exu.inputs.random_profile.generate_profile`, or from a measured
vertical profile (:mod:`monorail_exu.inputs.profile_csv`).

Frame: x forward along the track, y left, z up (running surface at z = 0); SI units.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_exu.errors import CaseError
from monorail_exu.inputs.profile import Profile
from monorail_exu.inputs.random_profile import generate_profile

#: The six beam surfaces.  Outward normal (from the beam toward the tyre):
#: +z for the running surfaces, +y for the left and -y for the right guide
#: surfaces.
SURFACES = (
    "running_left",
    "running_right",
    "guide_upper_left",
    "guide_upper_right",
    "guide_lower_left",
    "guide_lower_right",
)


@dataclass(eq=False)
class TrackSurfaces:
    """Irregularity of the six beam surfaces along their outward normals.

    Each field is a :class:`Profile` of the surface's displacement along its
    OUTWARD normal (from the beam toward the tyre: +z for the running surfaces,
    +y for the left and -y for the right guide surfaces), in m, or ``None``
    for a flat (ideal) surface.  A positive value moves the surface toward
    the tyre, i.e. increases the compression of a tyre pressed against it.

    Parameters
    ----------
    running_left, running_right : Profile or None
        Top of the beam, driving tyres.
    guide_upper_left, guide_upper_right : Profile or None
        Upper side surfaces, guide tyres.
    guide_lower_left, guide_lower_right : Profile or None
        Lower side surfaces, stabilising tyres.
    """

    running_left: Profile | None = None
    running_right: Profile | None = None
    guide_upper_left: Profile | None = None
    guide_upper_right: Profile | None = None
    guide_lower_left: Profile | None = None
    guide_lower_right: Profile | None = None

    def profile(self, surface: str) -> Profile | None:
        """The outward-normal profile of ``surface`` (a name of :data:`SURFACES`)."""
        if surface not in SURFACES:
            raise ValueError(f"surface must be one of {', '.join(SURFACES)}, got {surface!r}")
        return getattr(self, surface)

    def displacement(self, surface: str, xq):
        """Outward-normal displacement of a surface and its x-derivative.

        Parameters
        ----------
        surface : str
            One of :data:`SURFACES`.
        xq : float or array_like
            Track position(s) in m.

        Returns
        -------
        (value, slope)
            Displacement in m along the outward normal and d(value)/dx [-];
            floats for a scalar ``xq``, zeros where the surface is flat.
        """
        prof = self.profile(surface)
        if prof is None:
            if np.ndim(xq) == 0:
                return 0.0, 0.0
            zero = np.zeros(np.shape(xq))
            return zero, zero.copy()
        return prof.value(xq), prof.slope(xq)


def _combine(terms: list[tuple[float, Profile]], name: str) -> Profile:
    """Profile of ``sum(c * p)`` for the (coefficient, profile) ``terms``."""
    if len(terms) == 1 and terms[0][0] == 1.0:
        return terms[0][1]
    first = terms[0][1]
    same_grid = all(
        p.period == first.period and p.x.shape == first.x.shape and np.array_equal(p.x, first.x)
        for _, p in terms
    )
    if same_grid:
        z = sum(c * p.z for c, p in terms)
        return Profile(x=first.x, z=z, period=first.period, name=name)
    # Different grids (a measured profile plus generated ones): sample on the
    # union of the grids inside the non-periodic profiles' common range.
    bounded = [p for _, p in terms if p.period is None] or [p for _, p in terms]
    lo = max(p.x[0] for p in bounded)
    hi = min(p.x[-1] for p in bounded)
    grid = np.unique(np.concatenate([p.x for _, p in terms]))
    grid = grid[(grid >= lo) & (grid <= hi)]
    z = sum(c * p.value(grid) for c, p in terms)
    return Profile(x=grid, z=z, period=None, name=name)


def build_track_surfaces(
    length_m: float,
    seed: int,
    track_class: int = 6,
    wavelength_band_m=(0.5, 10.0),
    scale: float = 1.0,
    vertical: bool = True,
    cross_level: bool = False,
    alignment: bool = True,
    width_variation: bool = False,
    start_m: float = 0.0,
    profile: Profile | None = None,
    dx: float = 0.05,
) -> TrackSurfaces:
    """Irregularities of the six beam surfaces from one seed.

    Parameters
    ----------
    length_m : float
        Track length in m to cover, from ``start_m``.
    seed : int
        Non-negative seed; each component has its own stream (:data:`STREAMS`).
    track_class : int
        FRA class 1..6 (6 with ``scale`` = "modified US 6th").
    wavelength_band_m : (float, float)
        Wavelength band (min, max) in m.
    scale : float
        Amplitude factor of all generated components (not of ``profile``).
    vertical : bool
        One vertical profile ``z_v`` for both running surfaces.
    cross_level : bool
        Add the cross level ``c`` (height difference left - right, cross-level
        spectrum): ``running_left = z_v + c/2``, ``running_right = z_v - c/2``.
    alignment : bool
        One lateral profile ``y_a`` (beam axis shifted to the left by ``y_a``,
        the same for the upper and lower level): outward displacement ``+y_a``
        on the left guide surfaces, ``-y_a`` on the right ones.
    width_variation : bool
        Per level (upper, lower) an independent profile ``w`` (beam wider by
        ``w``), drawn from the ALIGNMENT spectrum for want of a beam-width
        spectrum, added as ``+w/2`` to the outward displacement of both the
        left and the right surface of that level.
    start_m : float
        Track position in m where the generated profiles start.
    profile : Profile, optional
        A measured vertical profile (:func:`read_profile_csv`) used instead of
        the generated ``z_v``; it must cover ``start_m .. start_m + length_m``.
    dx : float
        Grid spacing of the generated profiles in m.

    Returns
    -------
    TrackSurfaces
        Flat (``None``) surfaces where nothing applies.  Generated components
        share one periodic grid; combined with a measured ``profile`` they are
        resampled on the union of both grids over the measured range.
    """
    if profile is not None and not vertical:
        raise ValueError("a measured profile replaces the vertical profile; set vertical=True")
    gen = dict(
        track_class=track_class,
        length_m=length_m,
        seed=seed,
        wavelength_band_m=wavelength_band_m,
        scale=scale,
        dx=dx,
        start_m=start_m,
    )
    out = TrackSurfaces()

    running: list[tuple[float, Profile]] = []
    if vertical:
        if profile is not None:
            end = float(start_m) + float(length_m)
            tol = 1e-9 * max(1.0, abs(end))
            if profile.period is None and (
                profile.x[0] > start_m + tol or profile.x[-1] < end - tol
            ):
                raise CaseError(
                    f"{profile.name or 'profile'}: covers {profile.x[0]:g}..{profile.x[-1]:g} m "
                    f"but the run needs {float(start_m):g}..{end:g} m"
                )
            running.append((1.0, profile))
        else:
            running.append((1.0, generate_profile("vertical", **gen)))
    if cross_level:
        c = generate_profile("cross_level", **gen)
        out.running_left = _combine(running + [(0.5, c)], "running_left")
        out.running_right = _combine(running + [(-0.5, c)], "running_right")
    elif running:
        out.running_left = out.running_right = _combine(running, "running")

    y_a = generate_profile("alignment", **gen) if alignment else None
    for level in ("upper", "lower"):
        left: list[tuple[float, Profile]] = []
        right: list[tuple[float, Profile]] = []
        if y_a is not None:
            left.append((1.0, y_a))
            right.append((-1.0, y_a))
        if width_variation:
            w = generate_profile("alignment", stream=f"width_{level}", **gen)
            left.append((0.5, w))
            right.append((0.5, w))
        if left:
            setattr(out, f"guide_{level}_left", _combine(left, f"guide_{level}_left"))
            setattr(out, f"guide_{level}_right", _combine(right, f"guide_{level}_right"))
    return out
