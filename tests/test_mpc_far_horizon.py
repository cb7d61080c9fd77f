"""The MPC's far horizon (mpc.config ``prediction.quasi_steady_from_s``; mpc.prediction.Prediction.interval_expression):
the quasi-steady shaft and pod in coarse RK4 steps.

Checked against what does not share the code under test: the compiled far interval and its sensitivities against
the prediction's own interval function and central finite differences of it; the governor it settles against the
plant's numpy force code (ship.overload on the numpy path); the shaft's lag it drops against the PI loop's ramp
error by hand; its rollout against the full dynamics at a fine step; and a vessel whose engine does not hold its
set speed is refused."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mpc.config import load_mpc_config
from ship.configbase import ConfigError


@pytest.fixture(scope="module")
def far_build():
    """A 2.5 s near interval (4 steps of 0.625 s) and a 5 s far one (2 steps of 2.5 s)."""
    from mpc.controller import build_for
    from ship.model import load_model

    cfg = load_mpc_config("mpc", horizon_s=7.5, intervals=2, first_interval_s=2.5,
                          prediction={"quasi_steady_from_s": 2.5, "far_rk4_step_s": 2.5})
    return cfg, build_for(load_model("trawler"), cfg, 1.0)


def _settled(build, current_east: float = 0.3):
    """The prediction state and parameters of the settled tow (ship.trim) in calm water with a beam current."""
    from ship.layout import ENV_IDX, ENVIRONMENT
    from ship.trim import settle

    pred = build.pred
    env = np.zeros(len(ENVIRONMENT))
    env[ENV_IDX["pull"]], env[ENV_IDX["wave_tp"]], env[ENV_IDX["current_east"]] = build.model.default_pull, 10.0, current_east
    trim = settle(build.model, np.zeros(1), 1.5433, env[None, :].copy())
    return pred.from_plant(trim.state[0]), pred.parameters(env), env


def _inputs(pred, intervals: int) -> np.ndarray:
    U = np.zeros((intervals, pred.nu))
    U[:, pred.iu["delta_rate"]] = 0.01
    U[:, pred.iu["n_ref_rate"]] = 0.004
    U[:, pred.iu["force_x"]], U[:, pred.iu["force_y"]] = 2e4, 4e4
    return U


def test_the_config_marks_the_far_intervals_and_gives_them_the_coarse_step(far_build):
    cfg, build = far_build
    assert cfg.quasi_steady == (False, True) and cfg.rk4_steps == (4, 2)
    assert build.shooting.grid.quasi_steady == (False, True)
    assert load_mpc_config("mpc", prediction={"quasi_steady_from_s": None}).quasi_steady == (False,) * 16
    with pytest.raises(ConfigError, match="far_rk4_step_s"):
        load_mpc_config("mpc", prediction={"far_rk4_step_s": 0.5})


def test_the_far_interval_and_its_sensitivities_are_the_prediction_s(far_build):
    """F of the compiled far interval is Prediction.interval_function(5, 2, quasi_steady) at the node, and its A, B
    are central finite differences of that function (the settled ends' Jacobians chained with the steps')."""
    cfg, build = far_build
    pred, sh = build.pred, build.shooting
    x0, p, _ = _settled(build)
    U = _inputs(pred, 2)
    X = sh.rollout(x0, U, p)
    f = pred.interval_function(5.0, 2, True)
    np.testing.assert_allclose(X[2], np.asarray(f(X[1], U[1], p)).ravel(), rtol=1e-10, atol=1e-9)
    data = sh.evaluate(X, U, p, np.zeros(sh.n_cost))
    xs, us = pred.step_scales()
    A_fd, B_fd = np.zeros((pred.nx, pred.nx)), np.zeros((pred.nx, pred.nu))
    for j in range(pred.nx):
        e = np.zeros(pred.nx)
        e[j] = 1e-5 * xs[j]
        A_fd[:, j] = (np.asarray(f(X[1] + e, U[1], p)) - np.asarray(f(X[1] - e, U[1], p))).ravel() / (2 * e[j])
    for j in range(pred.nu):
        e = np.zeros(pred.nu)
        e[j] = 1e-5 * us[j]
        B_fd[:, j] = (np.asarray(f(X[1], U[1] + e, p)) - np.asarray(f(X[1], U[1] - e, p))).ravel() / (2 * e[j])
    # compared in the QP's scaled units (a step of each state and input's typical size)
    np.testing.assert_allclose(data["A"][1] * xs[None, :] / xs[:, None], A_fd * xs[None, :] / xs[:, None], atol=1e-6)
    np.testing.assert_allclose(data["B"][1] * us[None, :] / xs[:, None], B_fd * us[None, :] / xs[:, None], atol=1e-6)


def test_a_far_interval_starts_at_the_set_speed_and_ends_with_the_governor_at_the_plant_s_load(far_build):
    """The shaft at n = n_ref through the far interval (its rpm set point ramps: n ramps with it), and the governor's
    integral at the end equal to the engine's load there, (Q_prop + Q_PTO) of the plant's numpy force code
    (ship.overload.engine_load on the plant model), so the governor's demand equals the load as in steady running."""
    from ship.layout import IDX
    from ship.overload import engine_load

    cfg, build = far_build
    pred = build.pred
    x0, p, env = _settled(build)
    x0[pred.ix["n"]] -= 0.2  # a sagging shaft and a governor off its balance where the far interval starts
    x0[pred.ix["governor"]] *= 0.7
    U = _inputs(pred, 1)
    x1 = np.asarray(pred.interval_function(5.0, 2, True)(x0, U[0], p)).ravel()
    n_ref = x0[pred.ix["n_ref"]] + 5.0 * U[0, pred.iu["n_ref_rate"]]
    assert x1[pred.ix["n_ref"]] == pytest.approx(n_ref, rel=1e-12)
    assert x1[pred.ix["n"]] == pytest.approx(n_ref, rel=1e-12)
    plant = np.zeros((1, len(IDX)))
    for name in pred.state_names:
        plant[0, IDX[name]] = x1[pred.ix[name]]
    plant[0, IDX["n_2"]] = x1[pred.ix["n"]]
    load = engine_load(build.model, plant, env[None, :])[0]
    # within the smoothing of the prediction's primitives (abs, fmin rounded over 1e-3: 1e-7 of the torque here)
    assert x1[pred.ix["governor"]] == pytest.approx(load * build.model.engine.rated_torque, rel=1e-6)


def test_the_lag_the_quasi_steady_shaft_drops_is_the_pi_loop_s_ramp_error():
    """Under a set point ramping at a (rev/s^2) the full shaft and PI governor (2 pi I n' = k_p e + g - Q(n), g' = k_i e,
    e = n_ref - n) follow with the steady error e = q a / k_i, q = dQ/dn the propeller's torque slope; the far horizon
    has e = 0. With the plant's numbers (k_i = 2 pi I / (tau T_i)) and q from a central difference of the plant's numpy
    torque, the full prediction's lag after 60 s of ramp matches it: the far horizon's error in n is this lag."""
    from mpc.prediction import Prediction
    from ship.layout import ENV_IDX, ENVIRONMENT, IDX
    from ship.model import load_model
    from ship.overload import engine_load
    from ship.trim import settle

    model = load_model("trawler")
    pred = Prediction(model)
    env = np.zeros(len(ENVIRONMENT))
    env[ENV_IDX["pull"]], env[ENV_IDX["wave_tp"]] = model.default_pull, 10.0
    trim = settle(model, np.zeros(1), 1.5433, env[None, :].copy())
    x0, p = pred.from_plant(trim.state[0]), pred.parameters(env)
    a = 0.002  # rev/s^2: 0.12 rpm/s
    u = np.zeros(pred.nu)
    u[pred.iu["n_ref_rate"]] = a
    x0[pred.ix["thrust"]] = 0.0
    step = pred.interval_function(0.125, 1)
    x = x0
    for _ in range(480):  # 60 s of ramp
        x = step(x, u, p)
    x = np.asarray(x).ravel()
    lag = x[pred.ix["n_ref"]] - x[pred.ix["n"]]

    def torque(n: float) -> float:
        s = trim.state.copy()
        for name in pred.state_names:
            s[0, IDX[name]] = x[pred.ix[name]]
        s[0, IDX["n"]] = s[0, IDX["n_2"]] = n
        return engine_load(model, s, env[None, :])[0] * model.engine.rated_torque

    n = x[pred.ix["n"]]
    q = (torque(n + 1e-4) - torque(n - 1e-4)) / 2e-4
    assert lag == pytest.approx(q * a / model.engine.ki, rel=0.05)
    assert lag > 0.0


def test_the_far_horizon_s_rollout_keeps_to_the_full_dynamics():
    """The shipped 300 s grid with its far horizon against the same grid with the full dynamics at 0.125 s steps, under a
    plan that turns (rudder ramps), changes rpm and swings the thruster's force, from the settled tow in a beam current:
    the ship and gear positions at 300 s within 2 m of each other (the gear answers the ship over its ~300 s, so this
    bounds what the plan's cost sees), the heading within 0.5 deg. The error is the shaft's dropped lag and the far
    step's truncation; the near horizon keeps the full dynamics (its nodes agree to 1 cm)."""
    import casadi as ca

    from mpc.controller import build_for
    from ship.model import load_model

    cfg = load_mpc_config("mpc")
    build = build_for(load_model("trawler"), cfg, 1.0)
    pred, far = build.pred, build.shooting
    xs, us, ps = pred.symbols()
    h = ca.SX.sym("h")
    step = ca.Function("fine_step", [xs, us, ps, h], [pred.rk4_step(xs, us, ps, h)])  # the full dynamics, CasADi's VM
    x0, p, _ = _settled(build)
    N = far.grid.intervals
    U = np.zeros((N, pred.nu))
    U[:, pred.iu["delta_rate"]] = 0.004 * np.sin(np.arange(N))
    U[:, pred.iu["n_ref_rate"]] = 0.003 * np.cos(np.arange(N))
    angle = np.linspace(0.5, 2.5, N)
    U[:, pred.iu["force_x"]], U[:, pred.iu["force_y"]] = 5e4 * np.cos(angle), 5e4 * np.sin(angle)
    Xf, z = [x0], x0
    for k, length in enumerate(far.grid.lengths):
        m = math.ceil(length / 0.125)
        for _ in range(m):
            z = step(z, U[k], p, length / m)
        Xf.append(np.asarray(z).ravel())
    Xf, Xr = np.array(Xf), far.rollout(x0, U, p)
    ix = pred.ix
    near = ~np.concatenate([[False], np.asarray(far.grid.quasi_steady)]) | (np.arange(N + 1) == 0)
    for a, b in (("x", "y"), ("gear_x", "gear_y")):
        error = np.hypot(Xr[:, ix[a]] - Xf[:, ix[a]], Xr[:, ix[b]] - Xf[:, ix[b]])
        assert error[near].max() < 0.01
        assert error.max() < 2.0
    assert np.degrees(np.abs(Xr[:, ix["psi"]] - Xf[:, ix["psi"]]).max()) < 0.5
    assert np.hypot(Xf[-1, ix["x"]] - Xf[0, ix["x"]], Xf[-1, ix["y"]] - Xf[0, ix["y"]]) > 300.0  # it went somewhere


def test_a_vessel_whose_engine_does_not_hold_its_set_speed_is_refused_a_far_horizon():
    from mpc.prediction import Prediction
    from mpc.shooting import Grid, ShootingFunction
    from ship.model import load_model
    from ship.config import load_vessel_config

    cfg = load_vessel_config("trawler")
    engine = cfg.engine.model_copy(update={"mode": "constant_torque"})
    model = load_model(cfg.model_copy(update={"engine": engine}))
    with pytest.raises(ValueError, match="quasi_steady_from_s.*constant_rpm.*constant_torque"):
        ShootingFunction(Prediction(model), Grid((5.0, 10.0), (8, 2), (False, True)), name="mpc_far_refused")
    with pytest.raises(ValueError, match="one of each per interval"):
        Grid((5.0, 10.0), (8, 2), (False,))
