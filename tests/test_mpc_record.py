"""The MPC's per-sample record (issue 18 item 6; mpc.record, MPCController.record): one row per sample at the env's
times, the plan's first node is the measured present, the slacks, the torque limit where it binds, the KKT residual,
the solver paths, and that recording only observes.

Episodes are short (6-30 s of the track-keeping env, calm-ish BF 6 and the BF 9 head seas of
tests/test_mpc_closed_loop.py); no test asserts a wall time. Tolerances, from outside the code under test:

* node 0 against the plant's meters: 0.03 Q_rated. Node 0 of the applied plan is the observer's estimate of now (the
  QP fixes dx_0 = estimate - x_0); the filter weighs the torque meter with sigma = 0.01 Q_rated
  (ObserverSpec.measured_torque_ratio), so its estimate's torque is off the meter by the part of one control
  interval's prediction error (the smooth model from the last estimate, 1 s) that the gain leaves; 3 sigma bounds
  it. Node 1, 5 s ahead, is a different point: it differs from the meter by up to 0.2 in these runs.
* the torque limit at the cold start: 1e-4, IPOPT's constraint-violation and complementarity tolerances
  (constr_viol_tol, compl_inf_tol: it solves the nonlinear problem, so the model at its nodes meets
  L <= 1 - torque_margin + slack to that, and an active constraint is met with equality to that).
* the torque limit after an RTI step: the QP meets the *linearised* constraint; the model at the stepped nodes
  exceeds it by the step's second-order remainder. Its largest part is the PTO-fed thruster's: the load it puts on the
  engine is P(T) / (eta 2 pi n Q_rated) with P = P_rated (T / T_max)^(3/2) (ship.thruster), and for a power law with a
  concave derivative the remainder of a step d from any thrust is at most P(|d|); d is at most the thrust step limit
  (60 kN: 0.068 Q_rated at 100 rpm). The rpm's own, Q ~ n^2 over the 3 rpm step limit, is L (dn / n)^2 (1e-3), and
  the cross term the PTO's full load times dn / n (0.01).
* slacks: 1e-6, the QP's and IPOPT's tolerances (an interior point leaves ~1e-10 on an inactive softening).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import agents
from agents.base import instrument_info, reset_instruments
from agents.mpc_controller import MPCController
from envs.vector import TrackKeepingVectorEnv
from mpc.record import PATHS, SIGNALS, SLACK_ZERO, read_csv
from mpc.shooting import CONSTRAINTS, SLACKS
from ship.layout import IDX
from tests.presets import FAST_MPC

BF6 = {"scenario": "bf6", "wind_from_deg": 45.0, "wave_from_deg": 45.0, "current_from_deg": 90.0}
HEAD_BF9 = {"scenario": "bf9", "wind_from_deg": 0.0, "wave_from_deg": 0.0, "current_from_deg": 0.0}
SQP_COLD_START = FAST_MPC  # a faster MPC where the test is not about its plan (tests/presets.py)
# the record's meaning at a converged plan: the 60 s horizon with the IPOPT cold start (on the 300 s one the cold
# start's 60 SQP iterations do not converge, and IPOPT takes minutes)
CONVERGED_START = {"horizon_s": 60.0, "intervals": 12, "first_interval_s": None,
                   "solver": {"cold_start": "ipopt", "ipopt_max_iter": 500}}  # 351 iterations here (L-BFGS)


def _run(ctl, env, weather: dict, steps: int, seed: int = 0, between=None) -> dict:
    """Reset ``env`` (one ship, ``weather``) and ``ctl`` and run ``steps`` samples; per-sample arrays of what the ship
    showed at each ``act`` (the meters it acted on, the env's time) and the actions. ``between(k, ctl)`` runs before
    the k-th ``act``."""
    obs, _ = env.reset(seed=seed, options={"weather": [weather]})
    ctl.reset(1)
    info = reset_instruments(env)
    out = {k: [] for k in ("time_s", "torque", "load", "n", "actions")}
    for k in range(steps):
        out["time_s"].append(float(info["time_s"][0]))
        out["torque"].append(float(info["shaft_torque_ratio"][0]))
        out["load"].append(float(info["engine_load_ratio"][0]))
        out["n"].append(float(env.core.state[0, IDX["n"]]))
        if between is not None:
            between(k, ctl)
        actions = ctl.act(obs, info)
        out["actions"].append(actions.copy())
        obs, _, terminated, truncated, step_info = env.step(actions)
        info = instrument_info(step_info)
        assert not (terminated.any() or truncated.any()), "the episode ended early"
    return {k: np.array(v) for k, v in out.items()}


@pytest.fixture(scope="module")
def env():
    return TrackKeepingVectorEnv(1, config="trackkeeping", time_limit_s=100.0)


@pytest.fixture(scope="module")
def bf6(env):
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": CONVERGED_START})
    run = _run(ctl, env, BF6, 30)
    return ctl, run, ctl.record(0).as_arrays()


@pytest.fixture(scope="module")
def head_bf9(env):
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": CONVERGED_START})
    run = _run(ctl, env, HEAD_BF9, 25)
    return ctl, run, ctl.record(0).as_arrays()


def test_the_record_has_one_row_per_sample_at_the_env_s_times(bf6, env):
    ctl, run, rec = bf6
    n, nodes = 30, ctl.config.intervals + 1
    assert len(ctl.record(0)) == n
    for key, value in rec.items():
        assert value.shape[0] == n, key
    for key in SIGNALS + ("cross_track_m", "gear_cross_track_m"):
        assert rec[key].shape == (n, nodes), key
    assert rec["slack"].shape == (n, len(SLACKS)) and rec["constraint"].shape == (n, len(CONSTRAINTS))
    # the env's clock at each act, one control interval apart
    assert np.array_equal(rec["time_s"], run["time_s"])
    assert np.allclose(np.diff(rec["time_s"]), env.core.dt) and env.core.dt == ctl.limits.dt == 1.0
    np.testing.assert_allclose(ctl.record(0).node_time_s, ctl.build.grid.node_times)
    # the cold start by IPOPT, then one RTI QP per sample, each solved (calm weather: no fallback)
    assert [PATHS[p] for p in rec["path"]] == ["cold_ipopt"] + ["rti"] * (n - 1)
    assert rec["success"].all() and np.all(rec["iterations"] >= 1)
    assert rec["status"][0] in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and set(rec["status"][1:]) == {"SUCCESS"}
    assert np.all(rec["solve_s"] > 0.0) and np.all(rec["sample_s"] >= rec["solve_s"]) and np.all(rec["sample_cpu_s"] > 0.0)
    assert np.isnan(rec["step"][0]) and np.all(rec["step"][1:] > 0.0)
    assert np.all(np.isfinite(rec["cost"])) and np.all(rec["cost"] >= rec["cost_penalty"]) and np.all(rec["cost_penalty"] >= 0)
    assert np.all(np.isnan(rec["gear_cross_track_m"])) == ("gear_y" not in ctl.build.pred.ix)
    d = ctl.diagnostics()
    assert d["samples"] == n and d["solves"] == n - 1 and d["fallbacks"] == 0


def test_the_plan_s_first_node_is_the_measured_present(bf6, head_bf9):
    for _, run, rec in (bf6, head_bf9):
        assert np.all(np.abs(rec["shaft_torque_ratio"][:, 0] - run["torque"]) <= 0.03)
        assert np.all(np.abs(rec["engine_load_ratio"][:, 0] - run["load"]) <= 0.03)
        # the propeller's torque is part of the engine's load (the PTO adds, never takes)
        assert np.all(rec["shaft_torque_ratio"] <= rec["engine_load_ratio"] + 1e-9)


def test_the_slacks_are_zero_where_no_softening_is_needed(bf6):
    ctl, _, rec = bf6
    c = ctl.config.constraints
    assert np.all(rec["slack"] >= 0.0)
    # the torque's: the RTI's trust regions on the thruster's force (mpc.planner.TrustRegions) damp its two-sample
    # oscillation at the price of plans that reach the limit over a few samples instead of in one step: measured a
    # largest torque slack of 0.0012 (0.12 % of the rated torque, one sample of 60) where full steps had none
    torque = SLACKS.index("torque")
    others = [i for i in range(len(SLACKS)) if i != torque]
    assert np.all(rec["slack"][:, others] <= SLACK_ZERO) and np.all(rec["slack"][:, torque] <= 0.005)
    assert np.all(np.isin(rec["slack_constraint"], [-1, torque]))
    g = dict(zip(CONSTRAINTS, rec["constraint"].T))
    # BF 6: the corridor and heading bounds are far (g < 0 by tens of metres and tenths of a radian)
    corridor = c.corridor_fraction * ctl.limits.corridor
    assert np.all(g["corridor_starboard"] < -0.3 * corridor) and np.all(g["corridor_port"] < -0.3 * corridor)
    assert np.all(np.maximum(g["heading_starboard"], g["heading_port"]) < -math.radians(10.0))


def test_where_the_torque_binds_the_plan_holds_the_limit_within_the_slack(head_bf9):
    ctl, run, rec = head_bf9
    c, m = ctl.config.constraints, ctl.build.pred.model
    limit = 1.0 - c.torque_margin
    assert c.torque and limit == pytest.approx(0.95) and ctl.record(0).layout.torque_limit == limit
    load, slack = rec["engine_load_ratio_max"], rec["slack"][:, SLACKS.index("torque")]
    g = rec["constraint"][:, CONSTRAINTS.index("torque")]
    # g = L - limit at the worst planned node: written with the PTO's request (Prediction.load_constraint), the same
    # where the engine spares what the thruster asks, to the smooth min's rounding of the cap (about 2e-7 here)
    np.testing.assert_allclose(g, load - limit, atol=1e-6)
    # the cold start (IPOPT on the nonlinear problem) plans the load at its limit
    assert PATHS[rec["path"][0]] == "cold_ipopt"
    assert load[0] <= limit + slack[0] + 1e-4 and load[0] >= limit - 1e-4, load[0]
    # after each RTI step the model at the plan's nodes is within the step's second-order remainder (module docstring)
    th, q_rated = m.thruster, m.engine.rated_torque
    d = ctl.config.solver.step_limits
    n_min = run["n"].min()  # rev/s, the slowest shaft of the episode
    # the delivered thrust moves by at most the commanded force's step, sqrt(2) x the step limit of each component
    pto = th.rated_power * (math.sqrt(2) * d.thrust_kn * 1e3 / th.max_thrust) ** 1.5 / th.supply_efficiency / (2 * math.pi * n_min * q_rated)
    dn = d.rpm / 60.0 / n_min
    full_pto = th.rated_power / th.supply_efficiency / (2 * math.pi * n_min * q_rated)
    remainder = pto + limit * dn**2 + full_pto * dn
    assert 0.05 < remainder < 0.2  # about 0.15 (0.08 before the force vector: the PTO's step grew by 2^0.75)
    assert np.all(load <= limit + slack + remainder), (load - limit - slack).max()
    # and the constraint binds: every plan runs the engine up to its limit (a plan that kept clear would not test it)
    assert np.all(load >= limit - 0.01)
    assert np.all(rec["shaft_torque_ratio_max"] <= load + 1e-9)


def test_the_kkt_residual_is_the_stationarity_of_the_qp_s_linearisation(head_bf9):
    """The NLP's Lagrangian gradient at the linearisation point with the QP's multipliers is -H w (the QP's optimality);
    the record's block products against H w of the whole sparse Hessian the solver was given, multiplied by CasADi."""
    import casadi as ca

    ctl, _, rec = head_bf9
    qp = ctl.ships[0].planner.qp
    H = ca.DM(qp.h_sp, qp.args["h"])
    hw = np.abs(np.asarray(ca.mtimes(H, ca.DM(qp.res["x"])))).max()
    assert rec["kkt_residual"][-1] == pytest.approx(hw, rel=1e-3)
    assert np.all(rec["kkt_residual"][1:] > 0.0)
    # the cold start: IPOPT's final dual infeasibility, within its acceptable tolerance (1e-4, dual scaling <= 100)
    assert 0.0 <= rec["kkt_residual"][0] <= 1e-2


def test_the_cost_and_constraints_are_the_nlp_s_at_the_applied_plan(head_bf9):
    """The record's plan part (one compiled call, mpc.record.PlanMetrics) against the shooting function's residuals and
    constraints at the same plan, summed here as mpc.nlp writes its objective: 1/2 |r|^2 + 1/2 |t_f r_N|^2 + rho s +
    1/2 q |s|^2 with the least slacks s = max(0, g); the step against the planner's own measure."""
    from mpc.planner import slack_penalties
    from mpc.shooting import CONSTRAINT_SLACK

    ctl, _, rec = head_bf9
    ship = ctl.ships[0]
    pl, c = ship.planner, ship._note.c  # the last sample's plan and cost parameters
    data = pl.sh.evaluate(pl.X, pl.U, ship.last_p, c)
    g = data["g"][1:]  # nodes 1..K
    least = np.zeros((g.shape[0], len(SLACKS)))
    for i, name in enumerate(CONSTRAINTS):
        j = SLACKS.index(CONSTRAINT_SLACK[name])
        least[:, j] = np.maximum(least[:, j], g[:, i])
    q = ctl.config.constraints.penalty_quadratic
    penalty = slack_penalties(ctl.config) @ least.sum(axis=0) + 0.5 * q * np.sum(least**2)
    cost = 0.5 * np.sum(data["r"] ** 2) + 0.5 * np.sum((pl.terminal_factor * data["r_N"]) ** 2) + penalty
    assert rec["cost"][-1] == pytest.approx(cost, rel=1e-9) and rec["cost_penalty"][-1] == pytest.approx(penalty, rel=1e-9)
    np.testing.assert_allclose(rec["constraint"][-1], g.max(axis=0), rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(rec["cross_track_m"][-1], pl.X[:, ship.pred.ix["y"]])
    assert rec["step"][-1] == pytest.approx(pl.step_size(pl.last_result), rel=1e-12)
    assert np.all(rec["slack"][-1] == np.maximum(pl.S.max(axis=0), 0.0))


def test_the_record_only_observes_and_a_forced_failure_is_recorded_as_such(env):
    """The same episode with and without the record gives the same actions to the last bit; two forced QP failures
    are recorded as ``qp_failed`` (the shifted previous plan applied), the rest as the cold start and RTI."""
    context = agents.ControllerContext.from_env(env)

    def fail_two(k, ctl):
        ctl.ships[0].force_failure = k in (3, 4)

    runs = {}
    for record in (True, False):
        ctl = MPCController(context, {"config": "mpc", "overrides": SQP_COLD_START, "record": record})
        runs[record] = (ctl, _run(ctl, env, BF6, 8, between=fail_two))
    assert np.array_equal(runs[True][1]["actions"], runs[False][1]["actions"])
    ctl = runs[True][0]
    rec = ctl.record(0).as_arrays()
    d = ctl.diagnostics()
    cold = "cold_failed" if d["cold_start_failures"] else "cold_sqp"  # the counters' account of the first plan
    assert [PATHS[p] for p in rec["path"]] == [cold, "rti", "rti", "qp_failed", "qp_failed", "rti", "rti", "rti"]
    assert list(rec["status"][3:5]) == ["forced failure"] * 2 and not rec["success"][3:5].any()
    assert np.all(rec["iterations"][3:5] == -1) and np.all(np.isnan(rec["kkt_residual"][3:5]))
    assert np.all(np.isfinite(rec["engine_load_ratio"][3:5]))  # the shifted plan's prediction
    assert d["fallbacks"] == d["failures"] == 2
    off = runs[False][0]
    assert off.ships[0].record is None
    with pytest.raises(RuntimeError, match="record: false"):
        off.record(0)
    with pytest.raises(IndexError):
        ctl.record(1)


def test_reset_empties_the_record(env):
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": SQP_COLD_START})
    _run(ctl, env, BF6, 3)
    record = ctl.record(0)
    assert len(record) == 3
    ctl.reset(1)
    assert len(record) == 0 and ctl.record(0) is record
    arrays = record.as_arrays()
    assert arrays["time_s"].shape == (0,) and arrays["engine_load_ratio"].shape == (0, ctl.config.intervals + 1)
    assert arrays["slack_constraint"].shape == (0,)
    run = _run(ctl, env, BF6, 2)
    assert np.array_equal(ctl.record(0).as_arrays()["time_s"], run["time_s"]) and run["time_s"][0] == 0.0


def test_an_empty_record_and_an_error_s_message_round_trip_through_the_csv(env, tmp_path):
    """An empty record (after reset) writes a header that reads back to empty arrays of the same types (status
    text, not float); a sample's status that is an exception's message with a comma, quotes, a CR-LF line break and
    non-ASCII text comes back as it was."""
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": SQP_COLD_START})
    message = 'error: rollout, "node 3"\r\nQ/Q_rated \u2192 inf'

    def raise_once(k, ctl):
        ship = ctl.ships[0]
        if k == 2:
            def broken(*args, **kwargs):
                raise FloatingPointError(message[len("error: "):])
            ship.planner.sh.evaluate = broken
        elif k == 3:
            del ship.planner.sh.evaluate  # the class's method again

    _run(ctl, env, BF6, 4, between=raise_once)
    rec = ctl.record(0).as_arrays()
    assert rec["status"][2] == message
    back = read_csv(ctl.record(0).to_csv(tmp_path / "error.csv"))
    assert list(back["status"]) == list(rec["status"])
    ctl.reset(1)
    empty = ctl.record(0).as_arrays()
    back = read_csv(ctl.record(0).to_csv(tmp_path / "empty.csv"))
    assert set(back) == set(empty)
    for key, value in empty.items():
        assert back[key].dtype == value.dtype and back[key].shape == value.shape, key


def test_the_csv_round_trips(bf6, tmp_path):
    ctl, _, rec = bf6
    path = ctl.record(0).to_csv(tmp_path / "record.csv")
    back = read_csv(path)
    assert set(back) == set(rec)
    for key, value in rec.items():
        assert back[key].dtype == value.dtype, key
        assert np.array_equal(back[key], value, equal_nan=value.dtype.kind == "f"), key
    header = path.read_text().splitlines()[0].split(",")
    assert "engine_load_ratio_12" in header and "slack_torque" in header and "constraint_corridor_port" in header
    with pytest.raises(ValueError, match="not an MPC record"):
        (tmp_path / "other.csv").write_text("a,b\n1,2\n")
        read_csv(tmp_path / "other.csv")


def test_the_plot_writes_a_png(bf6, tmp_path):
    import matplotlib.image

    ctl, _, _ = bf6
    path = ctl.record(0).plot(tmp_path / "record.png", title="BF 6")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = matplotlib.image.imread(path)
    assert image.shape[:2] == (11 * 90, 9 * 90)  # figsize 9 x 11 in at 90 dpi
    assert image[..., :3].std() > 0.05  # drawn, not blank
