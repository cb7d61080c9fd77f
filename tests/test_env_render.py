"""What a rendered frame shows, artist by artist, on a hand-made state against hand calculations: the ship where it
is and heading where it heads, the warp from the towing point to the gear, the weather arrows pointing where the
weather goes, the panel's bars at the rudder angle, rpm and torque ratio, the thruster arrow along its azimuth, and
the fixed view around the track; the trail of the past path, the track-up zooms with their scale, the overlays (a
controller's predicted path) and where they are cleared, pixel by pixel where it matters. (The look, colours and
fonts, is envs/render.py's module constants.)"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs import TrackKeepingEnv
from envs.kernel import OUT_IDX
from envs.render import ARROW_HALF_LENGTH, Renderer, ship_outline
from ship.model import ENV_IDX, IDX


def vector(arrow) -> np.ndarray:
    """(tail, head) of a FancyArrowPatch in data coordinates, as set by set_positions."""
    return np.array(arrow._posA_posB, dtype=float)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@pytest.fixture
def drawn():
    """The default preset's ship 0 put in a hand-made state, drawn once."""
    env = TrackKeepingEnv(initial={"cross_track_m": 0, "heading_deg": 0})
    env.reset(seed=0)
    core, m = env.core, env.core.model
    s, e = core.state[0], core.weather.env[0]
    s[IDX["x"]], s[IDX["y"]], s[IDX["psi"]] = 100.0, 20.0, math.radians(30.0)
    s[IDX["delta"]], s[IDX["n"]] = math.radians(10.0), 90.0 / 60.0
    s[IDX["thrust"]], s[IDX["azimuth"]] = 0.5 * m.max_thrust, math.radians(60.0)
    s[IDX["gear_x"]], s[IDX["gear_y"]] = -350.0, -80.0
    e[ENV_IDX["wind_speed"]], e[ENV_IDX["wind_from"]] = 20.0, math.radians(45.0)
    e[ENV_IDX["wave_hs"]], e[ENV_IDX["wave_from"]] = 3.0, math.radians(60.0)
    e[ENV_IDX["current_north"]], e[ENV_IDX["current_east"]] = 0.3, 0.4
    core.out[0, OUT_IDX["shaft_torque_ratio"]] = 0.9
    r = Renderer(core)
    frame = r.draw(0)
    return r, core, frame


def test_outline_has_its_bow_ahead_and_its_beam_across():
    o = ship_outline(80.0, 18.0)
    assert o[np.argmax(o[:, 0])].tolist() == [40.0, 0.0]  # the bow at +L/2 on the centreline
    assert o[:, 0].min() == -40.0 and o[:, 1].max() == 9.0 and o[:, 1].min() == -9.0


def test_ship_and_trawl_are_drawn_where_they_are(drawn):
    r, core, frame = drawn
    m = core.model
    psi = math.radians(30.0)
    xy = r.hull.get_xy()[:-1]  # plot coordinates (east, north); the polygon repeats its first point
    body = ship_outline(m.lpp, m.beam)  # (x ahead, y to starboard)
    east = 20.0 + body[:, 0] * math.sin(psi) + body[:, 1] * math.cos(psi)
    north = 100.0 + body[:, 0] * math.cos(psi) - body[:, 1] * math.sin(psi)
    np.testing.assert_allclose(xy, np.column_stack([east, north]), atol=1e-9)
    bow = xy[np.argmax(xy[:, 0] * math.sin(psi) + xy[:, 1] * math.cos(psi))]  # the point furthest ahead
    np.testing.assert_allclose(bow, [20.0 + 0.5 * m.lpp * math.sin(psi), 100.0 + 0.5 * m.lpp * math.cos(psi)], atol=1e-9)
    tow_n, tow_e = 100.0 + m.trawl.x_tow * math.cos(psi), 20.0 + m.trawl.x_tow * math.sin(psi)
    ex, ny = r.warp.get_data()
    np.testing.assert_allclose(ex, [tow_e, -80.0], atol=1e-9)
    np.testing.assert_allclose(ny, [tow_n, -350.0], atol=1e-9)
    np.testing.assert_allclose(np.ravel(r.gear.get_data()), [-80.0, -350.0], atol=1e-9)
    assert r.warp.get_visible() and r.gear.get_visible() and not r.pull.get_visible()
    assert frame.shape == (500, 800, 3) and frame.dtype == np.uint8


def test_weather_arrows_point_where_the_weather_goes_and_say_where_it_comes_from(drawn):
    r, _, _ = drawn
    for arrow, towards in zip(r.weather_arrows, (45.0 + 180.0, 60.0 + 180.0)):  # wind, waves: from -> towards
        tail, head = vector(arrow)
        t = math.radians(towards)
        np.testing.assert_allclose(unit(head - tail), [math.sin(t), math.cos(t)], atol=1e-9)  # (east, north)
        np.testing.assert_allclose(0.5 * (tail + head), r.weather_at[r.weather_arrows.index(arrow)], atol=1e-9)
        assert np.linalg.norm(head - tail) == pytest.approx(2 * ARROW_HALF_LENGTH * r.view[2])
    tail, head = vector(r.weather_arrows[2])
    np.testing.assert_allclose(unit(head - tail), [0.8, 0.6], atol=1e-9)  # current setting 0.4 east, 0.3 north
    # magnitude, then the direction it comes from (the configs' convention), whole degrees clockwise from north
    assert [t.get_text() for t in r.weather_values] == ["20.0 from 045°", "3.0 from 060°", "0.50 from 233°"]
    assert all(a.get_visible() for a in r.weather_arrows)


def test_panel_bars_and_thruster_arrow_show_the_actuators(drawn):
    r, core, _ = drawn
    m = core.model
    rudder, rpm, torque = r.bars
    assert (rudder.get_x(), rudder.get_width()) == pytest.approx((0.0, 10.0))
    assert (rpm.get_x(), rpm.get_width()) == pytest.approx((0.0, 90.0))
    assert (torque.get_x(), torque.get_width()) == pytest.approx((0.0, 0.9))
    assert [t.get_text() for t in r.bar_titles] == ["10.0", "90.0", "0.90"]
    assert r.bar_axes[0].get_xlim() == pytest.approx((-35.0, 35.0)) and r.bar_axes[2].get_xlim() == pytest.approx((0, 1.3))
    tail, head = vector(r.thrust_arrow)
    x0 = m.thruster.x / m.lpp
    az = math.radians(60.0)
    np.testing.assert_allclose(tail, [0.0, x0], atol=1e-12)  # the pod, in (starboard, ahead) ship lengths
    np.testing.assert_allclose(head - tail, [0.45 * 0.5 * math.sin(az), 0.45 * 0.5 * math.cos(az)], atol=1e-12)
    assert r.thrust_title.get_text() == "88 kN at 60 deg" and r.thrust_arrow.get_visible()
    assert r.title.get_text().startswith("ship 0  t 0 s  BF ")
    kn = core.signal("u_water", 0) * 3600 / 1852
    assert f"{kn:.2f} kn water" in r.title.get_text()


def test_overload_turns_the_torque_bar_red_and_zero_thrust_hides_the_arrow(drawn):
    """Above rated torque (not at it) the bar is red; no thrust, no arrow; no waves, no wave arrow; values of 1 and
    more show one decimal, below 1 two."""
    r, core, _ = drawn
    blue = r.bars[2].get_facecolor()
    core.out[0, OUT_IDX["shaft_torque_ratio"]] = 1.0
    r.draw(0)
    assert r.bars[2].get_facecolor() == blue  # at rated: not over
    core.out[0, OUT_IDX["shaft_torque_ratio"]] = 1.2
    core.state[0, IDX["thrust"]] = 0.0
    env = core.weather.env[0]
    env[ENV_IDX["wave_hs"]], env[ENV_IDX["wind_speed"]] = 0.0, 1.0
    r.draw(0)
    assert r.bars[2].get_width() == pytest.approx(1.2) and r.bar_titles[2].get_text() == "1.20"
    assert r.bars[2].get_facecolor() != blue and r.bars[2].get_facecolor()[0] > 0.8  # red
    assert not r.thrust_arrow.get_visible()
    assert r.weather_arrows[0].get_visible() and not r.weather_arrows[1].get_visible()
    assert [t.get_text() for t in r.weather_values] == ["1.0 from 045°", "0.00", "0.50 from 233°"]


def test_title_names_the_ship_time_and_beaufort(tmp_path):
    """'BF -' for a scenario without a Beaufort number, 'BF 0' for Beaufort 0; the time is steps x the interval."""
    for beaufort, shown in ((None, "BF -"), (0, "BF 0")):
        path = tmp_path / f"calm_{beaufort}.yaml"
        path.write_text("name: calm\nvessel: trawler\n" + ("" if beaufort is None else f"beaufort: {beaufort}\n"))
        env = TrackKeepingEnv(weather={"scenarios": [str(path)], "random_directions": False})
        env.reset(seed=0)
        for _ in range(3):
            env.step(np.zeros(4, np.float32))
        r = Renderer(env.core)
        r.draw(0)
        assert r.title.get_text().startswith(f"ship 0  t {3 * env.core.dt:.0f} s  {shown}  ")


def test_fixed_view_holds_the_track_corridor_and_a_warp_around_it(drawn):
    """Straight 1,500 m north (the default task): east range 0 +- (157.2 + 1.1 x 500), north -707.2 .. 2207.2; the view
    is that square."""
    r, core, _ = drawn
    length = 1500.0
    assert core.track.total_length == length
    margin = core.corridor + 1.1 * core.model.trawl.warp_length
    half = 0.5 * max(2 * margin, length + 2 * margin)
    assert r.ax.get_xlim() == pytest.approx((-half, half))
    assert r.ax.get_ylim() == pytest.approx((0.5 * length - half, 0.5 * length + half))
    (a_port, b_port), (a_stbd, b_stbd) = r.corridor_edges
    np.testing.assert_allclose(a_stbd, [[0.0, core.corridor]], atol=1e-9)  # (north, east): the starboard edge east
    np.testing.assert_allclose(b_port, [[length, -core.corridor]], atol=1e-9)


def test_paper_pull_is_an_arrow_astern_and_frames_differ_between_ships():
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2, config="paper_bf9_wind_beam", render_mode="rgb_array")
    venv.reset(seed=0)
    core = venv.core
    core.state[1, IDX["y"]] += 60.0
    core.state[1, IDX["psi"]] = math.radians(30.0)
    frames = venv.render()
    r = venv._renderer
    assert r.pull.get_visible() and not r.warp.get_visible() and not r.gear.get_visible()
    tail, head = vector(r.pull)
    s = core.state[1]
    psi = s[IDX["psi"]]
    np.testing.assert_allclose(unit(head - tail), [-math.sin(psi), -math.cos(psi)], atol=1e-9)  # along -x body
    assert np.linalg.norm(head - tail) == pytest.approx(0.4 * core.model.trawl.warp_length)
    assert not np.array_equal(frames[0], frames[1])


# ------------------------------------------------------------------------------------------- issue 20: what an engineer reads
def rgb255(colour) -> np.ndarray:
    from matplotlib.colors import to_rgb

    return np.array(to_rgb(colour)) * 255.0


def pixel_of(ax, frame: np.ndarray, x: float, y: float) -> tuple[int, int]:
    """(row, column) of the frame where the data point (x, y) of ``ax`` is drawn."""
    px, py = ax.transData.transform((x, y))
    return int(round(frame.shape[0] - py)), int(round(px))


def colour_near(frame: np.ndarray, where: tuple[int, int], colour, radius: int = 2, tol: float = 40.0) -> bool:
    """Whether a pixel within ``radius`` of ``where`` (row, column) has ``colour`` (within ``tol`` per channel)."""
    row, col = where
    patch = frame[row - radius:row + radius + 1, col - radius:col + radius + 1].astype(float)
    return bool((np.abs(patch - rgb255(colour)).max(axis=-1) <= tol).any())


@pytest.fixture
def still():
    """The default preset's ship 0 (straight 1,500 m north), rendered as rgb_array; ``place`` puts it by hand."""
    env = TrackKeepingEnv(initial={"cross_track_m": 0, "heading_deg": 0}, render_mode="rgb_array")
    env.reset(seed=0)
    return env


def place(env, step: int, north: float, east: float, psi_deg: float, gear: tuple[float, float]) -> None:
    """Ship 0 at (north, east) heading psi_deg, its gear at ``gear`` (north, east), ``step`` control intervals in."""
    core = env.core
    s = core.state[0]
    s[IDX["x"]], s[IDX["y"]], s[IDX["psi"]] = north, east, math.radians(psi_deg)
    s[IDX["gear_x"]], s[IDX["gear_y"]] = gear
    core.steps[0] = step


def test_the_trail_shows_the_past_path_of_ship_and_gear_and_restarts_with_the_episode(still):
    """Ship heading east along north 1000 m, gear along north 700 m, 15 m a step for 20 steps: the map shows the
    ship's trail (orange) and the gear's (brown) where they were, not at the first frame, and the ship's zoom shows the
    last tens of metres of it astern of the ship; a reset starts the trail afresh."""
    from envs.render import GEAR_TRAIL, SHIP_TRAIL, track_up_projection

    env = still
    place(env, 0, 1000.0, 300.0, 90.0, (700.0, 200.0))
    first = env.render()
    r = env._renderer
    for k in range(1, 21):
        place(env, k, 1000.0, 300.0 + 15.0 * k, 90.0, (700.0, 200.0 + 15.0 * k))
        frame = env.render()
    np.testing.assert_allclose(r.map.ship_trail.get_xdata(), 300.0 + 15.0 * np.arange(21))
    np.testing.assert_allclose(r.map.ship_trail.get_ydata(), 1000.0)
    ship_past = [pixel_of(r.ax, frame, e, 1000.0) for e in (350.0, 400.0, 450.0, 500.0)]
    gear_past = [pixel_of(r.ax, frame, e, 700.0) for e in (250.0, 300.0, 350.0, 400.0)]
    assert all(colour_near(frame, p, SHIP_TRAIL["color"]) for p in ship_past)
    assert all(colour_near(frame, p, GEAR_TRAIL["color"]) for p in gear_past)
    assert not any(colour_near(first, p, SHIP_TRAIL["color"]) for p in ship_past)
    assert not any(colour_near(first, p, GEAR_TRAIL["color"]) for p in gear_past)
    zoom = r.zooms[0]
    assert zoom.name == "ship"
    project = track_up_projection(1000.0, 600.0, 0.0)  # the ship's zoom: centred on midships, the track's course up
    astern = [pixel_of(zoom.view.ax, frame, *project(1000.0, e)) for e in (555.0, 545.0)]  # past the stern (39 m)
    assert all(colour_near(frame, p, SHIP_TRAIL["color"]) for p in astern)
    assert not any(colour_near(first, p, SHIP_TRAIL["color"]) for p in astern)
    env.reset(seed=0)
    place(env, 0, 1000.0, 600.0, 90.0, (700.0, 500.0))
    again = env.render()
    assert len(r.map.ship_trail.get_xdata()) == 1
    assert not any(colour_near(again, p, SHIP_TRAIL["color"]) for p in ship_past)


def test_the_trail_follows_the_steps_drawn_and_an_autoreset(still):
    """Drawing a state twice keeps one point; a step count below the last one (the vector env's autoreset between
    two frames) starts a new trail."""
    env = still
    r = None
    for k, east in ((0, 0.0), (1, 10.0), (1, 12.0), (2, 20.0)):
        place(env, k, 500.0, east, 0.0, (0.0, 0.0))
        env.render()
        r = env._renderer
    np.testing.assert_allclose(r.map.ship_trail.get_xdata(), [0.0, 12.0, 20.0])
    place(env, 0, 500.0, 50.0, 0.0, (0.0, 0.0))
    env.render()
    np.testing.assert_allclose(r.map.ship_trail.get_xdata(), [50.0])


def test_zooms_show_a_few_metres_of_cross_track_error_track_up_with_a_scale(still):
    """The gear 3 m to starboard of the line: in the gear's zoom the track line is 3 m (at least 5 pixels) to the left
    of the gear, where the map's 3 m are below one pixel; the ship's zoom is centred on midships, turned track up (the
    bow 30 deg to starboard of up), with the line 20 m to port; each zoom titles its point's cross-track error and
    has a scale bar of its stated length."""
    from envs.render import TRACK

    env = still
    place(env, 0, 1000.0, 20.0, 30.0, (500.0, 3.0))
    core = env.core
    core.out[0, OUT_IDX["ship_cross_track"]], core.out[0, OUT_IDX["gear_cross_track"]] = 20.0, 3.0
    frame = env.render()
    r = env._renderer
    ship, gear = r.zooms
    assert (ship.name, gear.name) == ("ship", "gear")
    np.testing.assert_allclose(ship.view.track.get_xdata(), -20.0, atol=1e-9)  # the north line, 20 m to port
    np.testing.assert_allclose(gear.view.track.get_xdata(), -3.0, atol=1e-9)
    xy = ship.view.hull.get_xy()[:-1]
    m = core.model
    bow = xy[np.argmax(xy @ np.array([math.sin(math.radians(30)), math.cos(math.radians(30))]))]
    np.testing.assert_allclose(bow, [0.5 * m.lpp * math.sin(math.radians(30)), 0.5 * m.lpp * math.cos(math.radians(30))],
                               atol=1e-9)
    np.testing.assert_allclose(np.ravel(gear.view.gear.get_data()), [0.0, 0.0], atol=1e-9)
    assert ship.title.get_text() == "e +20.0 m" and gear.title.get_text() == "e +3.0 m"
    assert "ship, track up" in [t.get_text() for t in ship.view.ax.texts]
    ax = gear.view.ax
    px_per_m = ax.transData.transform((1.0, 0.0))[0] - ax.transData.transform((0.0, 0.0))[0]
    map_px_per_m = r.ax.transData.transform((1.0, 0.0))[0] - r.ax.transData.transform((0.0, 0.0))[0]
    assert 3.0 * px_per_m >= 5.0 and 3.0 * map_px_per_m < 1.0
    row, centre = pixel_of(ax, frame, 0.0, 15.0)  # a row 15 m ahead of the gear, clear of its marker
    cols = [c for c in range(centre - 20, centre + 21) if colour_near(frame, (row, c), TRACK["color"], radius=0)]
    assert cols and abs(np.mean(cols) - pixel_of(ax, frame, -3.0, 15.0)[1]) <= 1.0 and centre - max(cols) >= 5
    for zoom in (ship, gear):
        (bar,) = [line for line in zoom.view.ax.lines if not line.get_animated()]
        assert np.ptp(bar.get_xdata()) == pytest.approx(zoom.scale_m) and zoom.scale_m in (10.0, 20.0, 50.0)
        assert f"{zoom.scale_m:g} m" in [t.get_text() for t in zoom.view.ax.texts]


def test_weather_arrows_agree_with_the_configs_from_directions():
    """Wind from 330, waves from 0, current from 90 deg (reset options, the configs' "from" convention): each arrow
    points where that weather goes (150, 180, 270 deg), its filled head is at that end in the frame's pixels, and its
    label says where the weather comes from."""
    env = TrackKeepingEnv(config="trackkeeping_bf9", render_mode="rgb_array")
    env.reset(seed=3, options={"weather": {"wind_from_deg": 330, "wave_from_deg": 0, "current_from_deg": 90}})
    frame = env.render()
    r = env._renderer
    for arrow, value, from_deg in zip(r.weather_arrows, r.weather_values, (330, 0, 90)):
        tail, head = vector(arrow)
        towards = math.radians(from_deg + 180)
        np.testing.assert_allclose(unit(head - tail), [math.sin(towards), math.cos(towards)], atol=1e-6)  # (east, north)
        assert value.get_text().endswith(f" from {from_deg:03d}°")
        # in the frame: the arrow's pixels (its colour, on the line from tail to head) off the shaft's centre line are
        # at the head's end, where the filled triangle is wider than the shaft
        (t_row, t_col), (h_row, h_col) = pixel_of(r.ax, frame, *tail), pixel_of(r.ax, frame, *head)
        axis = np.array([h_col - t_col, t_row - h_row], dtype=float)  # tail -> head, pixels (right, up)
        half = 0.5 * np.linalg.norm(axis)
        axis /= 2 * half
        rows, cols = np.nonzero(np.abs(frame.astype(float) - rgb255(arrow.get_facecolor()[:3])).max(axis=-1) <= 40)
        offset = np.column_stack([cols - 0.5 * (t_col + h_col), 0.5 * (t_row + h_row) - rows])
        along, across = offset @ axis, offset @ np.array([-axis[1], axis[0]])
        on_arrow = (np.abs(along) <= half + 2) & (np.abs(across) <= 4)
        wide = on_arrow & (np.abs(across) >= 1.5)
        assert on_arrow.sum() >= 10 and (wide & (along > 0)).sum() > 2 * (wide & (along < 0)).sum()


def test_an_overlay_is_drawn_while_set_and_cleared_on_reset(still):
    """set_overlay draws the path in the map (and the zooms) with its name in the map's corner; a later call replaces
    it; reset clears it (artists hidden, no pixels of its colour)."""
    from envs.render import OVERLAY_COLOURS

    env = still
    place(env, 0, 1000.0, 0.0, 0.0, (500.0, 0.0))
    plain = env.render()
    north, east = np.linspace(1200.0, 1600.0, 9), np.full(9, 400.0)
    env.set_overlay("plan", north, east)
    frame = env.render()
    r = env._renderer
    line = r.map.overlays[0]
    assert line.get_visible() and not r.map.overlays[1].get_visible()
    np.testing.assert_allclose(line.get_xdata(), east)
    np.testing.assert_allclose(line.get_ydata(), north)
    assert r.overlay_labels[0].get_visible() and r.overlay_labels[0].get_text() == "plan"
    at = pixel_of(r.ax, frame, 400.0, 1400.0)
    assert colour_near(frame, at, OVERLAY_COLOURS[0]) and not colour_near(plain, at, OVERLAY_COLOURS[0])
    env.set_overlay("plan", [1000.0, 1100.0], [0.0, 5.0])  # replaced, in the same slot
    env.set_overlay("reference", [1000.0, 1100.0], [-5.0, -5.0])
    env.render()
    np.testing.assert_allclose(line.get_xdata(), [0.0, 5.0])
    assert [t.get_text() for t in r.overlay_labels[:2]] == ["plan", "reference"]
    np.testing.assert_allclose(r.zooms[0].view.overlays[0].get_xdata(), [0.0, 5.0])  # the ship's zoom: east = starboard
    env.reset(seed=0)
    place(env, 0, 1000.0, 0.0, 0.0, (500.0, 0.0))
    cleared = env.render()
    assert not any(o.get_visible() for o in r.map.overlays) and not any(t.get_visible() for t in r.overlay_labels)
    assert not colour_near(cleared, pixel_of(r.ax, cleared, 400.0, 1400.0), OVERLAY_COLOURS[0])


def test_overlays_refuse_bad_paths_with_the_argument_named():
    from envs.overlays import MAX_OVERLAYS

    env = TrackKeepingEnv()
    for args, match in ((("p", [0.0, 1.0], [0.0]), "same length"), (("p", [0.0, np.nan], [0.0, 1.0]), "north_m has 1 non-finite"),
                        (("p", [[0.0]], [[0.0]]), "north_m must be a non-empty 1-D"), (("", [0.0], [0.0]), "name"),
                        (("p", [0.0], "east"), "east_m")):
        with pytest.raises(ValueError, match=match):
            env.set_overlay(*args)
    with pytest.raises(ValueError, match="ship must be an index in \\[0, 1\\)"):
        env.set_overlay("p", [0.0], [0.0], ship=1)
    for k in range(MAX_OVERLAYS):
        env.set_overlay(f"p{k}", [0.0], [0.0])
    with pytest.raises(ValueError, match=f"at most {MAX_OVERLAYS} overlays"):
        env.set_overlay("one more", [0.0], [0.0])
    env.clear_overlays("p0")
    env.set_overlay("one more", [0.0], [0.0])
    assert list(env.overlays.of(0)) == ["p1", "p2", "p3", "one more"]


def test_vector_env_overlays_belong_to_one_ship_and_go_with_its_autoreset():
    from envs import TrackKeepingVectorEnv
    from envs.render import OVERLAY_COLOURS

    venv = TrackKeepingVectorEnv(2, render_mode="rgb_array", max_episode_steps=2)
    venv.reset(seed=0)
    s = venv.core.state[1]
    venv.set_overlay("plan", s[IDX["x"]] + np.linspace(100.0, 400.0, 7), s[IDX["y"]] + np.full(7, 300.0), ship=1)
    frames = venv.render()
    r = venv._renderer
    at = pixel_of(r.ax, frames[1], s[IDX["y"]] + 300.0, s[IDX["x"]] + 250.0)
    assert colour_near(frames[1], at, OVERLAY_COLOURS[0]) and not colour_near(frames[0], at, OVERLAY_COLOURS[0])
    zero = np.zeros((2, venv.core.actions.dim), np.float32)
    venv.step(zero)
    venv.render()
    _, _, _, truncated, _ = venv.step(zero)
    assert truncated.all() and list(venv.overlays.of(1)) == ["plan"]  # the episode's last frame still has it
    venv.step(zero)  # NEXT_STEP: both ships start new episodes
    assert venv.overlays.of(1) == {} and r.trails == {}


def test_warnings_users_see_are_plain_text(monkeypatch):
    """gymnasium's logger.warn wraps a message in terminal colour codes (ESC[33m ... ESC[0m), which a log file or a
    notebook shows raw; the env's own warnings are plain UserWarnings, and gymnasium's env checker on the env in both
    render modes (it makes the other mode from the spec too) raises none of its own."""
    import warnings

    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import envs.render as render

    monkeypatch.setattr(render, "_display_available", lambda: False)  # headless, whatever the machine
    for mode in ("human", "rgb_array"):
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            check_env(gym.make("trawlgym/TrackKeeping-v0", render_mode=mode).unwrapped)  # made with its spec, as users do
        messages = [str(w.message) for w in record]
        assert not [m for m in messages if "\x1b" in m]
        assert any(m.startswith("render_mode='human' needs a display") for m in messages)  # the human env's, both times
    with pytest.warns(UserWarning) as record:
        TrackKeepingEnv().render()
    assert str(record[0].message) == "render() called with render_mode None: pass render_mode='rgb_array' or 'human' to gym.make"


@pytest.mark.parametrize("ha, va", [("left", "baseline"), ("right", "center"), ("center", "bottom"), ("left", "top")])
def test_a_readout_is_drawn_where_and_as_matplotlib_draws_the_same_text(ha, va):
    """The numbers a frame redraws are stamped from cached glyphs (envs.render.Readout): the stamp of a string lands
    where matplotlib's own Text of it in the same monospace font does (ink box within a pixel), with the same ink."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.text import Text

    from envs.render import READOUT_FONT, Readout

    def ink(cls) -> np.ndarray:
        fig = Figure(figsize=(3, 1), dpi=100)
        canvas = FigureCanvasAgg(fig)
        text = cls(0.5, 0.5, "e -12.7 m from 330°", fontsize=8, family=READOUT_FONT, color="tab:green", ha=ha, va=va,
                   transform=fig.transFigure)
        fig.add_artist(text)
        canvas.draw()
        return 255.0 - np.asarray(canvas.buffer_rgba())[:, :, :3].astype(float).min(axis=-1)

    ours, theirs = ink(Readout), ink(Text)
    boxes = []
    for image in (ours, theirs):
        rows, cols = np.nonzero(image > 60)
        boxes.append([rows.min(), rows.max(), cols.min(), cols.max()])
    np.testing.assert_allclose(boxes[0], boxes[1], atol=1)
    assert ours.sum() == pytest.approx(theirs.sum(), rel=0.1)
