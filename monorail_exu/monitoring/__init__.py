"""Fleet monitoring: every train's wheels watched from in-service recordings.

``monitor(fleet, out)`` (:mod:`.run`) reads every recording below a fleet folder
(``docs/monitoring.md``): per recording and car the order-1, -2 and -3 runout of each
bogie's driving tyres, by the diagnosis's own wheel fit (:mod:`.estimate`); per wheel
set (train, car, bogie) the history, a robust trend, a state and the date the alarm is
expected (:mod:`.wheelsets`), against thresholds derived from ride comfort
(:mod:`.thresholds`). The rooms: finding the recordings and their identity
(:mod:`.discover`), splitting a train's data set per car (:mod:`.cars`), the worker
function and its cache (:mod:`.work`), the outputs (:mod:`.output`, :mod:`.plots`,
:mod:`.report`), a synthetic fleet (:mod:`.synth_fleet`).
"""
from __future__ import annotations

__all__ = ["monitor", "MonitorResult", "synthesize_fleet"]


def __getattr__(name: str):
    if name in ("monitor", "MonitorResult"):
        from monorail_exu.monitoring import run

        return getattr(run, name)
    if name == "synthesize_fleet":
        from monorail_exu.monitoring.synth_fleet import synthesize_fleet

        return synthesize_fleet
    raise AttributeError(name)
