"""The effect catalogue: each effect added to the baseline and fitted on the FIT records.

Every hypothesis returns a :class:`Fit`: its reported parameters, its nuisances (track
scale, noise floor), the case variant it needs (for effects that change the vehicle)
and the deterministic content it adds (lines, a transient). Its model spectrum of any
record (FIT or HOLD-OUT) follows from these alone, so the hold-out records judge it.

The fit objective is the mean over FIT records and channels of ``mean_k d_k^2`` (dB^2),
the gap metric before its variance correction.

Effects
-------
``none``
    The baseline with its nuisances.
``wheel_oor``, ``wheel_polygon``
    Out-of-round order 1 (eccentricity) or n >= 2 (polygon) on the driving tyres. The
    rolling circumference is scanned within +-3 % of nominal on a 0.1 % grid (a worn
    tyre rolls on a smaller one), first for both bogies, then bogie by bogie; at each
    grid point the powers of the bogies' four tyre patterns and their front-rear cross
    products by (iteratively reweighted) bounded least squares, see :mod:`.lines`.
    At the best circumference the complex pattern amplitudes are fitted on the log
    residuals with every line a coherent sum (several phase starts). The polygon's
    order is the one of 2-12 that fits best.
``beam_span``
    Span L on a 0.1 % logarithmic grid over 8-60 m, then refined; sag amplitude by
    weighted least squares.
``carbody_flexible_mode``
    The car body's first bending mode enabled in the linear model: frequency (5-20 Hz,
    0.5 Hz grid, then Nelder-Mead), damping ratio and modal mass, track scale refitted.
``parameter_mismatch``
    Each candidate parameter scaled by a factor in [0.3, 3] (a logarithmic grid, then
    Brent's method), track scale refitted; the best candidate.
``local_defect``
    A raised-cosine dip: time and depth by a matched filter on every FIT record
    (position pooled over the records), length from a short grid.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from monorail_exu.diagnosis.bank import ModelBank
from monorail_exu.diagnosis.gap import channel_mean_square_db, gap_db
from monorail_exu.diagnosis.lines import (
    BOGIES,
    LINE_F_MAX_HZ,
    bogie_circumference,
    span_basis,
    wheel_basis,
    wheel_line_psd,
    wheel_line_responses,
)
from monorail_exu.diagnosis.locate import Nuisance, base_model, fit_track_scale
from monorail_exu.diagnosis.records import Record
from monorail_exu.diagnosis.spectra import line_kernel
from monorail_exu.diagnosis.transient import matched_filter, transient_psd

log = logging.getLogger(__name__)

EFFECTS = ("none", "wheel_oor", "wheel_polygon", "beam_span", "carbody_flexible_mode",
           "parameter_mismatch", "local_defect")

#: Vehicle parameters of the parameter-mismatch hypothesis (dotted keys).
MISMATCH_CANDIDATES = ("car_body.mass", "bogie.mass", "air_spring.vertical_stiffness",
                       "air_spring.vertical_damping", "driving_tyre.vertical_stiffness",
                       "driving_tyre.vertical_damping")
MISMATCH_RANGE = (0.3, 3.0)
#: Relative range and step of the rolling-circumference scan.
CIRCUMFERENCE_RANGE = 0.03
CIRCUMFERENCE_STEP = 0.001
#: Bogies get their own circumference only if they differ by more than this (relative)
#: and the objective drops by more than SEPARATE_GAIN (relative).
SEPARATE_MIN = 0.004
SEPARATE_GAIN = 0.03
#: Span range, m, and relative step of its scan.
SPAN_RANGE_M = (8.0, 60.0)
SPAN_STEP = 0.001
#: Bending-mode frequency range, Hz.
BENDING_RANGE_HZ = (5.0, 20.0)
#: Defect lengths tried, m.
DEFECT_LENGTHS_M = (0.5, 1.0, 2.0, 4.0)
#: Highest polygon order tried.
MAX_ORDER = 12


@dataclass
class Context:
    """What the hypotheses share.

    Attributes
    ----------
    bank : ModelBank
    fit, holdout : list of Record
        The records each hypothesis is fitted on and judged on.
    scale_records : list of Record
        The records the track scale is fitted on (every run).
    nuisance : Nuisance
        The baseline's nuisances.
    exclusions : dict
        Per record name the bands left out of the track-scale fit.
    constant_hz : float or None
        Frequency of a speed-independent excess peak (a structural mode), if found.
    """

    bank: ModelBank
    fit: list[Record]
    holdout: list[Record]
    scale_records: list[Record]
    nuisance: Nuisance
    exclusions: dict
    constant_hz: float | None = None
    circumference: dict = field(default_factory=dict)


@dataclass
class Fit:
    """A fitted hypothesis.

    Attributes
    ----------
    effect : str
    parameters : dict
        Reported parameters (units in the key names).
    nuisance : Nuisance
    changes : dict or None
        Case variant (dotted-key changes of the baseline) the effect needs.
    extra : callable or None
        ``record -> (n_channels, n_band)``: deterministic content added to the PSD.
    detail : dict
        Internal fitted values (pattern powers, circumferences, ...).
    fit_objective : float
        Mean of d^2 over the FIT records, dB^2.
    """

    effect: str
    parameters: dict
    nuisance: Nuisance
    changes: dict | None = None
    extra: Callable | None = None
    detail: dict = field(default_factory=dict)
    fit_objective: float = math.nan

    def model(self, bank: ModelBank, record: Record) -> np.ndarray:
        """Model PSD of a record on the band bins, (n_channels, n_band), (m/s^2)^2/Hz."""
        out = base_model(bank, record, self.nuisance, self.changes)
        if self.extra is not None:
            out = out + self.extra(record)
        return out

    def gap(self, bank: ModelBank, records: list[Record]) -> float:
        """The gap metric of this model over records, dB."""
        return gap_db((r.band_psd, self.model(bank, r), r.n_segments) for r in records)


def objective(bank: ModelBank, records: list[Record], model_fn) -> float:
    """Mean over records and channels of ``mean_k d_k^2``, dB^2."""
    vals = [channel_mean_square_db(r.band_psd, model_fn(r)) for r in records]
    return float(np.mean(np.concatenate(vals))) if vals else 0.0


def _refit_scale(ctx: Context, changes, records=None) -> Nuisance:
    """Track scale refitted for a case variant (noise floor kept)."""
    recs = ctx.fit if records is None else records
    ts = fit_track_scale(ctx.bank, recs, ctx.nuisance.noise, ctx.nuisance.track_scale, ctx.exclusions, changes)
    return Nuisance(ts, ctx.nuisance.noise)


# --------------------------------------------------------------------------------------
# none
# --------------------------------------------------------------------------------------
def fit_none(ctx: Context) -> Fit:
    """The baseline with its nuisances."""
    fit = Fit("none", {}, ctx.nuisance)
    fit.fit_objective = objective(ctx.bank, ctx.fit, lambda r: fit.model(ctx.bank, r))
    return fit


# --------------------------------------------------------------------------------------
# wheel out-of-round and polygon
# --------------------------------------------------------------------------------------
def _weighted_bounded_ls(rows_A, rows_y, rows_base, rows_S, n_nonneg: int, iterations: int = 3) -> np.ndarray:
    """Amplitudes minimising relative residuals (iteratively reweighted); the first
    ``n_nonneg`` are >= 0 (powers), the others free (cross products, bounded by the
    Cauchy-Schwarz inequality afterwards)."""
    A = np.concatenate(rows_A)
    y = np.concatenate(rows_y)
    base = np.concatenate(rows_base)
    S = np.concatenate(rows_S)
    n = A.shape[1]
    norms = np.sqrt(np.sum(A * A, axis=0))
    # a pattern the sensors do not see (a bogie's warp) stays at zero
    use = norms > 1e-6 * max(float(norms.max()), 1e-300)
    P = np.zeros(n)
    if not use.any():
        return P
    An = A[:, use] / norms[use]
    lo = np.where(np.arange(n) < n_nonneg, 0.0, -np.inf)[use]
    w = 1.0 / np.maximum(S, base)
    for _ in range(iterations):
        sol = optimize.lsq_linear(An * w[:, None], y * w, bounds=(lo, np.inf), method="bvls").x
        P[:] = 0.0
        P[use] = sol / norms[use]
        P = _project_cross(P)
        w = 1.0 / np.maximum(base + A @ P, 1e-3 * base)
    return P


def _project_cross(P: np.ndarray) -> np.ndarray:
    """Clip each front-rear cross product to ``|c| <= sqrt(|E_f|^2 |E_r|^2)``."""
    if P.size < 16:
        return P
    P = P.copy()
    for p in range(4):
        bound = np.sqrt(max(P[p], 0.0) * max(P[4 + p], 0.0))
        c = complex(P[8 + p], P[12 + p])
        if abs(c) > bound:
            c = c / abs(c) * bound if abs(c) > 0 else 0.0
            P[8 + p], P[12 + p] = c.real, c.imag
    return P


class _WheelModel:
    """Lines of one out-of-round order: circumferences and complex pattern amplitudes."""

    def __init__(self, bank: ModelBank, order: int, circumference: dict, amplitudes: np.ndarray):
        self.bank, self.order, self.circumference = bank, order, dict(circumference)
        self.amplitudes = np.asarray(amplitudes, dtype=complex)

    def __call__(self, record: Record) -> np.ndarray:
        f, h = wheel_line_responses(self.bank, record, self.order, self.circumference)
        kern = line_kernel(record.grid.band_hz, f, record.grid)
        return wheel_line_psd(f, h, self.amplitudes, kern)


def _wheel_evaluate(ctx: Context, order: int, circumference: dict, bases_cache=None):
    """Pattern powers by bounded least squares and the objective on the FIT records."""
    rows_A, rows_y, rows_b, rows_S = [], [], [], []
    parts = []
    for r in ctx.fit:
        basis = wheel_basis(ctx.bank, r, order, circumference)          # (n_ch, n_band, 16)
        base = base_model(ctx.bank, r, ctx.nuisance)
        S = r.band_psd
        peak = basis[:, :, :8].max(axis=2)
        near = peak > 1e-4 * max(peak.max(), 1e-300)
        if near.any():
            rows_A.append(basis[near])
            rows_y.append(S[near] - base[near])
            rows_b.append(base[near])
            rows_S.append(S[near])
        parts.append((basis, base, S))
    if not rows_A:
        return np.zeros(16), objective(ctx.bank, ctx.fit, lambda r: base_model(ctx.bank, r, ctx.nuisance))
    P = _weighted_bounded_ls(rows_A, rows_y, rows_b, rows_S, 8)
    vals = [channel_mean_square_db(S, base + np.maximum(basis @ P, 0.0)) for basis, base, S in parts]
    return P, float(np.mean(np.concatenate(vals)))


#: Starts of the coherent amplitude fit (the first with the least-squares phases).
COHERENT_STARTS = 6


def _wheel_coherent(ctx: Context, order: int, circumference: dict, P0: np.ndarray):
    """Complex pattern amplitudes fitted on the log residuals ``d`` of the near-line bins.

    A line in a channel is the coherent sum ``A_c = sum_bp h_cbp E_bp`` of every tyre
    pattern of both bogies (their relative phases are fixed by the tyres' runouts).
    Parameters: ``|E_bp| >= 0`` and the phases relative to the strongest pattern; started
    from the least-squares powers ``P0`` with their front-rear phases and from
    :data:`COHERENT_STARTS` - 1 random phase sets (fixed seed), the best kept.

    Returns
    -------
    E : ndarray of complex, shape (8,)
    J : float
        Objective on the FIT records.
    """
    parts = []
    for r in ctx.fit:
        f, h = wheel_line_responses(ctx.bank, r, order, circumference)
        kern = line_kernel(r.grid.band_hz, f, r.grid)
        base = base_model(ctx.bank, r, ctx.nuisance)
        peak = np.abs(kern).max(axis=1)
        near = peak > 1e-4 * max(peak.max(), 1e-300)
        parts.append((f, h, kern, base, r.band_psd, near))
    amp0 = np.sqrt(np.maximum(P0[:8], 0.0))
    if not any(p[5].any() for p in parts) or amp0.max() <= 0:
        E = amp0.astype(complex)
        return E, _coherent_objective(parts, E)
    # patterns no sensor sees (a bogie's warp) stay at zero
    vis = np.zeros(8)
    for f, h, *_ in parts:
        vis += np.concatenate([np.abs(h[0]).max(axis=0), np.abs(h[1]).max(axis=0)])
    visible = vis > 1e-6 * vis.max()
    ref = int(np.argmax(amp0 * visible))
    scale = float(amp0[ref])
    free = [k for k in range(8) if k != ref]

    def amplitudes(x):
        phase = np.zeros(8)
        phase[free] = x[8:]
        return x[:8] * scale * visible * np.exp(1j * phase)

    lS = [np.log(np.maximum(S[:, near], 1e-300)) for *_, S, near in parts]

    def resid(x):
        E = amplitudes(x)
        out = []
        for (f, h, kern, base, S, near), ls in zip(parts, lS):
            m = base[:, near] + wheel_line_psd(f, h, E, kern[near])
            out.append((ls - np.log(np.maximum(m, 1e-300))).ravel())
        return np.concatenate(out)

    theta = np.zeros(8)
    if P0.size >= 16:
        theta[4:8] = -np.angle(P0[8:12] + 1j * P0[12:16])      # rear relative to front
    theta -= theta[ref]
    rng = np.random.default_rng(12345)
    starts = [theta[free]] + [rng.uniform(-np.pi, np.pi, 7) for _ in range(COHERENT_STARTS - 1)]
    lo = np.concatenate([np.zeros(8), np.full(7, -np.inf)])
    best = None
    for th in starts:
        x0 = np.concatenate([amp0 / scale, th])
        try:
            res = optimize.least_squares(resid, x0, bounds=(lo, np.inf), method="trf", max_nfev=200)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if best is None or res.cost < best.cost:
            best = res
    E = amplitudes(best.x) if best is not None else amp0.astype(complex)
    return E, _coherent_objective(parts, E)


def _coherent_objective(parts, E) -> float:
    vals = [channel_mean_square_db(S, base + wheel_line_psd(f, h, E, kern)) for f, h, kern, base, S, _ in parts]
    return float(np.mean(np.concatenate(vals)))


def _circ(ctx: Context, cf: float, cr: float) -> dict:
    return {"front": ctx.circumference["front"] * cf, "rear": ctx.circumference["rear"] * cr}


def _scan_circumference(ctx: Context, order: int, refine_bogies: bool):
    """Best (factors, powers, objective) over the circumference grid.

    First one circumference for both bogies (their lines coincide and add coherently in
    the car body), refined in fifths of the step; with ``refine_bogies`` then each bogie
    on its own (a worn tyre set), kept only if the two differ by more than
    :data:`SEPARATE_MIN` and the objective drops by more than :data:`SEPARATE_GAIN`.
    """
    grid = 1.0 + np.arange(-CIRCUMFERENCE_RANGE, CIRCUMFERENCE_RANGE + 1e-12, CIRCUMFERENCE_STEP)
    fine = np.arange(-CIRCUMFERENCE_STEP, CIRCUMFERENCE_STEP + 1e-12, CIRCUMFERENCE_STEP / 5)

    def clip(c):
        return float(np.clip(c, 1 - CIRCUMFERENCE_RANGE, 1 + CIRCUMFERENCE_RANGE))

    best = None
    for c in grid:
        P, J = _wheel_evaluate(ctx, order, _circ(ctx, c, c))
        if best is None or J < best[2]:
            best = ((c, c), P, J)
    c0 = best[0][0]
    for dc in fine:
        c = clip(c0 + dc)
        P, J = _wheel_evaluate(ctx, order, _circ(ctx, c, c))
        if J < best[2] - 1e-12:
            best = ((c, c), P, J)
    if not refine_bogies:
        return best
    common = best
    sep = best
    for _ in range(2):
        for k in range(2):
            for c in grid:
                fac = list(sep[0])
                fac[k] = c
                P, J = _wheel_evaluate(ctx, order, _circ(ctx, *fac))
                if J < sep[2] - 1e-12:
                    sep = (tuple(fac), P, J)
    for k in range(2):
        for dc in fine:
            fac = list(sep[0])
            fac[k] = clip(fac[k] + dc)
            P, J = _wheel_evaluate(ctx, order, _circ(ctx, *fac))
            if J < sep[2] - 1e-12:
                sep = (tuple(fac), P, J)
    if abs(sep[0][0] - sep[0][1]) > SEPARATE_MIN and sep[2] < (1 - SEPARATE_GAIN) * common[2]:
        return sep
    return common


def runout_summary(amplitudes: np.ndarray, circumference: dict) -> dict:
    """In-phase equivalent runout per bogie (mm), the affected bogie(s), their value.

    ``bogie`` is ``both`` when the smaller bogie's equivalent is at least half the
    larger one's, else the bogie with the larger one; ``value_mm`` the mean over the
    affected bogies.
    """
    eq = {b: 1e3 * float(abs(amplitudes[4 * k])) for k, b in enumerate(BOGIES)}
    big = max(eq.values())
    small = min(eq.values())
    if big <= 0:
        bogie, value = "both", 0.0
    elif small >= 0.5 * big:
        bogie, value = "both", 0.5 * (eq["front"] + eq["rear"])
    else:
        bogie = max(eq, key=eq.get)
        value = eq[bogie]
    affected = BOGIES if bogie == "both" else (bogie,)
    circ = float(np.mean([circumference[b] for b in affected]))
    return {"equivalent_mm": eq, "bogie": bogie, "value_mm": value, "circumference_m": circ}


def _wheel_fit(ctx: Context, effect: str, order: int, factors, P, J) -> Fit:
    circ = _circ(ctx, *factors)
    E, J = _wheel_coherent(ctx, order, circ, P)
    s = runout_summary(E, circ)
    if effect == "wheel_oor":
        params = {"eccentricity_mm": round(s["value_mm"], 4), "bogie": s["bogie"]}
    else:
        params = {"order": int(order), "amplitude_mm": round(s["value_mm"], 4), "bogie": s["bogie"]}
    params["rolling_circumference_m"] = round(s["circumference_m"], 5)
    detail = {"order": order, "circumference_m": circ,
              "amplitudes_m": [[float(e.real), float(e.imag)] for e in E],
              "equivalent_mm": s["equivalent_mm"],
              "patterns_mm": {f"{b}_{p}": 1e3 * float(abs(E[4 * k + i]))
                              for k, b in enumerate(BOGIES) for i, p in enumerate(("bounce", "pitch", "roll", "warp"))}}
    return Fit(effect, params, ctx.nuisance, None, _WheelModel(ctx.bank, order, circ, E), detail, J)


def fit_wheel_oor(ctx: Context) -> Fit:
    """Order-1 out-of-round: pattern powers per bogie and rolling circumferences."""
    factors, P, J = _scan_circumference(ctx, 1, refine_bogies=True)
    return _wheel_fit(ctx, "wheel_oor", 1, factors, P, J)


def fit_wheel_polygon(ctx: Context) -> Fit:
    """Polygon order n >= 2: the best order, then circumferences and pattern powers."""
    v_min = min(r.speed for r in ctx.fit)
    c_nom = min(ctx.circumference.values()) * (1 - CIRCUMFERENCE_RANGE)
    best = None
    for n in range(2, MAX_ORDER + 1):
        if n * v_min / c_nom > LINE_F_MAX_HZ:
            break
        res = _scan_circumference(ctx, n, refine_bogies=False)
        if best is None or res[2] < best[1][2]:
            best = (n, res)
    if best is None:
        return Fit("wheel_polygon", {"order": 2, "amplitude_mm": 0.0, "bogie": "both"}, ctx.nuisance,
                   fit_objective=fit_none(ctx).fit_objective)
    n = best[0]
    factors, P, J = _scan_circumference(ctx, n, refine_bogies=True)
    return _wheel_fit(ctx, "wheel_polygon", n, factors, P, J)


# --------------------------------------------------------------------------------------
# beam span
# --------------------------------------------------------------------------------------
class _SpanModel:
    def __init__(self, bank: ModelBank, span_m: float, amplitude_m: float):
        self.bank, self.span_m, self.amplitude_m = bank, span_m, amplitude_m

    def __call__(self, record: Record) -> np.ndarray:
        return self.amplitude_m ** 2 * span_basis(self.bank, record, self.span_m)


def _span_evaluate(ctx: Context, span_m: float, bases=None):
    parts = []
    num = den = 0.0
    for r in ctx.fit:
        b = span_basis(ctx.bank, r, span_m)
        base = base_model(ctx.bank, r, ctx.nuisance)
        S = r.band_psd
        parts.append((b, base, S))
    a2 = 0.0
    for it in range(3):
        num = den = 0.0
        for b, base, S in parts:
            w = 1.0 / (np.maximum(S, base) if it == 0 else base + a2 * b)
            num += float(np.sum(w * w * b * (S - base)))
            den += float(np.sum(w * w * b * b))
        a2 = max(0.0, num / den) if den > 0 else 0.0
    vals = [channel_mean_square_db(S, base + a2 * b) for b, base, S in parts]
    return a2, float(np.mean(np.concatenate(vals)))


def fit_beam_span(ctx: Context) -> Fit:
    """Span on a logarithmic grid, refined; sag amplitude by weighted least squares."""
    spans = np.exp(np.arange(np.log(SPAN_RANGE_M[0]), np.log(SPAN_RANGE_M[1]) + 1e-12, SPAN_STEP))
    scores = np.array([_span_evaluate(ctx, L)[1] for L in spans])
    i = int(np.argmin(scores))
    L0 = spans[i]
    res = optimize.minimize_scalar(lambda L: _span_evaluate(ctx, L)[1], bounds=(L0 * (1 - 2 * SPAN_STEP),
                                   L0 * (1 + 2 * SPAN_STEP)), method="bounded", options={"xatol": 1e-4 * L0})
    L = float(res.x) if res.fun < scores[i] else float(L0)
    a2, J = _span_evaluate(ctx, L)
    A = math.sqrt(a2)
    return Fit("beam_span", {"span_m": round(L, 4), "amplitude_mm": round(1e3 * A, 4)}, ctx.nuisance, None,
               _SpanModel(ctx.bank, L, A), {"span_m": L, "amplitude_m": A}, J)


# --------------------------------------------------------------------------------------
# car-body flexible mode
# --------------------------------------------------------------------------------------
def bending_changes(frequency_hz: float, damping_ratio: float, modal_mass: float | None) -> dict:
    """Case changes that enable the car body's first bending mode (the whole
    ``car_body.bending`` section is replaced: a vehicle file need not carry
    ``modal_mass``)."""
    section = {"enabled": True, "frequency_hz": float(frequency_hz), "damping_ratio": float(damping_ratio)}
    if modal_mass is not None:
        section["modal_mass"] = float(modal_mass)
    return {"overrides.car_body.bending": section}


def _variant_objective(ctx: Context, changes) -> tuple[float, Nuisance]:
    nuis = _refit_scale(ctx, changes)
    J = objective(ctx.bank, ctx.fit, lambda r: base_model(ctx.bank, r, nuis, changes))
    return J, nuis


def fit_flexible_mode(ctx: Context) -> Fit:
    """Bending frequency, damping ratio and modal mass, track scale refitted."""
    from monorail_exu.model.bending import modal_mass as default_modal_mass

    v = ctx.bank.base_case.vehicle
    m0 = v.car_body.bending.modal_mass or default_modal_mass(v.car_body.mass, v.car_body.length)
    z0 = 0.02
    grid = np.arange(BENDING_RANGE_HZ[0], BENDING_RANGE_HZ[1] + 1e-9, 0.5)
    if ctx.constant_hz is not None and BENDING_RANGE_HZ[0] <= ctx.constant_hz <= BENDING_RANGE_HZ[1]:
        grid = np.unique(np.concatenate([grid, [ctx.constant_hz]]))
    scores = [(_variant_objective(ctx, bending_changes(f, z0, m0))[0], f) for f in grid]
    J0, f0 = min(scores)

    def unpack(x):
        f = float(np.clip(x[0], *BENDING_RANGE_HZ))
        z = float(np.clip(math.exp(x[1]), 0.002, 0.3))
        m = float(np.clip(math.exp(x[2]), 0.05 * m0, 20 * m0))
        return f, z, m

    def fun(x):
        return _variant_objective(ctx, bending_changes(*unpack(x)))[0]

    x0 = np.array([f0, math.log(z0), math.log(m0)])
    res = optimize.minimize(fun, x0, method="Nelder-Mead",
                            options={"xatol": 1e-3, "fatol": 1e-4, "maxfev": 150,
                                     "initial_simplex": [x0, x0 + [0.25, 0, 0], x0 + [0, 0.7, 0], x0 + [0, 0, 0.7]]})
    f, z, m = unpack(res.x if res.fun < J0 else x0)
    changes = bending_changes(f, z, m)
    J, nuis = _variant_objective(ctx, changes)
    nuis = _refit_scale(ctx, changes, ctx.scale_records)
    params = {"frequency_hz": round(f, 4), "damping_ratio": round(z, 5), "modal_mass_kg": round(m, 1)}
    return Fit("carbody_flexible_mode", params, nuis, changes, None, {"frequency_hz": f}, J)


# --------------------------------------------------------------------------------------
# parameter mismatch
# --------------------------------------------------------------------------------------
def _fit_factor(ctx: Context, parameter: str):
    key = f"scale.{parameter}"
    lo, hi = math.log(MISMATCH_RANGE[0]), math.log(MISMATCH_RANGE[1])
    grid = np.linspace(lo, hi, 13)
    cache = {}

    def fun(x):
        x = float(np.clip(x, lo, hi))
        if x not in cache:
            cache[x] = _variant_objective(ctx, {key: math.exp(x)})[0]
        return cache[x]

    vals = [fun(x) for x in grid]
    i = int(np.argmin(vals))
    a, b = grid[max(0, i - 1)], grid[min(len(grid) - 1, i + 1)]
    res = optimize.minimize_scalar(fun, bounds=(a, b), method="bounded", options={"xatol": 2e-3})
    x = float(res.x) if res.fun <= vals[i] else float(grid[i])
    return math.exp(x), fun(x)


def fit_parameter_mismatch(ctx: Context) -> Fit:
    """The candidate parameter and factor that fit the FIT records best."""
    results = []
    for p in MISMATCH_CANDIDATES:
        factor, J = _fit_factor(ctx, p)
        results.append((J, p, factor))
        log.debug("parameter_mismatch %s: factor %.3f, objective %.3f", p, factor, J)
    J, p, factor = min(results)
    changes = {f"scale.{p}": factor}
    nuis = _refit_scale(ctx, changes, ctx.scale_records)
    return Fit("parameter_mismatch", {"parameter": p, "factor": round(factor, 4)}, nuis, changes, None,
               {"candidates": {q: {"factor": f, "objective": j} for j, q, f in results}}, J)


# --------------------------------------------------------------------------------------
# local defect
# --------------------------------------------------------------------------------------
class _DefectModel:
    def __init__(self, bank: ModelBank, position_m: float, depth_m: float, length_m: float):
        self.bank, self.position_m, self.depth_m, self.length_m = bank, position_m, depth_m, length_m
        self._cache = {}

    def __call__(self, record: Record) -> np.ndarray:
        if record.name not in self._cache:
            self._cache[record.name] = transient_psd(self.bank, record, self.position_m, self.depth_m,
                                                     self.length_m)
        return self._cache[record.name]


def _random_psd_fn(ctx: Context, record: Record):
    """``f -> (n_ch, n_f)``: the baseline's random part (track and noise) at any frequency,
    interpolated from the band bins (flat beyond them)."""
    model = base_model(ctx.bank, record, ctx.nuisance)
    fb = record.grid.band_hz

    def fn(f):
        return np.array([np.interp(f, fb, m) for m in model])

    return fn


def fit_local_defect(ctx: Context) -> Fit:
    """Position, depth and length of a dip by a matched filter on the FIT records."""
    best = None
    for length in DEFECT_LENGTHS_M:
        curves = []
        for r in ctx.fit:
            t_c, corr, energy = matched_filter(ctx.bank, r, length, _random_psd_fn(ctx, r))
            reach = 6.5 / r.speed                       # front/rear tyres ahead/behind the centre
            inside = (t_c > -reach) & (t_c < r.duration_s + reach)
            order = np.argsort(t_c[inside])
            p = r.position_origin_m + r.speed * t_c[inside][order]
            curves.append((p, corr[inside][order], energy))
        # pooled log-likelihood over the union of positions
        cand = np.concatenate([c[0][np.argsort(-np.abs(c[1]))[:200]] for c in curves])
        for p in cand:
            num = den = 0.0
            for pr, cr, en in curves:
                if pr[0] <= p <= pr[-1]:
                    num += float(np.interp(p, pr, cr))
                    den += en
            if den <= 0:
                continue
            ll = num * num / den
            if best is None or ll > best[0]:
                best = (ll, length, float(p), num / den)
    if best is None:
        return Fit("local_defect", {"position_m": 0.0, "depth_mm": 0.0, "length_m": 1.0}, ctx.nuisance,
                   fit_objective=fit_none(ctx).fit_objective)
    _, length, p, depth = best
    model = _DefectModel(ctx.bank, p, depth, length)
    J = objective(ctx.bank, ctx.fit, lambda r: base_model(ctx.bank, r, ctx.nuisance) + model(r))
    params = {"position_m": round(p, 3), "depth_mm": round(1e3 * depth, 4), "length_m": float(length)}
    return Fit("local_defect", params, ctx.nuisance, None, model,
               {"position_m": p, "depth_m": depth, "length_m": length}, J)


FITTERS = {
    "none": fit_none,
    "wheel_oor": fit_wheel_oor,
    "wheel_polygon": fit_wheel_polygon,
    "beam_span": fit_beam_span,
    "carbody_flexible_mode": fit_flexible_mode,
    "parameter_mismatch": fit_parameter_mismatch,
    "local_defect": fit_local_defect,
}


def baseline_circumference(bank: ModelBank, speed_kmh: float) -> dict:
    """Rolling circumference per bogie of the baseline, m."""
    system = bank.system(None, speed_kmh)
    return {b: bogie_circumference(system, b) for b in BOGIES}
