"""agents.results with the issue-17 metrics: the printed table's columns and digits, the summary's means and the
trajectory file's series, from hand-built runs (no env steps)."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from agents.metrics import METRIC_LABELS, SERIES, Trajectory, episode_metrics
from agents.results import TABLE_DIGITS, TABLE_METRICS, markdown_table, summarise, write
from agents.runner import ControllerRun, EpisodeResult
from agents.suite import load_suite


def _result(episode, load_peak: float) -> EpisodeResult:
    """A 4-step episode (dt 1 s) whose engine load peaks at ``load_peak``: overload integral load_peak - 1 (s)."""
    t = np.array([1.0, 2, 3, 4])
    load = np.array([0.9, 1.0, load_peak, 0.95])
    tr = Trajectory(time_s=t, cross_track_m=np.array([2.0, -2, 2, -2]), speed_through_water_m_s=np.full(4, 1.4),
                    shaft_torque_ratio=load - 0.1, thruster_power_ratio=np.zeros(4), rudder_rad=np.zeros(4),
                    reward=np.ones(4), cost=np.array([0.0, 0, 1, 0]), decision_s=np.full(4, 1e-3),
                    gear_cross_track_m=np.array([2.0, -2, 2, -2]), ship_cross_track_m=np.array([6.0, -6, 6, -6]),
                    trawl_speed_m_s=np.full(4, 1.6), engine_load_ratio=load,
                    overload_integral_s=np.cumsum(np.maximum(load - 1.0, 0.0)), thruster_power_kw=np.full(4, 250.0),
                    gear_north_m=t, gear_east_m=np.zeros(4), gear_along_m=t)
    metrics = episode_metrics(tr, speed_m_s=1.5, settle_s=0.0, dt_s=1.0, thruster_rated_w=1.2e6)
    return EpisodeResult(episode, metrics, tr, t + 500.0, np.zeros(4), t + 500.0)


@pytest.fixture(scope="module")
def hand_run():
    suite = load_suite("smoke")  # 2 cases (bf6/beam, bf8/beam) x 2 seeds; nothing is run
    run = ControllerRun("hand", "hand-built episodes")
    run.episodes = [_result(e, peak) for e, peak in zip(suite.episodes, (1.2, 1.3, 1.5, 1.1))]
    run.decision_s = [r.trajectory.decision_s for r in run.episodes]
    return suite, run


def test_summary_means_of_the_new_metrics(hand_run):
    suite, run = hand_run
    bf = {e.index: e.beaufort for e in suite.episodes}
    rows = {row["beaufort"]: row for row in summarise([run])}
    for label in rows:
        peaks = [p for i, p in enumerate((1.2, 1.3, 1.5, 1.1)) if str(bf[i]) == label]
        row = rows[label]
        assert row["overload_integral_s"] == pytest.approx(np.mean(peaks) - 1.0)
        assert row["peak_engine_load_ratio"] == pytest.approx(np.mean(peaks))
        assert row["rms_ship_cross_track_m"] == pytest.approx(6.0) and row["rms_cross_track_m"] == pytest.approx(2.0)
        assert row["rms_speed_error_m_s"] == pytest.approx(0.1) and row["rms_log_speed_error_m_s"] == pytest.approx(0.1)
        assert row["thruster_energy_MJ"] == pytest.approx(1.0)  # 4 x 250 kW x 1 s
        assert row["p99_engine_load_ratio_ci_low"] <= row["p99_engine_load_ratio"] <= row["p99_engine_load_ratio_ci_high"]


def test_table_columns_and_digits(hand_run):
    _, run = hand_run
    summary = summarise([run])
    table = markdown_table(summary, {"hand": {"act_errors": 0}})
    header = table.splitlines()[0]
    for name in ("rms_cross_track_m", "rms_ship_cross_track_m", "rms_speed_error_m_s", "success", "time_over_rated_s",
                 "overload_integral_s", "peak_engine_load_ratio", "p99_engine_load_ratio"):
        assert name in TABLE_METRICS and f"| {METRIC_LABELS[name]} |" in header, name
    for name in ("rms_cross_track_steady_m", "max_cross_track_m"):  # in the CSV/JSON only, for a readable table
        assert name not in TABLE_METRICS and name in summary[0]
    assert TABLE_METRICS[0] == "rms_cross_track_m" and set(TABLE_DIGITS) == set(TABLE_METRICS)
    assert TABLE_DIGITS["overload_integral_s"] == 3 and TABLE_DIGITS["p99_engine_load_ratio"] == 3
    cells = table.splitlines()[2].split(" | ")
    overload = cells[3 + TABLE_METRICS.index("overload_integral_s")]  # after "| controller", BF, n
    assert re.fullmatch(r"\d+\.\d{3} \[\d+\.\d{3}, \d+\.\d{3}\]", overload), overload
    assert overload.startswith(f"{summary[0]['overload_integral_s']:.3f} [")


def test_written_files_carry_the_new_series_and_metrics(hand_run, tmp_path):
    suite, run = hand_run
    result = write(tmp_path, suite, [run], {}, "test")
    series = np.load(tmp_path / "trajectories.npz")
    first = run.episodes[0]
    for name in SERIES:
        np.testing.assert_array_equal(series[f"hand/0/{name}"], getattr(first.trajectory, name))
    for name in ("north_m", "east_m", "along_m"):
        np.testing.assert_array_equal(series[f"hand/0/{name}"], getattr(first, name))
    episodes = json.loads((tmp_path / "episodes.json").read_text())
    assert [e["overload_integral_s"] for e in episodes] == pytest.approx([0.2, 0.3, 0.5, 0.1])
    header = (tmp_path / "summary.csv").read_text().splitlines()[0].split(",")
    assert {"rms_cross_track_steady_m", "max_cross_track_m", "rms_log_speed_error_m_s", "peak_torque_ratio",
            "overload_integral_s_ci_low"} <= set(header)
    assert result["table"] == (tmp_path / "table.md").read_text().rstrip("\n")
