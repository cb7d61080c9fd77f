"""Equations of motion and integrator: one model for numpy and CasADi, symmetry, rest, batching, bad input."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from ship.model import COMMANDS, ENVIRONMENT, IDX, STATE
from ship.simulator import Simulator
from ship.xp import casadi_ops, numpy_ops

from .conftest import model_from, vessel_dict


def random_states(model, n, rng):
    """Random states over the whole envelope, including astern, pure sway and near-zero speed."""
    s = np.zeros((n, len(STATE)))
    s[:, IDX["x"]] = rng.uniform(-500, 500, n)
    s[:, IDX["y"]] = rng.uniform(-500, 500, n)
    s[:, IDX["psi"]] = rng.uniform(-math.pi, math.pi, n)
    s[:, IDX["u"]] = rng.uniform(-2, 4, n)
    s[:, IDX["v"]] = rng.uniform(-2, 2, n)
    s[:, IDX["r"]] = rng.uniform(-0.05, 0.05, n)
    s[:5, IDX["u"]] = s[:5, IDX["v"]] = 0.0
    s[:, IDX["delta"]] = rng.uniform(-0.6, 0.6, n)
    s[:, IDX["n"]] = rng.uniform(0, model.limits.n_max, n)
    s[:, IDX["azimuth"]] = rng.uniform(-math.pi, math.pi, n)
    s[:, IDX["thrust"]] = rng.uniform(0, model.max_thrust, n)
    ang = s[:, IDX["psi"]] + rng.uniform(-1, 1, n)
    s[:, IDX["gear_x"]] = s[:, IDX["x"]] - 39.3 * np.cos(s[:, IDX["psi"]]) - 500 * np.cos(ang)
    s[:, IDX["gear_y"]] = s[:, IDX["y"]] - 39.3 * np.sin(s[:, IDX["psi"]]) - 500 * np.sin(ang)
    cmd = np.column_stack([rng.uniform(-0.7, 0.7, n), rng.uniform(0, 2, n), rng.uniform(-4, 4, n), rng.uniform(0, 3e5, n)])
    env = np.column_stack([rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n), rng.uniform(0, 4e5, n),
                           rng.uniform(0, 30, n), rng.uniform(-4, 4, n), rng.uniform(0, 8, n), rng.uniform(5, 12, n),
                           rng.uniform(-4, 4, n)])
    assert env.shape[1] == len(ENVIRONMENT)
    return s, cmd, env


@pytest.mark.parametrize("vessel", ["trawler", "kvlcc2_l7"])
def test_casadi_symbols_match_numpy(vessel, request):
    """DESIGN principle 1: the force code evaluated on CasADi symbols equals the numpy evaluation (1e-9 rel)."""
    model = request.getfixturevalue(vessel.replace("kvlcc2_l7", "kvlcc2_l7"))
    rng = np.random.default_rng(7)
    x = ca.SX.sym("x", len(STATE))
    p = ca.SX.sym("p", len(ENVIRONMENT))
    s_sym = {name: x[i] for i, name in enumerate(STATE)}
    e_sym = {name: p[i] for i, name in enumerate(ENVIRONMENT)}
    d_sym = model.derivatives(casadi_ops, s_sym, e_sym)
    keys = sorted(d_sym)
    f = ca.Function("f", [x, p], [ca.vertcat(*[d_sym[k] for k in keys])])
    states, _, envs = random_states(model, 200, rng)
    d_np = model.derivatives(numpy_ops, {n: states[:, i] for i, n in enumerate(STATE)}, {n: envs[:, i] for i, n in enumerate(ENVIRONMENT)})
    for i in range(states.shape[0]):
        got = np.asarray(f(states[i], envs[i])).ravel()
        want = np.array([d_np[k][i] for k in keys])
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * (1 + np.abs(want).max()))


def test_compiled_batch_matches_numpy_and_single(trawler, trawler_sim):
    rng = np.random.default_rng(3)
    s, cmd, env = random_states(trawler, 64, rng)
    numpy_sim = Simulator(trawler, "numpy")
    a = trawler_sim.control_step(s, cmd, env)
    b = numpy_sim.control_step(s, cmd, env)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    one = np.vstack([trawler_sim.control_step(s[i:i + 1], cmd[i:i + 1], env[i:i + 1]) for i in range(5)])
    np.testing.assert_array_equal(one, a[:5])  # the batch of N is N batches of one, bit for bit


def _symmetric_l7():
    data = vessel_dict("kvlcc2_l7")
    data["rudder"]["gamma_negative"] = data["rudder"]["gamma_positive"]
    data["propeller"]["wake"]["c2_negative"] = data["propeller"]["wake"]["c2_positive"]
    return model_from(data)


def _symmetric_trawler():
    data = vessel_dict("trawler")
    data["rudder"]["k2_port"] = data["rudder"]["k2_starboard"] = 1.0
    return model_from(data)


@pytest.mark.parametrize("build", [_symmetric_l7, _symmetric_trawler])
def test_port_starboard_mirror_symmetry(build):
    """A symmetric configuration mirrored (y, psi, v, r, delta, azimuth negated) gives the mirrored trajectory."""
    model = build()
    sim = Simulator(model, "numpy")
    rng = np.random.default_rng(11)
    s, cmd, env = random_states(model, 16, rng)
    mirror_s = s.copy()
    for name in ("y", "psi", "v", "r", "delta", "azimuth", "gear_y", "gear_vy"):
        mirror_s[:, IDX[name]] *= -1
    mirror_cmd = cmd.copy()
    mirror_cmd[:, [0, 2]] *= -1
    mirror_env = env.copy()
    for name in ("current_east", "wind_from", "wave_from"):
        mirror_env[:, ENVIRONMENT.index(name)] *= -1
    a, b = s, mirror_s
    for _ in range(20):
        a = sim.control_step(a, cmd, env)
        b = sim.control_step(b, mirror_cmd, mirror_env)
    sign = np.ones(len(STATE))
    for name in ("y", "psi", "v", "r", "delta", "azimuth", "gear_y", "gear_vy"):
        sign[IDX[name]] = -1
    np.testing.assert_allclose(b, a * sign, rtol=1e-9, atol=1e-8)


def test_port_starboard_turns_mirror(kvlcc2_l7):
    from ship.studies.manoeuvre import turning

    model = _symmetric_l7()
    sim = Simulator(model)
    stbd, _ = turning(model, 35, "starboard", duration=60, sim=sim)
    port, _ = turning(model, 35, "port", duration=60, sim=sim)
    for key in ("advance_L", "transfer_L", "tactical_diameter_L"):
        assert port[key] == pytest.approx(stbd[key], rel=1e-9)


def test_ship_left_alone_comes_to_rest(trawler, trawler_sim):
    """Calm water, no trawl, propeller stopped, rudder amidships: a moving ship loses all its way.

    (The published MMG cubic model of KVLCC2 has only quadratic damping at low speed, so its speed
    decays as 1/t and never quite stops; the trawler's extended hull model is the one meant for rest.)
    """
    model, sim = trawler, trawler_sim
    s = model.initial_state(3.0, 0.0)
    s[0, IDX["v"]], s[0, IDX["r"]] = 0.8, 0.01
    cmd = np.zeros((1, len(COMMANDS)))
    env = model.environment(1, pull=0.0)
    speeds = []
    steps = int(3600 / sim.control_interval_s)
    for _ in range(steps):
        s = sim.control_step(s, cmd, env)
        speeds.append(math.hypot(s[0, IDX["u"]], s[0, IDX["v"]]))
    assert np.isfinite(s).all()
    assert speeds[-1] < 0.05 and abs(s[0, IDX["r"]]) < 1e-3
    assert max(speeds[len(speeds) // 2:]) < 0.3  # no spurious re-acceleration


def test_nan_command_is_a_clear_error(trawler_sim, trawler):
    s = trawler.initial_state(1.5, 1.4)
    cmd = np.array([[float("nan"), 1.4, 0.0, 0.0]])
    with pytest.raises(ValueError, match="command 'delta_cmd' of ship 0 is nan"):
        trawler_sim.control_step(s, cmd, trawler.environment())
    with pytest.raises(ValueError, match=r"commands must have shape \(N, 4\)"):
        trawler_sim.control_step(s, cmd[:, :3], trawler.environment())


def test_actuator_rates_and_limits(trawler, trawler_sim):
    """Rudder moves at 2.32 deg/s to at most 35 deg; rpm command rate 10 rpm/s; thrust lag 5 s; azimuth 12 deg/s. The
    thrust command, 90 % of T_max, is under the PTO's cap at these shaft speeds (tests/test_trawl_task.py tests the
    cap: 98.6 % of T_max at 88 rpm)."""
    s = trawler.initial_state(1.5432, 88 / 60)
    cmd = np.array([[math.radians(60), 100 / 60, math.radians(90), 0.9 * trawler.max_thrust]])
    env = trawler.environment()
    s1 = trawler_sim.control_step(s, cmd, env)
    assert math.degrees(s1[0, IDX["delta"]]) == pytest.approx(2.32)
    assert s1[0, IDX["n_ref"]] * 60 == pytest.approx(98.0)  # the set point moves at 10 rpm/s
    assert 88.0 < s1[0, IDX["n"]] * 60 < 98.0  # the shaft follows through the governor and its inertia
    assert math.degrees(s1[0, IDX["azimuth"]]) == pytest.approx(12.0)
    assert s1[0, IDX["thrust"]] == pytest.approx(0.9 * trawler.max_thrust * (1 - math.exp(-1 / 5)))
    for _ in range(30):
        s1 = trawler_sim.control_step(s1, cmd, env)
    assert math.degrees(s1[0, IDX["delta"]]) == pytest.approx(35.0)
    assert s1[0, IDX["n_ref"]] * 60 == pytest.approx(100.0)
    assert math.degrees(s1[0, IDX["azimuth"]]) == pytest.approx(90.0)
