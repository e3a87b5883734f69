"""Track irregularities of a straddle-type monorail beam.

The track beam has six surfaces, each excited by its own tyres (the study's
Fig. 2): the left and right running surfaces on top of the beam (driving tyres),
the upper-left and upper-right guide surfaces (guide tyres) and the lower-left
and lower-right guide surfaces (stabilising tyres); see :data:`SURFACES`.

The irregularities follow the "modified US 6th railway track irregularities"
of the study: the FRA class-6 spectra, band-limited to wavelengths of
0.5-10 m and scaled in amplitude (the paper does not state the factor, hence
the ``scale`` parameter).

Frame: x forward along the track, y left, z up (running surface at z = 0).
All quantities are SI; spectra are one-sided in m^2/(rad/m) over the spatial
angular frequency Omega in rad/m (wavelength ``lambda = 2*pi/Omega``), with the
convention ``variance = integral of S dOmega``.

Sources
-------
- FRA track spectra (Zhai / Garg-Dukkipati form used in the Chinese
  literature): W. Zhai, *Vehicle-Track Coupled Dynamics*; V. K. Garg and
  R. V. Dukkipati, *Dynamics of Railway Vehicle Systems*, Academic Press 1984;
  FRA "Statistical representations of track geometry" (1980); collected in
  ``docs/references.md`` §3.
- Harmonic superposition / IFFT synthesis: ``docs/references.md`` §3.
- Wheel OOR study (doi:10.1177/1461348419825605): modified US 6th spectrum,
  wavelengths 0.5-10 m, amplitude scaled.

Known answers: class-6 standard deviation over 0.5-10 m is 0.64 mm for the
vertical profile and the alignment and 1.14 mm for the cross level.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

from monorail_exu.errors import CaseError

__all__ = [
    "FRA_CLASSES",
    "FRA_K",
    "KINDS",
    "STREAMS",
    "SURFACES",
    "Profile",
    "TrackSurfaces",
    "band_variance",
    "build_track_surfaces",
    "fra_psd",
    "generate_profile",
    "read_profile_csv",
]

log = logging.getLogger(__name__)

#: Shape constant k of the FRA spectra [-].
FRA_K = 0.25

#: FRA track classes 1..6: roughness ``A_v`` (vertical profile) and ``A_a``
#: (alignment) in cm^2*rad/m, corner frequencies ``Omega_s`` and ``Omega_c`` in
#: rad/m (``docs/references.md`` §3, the Zhai / Garg-Dukkipati form).
FRA_CLASSES: dict[int, dict[str, float]] = {
    1: {"A_v": 1.2107, "A_a": 3.3634, "Omega_s": 0.6046, "Omega_c": 0.8245},
    2: {"A_v": 1.0181, "A_a": 1.2107, "Omega_s": 0.9308, "Omega_c": 0.8245},
    3: {"A_v": 0.6816, "A_a": 0.4128, "Omega_s": 0.8520, "Omega_c": 0.8245},
    4: {"A_v": 0.5376, "A_a": 0.3027, "Omega_s": 1.1312, "Omega_c": 0.8245},
    5: {"A_v": 0.2095, "A_a": 0.0762, "Omega_s": 0.8209, "Omega_c": 0.8245},
    6: {"A_v": 0.0339, "A_a": 0.0339, "Omega_s": 0.4380, "Omega_c": 0.8245},
}

#: Spectrum kinds accepted by :func:`fra_psd` and :func:`generate_profile`.
KINDS = ("vertical", "alignment", "cross_level")

#: Random streams and their fixed sub-seed index.  The phases of stream ``name``
#: are drawn from ``np.random.default_rng(np.random.SeedSequence(seed).spawn(i + 1)[i])``
#: with ``i = STREAMS[name]`` (equivalently ``SeedSequence(seed, spawn_key=(i,))``),
#: so every component built from one seed is independent of the others and
#: does not change when other components are switched on or off.
STREAMS: dict[str, int] = {
    "vertical": 0,
    "alignment": 1,
    "cross_level": 2,
    "width_upper": 3,
    "width_lower": 4,
}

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

_CM2_TO_M2 = 1.0e-4

# Gauss-Legendre nodes on [0, 1] for the power of each spectral line's bin.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


# --------------------------------------------------------------------------- spectra
def _class_params(track_class: int) -> dict[str, float]:
    if isinstance(track_class, bool) or track_class not in FRA_CLASSES:
        raise ValueError(f"track_class must be one of 1..6, got {track_class!r}")
    return FRA_CLASSES[track_class]


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")


def fra_psd(omega, kind: str = "vertical", track_class: int = 6) -> np.ndarray:
    """One-sided FRA track-irregularity PSD.

    Parameters
    ----------
    omega : array_like
        Spatial angular frequency Omega in rad/m (``2*pi/wavelength``), >= 0.
    kind : {"vertical", "alignment", "cross_level"}
        ``vertical`` profile and ``alignment`` (lateral) of one rail::

            S(Omega) = k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))

        with ``A = A_v`` or ``A_a``; ``cross_level`` as the height difference
        between the left and right running surfaces::

            S_c(Omega) = 4 k A_v Omega_c^2 / ((Omega^2 + Omega_c^2)(Omega^2 + Omega_s^2))

        with k = 0.25 and A, Omega_c, Omega_s of :data:`FRA_CLASSES`.
    track_class : int
        FRA class 1 (worst) .. 6 (best).

    Returns
    -------
    ndarray
        S(Omega) in m^2/(rad/m) (the cm^2 formula times 1e-4); ``inf`` at
        Omega = 0 for ``vertical`` and ``alignment``.

    Notes
    -----
    Zhai / Garg-Dukkipati form of the FRA spectra (``docs/references.md`` §3).
    Known answer: class 6, vertical, Omega = 1 rad/m:
    ``0.25*0.0339*0.8245**2 / (1*(1 + 0.8245**2)) = 3.4297e-3 cm^2/(rad/m)
    = 3.4297e-7 m^2/(rad/m)``.
    """
    _check_kind(kind)
    p = _class_params(track_class)
    om = np.asarray(omega, dtype=float)
    if np.any(om < 0) or not np.all(np.isfinite(om)):
        raise ValueError("omega must be finite and >= 0 (rad/m)")
    oc2 = p["Omega_c"] ** 2
    om2 = om * om
    with np.errstate(divide="ignore"):
        if kind == "cross_level":
            s = 4.0 * FRA_K * p["A_v"] * oc2 / ((om2 + oc2) * (om2 + p["Omega_s"] ** 2))
        else:
            a = p["A_v"] if kind == "vertical" else p["A_a"]
            s = FRA_K * a * oc2 / (om2 * (om2 + oc2))
    return s * _CM2_TO_M2


def _band_omegas(wavelength_band_m) -> tuple[float, float]:
    try:
        lam_min, lam_max = (float(v) for v in wavelength_band_m)
    except (TypeError, ValueError):
        raise ValueError(
            f"wavelength_band_m must be (min, max) in m, got {wavelength_band_m!r}"
        ) from None
    if not (0.0 < lam_min < lam_max < math.inf):
        raise ValueError(
            f"wavelength_band_m must satisfy 0 < min < max, got {wavelength_band_m!r}"
        )
    return 2.0 * math.pi / lam_max, 2.0 * math.pi / lam_min


def _check_scale(scale: float) -> float:
    scale = float(scale)
    if not (math.isfinite(scale) and scale >= 0.0):
        raise ValueError(f"scale must be finite and >= 0, got {scale!r}")
    return scale


def band_variance(
    kind: str,
    track_class: int = 6,
    wavelength_band_m=(0.5, 10.0),
    scale: float = 1.0,
) -> float:
    """Variance of a band-limited FRA irregularity.

    Parameters
    ----------
    kind : {"vertical", "alignment", "cross_level"}
        Spectrum, see :func:`fra_psd`.
    track_class : int
        FRA class 1..6.
    wavelength_band_m : (float, float)
        Wavelength band (min, max) in m; Omega runs over ``2*pi/max .. 2*pi/min``.
    scale : float
        Amplitude factor (>= 0); the variance scales with ``scale**2``.

    Returns
    -------
    float
        ``scale**2 * integral of S(Omega) dOmega`` over the band, in m^2
        (:func:`scipy.integrate.quad`).

    Notes
    -----
    Known answers (``docs/references.md`` §3, band 0.5-10 m): class 6 standard
    deviation 0.635 mm (vertical and alignment), 1.14 mm (cross level).
    """
    _check_kind(kind)
    _class_params(track_class)
    scale = _check_scale(scale)
    om_lo, om_hi = _band_omegas(wavelength_band_m)
    value, _ = quad(
        lambda om: float(fra_psd(om, kind, track_class)), om_lo, om_hi, limit=200
    )
    return scale * scale * value


# --------------------------------------------------------------------------- profile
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


def _stream_rng(seed: int, stream: str) -> np.random.Generator:
    if stream not in STREAMS:
        raise ValueError(f"stream must be one of {', '.join(STREAMS)}, got {stream!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    ss = np.random.SeedSequence(int(seed), spawn_key=(STREAMS[stream],))
    return np.random.default_rng(ss)


def generate_profile(
    kind: str,
    track_class: int,
    length_m: float,
    seed: int,
    wavelength_band_m=(0.5, 10.0),
    scale: float = 1.0,
    dx: float = 0.05,
    start_m: float = 0.0,
    stream: str | None = None,
) -> Profile:
    """Random band-limited irregularity profile from an FRA spectrum.

    Parameters
    ----------
    kind : {"vertical", "alignment", "cross_level"}
        Spectrum, see :func:`fra_psd`.
    track_class : int
        FRA class 1..6.
    length_m : float
        Track length in m the profile must cover (> 0).
    seed : int
        Non-negative seed.  Same arguments and seed give bit-identical arrays.
    wavelength_band_m : (float, float)
        Wavelength band (min, max) in m; only spectral lines strictly inside
        the band are synthesised.  ``min`` must exceed ``2*dx`` (Nyquist).
    scale : float
        Amplitude factor (>= 0), the "modification" of the US class-6 spectrum.
    dx : float
        Grid spacing in m.  Keep ``dx <= min/4`` for an accurate spline.
    start_m : float
        Track position in m of the first grid point.
    stream : str, optional
        Random stream (key of :data:`STREAMS`); defaults to ``kind``.  Each
        stream draws its phases from its own child of
        ``np.random.SeedSequence(seed)``, so different kinds (and the width
        streams of :func:`build_track_surfaces`) from one seed are independent.

    Returns
    -------
    Profile
        Periodic profile on ``x = start_m + n*dx``, ``n = 0..N-1``, with
        ``N`` the next power of two >= ``2*length_m/dx``: ``x`` spans one full
        period ``P = N*dx >= 2*length_m``, so the profile does not repeat over
        the requested length.

    Notes
    -----
    Harmonic superposition evaluated by an inverse FFT (``docs/references.md`` §3):
    lines at ``Omega_k = k*dOmega``, ``dOmega = 2*pi/P``, with random phases
    ``phi_k ~ U(0, 2*pi)`` from :func:`numpy.random.default_rng` and
    deterministic amplitudes ``sqrt(2*P_k)``, so that::

        z(x) = scale * sum_k sqrt(2 P_k) cos(Omega_k (x - start_m) + phi_k)

    ``P_k`` is the integral of S over the line's bin (edges midway between
    lines; the outermost bins extend to the band edges), computed by
    Gauss-Legendre quadrature.  Hence ``sum_k P_k`` equals the band integral
    and the variance of ``z`` over the returned period equals
    :func:`band_variance` to rounding (mean exactly zero); over a window
    shorter than the period it fluctuates, as any realisation does.  There is
    no content outside the band.
    """
    _check_kind(kind)
    _class_params(track_class)
    scale = _check_scale(scale)
    length_m, dx, start_m = float(length_m), float(dx), float(start_m)
    if not (math.isfinite(length_m) and length_m > 0):
        raise ValueError(f"length_m must be > 0, got {length_m!r}")
    if not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be > 0, got {dx!r}")
    if not math.isfinite(start_m):
        raise ValueError(f"start_m must be finite, got {start_m!r}")
    lam_min, lam_max = (float(v) for v in wavelength_band_m)
    om_lo, om_hi = _band_omegas(wavelength_band_m)
    if not lam_min > 2.0 * dx:
        raise ValueError(
            f"dx = {dx:g} m is too coarse for the shortest wavelength {lam_min:g} m "
            "(need min wavelength > 2*dx)"
        )
    rng = _stream_rng(seed, kind if stream is None else stream)

    n_min = max(4, math.ceil(2.0 * length_m / dx - 1e-9))
    n = 1 << (n_min - 1).bit_length()
    period = n * dx
    d_om = 2.0 * math.pi / period

    # Lines strictly inside the band: lambda_min < P/k < lambda_max.
    k = np.arange(1, n // 2)
    inside = (k * lam_max > period) & (k * lam_min < period)
    k = k[inside]
    if k.size == 0:
        raise ValueError(
            f"no spectral line inside the band {wavelength_band_m!r} for length_m = "
            f"{length_m:g} m; increase length_m"
        )
    om_k = k * d_om
    edges = np.concatenate(([om_lo], 0.5 * (om_k[:-1] + om_k[1:]), [om_hi]))
    widths = np.diff(edges)
    nodes = edges[:-1, None] + widths[:, None] * _GL_X[None, :]
    power = widths * (fra_psd(nodes, kind, track_class) @ _GL_W)  # m^2 per line

    phases = rng.uniform(0.0, 2.0 * math.pi, size=k.size)
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[k] = n * np.sqrt(power / 2.0) * np.exp(1j * phases)
    z = scale * np.fft.irfft(spectrum, n=n)
    x = start_m + dx * np.arange(n)
    log.debug(
        "generated %s class %d profile: %d lines, period %.1f m, sigma %.3g m",
        kind, track_class, k.size, period, float(np.std(z)),
    )
    return Profile(
        x=x,
        z=z,
        period=period,
        name=f"fra{track_class} {kind} seed={seed} stream={stream or kind}",
    )


# --------------------------------------------------------------------------- CSV
_HEADERS = (("position_m", "elevation_m"), ("position", "elevation"))


def read_profile_csv(path) -> Profile:
    """Read a measured irregularity profile.

    Parameters
    ----------
    path : str or Path
        Comma-separated file, header ``position_m,elevation_m`` (also accepted:
        ``position,elevation``, both in m), then one ``position,elevation``
        pair per line.  Positions strictly increasing, any spacing; blank lines
        are ignored; at least two data lines.

    Returns
    -------
    Profile
        Non-periodic profile (cubic spline through the points); elevations are
        used as given (no detrending, no ``scale``).

    Raises
    ------
    CaseError
        One line naming the file and the line, e.g.
        ``profile.csv: line 12: position not increasing (3.5 after 3.5)``.
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise CaseError(f"{name}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise CaseError(f"{name}: not a UTF-8 text file") from None

    lines = text.splitlines()
    header_no = next((i for i, s in enumerate(lines, 1) if s.strip()), None)
    if header_no is None:
        raise CaseError(f"{name}: empty file, expected header position_m,elevation_m")
    header = tuple(c.strip().lower() for c in lines[header_no - 1].split(","))
    if header not in _HEADERS:
        raise CaseError(
            f"{name}: line {header_no}: expected header position_m,elevation_m "
            f"(or position,elevation), found {lines[header_no - 1].strip()!r}"
        )

    xs: list[float] = []
    zs: list[float] = []
    for line_no in range(header_no + 1, len(lines) + 1):
        raw = lines[line_no - 1].strip()
        if not raw:
            continue
        cells = [c.strip() for c in raw.split(",")]
        if len(cells) != 2:
            raise CaseError(f"{name}: line {line_no}: expected 2 columns, found {len(cells)}")
        values = []
        for label, cell in zip(("position", "elevation"), cells):
            try:
                v = float(cell)
            except ValueError:
                raise CaseError(
                    f"{name}: line {line_no}: {label} {cell!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise CaseError(f"{name}: line {line_no}: {label} {cell!r} is not finite")
            values.append(v)
        if xs and values[0] <= xs[-1]:
            raise CaseError(
                f"{name}: line {line_no}: position not increasing "
                f"({values[0]:g} after {xs[-1]:g})"
            )
        xs.append(values[0])
        zs.append(values[1])
    if len(xs) < 2:
        raise CaseError(f"{name}: needs at least 2 data lines, found {len(xs)}")
    return Profile(x=np.array(xs), z=np.array(zs), period=None, name=name)


# --------------------------------------------------------------------------- surfaces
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
