"""Measured track profiles: reading ``position_m,elevation_m`` CSV files."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from monorail_exu.errors import CaseError
from monorail_exu.inputs.profile import Profile

_HEADERS = (("position_m", "elevation_m"), ("position", "elevation"))


def read_profile_csv(path) -> Profile:
    """Read a measured irregularity profile.

    Parameters
    ----------
    path : str or Path
        Comma-separated file, header ``position_m,elevation_m`` (also accepted:
        ``position,elevation``, both in m), then one ``position,elevation``
        pair per line.  Positions strictly increasing, any spacing; blank lines
        are ignored; at least two data lines.

    Returns
    -------
    Profile
        Non-periodic profile (cubic spline through the points); elevations are
        used as given (no detrending, no ``scale``).

    Raises
    ------
    CaseError
        One line naming the file and the line, e.g.
        ``profile.csv: line 12: position not increasing (3.5 after 3.5)``.
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise CaseError(f"{name}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise CaseError(f"{name}: not a UTF-8 text file") from None

    lines = text.splitlines()
    header_no = next((i for i, s in enumerate(lines, 1) if s.strip()), None)
    if header_no is None:
        raise CaseError(f"{name}: empty file, expected header position_m,elevation_m")
    header = tuple(c.strip().lower() for c in lines[header_no - 1].split(","))
    if header not in _HEADERS:
        raise CaseError(
            f"{name}: line {header_no}: expected header position_m,elevation_m "
            f"(or position,elevation), found {lines[header_no - 1].strip()!r}"
        )

    xs: list[float] = []
    zs: list[float] = []
    for line_no in range(header_no + 1, len(lines) + 1):
        raw = lines[line_no - 1].strip()
        if not raw:
            continue
        cells = [c.strip() for c in raw.split(",")]
        if len(cells) != 2:
            raise CaseError(f"{name}: line {line_no}: expected 2 columns, found {len(cells)}")
        values = []
        for label, cell in zip(("position", "elevation"), cells):
            try:
                v = float(cell)
            except ValueError:
                raise CaseError(
                    f"{name}: line {line_no}: {label} {cell!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise CaseError(f"{name}: line {line_no}: {label} {cell!r} is not finite")
            values.append(v)
        if xs and values[0] <= xs[-1]:
            raise CaseError(
                f"{name}: line {line_no}: position not increasing "
                f"({values[0]:g} after {xs[-1]:g})"
            )
        xs.append(values[0])
        zs.append(values[1])
    if len(xs) < 2:
        raise CaseError(f"{name}: needs at least 2 data lines, found {len(xs)}")
    return Profile(x=np.array(xs), z=np.array(zs), period=None, name=name)


