"""ship.trim: the settled state of a trawler in its mean weather, and the settled start of the task.

The checks are independent of the trim's own solve: the accelerations of the trim state evaluated on the numpy
model (the solve runs compiled CasADi code), the straight-ahead self-propulsion rpm of ship.selfprop (a scalar root
search on the surge force alone), the mirror symmetry of the hull, and the plant stepped with the trim's commands
held (an equilibrium stays put, a ship started straight ahead does not).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ship import units
from ship.layout import ENV_IDX, ENVIRONMENT, IDX, STATE
from ship.model import load_model
from ship.overload import engine_load_ratio
from ship.scenario import load_scenario, resolve_weather
from ship.selfprop import balancing_rps
from ship.simulator import Simulator
from ship.trim import ground_velocity, settle
from ship.xp import numpy_ops

SPEED = units.knots_to_ms(3.0)
RPM = (units.rpm_to_rps(76.0), units.rpm_to_rps(100.0))  # the task's action range


@pytest.fixture(scope="module")
def model():
    return load_model("trawler")


def _weather(model, beaufort: int, wind_deg: float, current_deg: float | None = None):
    """The mean environment row (1, n) of configs/scenarios/bf<beaufort> with wind and waves from ``wind_deg``."""
    mean = resolve_weather(load_scenario(f"bf{beaufort}"), model)
    c = wind_deg if current_deg is None else current_deg
    w = dataclasses.replace(mean, wind_from=math.radians(wind_deg), wave_from=math.radians(wind_deg),
                            current_from=math.radians(c))
    return w.environment(1)


def _accelerations(model, state, env):
    s = {n: state[:, i] for i, n in enumerate(STATE)}
    d = model.derivatives(numpy_ops, s, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
    f = model.forces(numpy_ops, s, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
    return d, engine_load_ratio(model, f, s["u"])


def test_ground_velocity_runs_along_the_course_at_the_speed_through_the_water():
    course = np.radians([0.0, 30.0, 200.0])
    cn, ce = np.array([0.3, -0.5, 0.0]), np.array([-0.6, 0.2, 0.75])
    g = ground_velocity(course, SPEED, cn, ce)
    across = -g[:, 0] * np.sin(course) + g[:, 1] * np.cos(course)
    along = g[:, 0] * np.cos(course) + g[:, 1] * np.sin(course)
    assert np.abs(across) == pytest.approx(np.zeros(3), abs=1e-12) and (along > 0).all()
    assert np.hypot(g[:, 0] - cn, g[:, 1] - ce) == pytest.approx(np.full(3, SPEED), rel=1e-12)
    with pytest.raises(ValueError, match="across the course is not slower"):
        ground_velocity(np.zeros(1), 0.5, np.zeros(1), np.array([0.6]))


def test_calm_water_trim_is_the_straight_ahead_self_propulsion_point(model):
    """No wind, waves or current: heading on the course, rudder amidships and the rpm at which the surge force
    balances at 3 kn with the 40 t pull, as ship.selfprop's independent root search on the surge force finds it
    (hull, propeller, rudder and gear); selfprop leaves out the air drag of the ship's own way (383 N, 0.1 % of the
    thrust, 0.05 % of the rpm), which is added to its pull here."""
    env = model.environment(1)
    trim = settle(model, np.radians([25.0]), SPEED, env)
    assert trim.settled.all()
    s = {n: trim.state[:, i] for i, n in enumerate(STATE)}
    air = float(model.forces(numpy_ops, s, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})["wind"][0][0])
    assert -1000.0 < air < 0.0
    n = balancing_rps(model, SPEED, float(env[0, ENV_IDX["pull"]]) - air)
    assert trim.state[0, IDX["n"]] == pytest.approx(n, rel=1e-6)
    assert trim.state[0, IDX["psi"]] == pytest.approx(math.radians(25.0), abs=1e-6)
    assert abs(trim.state[0, IDX["delta"]]) < math.radians(1.0)
    assert trim.speed[0] == pytest.approx(SPEED)


@pytest.mark.parametrize("beaufort, wind_deg, current_deg", [(6, 90, 90), (8, 135, 135), (9, 270, 45), (9, 60, 300)])
def test_trim_is_an_equilibrium_of_the_numpy_model(model, beaufort, wind_deg, current_deg):
    """Every acceleration of the trim state, the towed gear's included, vanishes on the numpy path of the model (the
    solve ran the compiled CasADi path); the ship moves along the course over ground at its speed through the water."""
    env = _weather(model, beaufort, wind_deg, current_deg)
    trim = settle(model, np.zeros(1), SPEED, env, RPM, 0.95)
    assert trim.settled.all()
    d, _ = _accelerations(model, trim.state, env)
    for name, scale in (("u", 1.0), ("v", 1.0), ("r", model.lpp), ("gear_vx", 1.0), ("gear_vy", 1.0)):
        assert abs(d[name][0] * scale) < 1e-5, name
    assert d["y"][0] == pytest.approx(0.0, abs=1e-9)  # no ground velocity across a northward course
    s = trim.state[0]
    ur = s[IDX["u"]] - (env[0, ENV_IDX["current_north"]] * math.cos(s[IDX["psi"]]) + env[0, ENV_IDX["current_east"]] * math.sin(s[IDX["psi"]]))
    vr = s[IDX["v"]] - (-env[0, ENV_IDX["current_north"]] * math.sin(s[IDX["psi"]]) + env[0, ENV_IDX["current_east"]] * math.cos(s[IDX["psi"]]))
    assert math.hypot(ur, vr) == pytest.approx(trim.speed[0], rel=1e-9)


def test_weather_from_starboard_crabs_the_bow_to_starboard_and_mirrors_from_port(model):
    """Side loads from starboard push the ship to port; it holds the line by heading into them (drift > 0, bow to
    starboard of its way through the water), and weather from port mirrors that (the hull and the warp are symmetric;
    the single screw's wheel effect moves the rudder by a little)."""
    starboard = settle(model, np.zeros(1), SPEED, _weather(model, 7, 90, 90), RPM, 0.95)
    port = settle(model, np.zeros(1), SPEED, _weather(model, 7, 270, 270), RPM, 0.95)
    assert starboard.drift_deg[0] > 5.0
    assert port.drift_deg[0] == pytest.approx(-starboard.drift_deg[0], abs=0.5)
    assert starboard.state[0, IDX["delta"]] > 0 > port.state[0, IDX["delta"]]
    assert port.state[0, IDX["delta"]] == pytest.approx(-starboard.state[0, IDX["delta"]], abs=math.radians(2.0))


def test_against_the_weather_the_ship_slows_to_the_torque_limit_and_before_it_speeds_to_the_lowest_rpm(model):
    """BF 9 from ahead needs more than the rated torque at 3 kn (envs/README: Q/Q_rated 1.30 at 105 rpm): the ship
    settles slower, at the torque limit; BF 9 from astern needs less than 76 rpm at 3 kn: it settles faster, at 76 rpm."""
    head = settle(model, np.zeros(1), SPEED, _weather(model, 9, 0, 0), RPM, 0.95)
    free = settle(model, np.zeros(1), SPEED, _weather(model, 9, 0, 0))
    assert head.settled.all() and free.settled.all()
    assert free.torque_ratio[0] > 1.0  # unconstrained, 3 kn costs more than the rating
    _, ratio = _accelerations(model, head.state, _weather(model, 9, 0, 0))
    assert head.torque_ratio[0] == pytest.approx(0.95, abs=2e-3) and ratio[0] == pytest.approx(head.torque_ratio[0], rel=1e-9)
    assert head.speed[0] < SPEED
    stern = settle(model, np.zeros(1), SPEED, _weather(model, 9, 180, 180), RPM, 0.95)
    assert stern.settled.all() and stern.speed[0] > SPEED
    assert stern.state[0, IDX["n"]] == pytest.approx(RPM[0], rel=1e-3)


def test_no_balance_is_reported_not_settled(model):
    """A 50 m/s beam wind (twice BF 9's 24.4 m/s) at trawling speed: no balance found, reported as not settled, and
    the state returned indeed is not one (the numpy model accelerates it), with the rudder within its stops."""
    env = _weather(model, 9, 90, 90)
    env[:, ENV_IDX["wind_speed"]] = 50.0
    trim = settle(model, np.zeros(1), SPEED, env, RPM)
    assert not trim.settled[0] and trim.residual[0] > 1e-3
    d, _ = _accelerations(model, trim.state, env)
    assert max(abs(d["u"][0]), abs(d["v"][0]), abs(d["r"][0] * model.lpp)) > 1e-3
    assert abs(trim.state[0, IDX["delta"]]) <= model.limits.rudder_max + 1e-12


def test_bad_arguments_are_refused(model):
    with pytest.raises(ValueError, match=r"env must have shape \(2, 8\)"):
        settle(model, np.zeros(2), SPEED, model.environment(1))
    with pytest.raises(ValueError, match="speed must be a positive number"):
        settle(model, np.zeros(1), -1.0, model.environment(1))


def test_the_trim_holds_and_a_straight_ahead_start_does_not(model):
    """The plant stepped 120 s with the trim's rudder and rpm held in its steady mean weather (BF 8 on the beam, no
    gusts) stays within 2 m of the line; the same ship started straight ahead at 3 kn with the weather switched on
    (the old start) is set off by more than 10 times that."""
    env = _weather(model, 8, 90, 90)
    sim = Simulator(model)
    trim = settle(model, np.zeros(1), SPEED, env, RPM, 0.95)
    straight = model.initial_state(SPEED, trim.state[0, IDX["n"]], 0.0, 1, env)
    offsets = []
    for state in (trim.state.copy(), straight):
        cmd = np.array([[state[0, IDX["delta"]], state[0, IDX["n"]], 0.0, 0.0]])
        for _ in range(120):
            state = sim.control_step(state, cmd, env)
        offsets.append(abs(state[0, IDX["y"]]))
    assert offsets[0] < 2.0 and offsets[1] > 10 * offsets[0], offsets


# ------------------------------------------------------------------------------------------- following seas (issue 17.5)
# BF 9 from the starboard quarter / astern: wind from 160 deg, waves from 130 deg, current from north, course north.
# No balance lies near zero drift; the compiled Newton iteration (the trim's first solve) does not settle the ship.
FOLLOWING = (160.0, 130.0, 0.0)


def _weather_from(model, beaufort: int, wind_deg: float, wave_deg: float, current_deg: float):
    mean = resolve_weather(load_scenario(f"bf{beaufort}"), model)
    w = dataclasses.replace(mean, wind_from=math.radians(wind_deg), wave_from=math.radians(wave_deg),
                            current_from=math.radians(current_deg))
    return w.environment(1)


def _mirrored(deg: float) -> float:
    return (360.0 - deg) % 360.0


def test_following_sea_the_newton_leaves_unsettled_settles_crabbed_at_the_rpm_floor(model):
    """BF 9 from the starboard quarter: the first, compiled Newton solve finds no balance (Trim.method says the drift
    scan settled it); the state is an equilibrium of the numpy model (every acceleration, the gear's included, below
    1e-5, evaluated here on the numpy path: the solve ran compiled CasADi), crabbed 30-55 deg into the weather (bow to
    starboard, issue 17 item 5: 32-53 deg), at the lowest rpm and faster than 3 kn (less than 76 rpm would do at 3 kn),
    within the torque limit and the rudder's reach."""
    from ship.trim import SETTLE_METHODS

    env = _weather_from(model, 9, *FOLLOWING)
    trim = settle(model, np.zeros(1), SPEED, env, RPM, 0.95)
    assert trim.settled[0] and SETTLE_METHODS[trim.method[0]] == "drift_scan"
    d, ratio = _accelerations(model, trim.state, env)
    for name, scale in (("u", 1.0), ("v", 1.0), ("r", model.lpp), ("gear_vx", 1.0), ("gear_vy", 1.0)):
        assert abs(d[name][0] * scale) < 1e-5, name
    assert d["y"][0] == pytest.approx(0.0, abs=1e-9)  # along the northward course
    assert 30.0 <= trim.drift_deg[0] <= 55.0
    s = trim.state[0]
    assert RPM[0] <= s[IDX["n"]] <= RPM[0] * (1 + 1e-3)  # at the rpm floor
    assert trim.speed[0] > SPEED and ratio[0] <= 0.95 and ratio[0] == pytest.approx(trim.torque_ratio[0], rel=1e-9)
    assert 0.0 < s[IDX["delta"]] <= model.limits.rudder_max
    ur = s[IDX["u"]] - env[0, ENV_IDX["current_north"]] * math.cos(s[IDX["psi"]])
    vr = s[IDX["v"]] + env[0, ENV_IDX["current_north"]] * math.sin(s[IDX["psi"]])
    assert math.hypot(ur, vr) == pytest.approx(trim.speed[0], rel=1e-9)


def test_following_quarter_balances_mirror_port_and_starboard(model):
    """The port-quarter case mirrored about the course (directions from 360 deg minus the starboard case's): the same
    crab the other way, the same speed and rpm, the rudder mirrored (the single screw's wheel effect moves it by a
    little); both settled by the drift scan."""
    starboard = settle(model, np.zeros(1), SPEED, _weather_from(model, 9, *FOLLOWING), RPM, 0.95)
    port = settle(model, np.zeros(1), SPEED, _weather_from(model, 9, *map(_mirrored, FOLLOWING)), RPM, 0.95)
    assert starboard.settled[0] and port.settled[0] and starboard.method[0] == port.method[0]
    assert port.drift_deg[0] == pytest.approx(-starboard.drift_deg[0], abs=0.5)
    assert port.speed[0] == pytest.approx(starboard.speed[0], rel=2e-3)
    assert port.state[0, IDX["n"]] == pytest.approx(starboard.state[0, IDX["n"]], rel=1e-3)
    assert port.state[0, IDX["delta"]] < 0 < starboard.state[0, IDX["delta"]]
    assert port.state[0, IDX["delta"]] == pytest.approx(-starboard.state[0, IDX["delta"]], abs=math.radians(2.0))


def test_the_drift_scan_leaves_the_newton_settled_ships_bit_identical(model):
    """A batch with a ship the first solve settles (BF 8 on the beam) and one it does not (the following sea): the
    first ship's trim is the same to the last bit as that ship's alone, and Trim.method tells the two apart."""
    from ship.trim import SETTLE_METHODS

    beam = _weather(model, 8, 90, 90)
    both = settle(model, np.zeros(2), SPEED, np.vstack([beam, _weather_from(model, 9, *FOLLOWING)]), RPM, 0.95)
    alone = settle(model, np.zeros(1), SPEED, beam, RPM, 0.95)
    assert both.settled.all() and [SETTLE_METHODS[k] for k in both.method] == ["newton", "drift_scan"]
    assert np.array_equal(both.state[0], alone.state[0]) and both.speed[0] == alone.speed[0]


def test_the_following_sea_balance_holds_in_the_plant(model):
    """The plant stepped 60 s with the drift-scan trim's rudder and rpm held, the heading first put 1 deg off: the
    ship comes back to its crab (within 0.3 deg) and stays within 3 m of the line: a balance the plant keeps."""
    env = _weather_from(model, 9, *FOLLOWING)
    trim = settle(model, np.zeros(1), SPEED, env, RPM, 0.95)
    sim = Simulator(model)
    state = trim.state.copy()
    state[0, IDX["psi"]] += math.radians(1.0)
    cmd = np.array([[state[0, IDX["delta"]], state[0, IDX["n"]], 0.0, 0.0]])
    for _ in range(60):
        state = sim.control_step(state, cmd, env)
    assert abs(state[0, IDX["y"]]) < 3.0
    assert abs(state[0, IDX["psi"]] - trim.state[0, IDX["psi"]]) < math.radians(0.3)


# ------------------------------------------------------------------------------------------- the settled start
def _beam_core(settled: bool, n: int = 4, **initial):
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    config = load_env_config("trackkeeping_bf9", initial=dict({"settled": settled}, **initial))
    core = TrackKeepingCore(config, n)
    for i in range(n):
        core.seed(i, i)
    fixed = [{"wind_from_deg": 90.0, "wave_from_deg": 90.0, "current_from_deg": 90.0}] * n
    return core, core.reset(np.arange(n), fixed)


def test_the_task_starts_settled_on_a_course_over_ground_along_the_drawn_heading():
    """The default task (envs config initial.settled) starts each ship in its trim: course over ground = the track's
    plus the drawn offset, the rudder and rpm of the balance (BF 9 beam: crabbed tens of degrees into the weather)."""
    from ship.trim import settle as solve

    core, info = _beam_core(True)
    assert info["settled"].all()
    s = core.state
    c, sn = np.cos(s[:, IDX["psi"]]), np.sin(s[:, IDX["psi"]])
    course = np.arctan2(s[:, IDX["u"]] * sn + s[:, IDX["v"]] * c, s[:, IDX["u"]] * c - s[:, IDX["v"]] * sn)
    assert np.abs(np.degrees(course)).max() <= core.config.initial.heading_deg + 1e-9
    means = np.array([core.weather.draws[i].weather.environment(1)[0] for i in range(core.n)])
    trim = solve(core.model, course, core.speed, means, core.actions.rpm_bounds, 0.95)
    for name in ("psi", "delta", "n", "u", "v"):
        np.testing.assert_allclose(s[:, IDX[name]], trim.state[:, IDX[name]], atol=1e-7, err_msg=name)
    assert (np.degrees(s[:, IDX["psi"]] - course) > 20).all()


def test_settled_ships_start_in_balance_and_unsettled_ones_are_set_off():
    """BF 9 on the beam, the rudder and rpm held at their start values for 60 s (gusts on): from the settled start
    the ships stay within a few metres of where they were put, from the straight-ahead start they are set tens of
    metres off."""
    moved = {}
    for settled in (True, False):
        core, _ = _beam_core(settled, cross_track_m=0, heading_deg=0)
        hold = np.zeros((core.n, core.actions.dim))
        hold[:, 0] = core.state[:, IDX["delta"]] / core.actions.rudder_max
        hold[:, 1] = (core.state[:, IDX["n"]] - core.actions.n_mid) / core.actions.n_half
        for _ in range(60):
            result = core.step(hold)
        moved[settled] = np.abs(result.info["cross_track_m"]).max()
    assert moved[True] < 5.0 and moved[False] > 30.0, moved


def test_a_ship_the_trim_cannot_settle_starts_straight_ahead(monkeypatch):
    """Where the trim reports no balance the ship starts as in the paper's runs (on its heading, 3 kn through the
    water, rudder amidships), and reset info says settled False; the others keep their trim."""
    import envs.core
    from ship.trim import settle as real

    def half_settled(*args, **kwargs):
        trim = real(*args, **kwargs)
        return dataclasses.replace(trim, settled=np.arange(trim.settled.size) % 2 == 0)

    monkeypatch.setattr(envs.core, "settle", half_settled)
    monkeypatch.setattr(envs.core, "settle_with_thruster", half_settled)  # the env with its thruster calls this one
    core, info = _beam_core(True)
    assert info["settled"].tolist() == [True, False, True, False]
    assert (core.state[1::2, IDX["delta"]] == 0).all() and (core.state[0::2, IDX["delta"]] > 0).all()
    assert (np.abs(core.state[1::2, IDX["psi"]]) <= math.radians(10.0)).all()


@pytest.mark.parametrize("initial, key", [({"settled": "maybe"}, "initial.settled"),
                                          ({"settled_torque_ratio": 0.0}, "initial.settled_torque_ratio"),
                                          ({"settled_torque_ratio": 1.5}, "initial.settled_torque_ratio")])
def test_bad_settled_keys_name_the_key(initial, key):
    from envs.config import ConfigError, load_env_config

    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_env_config("trackkeeping", initial=initial)


def test_the_autopilot_engages_bumplessly_on_a_settled_ship():
    """Its first action asks for the rudder and rpm the settled ship already has (the integrals set to hold them)."""
    from agents.base import ControllerContext, reset_instruments
    from agents.registry import make
    from envs.vector import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(4, config="trackkeeping_bf7")
    obs, _ = venv.reset(seed=11)
    ctx = ControllerContext.from_env(venv)
    pilot = make("autopilot", ctx)
    pilot.reset(4)
    action = pilot.act(obs, reset_instruments(venv))
    m = ctx.decode(obs)
    np.testing.assert_allclose(action[:, 0] * ctx.scales["rudder_max"], m["rudder"], atol=1e-5)
    np.testing.assert_allclose(ctx.scales["n_mid"] + action[:, 1] * ctx.scales["n_half"], m["rpm"], atol=1e-5)
    assert np.abs(m["rudder"]).max() > math.radians(2.0)  # there was a rudder angle to hold


def test_reset_info_says_how_each_ship_settled_and_the_benchmark_counts_it():
    """Reset info ``settle_method`` (index into SETTLE_METHODS) agrees with ``settled``: BF 9 from the starboard
    quarter (FOLLOWING) is settled by the drift scan, BF 9 on the beam by the Newton, and the unsettled start of the
    paper presets (``initial.settled: false``) says "none"; the benchmark's ``settled_start`` metric is that flag."""
    from agents.metrics import Trajectory, episode_metrics
    from envs.vector import TrackKeepingVectorEnv
    from ship.trim import SETTLE_METHODS

    wind, waves, current = FOLLOWING
    weather = [{"scenario": "bf9", "wind_from_deg": wind, "wave_from_deg": waves, "current_from_deg": current},
               {"scenario": "bf9", "wind_from_deg": 90.0, "wave_from_deg": 90.0, "current_from_deg": 90.0}]
    venv = TrackKeepingVectorEnv(2, config="trackkeeping_bf9")
    _, info = venv.reset(seed=3, options={"weather": weather})
    assert [SETTLE_METHODS[k] for k in info["settle_method"]] == ["drift_scan", "newton"]
    assert info["settled"].tolist() == [True, True]
    unsettled = TrackKeepingVectorEnv(1, config="trackkeeping_bf9", initial={"settled": False})
    _, info = unsettled.reset(seed=3)
    assert SETTLE_METHODS[info["settle_method"][0]] == "none" and not info["settled"][0]
    one = np.ones(1)
    tr = Trajectory(one, one, one, one, one, one, one, one, one, settled_start=False)
    assert episode_metrics(tr, 1.5, 0.0, 1.0, 0.0)["settled_start"] == 0.0
