"""What a run reports beyond its channels: tyres off the beam, and its spectra plot."""
import numpy as np
import pytest

from monorail_exu.config.case import load_case
from monorail_exu.response import Response
from monorail_exu.simulation.run import LIFTOFF_WARNING_SHARE, RunResult, case_metrics
from monorail_exu.simulation.run_plots import plot_run_spectra
from tests.conftest import CASES

FS = 200.0
SPEED_KMH = 60.0
C = 2.9745   # m


def response(seconds=10.0, metadata=None) -> Response:
    t = np.arange(int(seconds * FS)) / FS
    f0 = SPEED_KMH / 3.6 / C
    rng = np.random.default_rng(3)
    channels = {}
    for name in ("carbody_front_z", "carbody_rear_z", "bogie_front_z", "bogie_rear_z",
                 "carbody_front_y", "carbody_front_x"):
        channels[name] = 0.3 * np.sin(2 * np.pi * f0 * t) + 0.01 * rng.standard_normal(t.size)
    return Response(t, channels, SPEED_KMH, "simulation", "run_60kmh.csv", dict(metadata or {}))


def run_result(liftoff_s: dict) -> RunResult:
    return RunResult(response(), {"time": np.zeros(1)}, liftoff_s, C, 1.0, 13.5)


# --------------------------------------------------------------------------- lift-off
def test_liftoff_share_is_seconds_over_the_record():
    r = run_result({"driving_front_1_left": 6.0, "guide_front_1_left": 2.5})
    assert r.liftoff_share == pytest.approx({"driving_front_1_left": 0.6, "guide_front_1_left": 0.25})
    assert r.tyres_off_beam == ["driving_front_1_left"]


def test_flagged_beyond_half_the_record():
    assert LIFTOFF_WARNING_SHARE == 0.5
    assert run_result({"driving_front_1_left": 4.99}).tyres_off_beam == []
    assert run_result({"driving_front_1_left": 5.01}).tyres_off_beam == ["driving_front_1_left"]


@pytest.mark.parametrize("liftoff, flagged", [({}, False), ({"driving_rear_2_right": 1.0}, False),
                                              ({"driving_rear_2_right": 9.0}, True)])
def test_metrics_json_carries_the_flag_and_the_shares(liftoff, flagged):
    run = run_result(liftoff)
    entry = case_metrics(load_case(CASES / "chongqing_oor.yaml"), [run])["runs"]["run_60kmh.csv"]
    assert entry["tyres_off_beam_warning"] is flagged
    assert entry["tyre_liftoff_s"] == liftoff
    assert entry["tyre_liftoff_share"] == {k: pytest.approx(v / 10.0) for k, v in liftoff.items()}


# --------------------------------------------------------------------------- spectra plot
def marked_lines(ax) -> dict:
    return {line.get_gid(): line.get_xdata()[0] for line in ax.get_lines() if (line.get_gid() or "").startswith("oor_")}


def test_spectra_on_log_axes_with_the_out_of_round_lines():
    fig = plot_run_spectra(response(), rolling_circumference_m=C)
    axes = fig.get_axes()
    assert len(axes) == 2
    f0 = SPEED_KMH / 3.6 / C
    for ax in axes:
        assert ax.get_yscale() == "log"
        lines = marked_lines(ax)
        assert set(lines) == {"oor_1", "oor_2", "oor_3"}
        for n in (1, 2, 3):
            assert lines[f"oor_{n}"] == pytest.approx(n * f0, rel=1e-12)
        labels = [t.get_text() for t in ax.texts]
        for n in (1, 2, 3):
            assert any(s.strip().startswith(f"{n}× v/C") and f"{n * f0:.2f} Hz" in s for s in labels)
        low, high = ax.get_ylim()
        assert high / low == pytest.approx(3e4)   # four decades below the peak, a factor 3 above


def test_circumference_from_the_run_metadata_and_lines_beyond_the_axis_left_out():
    fig = plot_run_spectra(response(metadata={"rolling_circumference_m": 1.5}), fmax_hz=25.0)
    f0 = SPEED_KMH / 3.6 / 1.5   # 11.1 Hz: 2x at 22.2 Hz shown, 3x at 33.3 Hz beyond 25 Hz
    lines = marked_lines(fig.get_axes()[0])
    assert lines == {"oor_1": pytest.approx(f0), "oor_2": pytest.approx(2 * f0)}


def test_no_circumference_no_lines():
    fig = plot_run_spectra(response())
    assert all(not marked_lines(ax) for ax in fig.get_axes())
    assert all(ax.get_yscale() == "log" for ax in fig.get_axes())
