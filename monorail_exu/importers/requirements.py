"""The optional libraries of the source formats: one clear line when one is missing."""
from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from monorail_exu.errors import UsageError

#: Optional extra of the package that installs the loggers' libraries.
EXTRA = "loggers"
#: Distribution (pip) name of each optional library, by import name.
DISTRIBUTIONS = {"asammdf": "asammdf", "nptdms": "npTDMS", "h5py": "h5py"}

__all__ = ["EXTRA", "need"]


def need(module: str, kind: str, path: Path) -> ModuleType:
    """Import an optional library, or refuse with the extra to install.

    Raises
    ------
    UsageError
        The library is not installed.
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        raise UsageError(
            f"{path}: reading {kind} files needs the Python package {DISTRIBUTIONS.get(module, module)}; "
            f"install it with: pip install 'monorail-exu[{EXTRA}]'"
        ) from None
