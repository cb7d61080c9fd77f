"""The MPC (issue 10 item 1): configs, the exact soft constraints, the fallback of a failed or late solve, the
controller behind the agents interface, and the cheap import."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from mpc.record import PATHS

from mpc.config import load_mpc_config
from mpc.planner import slack_penalties
from ship.configbase import CONFIG_ROOT, ConfigError
from ship.model import load_model

BASE = CONFIG_ROOT / "mpc" / "mpc.yaml"


# ------------------------------------------------------------------------------------------ configs
def _write(tmp_path, text: str):
    path = tmp_path / "bad.yaml"
    path.write_text(open(BASE).read() + "\n" + text)
    return path


@pytest.mark.parametrize("text, key", [
    ("horizon_s: 0", "horizon_s"),
    ("intervals: 0", "intervals"),
    ("weights: {speed: -1.0}", "weights.speed"),
    ("constraints: {torque_margin: 0.5}", "constraints.torque_margin"),
    ("constraints: {torque_margin: -0.01}", "constraints.torque_margin"),
    ("solver: {time_budget_s: 0}", "solver.time_budget_s"),
    ("prediction: {rk4_step_s: 7.0}", "prediction.rk4_step_s"),
    ("unknown_key: 1", "unknown_key"),
])
def test_a_bad_mpc_config_names_the_file_and_the_key(tmp_path, text, key):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_mpc_config(path)
    assert str(path) in str(err.value) and f"'{key}" in str(err.value)


def test_the_shipped_configs_are_the_constrained_and_unconstrained_variants():
    constrained, free = load_mpc_config("mpc"), load_mpc_config("mpc_unconstrained")
    assert constrained.constraints.torque and not free.constraints.torque
    assert constrained.horizon_s >= 60 and constrained.interval_s == 5.0
    # everything but the torque constraint, the name and the description is the same
    a, b = constrained.model_dump(), free.model_dump()
    for d in (a, b):
        d["constraints"].pop("torque"), d.pop("name"), d.pop("description")
    assert a == b


def test_importing_mpc_loads_no_solver():
    """``import mpc`` is its docstring; the config module needs ship's config base only (no prediction, no solver modules)."""
    code = ("import sys, mpc; assert 'casadi' not in sys.modules; import mpc.config; "
            "assert not {'mpc.prediction', 'mpc.shooting', 'mpc.qp', 'mpc.nlp'} & set(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)


# ------------------------------------------------------------------------------------------ one ship's MPC
# one ship's MPC mechanics (the QP, the penalties, the fallbacks, the counters) on the 60 s horizon with the IPOPT
# cold start it was built with: nothing here depends on the horizon's length (the 300 s one: tests/test_mpc_grid.py,
# tests/test_mpc_closed_loop.py), and IPOPT on it takes minutes
SHORT = {"horizon_s": 60.0, "intervals": 12, "first_interval_s": None, "solver": {"cold_start": "ipopt"}}


def _short(**overrides) -> dict:
    merged = {**SHORT, **overrides}
    merged["solver"] = {**SHORT["solver"], **overrides.get("solver", {})}
    return merged


@pytest.fixture(scope="module")
def build():
    from mpc.controller import build_for

    return build_for(load_model("trawler"), load_mpc_config("mpc", **_short()), 1.0)


def _ship(build, **overrides):
    from mpc.controller import ShipMpc, TaskLimits

    config = load_mpc_config("mpc", **_short(**overrides))
    return ShipMpc(build, config, TaskLimits(speed=1.5433, corridor=157.2, dt=1.0, rpm_low=76 / 60, rpm_high=100 / 60))


def _measurement(e: float = 5.0) -> tuple[dict, tuple]:
    """A trawler on the line's course 5 m to starboard at 3 kn through the water in a 0.3 m/s head current."""
    y = {"x": 0.0, "y": e, "psi": 0.0, "u": 1.5433 - 0.3, "v": 0.0, "r": 0.0, "u_water": 1.5433, "n": 88 / 60,
         "shaft_torque_ratio": 0.90, "delta": 0.0, "azimuth": 0.0, "thrust": 0.0}
    return y, (15.0, 0.5)


@pytest.fixture(scope="module")
def running(build):
    """A ship MPC after its cold start and a few samples (the plan the QP tests start from)."""
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    for _ in range(4):
        ship.step(y, wind)
    assert ship.diagnostics()["fallbacks"] == 0
    return ship


def _qp_at(ship, torque_limit: float | None = None):
    from mpc.planner import node_cost_parameters

    pl, obs = ship.planner, ship.observer
    env = obs.known_environment(ship.pull)
    p = obs.parameters(env)
    x = obs.prediction_state()
    refs = ship.references(x, env, p)
    if torque_limit is not None:
        refs["torque_limit"] = torque_limit
    c = node_cost_parameters(ship.config, ship.build.grid.lengths, refs)
    X, U = pl.X.copy(), pl.U.copy()
    data = ship.build.shooting.evaluate(X, U, p, c)
    data["r_N"], data["Jr_N"] = data["r_N"] * pl.terminal_factor, data["Jr_N"] * pl.terminal_factor
    return pl, data, X, U, x


def _tight_qp(pl, penalty):
    """The planner's QP with L1 penalties ``penalty`` (one, or per slack), solved to residuals of 1e-8 (the RTI uses 1e-6)."""
    from mpc.qp import GaussNewtonQp

    x_scale, u_scale = pl.pred.step_scales()
    return GaussNewtonQp(pl.sh, penalty, pl.config.constraints.penalty_quadratic, 200, x_scale, u_scale,
                         pl.config.solver.proximal_weight, tolerance=1e-8)


def _active_set_solution(qp, data, X, U, x, bounds):
    """The same QP (slacks fixed at 0 by ``bounds``: the hard-constrained problem) solved by qpOASES, an active-set
    method that handles fixed variables exactly; returns an object with dX, dU like QpResult."""
    import casadi as ca
    from types import SimpleNamespace

    qp.solve(data, X, U, x, bounds)  # fills the QP's arrays (HPIPM's own answer is not used)
    a = qp.args
    ref = ca.conic("reference", "qpoases", {"h": qp.h_sp, "a": qp.a_sp}, {"printLevel": "none"})
    sol = ref(h=ca.DM(qp.h_sp, a["h"]), a=ca.DM(qp.a_sp, a["a"]), g=a["g"], lba=a["lba"], uba=a["uba"], lbx=a["lbx"], ubx=a["ubx"])
    w = np.asarray(sol["x"]).ravel()
    nb, N, nx, nu = qp.nx + qp.nv, qp.N, qp.nx, qp.nu
    W = w[:N * nb].reshape(N, nb)
    return SimpleNamespace(dX=np.vstack([W[:, :nx], w[N * nb:][None, :]]) * qp.dx, dU=W[:, nx:nx + nu] * qp.du,
                           S=W[:, nx + nu:].copy())


def test_the_l1_penalty_is_exact_on_a_feasible_active_constraint(running):
    """With the torque constraint binding (limit 0.02 below the plan's torque at node 1), the soft QP's solution is the
    hard-constrained QP's; a penalty below the constraint's multiplier would not be (the softening then gives)."""
    from mpc.shooting import CONSTRAINTS

    pl, data, X, U, x = _qp_at(running, torque_limit=0.0)
    limit = float(data["g"][1, CONSTRAINTS.index("torque")]) - 0.02  # g = Q / Q_rated - limit, here with limit 0
    pl, data, X, U, x = _qp_at(running, torque_limit=limit)
    bounds = pl.qp_bounds(x, np.zeros(len(CONSTRAINTS)))
    qp = _tight_qp(pl, slack_penalties(pl.config))
    # the penalty's exactness is a property of the problem: compare soft and hard with an active-set solver (exact
    # at the bounds), then check that the RTI's interior-point solver finds the soft problem's solution
    soft = _active_set_solution(qp, data, X, U, x, bounds)
    hard = _active_set_solution(qp, data, X, U, x, dict(bounds, slack_upper=0.0))
    assert np.abs(soft.S).max() < 1e-9  # the softening did not give
    x_scale, u_scale = pl.pred.step_scales()  # steps compared in the QP's scaled units (each over its typical step)
    assert np.abs((soft.dU - hard.dU) / u_scale).max() < 1e-7
    assert np.abs((soft.dX - hard.dX) / x_scale).max() < 1e-7
    ipm = qp.solve(data, X, U, x, bounds)
    assert ipm.success and np.abs((ipm.dU - soft.dU) / u_scale).max() < 3e-3  # IPM residuals 1e-8; measured 5e-4
    # the constraint binds: without it the step is another one
    free = _active_set_solution(qp, data, X, U, x, dict(bounds, constraint_upper=np.where(np.array(CONSTRAINTS) == "torque", 1e8, 0.0)))
    assert np.abs((free.dU - hard.dU) / u_scale).max() > 0.05
    # and a penalty far below the multiplier lets the constraint go: the exactness needs rho above it
    slack = _tight_qp(pl, 1e-6).solve(data, X, U, x, bounds)
    assert slack.success and slack.S.max() > 1e-4


def test_non_finite_shooting_data_is_a_failed_qp_without_a_solver_call_or_warning(running):
    """A rollout that overflowed (an inf in one node's prediction) poses no QP: solve() returns a failure with zero
    steps (the planner then falls back to its plan) instead of handing inf - inf to HPIPM with a RuntimeWarning."""
    import warnings

    from mpc.qp import NONFINITE

    pl, data, X, U, x = _qp_at(running)
    bounds = pl.qp_bounds(x, np.zeros(data["g"].shape[1]))
    for key in ("F", "Jr_x"):
        bad = dict(data, **{key: data[key].copy()})
        bad[key].flat[3] = np.inf
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            res = pl.qp.solve(bad, X, U, x, bounds)
        assert not res.success and res.status == NONFINITE and res.iterations == 0
        assert not res.dX.any() and not res.dU.any() and res.dX.shape == X.shape and res.dU.shape == U.shape
    assert pl.qp.solve(data, X, U, x, bounds).success  # the same QP with finite data is solved


def test_a_qp_the_solver_does_not_finish_is_a_failure_even_with_a_finite_step(running):
    """HPIPM stopped at its iteration cap (1 iteration) returns a finite but unconverged step: the QP is a failure
    (the planner falls back), not an accepted step."""
    from mpc.qp import GaussNewtonQp
    from mpc.shooting import CONSTRAINTS

    pl, data, X, U, x = _qp_at(running)
    bounds = pl.qp_bounds(x, np.zeros(len(CONSTRAINTS)))
    x_scale, u_scale = pl.pred.step_scales()
    capped = GaussNewtonQp(pl.sh, slack_penalties(pl.config), pl.config.constraints.penalty_quadratic, 1, x_scale,
                           u_scale, pl.config.solver.proximal_weight, tolerance=1e-12)
    res = capped.solve(data, X, U, x, bounds)
    assert np.isfinite(res.dU).all() and not res.success and res.iterations == 1


def test_the_penalty_leaves_a_problem_with_inactive_constraints_unchanged(running):
    from mpc.shooting import CONSTRAINTS

    pl, data, X, U, x = _qp_at(running, torque_limit=2.0)
    bounds = pl.qp_bounds(x, np.zeros(len(CONSTRAINTS)))
    qp = _tight_qp(pl, slack_penalties(pl.config))
    soft = _active_set_solution(qp, data, X, U, x, bounds)
    none = _active_set_solution(qp, data, X, U, x, dict(bounds, constraint_upper=np.full(len(CONSTRAINTS), 1e8)))
    x_scale, u_scale = pl.pred.step_scales()
    assert np.abs(soft.S).max() < 1e-9
    assert np.abs((soft.dU - none.dU) / u_scale).max() < 1e-7


def test_a_forced_solver_failure_applies_the_shifted_plan_and_is_counted(build):
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    for _ in range(3):
        ship.step(y, wind)
    before = ship.diagnostics()
    accepted = ship.planner.U.copy()  # the last accepted plan's inputs, one per 5 s interval
    ship.force_failure = True
    for k in range(1, 8):
        commands = ship.step(y, wind)
        x = ship.last_x
        # k samples after the last accepted plan, the applied inputs are that plan's at t = k s (interval k // 5)
        planned = accepted[k // 5]
        assert commands["delta_cmd"] == pytest.approx(x[ship.pred.ix["delta"]] + planned[ship.pred.iu["delta_rate"]] * 1.0)
        assert commands["n_cmd"] == pytest.approx(x[ship.pred.ix["n_ref"]] + planned[ship.pred.iu["n_ref_rate"]] * 1.0)
        force = planned[ship.pred.iu["force_x"]], planned[ship.pred.iu["force_y"]]
        assert commands["thrust_cmd"] == pytest.approx(math.hypot(*force))
        if math.hypot(*force) > 0.02 * 175e3:  # above the deadband the pod points the planned force's way
            assert commands["azimuth_cmd"] == pytest.approx(math.atan2(force[1], force[0]))
    after = ship.diagnostics()
    assert after["failures"] - before["failures"] == 7 and after["fallbacks"] - before["fallbacks"] == 7
    ship.force_failure = False
    ship.step(y, wind)
    assert ship.diagnostics()["failures"] == after["failures"]  # it recovers at once


def test_repeated_fallbacks_find_the_plan_afresh(build):
    """With a time budget no solve meets, every RTI sample falls back; after ``recover_after_fallbacks`` of them in a
    row the cold start (which no budget bounds) finds the plan again, and the count starts over."""
    ship = _ship(build, solver={"cold_start": "sqp", "time_budget_s": 1e-9, "recover_after_fallbacks": 3})
    y, wind = _measurement()
    for _ in range(8):  # the cold start, then 7 samples: timeouts at 2, 3, 4 (recovery), 5, 6, 7 (recovery), 8
        ship.step(y, wind)
    d = ship.diagnostics()
    assert d["recoveries"] == 2 and d["cold_starts"] == 3 and d["timeouts"] == 7
    fresh = {PATHS.index("cold_sqp"), PATHS.index("cold_failed")}  # the cold start's plan, converged or not
    assert {ship.record.as_arrays()["path"][k] for k in (3, 6)} <= fresh


@pytest.mark.parametrize("extra", [0, 2])
def test_a_far_from_converged_sample_iterates_on(build, extra):
    """With the step tolerance at 1e-9 every RTI sample is "far from converged": with extra iterations allowed each
    takes them (counted, its path still rti, its commands finite), without them none does."""
    ship = _ship(build, solver={"cold_start": "sqp", "extra_iterations": extra, "step_tolerance": 1e-9})
    y, wind = _measurement()
    for _ in range(4):  # the cold start and three RTI samples
        commands = ship.step(y, wind)
    assert ship.diagnostics()["extra_iteration_samples"] == (3 if extra else 0)
    assert all(np.isfinite(v) for v in commands.values())
    assert list(ship.record.as_arrays()["path"][1:]) == [PATHS.index("rti")] * 3


def test_a_solve_over_its_time_budget_is_discarded_and_counted(build):
    ship = _ship(build, solver={"cold_start": "sqp", "time_budget_s": 1e-9})
    y, wind = _measurement()
    for _ in range(3):
        ship.step(y, wind)
    d = ship.diagnostics()
    assert d["timeouts"] == 2 and d["fallbacks"] == 2 and d["failures"] == 0


def test_an_exception_inside_a_sample_never_escapes(build, monkeypatch):
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    ship.step(y, wind)

    def broken(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(ship.planner.sh, "evaluate", broken)
    commands = ship.step(y, wind)
    assert ship.diagnostics()["failures"] == 1 and all(math.isfinite(v) for v in commands.values())
    monkeypatch.undo()
    bad = dict(y, u=math.nan)
    commands = ship.step(bad, wind)
    assert ship.diagnostics()["errors"] == 1 and all(math.isfinite(v) for v in commands.values())
    ship.step(y, wind)
    assert np.isfinite(ship.observer.z).all()


# ------------------------------------------------------------------------------------------ agents interface
def test_the_mpc_controller_steers_a_batch_in_the_env():
    import agents
    from agents.base import instrument_info, reset_instruments
    from agents.mpc_controller import MPCController
    from envs.vector import TrackKeepingVectorEnv
    from tests.presets import FAST_MPC

    env = TrackKeepingVectorEnv(2, config="trackkeeping", time_limit_s=100.0)
    obs, _ = env.reset(seed=3, options={"weather": {"scenario": "bf6", "wind_from_deg": 90.0, "wave_from_deg": 90.0,
                                                    "current_from_deg": 90.0}})
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": FAST_MPC})
    ctl.reset(2)
    info = reset_instruments(env)
    for _ in range(40):
        actions = ctl.act(obs, info)
        assert actions.shape == (2, 4) and actions.dtype == np.float32 and np.all(np.abs(actions) <= 1.0)
        obs, _, terminated, truncated, step_info = env.step(actions)
        info = instrument_info(step_info)
        assert not terminated.any()
    d = ctl.diagnostics()
    assert d["samples"] == 80 and d["fallbacks"] == 0 and d["cold_starts"] == 2
    assert ctl.last_decision_s.shape == (2,) and np.all(ctl.last_decision_s > 0)
    # BF 6 from the beam sets the ships 1 m/s to port while they turn 40 deg into it (measured: 12 m to starboard at
    # the start, 20 m to port after 40 s, then back on the line): far inside the 157 m corridor
    assert np.all(np.abs(step_info["cross_track_m"]) < 50.0), step_info["cross_track_m"]
    # a ship whose episode the runner has ended (Controller.end_episodes) is no longer solved for or counted
    ctl.end_episodes(np.array([True, False]))
    samples = [ship.diagnostics()["samples"] for ship in ctl.ships]
    for _ in range(3):
        actions = ctl.act(obs, info)
        obs, _, _, _, step_info = env.step(actions)
        info = instrument_info(step_info)
    assert [ship.diagnostics()["samples"] for ship in ctl.ships] == [samples[0], samples[1] + 3]
    assert np.all(actions[0] == 0.0) and ctl.last_decision_s[0] == 0.0 and ctl.last_decision_s[1] > 0.0
    with pytest.raises(ValueError, match=r"end_episodes: expected a bool mask of shape \(2,\)"):
        ctl.end_episodes(np.array([True]))
    ctl.reset(2)  # a new episode: every ship is solved for again
    ctl.act(obs, info)
    assert all(ship.diagnostics()["samples"] == 1 for ship in ctl.ships)


def test_ipopt_is_the_robust_alternative_for_every_sample(build):
    """solver.mode ipopt solves the full NLP each sample (seconds each: not real time) with the same fallback.
    (IPOPT's limited-memory Hessian needs 71 iterations from the SQP's cold-start plan on the force-vector problem,
    where 40 were enough before it: the slew and hold of mpc.prediction are more curved than a bilinear term.)"""
    ship = _ship(build, solver={"mode": "ipopt", "ipopt_max_iter": 150, "time_budget_s": 60.0})
    y, wind = _measurement()
    for _ in range(2):
        commands = ship.step(y, wind)
    d = ship.diagnostics()
    assert d["solves"] == 1 and d["fallbacks"] == 0 and d["cold_start_failures"] == 0
    assert all(math.isfinite(v) for v in commands.values())
    # it steers towards the line: from 5 m to starboard, the plan's cross-track error at the horizon's end is smaller
    assert abs(ship.planner.X[-1, ship.pred.ix["y"]]) < 4.0


def test_a_new_leg_re_expresses_the_estimate_and_the_plan_without_moving_them(build):
    """On a leg change the estimate (position, heading, gear, current, wind) and the plan's nodes are the same
    earth-frame quantities written in the new leg's track frame (north = x cos chi - y sin chi + start)."""
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    for _ in range(3):
        ship.step(y, wind)
    # a first leg that neither starts at the origin nor runs north, so that every term of the frame change counts
    old, new = (150.0, -40.0, math.radians(-30.0)), (600.0, 35.0, math.radians(20.0))
    obs, iz, ix = ship.observer, ship.observer.iz, ship.pred.ix

    def earth(frame, z, index):
        n0, e0, chi = frame
        c, s = math.cos(chi), math.sin(chi)
        return (np.array([n0 + z[index["x"]] * c - z[index["y"]] * s, e0 + z[index["x"]] * s + z[index["y"]] * c,
                          n0 + z[index["gear_x"]] * c - z[index["gear_y"]] * s,
                          e0 + z[index["gear_x"]] * s + z[index["gear_y"]] * c, z[index["psi"]] + chi]),
                np.array([z[index["current_north"]] * c - z[index["current_east"]] * s,
                          z[index["current_north"]] * s + z[index["current_east"]] * c]) if "current_north" in index else None)

    before, current_before = earth(old, obs.z.copy(), iz)
    node_before, _ = earth(old, ship.planner.X[6].copy(), ix)
    wind_before = ship.observer.wind.speed_and_from()
    ship.change_leg(old, new)
    after, current_after = earth(new, obs.z, iz)
    node_after, _ = earth(new, ship.planner.X[6], ix)
    assert np.allclose(before, after) and np.allclose(current_before, current_after) and np.allclose(node_before, node_after)
    speed, source = ship.observer.wind.speed_and_from()
    assert speed == pytest.approx(wind_before[0]) and source == pytest.approx(wind_before[1] - (new[2] - old[2]))
    assert ship.diagnostics()["leg_changes"] == 1
    ship.change_leg(new, old)  # and back: the old frame's numbers again, counted as a second change
    assert np.allclose(earth(old, obs.z, iz)[0], before) and ship.diagnostics()["leg_changes"] == 2


def test_the_plan_s_positions_are_its_nodes_in_the_leg_frame(build):
    """planned_positions: None before the first sample; then the plan's x, y, gear_x, gear_y at every node (copies,
    so a caller cannot move the plan)."""
    ship = _ship(build, solver={"cold_start": "sqp"})
    assert ship.planned_positions() is None
    y, wind = _measurement()
    ship.step(y, wind)
    plan = ship.planned_positions()
    assert set(plan) == {"x", "y", "gear_x", "gear_y"}
    for name, column in plan.items():
        assert np.array_equal(column, ship.planner.X[:, ship.pred.ix[name]])
        assert column.shape == (ship.planner.X.shape[0],)
    assert plan["y"][0] == pytest.approx(y["y"], abs=1.0)  # the first node is the present, 5 m to starboard
    plan["x"][:] = 1e6
    assert not np.any(ship.planner.X[:, ship.pred.ix["x"]] == 1e6)


def _raising(*args, **kwargs):
    raise FloatingPointError("overflow in the rollout")  # not a solver error the planner counts: it escapes to step()


def test_an_error_in_the_first_sample_holds_the_measured_actuators(build):
    """With no plan yet, a sample that fails (here a non-finite log) holds the actuators where they are measured: the
    rudder and the pod at their angles, the thruster at its force, and the rpm at the middle of the task's range
    (76-100 rpm: 88 rpm)."""
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    commands = ship.step(dict(y, u=math.nan, delta=0.1, azimuth=0.5, thrust=20e3), wind)
    assert ship.diagnostics()["errors"] == 1 and ship.diagnostics()["fallbacks"] == 1
    assert commands["delta_cmd"] == pytest.approx(0.1)
    assert commands["n_cmd"] == pytest.approx(88 / 60)
    assert commands["thrust_cmd"] == pytest.approx(20e3)
    assert commands["azimuth_cmd"] == pytest.approx(0.5)


def test_errors_after_the_first_plan_apply_the_shifted_plan_from_the_measured_actuators(build, monkeypatch):
    """A sample that raises after a plan exists applies that plan shifted by the samples since it was accepted (k
    samples later its inputs at t = k s, interval k // 5), shifted exactly once a sample whether the error came
    before the plan's shift (a non-finite log, samples 1-3) or after it (the rollout, samples 4-7), from the
    measured rudder."""
    ship = _ship(build, solver={"cold_start": "sqp"})
    y, wind = _measurement()
    for _ in range(3):
        ship.step(y, wind)
    accepted = ship.planner.U.copy()
    iu = ship.pred.iu
    rpm_set = ship.last_x[ship.pred.ix["n_ref"]]  # the last good estimate's set point: a failed sample keeps it
    for k in range(1, 8):
        if k == 4:
            monkeypatch.setattr(ship.planner.sh, "evaluate", _raising)
        measured = dict(y, delta=0.05, u=math.nan if k < 4 else y["u"])  # the rudder measured off the estimate
        commands = ship.step(measured, wind)
        planned = accepted[k // 5]
        assert commands["delta_cmd"] == pytest.approx(0.05 + planned[iu["delta_rate"]] * 1.0), k
        assert commands["thrust_cmd"] == pytest.approx(math.hypot(planned[iu["force_x"]], planned[iu["force_y"]])), k
        assert commands["n_cmd"] == pytest.approx(rpm_set + planned[iu["n_ref_rate"]] * 1.0), k
    assert ship.diagnostics()["errors"] == 7


@pytest.mark.parametrize("horizon", ["60 s", "300 s"])
def test_the_cold_start_converges(horizon):
    """The episode's first plan is SQP iterations until the input steps are below 1e-3 of their ranges
    (mpc.planner.Planner.converge, 60 at most). With the thruster's (thrust, azimuth rate) as inputs it never did
    (BF 8 beam, seed 0, the 60 s and the 300 s horizon alike: from the second iteration on the thrust command stepped
    by its 60 kN step limit and the azimuth rate by its 0.2 rad limit, back and forth, for all 60 iterations: at zero
    thrust the azimuth has no gradient, issue 18). With the commanded force vector as the thruster's inputs and each
    input's trust region halving when its step reverses, it converges (here in 20-30 iterations; 11 of 16 random
    BF 6-9 conditions on the 300 s horizon, median 35)."""
    import agents
    from agents.base import reset_instruments
    from agents.mpc_controller import MPCController
    from envs.vector import TrackKeepingVectorEnv
    from tests.presets import FAST_MPC

    env = TrackKeepingVectorEnv(1, config="trackkeeping", time_limit_s=100.0)
    obs, _ = env.reset(seed=0, options={"weather": {"scenario": "bf8", "wind_from_deg": 90.0, "wave_from_deg": 90.0,
                                                    "current_from_deg": 90.0}})
    overrides = FAST_MPC if horizon == "60 s" else {}  # the shipped config's 300 s horizon
    ctl = MPCController(agents.ControllerContext.from_env(env), {"config": "mpc", "overrides": overrides})
    ctl.reset(1)
    ctl.act(obs, reset_instruments(env))
    d = ctl.diagnostics()
    assert d["cold_starts"] == 1
    assert d["cold_start_failures"] == 0, "the cold start's SQP did not converge in its iteration cap"
