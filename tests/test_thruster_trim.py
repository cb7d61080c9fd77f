"""The thruster-assisted settled tow (ship.thruster_trim.settle_with_thruster).

The premise, from ship.trim itself: with the MMG 2015 rudder (configs/vessels/trawler_mmg_rudder.yaml) the trawler
has no rudder-only balance in the BF 9 stern-quartering sea (it needs more than its 35 deg at a crab of about 60 deg),
while the default trawler holds it with about 20 deg. The balance found with the thruster is checked by evaluating
the plant's force code in numpy (ship.xp.numpy_ops: not the CasADi expressions the NLP was solved on) at it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs.vector import TrackKeepingVectorEnv
from ship.layout import ENVIRONMENT, IDX, STATE
from ship.model import load_model
from ship.overload import engine_load_ratio
from ship.thruster_trim import assist, settle_with_thruster
from ship.trim import SETTLE_METHODS, settle
from ship.xp import numpy_ops

QUARTER = dict(wind_from_deg=135.0, wave_from_deg=135.0, current_from_deg=135.0)
LOAD_LIMIT = 0.95  # envs.config InitialSpec.settled_torque_ratio's default


def mean_weather(vessel: str, scenario: str) -> tuple[np.ndarray, object]:
    """The BF 9 stern-quartering mean weather (one row of ENVIRONMENT) of the env on ``vessel``, and the env's core."""
    env = TrackKeepingVectorEnv(1, config="trackkeeping", vessel=vessel, weather={"scenarios": [scenario], "random_directions": True})
    env.reset(seed=[900001], options={"weather": [dict(scenario=scenario, **QUARTER)]})
    core = env.core
    return np.array([core.weather.draws[0].weather.environment(1)[0]]), core


@pytest.fixture(scope="module")
def mmg():
    return mean_weather("trawler_mmg_rudder", "bf9_mmg_rudder")


def numpy_balance(model, state: np.ndarray, env: np.ndarray) -> tuple[np.ndarray, float]:
    """The accelerations (du/dt, dv/dt m/s^2, dr/dt x Lpp) and the engine load of one state, by the numpy force code."""
    s = {n: state[:, i] for i, n in enumerate(STATE)}
    e = {n: env[:, i] for i, n in enumerate(ENVIRONMENT)}
    d = model.derivatives(numpy_ops, s, e)
    load = engine_load_ratio(model, model.forces(numpy_ops, s, e), state[:, 0])
    return np.array([d["u"][0], d["v"][0], d["r"][0] * model.lpp]), float(np.asarray(load).ravel()[0])


def test_the_mmg_rudder_alone_cannot_hold_the_bf9_quartering_tow(mmg):
    env, core = mmg
    lo, hi = core.actions.rpm_bounds
    rudder_only = settle(core.model, np.zeros(1), core.speed, env, (lo, hi), LOAD_LIMIT)
    assert not rudder_only.settled[0]
    default_env, default_core = mean_weather("trawler", "bf9")
    default = settle(default_core.model, np.zeros(1), default_core.speed, default_env, (lo, hi), LOAD_LIMIT)
    assert default.settled[0] and abs(math.degrees(default.state[0, IDX["delta"]])) < 25.0


def test_the_thruster_balance_holds_in_the_plants_own_force_code(mmg):
    env, core = mmg
    model = core.model
    lo, hi = core.actions.rpm_bounds
    trim = settle_with_thruster(model, np.zeros(1), core.speed, env, (lo, hi), LOAD_LIMIT)
    assert trim.settled[0] and SETTLE_METHODS[trim.method[0]] == "thruster"
    state = trim.state
    accelerations, load = numpy_balance(model, state, env)
    assert np.abs(accelerations).max() < 1e-5  # m/s^2: IPOPT's 1e-6 on the CasADi form, re-evaluated in numpy
    assert load <= LOAD_LIMIT + 1e-6 and load == pytest.approx(trim.torque_ratio[0], abs=1e-6)
    assert abs(state[0, IDX["delta"]]) <= model.limits.rudder_max
    assert 0.0 < state[0, IDX["thrust"]] <= model.thruster.command_limit
    assert lo <= state[0, IDX["n"]] <= hi
    # at rest relative to its balance: straight (r = 0), at the trawling speed through the water
    assert state[0, IDX["r"]] == 0.0
    cn, ce = env[0, ENVIRONMENT.index("current_north")], env[0, ENVIRONMENT.index("current_east")]
    psi, u, v = state[0, IDX["psi"]], state[0, IDX["u"]], state[0, IDX["v"]]
    ground = np.array([u * math.cos(psi) - v * math.sin(psi), u * math.sin(psi) + v * math.cos(psi)])
    assert np.hypot(*(ground - [cn, ce])) == pytest.approx(core.speed, rel=1e-9)
    assert abs(ground[1]) < 1e-9  # the ground track along the course (north)
    # the governor holds the load: the shaft does not accelerate at the start
    d = model.derivatives(numpy_ops, {n: state[:, i] for i, n in enumerate(STATE)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
    assert abs(float(np.asarray(d["n"]).ravel()[0])) < 1e-6


def test_of_the_balances_it_takes_the_one_with_least_actuator_effort(mmg):
    """Against a balance of more thrust: the effort (delta/delta_max)^2 + (T/T_max)^2 of the answer is the least of
    the starts' converged balances, and it keeps room on the rudder (not at its stop)."""
    env, core = mmg
    model = core.model
    lo, hi = core.actions.rpm_bounds
    trim = settle_with_thruster(model, np.zeros(1), core.speed, env, (lo, hi), LOAD_LIMIT)
    delta, thrust = trim.state[0, IDX["delta"]], trim.state[0, IDX["thrust"]]
    effort = (delta / model.limits.rudder_max) ** 2 + (thrust / model.thruster.command_limit) ** 2
    assert abs(delta) < model.limits.rudder_max - math.radians(5.0)
    # the rudder-heavy balance of a lower load limit (less thrust: the PTO draws on the engine) costs more effort
    from ship.trim import _known_at

    known = _known_at(model, np.zeros(1), np.full(1, core.speed), env, np.full(1, 0.5 * (lo + hi)))
    z, found, _, _ = assist(model, known, env, lo, hi, 0.92)
    if found[0]:
        other = (z[0, 1] / model.limits.rudder_max) ** 2 + (z[0, 4] / model.thruster.command_limit) ** 2
        assert other >= effort - 1e-9


def test_only_the_ships_the_rudder_cannot_hold_use_the_thruster():
    env, core = mean_weather("trawler", "bf9")
    lo, hi = core.actions.rpm_bounds
    plain = settle(core.model, np.zeros(1), core.speed, env, (lo, hi), LOAD_LIMIT)
    assisted = settle_with_thruster(core.model, np.zeros(1), core.speed, env, (lo, hi), LOAD_LIMIT)
    assert np.array_equal(plain.state, assisted.state) and np.array_equal(plain.method, assisted.method)
    assert assisted.state[0, IDX["thrust"]] == 0.0


def test_a_vessel_without_a_thruster_is_refused_by_name():
    model = load_model("kvlcc2")
    with pytest.raises(ValueError, match="kvlcc2.*no thruster"):
        assist(model, np.zeros((1, 7)), np.zeros((1, len(ENVIRONMENT))), 0.5, 1.5, 0.95)


def test_the_env_starts_the_mmg_rudders_quartering_tow_in_the_thruster_balance():
    venv = TrackKeepingVectorEnv(1, config="trackkeeping", vessel="trawler_mmg_rudder",
                                 weather={"scenarios": ["bf9_mmg_rudder"], "random_directions": True})
    _, info = venv.reset(seed=[900001], options={"weather": [dict(scenario="bf9_mmg_rudder", **QUARTER)]})
    assert info["settled"][0]
    assert SETTLE_METHODS[info["settle_method"][0]] == "thruster"
    assert venv.core.state[0, IDX["thrust"]] > 0.0
    without = TrackKeepingVectorEnv(1, config="trackkeeping", vessel="trawler_mmg_rudder", actions={"thruster": False},
                                    weather={"scenarios": ["bf9_mmg_rudder"], "random_directions": True})
    _, info = without.reset(seed=[900001], options={"weather": [dict(scenario="bf9_mmg_rudder", **QUARTER)]})
    assert not info["settled"][0]  # no thruster in the actions: the rudder alone, which cannot hold it
