"""``mx.diagnose``: the numbers of the command line's ``diagnosis.json`` on the same data set, every
effect tried as a DataFrame row, a summary in words without arrays, the report's figures with
labelled axes."""
from __future__ import annotations

import json

import pytest

import monorail_exu as mx
from monorail_exu.cli.main import main
from monorail_exu.diagnosis.synth import synthesize
from monorail_exu.errors import UsageError
from tests.figures import assert_axes_labelled


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("api_diagnose")
    made = synthesize("wheel_oor", {"eccentricity_mm": 1.0}, out=root / "data", speeds_kmh=(45, 65),
                      duration_s=15.0, seed=3)
    return made.measurement_folder, root


@pytest.fixture(scope="module")
def both(dataset):
    folder, root = dataset
    cli_out = root / "cli"
    assert main(["diagnose", str(folder), "--out", str(cli_out), "--no-confirm", "--quiet"]) == 0
    d = mx.diagnose(folder, confirm=False, out=root / "api")
    return d, json.loads((cli_out / "diagnosis.json").read_text()), root


def test_the_api_gives_the_command_lines_numbers(both):
    d, cli, root = both
    assert d.effect == cli["verdict"]["effect"] == "wheel_oor"
    assert d.parameters == cli["verdict"]["parameters"]
    assert d.parameters["eccentricity_mm"] == pytest.approx(1.0, abs=0.15)
    assert d.gap_before_db == pytest.approx(cli["shrinkage"]["before"], abs=1e-4)
    assert d.gap_after_db == pytest.approx(cli["shrinkage"]["after"], abs=1e-4)
    api = json.loads((root / "api" / "diagnosis.json").read_text())
    assert {k: v for k, v in api.items() if k not in ("dataset", "provenance")} == \
        {k: v for k, v in cli.items() if k not in ("dataset", "provenance")}
    assert d.out == root / "api" and (d.out / "report.html").is_file()


def test_every_effect_tried_is_a_row(both):
    d, cli, _ = both
    df = d.to_dataframe()
    assert list(df["effect"]) == [h["effect"] for h in cli["hypotheses"]]
    assert list(df["gap_after_db"]) == pytest.approx([h["gap_after"] for h in cli["hypotheses"]])
    assert df.loc[df["verdict"], "effect"].tolist() == ["wheel_oor"]
    row = df[df["effect"] == "wheel_oor"].iloc[0]
    assert row["parameter.eccentricity_mm"] == d.parameters["eccentricity_mm"]


def test_the_summary_is_words_and_the_figures_are_labelled(both):
    d, _, _ = both
    text = repr(d)
    assert text.startswith("DiagnosisResults(") and "verdict wheel_oor" in text and "hold-out gap" in text
    assert len(text) < 600 and "array" not in text
    assert "<li>verdict wheel_oor" in d._repr_html_()
    for fig in (d.plot_gap_map(), d.plot_spectra(0), d.plot_spectra(d.diagnosis.runs[-1].name)):
        assert_axes_labelled(fig)
    with pytest.raises(UsageError, match="no record 'nothing'"):
        d.plot_spectra("nothing")


def test_a_wrong_input_is_refused_in_one_line():
    with pytest.raises(UsageError, match="expected a data set folder or a Measurement, got int"):
        mx.diagnose(3)
