"""The reproduction's bending-beam variant: run in the time domain only, and its README paragraph
written from the reproduction's own tables (here small tables made up for the purpose, so that
every number of the paragraph can be traced)."""
from __future__ import annotations

from monorail_exu.paper.readings import MODEL_VARIANTS, model_variants
from monorail_exu.paper.readme_readings import GUIDEWAY_VARIANT, _guideway_text
from monorail_exu.paper.settings import Reproduction, Settings
from monorail_exu.paper.verdicts import CONCLUSIONS


def test_the_linear_path_leaves_the_bending_beam_out():
    assert GUIDEWAY_VARIANT in [v.name for v in model_variants("time")]
    assert model_variants("time") == MODEL_VARIANTS
    linear = [v.name for v in model_variants("linear")]
    assert GUIDEWAY_VARIANT not in linear and len(linear) == len(MODEL_VARIANTS) - 1


def _rep(rows, verdicts):
    rep = Reproduction(Settings(quick=False))
    rep.tables["sensitivity"] = rows
    rep.tables["conclusions"] = [{"conclusion": CONCLUSIONS[k], "reading": "in_phase", "verdict": v,
                                  "evidence": ""} for k, v in (("3", "disagrees"), ("4", "disagrees"))]
    rep.facts["variant_verdicts"] = verdicts
    rep.facts["oor_frequency_hz"] = {40.0: 3.74, 70.0: 6.54}
    return rep


def test_the_paragraph_says_where_the_worst_speed_goes_and_which_verdicts_change():
    rows = [{"reading": "in_phase", "variant": GUIDEWAY_VARIANT, "speed_kmh": v, "carbody_front_z_amplitude": 1.0,
             "reference_amplitude": 1.0, "amplitude_change_pct": pct, "sperling_with_oor": w,
             "reference_sperling": w0}
            for v, pct, w, w0 in ((40.0, -10.0, 3.9, 3.5), (60.0, 20.0, 3.7, 4.4))]
    text = "\n".join(_guideway_text(_rep(rows, {f"in_phase+{GUIDEWAY_VARIANT}": {"3": "agrees", "4": "disagrees"}})))
    assert "first vertical bending mode 5.24 Hz" in text
    assert "the worst speed moves from 60 to 40 km/h" in text
    assert "3.50 → 3.90 at 40, 4.40 → 3.70 at 60 km/h" in text
    assert "-10 % at 40, +20 % at 60 km/h" in text
    assert f"{CONCLUSIONS['3']}: disagrees on the rigid beam, agrees on the bending one" in text
    assert f"{CONCLUSIONS['4']}: disagrees on the rigid beam, disagrees on the bending one" in text


def test_no_paragraph_without_the_variant():
    assert _guideway_text(_rep([], {})) == []
