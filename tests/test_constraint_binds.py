"""Where the engine constraint binds (ship.studies.constraint_binds), checked against independent calculations.

1. Head weather has no drift, so the settled tow (ship.trim: the full surge/sway/yaw balance by Newton) must need
   the rpm and torque of ship.studies.head_weather (the surge balance alone, by Brent's method): two solvers, one
   answer, to 0.05 rpm and 0.002 Q_rated (the trim's rudder and tolerances leave a little).
2. With no drift the surge log reads the speed through the water, so both speeds give the same case (head,
   following).
3. The surge-log case is the one whose log reads 3 kn: |V_w| cos(beta) = 3 kn, beta the case's own drift.
4. A crab costs torque at 3 kn of surge log: in beam weather the log case needs more than the trawl-speed case, and
   the drift is towards the weather (bow to starboard for weather from starboard).
"""
from __future__ import annotations

import math

import pytest

from ship import units
from ship.studies import constraint_binds, head_weather
from ship.scenario import load_scenario, model_for


@pytest.fixture(scope="module")
def result():
    return constraint_binds.study(scenarios=("bf6", "bf8"))


def _row(result, scenario, direction):
    return next(r for r in result["cases"] if r["scenario"] == scenario and r["direction"] == direction)


@pytest.mark.parametrize("scenario", ["bf6", "bf8"])
def test_head_weather_agrees_with_the_surge_balance_study(result, scenario):
    model = model_for(load_scenario(scenario), None)
    hw = head_weather.holding_rate(model, scenario, units.knots_to_ms(3.0), current=True)
    case = _row(result, scenario, "head")["trawl_speed"]
    assert case["drift_deg"] == pytest.approx(0.0, abs=1e-6)
    assert case["rpm"] == pytest.approx(hw["rpm"], abs=0.05)
    assert case["torque_ratio"] == pytest.approx(hw["torque_ratio"], abs=2e-3)
    assert case["binds"] == (hw["torque_ratio"] > 0.95)


@pytest.mark.parametrize("direction", ["head", "following"])
def test_without_drift_the_log_and_the_trawl_speed_are_one_case(result, direction):
    row = _row(result, "bf6", direction)
    assert row["surge_log"]["water_speed_kn"] == pytest.approx(3.0, abs=1e-9)
    assert row["surge_log"]["torque_ratio"] == pytest.approx(row["trawl_speed"]["torque_ratio"], rel=1e-9)


def test_the_log_case_reads_three_knots_on_the_log(result):
    for row in result["cases"]:
        s = row["surge_log"]
        if s["settled"]:
            assert s["speed_kn"] * math.cos(math.radians(s["drift_deg"])) == pytest.approx(3.0, abs=2e-3), row["direction"]


def test_a_crab_costs_torque_when_the_log_is_held(result):
    row = _row(result, "bf6", "beam")
    t, s = row["trawl_speed"], row["surge_log"]
    assert t["drift_deg"] > 5.0  # weather from starboard: the bow crabs to starboard, into it
    assert s["water_speed_kn"] > 3.0 / math.cos(math.radians(t["drift_deg"])) - 0.05
    assert s["torque_ratio"] > t["torque_ratio"] + 0.02
    assert result["binds_surge_log"] >= result["binds_trawl_speed"]


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="--margin"):
        constraint_binds.study(scenarios=("bf6",), margin=1.5)
    assert constraint_binds.main(["--scenarios", "no_such_scenario"]) == 2
