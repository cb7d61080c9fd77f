"""The symbolic model bundle (ship.symbolic) is the model's own code: it agrees with the numpy path."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ship import overload
from ship.integrator import substeps
from ship.layout import COMMANDS, ENV_IDX, ENVIRONMENT, IDX, STATE
from ship.model import ModelOptions, load_model
from ship.symbolic import SIGNALS, build_symbolic
from ship.xp import numpy_ops


@pytest.fixture(scope="module")
def trawler_bundle():
    return build_symbolic("trawler")


def _turning_state(model, env):
    """The trawler at 3 kn, 95 rpm, rudder 20 deg, thruster 60 kN at 70 deg, in a beam wind (a non-trivial state)."""
    x = model.initial_state(1.543, 95 / 60, psi=0.3, env=env)
    x[0, IDX["delta"]] = math.radians(20)
    x[0, IDX["r"]] = 0.004
    x[0, IDX["v"]] = -0.2
    x[0, IDX["azimuth"]], x[0, IDX["thrust"]] = math.radians(70), 60e3
    return x


def _env(model):
    env = model.environment(1, current=(0.3, -0.4))
    env[0, ENV_IDX["wind_speed"]], env[0, ENV_IDX["wind_from"]] = 20.0, math.radians(90)
    env[0, ENV_IDX["wave_hs"]], env[0, ENV_IDX["wave_tp"]], env[0, ENV_IDX["wave_from"]] = 4.0, 9.0, math.radians(100)
    return env


def test_dimensions_and_names(trawler_bundle):
    b = trawler_bundle
    assert (b.nx, b.nu, b.np) == (len(STATE), len(COMMANDS), len(ENVIRONMENT))
    assert b.control_step.size1_in(0) == b.nx and b.control_step.size1_out(0) == b.nx
    assert b.signal_names == SIGNALS and b.signals.n_out() == len(SIGNALS)
    assert b.control_interval_s == pytest.approx(b.substep_s * round(b.control_interval_s / b.substep_s))


def test_control_step_equals_numpy(trawler_bundle):
    model = trawler_bundle.model
    env = _env(model)
    x = _turning_state(model, env)
    u = np.array([[math.radians(-10), 90 / 60, math.radians(120), 100e3]])
    count = int(round(trawler_bundle.control_interval_s / trawler_bundle.substep_s))
    ref = np.array(substeps(numpy_ops, model, list(x.T), list(u.T), list(env.T), trawler_bundle.substep_s, count)).ravel()
    got = np.asarray(trawler_bundle.control_step(x[0], u[0], env[0])).ravel()
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)


def test_dynamics_and_signals_equal_the_model(trawler_bundle):
    model = trawler_bundle.model
    env = _env(model)
    x = _turning_state(model, env)
    d = model.derivatives(numpy_ops, {n: x[:, i] for i, n in enumerate(STATE)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
    xdot = np.asarray(trawler_bundle.dynamics(x[0], env[0])).ravel()
    for name in ("u", "v", "r", "n", "psi"):
        assert xdot[IDX[name]] == pytest.approx(float(np.ravel(d[name])[0]), rel=1e-9, abs=1e-12)
    sig = dict(zip(SIGNALS, (float(v) for v in trawler_bundle.signals(x[0], env[0]))))
    ratio = float(overload.shaft_torque_ratio(model, x, env)[0])
    load = float(overload.engine_load(model, x, env)[0])
    assert sig["shaft_torque_ratio"] == pytest.approx(ratio, rel=1e-12)
    assert sig["engine_load_ratio"] == pytest.approx(load, rel=1e-12)
    # the thruster's 60 kN: its PTO loads the engine by P / (0.89 2 pi n) beside the propeller, at most the spare torque
    # under the limiter (1.1 Q_rated at 95 rpm) less the governor's 5 % reserve, and the PTO's rating (1500 kW at 100 rpm)
    p = model.thruster.rated_power * (60e3 / model.thruster.max_thrust) ** 1.5
    n = float(x[0, IDX["n"]])
    omega, q_rated = 2 * math.pi * n, model.engine.rated_torque
    share = min(p / (0.89 * omega), max(1.1 - 0.05 - ratio, 0.0) * q_rated, 1500e3 / (2 * math.pi * 100 / 60))
    assert load - ratio == pytest.approx(share / q_rated, rel=1e-9)
    delivered = min(p, share * omega * 0.89) / model.thruster.rated_power
    # the margin is the load less one, by definition; the torque in N m over the rating gives the ratio
    assert sig["overload_margin"] == pytest.approx(load - 1.0, abs=1e-12)
    assert sig["prop_torque_Nm"] / model.engine.rated_torque == pytest.approx(ratio, rel=1e-12)
    assert sig["thruster_power_ratio"] == pytest.approx(delivered, rel=1e-9)


def test_a_different_configuration_is_the_same_code():
    """The bundle built with other ModelOptions uses those options (here the Isherwood wind)."""
    b = build_symbolic("trawler", ModelOptions(wind_model="isherwood"))
    assert b.model.options.wind_model == "isherwood"
    dnv = build_symbolic(load_model("trawler"))
    env = _env(b.model)
    x = _turning_state(b.model, env)
    assert float(b.dynamics(x[0], env[0])[IDX["v"]]) != pytest.approx(float(dnv.dynamics(x[0], env[0])[IDX["v"]]), rel=1e-3)
