"""The MPC's disturbance observer (mpc.observer) converges to a constant current and to an unmodelled wind load.

The plant is ship.simulator (towed gear with mass, exact actuator paths), steered by a plain heading-hold
rudder law at 88 rpm with the thruster off; the observer gets what the environment's observation and the
instruments give (position across and along, heading, GNSS velocity, log, rate of turn, rpm, torque meter,
actuator feedback, the anemometer's apparent wind), computed here from the plant state with the same
functions the environment uses (envs.signals, ship.wind.relative_wind). It never sees the current, nor (case
2) the wind.

Both runs start out of balance (0.3 m/s of sway through the water), so the observer's prior is off by that much.

1. Current 0.75 m/s from 120 deg and a steady BF 7 wind (17.1 m/s) and sea (Hs 4.2 m) from 60 deg, the wind read
   by the anemometer: the estimated current is within 0.05 m/s of the true one (both components) from 30 s on
   (measured: from 13 s on, within 0.02 m/s from 29 s; the log and the GNSS give the along-ship component at
   once, the sway dynamics the rest) and within 0.01 m/s at 300 s (measured 2e-4), and the surge bias stays
   below 1e-3 m/s^2 (7 kN: what the taut trawl and the smoothing leave; measured 3.6e-4).
2. Current 0.5 m/s and BF 7 wind, both from ahead, no waves, the anemometer dead (the observer predicts no wind):
   the whole wind drag is a bias the observer must find. From 60 s on, bias_u is within 10 % of the wind's surge
   load over the surge mass, X_wind / (m + m_x), computed from the plant's own force breakdown at the true
   states (DNV-ST-0111: X = -0.7 q A_F cos(a), 52 kN here; measured: within 15 % from 14 s, 5 % from 20 s,
   3 % from 23 s on), and the current within 0.05 m/s (measured 1e-4).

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
    y["shaft_torque_ratio"] = float(np.ravel(sig["shaft_torque_ratio"])[0])
    speed, angle = relative_wind(numpy_ops, e["wind_speed"], e["wind_from"], s["psi"], s["u"], s["v"])
    return y, (float(speed[0]), float(angle[0]))


def _run(setup, env: np.ndarray, seconds: int, anemometer: bool = True):
    """Trawl for ``seconds`` under a heading-hold rudder; returns the observer and its estimate history.

    The run starts out of balance: 0.3 m/s of sway and 0.2 deg/s of yaw through the water on top of the current's
    drift, so the observer's prior (a ship trawling straight: no drift through the water) is 0.3 m/s off."""
    plant, sim, build, config = setup
    obs = DisturbanceObserver(build.observer_functions, config.observer, DT)
    pred = build.pred
    state = plant.initial_state(1.5433, 88 / 60, 0.0, 1, env)
    state[0, IDX["v"]] += 0.3
    state[0, IDX["r"]] += math.radians(0.2)
    history, states = [], []
    for k in range(seconds):
        y, wind = _measure(plant, state, env)
        if not anemometer:
            wind = (0.0, 0.0)
        obs.wind.update(wind[0], wind[1], y["psi"], y["u"], y["v"])
        if k == 0:
            obs.reset(y, plant.default_pull)
        else:
            obs.predict(inputs, p_prev)
            obs.update(y, obs.parameters(obs.known_environment(plant.default_pull)))
        history.append(dict(obs.disturbances()))
        states.append(state[0].copy())
        delta = float(np.clip(-2.0 * y["psi"] - 30.0 * y["r"], -0.6, 0.6))
        commands = np.array([[delta, 88 / 60, 0.0, 0.0]])
        inputs = pred.inputs_for_commands(state[0], dict(zip(COMMANDS, commands[0])), DT)
        p_prev = obs.parameters(obs.known_environment(plant.default_pull))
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
    assert relative[60:].max() < 0.10, f"bias_u {bias_u[-1]:.3g} against the wind's {expected[-1]:.3g} m/s^2"
    cn = env[0, ENV_IDX["current_north"]]
    assert np.abs(np.array([h["current_north"] for h in history])[60:] - cn).max() < 0.05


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
    "bias_r_degs2": 2e-4,            # yaw bias random walk, deg/s^2 per sqrt(s)
    "initial_current_ms": 0.5,       # prior sigma of the current, m/s
    "initial_bias_u_ms2": 5e-3,      # prior sigma of the surge bias, m/s^2
    "initial_bias_r_degs2": 5e-3,    # prior sigma of the yaw bias, deg/s^2
    "measured_velocity_ms": 0.02,    # GNSS velocity and log sigma, m/s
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
            "bias_u": t["bias_u_ms2"] ** 2 * dt, "bias_r": (t["bias_r_degs2"] * rad) ** 2 * dt,
            "gear_x": t["gear_ms"] ** 2 * dt, "gear_y": t["gear_ms"] ** 2 * dt}


def _expected_r(t: dict) -> dict:
    """Measurement variance per sample: sigma^2, deg -> rad."""
    rad = math.pi / 180.0
    r = {"y": t["position_m"] ** 2, "psi": (t["heading_deg"] * rad) ** 2, "u": t["measured_velocity_ms"] ** 2,
         "v": t["measured_velocity_ms"] ** 2, "u_water": t["measured_velocity_ms"] ** 2,
         "r": (t["measured_yaw_rate_degs"] * rad) ** 2, "shaft_torque_ratio": t["measured_torque_ratio"] ** 2,
         "gear_aft": t["measured_gear_m"] ** 2, "gear_starboard": t["measured_gear_m"] ** 2}
    r.update({n: s**2 for n, s in FIXED_SIGMA.items()})
    return r


def _expected_p0(t: dict) -> dict:
    """Prior variances of the disturbances: sigma^2, deg -> rad."""
    rad = math.pi / 180.0
    return {"current_north": t["initial_current_ms"] ** 2, "current_east": t["initial_current_ms"] ** 2,
            "bias_u": t["initial_bias_u_ms2"] ** 2, "bias_r": (t["initial_bias_r_degs2"] * rad) ** 2}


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
def test_the_compiled_observer_recovers_a_beam_current_and_force_biases_as_its_tuning_predicts(setup):
    """Truth: the observer's own compiled model (no model error, no noise, zero actuator rates, no wind), 0.5 m/s
    current from the starboard beam (track frame: current_east = -0.5 m/s), bias_u = 3e-3 m/s^2, bias_r = 2e-3
    deg/s^2. The first measurement shows 0.3 m/s of ground drift to port, so the prior puts the current at 0.3 m/s
    (0.2 m/s off) and the biases at 0.

    The reference: a linear Kalman filter along the true trajectory with Q and R from TUNING (``_expected_q``,
    ``_expected_r``) and the prior from TUNING (disturbances) and the observer's reset rule for the rest, the model's
    Jacobians taken at the true states. The EKF linearises at its estimate instead, so the two covariances agree to
    the linearisation error: within 1 % for the along-track current and the surge bias, 3 % for the yaw bias, 5 % for
    the cross current from 5 s on (its 0.2 m/s prior error is the large one). Doubling any of the noise values (but
    the position and heading sigmas, which the cross current barely sees: tested above) moves one of these sigmas by
    more than that. The errors stay within 3 sigma; the surge bias error follows the reference's linear error
    recursion within 25 % (+ 3e-5 m/s^2); by 120 s, where the reference predicts a cross-current error below 1.6 % of
    the current (0.008 m/s) and a surge-bias error below 2 % of the bias, the estimate is within 4 % (0.02 m/s) and 5 %
    (the EKF's cross current lags the linear prediction: its first update sees the 0.2 m/s prior error nonlinearly)."""
    from mpc.observer import DISTURBANCES

    plant, _, build, config = setup
    f, dt, pull = build.observer_functions, 1.0, plant.default_pull
    obs = DisturbanceObserver(f, config.observer, dt)
    obs.reset(_first_measurement(v_ground=-0.3), pull)
    iz = obs.iz
    truth = obs.z.copy()
    truth[iz["current_east"]], truth[iz["bias_u"]], truth[iz["bias_r"]] = -0.5, 3e-3, math.radians(2e-3)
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
    tolerance = {"current_north": 0.01, "current_east": 0.05, "bias_u": 0.01, "bias_r": 0.03}
    for j, name in enumerate(DISTURBANCES):
        first = 5 if name == "current_east" else 0
        assert relative[first:, j].max() < tolerance[name], f"{name}: sigma off the Riccati reference by {relative[first:, j].max():.3f}"
    assert np.all(np.abs(err_obs) <= 3.0 * sig_ref), "an error outside 3 sigma"
    bu = DISTURBANCES.index("bias_u")
    assert np.all(np.abs(err_obs[10:, bu] - err_ref[10:, bu]) <= 0.25 * np.abs(err_ref[10:, bu]) + 3e-5)
    ce = DISTURBANCES.index("current_east")
    assert abs(err_ref[-1, ce]) < 0.008 and abs(err_ref[-1, bu]) < 0.02 * 3e-3  # the reference's prediction
    assert abs(err_obs[-1, ce]) < 0.02 and abs(err_obs[-1, bu]) < 0.05 * 3e-3
