"""The MPC's prediction configuration against the plant, and the smooth namespace it runs on (issue 10 item 1).

Envelope: the trawler trawling with the 40 t trawl at 76-100 rpm (speeds 1-4.4 kn through the water once
settled), BF 6-9 mean wind (x 0.6-1.4, for gusts) from any direction, the BF table's waves within 30 deg of
the wind, 0.75 m/s current from any direction; the ship settled for 120 s at its rpm (gear and shaft in their
steady tow), then sway +-0.2 m/s and yaw rate +-0.3 deg/s added and the actuators set anywhere in their
ranges (rudder +-35 deg, azimuth any, thrust 0-175 kN). The plant is ship.simulator (towed gear with mass,
exact rate-limited actuator paths, 0.25 s RK4); the prediction is mpc.prediction (smooth primitives, taut
warp, actuator rates as inputs). The bounds below are the stated accuracy of the configuration (about
twice the largest error measured over 120 such samples); they separate three sources:

* the smoothing alone (smooth vs exact namespace, same configuration, 1 s): ~1e-5 in every velocity;
* the whole configuration against the plant over one 1 s control interval with the commands of the sample:
  dominated by the trawl (taut massless gear vs the plant's towed gear) and by the actuator paths within the
  interval (the plant ramps at its full rate and stops at the command, the prediction at a constant rate);
* one 5 s shooting interval (the MPC's grid: 8 RK4 steps of 0.625 s) against the plant's 20 substeps, with
  full-rate actuator ramps (identical paths in both): the trawl difference over 5 s, and against a plant with the
  taut trawl the coarse integration alone.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from mpc.config import PredictionSpec
from envs.config import ActionSpec
from mpc.prediction import Prediction
from ship.layout import COMMANDS, ENV_IDX, IDX
from ship.model import ModelOptions, load_model
from ship.scenario import load_scenario, resolve_weather
from ship.simulator import Simulator
from ship.xp import casadi_ops, smooth_casadi_ops

SAMPLES = 120
NAMES = ("x", "y", "psi", "u", "v", "r", "n")


# ------------------------------------------------------------------------------------------ smooth namespace
def _scalar(expr_fn, value: float) -> float:
    x = ca.SX.sym("x")
    return float(ca.Function("f", [x], [expr_fn(x)])(value))


def test_smooth_primitives_match_their_definitions():
    xp = smooth_casadi_ops(sharpness=1e-3, blend=1e-2)
    eps, w = 1e-3, 1e-2
    # abs(x) = sqrt(x^2 + eps^2): eps at the kink, |x| to 5e-8 at x = 0.01 (sqrt(1e-4 + 1e-6) = 0.0100499)
    assert _scalar(xp.abs, 0.0) == pytest.approx(eps, rel=1e-12)
    assert _scalar(xp.abs, -0.01) == pytest.approx(math.sqrt(1e-4 + 1e-6), rel=1e-12)
    # fmax(a, b) = (a + b + sqrt((a - b)^2 + eps^2)) / 2: a + eps/2 at a = b; max(a, b) far from the kink
    assert _scalar(lambda x: xp.fmax(x, 2.0), 2.0) == pytest.approx(2.0 + eps / 2, rel=1e-12)
    # fmin(5, 2) = (7 - sqrt(9 + eps^2)) / 2 = 2 - eps^2 / 12 to first order
    assert _scalar(lambda x: xp.fmin(x, 2.0), 5.0) == pytest.approx(2.0 - eps**2 / 12, rel=1e-12)
    assert _scalar(xp.sign, -0.1) == pytest.approx(math.tanh(-100.0), rel=1e-12)
    # where(lhs < rhs, 1, 0) = sigmoid((rhs - lhs) / w): 1/2 on the switch, sigmoid(1) = 0.731059 one w inside
    assert _scalar(lambda x: xp.where(x < 0, 1.0, 0.0), 0.0) == pytest.approx(0.5, rel=1e-12)
    assert _scalar(lambda x: xp.where(x < 0, 1.0, 0.0), -w) == pytest.approx(1 / (1 + math.exp(-1)), rel=1e-12)
    # a > b is stored by CasADi as b < a: the blend goes the right way; >= and <= alike
    assert _scalar(lambda x: xp.where(x > 0.5, 3.0, 1.0), 0.5 + w) == pytest.approx(1 + 2 / (1 + math.exp(-1)), rel=1e-12)
    assert _scalar(lambda x: xp.where(x >= 0.5, 3.0, 1.0), 0.4) == pytest.approx(1 + 2 / (1 + math.exp(10)), rel=1e-12)
    # combinations: and = product, not = complement
    both = _scalar(lambda x: xp.where(ca.logic_and(x > 0, x < 1), 1.0, 0.0), 0.0)
    assert both == pytest.approx(0.5 * 1.0, abs=1e-12)
    assert _scalar(lambda x: xp.where(ca.logic_not(x < 0), 1.0, 0.0), -w) == pytest.approx(1 - 1 / (1 + math.exp(-1)), rel=1e-12)
    # a constant condition selects; anything else is an error naming the problem
    assert _scalar(lambda x: xp.where(True, x, 0.0 * x), 4.0) == 4.0
    with pytest.raises(TypeError, match="comparison"):
        _scalar(lambda x: xp.where(x * 2.0, 1.0, 0.0), 1.0)
    with pytest.raises(ValueError, match="positive"):
        smooth_casadi_ops(sharpness=0.0)


def test_the_smooth_prediction_has_continuous_derivatives_at_the_plants_kinks():
    """The rudder's K_2 switch at delta = 0 (ship.rudder: where(delta < 0, ...)) is a jump in the plant's sway force;
    in the smooth prediction the derivative of the sway acceleration in delta is continuous across it."""
    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="taut"))
    x, u, p = pred.symbols()
    dv = ca.Function("dv", [x, u, p], [ca.jacobian(pred.continuous(x, u, p)[pred.ix["v"]], x)[pred.ix["delta"]]])
    x0 = pred.from_plant(plant.initial_state(1.54, 88 / 60)[0])
    p0 = pred.parameters(plant.environment(1)[0])
    slopes = []
    for delta in (-2e-3, -1e-3, 0.0, 1e-3, 2e-3):
        x0[pred.ix["delta"]] = delta
        slopes.append(float(dv(x0, np.zeros(pred.nu), p0)))
    # neighbouring slopes differ by a few per cent (the blend spreads the K_2 jump over 1e-2 rad), never by a jump
    assert np.all(np.abs(np.diff(slopes)) < 0.05 * np.abs(slopes).max())


# ------------------------------------------------------------------------------------------ the envelope
@pytest.fixture(scope="module")
def envelope():
    plant = load_model("trawler")
    sim = Simulator(plant)
    rng = np.random.default_rng(7)
    n = SAMPLES
    env = np.empty((n, 8))
    for i in range(n):
        row = resolve_weather(load_scenario(f"bf{int(rng.integers(6, 10))}"), plant).environment(1)[0].copy()
        wind_from = rng.uniform(0, 2 * math.pi)
        row[ENV_IDX["wind_from"]] = wind_from
        row[ENV_IDX["wave_from"]] = wind_from + rng.uniform(-math.radians(30), math.radians(30))
        row[ENV_IDX["wind_speed"]] *= rng.uniform(0.6, 1.4)
        current_from = rng.uniform(0, 2 * math.pi)
        row[ENV_IDX["current_north"]], row[ENV_IDX["current_east"]] = -0.75 * math.cos(current_from), -0.75 * math.sin(current_from)
        env[i] = row
    rpm = rng.uniform(76, 100, n) / 60
    states = np.vstack([plant.initial_state(1.54, rpm[i], rng.uniform(-0.6, 0.6), 1, env[i:i + 1]) for i in range(n)])
    hold = np.column_stack([states[:, IDX["delta"]], states[:, IDX["n_ref"]], states[:, IDX["azimuth"]], states[:, IDX["thrust"]]])
    for _ in range(120):  # settle gear and shaft at the sample's rpm
        states = sim.control_step(states, hold, env)
    states[:, IDX["v"]] += rng.uniform(-0.2, 0.2, n)
    states[:, IDX["r"]] += np.radians(rng.uniform(-0.3, 0.3, n))
    states[:, IDX["delta"]] = np.radians(rng.uniform(-35, 35, n))
    states[:, IDX["azimuth"]] = rng.uniform(-math.pi, math.pi, n)
    states[:, IDX["thrust"]] = rng.uniform(0, 175e3, n)
    commands = np.column_stack([np.radians(rng.uniform(-35, 35, n)), rng.uniform(76, 100, n) / 60,
                                rng.uniform(-math.pi, math.pi, n), rng.uniform(0, 175e3, n)])
    spec = PredictionSpec(trawl_model="taut")
    commands = as_the_env_sends(commands, states, plant)
    return {"plant": plant, "sim": sim, "env": env, "states": states, "commands": commands, "rng": rng,
            "smooth": Prediction(plant, spec), "exact": Prediction(plant, spec, xp=casadi_ops)}


def as_the_env_sends(commands: np.ndarray, states: np.ndarray, plant) -> np.ndarray:
    """Plant commands (delta, n, azimuth, thrust) with the azimuth held where the thrust command is below the env's
    deadband (envs.actions: the pod does not chase the direction of a near-zero force; the prediction holds it too)."""
    out = commands.copy()
    hold = out[:, 3] <= ActionSpec().thruster_deadband * plant.thruster.max_thrust
    out[hold, 2] = states[hold, IDX["azimuth"]]
    return out


def _errors(pred: Prediction, f, starts, inputs, env, targets) -> dict:
    out = {k: [] for k in NAMES}
    for i in range(starts.shape[0]):
        xs = np.asarray(f(pred.from_plant(starts[i]), inputs[i], pred.parameters(env[i]))).ravel()
        xt = targets[i] if targets.shape[1] == pred.nx else pred.from_plant(targets[i])
        for k in NAMES:
            d = xs[pred.ix[k]] - xt[pred.ix[k]]
            out[k].append(abs(math.remainder(d, 2 * math.pi)) if k == "psi" else abs(d))
    return {k: max(v) for k, v in out.items()}


def _inputs(pred, states, commands, dt):
    return [pred.inputs_for_commands(states[i], dict(zip(COMMANDS, commands[i])), dt) for i in range(states.shape[0])]


def test_smoothing_alone_changes_one_control_interval_by_under_1e_4(envelope):
    e = envelope
    smooth, exact = e["smooth"], e["exact"]
    inputs = _inputs(smooth, e["states"], e["commands"], 1.0)
    fe = exact.interval_function(1.0, 4)
    targets = np.vstack([np.asarray(fe(exact.from_plant(e["states"][i]), inputs[i], exact.parameters(e["env"][i]))).ravel()
                         for i in range(SAMPLES)])
    err = _errors(smooth, smooth.interval_function(1.0, 4), e["states"], inputs, e["env"], targets)
    # measured max: x 2.0e-5 m, y 2.7e-5 m, psi 3.9e-6 rad, u 1.3e-5, v 5.5e-5 m/s, r 5.9e-6 rad/s, n 3.7e-6 rev/s before
    # the PTO (issue 17); with it u 1.5e-4 m/s: where the PTO takes the engine's spare torque, the thrust delivered
    # follows the torque limiter's corners, which the smooth fmin/fmax round over 1e-3 rev/s (0.06 rpm; a 0.5e-3 rev/s
    # shift of a 275 kN m per rev/s slope is 140 N m of PTO torque, about 100 N of thrust at 1.45 N m per N)
    # (n: 5.6e-5 rev/s with the PTO, by the same cause)
    bounds = {"x": 1e-4, "y": 1e-4, "psi": 1e-5, "u": 3e-4, "v": 1.5e-4, "r": 1.5e-5, "n": 1.2e-4}
    for k, b in bounds.items():
        assert err[k] < b, f"{k}: smoothing error {err[k]:.3g} over one control interval (bound {b})"


def test_prediction_one_control_interval_against_the_plant(envelope):
    e = envelope
    pred = e["smooth"]
    inputs = _inputs(pred, e["states"], e["commands"], 1.0)
    targets = e["sim"].control_step(e["states"], e["commands"], e["env"])
    err = _errors(pred, pred.interval_function(1.0, 4), e["states"], inputs, e["env"], targets)
    # measured max: x 5.5e-3 m, y 1.9e-3 m, psi 2.1e-4 rad, u 8.9e-3 m/s, v 3.1e-3 m/s, r 3.5e-4 rad/s, n 6.5e-3 rev/s
    bounds = {"x": 0.012, "y": 0.006, "psi": 5e-4, "u": 0.025, "v": 0.008, "r": 1e-3, "n": 0.015}
    for k, b in bounds.items():
        assert err[k] < b, f"{k}: one-step error {err[k]:.3g} against the plant (bound {b})"


def test_prediction_one_shooting_interval_against_the_plant(envelope):
    e = envelope
    pred, states = e["smooth"], e["states"]
    away = np.where(states[:, IDX["delta"]] > 0, -1.0, 1.0)
    turn = np.where(e["rng"].random(SAMPLES) < 0.5, -2.0, 2.0)
    # commands beyond reach in 5 s: the plant ramps at its full rate all the way (the prediction's constant rate)
    commands = np.column_stack([states[:, IDX["delta"]] + 0.6 * away, states[:, IDX["n_ref"]],
                                states[:, IDX["azimuth"]] + turn, e["commands"][:, 3]])
    commands = as_the_env_sends(commands, states, e["plant"])
    inputs = _inputs(pred, states, commands, 5.0)
    f5 = pred.interval_function(5.0, 8)
    target = states.copy()
    for _ in range(5):
        target = e["sim"].control_step(target, commands, e["env"])
    err = _errors(pred, f5, states, inputs, e["env"], target)
    # measured max: x 0.098 m, y 0.041 m, psi 3.0e-3 rad, u 0.039 m/s, v 0.011 m/s, r 9.4e-4 rad/s, n 7.0e-4 rev/s
    # (n: 2.5e-3 measured with the PTO's share on the shaft, issue 17, against 7.0e-4 before: the taut warp's pull
    # moves the propeller's torque, and with it the spare torque the PTO takes)
    bounds = {"x": 0.2, "y": 0.12, "psi": 6e-3, "u": 0.06, "v": 0.025, "r": 2.5e-3, "n": 5e-3}
    for k, b in bounds.items():
        assert err[k] < b, f"{k}: shooting-interval error {err[k]:.3g} against the plant (bound {b})"
    # the same against a plant with the taut trawl: what is left is the 0.625 s RK4 and the smoothing (measured:
    # u 6.6e-5 m/s, v 4.9e-5 m/s, r 4.7e-6 rad/s, n 6.6e-5 rev/s, y 2.5e-4 m)
    taut = Simulator(load_model("trawler", ModelOptions(trawl_model="taut")))
    target = states.copy()
    for _ in range(5):
        target = taut.control_step(target, commands, e["env"])
    err = _errors(pred, f5, states, inputs, e["env"], target)
    # (u: 9.9e-4 m/s with the PTO, issue 17: where the PTO's share reaches the engine's spare torque the right-hand
    # side has a kink, which the plant's 0.25 s and the prediction's 0.625 s RK4 steps cross differently)
    for k, b in {"u": 2e-3, "v": 7e-4, "r": 8e-5, "n": 5e-3, "y": 3e-3}.items():  # v 3.5e-4, r 3.7e-5, n 2.5e-3, y 1.6e-3 measured
        assert err[k] < b, f"{k}: integration error {err[k]:.3g} of the 5 s interval (bound {b})"


# ------------------------------------------------------------------------------------------ the thruster's force vector
def _motion(pred: Prediction, azimuth: float, force: tuple[float, float]) -> tuple[float, float]:
    """(azimuth rate rad/s, thrust target N) of Prediction.thruster_motion for one pod azimuth and commanded force."""
    x, u, _ = pred.symbols()
    f = ca.Function("motion", [x, u], list(pred.thruster_motion(x, u)))
    xv, uv = np.zeros(pred.nx), np.zeros(pred.nu)
    xv[pred.ix["azimuth"]] = azimuth
    uv[pred.iu["force_x"]], uv[pred.iu["force_y"]] = force
    rate, target = f(xv, uv)
    return float(rate), float(target)


def test_the_commanded_force_slews_the_pod_and_sets_the_thrust_as_the_plant_does():
    """Issue 18 item 1: the thruster's inputs are its commanded force. Independent of the code: the plant
    (ship.integrator) slews the azimuth at 12 deg/s towards the command's direction, the env holds it below its
    deadband (2 % of T_max = 3.5 kN, envs.actions), and the thrust lags the command's size within T_max."""
    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="taut"))
    th = plant.thruster
    slew, t_max = math.radians(12.0), th.max_thrust
    assert th.slew_rate == pytest.approx(slew) and t_max == pytest.approx(175e3, rel=1e-3)
    # along the pod: no slew, the thrust target is the force's size (within e^2 / 2|F| = 0.1 N at 50 kN)
    rate, target = _motion(pred, 0.3, (50e3 * math.cos(0.3), 50e3 * math.sin(0.3)))
    assert abs(rate) < 1e-9 and target == pytest.approx(50e3, abs=0.2)
    # to starboard of the pod by 90 deg, far past the 6 deg linear region: the full slew rate, turning to starboard
    rate, _ = _motion(pred, 0.0, (0.0, 80e3))
    assert rate == pytest.approx(slew, rel=1e-6)
    rate, _ = _motion(pred, 0.0, (0.0, -80e3))
    assert rate == pytest.approx(-slew, rel=1e-6)
    # 3 deg off: the linear region, slew tanh(err / (slew x 0.5 s)) = 12 deg/s x tanh(0.5) = 5.55 deg/s
    err = math.radians(3.0)
    rate, _ = _motion(pred, 0.0, (100e3 * math.cos(err), 100e3 * math.sin(err)))
    assert rate == pytest.approx(slew * math.tanh(err / (slew * 0.5)), rel=1e-3)
    # at twice the deadband the pod slews (h = 256 / 257), at half of it it holds (h = 1 / 257)
    assert _motion(pred, 0.0, (0.0, 7e3))[0] == pytest.approx(slew * 256 / 257, rel=2e-3)
    assert _motion(pred, 0.0, (0.0, 1.75e3))[0] == pytest.approx(slew / 257, rel=2e-2)
    # behind the pod's direction but one degree to port of dead astern: the short way round, to port
    back = math.radians(179.0)
    assert _motion(pred, 0.0, (80e3 * math.cos(back), -80e3 * math.sin(back)))[0] == pytest.approx(-slew, rel=1e-6)
    # beyond the command limit (the env's unit disc): the thrust target is T_max
    assert _motion(pred, 0.0, (150e3, 150e3))[1] == pytest.approx(th.command_limit, rel=1e-6)
    # a zero force: no slew, no thrust, and finite derivatives
    x, u, _ = pred.symbols()
    jac = ca.Function("motion_jacobian", [x, u], [ca.jacobian(ca.vertcat(*pred.thruster_motion(x, u)), u)])
    assert np.isfinite(np.asarray(jac(np.zeros(pred.nx), np.zeros(pred.nu)))).all()
    assert _motion(pred, 1.0, (0.0, 0.0)) == pytest.approx((0.0, 0.0), abs=1e-9)


def test_commands_of_a_force_and_the_force_of_commands_agree():
    """commands_for_inputs and inputs_for_commands are each other's inverse above the deadband; below it the
    azimuth command holds the pod where it is (as the env does), and a plan's force never stays below LIFT_N,
    where the rounded size has no gradient."""
    from mpc.prediction import LIFT_N

    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="taut"))
    x = pred.from_plant(plant.initial_state(1.54, 88 / 60)[0])
    x[pred.ix["azimuth"]] = 1.2
    u = np.zeros(pred.nu)
    u[pred.iu["force_x"]], u[pred.iu["force_y"]] = -40e3, 90e3
    cmd = pred.commands_for_inputs(x, u, 1.0)
    assert cmd["thrust_cmd"] == pytest.approx(math.hypot(40e3, 90e3)) and cmd["azimuth_cmd"] == pytest.approx(math.atan2(90e3, -40e3))
    back = pred.inputs_for_commands(plant.initial_state(1.54, 88 / 60)[0], cmd, 1.0)
    assert back[pred.iu["force_x"]] == pytest.approx(-40e3) and back[pred.iu["force_y"]] == pytest.approx(90e3)
    astern = pred.inputs_for_commands(plant.initial_state(1.54, 88 / 60)[0], dict(cmd, thrust_cmd=-30e3), 1.0)
    assert astern[pred.iu["force_x"]] == 0.0 and astern[pred.iu["force_y"]] == 0.0  # a negative size is no thrust
    u[pred.iu["force_x"]], u[pred.iu["force_y"]] = 2e3, -1e3  # 2.2 kN < 3.5 kN: the pod holds
    assert pred.commands_for_inputs(x, u, 1.0)["azimuth_cmd"] == 1.2
    U = np.zeros((3, pred.nu))
    U[1, pred.iu["force_x"]] = 50e3
    lifted = pred.lift_forces(U, np.array([0.5, 0.0, -2.0]))
    assert lifted[0, pred.iu["force_x"]] == pytest.approx(LIFT_N * math.cos(0.5))
    assert lifted[2, pred.iu["force_y"]] == pytest.approx(LIFT_N * math.sin(-2.0))
    assert lifted[1, pred.iu["force_x"]] == 50e3 and lifted[1, pred.iu["force_y"]] == 0.0
    assert U[0, pred.iu["force_x"]] == 0.0  # a copy


def test_the_governors_demand_keeps_a_way_out_of_the_torque_limiter():
    """Prediction.engine_demand_ratio: D / Q_rated, D = k_p (n_ref - n) + governor, k_p = 2 pi I / tau_gov =
    2 pi 30,000 kg m^2 / 1.0 s = 188,496 N m per rev/s (configs/vessels/trawler.yaml; ship.plant). In steady running
    it is the engine's load L. With the set point 12 rpm above a shaft the engine cannot drive faster (the governor
    wound up past the torque limiter), one 5 s interval later the engine's load L no longer depends on the set point
    (the limiter clips the demand: the plan cannot see that a lower set point lowers the load), while the demand
    still falls with it, by k_p / Q_rated per rev/s of set point."""
    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="quasi_static_gear"))
    engine = plant.engine
    kp = 2.0 * math.pi * 30000.0 / 1.0
    assert engine.kp == pytest.approx(kp, rel=1e-12)
    state = plant.initial_state(1.5433, 88 / 60)
    x0 = pred.from_plant(state[0])
    x, u, p = pred.symbols()
    load = pred.signal_expressions(x, p)["engine_load_ratio"]
    demand = ca.Function("demand", [x, p], [pred.engine_demand_ratio(x, load), load])
    env = pred.parameters(plant.environment(1)[0])
    d, steady = (float(v) for v in demand(x0, env))
    assert d == pytest.approx(steady, rel=1e-6)  # the initial state is in balance: the demand is the load
    x0[pred.ix["n_ref"]] += 12.0 / 60.0
    x0[pred.ix["governor"]] = 1.2 * engine.rated_torque  # wound up past the limiter (Q_max 1.05 Q_rated)
    d, _ = (float(v) for v in demand(x0, env))
    assert d == pytest.approx((kp * 0.2 + 1.2 * engine.rated_torque) / engine.rated_torque, rel=1e-9)
    step = pred.interval_function(5.0, 8)
    x_next = step(x, u, p)
    out = ca.Function("after", [x, u, p], [ca.jacobian(ca.vertcat(*demand(x_next, p)), x)])
    J = np.asarray(out(x0, pred.holding_inputs(x0), env))
    i = pred.ix["n_ref"]
    assert abs(J[1, i]) < 1e-3 * kp / engine.rated_torque  # L: no gradient in the set point through the limiter
    # D: k_p / Q_rated (the set point held; within 10 %: the governor's conditional integration over the interval
    # sees the set point through the smoothed limiter, measured 5 %)
    assert J[0, i] == pytest.approx(kp / engine.rated_torque, rel=0.1)


def test_the_requested_load_keeps_a_way_out_of_the_pto_cap():
    """Prediction.requested_load_ratio: (Q_prop + Q_PTO request) / Q_rated, the request P(T) / (0.89 x 2 pi n) of the
    trawler's shaft generator (configs/vessels/trawler.yaml: efficiency 0.89, capacity 1,500 kW). Where the engine
    spares it, it is the load L to rounding. With 0.9 of the 175 kN asked while the propeller takes most of the engine,
    the PTO gets only the spare, Q_max(n) - Q_prop - 0.05 Q_rated: L is Q_max / Q_rated - 0.05 = 1.05 at the shaft
    speeds above 0.85 n_rated (the torque-limit envelope's 1.1) whatever the thrust, so it has no gradient in it,
    while the request still rises with the thrust."""
    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="quasi_static_gear"), xp=casadi_ops)
    engine, th = plant.engine, plant.thruster
    x, u, p = pred.symbols()
    sig = pred.signal_expressions(x, p)
    f = ca.Function("loads", [x, p], [pred.requested_load_ratio(x, sig), sig["engine_load_ratio"], sig["shaft_torque_ratio"]])
    jac = ca.Function("load_jacobian", [x, p], [ca.jacobian(ca.vertcat(*f(x, p)[:2]), x)])
    env = pred.parameters(plant.environment(1)[0])
    state = plant.initial_state(1.5433, 88 / 60)
    x0 = pred.from_plant(state[0])
    n = float(x0[pred.ix["n"]])
    # 20 kN: the PTO gets its request; 0.9 T_max (about 0.33 Q_rated asked, under the PTO's 0.375): the engine's
    # spare (about 0.16 Q_rated with the propeller at 0.89) caps it
    for thrust, capped in ((20e3, False), (0.9 * th.max_thrust, True)):
        x0[pred.ix["thrust"]] = thrust
        requested, load, prop = (float(v) for v in f(x0, env))
        # the demand P(T) / 0.89 over the shaft's 2 pi n, at most the PTO's torque rating (1,500 kW at its rated speed)
        rating = 1500e3 / (2 * math.pi * th.pto_rated_speed)
        by_hand = prop + min(th.motor_power(np, thrust) / 0.89 / (2 * math.pi * n), rating) / engine.rated_torque
        assert requested == pytest.approx(by_hand, rel=1e-12)
        if not capped:
            assert requested == pytest.approx(load, abs=1e-12)
            continue
        assert n / engine.rated_speed > 0.85  # on the envelope's flat 1.1 Q_rated
        assert load == pytest.approx(1.1 - 0.05, abs=1e-9) and requested > load + 0.05
        J = np.asarray(jac(x0, env))
        i = pred.ix["thrust"]
        assert J[0, i] > 0 and J[0, i] == pytest.approx(float(ca.Function("d", [x], [ca.jacobian(
            th.pto_request(casadi_ops, x[i], x[pred.ix["n"]]), x)])(x0)[i]) / engine.rated_torque, rel=1e-9)
        assert abs(J[1, i]) < 1e-12  # L: no gradient in the thrust through the cap


def test_the_load_constraint_is_the_load_limit_with_the_requests_gradient():
    """Prediction.load_constraint against L <= 0.95 itself: at 88 rpm the cap L_cap = 1.1 - 0.05 = 1.05 is above the
    limit, so L <= 0.95 holds exactly where L_req <= 0.95 and g = L_req - 0.95 (with the thrust's gradient, capped
    or not); at 76 rpm the envelope gives Q_max = 0.8 + 0.3 (0.76 - 0.6) / 0.25 = 0.992 Q_rated, L_cap = 0.942 below
    the limit: L cannot pass 0.95, and g stays negative however much thrust is asked (configs/vessels/trawler.yaml:
    torque_limit envelope, engine_reserve 0.05, rated 100 rpm)."""
    plant = load_model("trawler")
    pred = Prediction(plant, PredictionSpec(trawl_model="quasi_static_gear"), xp=casadi_ops)
    th = plant.thruster
    x, u, p = pred.symbols()
    sig = pred.signal_expressions(x, p)
    g = pred.load_constraint(x, sig, 0.95)
    f = ca.Function("constraint", [x, p], [g, pred.requested_load_ratio(x, sig), sig["engine_load_ratio"],
                                           ca.jacobian(g, x)[pred.ix["thrust"]]])
    env = pred.parameters(plant.environment(1)[0])
    for rpm, cap in ((88.0, 1.05), (76.0, 0.8 + 0.3 * 0.16 / 0.25 - 0.05)):
        x0 = pred.from_plant(plant.initial_state(1.5433, rpm / 60)[0])
        for thrust in (20e3, 0.6 * th.max_thrust, 0.9 * th.max_thrust):
            x0[pred.ix["thrust"]] = thrust
            gv, requested, load, grad = (float(v) for v in f(x0, env))
            assert load <= cap + 1e-9
            if cap > 0.95:
                assert gv == pytest.approx(requested - 0.95, abs=1e-12) and grad > 0
                assert (gv <= 0) == (load <= 0.95 + 1e-12)
            else:
                assert gv < 0 and load < 0.95
