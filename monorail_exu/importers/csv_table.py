"""Delimited text recordings (CSV) with their own column names, units, separator and decimal mark.

The first line that does not start with ``#`` is the header. The separator is the one
of ``;``, tab and ``,`` that splits the header and the first data line into the same,
largest number of fields; with ``;`` or tab as separator a ``,`` inside a number is
its decimal mark (``9,81``). A unit may follow a column name in brackets
(``AccZ_Front [g]``, ``AccZ_Front (g)``): the map may name the column with or without
it. A second line whose cells are all non-numeric is a row of units. The time of
every column is the column named ``time`` or ``t`` (unit ignored), or the one the
import map names.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from monorail_exu.errors import MeasurementError
from monorail_exu.importers.recording import Recording

__all__ = ["CsvRecording"]

_SEPARATORS = (";", "\t", ",")
_UNIT_SUFFIX = re.compile(r"^(.*?)\s*[\[(]([^\])]*)[\])]\s*$")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_DECIMAL_COMMA = re.compile(r"[+-]?\d*,\d+(?:[eE][+-]?\d+)?")


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("cp1252", errors="replace")   # the usual code page of loggers' exports


def _split(line: str, sep: str) -> list[str]:
    return [c.strip().strip('"').strip() for c in line.split(sep)]


class CsvRecording(Recording):
    """A delimited text file (``.csv``, ``.txt``, ``.tsv``, ``.dat``)."""

    def __init__(self, path: Path):
        super().__init__(path, "CSV")
        text = _decode(path.read_bytes()).replace("\r\n", "\n").replace("\r", "\n")
        lines = text.split("\n")
        first = next((i for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")), None)
        if first is None:
            raise MeasurementError(f"{path}: no header line (the file is empty or holds comments only)")
        data_start = first + 1
        probe = lines[data_start] if data_start < len(lines) else ""
        head = lines[first]
        self.separator = max(_SEPARATORS, key=lambda s: (0 < head.count(s) == probe.count(s), head.count(s)))
        if lines[first].count(self.separator) == 0:
            raise MeasurementError(f"{path}: line {first + 1}: one column only (no ';', tab or ',' separator)")
        header = _split(lines[first], self.separator)
        units: list[str | None] = [None] * len(header)
        for j, cell in enumerate(header):
            m = _UNIT_SUFFIX.match(cell)
            if m and m.group(1):
                header[j], units[j] = m.group(1), m.group(2).strip() or None
        cells = _split(probe, self.separator)
        if probe.strip() and all(c and not self._is_number(c) for c in cells):
            units = [u if u else (c or None) for u, c in zip(units, cells)]
            data_start += 1
        self._header, self._units = header, units
        self._rows = [(i, line) for i, line in enumerate(lines[data_start:], data_start)
                      if line.strip() and not line.lstrip().startswith("#")]
        sample = [c for _, line in self._rows[:50] for c in _split(line, self.separator)]
        self.decimal = "," if self.separator != "," and any(_DECIMAL_COMMA.fullmatch(c) for c in sample) else "."
        self._column: dict[str, int] = {}
        for j, name in enumerate(header):
            if name in self._column:
                raise MeasurementError(f"{path}: line {first + 1}: column {name!r} appears twice")
            self._column[name] = j
        self._full = {cell: self._column[name] for cell, name in zip(_split(lines[first], self.separator), header)}
        self._table: list[list[str]] | None = None

    def _is_number(self, cell: str) -> bool:
        return bool(_NUMBER.fullmatch(cell) or _DECIMAL_COMMA.fullmatch(cell)) or cell.lower() in ("nan", "inf")

    def names(self) -> list[str]:
        return list(self._column)

    def has(self, name: str) -> bool:
        return name in self._column or name in self._full

    def _index(self, name: str) -> int:
        return self._column[name] if name in self._column else self._full[name]

    def _values(self, name: str) -> np.ndarray:
        j = self._index(name)
        if self._table is None:
            self._table = [_split(line, self.separator) for _, line in self._rows]
        out = np.empty(len(self._rows))
        for k, ((i, _), fields) in enumerate(zip(self._rows, self._table)):
            if len(fields) != len(self._header):
                raise MeasurementError(
                    f"{self.label}: line {i + 1}: {len(fields)} fields, the header has {len(self._header)}"
                )
            cell = fields[j]
            text = cell.replace(",", ".") if self.decimal == "," else cell
            if not _NUMBER.fullmatch(text):
                what = "empty cell" if not cell else f"not a number: {cell!r}"
                raise MeasurementError(f"{self.label}: line {i + 1}, column {name!r}: {what}")
            out[k] = float(text)
        return out

    def unit(self, name: str) -> str | None:
        return self._units[self._index(name)]
