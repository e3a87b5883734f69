"""Analysis layer: spectra, Sperling index (GB 5599), comfort (EN 12299, ISO 2631-1),
running-safety indicators from tyre forces, plots.

Functions take plain arrays (acceleration in m/s^2, sampling rate ``fs`` in Hz), compute
and return arrays or numbers; plotting is separate (:mod:`.plots`).
"""
from monorail_exu.analysis.comfort import (
    WEIGHTINGS,
    apply_weighting,
    en12299_comfort_class,
    en12299_continuous_comfort,
    en12299_mean_comfort,
    iso2631_weighted_rms,
    weighting_analog,
    weighting_filter,
    weighting_magnitude,
)
from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.analysis.plots import plot_amplitude_spectrum, plot_psd, plot_sperling_weighting, plot_stft
from monorail_exu.analysis.running_safety import lowpass_forces, running_safety_metrics
from monorail_exu.analysis.spectra import (
    Spectrum,
    amplitude_spectrum,
    dominant_peak,
    order_spectrum,
    stft,
    wavelength,
    welch_psd,
    welch_segment_count,
)
from monorail_exu.analysis.sperling import (
    sperling_filter_magnitude,
    sperling_grade,
    sperling_index,
    sperling_line_share,
    sperling_weight_function,
    sperling_weighting,
)

__all__ = [
    "line_amplitude",
    "lowpass_forces",
    "running_safety_metrics",
    "Spectrum",
    "WEIGHTINGS",
    "amplitude_spectrum",
    "apply_weighting",
    "dominant_peak",
    "en12299_comfort_class",
    "en12299_continuous_comfort",
    "en12299_mean_comfort",
    "iso2631_weighted_rms",
    "order_spectrum",
    "plot_amplitude_spectrum",
    "plot_psd",
    "plot_sperling_weighting",
    "plot_stft",
    "sperling_filter_magnitude",
    "sperling_grade",
    "sperling_index",
    "sperling_line_share",
    "sperling_weight_function",
    "sperling_weighting",
    "stft",
    "wavelength",
    "weighting_analog",
    "weighting_filter",
    "weighting_magnitude",
    "welch_psd",
    "welch_segment_count",
]
