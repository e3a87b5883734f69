"""Wheel out-of-round (order 1, ``wheel_oor``) and polygon (order n >= 2, ``wheel_polygon``).

Case change: per driving tyre a harmonic ``order``, ``amplitude_mm``, ``phase`` (rad)
in ``wheels.out_of_round`` and a radius offset in ``wheels.radius_offset_mm``
(:func:`changes`).

Synthetic layout (:func:`layout`): the catalogue reports a bogie's runout as its
**in-phase equivalent** ``|sum_j e_j exp(i phi_j)| / n`` over the bogie's n driving
tyres. By default every affected tyre gets its own angular phase ``phi_j``, uniform in
[0, 2 pi) and independent of the others (also between the axles); ``in_phase`` sets
them all to 0. The phases are drawn first; then the per-tyre amplitude e (the same for
the affected tyres of one bogie) is chosen so that the bogie's in-phase equivalent is
exactly the requested value: ``e = requested * n / |sum_j exp(i phi_j)|``. If the
phases of a bogie nearly cancel (``|mean_j exp(i phi_j)| < 0.3`` over its affected
tyres), the phases are redrawn from the next stream so that e stays physical (at most
1 / 0.3 times the requested value for four affected tyres). With ``axle`` 1 or 2 only
that axle's two tyres carry the runout, n is still 4, so e is about twice the
requested value.

Fit: the rolling circumference is scanned within +-3 % of nominal on a 0.1 % grid (a
worn tyre rolls on a smaller one), first for both bogies, then bogie by bogie; at each
grid point the powers of the bogies' four tyre patterns and their front-rear cross
products by (iteratively reweighted) bounded least squares, see
:mod:`monorail_exu.diagnosis.expected.lines`. At the best circumference the complex pattern
amplitudes are fitted on the log residuals with every line a coherent sum (several
phase starts). The polygon's order is the one of 2-12 that fits best.

Physical ranges: a runout (eccentricity or polygon amplitude, the in-phase equivalent)
of at most the driving tyre's static deflection (29.6 mm on the reference car): a tyre
further out of round lifts off the beam once a revolution, is not in service, and is
beyond the linear model; a rolling circumference within +-3 % of the baseline's (the
scanned range: wear, load and inflation change the loaded radius by less); a polygon
order of 2-12 (shorter wavelengths than C / 12, 0.25 m, are smoothed out by the contact
patch, about 0.2 m long).
"""
from __future__ import annotations

import numpy as np
from scipy import optimize

from monorail_exu.config.case import Case
from monorail_exu.diagnosis.effects.base import REQUIRED, Effect, Parameter, PhysicalRange, number, positive
from monorail_exu.diagnosis.effects.fitting import Context, Fit, baseline_objective, objective
from monorail_exu.diagnosis.expected.bank import ModelBank
from monorail_exu.diagnosis.expected.kernels import line_kernel
from monorail_exu.diagnosis.expected.lines import (
    BOGIES,
    LINE_F_MAX_HZ,
    wheel_basis,
    wheel_line_psd,
    wheel_line_responses,
)
from monorail_exu.diagnosis.gap.metric import channel_mean_square_db
from monorail_exu.diagnosis.gap.nuisance import base_model
from monorail_exu.diagnosis.records.record import Record
from monorail_exu.errors import CaseError

#: Relative range and step of the rolling-circumference scan.
CIRCUMFERENCE_RANGE = 0.03
CIRCUMFERENCE_STEP = 0.001
#: Bogies get their own circumference only if they differ by more than this (relative)
#: and the objective drops by more than SEPARATE_GAIN (relative).
SEPARATE_MIN = 0.004
SEPARATE_GAIN = 0.03
#: Highest polygon order tried.
MAX_ORDER = 12
#: Smallest accepted |mean exp(i phi)| of a bogie's affected tyres before a redraw.
MIN_PHASE_COHERENCE = 0.3
#: Random stream of the tyre phases (``SeedSequence(seed, spawn_key=(2, k))``).
STREAM_PHASES = 2


def phase_rng(seed: int, draw: int) -> np.random.Generator:
    """The k-th draw of the tyre phases of a synthetic field test."""
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(STREAM_PHASES, int(draw))))


# --------------------------------------------------------------------------------------
# parameters and the case change
# --------------------------------------------------------------------------------------
def check(effect: str, p: dict) -> dict:
    """Validated wheel parameters (order, amplitude, bogie, axle, in_phase)."""
    if effect == "wheel_polygon":
        order = number(effect, "order", p["order"])
        if order != int(order) or order < 2:
            raise CaseError(f"--effect {effect}: --order must be an integer >= 2 (got {order:g})")
        p["order"] = int(order)
    positive(effect, p, "eccentricity_mm" if effect == "wheel_oor" else "amplitude_mm")
    if p["bogie"] not in ("front", "rear", "both"):
        raise CaseError(f"--effect {effect}: --bogie must be front, rear or both (got {p['bogie']!r})")
    axle = str(p["axle"]).strip()
    if axle not in ("all", "1", "2"):
        raise CaseError(f"--effect {effect}: --axle must be all, 1 or 2 (got {p['axle']!r})")
    p["axle"] = axle
    if not isinstance(p["in_phase"], (bool, np.bool_)):
        raise CaseError(f"--effect {effect}: --in-phase must be true or false (got {p['in_phase']!r})")
    p["in_phase"] = bool(p["in_phase"])
    return p


def changes(case: Case, runouts: list[dict], radius_offset_mm: dict | None = None) -> dict:
    """Dotted-key changes that put runouts and radius offsets on a case's driving tyres.

    Parameters
    ----------
    case : Case
        The case changed (its own out-of-round entries and offsets are kept).
    runouts : list of dict
        Per tyre ``{"tyres": name, "order": n, "amplitude_mm": e, "phase": phi}``
        (mm, rad), added to ``wheels.out_of_round``.
    radius_offset_mm : dict, optional
        Tyre name -> radius change, mm (negative: worn), added to the case's offsets.
    """
    out: dict = {}
    if runouts:
        existing = (case.to_dict().get("wheels") or {}).get("out_of_round") or []
        out["wheels.out_of_round"] = list(existing) + list(runouts)
    if radius_offset_mm:
        offsets = dict(case.wheels.radius_offset_mm)
        for name, dr in radius_offset_mm.items():
            offsets[name] = float(offsets.get(name, 0.0)) + float(dr)
        out["wheels.radius_offset_mm"] = offsets
    return out


def layout(effect: str, p: dict, names: list[str], seed: int) -> tuple[list[dict], dict]:
    """Per-tyre out-of-round entries (numeric phases) and the truth details.

    The phases are drawn first (stream ``(2, k)``), then the amplitude of each
    bogie's affected tyres is scaled so that its in-phase equivalent is exactly the
    requested value (see the module docstring).
    """
    target = p["eccentricity_mm"] if effect == "wheel_oor" else p["amplitude_mm"]
    order = 1 if effect == "wheel_oor" else p["order"]
    present = sorted({n.split("_")[1] for n in names}, key=["front", "rear"].index)
    bogies = present if p["bogie"] == "both" else [p["bogie"]]
    for b in bogies:
        if b not in present:
            raise CaseError(f"--effect {effect}: --bogie {b}: the vehicle has no {b} bogie")
    axles = ("1", "2") if p["axle"] == "all" else (p["axle"],)
    affected = {b: [n for n in names if n.startswith(f"driving_{b}_") and n.split("_")[2] in axles] for b in bogies}
    n_bogie = {b: sum(1 for n in names if n.startswith(f"driving_{b}_")) for b in bogies}
    draws = 0
    if p["in_phase"]:
        phases = {n: 0.0 for n in names}
    else:
        for k in range(1000):
            rng = phase_rng(seed, k)
            phases = {n: float(rng.uniform(0.0, 2 * np.pi)) for n in names}   # every tyre, fixed order
            draws = k + 1
            if all(abs(np.mean([np.exp(1j * phases[n]) for n in affected[b]])) >= MIN_PHASE_COHERENCE
                   for b in bogies):
                break
        else:  # pragma: no cover - probability ~0
            raise CaseError(f"--effect {effect}: no phase draw with |mean exp(i phi)| >= {MIN_PHASE_COHERENCE}")
    entries = []
    amplitude = {}
    for b in bogies:
        total = abs(sum(np.exp(1j * phases[n]) for n in affected[b]))
        amplitude[b] = float(target * n_bogie[b] / total)
        for n in affected[b]:
            entries.append({"tyres": n, "order": order, "amplitude_mm": amplitude[b], "phase": phases[n]})
    details = {"order": order, "axle": p["axle"], "in_phase": p["in_phase"], "phase_draws": draws,
               "tyres": {e["tyres"]: {"amplitude_mm": e["amplitude_mm"], "phase_rad": e["phase"]} for e in entries}}
    return entries, details


def truth(case: Case, p: dict, details: dict, driving: list[str]) -> dict:
    """What a diagnosis should report: the in-phase equivalent averaged over the
    affected bogies (of the case as simulated), and the bogie."""
    from monorail_exu.inputs.wheels import in_phase_equivalent
    from monorail_exu.model.from_case import case_harmonics

    harmonics = case_harmonics(case)
    eq = in_phase_equivalent(harmonics, driving, details["order"])
    bogies = ["front", "rear"] if p["bogie"] == "both" else [p["bogie"]]
    bogies = [b for b in bogies if any(n.startswith(f"driving_{b}_") for n in driving)]
    value = float(np.mean([eq[b] * 1e3 for b in bogies]))
    details["in_phase_equivalent_mm"] = {b: eq[b] * 1e3 for b in bogies}
    if "order" not in p:
        return {"eccentricity_mm": value, "bogie": p["bogie"]}
    return {"order": p["order"], "amplitude_mm": value, "bogie": p["bogie"]}


# --------------------------------------------------------------------------------------
# the fit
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


def _wheel_evaluate(ctx: Context, order: int, circumference: dict):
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
    for _f, h, *_ in parts:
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
        for (f, h, kern, base, _S, near), ls in zip(parts, lS):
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
    return fit_wheel_order(ctx, 1)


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
                   fit_objective=baseline_objective(ctx))
    return fit_wheel_order(ctx, best[0])


def fit_wheel_order(ctx: Context, order: int) -> Fit:
    """One out-of-round order fitted as the catalogue fits it (the fleet monitor's estimator).

    The rolling circumference scanned both bogies together and then bogie by bogie, the
    pattern powers by bounded least squares, the complex pattern amplitudes coherently
    (:func:`_scan_circumference`, :func:`_wheel_coherent`). ``order`` 1 is
    :func:`fit_wheel_oor`'s fit, ``order`` >= 2 a polygon of that order.

    Returns
    -------
    Fit
        ``detail["equivalent_mm"]``: each bogie's in-phase equivalent runout of that
        order, mm.
    """
    factors, P, J = _scan_circumference(ctx, order, refine_bogies=True)
    return _wheel_fit(ctx, "wheel_oor" if order == 1 else "wheel_polygon", order, factors, P, J)

def static_deflection_mm(case: Case, parameters: dict | None = None) -> tuple[float, float]:
    """``(0, static deflection)`` of the case's driving tyres under their static load, mm."""
    from monorail_exu.model.layout import tyre_layout

    return 0.0, 1e3 * min(t.static_deflection for t in tyre_layout(case.vehicle) if t.kind == "driving")


def circumference_range_m(case: Case, parameters: dict | None = None) -> tuple[float, float]:
    """The rolling circumference scanned by the fit: +-3 % of the baseline's, m."""
    from monorail_exu.model.layout import tyre_layout

    c = [2 * np.pi * t.rolling_radius for t in tyre_layout(case.vehicle) if t.kind == "driving"]
    return min(c) * (1 - CIRCUMFERENCE_RANGE), max(c) * (1 + CIRCUMFERENCE_RANGE)


_RUNOUT_WHY = ("a tyre further out of round than its static deflection lifts off the beam once a revolution: "
               "not in service, and beyond the linear model")
_CIRCUMFERENCE = PhysicalRange("rolling_circumference_m", circumference_range_m,
                               "wear, load and inflation change the loaded radius by less")
_BOGIE = Parameter("bogie", "both", "front, rear or both (default)")
_AXLE = Parameter("axle", "all", "all (default), 1 (leading) or 2")
_IN_PHASE = Parameter("in_phase", False, "all tyres in phase (default: a random phase per tyre)")

OOR = Effect(
    "wheel_oor",
    (Parameter("eccentricity_mm", 3.0, "in-phase equivalent eccentricity, mm (default 3)"), _BOGIE, _AXLE, _IN_PHASE),
    ("eccentricity_mm", "bogie"), fit_wheel_oor, check,
    ranges=(PhysicalRange("eccentricity_mm", static_deflection_mm, _RUNOUT_WHY), _CIRCUMFERENCE))
POLYGON = Effect(
    "wheel_polygon",
    (Parameter("order", REQUIRED, "harmonic order n >= 2 (required)"),
     Parameter("amplitude_mm", 0.5, "in-phase equivalent amplitude, mm (default 0.5)"), _BOGIE, _AXLE, _IN_PHASE),
    ("order", "amplitude_mm", "bogie"), fit_wheel_polygon, check,
    ranges=(PhysicalRange("amplitude_mm", static_deflection_mm, _RUNOUT_WHY),
            PhysicalRange("order", (2, MAX_ORDER), "shorter wavelengths than C / 12 (0.25 m) are smoothed out "
                          "by the tyre's contact patch"), _CIRCUMFERENCE))
