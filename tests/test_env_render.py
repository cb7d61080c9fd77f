"""What a rendered frame shows, artist by artist, on a hand-made state against hand calculations: the ship where it
is and heading where it heads, the warp from the towing point to the gear, the weather arrows pointing where the
weather goes, the panel's bars at the rudder angle, rpm and torque ratio, the thruster arrow along its azimuth, and
the fixed view around the track. (The look, colours and fonts, is envs/render.py's module constants.)"""
from __future__ import annotations

import math

import numpy as np
import pytest

from envs import TrackKeepingEnv
from envs.kernel import OUT_IDX
from envs.render import Renderer, ship_outline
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


def test_weather_arrows_point_where_the_weather_goes(drawn):
    r, _, _ = drawn
    for arrow, towards in zip(r.weather_arrows, (45.0 + 180.0, 60.0 + 180.0)):  # wind, waves: from -> towards
        tail, head = vector(arrow)
        t = math.radians(towards)
        np.testing.assert_allclose(unit(head - tail), [math.sin(t), math.cos(t)], atol=1e-9)  # (east, north)
        np.testing.assert_allclose(0.5 * (tail + head), r.weather_at[r.weather_arrows.index(arrow)], atol=1e-9)
        assert np.linalg.norm(head - tail) == pytest.approx(2 * 0.05 * r.view[2])
    tail, head = vector(r.weather_arrows[2])
    np.testing.assert_allclose(unit(head - tail), [0.8, 0.6], atol=1e-9)  # current setting 0.4 east, 0.3 north
    assert [t.get_text() for t in r.weather_values] == ["20.0", "3.0", "0.50"]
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
    assert [t.get_text() for t in r.weather_values] == ["1.0", "0.00", "0.50"]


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
