"""agents.prediction_study: the MPC's prediction rolled from the plant's logged states against the plant.

The one-interval errors are bounded by what tests/test_mpc_prediction.py measures for one control interval against
the plant over a random envelope of states and commands (x 0.012 m, y 0.006 m, psi 5e-4 rad, u 0.025 m/s,
v 0.008 m/s, n 0.015 rev/s): a study that mis-aligned the logged states, commands or environment by one interval
would be off by a second of motion (about 1.5 m of position) instead."""
from __future__ import annotations

import math

import numpy as np
import pytest

from agents.prediction_study import ERRORS, log_episode, main, study, window_errors


@pytest.fixture(scope="module")
def smoke_log():
    return log_episode("smoke")


def test_the_log_has_a_state_before_and_after_every_logged_step(smoke_log):
    log = smoke_log
    assert log["states"].shape[0] == log["commands"].shape[0] + 1 == log["env"].shape[0] + 1
    assert log["states"].shape[0] > 60 and log["dt"] == 1.0 and log["settle_s"] == 30.0
    assert np.isfinite(log["commands"]).all() and np.isfinite(log["env"]).all()
    # the logged commands are what the plant applied: over each step the rudder closes on its command, never past it
    from ship.layout import IDX

    delta, command = log["states"][:, IDX["delta"]], log["commands"][:, 0]
    assert np.all(np.abs(delta[1:] - command) <= np.abs(delta[:-1] - command) + 1e-9)


def test_one_interval_of_prediction_is_within_the_plant_comparison_bounds(smoke_log):
    from mpc.config import load_mpc_config
    from mpc.prediction import Prediction

    spec = load_mpc_config("mpc").prediction
    pred = Prediction(smoke_log["model"], spec)
    f = pred.interval_function(1.0, math.ceil(1.0 / spec.rk4_step_s - 1e-9))
    worst = {k: 0.0 for k in ERRORS}
    for start in range(30, smoke_log["states"].shape[0] - 1, 5):
        w = window_errors(pred, f, smoke_log, start, 1)
        worst = {k: max(worst[k], w[k]) for k in ERRORS}
    assert worst["ship_position_m"] < math.hypot(0.012, 0.006)
    assert worst["heading_deg"] < math.degrees(5e-4)
    assert worst["u_m_s"] < 0.025 and worst["v_m_s"] < 0.008 and worst["rpm"] < 60 * 0.015


def test_the_rows_split_straight_from_turning_and_count_every_window(smoke_log, monkeypatch):
    import agents.prediction_study as ps

    monkeypatch.setattr(ps, "log_episode", lambda name, episode, controller: smoke_log)
    rows = study(["smoke"], [1, 30], every_s=10.0)
    # the smoke suite's 90 s beam-sea episode: starts every 10 s from 30 s while 1 (30) s of log remain
    n = smoke_log["states"].shape[0]
    for horizon in (1, 30):
        expected = len(range(30, n - horizon, 10))
        assert sum(r["starts"] for r in rows if r["horizon_s"] == horizon) == expected
    assert all(r["diverged"] == 0 for r in rows)
    assert all(r[f"{k}_median"] <= r[f"{k}_max"] for r in rows for k in ERRORS)
    one = [r for r in rows if r["horizon_s"] == 1]
    assert all(r["kind"] == "straight" for r in one)  # no heading changes by 10 deg in one second


def test_the_command_line_refuses_horizons_that_are_not_whole_seconds(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--horizons", "1,x"])
    assert exc.value.code == 2 and "--horizons" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["--horizons", "0"])
    assert exc.value.code == 2


def test_each_trawl_model_predicts_the_same_logged_episode(smoke_log, monkeypatch):
    """``trawl_models``: one set of rows per model over the same log (the starts are the same), each row naming its
    model; None is the config's (the shipped quasi-static gear)."""
    import agents.prediction_study as ps

    monkeypatch.setattr(ps, "log_episode", lambda name, episode, controller: smoke_log)
    rows = study(["smoke"], [5], every_s=20.0, trawl_models=(None, "taut"))
    models = [r["trawl_model"] for r in rows]
    assert set(models) == {"quasi_static_gear", "taut"}
    starts = {m: sum(r["starts"] for r in rows if r["trawl_model"] == m) for m in set(models)}
    assert starts["taut"] == starts["quasi_static_gear"] > 0


def test_the_command_line_names_an_unknown_trawl_model(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--trawl-models", "taut,elastic"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "--trawl-models" in err and "'elastic'" in err and "quasi_static_gear" in err
