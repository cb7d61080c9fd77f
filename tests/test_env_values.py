"""Value tests of the environment layer (issue 12 item 1): every reward term, every observation column and the
action map, each on a hand-made state against a hand calculation written out here, plus closed-loop checks of
the signs (a positive rudder action turns the bow to starboard).

The hand calculations use the project's conventions (reference/physics.md section 1, control.md section 1):
earth x north, y east, heading clockwise from north; body x ahead, y to starboard; a track leg from A on
course chi has the unit tangent t = (cos chi, sin chi) and the starboard normal n = (-sin chi, cos chi) in
(north, east); the cross-track error is e = (p - A).n (> 0 to starboard), the along-track s = (p - A).t.
The trawler (configs/vessels/trawler.yaml): trawling speed 3 kn = 1.54333 m/s, rudder max 35 deg at 2.32 deg/s,
rpm rate 10 rpm/s; the environment's default rpm range 76-100 rpm.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs import rewards
from envs.config import load_env_config
from envs.core import TrackKeepingCore
from envs.kernel import OUT_IDX, StepKernel
from envs.track import Track
from ship import units
from ship.model import COMMANDS, ENV_IDX, IDX, STATE
from ship.overload import shaft_torque_ratio
from ship.xp import numpy_ops

V = 3.0 * 1852.0 / 3600.0  # trawling speed, m/s (3 kn)
CALM = "name: calm\ndescription: calm water, no current (tests)\nvessel: trawler\nduration_s: 600\n"
ALL_ONE = {"progress": 1.0, "cross_track": 1.0, "heading": 1.0, "speed": 1.0, "rudder": 1.0, "rpm": 1.0,
           "thruster": 1.0, "corridor_exit": 1.0, "finish": 1.0}


@pytest.fixture(scope="module")
def calm(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("scenarios") / "calm.yaml"
    path.write_text(CALM)
    return str(path)


def make_core(calm: str, n: int = 1, **overrides) -> TrackKeepingCore:
    """A core in calm water; the ship's track and the surge log are the task unless ``task`` says otherwise (the
    gear's task has its own tests, which put the gear where they need it)."""
    config = {"weather": {"scenarios": [calm], "random_directions": False}, "initial": {"cross_track_m": 0, "heading_deg": 0},
              "task": {"reference": "ship", "speed": "log"}}
    config.update(overrides)
    return TrackKeepingCore(load_env_config(config), n)


def hand_state(core: TrackKeepingCore, **values) -> np.ndarray:
    """One ship's state (1, len(STATE)): zeros except ``values`` (SI), n_ref following n unless given."""
    s = np.zeros((1, len(STATE)))
    for name, v in values.items():
        s[0, IDX[name]] = v
    if "n_ref" not in values:
        s[0, IDX["n_ref"]] = s[0, IDX["n"]]
    return s


def calm_env(core: TrackKeepingCore, **values) -> np.ndarray:
    env = core.model.environment(1)  # calm water, the vessel's pull
    for name, v in values.items():
        env[0, ENV_IDX[name]] = v
    return env


def evaluate(core: TrackKeepingCore, backend: str, previous, state, along_prev: float, along_ref: float, env,
             segment: int = 0, gear_segment: int | None = None) -> dict:
    """The step kernel's outputs by name for one hand-made transition (compiled C or the numpy reference); ``along_ref``
    is the planned schedule's position (m), ``gear_segment`` the gear's leg (default the ship's)."""
    if backend == "numpy":
        core.kernel = StepKernel(core.model, backend="numpy")
    out = core._kernel(previous, state, np.array([segment]), np.array([gear_segment if gear_segment is not None else segment]),
                       np.array([along_prev]), np.array([along_ref]), env, core.constants[:1])
    return {name: float(out[0, i]) for name, i in OUT_IDX.items()}


BACKENDS = ["compiled", "numpy"]


# ------------------------------------------------------------------------------------------- observations
@pytest.mark.parametrize("backend", BACKENDS)
def test_observation_columns_on_a_hand_made_state(calm, backend):
    """A ship on a leg of course 30 deg: each column against its hand calculation (conventions in the docstring)."""
    core = make_core(calm, track={"kind": "straight", "length_m": 800.0, "course_deg": 30.0})
    chi, psi = math.radians(30.0), math.radians(40.0)
    # a point 100 m along the leg and 30 m to starboard of it: p = 100 t + 30 n
    north = 100 * math.cos(chi) - 30 * math.sin(chi)
    east = 100 * math.sin(chi) + 30 * math.cos(chi)
    u, v, r = 1.5, 0.2, 0.01
    s = hand_state(core, x=north, y=east, psi=psi, u=u, v=v, r=r, delta=0.1, n=units.rpm_to_rps(94.0), azimuth=0.5,
                   thrust=50e3)
    env = calm_env(core, wind_speed=20.0, wind_from=math.radians(90.0))
    o = evaluate(core, backend, s, s, 99.0, 60.0, env)
    w = core.corridor
    assert w == pytest.approx(2.0 * core.model.lpp)
    assert o["obs_cross_track"] == pytest.approx(30.0 / w, abs=1e-12)  # 30 m to starboard: positive
    assert o["obs_along_track"] == pytest.approx((100.0 - 60.0) / 800.0, abs=1e-12)  # 40 m ahead of s_ref; scale: the track
    assert o["obs_heading_error"] == pytest.approx(math.radians(10.0) / math.pi, abs=1e-12)  # 40 - 30 deg
    assert o["obs_speed_through_water"] == pytest.approx(1.5 / V - 1.0, abs=1e-12)  # no current: u_w = u
    # ground velocity in the earth frame, projected on the leg's tangent and normal
    vn, ve = u * math.cos(psi) - v * math.sin(psi), u * math.sin(psi) + v * math.cos(psi)
    along_speed = vn * math.cos(chi) + ve * math.sin(chi)
    cross_speed = -vn * math.sin(chi) + ve * math.cos(chi)
    assert cross_speed > 0  # heading 10 deg to starboard of the leg and sliding to starboard: setting to starboard
    assert o["obs_sog_along_track"] == pytest.approx(along_speed / V - 1.0, abs=1e-12)
    assert o["obs_sog_cross_track"] == pytest.approx(cross_speed / V, abs=1e-12)
    assert o["obs_yaw_rate"] == pytest.approx(0.01 / math.radians(2.0), abs=1e-12)
    assert o["obs_rudder"] == pytest.approx(0.1 / math.radians(35.0), abs=1e-12)
    assert o["obs_rpm"] == pytest.approx((94.0 - 88.0) / 12.0, abs=1e-12)  # centre 88 rpm, half-range 12 rpm
    q = shaft_torque_ratio(core.model, s, env)[0]  # the plant's own torque signal (tested in the physics tests)
    assert o["obs_shaft_torque"] == pytest.approx((q - 1.0) / 0.25, abs=1e-9)
    assert o["obs_thruster_azimuth_sin"] == pytest.approx(math.sin(0.5), abs=1e-12)
    assert o["obs_thruster_azimuth_cos"] == pytest.approx(math.cos(0.5), abs=1e-12)
    assert o["obs_thruster_thrust"] == pytest.approx(50e3 / core.model.max_thrust, abs=1e-12)
    # apparent wind: the air moves towards the west at 20 m/s; relative to the ship, in body axes
    air_n, air_e = -20.0 * math.cos(math.radians(90.0)) - vn, -20.0 * math.sin(math.radians(90.0)) - ve
    bx = air_n * math.cos(psi) + air_e * math.sin(psi)
    by = -air_n * math.sin(psi) + air_e * math.cos(psi)
    coming_from = math.atan2(-by, -bx)
    assert 0 < coming_from < math.pi  # wind from the east, ship heading 40 deg: from the starboard side
    assert o["obs_apparent_wind_speed"] == pytest.approx(math.hypot(bx, by) / 25.0, abs=1e-12)
    assert o["obs_apparent_wind_sin"] == pytest.approx(math.sin(coming_from), abs=1e-12)
    assert o["obs_apparent_wind_cos"] == pytest.approx(math.cos(coming_from), abs=1e-12)
    assert o["obs_waypoint_distance"] == pytest.approx(1.0, abs=1e-12)  # 700 m to go: saturated at the 500 m scale
    assert o["obs_next_turn"] == 0.0  # the last (only) leg


@pytest.mark.parametrize("backend", BACKENDS)
def test_observation_port_side_current_and_clip(calm, backend):
    """Mirror image: to port and setting to port gives negative columns; a current makes u_w differ from u;
    the waypoint distance is linear inside its scale; values beyond the clip are clipped to +-5."""
    core = make_core(calm)  # straight 800 m, course 0 (north)
    s = hand_state(core, x=600.0, y=-40.0, psi=math.radians(-20.0), u=1.2, v=-0.3, n=units.rpm_to_rps(76.0))
    env = calm_env(core, current_north=0.5)  # 0.5 m/s setting north (along the track)
    o = evaluate(core, backend, s, s, 599.0, 600.0, env)
    assert o["obs_cross_track"] == pytest.approx(-40.0 / core.corridor, abs=1e-12)
    assert o["obs_heading_error"] == pytest.approx(-20.0 / 180.0, abs=1e-12)
    psi = math.radians(-20.0)
    ve = 1.2 * math.sin(psi) - 0.3 * math.cos(psi)  # ground velocity east (to port of a northbound leg: negative)
    assert ve < 0 and o["obs_sog_cross_track"] == pytest.approx(ve / V, abs=1e-12)
    # the water moves north at 0.5 m/s: in body axes u_c = 0.5 cos(psi); u_w = u - u_c
    assert o["obs_speed_through_water"] == pytest.approx((1.2 - 0.5 * math.cos(psi)) / V - 1.0, abs=1e-12)
    assert o["obs_rpm"] == pytest.approx(-1.0, abs=1e-12)  # 76 rpm: the low end of the range
    assert o["obs_waypoint_distance"] == pytest.approx(200.0 / 500.0, abs=1e-12)  # 200 m to go
    far = hand_state(core, x=100.0, y=7 * core.corridor, u=V, n=units.rpm_to_rps(88.0))
    o = evaluate(core, backend, far, far, 99.0, 100.0 + 6 * 800.0, env)
    assert o["obs_cross_track"] == 5.0 and o["obs_along_track"] == -5.0  # 7 corridor widths off, 6 track lengths behind


def test_next_turn_sign_to_starboard(calm):
    """North then east is a 90 deg turn to starboard: next_turn = +0.5 on the first leg; the mirror track gives -0.5.
    Legs of 600 m leave the corner room for a 600 m radius, one the gear follows (envs.turns: more than 498 m)."""
    for east, expected in ((600.0, 0.5), (-600.0, -0.5)):
        core = make_core(calm, track={"kind": "waypoints", "points_m": [[0, 0], [600, 0], [600, east]]})
        s = hand_state(core, x=350.0, u=V, n=units.rpm_to_rps(88.0))
        o = evaluate(core, "compiled", s, s, 349.0, 350.0, calm_env(core))
        assert o["obs_next_turn"] == pytest.approx(expected, abs=1e-12)
        assert o["obs_waypoint_distance"] == pytest.approx(250.0 / 500.0, abs=1e-12)


# ------------------------------------------------------------------------------------------- rewards
@pytest.mark.parametrize("backend", BACKENDS)
def test_reward_terms_on_a_hand_made_step(calm, backend):
    """Every term at weight 1 (its raw value) on a hand-made step, against the formulas of envs/rewards.py."""
    core = make_core(calm, reward={"weights": ALL_ONE})
    m = core.model
    prev = hand_state(core, x=100.0, y=30.0, psi=0.1, u=1.5, delta=0.02, n=units.rpm_to_rps(88.0), n_ref=units.rpm_to_rps(88.0))
    new = hand_state(core, x=101.0, y=30.0, psi=0.1, u=1.5, delta=0.03, n=units.rpm_to_rps(88.0), n_ref=units.rpm_to_rps(89.0),
                     thrust=0.25 * m.max_thrust)
    o = evaluate(core, backend, prev, new, 100.0, 101.0, calm_env(core))
    w = core.corridor
    assert o["reward_progress"] == pytest.approx(1.0 / V, abs=1e-12)  # 1 m in 1 s at the calm-water pace V
    assert o["reward_cross_track"] == pytest.approx(-30.0 / w, abs=1e-12)  # scale: the corridor half-width
    assert o["reward_heading"] == pytest.approx(-0.1 / math.pi, abs=1e-12)
    assert o["reward_speed"] == pytest.approx(-abs(1.5 - V) / V, abs=1e-12)
    assert o["reward_rudder"] == pytest.approx(-0.01 / math.radians(2.32), abs=1e-12)  # 0.01 rad of 2.32 deg/s x 1 s
    assert o["reward_rpm"] == pytest.approx(-1.0 / 10.0, abs=1e-12)  # 1 rpm of 10 rpm/s x 1 s
    assert o["reward_thruster"] == pytest.approx(-(0.25 ** 1.5), abs=1e-12)  # P / P_rated = (T / T_max)^1.5
    assert o["reward_corridor_exit"] == 0.0
    assert o["reward"] == pytest.approx(sum(o[f"reward_{t}"] for t in rewards.TERMS), abs=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_reward_default_weights_clipping_and_exit(calm, backend):
    """Default weights (progress 1, cross-track 0.5, speed 0.5, rudder 0.05, rpm 0.05, thruster 0.02, exit 50); the
    progress clip at +-1, the cross-track cap at the corridor edge, the speed cap at V, the exit flag."""
    core = make_core(calm)
    w = core.corridor
    n = units.rpm_to_rps(88.0)
    prev = hand_state(core, x=100.0, y=-20.0, u=V, n=n)
    fast = hand_state(core, x=105.0, y=-20.0, u=4.0 * V, n=n)  # 5 m in 1 s: 3.2 x the pace, clipped to 1
    o = evaluate(core, backend, prev, fast, 100.0, 101.0, calm_env(core))
    assert o["reward_progress"] == 1.0
    assert o["reward_cross_track"] == pytest.approx(-0.5 * 20.0 / w, abs=1e-12)
    assert o["reward_speed"] == pytest.approx(-0.5, abs=1e-12)  # |4V - V| capped at V: -0.5 x V / V
    back = hand_state(core, x=95.0, y=-20.0, u=-V, n=n)
    assert evaluate(core, backend, prev, back, 100.0, 101.0, calm_env(core))["reward_progress"] == -1.0
    out = hand_state(core, x=100.0, y=w + 1.0, u=V, n=n)  # 1 m beyond the corridor edge
    o = evaluate(core, backend, prev, out, 100.0, 101.0, calm_env(core))
    assert o["exited"] == 1.0 and o["reward_corridor_exit"] == -50.0
    assert o["reward_cross_track"] == pytest.approx(-0.5, abs=1e-12)  # capped at the edge
    inside = hand_state(core, x=100.0, y=w - 1.0, u=V, n=n)
    assert evaluate(core, backend, prev, inside, 100.0, 101.0, calm_env(core))["reward_corridor_exit"] == 0.0
    behind = hand_state(core, x=-(w + 1.0), u=V, n=n)  # more than w back past the first waypoint
    assert evaluate(core, backend, prev, behind, 100.0, 101.0, calm_env(core))["exited"] == 1.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_progress_is_paid_against_the_schedule_pace_in_a_current(calm, backend):
    """The pace of a northbound leg: V - 0.5 in a 0.5 m/s head current, sqrt(V^2 - 0.5^2) in a cross current,
    V + 0.5 with it (envs.schedule); 1 m of progress pays 1 / pace."""
    core = make_core(calm, reward={"weights": ALL_ONE})
    s0 = hand_state(core, x=100.0, u=V, n=units.rpm_to_rps(88.0))
    s1 = hand_state(core, x=101.0, u=V, n=units.rpm_to_rps(88.0))
    for current, pace in (({"current_north": -0.5}, V - 0.5), ({"current_east": 0.5}, math.sqrt(V * V - 0.25)),
                          ({"current_north": 0.5}, V + 0.5)):
        o = evaluate(core, backend, s0, s1, 100.0, 101.0, calm_env(core, **current))
        assert o["reward_progress"] == pytest.approx(1.0 / pace, abs=1e-12), current


@pytest.mark.parametrize("backend", BACKENDS)
def test_finish_pays_for_ending_on_the_line_only_at_the_last_waypoint(calm, backend):
    """finish = -weight x min(|e|, w) / success_cross_track_m on the step past the last waypoint of the 800 m line:
    10 m off with weight 2 and 25 m success distance is -0.8; short of the waypoint nothing; off beyond the corridor
    capped at its half-width w; weight 0 (the default) nothing."""
    core = make_core(calm, reward={"weights": {"finish": 2.0}})
    n, w = units.rpm_to_rps(88.0), core.corridor
    prev = hand_state(core, x=799.0, y=-10.0, u=V, n=n)
    past = hand_state(core, x=800.5, y=-10.0, u=V, n=n)
    o = evaluate(core, backend, prev, past, 799.0, 800.0, calm_env(core))
    assert o["finished"] == 1.0 and o["reward_finish"] == pytest.approx(-2.0 * 10.0 / 25.0, abs=1e-12)
    short = hand_state(core, x=799.5, y=-10.0, u=V, n=n)
    assert evaluate(core, backend, prev, short, 799.0, 800.0, calm_env(core))["reward_finish"] == 0.0
    wide = hand_state(core, x=800.5, y=w + 30.0, u=V, n=n)
    assert evaluate(core, backend, prev, wide, 799.0, 800.0, calm_env(core))["reward_finish"] == pytest.approx(-2.0 * w / 25.0)
    default = make_core(calm)
    assert evaluate(default, backend, prev, past, 799.0, 800.0, calm_env(default))["reward_finish"] == 0.0


def test_weighted_terms_scale_with_their_weights():
    """weighted_terms: each term is weight x raw (here weights 2, 3, ...), so a doubled term would show."""
    q = {"progress": 0.5, "pace": 1.0, "cross_track": -10.0, "heading_error": -0.2, "speed": 1.0, "d_delta": -0.01,
         "d_n_ref": 0.02, "thruster_power": 0.3, "exited": 1.0, "finished": 1.0}
    c = {"speed": 1.5, "corridor": 100.0, "dt": 2.0, "cross_track_scale": 50.0, "speed_scale": 0.5, "rudder_step": 0.04,
         "rpm_step": 0.1, "finish_scale": 25.0}
    weights = dict(zip(rewards.TERMS, (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0)))
    c.update({f"w_{t}": wt for t, wt in weights.items()})
    got = rewards.weighted_terms(numpy_ops, q, c)
    expected = {"progress": 2.0 * 0.5 / (1.0 * 2.0), "cross_track": -3.0 * 10.0 / 50.0, "heading": -4.0 * 0.2 / math.pi,
                "speed": -5.0 * 0.5 / 0.5, "rudder": -6.0 * 0.01 / 0.04, "rpm": -7.0 * 0.02 / 0.1, "thruster": -8.0 * 0.3,
                "corridor_exit": -9.0, "finish": -10.0 * 10.0 / 25.0}
    for t in rewards.TERMS:
        assert float(got[t]) == pytest.approx(expected[t], abs=1e-12), t


# ------------------------------------------------------------------------------------------- actions
def test_action_map_rudder_rpm_and_thruster_vector(calm):
    """ActionMap.commands: rudder a x 35 deg (> 0 starboard), rpm 76-100 rpm linear, thruster force vector ->
    thrust |a| T_max (clipped to the unit disc) and azimuth atan2(a_starboard, a_ahead)."""
    core = make_core(calm)
    am, m = core.actions, core.model
    state = np.zeros((8, len(STATE)))
    state[:, IDX["azimuth"]] = 1.234
    a = np.array([[1.0, -1.0, 0.0, 1.0],     # full starboard rudder, 76 rpm, force to starboard
                  [-0.5, 1.0, 1.0, 0.0],     # half port rudder, 100 rpm, force ahead
                  [0.0, 0.0, -1.0, 0.0],     # 88 rpm, force astern
                  [0.0, 0.5, 0.6, 0.8],      # force at atan2(0.8, 0.6) = 53.13 deg, full thrust
                  [0.0, 0.0, 0.3, -0.4],     # half thrust to port of ahead: -53.13 deg
                  [0.0, 0.0, 0.9, 0.9],      # outside the unit disc: full thrust at 45 deg
                  [0.0, 0.0, 0.01, 0.01],    # inside the 2 % deadband: azimuth held
                  [2.0, -3.0, 0.0, -1.0]])   # out of range: clipped (2 components), force to port
    cmd, clipped = am.commands(a, state)
    c = {name: cmd[:, i] for i, name in enumerate(COMMANDS)}
    np.testing.assert_allclose(c["delta_cmd"], np.radians([35.0, -17.5, 0, 0, 0, 0, 0, 35.0]), atol=1e-12)
    np.testing.assert_allclose(c["n_cmd"] * 60.0, [76.0, 100.0, 88.0, 94.0, 88.0, 88.0, 88.0, 76.0], atol=1e-9)
    t_max = m.max_thrust
    np.testing.assert_allclose(c["thrust_cmd"] / t_max, [1.0, 1.0, 1.0, 1.0, 0.5, 1.0, math.hypot(0.01, 0.01), 1.0],
                               atol=1e-12)
    np.testing.assert_allclose(c["azimuth_cmd"][[0, 1, 3, 4, 5, 7]],
                               [math.pi / 2, 0.0, math.atan(0.8 / 0.6), -math.atan(0.4 / 0.3), math.pi / 4, -math.pi / 2],
                               atol=1e-12)
    assert abs(c["azimuth_cmd"][2]) == pytest.approx(math.pi, abs=1e-12)  # astern
    assert c["azimuth_cmd"][6] == 1.234  # held
    assert clipped.tolist() == [0, 0, 0, 0, 0, 0, 0, 2]
    # the plant's thruster turns that azimuth into a force to starboard (body y > 0) for a positive starboard action
    _, fy, _ = m.thruster.forces(numpy_ops, c["azimuth_cmd"][:1], c["thrust_cmd"][:1])
    assert fy[0] == pytest.approx(t_max, rel=1e-12)


def test_action_map_without_thruster_and_other_rpm_range(calm):
    core = make_core(calm, actions={"thruster": False, "rpm_range": [60.0, 90.0]})
    cmd, _ = core.actions.commands(np.array([[0.2, -1.0], [0.0, 1.0], [0.0, 0.0]]), np.zeros((3, len(STATE))))
    np.testing.assert_allclose(cmd[:, COMMANDS.index("n_cmd")] * 60.0, [60.0, 90.0, 75.0], atol=1e-9)
    np.testing.assert_allclose(cmd[:, COMMANDS.index("delta_cmd")], np.radians([7.0, 0.0, 0.0]), atol=1e-12)
    assert (cmd[:, COMMANDS.index("thrust_cmd")] == 0).all()


# ------------------------------------------------------------------------------------------- closed loop
def drive(calm: str, column: int, values: tuple, seconds: int):
    """Calm water, one ship per value of action ``column`` (the others zero), ``seconds`` steps: (core, last step)."""
    core = make_core(calm, n=len(values))
    core.reset(np.arange(len(values)))
    a = np.zeros((len(values), 4))
    a[:, column] = values
    for _ in range(seconds):
        res = core.step(a)
    return core, res


def test_positive_rudder_action_turns_the_bow_to_starboard(calm):
    """In calm water, 90 s at rudder action +1 turns the heading clockwise (starboard) and puts the ship to
    starboard of the track; -1 mirrors it; 0 goes straight."""
    core, res = drive(calm, 0, (1.0, -1.0, 0.0), 90)
    psi = core.state[:, IDX["psi"]]
    assert psi[0] > math.radians(10) and core.state[0, IDX["r"]] > 0 and res.info["cross_track_m"][0] > 5.0
    assert psi[1] < -math.radians(10) and core.state[1, IDX["r"]] < 0 and res.info["cross_track_m"][1] < -5.0
    assert abs(psi[2]) < math.radians(1.0) and abs(res.info["cross_track_m"][2]) < 1.0
    assert core.obs[0, 0] > 0 and core.obs[1, 0] < 0  # the cross-track column agrees


def test_positive_starboard_thrust_pushes_the_bow_to_starboard(calm):
    """The bow thruster (ahead of midships) pushing to starboard turns the ship to starboard: r > 0 within 30 s."""
    core, _ = drive(calm, 3, (1.0, -1.0), 30)
    assert core.model.thruster.x > 0
    assert core.state[0, IDX["r"]] > 0 > core.state[1, IDX["r"]]
    assert core.state[0, IDX["azimuth"]] == pytest.approx(math.pi / 2, abs=1e-9)  # slewed there at 12 deg/s


def test_rpm_action_changes_the_shaft_speed_and_the_log(calm):
    """rpm action +1 (100 rpm) speeds the ship up through the water against -1 (76 rpm), after 120 s."""
    core, res = drive(calm, 1, (1.0, -1.0), 120)
    np.testing.assert_allclose(core.state[:, IDX["n_ref"]] * 60, [100.0, 76.0], atol=1e-9)  # the set points
    # the shaft follows (at 100 rpm the engine may sit on its torque limit a little below the set point)
    assert core.state[0, IDX["n"]] * 60 > 95.0 and core.state[1, IDX["n"]] * 60 == pytest.approx(76.0, abs=0.5)
    u_w = res.info["speed_through_water_m_s"]
    assert u_w[0] > V + 0.1 > V - 0.1 > u_w[1]


def test_track_frame_sign_on_every_quadrant():
    """segment_frame against the hand formula e = (p - A).n, s = (p - A).t for legs in four directions."""
    for course in (0.0, 90.0, 200.0, 315.0):
        chi = math.radians(course)
        end = (500 * math.cos(chi), 500 * math.sin(chi))
        track = Track(np.array([[10.0, -20.0], [10.0 + end[0], -20.0 + end[1]]]))
        p = np.array([10.0 + 120 * math.cos(chi) - 35 * math.sin(chi), -20.0 + 120 * math.sin(chi) + 35 * math.cos(chi)])
        f = track.frame(np.array([0]), p[:1], p[1:])
        assert f["cross_track"][0] == pytest.approx(35.0, abs=1e-9) and f["along"][0] == pytest.approx(120.0, abs=1e-9)
        assert f["to_go"][0] == pytest.approx(380.0, abs=1e-9)


def test_decode_inverts_every_column_inside_the_clip(calm):
    """observations.decode(obs, core.scales) gives back the physical value behind each column (SI), for a batch of
    states after random steps: the one inverse the controllers use (agents.base.ControllerContext.decode)."""
    from envs import observations
    from envs.kernel import OUT_FIELDS

    core = make_core(calm, n=16, track={"kind": "haul_turn"})
    core.reset(np.arange(16))
    rng = np.random.default_rng(3)
    for _ in range(40):
        core.step(rng.uniform(-1, 1, (16, 4)))
    decoded = observations.decode(core.obs.astype(np.float64), core.scales)
    s = {n: core.state[:, i] for i, n in enumerate(STATE)}
    frame = core.track.frame(core.segment, s["x"], s["y"])
    gear_frame = core.track.frame(core.gear_segment, s["gear_x"], s["gear_y"])
    tow = core.model.trawl.x_tow
    dn = s["gear_x"] - s["x"] - tow * np.cos(s["psi"])
    de = s["gear_y"] - s["y"] - tow * np.sin(s["psi"])
    gear_body = (dn * np.cos(s["psi"]) + de * np.sin(s["psi"]), -dn * np.sin(s["psi"]) + de * np.cos(s["psi"]))
    sig = {n: core.out[:, OUT_IDX[n]] for n in ("u_water", "v_water", "shaft_torque_ratio", "engine_load_ratio",
                                                "apparent_wind_speed", "apparent_wind_angle", "trawl_speed")}
    heading = core.out[:, OUT_IDX["heading_error"]]
    value = observations.physical(numpy_ops, s, sig, frame, gear_frame, gear_body, core.along - core.along_plan, heading,
                                  core.scales)
    for k, name in enumerate(observations.NAMES):
        inside = np.abs(core.obs[:, k]) < core.scales["clip"]
        assert inside.any(), name
        np.testing.assert_allclose(decoded[name][inside], np.broadcast_to(value[name], (16,))[inside], rtol=1e-5,
                                   atol=1e-5 * max(1.0, float(np.max(np.abs(value[name])))), err_msg=name)
    assert len(OUT_FIELDS) == core.out.shape[1]
