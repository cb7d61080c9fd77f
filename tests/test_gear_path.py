"""The gear's path (agents.gear_path), the outer loop the autopilot and the MPC share on the gear's task.

Independent checks: the taut-warp kinematics integrated here (the gear's water velocity is the towing point's
projected on the warp, so the warp keeps its length) make a gear towed along ``ship_route`` sail ``gear_route``; the
arc's geometry by hand (tangent length R tan(theta / 2), the distance off the first leg at the waypoint's perpendicular
R (1 - sqrt(1 - tan^2(theta / 2)))); the steady offset d c_n / V in a cross current; the leg tracker's frames; the
feedback's first-order filter (delta_n = delta_inf + (delta_0 - delta_inf)(1 - dt / T)^n), its bumpless start and its
hold round a turn; the MPC's path residual by hand; and a closed-loop turn of the autopilot.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from agents.gear_path import (SEARCH_AHEAD, SEARCH_BACK, GearGuide, GearLineSpec, LegTracker, PathBatch, Polyline,
                              gear_route, ship_route, smoothed)
from envs.track import Track

V = 1.5433  # m/s, 3 kn
DT = 1.0
DOGLEG_PORT = np.array([[0.0, 0.0], [900.0, 0.0], [1250.0, -606.2]])  # configs/envs/trackkeeping_dogleg_port.yaml
DOGLEG_STARBOARD = DOGLEG_PORT * np.array([1.0, -1.0])


def _project_one(path: Polyline, north: float, east: float, hint: int) -> tuple[int, float, float]:
    """One ship's projection, scalar, as the guide's batch must give it: the segment index, the arc length (m) and the
    signed distance (m, + to starboard) of the point nearest to (north, east) among the segments near ``hint``."""
    lo = max(hint - SEARCH_BACK, 0)
    hi = min(hint + SEARCH_AHEAD, len(path.s) - 1)
    an, ae = path.points[lo:hi, 0], path.points[lo:hi, 1]
    dn, de = path.points[lo + 1:hi + 1, 0] - an, path.points[lo + 1:hi + 1, 1] - ae
    length2 = np.maximum(dn * dn + de * de, 1e-12)
    rn, re = north - an, east - ae
    t = np.clip((rn * dn + re * de) / length2, 0.0, 1.0)
    fn, fe = rn - t * dn, re - t * de
    j = int(np.argmin(fn * fn + fe * fe))
    k = lo + j
    c, sn = math.cos(path.course[k]), math.sin(path.course[k])
    return k, float(path.s[k] + t[j] * math.sqrt(length2[j])), float(re[j] * c - rn[j] * sn)


@pytest.mark.parametrize("points", [DOGLEG_PORT, DOGLEG_STARBOARD], ids=["port", "starboard"])
@pytest.mark.parametrize("current", [(0.0, 0.0), (0.3, 0.4), (-0.5, 0.2)])
def test_a_gear_towed_along_the_ship_route_sails_its_route(points, current):
    d = 500.0
    gear, course, hold = gear_route(points, d, 1500.0, d)
    tow = ship_route(gear, course, d, 0.0, current, V)  # lever 0: the towing point itself
    route = Polyline.through(gear, hold)
    assert len(route.s) == len(gear)
    c = np.array(current)
    tangent = np.stack([np.cos(course), np.sin(course)], axis=1)

    def at(samples, sigma):
        return np.array([np.interp(sigma, route.s, samples[:, 0]), np.interp(sigma, route.s, samples[:, 1])])

    sigma, dt = 300.0, 0.5
    g = at(gear, sigma)
    worst, hint = 0.0, 0
    while sigma < route.s[-1] - 1600.0:
        t = at(tangent, sigma)
        t /= np.linalg.norm(t)
        n = np.array([-t[1], t[0]])
        s = c @ t + math.sqrt(V**2 - (c @ n) ** 2)  # the gear's ground speed along its route
        nxt = sigma + s * dt
        tow_water = (at(tow, nxt) - at(tow, sigma)) / dt - c
        warp = at(tow, sigma) - g
        warp /= np.linalg.norm(warp)
        g = g + ((tow_water @ warp) * warp + c) * dt  # taut warp: the gear moves along it through the water
        sigma = nxt
        hint, _, e = _project_one(route, g[0], g[1], hint)
        worst = max(worst, abs(e))
    assert worst < 1.0  # m, the Euler integration's error over 2.5 km at dt = 0.5 s; the corner's own swing is ~90 m


@pytest.mark.parametrize("points", [DOGLEG_PORT, DOGLEG_STARBOARD], ids=["port", "starboard"])
def test_the_gear_route_runs_on_past_both_ends_of_the_track(points):
    """The first and last legs are extended by ``extend_m`` along themselves (the ship sails ahead of its gear, and
    its gear starts behind the first waypoint): by hand, the route's ends are the track's ends -/+ 1500 m along
    their legs, with the legs' courses."""
    gear, course, _ = gear_route(points, 400.0, 1500.0, 400.0)
    first, last = points[1] - points[0], points[-1] - points[-2]
    first, last = first / np.linalg.norm(first), last / np.linalg.norm(last)
    np.testing.assert_allclose(gear[0], points[0] - 1500.0 * first, atol=1e-9)
    np.testing.assert_allclose(gear[-1], points[-1] + 1500.0 * last, atol=1e-9)
    assert course[0] == pytest.approx(math.atan2(first[1], first[0]), abs=1e-12)
    assert course[-1] == pytest.approx(math.atan2(last[1], last[0]), abs=1e-12)


def test_the_batched_paths_project_and_look_up_as_each_ship_s_own_polyline():
    """PathBatch (the guide's every-ship-at-once projection and lookup) against one ship's scalar projection
    (``_project_one``) and Polyline.at, exactly:
    paths of different lengths (the padding), hints near the start, the end and mid-path, look-ups within the window,
    past it (the row's full search) and past the path's end (clamped)."""
    rng = np.random.default_rng(3)
    paths = []
    for k, length in enumerate((60, 400, 130)):
        heading = np.cumsum(rng.normal(0.0, 0.05, length)) + k
        pts = np.cumsum(np.stack([np.cos(heading), np.sin(heading)], axis=1) * rng.uniform(2.0, 6.0, (length, 1)), axis=0)
        paths.append(Polyline.through(pts, rng.random(length) < 0.3))
    batch = PathBatch(3)
    batch.set(1, paths[1])  # the longest first: the others are padded to it
    batch.set(0, paths[0])
    batch.set(2, paths[2])
    for hint in ([0, 0, 0], [50, 390, 120], [20, 200, 60], [59, 399, 129]):
        hint = np.array(hint)
        q = np.array([p.points[h] for p, h in zip(paths, hint)]) + rng.normal(0.0, 8.0, (3, 2))
        k, along, e = batch.project(q[:, 0], q[:, 1], hint)
        for i, p in enumerate(paths):
            assert (k[i], along[i], e[i]) == _project_one(p, float(q[i, 0]), float(q[i, 1]), int(hint[i]))
            assert batch.course[i, k[i]] == p.course[k[i]] and batch.hold[i, k[i]] == p.hold[k[i]]
        ahead = np.stack([along, along + 100.0, along + 900.0, along + 5000.0], axis=1)
        got = batch.at(ahead, k)
        for i, p in enumerate(paths):
            want = p.at(ahead[i])
            for g, w in zip(got, want):
                np.testing.assert_array_equal(g[i], w)


@pytest.mark.parametrize("points", [DOGLEG_PORT, DOGLEG_STARBOARD], ids=["port", "starboard"])
def test_the_corner_arc_by_hand(points):
    radius = 400.0
    gear, course, hold = gear_route(points, radius, 0.0, 100.0)
    leg2 = points[2] - points[1]
    theta = abs(math.atan2(leg2[1], leg2[0]))  # the course change (the first leg runs north): 60.0 deg to 1e-4
    tangent_length = radius * math.tan(theta / 2)
    corner = points[1]
    arc = gear[hold & (np.hypot(*(gear - corner).T) < 1.01 * tangent_length)]
    # the arc starts tangent_length before the corner on the first leg and is at R from its centre
    first = gear[np.argmax(hold)]
    assert first == pytest.approx(corner - np.array([tangent_length, 0.0]), abs=1e-6)
    side = math.copysign(1.0, points[2, 1] - points[1, 1])
    centre = first + np.array([0.0, radius * side])
    assert np.hypot(*(arc - centre).T) == pytest.approx(radius, abs=1e-6)
    # off the first leg where the env changes the gear's leg (the perpendicular through the waypoint)
    on_perpendicular = gear[hold][np.argmin(np.abs(gear[hold][:, 0] - corner[0]))]
    expected = radius * (1.0 - math.sqrt(1.0 - math.tan(theta / 2) ** 2))
    assert abs(on_perpendicular[1]) == pytest.approx(expected, abs=radius * math.radians(1.0))  # one sample's spacing


def test_on_a_straight_leg_the_ship_sits_up_current_by_d_cn_over_v():
    d, lever, c_n = 500.0, 39.3, 0.4  # current to starboard (east) across a northbound leg
    gear, course, hold = gear_route(np.array([[0.0, 0.0], [1500.0, 0.0]]), d, 200.0, d)
    ship = ship_route(gear, course, d, lever, (0.0, c_n), V)
    w = np.array([math.sqrt(V**2 - c_n**2), -c_n]) / V  # the gear's water velocity's direction
    mid = len(gear) // 2
    expected = gear[mid] + (d + lever) * w  # the ship heads along its water velocity, parallel to the gear's
    assert ship[mid] == pytest.approx(expected, abs=1e-6)
    assert ship[mid, 1] == pytest.approx(-(d + lever) * c_n / V, abs=1e-6)


def test_smoothing_keeps_a_line_straight_and_rounds_a_kink():
    line = np.stack([np.linspace(0.0, 1000.0, 101), np.linspace(0.0, 300.0, 101)], axis=1)
    out, _ = smoothed(line, np.zeros(101, dtype=bool), 60.0)
    normal = np.array([-0.3, 1.0]) / math.hypot(0.3, 1.0)
    assert np.abs(out @ normal).max() < 1e-9
    kink = np.array([[0.0, 0.0], [500.0, 0.0], [500.0 + 500.0 * math.cos(1.0), 500.0 * math.sin(1.0)]])
    out, _ = smoothed(kink, np.zeros(3, dtype=bool), 60.0)
    assert 5.0 < np.hypot(*(out - kink[1]).T).min() < 60.0  # rounded, within the kernel's width of the corner


def _observation(n=1, **values) -> dict:
    base = {"cross_track": 0.0, "heading_error": 0.0, "sog_along_track": V, "sog_cross_track": 0.0,
            "speed_through_water": V, "transverse_log": 0.0, "gear_aft": 500.0, "gear_starboard": 0.0,
            "gear_cross_track": 0.0, "waypoint_distance": 1000.0, "along_track": 0.0, "next_turn": 0.0}
    base.update(values)
    return {k: np.full(n, float(v)) for k, v in base.items()}


def test_the_leg_tracker_starts_at_the_gear_and_changes_legs_through_earth_axes():
    track = Track(DOGLEG_PORT)
    legs = LegTracker(track, DT, 500.0, lever_m=39.3)
    legs.reset(1)
    legs.update(_observation(along_track=12.0, gear_aft=480.0, gear_starboard=10.0, heading_error=0.1,
                             waypoint_distance=500.0))
    assert legs.along[0] == pytest.approx(12.0 + (480.0 + 39.3) * math.cos(0.1) + 10.0 * math.sin(0.1))
    # a ship 200 m to starboard of leg 1, 5 m short of its end, moves on at 5 m/s: past the perpendicular
    legs.reset(1)
    legs.update(_observation(cross_track=200.0, waypoint_distance=5.0, sog_along_track=5.0))
    legs.update(_observation(cross_track=-200.0 * math.cos(math.radians(60)), waypoint_distance=650.0,
                             sog_along_track=5.0))
    assert legs.leg[0] == 1 and legs.changed[0]
    # at (900, 200) (north, east) on leg 2 (course chi, 300 deg): along = 200 sin(chi)
    assert legs.along[0] == pytest.approx(200.0 * math.sin(track.column["course"][1]), abs=1e-9)


def _guide(spec=GearLineSpec()) -> GearGuide:
    guide = GearGuide(spec, Track(np.array([[0.0, 0.0], [3000.0, 0.0]])), DT, V, 39.3, 500.0)
    guide.reset(1)
    return guide


def _straight(e_ship, e_gear, along=1000.0, aft=500.0):
    # heading along the leg: the gear is gear_starboard to starboard of the ship's centreline
    return _observation(cross_track=e_ship, gear_starboard=e_gear - e_ship, gear_cross_track=e_gear, gear_aft=aft,
                        along_track=along - aft - 39.3, waypoint_distance=2000.0)


def test_engaging_steers_the_gear_s_own_cross_track_first():
    state = _guide(GearLineSpec(gain=2.0)).update(_straight(263.0, 5.0))
    assert state.steering_error[0] == pytest.approx(5.0, abs=1e-9)  # e_P + (e_g - e_P - k e_g) + k e_g = e_g
    assert state.path_error[0] == pytest.approx(263.0, abs=1e-6)  # still water: the path is the leg
    assert state.gear_error[0] == pytest.approx(5.0, abs=1e-6)


def test_delta_approaches_the_measured_one_with_its_time_constant():
    guide = _guide(GearLineSpec(offset_time_constant_s=300.0, rate_time_constant_s=30.0, gain=2.0))
    e, eg = 263.0, 5.0
    guide.update(_straight(e, eg))
    d0, d_inf = eg - e - 2.0 * eg, eg - e  # a still gear: tau de_g/dt = 0
    n = 300
    for k in range(n):
        state = guide.update(_straight(e, eg, along=1000.0 + V * (k + 1)))
    expected = d_inf + (d0 - d_inf) * (1.0 - DT / 300.0) ** n
    assert guide.delta[0] == pytest.approx(expected, rel=1e-6)
    assert state.steering_error[0] == pytest.approx(e + expected + 2.0 * eg, rel=1e-6)


def test_the_hold_covers_the_arc_and_a_warp_length_after_it():
    gear, course, hold = gear_route(DOGLEG_PORT, 500.0, 0.0, 300.0)
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(gear, axis=0).T))])
    turning = np.abs(np.diff(course, append=course[-1])) > 1e-9
    arc_start, arc_end = along[np.argmax(turning)], along[len(turning) - 1 - np.argmax(turning[::-1])]
    assert not hold[along < arc_start - 1e-9].any()
    assert hold[(along >= arc_start) & (along <= arc_end + 300.0 - 5.0)].all()
    assert not hold[along > arc_end + 300.0 + 5.0].any()


def test_a_corner_holds_only_where_its_arc_swings_the_gear_more_than_the_positioning_resolves():
    """corner_swing by hand: R (1 - sqrt(1 - tan^2(theta/2))): 60 deg with R = d is 0.1835 d (1 - sqrt(2/3)); a 5 deg
    chord corner of the haul turn (configs/envs/trackkeeping_haul_turn.yaml: 36 chords of a 1,000 m radius half
    circle) with R = 500 m is 0.48 m, under the 5 m threshold: that route is held nowhere, the dog-leg's arc is."""
    from agents.gear_path import corner_swing
    from envs.config import HaulTurnTrack
    from envs.track import haul_turn_points

    assert corner_swing(np.array([500.0]), np.array([math.radians(60.0)]))[0] == pytest.approx(500.0 * (1 - math.sqrt(2 / 3)))
    assert corner_swing(np.array([500.0]), np.array([math.radians(5.0)]))[0] == pytest.approx(
        500.0 * (1 - math.sqrt(1 - math.tan(math.radians(2.5)) ** 2)))
    assert corner_swing(np.array([100.0]), np.array([math.radians(120.0)]))[0] == 100.0  # tan(60 deg) > 1: R
    haul = haul_turn_points(HaulTurnTrack(kind="haul_turn", leg_m=600, spacing_m=2000, turn="starboard", arc_segments=36))
    _, course, hold = gear_route(haul, 500.0, 0.0, 500.0, hold_swing_m=5.0)
    assert np.ptp(np.unwrap(course)) == pytest.approx(math.pi, abs=1e-6) and not hold.any()
    _, _, hold_all = gear_route(haul, 500.0, 0.0, 500.0)  # no threshold: every chord corner holds, the turn throughout
    assert hold_all.mean() > 0.5
    _, _, hold_dogleg = gear_route(DOGLEG_PORT, 500.0, 0.0, 300.0, hold_swing_m=5.0)
    assert np.array_equal(hold_dogleg, gear_route(DOGLEG_PORT, 500.0, 0.0, 300.0)[2]) and hold_dogleg.any()


def test_delta_is_held_where_the_path_says_so():
    guide = _guide(GearLineSpec(offset_time_constant_s=10.0))
    guide.update(_straight(100.0, 0.0))
    held = guide.delta.copy()
    ship, gear = guide.paths[0], guide.gear_paths[0]
    guide.set_paths(0, Polyline(ship.points, ship.s, ship.course, np.ones_like(ship.hold)),
                    Polyline(gear.points, gear.s, gear.course, np.ones_like(gear.hold)))
    for k in range(5):  # the ship and gear move off: delta would move by about half the change in 5 s
        guide.update(_straight(100.0 + 10 * k, 30.0, along=1000.0 + V * (k + 1)))
    assert guide.delta == pytest.approx(held)


def test_the_mpc_path_residual_is_the_distance_from_the_tangent_line():
    from mpc.shooting import path_offset

    x, y, px, py, pc = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("px"), ca.SX.sym("py"), ca.SX.sym("pc")
    f = ca.Function("f", [x, y, px, py, pc], [path_offset(ca.vertcat(x, y), {"x": 0, "y": 1},
                                                          {"path_x": px, "path_y": py, "path_course": pc})])
    # a point 10 m to starboard of a path heading 30 deg through (100, 50)
    course = math.radians(30.0)
    point = np.array([100.0, 50.0]) + 10.0 * np.array([-math.sin(course), math.cos(course)]) + 7.0 * np.array(
        [math.cos(course), math.sin(course)])
    assert float(f(point[0], point[1], 100.0, 50.0, course)) == pytest.approx(10.0, abs=1e-9)
    assert float(f(3.0, -4.0, 0.0, 0.0, 0.0)) == pytest.approx(-4.0)  # the default path: e = y


def test_the_autopilot_leads_its_gear_round_a_60_deg_turn():
    """BF 7, weather on the starboard bow, a validation seed. A gear on its arc of R = d swings R (1 - sqrt(1 -
    tan^2 30 deg)) = 0.18 d (92 m at d = 500 m) off its first leg where the env changes its leg; turning at the
    waypoint instead dragged it to 122-148 m (the default suite's turns before agents.gear_path, README)."""
    from agents.single_ship import controller_for
    from envs.config import load_env_config
    from envs.track_keeping import TrackKeepingEnv

    env = TrackKeepingEnv(load_env_config("trackkeeping_dogleg_port", weather={"scenarios": ["bf7"]}))
    pilot = controller_for(env, "autopilot")
    obs, info = env.reset(seed=900001, options={"weather": {"scenario": "bf7", "wind_from_deg": 45.0,
                                                            "wave_from_deg": 15.0, "current_from_deg": 45.0}})
    worst, done = 0.0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(pilot.predict(obs, info))
        worst = max(worst, abs(info["cross_track_m"]))
        done = terminated or truncated
    assert info["is_success"]
    assert worst < 1.25 * 0.1835 * 500.0  # the arc's swing, a quarter more for the rounded kinks and the weather
