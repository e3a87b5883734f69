"""The picket-fence bias of GB 5599's spectral Sperling index at the out-of-round line,
and W from 20 s segments beside the 5 s segments of Table 2 and Fig. 12.

GB 5599 sums W_i^10 over the DFT lines f_i = i / T of each rectangular segment of
length T. A pure line that falls between two DFT lines spreads over several of them
and, since W_i grows as A_i^0.3, the sum loses up to about 6 % of W at half a bin
(the Dirichlet kernel's scalloping). Where v / C falls relative to the bins differs
per speed: the 5 s bins (0.2 Hz) hold the 60 km/h line almost exactly (v / C = 5.60 Hz),
while the 40, 50 and 70 km/h lines lie a third of a bin or more from the nearest DFT line
and lose 4-5 % of W, which favours 60 km/h in Table 2 and Fig. 12.
"""
from __future__ import annotations

import numpy as np

from monorail_exu.analysis.sperling import sperling_index
from monorail_exu.simulation.metrics import oor_frequency_hz

#: The segment lengths compared, s: GB/T 5599-2019's 5 s and GB 5599-85's 20 s.
SEGMENTS_S = (5.0, 20.0)


def pure_line_bias(frequency_hz: float, segment_s: float, fs: float = 200.0) -> float:
    """Relative change of W of a unit sinusoid at ``frequency_hz`` against the same sinusoid
    on the nearest DFT line of a ``segment_s`` segment (negative: W is lost).

    Computed with :func:`~monorail_exu.analysis.sperling.sperling_index` itself on one
    segment of each sinusoid (no closed form is assumed).
    """
    t = np.arange(int(round(segment_s * fs))) / fs
    on_bin = round(frequency_hz * segment_s) / segment_s

    def w(f):
        return float(sperling_index(np.sin(2 * np.pi * f * t), fs, segment_s=segment_s))

    return w(frequency_hz) / w(on_bin) - 1.0


def segment_table(field_test: dict, oor: dict, duration_s: float) -> list[dict]:
    """W of the vertical front floor from 5 s and from 20 s segments (or the whole record,
    if shorter), for the synthetic field test (Table 2) and the 6 mm simulation (Fig. 12),
    with the pure-line bias at v / C of each segment length."""
    rows = []
    long_s = min(SEGMENTS_S[1], duration_s)
    for v in sorted(oor):
        c = oor[v].rolling_circumference_m
        f0 = oor_frequency_hz(v, c)
        for source, r in (("synthetic field test", field_test[v]), ("simulation, 6 mm", oor[v].response)):
            x = r["carbody_front_z"]
            rows.append({"speed_kmh": v, "source": source, "oor_frequency_hz": round(f0, 4),
                         "sperling_5s": round(float(sperling_index(x, r.sample_rate_hz, segment_s=5.0)), 3),
                         "long_segment_s": long_s,
                         "sperling_long": round(float(sperling_index(x, r.sample_rate_hz, segment_s=long_s)), 3),
                         "line_bias_5s_pct": round(100 * pure_line_bias(f0, 5.0, r.sample_rate_hz), 2),
                         "line_bias_long_pct": round(100 * pure_line_bias(f0, long_s, r.sample_rate_hz), 2)})
    return rows
