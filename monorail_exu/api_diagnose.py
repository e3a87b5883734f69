"""The notebook entry of the diagnosis: ``mx.diagnose`` and its result object.

>>> import monorail_exu as mx
>>> d = mx.diagnose("results/paper/field_test", out="results/field_test_diagnosis")
>>> d                       # the verdict, its parameters and the hold-out gap, no arrays
>>> d.to_dataframe()        # every effect tried: its parameters, hold-out gap and score
>>> d.to_dict()             # the content of diagnosis.json
>>> d.plot_gap_map()        # matplotlib figures, as in the report

The command line's ``diagnose`` computes the same :class:`~monorail_exu.diagnosis.result.Diagnosis`
and writes the same files.
"""
from __future__ import annotations

import html
import os
from pathlib import Path
from typing import Any

from monorail_exu.errors import UsageError


def diagnose(data, baseline=None, *, effects=None, confirm: bool = True, out: str | os.PathLike | None = None,
             force: bool = False, report: bool = True, progress: bool = False) -> DiagnosisResults:
    """Diagnose a measured data set: which unmodelled effect explains its gap to the model.

    Parameters
    ----------
    data : str, os.PathLike or Measurement
        A data set's folder (``format: monorail-measurement/1``) or a measurement read with
        :func:`monorail_exu.files.measurement.read_measurement`.
    baseline : Case, str, os.PathLike or None
        The baseline model (default: the manifest's vehicle over the modified FRA class-6 track
        at the data set's speeds), as :func:`monorail_exu.diagnosis.diagnose`.
    effects : sequence of str, optional
        Effects of the catalogue to try (default all).
    confirm : bool
        Check the verdict's deterministic part in the time domain (a few simulations).
    out : path, optional
        Write ``diagnosis.json``, ``spectra/`` and the report (Markdown and HTML) there; by
        default nothing is written.
    force : bool
        Replace a non-empty ``out``.
    report : bool
        With ``out``: also the report and its figures.
    progress : bool
        A progress bar of the stages on a terminal.

    Returns
    -------
    DiagnosisResults
    """
    from monorail_exu.diagnosis import diagnose as _diagnose
    from monorail_exu.diagnosis import write_diagnosis
    from monorail_exu.diagnosis.effects import EFFECTS
    from monorail_exu.files.measurement import Measurement, read_measurement

    if isinstance(data, str | os.PathLike):
        dataset = str(data)
        data = read_measurement(data)
    elif isinstance(data, Measurement):
        dataset = None
    else:
        raise UsageError(f"diagnose: expected a data set folder or a Measurement, got {type(data).__name__}")
    result = _diagnose(data, baseline, effects=EFFECTS if effects is None else tuple(effects), confirm=confirm,
                       dataset=dataset, progress=progress)
    written = None
    if out is not None:
        written = write_diagnosis(result, out, force=force, report=report)
    return DiagnosisResults(result, written)


class DiagnosisResults:
    """A diagnosis: its verdict, tables and figures (from :func:`diagnose`).

    Attributes
    ----------
    diagnosis : Diagnosis
        The full result (every record, fit and spectrum).
    effect : str
        The verdict's effect (``none``, ``unexplained`` or one of the catalogue; ``a+b`` for two).
    parameters : dict
        The verdict's fitted parameters, as ``diagnosis.json`` reports them (units in the names).
    gap_before_db, gap_after_db : float
        The hold-out gap to the baseline and to the verdict's model, dB.
    out : Path or None
        The folder written, if any.
    """

    def __init__(self, diagnosis, out: Path | None = None):
        self.diagnosis = diagnosis
        self.out = None if out is None else Path(out)
        self._doc = diagnosis.to_dict()
        verdict = self._doc["verdict"]
        self.effect = verdict["effect"]
        self.parameters = dict(verdict.get("parameters") or {})
        self.gap_before_db = float(diagnosis.before)
        self.gap_after_db = float(diagnosis.after)

    @property
    def ratio(self) -> float:
        """The hold-out gap after over before (below 0.5: the verdict explains the gap)."""
        return self.diagnosis.ratio

    def to_dict(self) -> dict:
        """The content of ``diagnosis.json`` (without its provenance record)."""
        return self._doc

    def to_dataframe(self):
        """Every effect tried, one row each: ``effect``, ``gap_after_db``, ``score``, ``in_sample``,
        ``reason`` (why it is not the verdict, empty where it can be) and one column per fitted
        parameter (``parameter.<name>``, units in the names), ordered as ``diagnosis.json``'s
        ``hypotheses``; the verdict's row has ``verdict`` True. Needs pandas."""
        from monorail_exu.frames import optional_import

        rows = []
        for h in self._doc["hypotheses"]:
            row: dict[str, Any] = {"effect": h["effect"], "gap_after_db": h["gap_after"], "score": h["score"],
                                   "in_sample": bool(h.get("in_sample", False)), "reason": h.get("reason", ""),
                                   "verdict": h["effect"] == self.effect}
            row.update({f"parameter.{k}": v for k, v in (h.get("parameters") or {}).items()})
            rows.append(row)
        return optional_import("pandas").DataFrame(rows)

    def plot_gap_map(self):
        """The gap map: measured over model per channel and frequency band (a Figure)."""
        from monorail_exu.diagnosis.report.figures import figure_gap_map

        return figure_gap_map(self.diagnosis)

    def plot_peaks_vs_speed(self):
        """The excess peaks' frequencies against speed, with the lines of constant wavelength (a Figure)."""
        from monorail_exu.diagnosis.report.figures import figure_peaks_vs_speed

        return figure_peaks_vs_speed(self.diagnosis)

    def plot_spectra(self, record: int | str = 0):
        """A record's measured spectra against the baseline's and the verdict's (a Figure).

        Parameters
        ----------
        record : int or str
            The record's index in ``diagnosis.runs`` or its name (``run_60kmh.csv``).
        """
        from monorail_exu.diagnosis.report.figures import figure_spectra

        runs = self.diagnosis.runs
        if isinstance(record, str):
            found = [r for r in runs if r.name == record]
            if not found:
                raise UsageError(f"plot_spectra: no record {record!r} (records: {', '.join(r.name for r in runs)})")
            return figure_spectra(self.diagnosis, found[0])
        return figure_spectra(self.diagnosis, runs[record])

    def summary_lines(self) -> list[str]:
        """The verdict in words: the effect, its parameters, the hold-out gap, and what to check."""
        from monorail_exu.diagnosis.report.summary import check_text

        params = ", ".join(f"{k} {v}" for k, v in self.parameters.items())
        lines = [f"verdict {self.effect}" + (f" ({params})" if params else ""),
                 f"hold-out gap {self.gap_before_db:.2f} -> {self.gap_after_db:.2f} dB (ratio {self.ratio:.2f})"]
        check = check_text(self.effect, self.parameters)
        if check:
            lines.append(check)
        return lines

    def __repr__(self) -> str:
        head = f"DiagnosisResults(dataset={self._doc.get('dataset')!r}, records={len(self.diagnosis.runs)}"
        head += f", out={str(self.out)!r})" if self.out is not None else ")"
        return "\n".join([head] + [f"  {line}" for line in self.summary_lines()])

    def _repr_html_(self) -> str:
        items = "".join(f"<li>{html.escape(line)}</li>" for line in self.summary_lines())
        return (f"<div><b>DiagnosisResults</b> data set <code>{html.escape(str(self._doc.get('dataset')))}</code>"
                f"<ul>{items}</ul></div>")
