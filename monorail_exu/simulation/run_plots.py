"""Figures of a run for reports (compute in analysis/, draw here)."""
from __future__ import annotations

from matplotlib.figure import Figure

from monorail_exu.analysis.spectra import amplitude_spectrum
from monorail_exu.response import Response


def plot_run_spectra(response: Response, fmax_hz: float = 25.0) -> Figure:
    """Vertical amplitude spectra of the car-body and bogie channels of one run.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels (car body, bogie), amplitude in m/s^2 against frequency in Hz.
    """
    fig = Figure(figsize=(8, 6), constrained_layout=True)
    axes = fig.subplots(2, 1, sharex=True)
    fs = response.sample_rate_hz
    for ax, body in zip(axes, ("carbody", "bogie")):
        for place in ("front", "centre", "rear"):
            name = f"{body}_{place}_z"
            if name in response.channels:
                f, a = amplitude_spectrum(response.channels[name], fs, window="hann")
                keep = f <= fmax_hz
                ax.plot(f[keep], a[keep], lw=0.9, label=name)
        ax.set_ylabel("amplitude [m/s²]")
        ax.set_title(f"{body.replace('carbody', 'car body')} vertical, {response.speed_kmh:g} km/h")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("frequency [Hz]")
    return fig
