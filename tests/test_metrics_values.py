"""agents.metrics against hand calculations: the issue-17 metrics (the gear's track is the task, the trawl speed, the
engine load with the shaft generator's share, the overload integral, the thruster's energy from its power)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from agents.metrics import METRIC_NAMES, METRICS, SERIES, Trajectory, episode_metrics

V_TRAWL = 1.5  # m/s


def _episode(**changes) -> Trajectory:
    """A 4-step episode at dt 2 s (t = 2, 4, 6, 8 s) whose metrics are worked out by hand in the tests below."""
    values = dict(
        time_s=np.array([2.0, 4, 6, 8]),
        cross_track_m=np.array([3.0, 4, 0, -3]),  # the task's: the gear's
        gear_cross_track_m=np.array([3.0, 4, 0, -3]),
        ship_cross_track_m=np.array([30.0, -40, 20, 10]),
        speed_through_water_m_s=np.array([1.5, 1.2, 1.5, 1.8]),  # the surge log u_w
        trawl_speed_m_s=np.array([1.9, 1.7, 1.4, 1.6]),
        shaft_torque_ratio=np.array([0.8, 1.0, 0.9, 1.1]),  # the propeller's Q_prop / Q_rated
        engine_load_ratio=np.array([0.9, 1.2, 1.0, 1.5]),  # L = (Q_prop + Q_PTO) / Q_rated
        # the env's integral of max(L - 1, 0) dt so far: 0, 0.2 x 2, + 0, + 0.5 x 2
        overload_integral_s=np.array([0.0, 0.4, 0.4, 1.4]),
        cost=np.array([0.0, 2.0, 0.0, 2.0]),  # s with L > 1 in each step
        thruster_power_kw=np.array([0.0, 600, 1200, 300]),
        thruster_power_ratio=np.ones(4),  # deliberately not P / P_rated: the energy must come from the power
        rudder_rad=np.zeros(4), reward=np.ones(4), decision_s=np.full(4, 1e-3))
    values.update(changes)
    return Trajectory(**values)


def _metrics(tr: Trajectory, settle_s: float = 4.0) -> dict[str, float]:
    return episode_metrics(tr, speed_m_s=V_TRAWL, settle_s=settle_s, dt_s=2.0, thruster_rated_w=1.2e6, steady_s=6.0)


def test_cross_track_metrics_of_the_task_and_of_the_ship():
    m = _metrics(_episode())
    # window t >= 4 s: task (gear) e = 4, 0, -3 -> mean square 25 / 3; max 4
    assert m["rms_cross_track_m"] == pytest.approx(math.sqrt(25.0 / 3.0))
    assert m["max_cross_track_m"] == pytest.approx(4.0)
    # steady window t >= 6 s: e = 0, -3 -> mean square 9 / 2
    assert m["rms_cross_track_steady_m"] == pytest.approx(math.sqrt(4.5))
    # the ship in the same window: -40, 20, 10 -> (1600 + 400 + 100) / 3 = 700
    assert m["rms_ship_cross_track_m"] == pytest.approx(math.sqrt(700.0))


def test_trawl_speed_error_and_log_speed_error():
    m = _metrics(_episode())
    # trawl speed in the window 1.7, 1.4, 1.6 against 1.5: 0.2, -0.1, 0.1 -> (0.04 + 0.01 + 0.01) / 3 = 0.02
    assert m["rms_speed_error_m_s"] == pytest.approx(math.sqrt(0.02))
    # surge log 1.2, 1.5, 1.8: -0.3, 0, 0.3 -> 0.18 / 3 = 0.06
    assert m["rms_log_speed_error_m_s"] == pytest.approx(math.sqrt(0.06))


def test_overload_by_time_integral_peak_and_p99():
    m = _metrics(_episode())
    assert m["time_over_rated_s"] == pytest.approx(4.0) and m["cost"] == pytest.approx(4.0)
    assert m["over_rated_fraction"] == pytest.approx(4.0 / 8.0)
    assert m["overload_integral_s"] == pytest.approx(1.4)  # the last sample, as the env integrated it
    assert m["peak_engine_load_ratio"] == pytest.approx(1.5)
    # numpy's linear percentile: sorted 0.9, 1.0, 1.2, 1.5; position 0.99 x (4 - 1) = 2.97 -> 1.2 + 0.97 x 0.3
    assert m["p99_engine_load_ratio"] == pytest.approx(1.491)
    # the propeller alone peaks lower: the rest of L is the shaft generator's
    assert m["peak_torque_ratio"] == pytest.approx(1.1)


def test_p99_engine_load_of_a_long_episode():
    # L = 0.00, 0.01, ..., 1.00 (101 samples): position 0.99 x 100 = 99, exactly the sample 0.99
    n = 101
    m = _metrics(Trajectory(2.0 * np.arange(1, n + 1), *[np.zeros(n)] * 8, engine_load_ratio=np.arange(n) / 100.0))
    assert m["p99_engine_load_ratio"] == pytest.approx(0.99) and m["peak_engine_load_ratio"] == pytest.approx(1.0)


def test_thruster_energy_is_its_power_times_dt():
    # (0 + 600 + 1200 + 300) kW x 2 s = 4200 kJ = 4.2 MJ (the ratio x rated would give 4 x 1.2 MW x 2 s = 9.6 MJ)
    assert _metrics(_episode())["thruster_energy_MJ"] == pytest.approx(4.2)


def test_a_trajectory_without_the_power_falls_back_to_ratio_times_rated():
    tr = _episode(thruster_power_kw=np.zeros(0), thruster_power_ratio=np.array([0.0, 0.5, 1.0, 0.25]))
    # 1.75 x 1.2 MW x 2 s = 4.2 MJ
    assert _metrics(tr)["thruster_energy_MJ"] == pytest.approx(4.2)


def test_an_episode_without_steps():
    empty = np.zeros(0)
    m = _metrics(Trajectory(*[empty] * 9, **{name: empty for name in SERIES[9:]}))
    assert m["overload_integral_s"] == 0.0 and m["time_over_rated_s"] == 0.0 and m["thruster_energy_MJ"] == 0.0
    for name in ("rms_cross_track_m", "rms_ship_cross_track_m", "rms_speed_error_m_s", "rms_log_speed_error_m_s",
                 "peak_engine_load_ratio", "p99_engine_load_ratio", "peak_torque_ratio"):
        assert math.isnan(m[name]), name


def test_series_not_recorded_give_nan_not_zero():
    """A trajectory built with the original nine series only (as before issue 17): the new metrics are NaN, not a
    silent 0 (an overload integral of 0 would read as "never over")."""
    one = np.ones(3)
    tr = Trajectory(np.array([1.0, 2, 3]), one, one, one, one, one, one, one, one)
    m = episode_metrics(tr, V_TRAWL, 0.0, 1.0, 0.0)
    for name in ("rms_ship_cross_track_m", "rms_speed_error_m_s", "overload_integral_s", "peak_engine_load_ratio",
                 "p99_engine_load_ratio"):
        assert math.isnan(m[name]), name
    assert m["rms_log_speed_error_m_s"] == pytest.approx(0.5) and m["rms_cross_track_m"] == pytest.approx(1.0)


def test_every_metric_is_listed_once_with_a_unit():
    m = _metrics(_episode())
    assert set(m) == set(METRIC_NAMES) and len(METRIC_NAMES) == len(set(METRIC_NAMES))
    units = {metric.name: metric.unit for metric in METRICS}
    assert units["overload_integral_s"] == "s" and units["p99_engine_load_ratio"] == "-"
    assert units["rms_speed_error_m_s"] == "m/s" and units["rms_ship_cross_track_m"] == "m"
    lower = {metric.name: metric.lower_is_better for metric in METRICS}
    assert all(lower[n] for n in ("overload_integral_s", "peak_engine_load_ratio", "p99_engine_load_ratio",
                                  "rms_ship_cross_track_m", "rms_log_speed_error_m_s"))


def test_series_are_the_trajectorys_arrays():
    assert SERIES[:9] == ("time_s", "cross_track_m", "speed_through_water_m_s", "shaft_torque_ratio", "thruster_power_ratio",
                          "rudder_rad", "reward", "cost", "decision_s")
    assert {"gear_cross_track_m", "ship_cross_track_m", "trawl_speed_m_s", "engine_load_ratio", "overload_integral_s",
            "thruster_power_kw", "gear_north_m", "gear_east_m", "gear_along_m"} == set(SERIES[9:])
