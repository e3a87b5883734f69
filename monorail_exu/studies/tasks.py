"""Task keys and the task cache (``<out>/tasks/``).

Tasks are keyed by the content of what they compute (:func:`task_key`); each
finished task is stored at once in ``<out>/tasks/<key>.json`` (a failed one in
``<key>.error.json``), and a rerun computes only what is missing: a study can be
interrupted, extended or changed and run again. The key covers the resolved case,
the mode and the package version, not the code itself: after changing the model's
code without a version bump, use a new results folder.
"""
from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

from monorail_exu import __version__
from monorail_exu.config.case import Case
from monorail_exu.files.atomic import atomic_write_text, output_error
from monorail_exu.files.plain import json_text

log = logging.getLogger(__name__)

#: Sections of the resolved case left out of the task key: labels, output switches,
#: and ``scale`` / ``overrides``, whose whole effect is in ``resolved_vehicle``.
KEY_EXCLUDED = ("name", "description", "output", "scale", "overrides")
#: Keys of the resolved case left out of the task key while they hold None (absent), as paths
#: (``*``: every entry of a list): a case without ``track.guideway``, ``train`` or a wheel
#: defect's ``car`` computes bit for bit what it did before the key existed, so the tasks
#: cached before it stay valid.
KEY_EXCLUDED_WHEN_ABSENT = (("track", "guideway"), ("train",), ("wheels", "out_of_round", "*", "car"))
#: Sections of the resolved vehicle that act only where the case sets a key, left out of the
#: task key while it is absent: (case key, vehicle section).
VEHICLE_SECTIONS_OF = (("train", "coupler"),)


def task_key(resolved_case: dict, speed_kmh: float, mode: str, profile_sha256: str | None = None) -> str:
    """Content key of a task: what it computes, and with which version of the package.

    sha256 of the JSON (``sort_keys=True``) of the resolved case with
    ``run.speeds_kmh`` set to ``[speed]``, the mode and ``monorail_exu.__version__``.
    The sections of :data:`KEY_EXCLUDED` are left out (``scale`` and ``overrides``
    act only through ``resolved_vehicle``, which is kept), so that e.g. a scale
    factor of 1.0 shares the base case's task, and so are the keys of
    :data:`KEY_EXCLUDED_WHEN_ABSENT` while they are None and the vehicle sections of
    :data:`VEHICLE_SECTIONS_OF` while their case key is. A measured profile
    (``track.profile_csv``) enters by the digest of its content.

    Parameters
    ----------
    resolved_case : dict
        :meth:`Case.resolved` of the variant.
    speed_kmh : float
    mode : str
    profile_sha256 : str, optional

    Returns
    -------
    str
        64 hex digits.
    """
    data = {k: v for k, v in resolved_case.items() if k not in KEY_EXCLUDED}
    for case_key, section in VEHICLE_SECTIONS_OF:
        vehicle = data.get("resolved_vehicle")
        if data.get(case_key) is None and isinstance(vehicle, dict) and section in vehicle:
            data["resolved_vehicle"] = {k: v for k, v in vehicle.items() if k != section}
    for path in KEY_EXCLUDED_WHEN_ABSENT:
        data = _without_absent(data, path)
    data["run"] = dict(data.get("run", {}), speeds_kmh=[float(speed_kmh)])
    payload = {"case": data, "mode": mode, "version": __version__}
    if profile_sha256:
        payload["profile_sha256"] = profile_sha256
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode("utf-8")).hexdigest()


def _without_absent(node, path: tuple):
    """``node`` (a resolved case's dict or list) with the key at ``path`` left out where it is None;
    copied along the path only, the rest shared."""
    head, rest = path[0], path[1:]
    if head == "*":
        return [_without_absent(x, rest) for x in node] if isinstance(node, list) else node
    if not isinstance(node, dict) or head not in node:
        return node
    if not rest:
        return {k: v for k, v in node.items() if k != head} if node[head] is None else node
    return {**node, head: _without_absent(node[head], rest)}


def profile_digest(case: Case) -> str | None:
    """sha256 of the measured profile file of a case (``track.profile_csv``), if any."""
    path = case.profile_path
    if path is None or not path.exists():
        return None
    return hashlib.sha256(path.read_bytes()).hexdigest()



class TaskStore:
    """The task cache, ``<out>/tasks/``: one JSON file per finished task.

    ``<key>.json`` holds a task that succeeded (its ``metrics``), ``<key>.error.json``
    one that failed (its ``error`` and ``traceback``; computed again on the next run).
    """

    def __init__(self, folder: Path):
        self.folder = folder
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise output_error(folder, exc) from None

    def path(self, key: str, error: bool = False) -> Path:
        return self.folder / (f"{key}.error.json" if error else f"{key}.json")

    def load(self, key: str) -> dict | None:
        """The record of a finished task, or None (missing, unreadable or incomplete)."""
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            record = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            log.warning("%s: unreadable task record, computing it again", p)
            return None
        if not isinstance(record, dict) or not isinstance(record.get("metrics"), dict):
            log.warning("%s: incomplete task record, computing it again", p)
            return None
        return record

    def save(self, key: str, record: dict, error: bool = False) -> None:
        """Store a task's record (atomically); a success removes an earlier failure."""
        atomic_write_text(self.path(key, error), json_text(record, indent=1) + "\n")
        if not error:
            try:
                self.path(key, error=True).unlink()
            except FileNotFoundError:
                pass

