"""A run whose tyres are off the beam for most of the record says so (short run)."""
import json
import logging

from monorail_exu.config.case import load_case
from monorail_exu.simulation.run import LIFTOFF_WARNING_SHARE, run_case
from tests.conftest import CASES, short

DRIVING = {f"driving_{b}_{a}_{s}" for b in ("front", "rear") for a in (1, 2) for s in ("left", "right")}


def test_track_a_thousand_times_too_rough_is_flagged(tmp_path, caplog):
    case = load_case(CASES / "chongqing_oor.yaml", short({"track.scale": 1000.0}, run_in=1.0))
    out = tmp_path / "rough"
    with caplog.at_level(logging.WARNING, logger="monorail_exu"):
        result = run_case(case, out=out)
    [run] = result.runs
    assert DRIVING <= set(run.tyres_off_beam)
    warnings = [r for r in caplog.records if r.name == "monorail_exu.simulation.run" and r.levelno == logging.WARNING]
    assert len(warnings) == 1
    text = warnings[0].getMessage()
    assert text.startswith(f"{case.source}: 60 km/h: ") and "off the beam for more than 50 % of the record" in text
    entry = json.loads((out / "metrics.json").read_text())["runs"]["run_60kmh.csv"]
    assert entry["tyres_off_beam_warning"] is True
    share = entry["tyre_liftoff_share"]
    assert set(share) == set(entry["tyre_liftoff_s"])
    for tyre, seconds in entry["tyre_liftoff_s"].items():
        assert abs(share[tyre] - seconds / case.run.duration_s) < 1e-4
    assert all(share[t] > LIFTOFF_WARNING_SHARE for t in DRIVING)
    assert (out / "plots" / "run_60kmh_spectra.png").stat().st_size > 0
