"""The MPC's disturbance observer (mpc.observer) converges to a constant current, unmodelled loads and a heavier gear.

The plant is ship.simulator (towed gear with mass, exact actuator paths), steered by a plain heading-hold
rudder law at 88 rpm with the thruster off; the observer gets what the environment's observation and the
instruments give (position across and along, heading, GNSS velocity, the two-axis log, rate of turn, rpm, torque
meter, actuator feedback, trawl positioning, the anemometer's apparent wind), computed here from the plant state with
the same functions the environment uses (envs.signals, ship.wind.relative_wind). It never sees the current, nor
(case 2) the wind.

The runs start out of balance (0.3 m/s of sway through the water) and the first measurement lacks the transverse log,
so the observer's prior is off by that much (``_run``).

1. Current 0.75 m/s from 120 deg and a steady BF 7 wind (17.1 m/s) and sea (Hs 4.2 m) from 60 deg, the wind read
   by the anemometer: the estimated current is within 0.05 m/s of the true one (both components) from 30 s on
   (the two-axis log and the GNSS give both components from the second sample on; before the transverse log
   the sway dynamics had to find the cross component) and within 0.01 m/s at 300 s, and the surge bias stays
   below 1e-3 m/s^2 (7 kN: what the massless gear and the smoothing leave) from 60 s on.
2. Current 0.5 m/s and BF 7 wind, both from ahead, no waves, the anemometer dead (the observer predicts no wind):
   the whole wind drag is a bias the observer must find. From 90 s on, bias_u is within 10 % of the wind's surge
   load over the surge mass, X_wind / (m + m_x), computed from the plant's own force breakdown at the true
   states (DNV-ST-0111: X = -0.7 q A_F cos(a), 52 kN here), and the current within 0.05 m/s. (From 60 s with the
   taut prediction: the elastic warp of the shipped quasi-static gear makes the surge load depend on the estimated
   warp length, and the biases settle more slowly, as the independent linear filter of case 7 predicts.)
2a. (issue 18 item 3) The current measured by the two-axis log, c = ground - water velocity (computed in the test from
   the plant's states), from the beam and from the quarter with the sea 30 deg off the wind; the old measurements
   (no transverse log) do worse. The gear's pull is seen by the prediction only as a combination of the three bias
   columns (the reason there is no drag state); a heavier gear (the generalisation suite's 48 t) is learnt as bias_u
   within a minute, against its extra drag computed from the plant's force breakdown. Case 7 below adds a known side
   force (bias_v) on the compiled model, recovered without corrupting the current.

Value tests of the tuning (issue 21: a planted change of the observer's noise levels went unnoticed). Every number
below comes from ``TUNING``, the tuning the README's benchmark was measured with, restated here with its units, and
from textbook Kalman-filter algebra computed in the test, never from the observer's own matrices:

3. the shipped configs carry ``TUNING`` (configs/mpc/*.yaml set no observer keys: the ObserverSpec defaults);
4. Q, R and the prior P0 are the docstring's: a process noise sigma given per sqrt(s) is the variance sigma^2 dt per
   control interval, a measurement sigma is the variance sigma^2 per sample, degrees become radians; each of the 13
   noise values reaches its own entries and nothing else (checked at dt = 0.5 s, where a slip in the dt scaling
   shows);
5. a random-walk state measured directly (a linear stand-in for the compiled model, the observer's own predict and
   update): the steady prior variance is the root of P^2 - qP - qr = 0, P = (q + sqrt(q^2 + 4qr)) / 2, the gain
   K = P / (P + r), and the error falls by (1 - K) a sample: time constant -dt / ln(1 - K); the surge bias behind an
   integrator (u' = bias_u) has the gain of the 2-state discrete Riccati equation (scipy.linalg.solve_discrete_are);
6. the wind filter: a first-order low-pass of time constant ``wind_filter_s``: alpha = 1 - exp(-dt / tau), a step
   is 1 - exp(-t / tau) complete at t, the DC gain is 1 and a gust of period T passes with
   |alpha / (1 - (1 - alpha) exp(-i w dt))|; the true wind it filters is the anemometer's apparent wind plus the
   ship's ground velocity, whatever the heading;
7. the compiled observer on its own model as the truth (no model error, no noise): a 0.5 m/s current from the
   starboard beam, a surge bias of 3e-3 m/s^2 (20 kN on the 6,500 t hull) and a yaw bias of 2e-3 deg/s^2, the prior
   0.2 m/s off across the ship. The filter's covariance follows the Riccati recursion of an independent linear
   Kalman filter along the true trajectory (Q, R, P0 from ``TUNING``, the model's Jacobians at the true states),
   the errors stay inside 3 sigma of it, the surge bias error follows that filter's predicted error, and the
   estimate is recovered by the stated time.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs.signals import instrument_signals
from mpc.config import load_mpc_config
from mpc.controller import build_for
from mpc.observer import DisturbanceObserver
from ship.layout import COMMANDS, ENV_IDX, ENVIRONMENT, IDX, STATE
from ship.model import load_model
from ship.simulator import Simulator
from ship.wind import relative_wind
from ship.xp import numpy_ops

DT = 1.0


@pytest.fixture(scope="module")
def setup():
    plant = load_model("trawler")
    config = load_mpc_config("mpc")
    build = build_for(plant, config, DT)
    return plant, Simulator(plant), build, config


def _environment(plant, current_speed, current_from_deg, wind_from_deg, waves: bool = True) -> np.ndarray:
    """A steady BF 7 (paper 004 Table 4: 17.1 m/s, Hs 4.2 m, Tp 9 s) wind and (``waves``) sea from ``wind_from_deg``,
    and a current."""
    env = plant.environment(1)
    c = math.radians(current_from_deg)
    env[0, ENV_IDX["current_north"]], env[0, ENV_IDX["current_east"]] = -current_speed * math.cos(c), -current_speed * math.sin(c)
    env[0, ENV_IDX["wind_speed"]], env[0, ENV_IDX["wind_from"]] = 17.1, math.radians(wind_from_deg)
    if waves:
        env[0, ENV_IDX["wave_hs"]], env[0, ENV_IDX["wave_tp"]], env[0, ENV_IDX["wave_from"]] = 4.2, 9.0, math.radians(wind_from_deg)
    return env


def _measure(plant, state: np.ndarray, env: np.ndarray) -> tuple[dict, tuple]:
    s = {n: state[:, i] for i, n in enumerate(STATE)}
    e = {n: env[:, i] for i, n in enumerate(ENVIRONMENT)}
    sig = instrument_signals(numpy_ops, plant, s, e)
    y = {name: float(state[0, IDX[name]]) for name in ("x", "y", "psi", "u", "v", "r", "n", "delta", "azimuth", "thrust")}
    y["u_water"] = float(np.ravel(sig["u_water"])[0])
    y["v_water"] = float(np.ravel(sig["v_water"])[0])
    # trawl positioning: the gear from the towing point in body axes (aft, starboard), as envs.observations gives it
    psi = float(state[0, IDX["psi"]])
    tx, ty = plant.trawl.tow_point(np, state[0, IDX["x"]], state[0, IDX["y"]], psi)
    dn, de = float(state[0, IDX["gear_x"]] - tx), float(state[0, IDX["gear_y"]] - ty)
    y["gear_aft"] = -(dn * math.cos(psi) + de * math.sin(psi))
    y["gear_starboard"] = -dn * math.sin(psi) + de * math.cos(psi)
    y["shaft_torque_ratio"] = float(np.ravel(sig["shaft_torque_ratio"])[0])
    speed, angle = relative_wind(numpy_ops, e["wind_speed"], e["wind_from"], s["psi"], s["u"], s["v"])
    return y, (float(speed[0]), float(angle[0]))


def _run(setup, env: np.ndarray, seconds: int, anemometer: bool = True, plant=None, transverse_log: bool = True):
    """Trawl for ``seconds`` under a heading-hold rudder; returns the observer and its estimate history.

    The run starts out of balance: 0.3 m/s of sway and 0.2 deg/s of yaw through the water on top of the current's
    drift. The first measurement has no transverse log (a dict without ``v_water``), so the observer's prior is the
    rule without it (a ship trawling straight: no drift through the water), 0.3 m/s off across the ship; the log
    reads from the second sample on (never with ``transverse_log`` False). ``plant``: a vessel variant simulated
    instead of the setup's (the observer keeps the setup's prediction, as the MPC does in the generalisation suite)."""
    _, _, build, config = setup
    plant, sim = (setup[0], setup[1]) if plant is None else (plant, Simulator(plant))
    pull = build.pred.model.default_pull  # the MPC's known pull: its prediction vessel's, whatever the plant tows
    obs = DisturbanceObserver(build.observer_functions, config.observer, DT)
    pred = build.pred
    state = plant.initial_state(1.5433, 88 / 60, 0.0, 1, env)
    state[0, IDX["v"]] += 0.3
    state[0, IDX["r"]] += math.radians(0.2)
    history, states = [], []
    for k in range(seconds):
        y, wind = _measure(plant, state, env)
        if k == 0 or not transverse_log:
            del y["v_water"]
        if not anemometer:
            wind = (0.0, 0.0)
        obs.wind.update(wind[0], wind[1], y["psi"], y["u"], y["v"])
        if k == 0:
            obs.reset(y, pull)
        else:
            obs.predict(inputs, p_prev)
            obs.update(y, obs.parameters(obs.known_environment(pull)))
        history.append(dict(obs.disturbances()))
        states.append(state[0].copy())
        delta = float(np.clip(-2.0 * y["psi"] - 30.0 * y["r"], -0.6, 0.6))
        commands = np.array([[delta, 88 / 60, 0.0, 0.0]])
        inputs = pred.inputs_for_commands(state[0], dict(zip(COMMANDS, commands[0])), DT)
        p_prev = obs.parameters(obs.known_environment(pull))
        state = sim.control_step(state, commands, env)
    return obs, history, np.array(states)


def _first_settled(errors: np.ndarray, tolerance: float) -> int:
    """The first sample from which every later error is within ``tolerance``."""
    outside = np.nonzero(np.abs(errors) > tolerance)[0]
    return 0 if outside.size == 0 else int(outside[-1]) + 1


def test_the_observer_converges_to_a_constant_current(setup):
    plant = setup[0]
    env = _environment(plant, 0.75, 120.0, 60.0)
    _, history, _ = _run(setup, env, 300)
    cn, ce = env[0, ENV_IDX["current_north"]], env[0, ENV_IDX["current_east"]]
    err_n = np.array([h["current_north"] for h in history]) - cn
    err_e = np.array([h["current_east"] for h in history]) - ce
    settled = max(_first_settled(err_n, 0.05), _first_settled(err_e, 0.05))
    assert settled <= 30, f"current within 0.05 m/s only from {settled} s on"
    assert max(abs(err_n[-1]), abs(err_e[-1])) < 0.01
    bias_u = np.array([h["bias_u"] for h in history])
    assert np.abs(bias_u[60:]).max() < 1e-3


def test_the_observer_finds_an_unmodelled_wind_load(setup):
    plant = setup[0]
    env = _environment(plant, 0.5, 0.0, 0.0, waves=False)
    _, history, states = _run(setup, env, 300, anemometer=False)
    # the wind's surge load on the plant at its true states, over the surge mass (m + m_x)
    f = plant.forces(numpy_ops, {n: states[:, i] for i, n in enumerate(STATE)},
                     {n: np.full(states.shape[0], env[0, i]) for i, n in enumerate(ENVIRONMENT)})
    expected = np.asarray(f["wind"][0]) / (plant.mass.mass + plant.mass.m_x)
    assert np.all(expected[60:] < -5e-3)  # a head wind: about 52 kN of drag on the trawler
    bias_u = np.array([h["bias_u"] for h in history])
    relative = np.abs(bias_u - expected) / np.abs(expected)
    assert relative[90:].max() < 0.10, f"bias_u {bias_u[-1]:.3g} against the wind's {expected[-1]:.3g} m/s^2"
    cn = env[0, ENV_IDX["current_north"]]
    assert np.abs(np.array([h["current_north"] for h in history])[60:] - cn).max() < 0.05


def _steady_current_sigma(t: dict, dt: float = DT) -> float:
    """The filter's own steady posterior sigma (m/s) of a current component read directly by the two-axis log: the
    scalar Riccati root of a random walk (q = current_ms^2 dt) measured with r = measured_transverse_log_ms^2."""
    q, r = t["current_ms"] ** 2 * dt, t["measured_transverse_log_ms"] ** 2
    prior = (q + math.sqrt(q * q + 4 * q * r)) / 2
    return math.sqrt(prior * r / (prior + r))


@pytest.mark.parametrize("current_from, wind_from, waves_from", [(90.0, 90.0, 60.0), (135.0, 135.0, 105.0)],
                         ids=["beam", "quarter"])
def test_the_transverse_log_measures_a_current_from_the_beam_and_the_quarter(setup, current_from, wind_from, waves_from):
    """The true plant (towed gear, exact actuators), a 0.75 m/s current from the starboard beam / quarter, BF 7 wind
    from the same side and the sea 30 deg off the wind (as the default suite's quarter case: the prediction puts the
    sea on the wind, so the biases must take a lateral wave-drift error the current must not). The truth is computed
    here from the plant's states: c = ground velocity - water velocity, the GNSS velocity less the two-axis log (the
    plant's own force code, envs.signals), both rotated to earth; with the relative-velocity treatment it is the
    scenario's current. The prior is 0.3 m/s off across (``_run``). Tolerances: from the first update within 0.05 m/s
    (the log reads c at once: with the 0.5 m/s prior sigma the first gain is 0.25 / (0.25 + 4e-4), about 1), and from
    10 s on within half the filter's steady sigma for a directly measured current (``_steady_current_sigma``, 0.0125
    m/s: the run has no noise, so what is left is model mismatch); 0.006 m/s is 0.2 deg of crab at 3 kn. Without the
    transverse log (the old measurements) the same run's error after 10 s exceeds that sigma: the log is what does it."""
    plant = setup[0]
    env = _environment(plant, 0.75, current_from, wind_from)
    env[0, ENV_IDX["wave_from"]] = math.radians(waves_from)
    seconds = 60
    _, history, states = _run(setup, env, seconds)
    s = {n: states[:, i] for i, n in enumerate(STATE)}
    sig = instrument_signals(numpy_ops, plant, s, {n: np.full(seconds, env[0, i]) for i, n in enumerate(ENVIRONMENT)})
    du, dv, psi = s["u"] - np.ravel(sig["u_water"]), s["v"] - np.ravel(sig["v_water"]), s["psi"]
    c_north, c_east = du * np.cos(psi) - dv * np.sin(psi), du * np.sin(psi) + dv * np.cos(psi)
    assert np.allclose(c_north, env[0, ENV_IDX["current_north"]], atol=1e-9)
    assert np.allclose(c_east, env[0, ENV_IDX["current_east"]], atol=1e-9)
    error = np.hypot(np.array([h["current_north"] for h in history]) - c_north,
                     np.array([h["current_east"] for h in history]) - c_east)
    sigma = _steady_current_sigma(TUNING)
    assert sigma == pytest.approx(0.0125, abs=1e-4)
    assert error[0] > 0.25  # the prior: 0.3 m/s off across
    assert error[1:].max() < 0.05 and error[10:].max() < 0.5 * sigma, f"current error {error[10:].max():.4f} m/s"
    _, old, _ = _run(setup, env, seconds, transverse_log=False)
    old_error = np.hypot(np.array([h["current_north"] for h in old]) - c_north, np.array([h["current_east"] for h in old]) - c_east)
    assert old_error[10:].max() > sigma


def _pull_sensitivity(pred, plant, angle_deg: float) -> tuple[np.ndarray, np.ndarray, dict]:
    """d(x')/d(pull) and d(x')/d(biases) of prediction ``pred`` at the steady tow at 3 kn, the gear moved round the
    towing point to ``angle_deg`` to port of dead astern (psi = 0: body axes are north, east), and the gear's unit
    vector e and distance d from the towing point."""
    import casadi as ca

    x, u, p = pred.symbols()
    jac = ca.Function("pull_sensitivity", [x, u, p], [ca.jacobian(pred.continuous(x, u, p), p)])
    env = plant.environment(1)
    x0 = pred.from_plant(plant.initial_state(V_TRAWL, 88 / 60, 0.0, 1, env)[0])
    ix = pred.ix
    tx, ty = plant.trawl.tow_point(np, x0[ix["x"]], x0[ix["y"]], x0[ix["psi"]])
    distance = math.hypot(x0[ix["gear_x"]] - tx, x0[ix["gear_y"]] - ty)
    a = math.radians(angle_deg)
    e = (-math.cos(a), -math.sin(a))
    x0[ix["gear_x"]], x0[ix["gear_y"]] = tx + distance * e[0], ty + distance * e[1]
    J = np.array(jac(x0, np.zeros(pred.nu), pred.parameters(env[0])))
    return J[:, pred.ip["pull"]], J, {"e": e, "distance": distance, "x0": x0, "env": env}


def test_the_taut_prediction_sees_the_gear_drag_only_as_a_combination_of_the_three_biases(setup):
    """Why a taut-warp prediction needs no gear-drag state: the pull enters it only as the taut warp's tension
    T = pull (v_a / V_ref)^2 along the warp at the towing point, so d(x')/d(pull) is nonzero in u', v', r' only, where
    the biases act one each: d u'/d pull = -e_x (v_a / V_ref)^2 / (m + m_x), d v'/d pull = -e_y (v_a / V_ref)^2 /
    (m + m_y), d r'/d pull = x_tow d v'/d pull (m + m_y) / (I_z + J_z) (the trawler's mass matrix is diagonal: x_g = 0),
    e the unit vector from the towing point to the gear in body axes. With the gear dead astern of a ship at 3 kn
    through the water (v_a = V_ref) that is -1 / (m + m_x) in surge alone; with the warp 20 deg to port of dead
    astern, v_a = V_ref cos 20 deg and e = (-cos 20, -sin 20). Being the combination c(x) of the bias columns at every
    state, the pull is not observable apart from them while c is constant (a steady tow)."""
    from mpc.config import PredictionSpec
    from mpc.prediction import Prediction

    plant, mass = setup[0], setup[0].mass
    pred = Prediction(plant, PredictionSpec(trawl_model="taut"))
    ix, x_tow = pred.ix, plant.trawl.x_tow
    for angle_deg in (0.0, 20.0):
        d_pull, J, _ = _pull_sensitivity(pred, plant, angle_deg)
        for name in ("bias_u", "bias_v", "bias_r"):  # each bias acts on its own acceleration, with unit weight
            column = np.zeros(pred.nx)
            column[ix[{"bias_u": "u", "bias_v": "v", "bias_r": "r"}[name]]] = 1.0
            assert np.array_equal(J[:, pred.ip[name]], column)
        a = math.radians(angle_deg)
        speed2 = math.cos(a) ** 2 * (1.5433 / plant.trawl.reference_speed) ** 2
        expected = np.zeros(pred.nx)
        expected[ix["u"]] = -math.cos(a) * speed2 / (mass.mass + mass.m_x)
        expected[ix["v"]] = -math.sin(a) * speed2 / (mass.mass + mass.m_y)
        expected[ix["r"]] = x_tow * (-math.sin(a) * speed2) / (mass.i_zg + mass.j_z)
        assert np.allclose(d_pull, expected, rtol=1e-6, atol=1e-15), angle_deg


def test_the_shipped_prediction_sees_the_gear_drag_only_in_the_gears_speed(setup):
    """The shipped prediction's quasi-static gear (ship.trawl): the warp's tension is T(d - L) of the towing point-gear
    distance, whatever the pull, and the gear moves through the water towards the towing point at
    |w| = V_ref sqrt(T / pull). So at a state the pull moves no acceleration of the ship (d u'/d pull = d v'/d pull =
    d r'/d pull = 0) and only the gear's rates: d(gear')/d(pull) = -d|w|/d(pull) e = |w| / (2 pull) e, e the unit
    vector from the towing point to the gear (dead astern and 20 deg to port of it). A heavier gear shows as a longer
    warp, 0.6 m for the generalisation suite's 48 t against 40 t (2.7 to 3.3 m of stretch, mpc/observer.py), below the
    5 m the trawl positioning is assumed good to: the observer has no drag state, and the biases carry a heavier gear
    (test_a_heavier_gear_is_learnt_as_a_surge_bias_within_a_minute)."""
    plant, _, build, config = setup
    pred = build.pred
    assert config.prediction.trawl_model == "quasi_static_gear"
    ix, trawl, pull = pred.ix, pred.model.trawl, plant.default_pull
    for angle_deg in (0.0, 20.0):
        d_pull, _, at = _pull_sensitivity(pred, plant, angle_deg)
        speed = trawl.reference_speed * math.sqrt(float(trawl.tension(np, at["distance"] - trawl.warp_length)) / pull)
        expected = np.zeros(pred.nx)
        expected[ix["gear_x"]], expected[ix["gear_y"]] = (speed / (2.0 * pull) * c for c in at["e"])
        assert np.allclose(d_pull, expected, rtol=1e-6, atol=1e-15), angle_deg
    stretch = {t: float(trawl.stretch(t * 9.80665e3)) for t in (40.0, 48.0)}
    assert stretch[40.0] == pytest.approx(2.71, abs=0.01) and stretch[48.0] - stretch[40.0] == pytest.approx(0.6, abs=0.05)


def test_a_heavier_gear_is_learnt_as_a_surge_bias_within_a_minute(setup):
    """The generalisation suite's heavy gear (configs/vessels/trawler_heavy_gear.yaml: 48 t at 3 kn, 10 t more mass) as
    the plant, the observer on the default trawler knowing 40 t (as the MPC in that suite), calm air and sea and a
    0.5 m/s current from the starboard beam, the gear measured by the trawl positioning. The extra drag, computed here
    from the plant's own force breakdown at its true states (the warp's surge force on the ship X_trawl, of which the
    prediction's 40 t gear at the same speed carries the fraction 40 / 48 in a steady tow, where tension = drag), is
    (1 - 40 / 48) X_trawl / (m + m_x), about 78 kN or 0.011 m/s^2 at 3 kn. bias_u is within 15 % of it from 60 s on
    and within 1e-3 m/s^2 from 90 s on (7 kN: what the prediction and the smoothing leave in bias_u with the 40 t
    gear, test_the_observer_converges_to_a_constant_current; 30 and 60 s with the taut prediction, whose tension
    followed the measured speed: the elastic warp's settles with the estimated warp length, case 7); the gear is
    dead astern in the straight tow, so bias_v stays below 1e-3 m/s^2 (12 kN) and the current within 0.01 m/s."""
    heavy = load_model("trawler_heavy_gear")
    plant = setup[0]
    assert heavy.default_pull == pytest.approx(1.2 * plant.default_pull, rel=1e-9)
    env = _environment(heavy, 0.5, 90.0, 90.0, waves=False)
    env[0, ENV_IDX["wind_speed"]] = 0.0
    seconds = 120
    _, history, states = _run(setup, env, seconds, plant=heavy)
    f = heavy.forces(numpy_ops, {n: states[:, i] for i, n in enumerate(STATE)},
                     {n: np.full(seconds, env[0, i]) for i, n in enumerate(ENVIRONMENT)})
    expected = (1.0 - plant.default_pull / heavy.default_pull) * np.asarray(f["trawl"][0]) / (plant.mass.mass + plant.mass.m_x)
    assert np.all(expected[30:] < -8e-3)  # about 0.011 m/s^2 of extra drag (the ship slows a little under it)
    bias_u = np.array([h["bias_u"] for h in history])
    assert np.abs(bias_u[60:] / expected[60:] - 1.0).max() < 0.15
    assert np.abs(bias_u[90:] - expected[90:]).max() < 1e-3
    assert np.abs(np.array([h["bias_v"] for h in history])[30:]).max() < 1e-3
    for name in ("current_north", "current_east"):
        assert np.abs(np.array([h[name] for h in history])[30:] - env[0, ENV_IDX[name]]).max() < 0.01


# ------------------------------------------------------------------------------------------ the tuning's values
# The observer tuning of the benchmarked MPC (README tables; mpc/config.py ObserverSpec at commit c80f37b), with the
# units of its keys. A retune must change this table and rerun the benchmark.
TUNING = {
    "position_m": 0.5,               # GNSS cross-track sigma, m
    "heading_deg": 0.1,              # gyro sigma, deg
    "velocity_ms": 0.01,             # process noise on u, v, m/s per sqrt(s)
    "yaw_rate_degs": 0.01,           # process noise on r, deg/s per sqrt(s)
    "current_ms": 0.01,              # current random walk, m/s per sqrt(s)
    "bias_u_ms2": 2e-4,              # surge bias random walk, m/s^2 per sqrt(s)
    "bias_v_ms2": 2e-4,              # sway bias random walk, m/s^2 per sqrt(s) (issue 18: the transverse log)
    "bias_r_degs2": 2e-4,            # yaw bias random walk, deg/s^2 per sqrt(s)
    "initial_current_ms": 0.5,       # prior sigma of the current, m/s
    "initial_bias_u_ms2": 5e-3,      # prior sigma of the surge bias, m/s^2
    "initial_bias_v_ms2": 5e-3,      # prior sigma of the sway bias, m/s^2
    "initial_bias_r_degs2": 5e-3,    # prior sigma of the yaw bias, deg/s^2
    "measured_velocity_ms": 0.02,    # GNSS velocity and log sigma, m/s
    "measured_transverse_log_ms": 0.02,  # the two-axis log's sway sigma, m/s
    "measured_yaw_rate_degs": 0.01,  # rate-of-turn sigma, deg/s
    "measured_torque_ratio": 0.01,   # torque meter sigma, Q / Q_rated
    "wind_filter_s": 60.0,           # wind low-pass time constant, s
    "waves_from_wind": True,
    "rk4_step_s": 0.25,              # the filter's RK4 step, s
    "gear_ms": 0.1,                  # the gear's position random walk, m per sqrt(s) (issue 17: the gear measured)
    "measured_gear_m": 5.0,          # trawl positioning sigma, m per body axis
    "warp_filter_s": 60.0,           # the prediction's warp distance low-pass, s
}
NOISE_KEYS = [k for k in TUNING if k not in ("wind_filter_s", "waves_from_wind", "rk4_step_s", "warp_filter_s")]
# the fixed variances of the measurements without a key (mpc/observer.py: x along-track 2 m, rpm 1e-3 rev/s, rudder
# 1e-4 rad, azimuth 1e-3 rad, thrust 100 N)
FIXED_SIGMA = {"x": 2.0, "n": 1e-3, "delta": 1e-4, "azimuth": 1e-3, "thrust": 100.0}


def _expected_q(names, dt: float, t: dict) -> dict:
    """Process-noise variance per interval of the named states: sigma per sqrt(s) -> sigma^2 dt, deg -> rad."""
    rad = math.pi / 180.0
    return {"u": t["velocity_ms"] ** 2 * dt, "v": t["velocity_ms"] ** 2 * dt, "r": (t["yaw_rate_degs"] * rad) ** 2 * dt,
            "current_north": t["current_ms"] ** 2 * dt, "current_east": t["current_ms"] ** 2 * dt,
            "bias_u": t["bias_u_ms2"] ** 2 * dt, "bias_v": t["bias_v_ms2"] ** 2 * dt,
            "bias_r": (t["bias_r_degs2"] * rad) ** 2 * dt,
            "gear_x": t["gear_ms"] ** 2 * dt, "gear_y": t["gear_ms"] ** 2 * dt}


def _expected_r(t: dict) -> dict:
    """Measurement variance per sample: sigma^2, deg -> rad."""
    rad = math.pi / 180.0
    r = {"y": t["position_m"] ** 2, "psi": (t["heading_deg"] * rad) ** 2, "u": t["measured_velocity_ms"] ** 2,
         "v": t["measured_velocity_ms"] ** 2, "u_water": t["measured_velocity_ms"] ** 2,
         "v_water": t["measured_transverse_log_ms"] ** 2,
         "r": (t["measured_yaw_rate_degs"] * rad) ** 2, "shaft_torque_ratio": t["measured_torque_ratio"] ** 2,
         "gear_aft": t["measured_gear_m"] ** 2, "gear_starboard": t["measured_gear_m"] ** 2}
    r.update({n: s**2 for n, s in FIXED_SIGMA.items()})
    return r


def _expected_p0(t: dict) -> dict:
    """Prior variances of the disturbances: sigma^2, deg -> rad."""
    rad = math.pi / 180.0
    return {"current_north": t["initial_current_ms"] ** 2, "current_east": t["initial_current_ms"] ** 2,
            "bias_u": t["initial_bias_u_ms2"] ** 2, "bias_v": t["initial_bias_v_ms2"] ** 2,
            "bias_r": (t["initial_bias_r_degs2"] * rad) ** 2}


V_TRAWL = 1.5433  # 3 kn, m/s


def _first_measurement(v_ground: float = -0.3) -> dict:
    """A trawler on the line's course at 3 kn through the water, 88 rpm, drifting ``v_ground`` m/s to starboard."""
    return {"x": 0.0, "y": 0.0, "psi": 0.0, "u": V_TRAWL, "v": v_ground, "r": 0.0, "u_water": V_TRAWL, "n": 88 / 60,
            "shaft_torque_ratio": 0.8, "delta": 0.0, "azimuth": 0.0, "thrust": 0.0}


@pytest.mark.parametrize("name", ["mpc", "mpc_unconstrained"])
def test_the_shipped_configs_carry_the_benchmarked_observer_tuning(name):
    spec = load_mpc_config(name).observer
    assert set(spec.model_dump()) == set(TUNING), "an observer key was added or removed: extend TUNING and the tests"
    for key, value in TUNING.items():
        assert getattr(spec, key) == value, f"{name}: observer.{key} is {getattr(spec, key)!r}, benchmarked with {value!r}"


def test_the_filter_reads_every_instrument_the_bridge_has(setup):
    """The measurement vector is the bridge's instruments, in order: the GNSS position and heading, the ground
    velocities and yaw rate, the two-axis log (water speed ahead and across: what makes the current observable,
    issue 18), the shaft's rpm and torque meter, the rudder, pod and thrust feedback, and the gear's position from
    the net sonde."""
    from mpc.observer import ObserverFunctions

    build, config = setup[2], setup[3]
    f = ObserverFunctions(build.pred, DT, config.observer.rk4_step_s)  # built here (the build's own is cached)
    assert f.measurement_names == ("x", "y", "psi", "u", "v", "r", "u_water", "v_water", "n", "shaft_torque_ratio",
                                   "delta", "azimuth", "thrust", "gear_aft", "gear_starboard")


def test_q_r_and_the_prior_are_the_tuning_in_si_units(setup):
    """The shipped tuning at dt = 1 s (the task's) and at dt = 0.5 s (a process sigma per sqrt(s) scales with dt, a
    measurement sigma per sample does not)."""
    plant, _, build, config = setup
    f = build.observer_functions
    for dt in (1.0, 0.5):
        obs = DisturbanceObserver(f, config.observer, dt)
        q = np.diag(obs.Q)
        for name, value in _expected_q(f.state_names, dt, TUNING).items():
            assert q[obs.iz[name]] == pytest.approx(value, rel=1e-12), (dt, name)
        r = _expected_r(TUNING)
        assert np.allclose(np.diag(obs.R), [r[n] for n in f.measurement_names], rtol=1e-12, atol=0.0)
        assert np.count_nonzero(obs.R - np.diag(np.diag(obs.R))) == 0 and np.count_nonzero(obs.Q - np.diag(q)) == 0
        obs.reset(_first_measurement(), plant.default_pull)
        p0 = np.diag(obs.P)
        for name, value in _expected_p0(TUNING).items():
            assert p0[obs.iz[name]] == pytest.approx(value, rel=1e-12), (dt, name)
        for name in ("y", "psi", "u", "v", "r"):  # a measured state's prior is its measurement's variance
            assert p0[obs.iz[name]] == pytest.approx(r[name], rel=1e-12), (dt, name)


@pytest.mark.parametrize("key", NOISE_KEYS)
def test_each_noise_value_reaches_its_own_entries_and_no_other(setup, key):
    """``key`` times 1.7 (a config override, as a YAML key would be): its entries of Q, R or P0 scale by 1.7^2 = 2.89
    (variances), every other entry stays. dt = 0.5 s."""
    plant, _, build, _ = setup
    f, dt = build.observer_functions, 0.5
    base = DisturbanceObserver(f, load_mpc_config("mpc").observer, dt)
    changed = DisturbanceObserver(f, load_mpc_config("mpc", observer={key: TUNING[key] * 1.7}).observer, dt)
    tuned = dict(TUNING, **{key: TUNING[key] * 1.7})
    y = _first_measurement()
    for obs in (base, changed):
        obs.reset(y, plant.default_pull)
    for which, expected in (("Q", _expected_q(f.state_names, dt, tuned)), ("R", _expected_r(tuned)), ("P", _expected_p0(tuned))):
        names = f.measurement_names if which == "R" else f.state_names
        a, b = np.diag(getattr(base, which)), np.diag(getattr(changed, which))
        for i, name in enumerate(names):
            if which == "P" and name not in expected and name in ("y", "psi", "u", "v", "r"):
                expected_value = _expected_r(tuned)[name]  # the prior of a measured state is its measurement variance
            else:
                expected_value = expected.get(name)
            if expected_value is None:
                assert b[i] == a[i], f"{key} changed {which}[{name}]"
            else:
                assert b[i] == pytest.approx(expected_value, rel=1e-12), f"{key}: {which}[{name}]"
    # and the change shows somewhere
    assert any(not np.array_equal(getattr(base, m), getattr(changed, m)) for m in ("Q", "R", "P"))


# ------------------------------------------------------------------------------------------ closed forms
class _LinearPrediction:
    """The prediction interface the filter uses, without a ship: states x, y, psi, u, v, r, n, n_ref, no gear, no engine."""

    state_names = ("x", "y", "psi", "u", "v", "r", "n", "n_ref")
    nx, nu, np = 8, 1, 1
    model = type("NoGear", (), {"trawl": None, "engine": None})()


class _LinearFunctions:
    """A linear stand-in for ObserverFunctions at a control interval ``dt``: every state a random walk except u, which
    integrates the surge bias (u' = bias_u); each measured state read directly, and the log reading the current alone
    (u_water = -current_north, a ship held still over ground): current_north is a random walk measured directly."""

    def __init__(self, dt: float) -> None:
        from mpc.observer import DISTURBANCES

        self.pred = _LinearPrediction()
        self.state_names = self.pred.state_names + DISTURBANCES
        self.nz = len(self.state_names)
        self.measurement_names = ("x", "y", "psi", "u", "v", "r", "u_water", "n")
        iz = {n: i for i, n in enumerate(self.state_names)}
        self.F = np.eye(self.nz)
        self.F[iz["u"], iz["bias_u"]] = dt
        self.H = np.zeros((len(self.measurement_names), self.nz))
        for i, n in enumerate(self.measurement_names):
            if n == "u_water":
                self.H[i, iz["current_north"]] = -1.0
            else:
                self.H[i, iz[n]] = 1.0

    def process(self, z, u, p):
        return self.F @ z, self.F

    def measure(self, z, p):
        return self.H @ z, self.H


def test_a_random_walk_measured_directly_has_the_closed_form_gain_and_time_constant():
    """current_north under q = current_ms^2 dt, measured by the log with r = measured_velocity_ms^2 (dt = 0.5 s):
    q = 5e-5, r = 4e-4, P = (q + sqrt(q^2 + 4qr)) / 2 = 1.6861e-4 (prior), K = P / (P + r) = 0.29653, posterior
    P r / (P + r) = 1.1861e-4, time constant -dt / ln(1 - K) = 0.5 / 0.35173 = 1.4215 s. A 0.4 m/s prior error then falls by (1 - K)
    a sample; it is below 1 % of itself after 2 s + tau ln(100) = 8.5 s. The surge bias behind u' = bias_u, u read
    by the GNSS: the discrete Riccati equation of F = [[1, dt], [0, 1]], Q = diag(velocity_ms^2, bias_u_ms2^2) dt,
    r = measured_velocity_ms^2."""
    from scipy.linalg import solve_discrete_are

    dt = 0.5
    f = _LinearFunctions(dt)
    obs = DisturbanceObserver(f, load_mpc_config("mpc").observer, dt)
    iz = obs.iz
    q, r = TUNING["current_ms"] ** 2 * dt, TUNING["measured_velocity_ms"] ** 2
    prior = (q + math.sqrt(q * q + 4 * q * r)) / 2
    gain = prior / (prior + r)
    tau = -dt / math.log(1.0 - gain)
    assert gain == pytest.approx(0.29653, abs=1e-5) and tau == pytest.approx(1.4215, abs=1e-4)  # the numbers above
    # the truth: still, current 0.4 m/s (log reads -0.4), a surge bias of 1e-3 m/s^2 on a ship starting at rest
    bias = 1e-3
    y0 = {"x": 0.0, "y": 0.0, "psi": 0.0, "u": 0.0, "v": 0.0, "r": 0.0, "u_water": 0.0, "n": 1.0}
    obs.reset(y0, 0.0)  # prior: no current (u - u_water = 0), no bias
    errors, u_true = [], 0.0
    for k in range(1, 1201):  # 600 s: the bias's Riccati recursion settles over a few hundred seconds
        u_true += dt * bias
        obs.predict(np.zeros(1), np.zeros(1))
        obs.update(dict(y0, u=u_true, u_water=-0.4), np.zeros(1))
        errors.append(obs.z[iz["current_north"]] - 0.4)
    errors = np.array(errors)
    assert obs.P[iz["current_north"], iz["current_north"]] == pytest.approx(prior * r / (prior + r), rel=1e-9)
    # sample by sample: the scalar Riccati recursion from the prior initial_current_ms^2, e_k = (1 - K_k) e_{k-1}
    variance, e = TUNING["initial_current_ms"] ** 2, -0.4
    for k in range(30):
        variance += q
        k_gain = variance / (variance + r)
        variance, e = (1.0 - k_gain) * variance, (1.0 - k_gain) * e
        assert errors[k] == pytest.approx(e, rel=1e-9, abs=1e-15)
    assert errors[25] / errors[24] == pytest.approx(1.0 - gain, rel=1e-6)  # the steady gain
    assert abs(errors[int(math.ceil((2.0 + tau * math.log(100)) / dt))]) < 0.004
    # the surge bias: the steady posterior of the (u, bias_u) pair
    F2 = np.array([[1.0, dt], [0.0, 1.0]])
    Q2 = np.diag([TUNING["velocity_ms"] ** 2 * dt, TUNING["bias_u_ms2"] ** 2 * dt])
    H2 = np.array([[1.0, 0.0]])
    P2 = solve_discrete_are(F2.T, H2.T, Q2, np.array([[r]]))  # the steady prior covariance
    K2 = P2 @ H2.T / (H2 @ P2 @ H2.T + r)
    post = (np.eye(2) - K2 @ H2) @ P2
    ix = [iz["u"], iz["bias_u"]]
    assert np.allclose(obs.P[np.ix_(ix, ix)], post, rtol=1e-6, atol=0.0)
    assert obs.z[iz["bias_u"]] == pytest.approx(bias, rel=1e-3)


def test_the_wind_filter_is_a_first_order_low_pass_of_its_time_constant(setup):
    """alpha = 1 - exp(-dt / tau) with tau = wind_filter_s = 60 s and dt = 1 s (alpha = 0.016529): a step from 10 to
    20 m/s from the north is 1 - exp(-1) = 63.2 % complete after 60 samples, 95.0 % after 180; the DC gain is 1; a gust
    of period 30 s (w = 0.2094 rad/s) passes with |alpha / (1 - (1 - alpha) e^{-i w dt})| = 0.016529 / |0.038020 + 0.204475 i| = 0.0795 (continuous: 1 / sqrt(1 + (w tau)^2) = 0.0793). The filter runs on
    the true wind: apparent wind + ground velocity, from the anemometer's body-axis direction and the heading."""
    from mpc.controller import ShipMpc, TaskLimits

    _, _, build, config = setup
    ship = ShipMpc(build, config, TaskLimits(speed=V_TRAWL, corridor=157.2, dt=1.0, rpm_low=76 / 60, rpm_high=100 / 60))
    wind = ship.observer.wind
    tau, dt = TUNING["wind_filter_s"], 1.0
    alpha = 1.0 - math.exp(-dt / tau)
    assert wind.alpha == pytest.approx(alpha, rel=1e-12) and alpha == pytest.approx(0.016529, abs=1e-6)

    def reading(true_speed: float, true_from: float, psi: float, u: float, v: float) -> tuple[float, float]:
        """The anemometer on a ship at heading psi with ground velocity (u, v): apparent = true air velocity - ship's."""
        an, ae = -true_speed * math.cos(true_from), -true_speed * math.sin(true_from)  # air velocity, earth (north, east)
        bx = an * math.cos(psi) + ae * math.sin(psi) - u  # relative air velocity, body axes
        by = -an * math.sin(psi) + ae * math.cos(psi) - v
        return math.hypot(bx, by), math.atan2(-by, -bx)  # speed and the body-axis direction it comes from

    psi, u, v = math.radians(35.0), 1.4, -0.3
    wind.update(*reading(10.0, 0.0, psi, u, v), psi, u, v)
    speed, source = wind.speed_and_from()
    assert speed == pytest.approx(10.0, abs=1e-9) and source == pytest.approx(0.0, abs=1e-9)
    history = []
    for k in range(1, 181):
        wind.update(*reading(20.0, 0.0, psi, u, v), psi, u, v)
        history.append(wind.speed_and_from()[0])
    assert history[59] == pytest.approx(10.0 + 10.0 * (1.0 - math.exp(-60.0 / tau)), rel=2e-3)  # 16.32 m/s
    assert history[179] == pytest.approx(10.0 + 10.0 * (1.0 - math.exp(-3.0)), rel=2e-3)  # 19.50 m/s
    # a gust of +-2 m/s north-south on a 20 m/s mean, after 10 tau: the passed amplitude
    period = 30.0
    w = 2 * math.pi / period
    gain = abs(alpha / (1.0 - (1.0 - alpha) * complex(math.cos(w * dt), -math.sin(w * dt))))
    assert gain == pytest.approx(0.0795, abs=1e-4)
    out = []
    for k in range(600 + 3 * int(period)):
        air_n = -(20.0 + 2.0 * math.sin(w * k * dt))  # from the north: the air moves south
        wind.update(*reading(-air_n, 0.0, psi, u, v), psi, u, v)
        out.append(-wind.vector[0])
    tail = np.array(out[-3 * int(period):])
    assert 0.5 * (tail.max() - tail.min()) == pytest.approx(2.0 * gain, rel=0.02)
    assert tail.mean() == pytest.approx(20.0, abs=0.02)  # the mean passes unchanged (DC gain 1)


# ------------------------------------------------------------------------------------------ on the compiled model
@pytest.mark.parametrize("side_bias", [0.0, 2e-3])
def test_the_compiled_observer_recovers_a_beam_current_and_force_biases_as_its_tuning_predicts(setup, side_bias):
    """Truth: the observer's own compiled model (no model error, no noise, zero actuator rates, no wind), 0.5 m/s
    current from the starboard beam (track frame: current_east = -0.5 m/s), bias_u = 3e-3 m/s^2, bias_r = 2e-3
    deg/s^2 and bias_v = ``side_bias`` (2e-3 m/s^2: a constant side force of 24 kN on the 12,000 t sway mass m + m_y,
    added in a prediction with the true parameters). The first measurement (no transverse log) shows 0.3 m/s of ground
    drift to port, so the prior puts the current at 0.3 m/s (0.2 m/s off) and the biases at 0; the two-axis log reads
    from the first update on.

    The reference: a linear Kalman filter along the true trajectory with Q and R from TUNING (``_expected_q``,
    ``_expected_r``) and the prior from TUNING (disturbances) and the observer's reset rule for the rest, the model's
    Jacobians taken at the true states. The EKF linearises at its estimate instead, so the two covariances agree to
    the linearisation error: within 1 % for the along-track current and the surge bias, 3 % for the yaw bias, 5 % for
    the cross current from 5 s on (its 0.2 m/s prior error is the large one). Doubling any of the noise values (but
    the position and heading sigmas, which the cross current barely sees: tested above) moves one of these sigmas by
    more than that. The errors stay within 3 sigma; the surge bias error follows the reference's linear error
    recursion within 25 % (+ 3e-5 m/s^2); by 120 s, where the reference predicts a cross-current error below 1.6 % of
    the current (0.008 m/s) and a surge-bias error below 4 % of the bias, the estimate is within 4 % (0.02 m/s) and 5 %
    (the EKF's cross current lags the linear prediction: its first update sees the 0.2 m/s prior error nonlinearly).
    The surge bias's 4 % is the quasi-static gear's elastic warp (the surge load depends on the estimated warp
    length, 131 kN/m); the taut prediction, whose tension followed the measured speed, had below 2 %.
    The sway bias is the surge bias's structure (a random walk behind a measured velocity, the same noise values): its
    sigma within 1 %, its error the reference's within 25 % (+ 1e-4 m/s^2, 1.2 kN: the sway balance also sees the
    cross current's 0.2 m/s prior error, which the EKF's first update linearises at the wrong current) and, with the
    side force, within 5 % of
    it by 120 s (the reference: below 2 %). The side force must not corrupt the current: with the two-axis log the
    current is read directly (c = ground - water velocity), so from 5 s on both components stay within 0.01 m/s
    (0.4 deg of crab at 3 kn) whichever the side force; the old ambiguity would have put 24 kN into a cross current
    of the order of Y / (1/2 rho L d U |Y'_v|) = 0.12 m/s (the linear hull's sway damping)."""
    from mpc.observer import DISTURBANCES

    plant, _, build, config = setup
    f, dt, pull = build.observer_functions, 1.0, plant.default_pull
    obs = DisturbanceObserver(f, config.observer, dt)
    obs.reset(_first_measurement(v_ground=-0.3), pull)
    iz = obs.iz
    truth = obs.z.copy()
    truth[iz["current_east"]], truth[iz["bias_u"]], truth[iz["bias_r"]] = -0.5, 3e-3, math.radians(2e-3)
    truth[iz["bias_v"]] = side_bias
    p = obs.parameters(obs.known_environment(pull))
    inputs = np.zeros(f.pred.nu)
    # the reference's Q, R and prior
    Q = np.zeros(f.nz)
    for name, value in _expected_q(f.state_names, dt, TUNING).items():
        Q[iz[name]] = value
    # the states without a tuning key keep the filter's fixed small variances (mpc/observer.py)
    small = {"x": 0.01, "y": 0.01, "psi": 1e-8, "n": 1e-6, "governor": 1e4, "gear_x": 1e-3, "gear_y": 1e-3,
             "delta": 1e-8, "n_ref": 1e-10, "azimuth": 1e-8, "thrust": 1.0}
    for name in f.pred.state_names:
        if Q[iz[name]] == 0.0:
            Q[iz[name]] = small.get(name, 0.01) * dt
    Q = np.diag(Q)
    r = _expected_r(TUNING)
    R = np.diag([r[n] for n in f.measurement_names])
    P = np.full(f.nz, 1e-6)
    for name in f.pred.state_names:
        if name in r:
            P[iz[name]] = r[name]
    for name, value in _expected_p0(TUNING).items():
        P[iz[name]] = value
    P[iz["gear_x"]] = P[iz["gear_y"]] = 25.0
    P[iz["governor"]] = (0.01 * plant.engine.rated_torque) ** 2
    P = np.diag(P)
    e = obs.z - truth
    ix = [iz[n] for n in DISTURBANCES]
    sig_ref, sig_obs, err_ref, err_obs = [], [], [], []
    for k in range(120):
        nxt, F = f.process(truth, inputs, p)
        e, P = F @ e, F @ P @ F.T + Q
        H = f.measure(nxt, p)[1]
        K = np.linalg.solve(H @ P @ H.T + R, H @ P).T
        e, P = e - K @ (H @ e), (np.eye(f.nz) - K @ H) @ P
        truth = nxt
        obs.predict(inputs, p)
        obs.update(dict(zip(f.measurement_names, f.measure(truth, p)[0])), p)
        sig_ref.append(np.sqrt(np.diag(P)[ix])), sig_obs.append(np.sqrt(np.diag(obs.P)[ix]))
        err_ref.append(e[ix]), err_obs.append(obs.z[ix] - truth[ix])
    sig_ref, sig_obs, err_ref, err_obs = map(np.array, (sig_ref, sig_obs, err_ref, err_obs))
    relative = np.abs(sig_obs / sig_ref - 1.0)
    tolerance = {"current_north": 0.01, "current_east": 0.05, "bias_u": 0.01, "bias_v": 0.01, "bias_r": 0.03}
    for j, name in enumerate(DISTURBANCES):
        first = 5 if name == "current_east" else 0
        assert relative[first:, j].max() < tolerance[name], f"{name}: sigma off the Riccati reference by {relative[first:, j].max():.3f}"
    assert np.all(np.abs(err_obs) <= 3.0 * sig_ref), "an error outside 3 sigma"
    bu = DISTURBANCES.index("bias_u")
    assert np.all(np.abs(err_obs[10:, bu] - err_ref[10:, bu]) <= 0.25 * np.abs(err_ref[10:, bu]) + 3e-5)
    ce = DISTURBANCES.index("current_east")
    assert abs(err_ref[-1, ce]) < 0.008 and abs(err_ref[-1, bu]) < 0.04 * 3e-3  # the reference's prediction
    assert abs(err_obs[-1, ce]) < 0.02 and abs(err_obs[-1, bu]) < 0.05 * 3e-3
    bv = DISTURBANCES.index("bias_v")
    assert np.all(np.abs(err_obs[10:, bv] - err_ref[10:, bv]) <= 0.25 * np.abs(err_ref[10:, bv]) + 1e-4)
    if side_bias:
        assert abs(err_ref[-1, bv]) < 0.02 * side_bias and abs(err_obs[-1, bv]) < 0.05 * side_bias
    currents = [DISTURBANCES.index("current_north"), ce]
    assert np.abs(err_obs[5:, currents]).max() <= 0.01, "the side force leaked into the current estimate"
