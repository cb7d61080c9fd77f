"""The quasi-static gear (ship.trawl.QuasiStaticGear): the towed gear without its inertia, the MPC's prediction form
of a warp that slackens (issue 18 item 4).

Hand numbers (trawler.yaml; tests/test_trawl.py's header): pull P = 392.266 kN at V_ref = 1.5433 m/s, drag
P (|w| / V_ref)^2; warp k_w = 140 kN/m, sag constant a = 1.4630e10 N^2 m; gear m + m_a = 55 t.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ship.model import ModelOptions, load_model
from ship.trawl import QuasiStaticGear, TowedGear
from ship.xp import numpy_ops as xp

from .test_trawl import GEAR_INERTIA, K_W, PULL, SAG, V_REF, hand_tension
from .test_trawl_values import CURRENT, X_TOW, on_ship_by_hand, ship_with_gear

WARP = 500.0


@pytest.fixture(scope="module")
def gears() -> dict:
    """The trawler's trawl in each form (ModelOptions.trawl_model)."""
    return {name: load_model("trawler", ModelOptions(trawl_model=name)).trawl
            for name in ("towed_gear", "quasi_static_gear", "taut")}


def _environment(pull: float = PULL, current: tuple = CURRENT) -> dict:
    return {"pull": np.array([pull]), "current_north": np.array([current[0]]), "current_east": np.array([current[1]])}


def _straight_ship(distance: float, u: float) -> dict:
    """A ship at the origin heading north at ``u`` m/s, its gear ``distance`` m astern of the towing point."""
    one = np.ones(1)
    return {"x": 0 * one, "y": 0 * one, "psi": 0 * one, "u": u * one, "v": 0 * one, "r": 0 * one,
            "gear_x": (X_TOW - distance) * one, "gear_y": 0 * one}


@pytest.mark.parametrize("distance", [WARP + 2.0, WARP - 100.0, WARP + 6.0])
def test_gear_moves_at_the_speed_whose_drag_is_the_warps_tension(gears, distance):
    """Drag balance of a massless gear: P (|w| / V_ref)^2 = T(d - L) with w along the warp towards the towing point,
    so the gear's ground velocity is current - V_ref sqrt(T / P) e. T by hand (brentq on the catenary); 100 m short
    of the warp the catenary pulls 12.09 kN and the gear creeps at 0.271 m/s (ship/trawl.py's docstring). The loads on
    the ship are the tension along e at the towing point, as for the towed gear."""
    gear = gears["quasi_static_gear"]
    assert isinstance(gear, QuasiStaticGear) and gear.states == ("gear_x", "gear_y")
    bearing = math.radians(200.0)  # the gear astern and to port of a ship heading 030
    ex, ey = math.cos(bearing), math.sin(bearing)
    loads = gear.loads(xp, ship_with_gear(distance * ex, distance * ey), _environment())
    tension = hand_tension(distance - WARP)
    speed = V_REF * math.sqrt(tension / PULL)
    if distance == WARP - 100.0:
        assert tension == pytest.approx(12.09e3, rel=1e-3) and speed == pytest.approx(0.271, abs=1e-3)
    np.testing.assert_allclose(loads.tension, [tension], rtol=1e-9)
    np.testing.assert_allclose(loads.rates["gear_x"], [CURRENT[0] - speed * ex], rtol=1e-9)
    np.testing.assert_allclose(loads.rates["gear_y"], [CURRENT[1] - speed * ey], rtol=1e-9)
    np.testing.assert_allclose(np.ravel(loads.forces), on_ship_by_hand(tension, ex, ey), rtol=1e-9)


def test_no_trawl_out_gives_no_load_and_a_bounded_gear_speed(gears):
    """pull 0: no force on the ship; the gear moves with the drag coefficient of PULL_FLOOR_N (10 kN), finite."""
    gear = gears["quasi_static_gear"]
    loads = gear.loads(xp, ship_with_gear(-WARP, 0.0), _environment(0.0))
    assert np.ravel(loads.forces).tolist() == [0.0, 0.0, 0.0] and float(loads.tension[0]) == 0.0
    speed = math.hypot(loads.rates["gear_x"][0] - CURRENT[0], loads.rates["gear_y"][0] - CURRENT[1])
    assert speed == pytest.approx(V_REF * math.sqrt(hand_tension(0.0) / 1e4), rel=1e-9)


def test_steady_tow_is_the_towed_gears(gears):
    """The steady tow at 3 kn: the towed gear's distance L + s(P) = 502.707 m (test_trawl's header), at which the
    massless gear moves with the ship through the water (|w| = V_ref, along the warp)."""
    gear = gears["quasi_static_gear"]
    distance = float(gear.initial_distance(np.array([V_REF]), np.array([PULL]))[0])
    assert distance == pytest.approx(502.707, abs=1e-3)
    assert distance == float(gears["towed_gear"].initial_distance(np.array([V_REF]), np.array([PULL]))[0])
    loads = gear.loads(xp, _straight_ship(distance, V_REF), _environment(current=(0.0, 0.0)))
    assert float(loads.rates["gear_x"][0]) == pytest.approx(V_REF, rel=1e-9)
    assert float(loads.rates["gear_y"][0]) == pytest.approx(0.0, abs=1e-12)


def test_its_one_mode_is_the_towed_gears_slow_mode(gears):
    """Linearised along the warp at the steady tow, the massless gear relaxes at -dT/ds / c, c = dD/d|w| = 2 P / V_ref
    (508.4 kN s/m), dT/ds = 131.1 kN/m: -0.258 1/s. The towed gear's pair solves M z^2 + c z + dT/ds = 0 (M = 55 t):
    -0.265 and -8.98 1/s. The massless mode is the slow one within 3 % (the singular perturbation's O(M dT/ds / c^2))."""
    gear = gears["quasi_static_gear"]
    stiffness = 1.0 / (1.0 / K_W + 2.0 * SAG / PULL**3)
    damping = 2.0 * PULL / V_REF
    hand = -stiffness / damping
    assert hand == pytest.approx(-0.258, abs=1e-3)

    def rate(distance: float) -> float:  # the gear's rate along x, the ship still in still water
        return float(gear.loads(xp, _straight_ship(distance, 0.0), _environment(current=(0.0, 0.0))).rates["gear_x"][0])

    distance, h = WARP + gear.stretch(PULL), 1e-4
    # the distance shrinks as the gear moves to +x: d(distance)/dt = -rate; its derivative in the distance is the mode
    mode = -(rate(distance + h) - rate(distance - h)) / (2.0 * h)
    assert mode == pytest.approx(hand, rel=1e-6)
    slow = (-damping + math.sqrt(damping**2 - 4.0 * GEAR_INERTIA * stiffness)) / (2.0 * GEAR_INERTIA)
    assert slow == pytest.approx(-0.265, abs=1e-3) and mode == pytest.approx(slow, rel=0.03)


def _ship_motion(t: float) -> tuple[float, float]:
    """(u m/s, r rad/s) of a prescribed manoeuvre: 3 kn ahead; from 100 s slowing to 1 m/s astern in 60 s, astern
    until 220 s (the warp hangs), ahead again to 3 kn by 280 s (it comes taut), turning 0.5 deg/s from 250 to 400 s."""
    if t < 100.0:
        u = V_REF
    elif t < 160.0:
        u = V_REF - (V_REF + 1.0) * (t - 100.0) / 60.0
    elif t < 220.0:
        u = -1.0
    else:
        u = min(V_REF, -1.0 + (V_REF + 1.0) * (t - 220.0) / 60.0)
    return u, (math.radians(0.5) if 250.0 < t < 400.0 else 0.0)


def _gear_track(trawl, duration: float = 450.0) -> np.ndarray:
    """Ship (x, y, psi) and gear states over ``duration`` s of the prescribed manoeuvre in a 0.36 m/s current,
    integrated by scipy (LSODA, 1e-9) from the steady tow; rows (x, y, psi, gear_x, gear_y, ...), 901 columns."""
    env = _environment()
    names = trawl.states

    def rhs(t, y):
        u, r = _ship_motion(t)
        s = {"x": y[0:1], "y": y[1:2], "psi": y[2:3], "u": np.array([u]), "v": np.zeros(1), "r": np.array([r])}
        s.update({n: y[3 + i:4 + i] for i, n in enumerate(names)})
        rates = trawl.loads(xp, s, env).rates
        return [u * math.cos(y[2]), u * math.sin(y[2]), r] + [float(rates[n][0]) for n in names]

    y0 = [0.0, 0.0, 0.0, X_TOW - WARP - 2.707, 0.0] + ([V_REF, 0.0] if len(names) == 4 else [])
    t = np.linspace(0.0, duration, 901)
    return solve_ivp(rhs, (0.0, duration), y0, method="LSODA", rtol=1e-9, atol=1e-9, t_eval=t, max_step=0.5).y


def test_it_is_the_towed_gears_limit_of_no_inertia_through_a_slack_warp(gears):
    """Through a manoeuvre that takes the ship astern towards its gear (the warp hangs: 356 m from the towing point
    on the 500 m warp) and ahead into a turn, the quasi-static gear stays within 0.3 m of the towed gear, and its
    distance from a towed gear of a tenth of the inertia is a tenth of that (the error of dropping the inertia is
    O(M): ratio 10.1). The taut warp keeps its gear L from the towing point, so it is at least L + s - 356 m = 147 m
    off the towed gear there."""
    full = gears["towed_gear"]
    assert isinstance(full, TowedGear)
    light = dataclasses.replace(full, gear_mass=full.gear_mass / 10.0, added_mass=full.added_mass / 10.0)
    towed, lighter, quasi, taut = (_gear_track(t) for t in (full, light, gears["quasi_static_gear"], gears["taut"]))

    def gap(a, b):
        return float(np.hypot(a[3] - b[3], a[4] - b[4]).max())

    c, s = np.cos(towed[2]), np.sin(towed[2])
    hanging = np.hypot(towed[3] - towed[0] - X_TOW * c, towed[4] - towed[1] - X_TOW * s).min()
    assert hanging < WARP - 100.0  # the warp did hang
    assert gap(towed, quasi) < 0.3
    assert 7.0 < gap(towed, quasi) / gap(lighter, quasi) < 14.0
    assert gap(towed, taut) > WARP + full.stretch(PULL) - hanging - 1.0
