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
    """At 88 rpm and 3 kn, the thruster at 80 kN: its motor gives P = 1200 kW (80 / T_max)^1.5; the PTO draws
    P / 0.89 from the engine, a torque P / (0.89 2 pi n): the engine load rises by that over Q_rated = 382 kN m
    (0.118, within the 0.155 the engine can spare under its limiter less the 5 % reserve)."""
    m = load_model("trawler")
    n = 88.0 / 60.0
    s = m.initial_state(V, n)
    s[:, IDX["thrust"]] = 80e3
    env = m.environment(1)
    p = P_THRUSTER * (80e3 / m.max_thrust) ** 1.5
    q_pto = p / (EFFICIENCY * 2 * math.pi * n)
    assert engine_load(m, s, env)[0] - shaft_torque_ratio(m, s, env)[0] == pytest.approx(q_pto / Q_RATED, rel=1e-12)
    f = m.forces(numpy_ops, {k: s[:, i] for i, k in enumerate(STATE)}, {k: env[:, i] for i, k in enumerate(ENV_IDX)})
    assert float(f["thruster_power"][0]) == pytest.approx(p, rel=1e-12)
    # the PTO's torque rating is its capacity at the engine's rated speed: 1500 kW / (2 pi 100/60)
    slow = s.copy()
    slow[:, IDX["n"]], slow[:, IDX["thrust"]] = 0.3, m.max_thrust
    f = m.forces(numpy_ops, {k: slow[:, i] for i, k in enumerate(STATE)}, {k: env[:, i] for i, k in enumerate(ENV_IDX)})
    assert float(f["pto_torque"][0]) == pytest.approx(PTO_CAPACITY / (2 * math.pi * 100 / 60), rel=1e-12)


def test_the_pto_gives_the_thruster_only_what_the_engine_can_spare():
    """At 88 rpm the PTO's demand for full thrust is 1200 kW / 0.89 / (2 pi 88/60) = 146.3 kN m. With 200 kN m of
    spare engine torque it is met and the set thrust is delivered; with 50 kN m spare the PTO draws 50 kN m, the motor
    gets 50e3 x 2 pi 88/60 x 0.89 = 410 kW and the thruster makes T_max (410 / 1200)^(2/3); the PTO's own rating,
    1500 kW at 100 rpm = 143.2 kN m, caps it below the demand even with the engine to spare."""
    th = load_model("trawler").thruster
    n = np.array(88.0 / 60.0)
    omega = 2 * math.pi * 88.0 / 60.0
    rating = PTO_CAPACITY / (2 * math.pi * 100 / 60)
    demand = P_THRUSTER / EFFICIENCY / omega
    assert demand > rating  # full power at 88 rpm is beyond the PTO's torque rating
    torque, thrust = th.pto_share(numpy_ops, np.array(th.max_thrust), n, np.array(200e3))
    assert float(torque) == pytest.approx(rating, rel=1e-12)
    assert float(thrust) == pytest.approx(th.max_thrust * (rating * omega * EFFICIENCY / P_THRUSTER) ** (2 / 3), rel=1e-12)
    half = 0.5 * th.max_thrust  # P = 1200 kW / 2^1.5 = 424 kW: 36.8 kN m, met
    torque, thrust = th.pto_share(numpy_ops, np.array(half), n, np.array(200e3))
    assert float(torque) == pytest.approx(P_THRUSTER * 0.5**1.5 / EFFICIENCY / omega, rel=1e-12) and float(thrust) == half
    torque, thrust = th.pto_share(numpy_ops, np.array(th.max_thrust), n, np.array(50e3))
    assert float(torque) == pytest.approx(50e3, rel=1e-12)
    assert float(thrust) == pytest.approx(th.max_thrust * (50e3 * omega * EFFICIENCY / P_THRUSTER) ** (2 / 3), rel=1e-12)
    torque, thrust = th.pto_share(numpy_ops, np.array(th.max_thrust), n, np.array(-10e3))  # the engine at its limit
    assert float(torque) == 0.0 and float(thrust) == 0.0


def envelope(n_over_rated: float) -> float:
    """Q_max / Q_rated of the torque limiter at n / n_rated: piecewise linear through trawler.yaml's nodes."""
    return float(np.interp(n_over_rated, [0.0, 0.6, 0.85, 1.1], [0.5, 0.8, 1.1, 1.1]))


def test_full_thrust_ahead_is_charged_to_the_engine_and_the_overload_signal_sees_it(tmp_path):
    """A scripted controller holds the settled rudder and rpm set point in calm water and the thruster at full thrust
    ahead. Each step the engine load exceeds the propeller's torque ratio by the PTO's torque, P / (0.89 2 pi n), P
    the motor power at the thrust delivered. The demand, 0.88 at the trawling point plus 0.38 for the thruster, is
    above the torque limiter (1.1 at 88 rpm), so the power management gives the thruster only the spare torque less
    the 5 % it leaves the governor: the engine settles at 1.1 - 0.05 = 1.05, over its rating (the cost and the
    overload integral count it, 0.05 s per s), the governor holds the rpm, and the thruster delivers less than its
    set thrust. The same ship with the
    thruster idle stays at its balance, under rated."""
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
            p = i["thruster_power_kw"][0] * 1e3
            share = p / (EFFICIENCY * 2 * math.pi * n) / Q_RATED
            assert i["engine_load_ratio"][0] - i["shaft_torque_ratio"][0] == pytest.approx(share, rel=1e-9, abs=1e-12)
            # the PTO never takes the engine past its limiter less the governor's reserve
            assert i["engine_load_ratio"][0] <= max(envelope(n / (100.0 / 60.0)) - 0.05, i["shaft_torque_ratio"][0]) + 1e-9
            cost += float(i["cost"][0])
        runs[ahead] = dict(load=i["engine_load_ratio"][0], cost=cost, integral=i["overload_integral_s"][0],
                           timer=i["overload_time_s"][0], n=n, n_ref=core.state[0, IDX["n_ref"]],
                           power=i["thruster_power_kw"][0], thrust=core.state[0, IDX["thrust"]])
    idle, full = runs[0.0], runs[1.0]
    assert idle["load"] < 0.95 and idle["cost"] == 0.0 and idle["integral"] == 0.0
    assert full["load"] == pytest.approx(envelope(full["n"] / (100.0 / 60.0)) - 0.05, rel=1e-3) and full["load"] > 1.0
    assert full["cost"] > 100.0 and full["timer"] == pytest.approx(full["cost"], abs=1e-9)
    assert 0.0 < full["integral"] <= 0.05 * full["cost"] + 1e-9  # L - 1 <= 0.05 under the limiter less the reserve
    assert abs(full["n"] - full["n_ref"]) < 0.5 / 60.0  # the governor holds the rpm: the PTO takes only the spare
    assert 0.0 < full["power"] < P_THRUSTER / 1e3 * (full["thrust"] / core.model.max_thrust) ** 1.5  # less than set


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


def test_the_shield_leaves_the_propeller_what_the_pto_leaves():
    """The rpm shield's budget for the propeller is 1 - margin - p, p the PTO's share of the engine load: with p = 0.2
    and a 5 % margin it allows the rate a 25 % margin allows without a PTO; with p above 1 - margin, no rate at all."""
    from agents.shield import RpmShield

    m = load_model("trawler")
    n, q = np.array([88.0 / 60.0, 95.0 / 60.0]), np.array([0.88, 0.97])
    with_pto = RpmShield(m, 88.0 / 60.0, 0.2, margin=0.05).feasible_rate(n, q, np.array([0.2, 0.2]))
    wider = RpmShield(m, 88.0 / 60.0, 0.2, margin=0.25).feasible_rate(n, q)
    np.testing.assert_allclose(with_pto, wider, rtol=1e-12)
    assert (with_pto < n).all()  # 0.88 and 0.97 of the propeller do not fit into 0.75
    assert RpmShield(m, 88.0 / 60.0, 0.2, margin=0.05).feasible_rate(n, q, np.array([0.96, 0.96])).tolist() == [0.0, 0.0]
