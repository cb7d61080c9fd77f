"""The MPC's terminal manifold (mpc.config ``gear.terminal_reference: trim``): the last node's residuals vanish on the
settled tow that ship.trim finds (its own Newton solve of the plant's force balance), and not on the stage's
references (rudder amidships, mid-range rpm), which pull the horizon's end off that balance."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mpc.config import load_mpc_config


@pytest.mark.parametrize("current_east", [0.3, -0.5])
def test_the_terminal_residuals_vanish_on_the_settled_tow(current_east):
    from mpc.controller import build_for
    from mpc.planner import node_cost_parameters
    from mpc.shooting import COST_PARAMETERS, STATE_RESIDUALS, residual_expressions
    from ship.layout import ENV_IDX, ENVIRONMENT, IDX
    from ship.model import load_model
    from ship.trim import settle

    cfg = load_mpc_config("mpc")
    assert cfg.gear.terminal_reference == "trim"
    build = build_for(load_model("trawler"), cfg, 1.0)
    pred = build.pred
    speed = 3.0 * 1852.0 / 3600.0
    env = np.zeros(len(ENVIRONMENT))
    env[ENV_IDX["pull"]], env[ENV_IDX["wave_tp"]] = build.model.default_pull, 10.0
    env[ENV_IDX["current_east"]], env[ENV_IDX["wind_speed"]], env[ENV_IDX["wind_from"]] = current_east, 12.0, np.pi / 2
    trim = settle(build.model, np.zeros(1), speed, env[None, :].copy())
    assert trim.settled[0]
    state = trim.state[0]
    x = pred.from_plant(state)
    x[pred.ix["n_ref"]] = state[IDX["n"]]
    x[pred.ix["azimuth"]] = np.pi / 2  # the idle pod on its side reference
    refs = {"speed_ref": speed, "heading_ref": float(state[IDX["psi"]]), "azimuth_ref": np.pi / 2, "rpm_ref": 1.5,
            "cross_track_ref": float(state[IDX["y"]]), "gear_task": 0.0, "gear_lead_s": 0.0, "corridor_gear": 1.0,
            "trawl_speed_task": 1.0, "scale_rpm": 0.5, "corridor_limit": 100.0, "torque_limit": 0.95, "power_limit": 1.0}
    c = node_cost_parameters(cfg, build.grid.lengths, refs)
    xs, us, ps, cs = pred.symbols() + (ca.SX.sym("c", len(COST_PARAMETERS)),)
    terminal = ca.Function("terminal", [xs, ps, cs], [residual_expressions(pred, xs, us, ps, cs, with_inputs=False)])
    stage_row = np.asarray(terminal(x, pred.parameters(env), c[-1])).ravel()
    # the stage's references at the last node: the balance's rudder and rpm are residuals
    i_rudder, i_rpm = STATE_RESIDUALS.index("rudder"), STATE_RESIDUALS.index("rpm")
    assert abs(stage_row[i_rudder]) > 1e-3 and abs(stage_row[i_rpm]) > 1e-3
    c[-1, COST_PARAMETERS.index("rudder_ref")] = state[IDX["delta"]]  # what ShipMpc.terminal_references sets
    c[-1, COST_PARAMETERS.index("rpm_ref")] = state[IDX["n"]]
    row = np.asarray(terminal(x, pred.parameters(env), c[-1])).ravel()
    # the trim's own tolerance (1e-6 m/s^2) leaves the gear's speed through the water within 1e-4 of the trawl speed
    np.testing.assert_allclose(row, 0.0, atol=1e-4)
