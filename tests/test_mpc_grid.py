"""The MPC's non-uniform horizon (mpc.config ``first_interval_s``, mpc.shooting.Grid): the geometric series by hand,
the compiled shooting intervals against the prediction's own RK4 over each interval's length, the plan's shift at
the grid's node times, and each node's weights for its interval's length."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mpc.config import load_mpc_config
from ship.configbase import ConfigError


def test_the_intervals_grow_geometrically_from_the_first_and_fill_the_horizon():
    cfg = load_mpc_config("mpc", horizon_s=300.0, intervals=16, first_interval_s=5.0)
    lengths = np.array(cfg.interval_lengths)
    assert lengths[0] == pytest.approx(5.0, rel=1e-9) and lengths.sum() == pytest.approx(300.0, rel=1e-12)
    ratio = lengths[1:] / lengths[:-1]
    assert np.ptp(ratio) < 1e-9 and ratio[0] > 1.0
    g = ratio[0]  # the series' sum by hand: a (g^n - 1) / (g - 1)
    assert 5.0 * (g**16 - 1.0) / (g - 1.0) == pytest.approx(300.0, rel=1e-9)
    # the far horizon (prediction.quasi_steady_from_s): the intervals that start at 25 s or later take 5 s steps
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    far = starts >= 25.0
    assert cfg.quasi_steady == tuple(far) and far.sum() == 12  # 0, 5, 10.8, 17.5 near; 25.3 s on far
    steps = [math.ceil(t / (5.0 if f else cfg.prediction.rk4_step_s) - 1e-9) for t, f in zip(lengths, far)]
    assert cfg.rk4_steps == tuple(steps) and sum(steps) == 103  # 488 at 0.625 s throughout
    uniform = load_mpc_config("mpc", horizon_s=60.0, intervals=12)
    assert uniform.interval_lengths == (5.0,) * 12


def test_a_first_interval_too_long_for_the_horizon_is_refused():
    with pytest.raises(ConfigError, match="first_interval_s"):
        load_mpc_config("mpc", horizon_s=60.0, intervals=12, first_interval_s=6.0)


@pytest.fixture(scope="module")
def small_build():
    from mpc.controller import build_for
    from ship.model import load_model

    cfg = load_mpc_config("mpc", horizon_s=7.5, intervals=2, first_interval_s=2.5)  # 2.5 s and 5 s
    return cfg, build_for(load_model("trawler"), cfg, 1.0)


def test_each_shooting_interval_is_the_prediction_over_its_own_length(small_build):
    cfg, build = small_build
    pred, sh = build.pred, build.shooting
    assert sh.grid.lengths == pytest.approx((2.5, 5.0)) and sh.grid.steps == (4, 8)
    x0, U, p, X = settled_plan(build)
    for k, (length, steps) in enumerate(zip((2.5, 5.0), (4, 8))):
        expected = np.asarray(pred.interval_function(length, steps)(X[k], U[k], p)).ravel()
        np.testing.assert_allclose(X[k + 1], expected, rtol=1e-9, atol=1e-9)
    data = sh.evaluate(X, U, p, np.zeros(sh.n_cost))
    np.testing.assert_allclose(data["F"], X[1:], rtol=1e-9, atol=1e-9)


def settled_plan(build):
    """The small build's rollout from the settled trim (calm water, a beam current) under rudder and force inputs."""
    from ship.layout import ENV_IDX, ENVIRONMENT
    from ship.trim import settle

    pred, sh = build.pred, build.shooting
    env = np.zeros(len(ENVIRONMENT))
    env[ENV_IDX["pull"]], env[ENV_IDX["wave_tp"]], env[ENV_IDX["current_east"]] = build.model.default_pull, 10.0, 0.3
    trim = settle(build.model, np.zeros(1), 1.5433, env[None, :].copy())
    x0, p = pred.from_plant(trim.state[0]), pred.parameters(env)
    U = np.zeros((2, pred.nu))
    U[:, pred.iu["delta_rate"]] = [0.01, -0.02]
    U[:, pred.iu["force_x"]], U[:, pred.iu["force_y"]] = [2e4, -3e4], [1e4, 5e4]
    return x0, U, p, sh.rollout(x0, U, p)


def test_cost_parameters_of_the_wrong_shape_are_refused_with_the_shapes_expected():
    from mpc.shooting import COST_PARAMETERS, node_parameters

    assert node_parameters(np.zeros(len(COST_PARAMETERS)), 4).shape == (5, len(COST_PARAMETERS))
    with pytest.raises(ValueError, match=rf"shape \(4, {len(COST_PARAMETERS)}\): expected \({len(COST_PARAMETERS)},\) "
                                         rf"or \(5, {len(COST_PARAMETERS)}\), a row per node"):
        node_parameters(np.zeros((4, len(COST_PARAMETERS))), 4)


def test_the_terminal_row_weighs_its_own_interval(small_build):
    """The last node's residual row is scaled by sqrt(weights.terminal / T_last): its cost is ``terminal`` s of the
    stage cost at the horizon's end, whatever the last interval's length (here 5 s, the first 2.5 s)."""
    from mpc.planner import ActuatorBounds, Planner

    cfg, build = small_build
    pred = build.pred
    planner = Planner(build.shooting, cfg, ActuatorBounds({}, {}, np.full(pred.nu, -1e9), np.full(pred.nu, 1e9)))
    assert planner.terminal_factor == pytest.approx(math.sqrt(cfg.weights.terminal / 5.0), rel=1e-12)


def test_azimuth_nodes_a_turn_off_are_moved_onto_their_prediction_s_turn(small_build):
    """Planner.align_azimuth: nodes 1 and 2 put one and two turns off their rollout (gaps of -2 pi, -2 pi) are moved
    back by whole turns; and the moved data pose the same QP as a fresh evaluation at the moved nodes (the shooting
    data are periodic in the azimuth; the thruster_side residual 2 sin(d / 2) / pi and its Jacobian change sign
    together on an odd turn, which leaves the Gauss-Newton model (r + J dz)^2 as it is), so the planner need not
    evaluate again."""
    cfg, build = small_build
    from mpc.planner import TURN, ActuatorBounds, Planner
    from mpc.planner import node_cost_parameters
    from mpc.shooting import STATE_RESIDUALS

    pred, sh = build.pred, build.shooting
    j = pred.ix["azimuth"]
    x0, U, p, X = settled_plan(build)
    refs = {"speed_ref": 1.5, "heading_ref": 0.0, "azimuth_ref": 1.57, "rpm_ref": 1.5, "cross_track_ref": 0.0,
            "gear_task": 0.0, "gear_lead_s": 0.0, "corridor_gear": 1.0, "trawl_speed_task": 1.0, "scale_rpm": 0.2,
            "corridor_limit": 125.0, "torque_limit": 0.95, "power_limit": 1.0}
    C = node_cost_parameters(cfg, build.grid.lengths, refs)
    off = X.copy()
    off[1, j] += TURN
    off[2, j] += 2 * TURN
    planner = Planner(sh, cfg, ActuatorBounds({}, {}, np.full(pred.nu, -1e9), np.full(pred.nu, 1e9)))
    planner.X, planner.U = off.copy(), U.copy()
    data = sh.evaluate(planner.X, planner.U, p, C)
    np.testing.assert_allclose((data["F"] - off[1:])[:, j], [-TURN, -TURN], atol=1e-9)  # F_1 from node 1's turn
    planner.align_azimuth(data)
    np.testing.assert_allclose(planner.X, X, atol=1e-9)  # back on the rollout's turns
    fresh = sh.evaluate(planner.X, planner.U, p, C)
    for key in ("F", "A", "B", "g", "G"):
        np.testing.assert_allclose(data[key], fresh[key], atol=1e-8, err_msg=key)
    side = STATE_RESIDUALS.index("thruster_side")
    sign = np.ones_like(fresh["r"])
    sign[1, side] = -1.0  # node 1 moved by one turn: its thruster_side row flips; node 0 and node 2 (two turns) do not
    np.testing.assert_allclose(data["r"], sign * fresh["r"], atol=1e-8)
    np.testing.assert_allclose(data["Jr_x"], sign[:, :, None] * fresh["Jr_x"], atol=1e-8)
    np.testing.assert_allclose(data["Jr_u"], sign[:, :, None] * fresh["Jr_u"], atol=1e-8)
    assert np.abs(fresh["r"][1, side]) > 1e-3  # a row that can show the sign
    # a node a quarter turn off is a real gap, not a turn: it stays
    planner.X[2, j] += 0.25 * TURN
    kept = planner.X.copy()
    planner.align_azimuth(sh.evaluate(planner.X, planner.U, p, C))
    np.testing.assert_array_equal(planner.X, kept)


def test_the_plan_shifts_by_the_grid_s_node_times(small_build):
    cfg, build = small_build
    from mpc.planner import ActuatorBounds, Planner

    pred = build.pred
    planner = Planner(build.shooting, cfg, ActuatorBounds({}, {}, np.full(pred.nu, -1e9), np.full(pred.nu, 1e9)))
    times = build.grid.node_times  # 0, 2.5, 7.5
    planner.plan_X = np.outer(times, np.ones(pred.nx))  # every state equal to the node's time: linear in time
    planner.plan_U = np.array([[1.0] * pred.nu, [2.0] * pred.nu])
    planner.X, planner.U, planner.age = planner.plan_X.copy(), planner.plan_U.copy(), 0.0
    planner.shift(1.0)
    np.testing.assert_allclose(planner.X[:, 0], [1.0, 3.5, 7.5])  # the last node held
    np.testing.assert_allclose(planner.U[:, 0], [1.0, 2.0])  # each interval takes the input active at its start
    planner.shift(2.0)  # three seconds on: the first interval starts inside the second
    np.testing.assert_allclose(planner.X[:, 0], [3.0, 5.5, 7.5])
    np.testing.assert_allclose(planner.U[:, 0], [2.0, 2.0])


def test_each_node_weighs_its_own_interval(small_build):
    cfg, build = small_build
    from mpc.planner import cost_parameters, node_cost_parameters
    from mpc.shooting import COST_PARAMETERS

    refs = {"speed_ref": 1.5, "heading_ref": 0.0, "azimuth_ref": 1.57, "rpm_ref": 1.5, "cross_track_ref": 0.0,
            "gear_task": 0.0, "gear_lead_s": 0.0, "corridor_gear": 1.0, "trawl_speed_task": 1.0, "scale_rpm": 0.2,
            "corridor_limit": 125.0, "torque_limit": 0.95, "power_limit": 1.0}
    C = node_cost_parameters(cfg, build.grid.lengths, refs)
    w = COST_PARAMETERS.index("w_cross_track")
    assert C[:, w] == pytest.approx([math.sqrt(cfg.weights.cross_track * t) for t in (2.5, 5.0, 5.0)])
    np.testing.assert_allclose(C[1], cost_parameters(cfg, 5.0, refs))


def test_trust_regions_halve_on_a_reversal_and_grow_back_within_their_limits():
    """mpc.planner.TrustRegions, Rprop's rule by hand: a region halves where its input's step changed sign, grows by
    TRUST_GROWTH (1.2) where it did not, never below floor x base nor above base; columns not adapted stay at base."""
    from mpc.planner import TRUST_GROWTH, TrustRegions

    base = np.array([[60e3, 1.0], [60e3, 1.0]])
    t = TrustRegions(base, floor=0.125, adapted=[True, False])
    t.update(np.array([[+1.0, +1.0], [+1.0, -1.0]]))
    np.testing.assert_array_equal(t.limit, base)  # the first step has nothing to compare with
    t.update(np.array([[-1.0, -1.0], [+2.0, +1.0]]))  # interval 0 reversed, interval 1's force did not
    assert TRUST_GROWTH == 1.2
    np.testing.assert_allclose(t.limit, [[30e3, 1.0], [60e3, 1.0]])  # (growth stops at base; column 1 not adapted)
    for _ in range(5):  # keeps reversing: 30 -> 15 -> 7.5 kN, the floor (1/8 of 60 kN)
        t.update(-t.last)
    assert t.limit[0, 0] == pytest.approx(7.5e3) and t.limit[1, 0] == pytest.approx(7.5e3)
    t.update(t.last.copy())
    t.update(t.last.copy())  # two steps the same way: 7.5 x 1.2^2 = 10.8 kN
    assert t.limit[0, 0] == pytest.approx(10.8e3)


def test_the_intervals_split_in_contiguous_parts_of_about_equal_work():
    """mpc.shooting.split_intervals: the shipped grid's 103 RK4 steps in two parts of 53 and 50 (by hand: 8 + 10 + 11 +
    13 + 2 + 3 + 3 + 3 and 4 + 4 + 5 + 6 + 6 + 7 + 8 + 10), one part per interval at most, and one part for one thread."""
    from mpc.shooting import split_intervals

    steps = (8, 10, 11, 13, 2, 3, 3, 3, 4, 4, 5, 6, 6, 7, 8, 10)
    assert split_intervals(steps, 2) == [(0, 8), (8, 16)]
    assert split_intervals(steps, 1) == [(0, 16)]
    assert split_intervals((5,), 2) == [(0, 1)]
    assert split_intervals((1, 1, 1, 1), 2) == [(0, 2), (2, 4)]


def test_two_threads_give_the_same_shooting_data_bit_for_bit():
    """``solver.shooting_threads: 2`` (two compiled parts, one on a worker thread) against 1 on the same iterate and
    parameters: every array identical, so no result depends on the thread count; 3 threads are refused."""
    from mpc.controller import build_for
    from mpc.shooting import ShootingFunction
    from ship.model import load_model

    model = load_model("trawler")
    cfg = load_mpc_config("mpc", horizon_s=60.0, intervals=4, first_interval_s=10.0)
    one = build_for(model, cfg.model_copy(update={"solver": cfg.solver.model_copy(update={"shooting_threads": 1})}), 1.0)
    two = build_for(model, cfg.model_copy(update={"solver": cfg.solver.model_copy(update={"shooting_threads": 2})}), 1.0)
    assert len(two.shooting.parts) == 2 and len(one.shooting.parts) == 1
    from ship.layout import ENV_IDX, ENVIRONMENT
    from ship.trim import settle

    pred = one.pred
    env = np.zeros(len(ENVIRONMENT))
    env[ENV_IDX["pull"]], env[ENV_IDX["wave_tp"]], env[ENV_IDX["current_east"]] = model.default_pull, 10.0, 0.3
    x0 = pred.from_plant(settle(model, np.zeros(1), 1.5433, env[None, :].copy()).state[0])
    p = pred.parameters(env)
    U = np.zeros((4, pred.nu))
    U[:, pred.iu["delta_rate"]], U[:, pred.iu["force_y"]] = [0.01, -0.02, 0.0, 0.01], 3e4
    X = one.shooting.rollout(x0, U, p) + 0.01  # off the rollout: gaps and all
    c = np.random.default_rng(0).normal(size=one.shooting.n_cost)
    a, b = one.shooting.evaluate(X, U, p, c), two.shooting.evaluate(X, U, p, c)
    assert set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a)
    with pytest.raises(ValueError, match="threads must be 1 or 2"):
        ShootingFunction(pred, one.shooting.grid, threads=3)
