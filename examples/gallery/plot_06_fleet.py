"""
# Fleet monitoring: which wheels are going out of round

A synthetic fleet of two trains, one instrumented car each, recorded on two days eight weeks
apart at varying speed (20 s records, the shortest the wheel fit takes): train T01's front
bogie wears from 0.3 mm at 0.6 mm a month, train T02 is round. `mx.monitor` estimates every recording's runout with the
diagnosis's wheel fit and judges each wheel set against the ride-comfort thresholds (GB 5599:
where the car body's vertical Sperling index reaches 2.5 and 2.75); here lower ones, 0.5 and
0.9 mm, so that the short fleet crosses one. Both folders are temporary ones.
"""
import tempfile
from pathlib import Path

import monorail_exu as mx
from monorail_exu.monitoring.plots import plot_car

root = Path(tempfile.mkdtemp())
truth = mx.synthesize_fleet(root / "fleet", trains=(
    {"train": "T01", "car": 1, "wear": {"front": (0.3, 0.6)}},
    {"train": "T02", "car": 1, "wear": {}}), days=(0, 56), profiles=("ramp:40-60", "wander:55"),
    duration_s=20.0)
result = mx.monitor(root / "fleet", root / "out", watch_mm=0.5, alarm_mm=0.9, workers=1)
print(result)
print(result.to_dataframe())

# %%
# Train T01's car: each bogie's order-1 runout over time, its trend and the thresholds.
wheels = [w for w in result.wheels if w["train"] == "T01"]
fig = plot_car(wheels, result.thresholds, "T01, car 1")
