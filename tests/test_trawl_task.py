"""The trawl's job measured right (issue 17): the gear's track, the trawl speed, one power budget, the overload integral.

Every number is a hand calculation from the vessel file's values (configs/vessels/trawler.yaml) and the physics
sheet (physics.md sections 6, 7, 10), never a value the code printed.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs.config import load_env_config
from envs.core import TrackKeepingCore
from ship import units
from ship.model import ENV_IDX, IDX, STATE, load_model
from ship.overload import engine_load, shaft_torque_ratio
from ship.xp import numpy_ops

V = units.knots_to_ms(3.0)  # the trawling speed, m/s
Q_RATED = 4000e3 / (2 * math.pi * 100 / 60)  # N m: 4000 kW at 100 rpm (physics.md section 4)
P_THRUSTER = 1200e3  # W, the thruster motor's rating (paper 004 section 4.2)
EFFICIENCY = 0.89  # the PTO chain's, trawler.yaml thruster.supply (physics.md section 10)
PTO_CAPACITY = 1500e3  # W at the engine's rated speed, trawler.yaml thruster.supply


def scenario(tmp_path, name: str, body: str) -> str:
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"name: {name}\ndescription: {name} (tests)\nvessel: trawler\nduration_s: 600\n{body}")
    return str(path)


def core_in(path: str, **overrides) -> TrackKeepingCore:
    config = {"weather": {"scenarios": [path], "random_directions": False}, "initial": {"cross_track_m": 0, "heading_deg": 0},
              "track": {"kind": "straight", "length_m": 3000.0}}
    config.update(overrides)
    return TrackKeepingCore(load_env_config(config), 1)


def hold_action(core: TrackKeepingCore, ahead: float = 0.0) -> np.ndarray:
    """The action that holds the rudder and rpm set point the ship has (the settled balance), thruster ``ahead``."""
    s = core.state[0]
    return np.array([[s[IDX["delta"]] / core.actions.rudder_max, (s[IDX["n_ref"]] - core.actions.n_mid) / core.actions.n_half,
                      ahead, 0.0]])


# ------------------------------------------------------------------------------------------- the gear's track
def test_a_steady_tow_in_a_beam_current_keeps_the_gear_on_the_line_at_the_trawl_speed(tmp_path):
    """A pure 0.75 m/s current from the starboard beam, no wind or waves: the settled start puts the gear on the line
    and the ship up-current of it; held for 10 minutes, the gear stays within 5 m of the line, the trawl speed (the
    gear through the water) within 1 % of 3 kn, and the ship stands (d + |x_tow|) c / V up-current: the gear streams
    along the water-relative velocity, which makes the angle asin(c / V) with the track, from a towing point d = L + s
    ahead of it (L = 500 m of warp, s = T L / EA - w^2 L^3 / (24 T^2) at T = the 40 t pull) and |x_tow| = Lpp / 2
    behind midships. In a pure current the hull meets the water head on (the heading crabs, the drift through the
    water does not): u_w equals |V_w| and the transverse log reads nothing."""
    core = core_in(scenario(tmp_path, "beam_current", "current: {enabled: true, speed_ms: 0.75, from_deg: 90}\n"))
    info = core.reset(np.array([0]))
    assert info["settled"].all()
    assert core.out[0, :].size and abs(core.state[0, IDX["gear_y"]]) < 1e-9  # the gear starts on the line (track north)
    action = hold_action(core)
    for _ in range(600):
        step = core.step(action)
    i = step.info
    assert abs(i["gear_cross_track_m"][0]) < 5.0
    assert i["cross_track_m"][0] == i["gear_cross_track_m"][0]  # the gear is the task's reference by default
    assert i["trawl_speed_m_s"][0] == pytest.approx(V, rel=0.01)
    assert i["speed_through_water_m_s"][0] == pytest.approx(V, rel=0.01)
    assert abs(core.signal("v_water")[0]) < 0.01
    m = core.model
    t = m.cfg.trawl
    pull = units.tonnes_force_to_n(t.pull_t)
    L = t.warp_length_m
    stretch = pull * L / (t.warp_axial_stiffness_MN * 1e6) - t.warp_weight_in_water_N_m**2 * L**3 / (24 * pull**2)
    offset = (L + stretch + abs(t.tow_point_x_lpp) * m.lpp) * 0.75 / V
    # up-current: the current comes from the east, to starboard of the northbound line
    assert i["ship_cross_track_m"][0] == pytest.approx(offset, rel=0.01)


def test_a_beam_wind_crabs_the_hull_so_the_surge_log_reads_less_than_the_trawl_speed(tmp_path):
    """A steady 20 m/s wind from the starboard beam (no gusts, waves or current): the hull drifts through the water at an
    angle beta, so the surge log reads u_w = |V_w| cos(beta) below the trawl speed, which the settled start holds at 3
    kn: the speed a skipper sets the net by is the flow through it, not the surge log."""
    core = core_in(scenario(tmp_path, "beam_wind", "wind: {enabled: true, speed_ms: 20.0, from_deg: 90, gusts: false}\n"))
    core.reset(np.array([0]))
    action = hold_action(core)
    for _ in range(300):
        step = core.step(action)
    u_w, v_w = core.signal("u_water")[0], core.signal("v_water")[0]
    trawl = step.info["trawl_speed_m_s"][0]
    assert trawl == pytest.approx(math.hypot(u_w, v_w), rel=0.005)  # steady: the gear moves with the ship
    assert trawl == pytest.approx(V, rel=0.01)
    assert u_w < trawl * math.cos(math.radians(1.0))  # at least a degree of drift
    assert step.info["speed_through_water_m_s"][0] == u_w


def test_the_ship_task_keeps_paper_004s_definitions(tmp_path):
    """task.reference ship and task.speed log: the task's cross-track is the ship's, the paid speed the surge log, and the
    ship, not the gear, starts on the line."""
    path = scenario(tmp_path, "beam_current", "current: {enabled: true, speed_ms: 0.75, from_deg: 90}\n")
    core = core_in(path, task={"reference": "ship", "speed": "log"})
    core.reset(np.array([0]))
    assert abs(core.state[0, IDX["y"]]) < 1e-9
    step = core.step(hold_action(core))
    assert step.info["cross_track_m"][0] == step.info["ship_cross_track_m"][0]
    assert step.info["gear_cross_track_m"][0] < -200.0  # streamed down-current (west, to port) of the ship's line


def test_the_gear_task_needs_a_gear_that_moves():
    """The paper's constant pull moves no gear: a gear task on it is refused, naming the key."""
    from envs.config import ConfigError

    with pytest.raises(ConfigError, match="task.reference"):
        TrackKeepingCore(load_env_config({"weather": {"scenarios": ["paper_bf9_wind_beam"], "random_directions": False}}), 1)


# ------------------------------------------------------------------------------------------- one power budget
def test_the_pto_charges_the_engine_with_the_thrusters_power():
    """At 88 rpm and 3 kn, the thruster at 100 kN: its motor gives P = 1200 kW (100 / T_max)^1.5; the PTO draws
    P / 0.89 from the engine, a torque P / (0.89 2 pi n): the engine load rises by that over Q_rated = 382 kN m."""
    m = load_model("trawler")
    n = 88.0 / 60.0
    s = m.initial_state(V, n)
    s[:, IDX["thrust"]] = 100e3
    env = m.environment(1)
    p = P_THRUSTER * (100e3 / m.max_thrust) ** 1.5
    q_pto = p / (EFFICIENCY * 2 * math.pi * n)
    assert engine_load(m, s, env)[0] - shaft_torque_ratio(m, s, env)[0] == pytest.approx(q_pto / Q_RATED, rel=1e-12)
    f = m.forces(numpy_ops, {k: s[:, i] for i, k in enumerate(STATE)}, {k: env[:, i] for i, k in enumerate(ENV_IDX)})
    assert float(f["thruster_power"][0]) == pytest.approx(p, rel=1e-12)
    # the PTO's torque rating is its capacity at the engine's rated speed: 1500 kW / (2 pi 100/60)
    slow = s.copy()
    slow[:, IDX["n"]], slow[:, IDX["thrust"]] = 0.3, m.max_thrust
    f = m.forces(numpy_ops, {k: slow[:, i] for i, k in enumerate(STATE)}, {k: env[:, i] for i, k in enumerate(ENV_IDX)})
    assert float(f["pto_torque"][0]) == pytest.approx(PTO_CAPACITY / (2 * math.pi * 100 / 60), rel=1e-12)


def test_the_pto_caps_the_thrust_at_the_power_the_shaft_speed_gives():
    """A PTO gives capacity x n / n_rated: at 76 rpm 1500 kW x 0.76 = 1140 kW, of which 0.89 reaches the motor, so the
    thrust target is capped at T_max (1014.6 / 1200)^(2/3); at 100 rpm the cap is above T_max and T_max holds."""
    m = load_model("trawler")
    th = m.thruster
    expected = m.max_thrust * (PTO_CAPACITY * 0.76 * EFFICIENCY / P_THRUSTER) ** (2.0 / 3.0)
    n76, n100 = np.array(76.0 / 60.0), np.array(100.0 / 60.0)
    assert float(th.thrust_limit(numpy_ops, n76, n76)) == pytest.approx(expected, rel=1e-12)
    assert float(th.thrust_limit(numpy_ops, n100, n100)) == pytest.approx(m.max_thrust, rel=1e-12)
    # the PMS sheds the thruster as the shaft falls below its set point: 1 rpm below keeps 2/3 of the power, 3 rpm none
    kept = float(th.thrust_limit(numpy_ops, np.array(75.0 / 60.0), n76))
    assert kept == pytest.approx(m.max_thrust * (PTO_CAPACITY * 0.75 * (2 / 3) * EFFICIENCY / P_THRUSTER) ** (2 / 3), rel=1e-12)
    assert float(th.thrust_limit(numpy_ops, np.array(73.0 / 60.0), n76)) == 0.0


def envelope(n_over_rated: float) -> float:
    """Q_max / Q_rated of the torque limiter at n / n_rated: piecewise linear through trawler.yaml's nodes."""
    return float(np.interp(n_over_rated, [0.0, 0.6, 0.85, 1.1], [0.5, 0.8, 1.1, 1.1]))


def test_full_thrust_ahead_is_charged_to_the_engine_and_the_overload_signal_sees_it(tmp_path):
    """A scripted controller holds the settled rudder and rpm set point in calm water and the thruster at full thrust
    ahead. Each step the engine load exceeds the propeller's torque ratio by the PTO's torque, P / (0.89 2 pi n) (at
    most its rating, 1500 kW at 100 rpm), P the motor power at the thrust reached. The demand, 0.88 at the trawling
    point plus 0.38 for the thruster, is above the torque limiter (1.1 at 88 rpm): the engine goes over its rating
    (the cost and the overload integral count it) until the limiter lets the shaft sag, and it settles on the
    limiter's envelope, load = Q_max(n) / Q_rated at the shaft speed it sagged to, below the rpm set: the thruster's
    power comes out of the propeller's. The same ship with the thruster idle stays at its balance, under rated."""
    calm = scenario(tmp_path, "calm", "")
    runs = {}
    for ahead in (0.0, 1.0):
        core = core_in(calm)
        core.reset(np.array([0]))
        action = hold_action(core, ahead)
        cost = 0.0
        for _ in range(150):
            step = core.step(action)
            i = step.info
            n = core.state[0, IDX["n"]]
            p = P_THRUSTER * (core.state[0, IDX["thrust"]] / core.model.max_thrust) ** 1.5
            assert i["thruster_power_kw"][0] == pytest.approx(p / 1e3, rel=1e-9)
            share = min(p / (EFFICIENCY * 2 * math.pi * n), PTO_CAPACITY / (2 * math.pi * 100 / 60)) / Q_RATED
            assert i["engine_load_ratio"][0] - i["shaft_torque_ratio"][0] == pytest.approx(share, rel=1e-9, abs=1e-12)
            cost += float(i["cost"][0])
        runs[ahead] = dict(load=i["engine_load_ratio"][0], cost=cost, integral=i["overload_integral_s"][0],
                           timer=i["overload_time_s"][0], n=n, n_ref=core.state[0, IDX["n_ref"]])
    idle, full = runs[0.0], runs[1.0]
    assert idle["load"] < 0.95 and idle["cost"] == 0.0 and idle["integral"] == 0.0
    assert full["cost"] > 0.0 and full["integral"] > 0.0 and full["timer"] == pytest.approx(full["cost"], abs=1e-9)
    assert full["n"] < full["n_ref"] - 0.02  # sagged below the set point
    assert full["load"] == pytest.approx(envelope(full["n"] / (100.0 / 60.0)), rel=1e-3)


def test_the_overload_integral_integrates_the_excess_over_rated():
    """The plant's overload_excess rate is max(L - 1, 0): at L = 1.2 it integrates 0.2 s per s, below rated nothing."""
    m = load_model("trawler")
    s = m.initial_state(V, 88.0 / 60.0)
    env = m.environment(1)
    state = {k: s[:, i] for i, k in enumerate(STATE)}
    env_map = {k: env[:, i] for i, k in enumerate(ENV_IDX)}
    below = m.derivatives(numpy_ops, state, env_map)
    load = engine_load(m, s, env)[0]
    assert load < 1.0 and float(np.ravel(below["overload_excess"])[0]) == 0.0
    over = s.copy()
    over[:, IDX["n"]] = 100.0 / 60.0
    over[:, IDX["u"]] = 0.0
    load = engine_load(m, over, env)[0]
    d = m.derivatives(numpy_ops, {k: over[:, i] for i, k in enumerate(STATE)}, env_map)
    assert load > 1.0  # 100 rpm at a standstill: 124 % of rated (physics.md section 4)
    assert float(np.ravel(d["overload_excess"])[0]) == pytest.approx(load - 1.0, rel=1e-12)
    assert float(np.ravel(d["overload_time"])[0]) == 1.0
