"""A data logger's recording as the importers see it: named signals, each with its time base.

Every source format (:mod:`~monorail_exu.importers.mdf`, :mod:`~monorail_exu.importers.tdms`,
:mod:`~monorail_exu.importers.hdf5`, :mod:`~monorail_exu.importers.mat`,
:mod:`~monorail_exu.importers.csv_table`) opens its file as a :class:`Recording`:
the names of its signals, the values of one signal, the unit the file declares for
it, and its time in s. A format either stores the time of a signal itself (an MDF
channel group's master channel, TDMS and HDF5 waveform attributes) or keeps time
vectors beside the signals; then the time of a signal is the vector named ``time``
or ``t`` (case ignored; the last part of a ``group/name`` path) among its siblings
(the same group, or the whole file) with as many samples, or the one the import map
names.
"""
from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError

#: Names of a time vector kept beside the signals (case ignored), in order of preference.
TIME_NAMES = ("time", "t")

__all__ = ["Recording", "TIME_NAMES", "as_seconds"]


def as_seconds(t: np.ndarray) -> np.ndarray:
    """A time vector as float seconds; absolute time stamps (datetime64) from their first sample."""
    t = np.asarray(t)
    if np.issubdtype(t.dtype, np.datetime64):
        return (t - t[0]) / np.timedelta64(1, "ns") * 1e-9 if t.size else t.astype(np.float64)
    return np.asarray(t, dtype=np.float64)


class Recording:
    """Named signals of one source file, each with its time base.

    Subclasses implement :meth:`names`, :meth:`_values` and, where the format
    stores a signal's time itself, :meth:`_own_time`; :meth:`_siblings` and
    :meth:`unit` have defaults (the whole file; no declared unit).

    Parameters
    ----------
    path : Path
        The source file.
    kind : str
        Format as shown to the user, e.g. ``"MDF 4.10"``.
    """

    def __init__(self, path: Path, kind: str):
        self.path = Path(path)
        self.kind = kind
        self._cache: dict[str, np.ndarray] = {}

    # -- what a format provides -------------------------------------------------

    def names(self) -> list[str]:
        """Names of every signal in the file (what an import map's keys refer to)."""
        raise NotImplementedError

    def _values(self, name: str) -> np.ndarray:
        raise NotImplementedError

    def _own_time(self, name: str) -> np.ndarray | None:
        """Time in s the format stores for this signal itself, or None."""
        return None

    def _siblings(self, name: str) -> list[str]:
        """Signals that may hold this signal's time vector (default: all)."""
        return self.names()

    def unit(self, name: str) -> str | None:
        """Unit the file declares for a signal, if any (informative only)."""
        return None

    def has(self, name: str) -> bool:
        """True if the file holds a signal of this name."""
        return name in self.names()

    def close(self) -> None:
        """Release the file."""

    # -- shared ------------------------------------------------------------------

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def label(self) -> str:
        """The source file as named in messages."""
        return str(self.path)

    def require(self, name: str, where: str) -> None:
        """Refuse a name the file does not hold; ``where`` names the map key that asks for it."""
        if self.has(name):
            return
        names = self.names()
        hint = difflib.get_close_matches(name, names, n=1)
        if hint:
            also = f"did you mean {hint[0]!r}?"
        else:
            shown = ", ".join(repr(n) for n in names[:12]) + (", ..." if len(names) > 12 else "")
            also = f"it has: {shown}" if names else "it has no signals"
        raise MeasurementError(f"{self.label}: no channel {name!r} in this {self.kind} file ({where}; {also})")

    def values(self, name: str) -> np.ndarray:
        """Values of a signal as a 1-D float64 array."""
        if name not in self._cache:
            self._cache[name] = self._load(name)
        return self._cache[name]

    def _load(self, name: str) -> np.ndarray:
        x = np.asarray(self._values(name))
        if x.ndim != 1:
            squeezed = np.squeeze(x)
            if squeezed.ndim != 1:
                raise MeasurementError(
                    f"{self.label}: channel {name!r}: shape {x.shape}, a channel must be one vector of samples"
                )
            x = squeezed
        if not (np.issubdtype(x.dtype, np.number) or np.issubdtype(x.dtype, np.datetime64)):
            raise MeasurementError(f"{self.label}: channel {name!r}: not numeric (type {x.dtype})")
        return as_seconds(x) if np.issubdtype(x.dtype, np.datetime64) else np.asarray(x, dtype=np.float64)

    def time(self, name: str, time_name: str | None = None, where: str = "") -> np.ndarray:
        """Time of a signal in s.

        Parameters
        ----------
        name : str
            The signal.
        time_name : str, optional
            The signal holding its time (the import map's ``time`` key); default:
            the format's own time of the signal, else a sibling vector named
            ``time`` or ``t`` with as many samples.
        where : str
            The map key asking, for messages.
        """
        if time_name is not None:
            self.require(time_name, where)
            return self.values(time_name)
        own = self._own_time(name)
        if own is not None:
            return as_seconds(own)
        n = self.values(name).size
        by_name = {s.rsplit("/", 1)[-1].lower(): s for s in self._siblings(name) if s != name}
        for candidate in TIME_NAMES:
            sibling = by_name.get(candidate)
            if sibling is not None and self.values(sibling).size == n:
                return self.values(sibling)
        raise MeasurementError(
            f"{self.label}: channel {name!r}: no time base found (no vector named 'time' or 't' with {n} samples "
            f"beside it; name one with 'time:' in the map, {where})"
        )
