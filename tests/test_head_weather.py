"""The head-weather study (issue 9 item 5): holding 3 kn through the water against BF 6-9 head weather."""
from __future__ import annotations

import json
import sys

import pytest
import yaml

from ship import units
from ship.scenario import load_scenario, model_for
from ship.studies.head_weather import holding_rate, study

PULL_KN = units.tonnes_force_to_n(40.0) / 1e3


def test_calm_water_holds_3_kn_at_the_trawling_point(tmp_path):
    """No wind, waves or current: the study's balance is the self-propulsion point, 88 rpm and Q 89.5 % of rated
    (README T1 / P4), less the ship's own 1.5 m/s apparent wind (0.4 kN, +0.05 rpm)."""
    path = tmp_path / "calm.yaml"
    path.write_text(yaml.safe_dump({"name": "calm", "vessel": "trawler"}))
    row = holding_rate(model_for(load_scenario(str(path))), str(path), units.knots_to_ms(3.0))
    assert row["rpm"] == pytest.approx(88.0, abs=0.1)
    assert row["torque_ratio"] == pytest.approx(0.895, abs=0.005)
    assert not row["overloaded"] and row["holdable"]


def test_bf9_head_weather_cannot_be_held_within_the_rating():
    """BF 9 from ahead with the 0.75 m/s current against: the wind load by hand (DNV: C_X = -0.7 at 0 deg) is
    0.5 x 1.226 x (24.4 + 1.5433 - 0.75)^2 x 375 x 0.7 = 102.1 kN; the propeller must give the trawl's 392.3 kN,
    the hull's 7.5 kN, the wind and the wave drift, which takes more torque than the limiter's 1.1 Q_rated and more
    than 100 rpm: at BF 9 the speed can only be held by an overloading plant (paper 004 Fig 12: 100 rpm > rated)."""
    result = study(scenarios=("bf9",))
    row = result["cases"][0]["with_current"]
    loads = row["loads_kN"]
    assert loads["wind"] == pytest.approx(-0.5 * 1.226 * (24.4 + units.knots_to_ms(3.0) - 0.75) ** 2 * 375 * 0.7 / 1e3, rel=1e-6)
    assert loads["trawl"] == pytest.approx(-PULL_KN, rel=1e-6)
    assert sum(loads.values()) == pytest.approx(0.0, abs=1e-6)  # the balance the rate was solved for
    assert row["rpm"] > result["rpm_max"] and row["torque_ratio"] > row["limiter_ratio"] > 1.0
    assert row["overloaded"] and not row["holdable"]


@pytest.mark.filterwarnings("ignore:'ship.studies.head_weather' found in sys.modules:RuntimeWarning")
def test_cli_json_and_bad_input(capsys, monkeypatch):
    """The command's main in this process (a fresh interpreter per call cost 5-10 s of imports and the trace of the
    model), and ``python -m ship.studies.head_weather`` as __main__ (runpy) for its exit code."""
    import runpy

    from ship.studies.head_weather import main

    assert main(["--json", "--scenarios", "bf6", "bf7"]) == 0
    rows = json.loads(capsys.readouterr().out)["cases"]
    assert [r["scenario"] for r in rows] == ["bf6", "bf7"]
    assert rows[0]["with_current"]["torque_ratio"] < rows[1]["with_current"]["torque_ratio"]  # more weather, more torque
    monkeypatch.setattr(sys, "argv", ["head_weather", "--scenarios", "bf99"])
    with pytest.raises(SystemExit) as exc:
        runpy.run_module("ship.studies.head_weather", run_name="__main__", alter_sys=True)
    assert exc.value.code == 2 and "bf99" in capsys.readouterr().err
