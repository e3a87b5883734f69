"""Beam span (``beam_span``): a periodic sag of the track beam between piers.

Case change: ``track.beam_span`` with the span ``span_m`` (the fundamental wavelength;
its harmonics k v / span belong to it) and the mid-span sag ``amplitude_mm``.

Fit: span L on a 0.1 % logarithmic grid over 8-60 m, then refined; sag amplitude by
weighted least squares.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from monorail_exu.config.case import Case
from monorail_exu.diagnosis.bank import ModelBank
from monorail_exu.diagnosis.effects.base import Effect, Parameter, positive
from monorail_exu.diagnosis.fitting import Context, Fit
from monorail_exu.diagnosis.gap import channel_mean_square_db
from monorail_exu.diagnosis.lines import span_basis
from monorail_exu.diagnosis.locate import base_model
from monorail_exu.diagnosis.records import Record

#: Span range, m, and relative step of its scan.
SPAN_RANGE_M = (8.0, 60.0)
SPAN_STEP = 0.001


def check(effect: str, p: dict) -> dict:
    """Validated span and sag (both > 0)."""
    positive(effect, p, "span_m")
    positive(effect, p, "amplitude_mm")
    return p


def changes(case: Case, span_m: float, amplitude_mm: float) -> dict:
    """Dotted-key changes that put a beam span of ``span_m`` (m) with mid-span sag
    ``amplitude_mm`` (mm) under a case's track (any span the case has is replaced)."""
    return {"track.beam_span": {"span_m": float(span_m), "amplitude_mm": float(amplitude_mm)}}


class _SpanModel:
    def __init__(self, bank: ModelBank, span_m: float, amplitude_m: float):
        self.bank, self.span_m, self.amplitude_m = bank, span_m, amplitude_m

    def __call__(self, record: Record) -> np.ndarray:
        return self.amplitude_m ** 2 * span_basis(self.bank, record, self.span_m)


def _span_evaluate(ctx: Context, span_m: float):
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


EFFECT = Effect(
    "beam_span",
    (Parameter("span_m", 22.0, "distance between piers, m (default 22)"),
     Parameter("amplitude_mm", 2.0, "mid-span sag, mm (default 2)")),
    ("span_m",), fit_beam_span, check)
