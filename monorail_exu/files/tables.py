"""CSV tables: numeric columns and mixed rows, written atomically.

Two shapes of table:

- :func:`write_columns`: named numeric columns of equal length (time series,
  spectra), one :func:`numpy.savetxt` format per column or one for all;
- :func:`write_rows`: a list of records (dicts with the same keys), e.g. a table of
  a study; numbers are formatted with ``float_format``, a NaN or None is an empty
  cell.

Both write a header line of the column names, ``,`` between cells and ``\\n``
after every line, through :func:`~monorail_exu.files.atomic.atomic_write`.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from monorail_exu.files.atomic import atomic_write, atomic_write_text

__all__ = ["write_columns", "write_rows"]


def write_columns(path: str | os.PathLike, columns: Mapping[str, Sequence[float]],
                  fmt: str | Sequence[str] = "%.9g") -> Path:
    """Write named numeric columns of equal length as CSV.

    Parameters
    ----------
    path : path-like
        Target file.
    columns : mapping of str to array-like
        Column name -> values (in the mapping's order).
    fmt : str or sequence of str
        printf-style format of every column, or one per column.

    Returns
    -------
    Path
        The file written.
    """
    names = list(columns)
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in names])
    header = ",".join(names)

    def write(fh):
        fh.write(header + "\n")
        np.savetxt(fh, data, fmt=fmt, delimiter=",", newline="\n")

    return atomic_write(path, write)


def write_rows(path: str | os.PathLike, rows: Sequence[Mapping], float_format: str = "%.6g",
               columns: Sequence[str] | None = None) -> Path:
    """Write records as CSV; the columns are ``columns``, or the keys of the first record.

    Parameters
    ----------
    rows : sequence of mapping
        One record per line, every record with the columns' keys.
    float_format : str
        printf-style format of a float cell; NaN and None are empty cells, other
        values are written with ``str``.
    columns : sequence of str, optional
        The header (needed for no rows: a header alone is written).
    """
    columns = list(rows[0]) if columns is None else list(columns)
    lines = [",".join(columns)]
    lines += [",".join(_cell(r[c], float_format) for c in columns) for r in rows]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def _cell(value, float_format: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return float_format % value
    text = str(value)
    if any(ch in text for ch in ',"\n'):   # RFC 4180 quoting
        return '"' + text.replace('"', '""') + '"'
    return text
