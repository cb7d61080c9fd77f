"""The trawl's drag law, the paper's constant pull and the towed gear's construction, by hand (issue 12 item 7).

These pin, by value, the parts of ship/trawl.py that the mutation run (``--target trawl``) found unpinned by
the simulating trawl tests (tests/test_trawl.py): the gear's drag pull (|w| / V_ref)^k for the exponents the
code writes out (0, 1, 2) and the general one, the paper's constant pull along -x body (paper 004 section
2.1), the towed gear's refusals of a massless gear or a drag that vanishes, and the drag relaxation rate
its docstring quotes (9 1/s at 3 kn for the trawler); then, for the survivors of the next run (issue 12 item 7,
tests/mutation_equivalents.md lists the equivalent rest): the loads of the taut and the towed form on a ship
turning in a current with the warp off the centreline, the inertia floor for a cubic drag, the tension solver on
other warps and in other units, the gear's initial placement and velocity, and the configuration message.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from scipy.optimize import brentq

from ship.layout import ENV_IDX, ENVIRONMENT, IDX, STATE
from ship.trawl import ConstantPullTrawl, TautTrawl, TowedGear, Trawl
from ship.units import knots_to_ms
from ship.xp import numpy_ops as xp

PULL = 40.0 * 9.80665e3  # N, 40 t (paper 004)
V_REF = knots_to_ms(3.0)  # m/s
X_TOW, WARP = -39.3, 500.0  # m: the trawler's towing point (-L/2, L = 78.6 m) and warp out (trawler.yaml)
EA, W_C = 70e6, 53.0  # N, N/m: the warps' axial stiffness and weight in water (trawler.yaml)
K_W, SAG = EA / WARP, W_C**2 * WARP**3 / 24.0  # 140 kN/m and 1.4630e10 N^2 m (ship/trawl.py docstring)


@pytest.mark.parametrize("k", [0.0, 1.0, 1.5, 2.0, 3.0])
def test_gear_drag_law(k):
    """D(|w|) = pull (|w| / V_ref)^k; D / |w| = pull |w|^(k-1) / V_ref^k; at V_ref the drag is the pull. At rest in
    the water the drag is 0, but for k = 0 (a constant drag) it is the pull (0^0 = 1). k = 3 is the config's top."""
    trawl = Trawl(x_tow=-39.3, warp_length=500.0, reference_speed=V_REF, speed_exponent=k)
    speeds = np.array([0.5, V_REF, 2.5])
    want = PULL * (speeds / V_REF) ** k
    np.testing.assert_allclose(trawl.steady_pull(speeds, PULL), want, rtol=1e-12)
    assert float(trawl.steady_pull(np.array(0.0), PULL)) == (PULL if k == 0.0 else 0.0)
    np.testing.assert_allclose(trawl._drag_per_speed(speeds, PULL), want / speeds, rtol=1e-12)
    assert float(trawl.steady_pull(np.array(V_REF), PULL)) == pytest.approx(PULL, rel=1e-12)


def test_constant_pull_is_along_minus_x_whatever_the_ship_does():
    """The paper's form: X = -pull, Y = N = 0 for any motion; the tension is the pull; no gear states; the steady
    tow pulls the pull at any speed."""
    trawl = ConstantPullTrawl(x_tow=-39.3, warp_length=500.0, reference_speed=V_REF, speed_exponent=2.0)
    s = {"u": np.array([1.5, -0.5, 0.0]), "v": np.array([0.3, -1.0, 0.0]), "r": np.array([0.01, -0.02, 0.0]),
         "psi": np.array([0.0, 2.0, -1.0]), "x": np.zeros(3), "y": np.zeros(3)}
    loads = trawl.loads(xp, s, {"pull": np.array([PULL, PULL, 0.0])})
    X, Y, N = loads.forces
    np.testing.assert_array_equal(X, [-PULL, -PULL, 0.0])
    np.testing.assert_array_equal(Y, np.zeros(3))
    np.testing.assert_array_equal(N, np.zeros(3))
    np.testing.assert_array_equal(loads.tension, [PULL, PULL, 0.0])
    assert loads.rates == {} and trawl.states == ()
    np.testing.assert_array_equal(trawl.steady_pull(np.array([0.0, 3.0]), PULL), [PULL, PULL])


def test_towed_gear_of_the_trawler(trawler):
    """The trawler's gear: 30 t in air plus 25 t added (configs/vessels/trawler.yaml); its drag relaxation rate
    lambda = k pull |w|^(k-1) / V_ref^k / (m + m_a) = 2 * 392.3 kN / 1.5433 m/s / 55 t = 9.24 1/s at 3 kn."""
    gear = trawler.trawl
    assert isinstance(gear, TowedGear)
    assert gear.inertia == pytest.approx(55e3, rel=1e-12)
    assert gear.x_tow == pytest.approx(-0.5 * 78.6, rel=1e-12) and gear.reference_speed == pytest.approx(V_REF)
    rate = gear.drag_relaxation_rate(V_REF, PULL)
    assert rate == pytest.approx(2.0 * PULL / V_REF / 55e3, rel=1e-12)
    assert rate == pytest.approx(9.24, abs=0.01)
    # below the speed floor (1e-3 m/s) the drag is divided by the floor, not by the speed: finite, 0 at rest
    assert gear.drag_relaxation_rate(0.0, PULL) == 0.0
    assert gear.drag_relaxation_rate(1e-4, PULL) == pytest.approx(2.0 * PULL * (1e-4 / V_REF) ** 2 / 1e-3 / 55e3, rel=1e-12)


GEAR_MESSAGE = (r"^towed_gear needs a positive gear mass, warp stiffness and warp weight and a non-negative "
                r"added mass$")


@pytest.mark.parametrize("change, message", [
    (dict(gear_mass=0.0), GEAR_MESSAGE),
    (dict(added_mass=-1.0), GEAR_MESSAGE),
    (dict(warp_stiffness=0.0), GEAR_MESSAGE),
    (dict(sag_constant=0.0), GEAR_MESSAGE),
    (dict(speed_exponent=0.5), r"^towed_gear needs a drag speed exponent >= 1 \(a drag that vanishes with the "
                               r"gear's speed\), got 0.5$"),
])
def test_towed_gear_refuses_a_gear_that_cannot_be_towed(trawler, change, message):
    import dataclasses

    with pytest.raises(ValueError, match=message):
        dataclasses.replace(trawler.trawl, **change)
    # the limits themselves are accepted: any positive mass, stiffness and weight, no added mass, a linear drag
    small = dataclasses.replace(trawler.trawl, gear_mass=0.5, added_mass=0.0, warp_stiffness=0.5, sag_constant=0.5,
                                speed_exponent=1.0)
    assert math.isfinite(small.inertia) and small.inertia == 0.5


# ------------------------------------------------------------------------------- loads on a turning ship in a current
PSI = math.radians(30.0)  # the ship of the load tests: heading 030, at (100, -50) m
SHIP = {"x": np.array([100.0]), "y": np.array([-50.0]), "psi": np.array([PSI]),
        "u": np.array([1.6]), "v": np.array([0.2]), "r": np.array([0.01])}
CURRENT = (0.3, -0.2)  # m/s north, east


def ship_with_gear(offset_n: float, offset_e: float, **gear) -> dict:
    """SHIP with the gear at the towing point + (offset_n, offset_e) (m); the towing point computed by hand:
    (x + x_tow cos psi, y + x_tow sin psi) = (100 - 34.035, -50 - 19.650) m."""
    s = {k: v.copy() for k, v in SHIP.items()}
    s["gear_x"] = np.array([100.0 + X_TOW * math.cos(PSI) + offset_n])
    s["gear_y"] = np.array([-50.0 + X_TOW * math.sin(PSI) + offset_e])
    s.update({k: np.array([v]) for k, v in gear.items()})
    return s


def on_ship_by_hand(tension: float, ex: float, ey: float) -> tuple[float, float, float]:
    """Body loads of a tension T along the earth unit vector e at the towing point: X = T e.x_body,
    Y = T e.y_body with x_body = (cos psi, sin psi), y_body = (-sin psi, cos psi); N = x_tow Y."""
    c, s = math.cos(PSI), math.sin(PSI)
    Y = tension * (-ex * s + ey * c)
    return tension * (ex * c + ey * s), Y, X_TOW * Y


def test_taut_trawl_loads_on_a_turning_ship_in_a_current():
    """The taut form (the MPC's), by hand. Gear 300 m south and 400 m west of the towing point: d = 500 m,
    e = (-0.6, -0.8). The towing point's sway v + x_tow r = 0.2 - 0.393 = -0.193 m/s, so its ground velocity is
    (u cos - v_b sin, u sin + v_b cos) = (1.4821, 0.6329) m/s, (1.1821, 0.8329) through the 0.3 N / 0.2 W current;
    along the warp -1.3756 m/s: T = P (1.3756 / 1.5433)^2 = 311.6 kN, X = T (e . x_b) = -286.6 kN,
    Y = T (e . y_b) = -122.4 kN, N = x_tow Y = +4.81 MN m. The gear moves with the current plus the along-warp
    speed along e. A 1 N trawl still tows (only a pull of 0 means no trawl out)."""
    trawl = TautTrawl(x_tow=X_TOW, warp_length=WARP, reference_speed=V_REF, speed_exponent=2.0)
    s = ship_with_gear(-300.0, -400.0)
    ex, ey = -0.6, -0.8
    v_b = 0.2 + X_TOW * 0.01
    vn = 1.6 * math.cos(PSI) - v_b * math.sin(PSI) - CURRENT[0]
    ve = 1.6 * math.sin(PSI) + v_b * math.cos(PSI) - CURRENT[1]
    along = vn * ex + ve * ey
    assert along == pytest.approx(-1.37557, abs=1e-5)
    for pull in (PULL, 1.0):
        env = {"current_north": np.array([CURRENT[0]]), "current_east": np.array([CURRENT[1]]), "pull": np.array([pull])}
        loads = trawl.loads(xp, s, env)
        tension = pull * (along / V_REF) ** 2
        np.testing.assert_allclose(loads.tension, [tension], rtol=1e-12)
        np.testing.assert_allclose(np.ravel(loads.forces), on_ship_by_hand(tension, ex, ey), rtol=1e-12)
        np.testing.assert_allclose([loads.rates["gear_x"][0], loads.rates["gear_y"][0]],
                                   [CURRENT[0] + along * ex, CURRENT[1] + along * ey], rtol=1e-12)
    assert np.ravel(trawl.loads(xp, s, {**env, "pull": np.array([PULL])}).forces) == pytest.approx([-286.57e3, -122.41e3, 4.8108e6],
                                                                                                 rel=1e-4)


def towed_gear(k: float) -> TowedGear:
    """The trawler's gear (30 t + 25 t on the 500 m warp, trawler.yaml) with a drag exponent k."""
    return TowedGear(x_tow=X_TOW, warp_length=WARP, reference_speed=V_REF, speed_exponent=k, gear_mass=30e3,
                     added_mass=25e3, warp_stiffness=K_W, sag_constant=SAG)


def test_towed_gear_loads_and_inertia_floor_by_hand():
    """The towed gear with a cubic drag (k = 3), by hand. Gear 400 m south, 300 m west of the towing point: d = 500 m
    exactly, the warp at zero stretch, so T^3 / k_w = a: T = (a k_w)^(1/3) = 127.0 kN along e = (-0.8, -0.6). The
    gear moves at V_ref = 1.5433 m/s through the water along (0.8, 0.6), |w| = sqrt(V_ref^2 + 1e-3^2) (the speed
    floor): D / |w| = P |w|^2 / V_ref^3 = 254.2 kN s/m. Its drag relaxation rate k D / |w| / (m + m_a) = 13.9 1/s
    leaves RK4's stable region at a 0.25 s substep, so the velocity equation's inertia is raised to
    dt (k / 2) D / |w| = 95.3 t (the docstring's dt lambda <= 2); without a substep it is the gear's 55 t."""
    gear = towed_gear(3.0)
    w_n, w_e = 0.8 * V_REF, 0.6 * V_REF
    s = ship_with_gear(-400.0, -300.0, gear_vx=CURRENT[0] + w_n, gear_vy=CURRENT[1] + w_e)
    env = {"current_north": np.array([CURRENT[0]]), "current_east": np.array([CURRENT[1]]), "pull": np.array([PULL])}
    tension = (SAG * K_W) ** (1.0 / 3.0)
    assert tension == pytest.approx(127.0e3, rel=1e-3)
    speed = math.sqrt(V_REF**2 + 1e-6)
    per_speed = PULL * speed**2 / V_REF**3
    floor = 0.25 * 1.5 * per_speed
    assert per_speed == pytest.approx(254.17e3, rel=1e-4) and floor == pytest.approx(95.31e3, rel=1e-4)
    ex, ey = -0.8, -0.6
    for substep, inertia in ((None, 55e3), (0.25, floor), (0.05, 55e3)):  # 0.05 s: dt lambda = 0.69, no floor
        loads = gear.loads(xp, s, env, substep)
        np.testing.assert_allclose(loads.tension, [tension], rtol=1e-11)
        np.testing.assert_allclose(np.ravel(loads.forces), on_ship_by_hand(tension, ex, ey), rtol=1e-11)
        np.testing.assert_allclose([loads.rates[k][0] for k in ("gear_x", "gear_y")], [s["gear_vx"][0], s["gear_vy"][0]],
                                   rtol=1e-15)
        np.testing.assert_allclose([loads.rates["gear_vx"][0], loads.rates["gear_vy"][0]],
                                   [(-tension * ex - per_speed * w_n) / inertia, (-tension * ey - per_speed * w_e) / inertia],
                                   rtol=1e-11)


def catenary_root(k_w: float, a: float, stretch: float) -> float:
    """The elastic catenary's tension (N) at ``stretch`` (m): the root of T^3 / k_w - s T^2 - a, bracketed."""
    return brentq(lambda t: t**3 / k_w - stretch * t * t - a, 1e-12, k_w * max(stretch, 0.0) + (a * k_w) ** (1 / 3) + 1.0,
                  xtol=1e-300, rtol=1e-15)


@pytest.mark.parametrize("length", [200.0, 100.0])
def test_warp_tension_on_a_shorter_warp(length):
    """The trawler's wire with 200 m or 100 m out (shooting, hauling, shallow water): k_w = EA / L, a = w_c^2 L^3 / 24;
    its natural stretch scale (a / k_w^2)^(1/3) is 0.20 / 0.06 m (0.91 m at 500 m), so the solver's start must hold
    for stretches of centimetres: the tension is the catenary's root to 1e-10 from 1 um to 1 km short, to 300 m long."""
    gear = dataclasses.replace(towed_gear(2.0), warp_length=length, warp_stiffness=EA / length,
                               sag_constant=W_C**2 * length**3 / 24.0)
    stretches = np.concatenate([-np.logspace(-6, 3, 60), [0.0], np.logspace(-6, 2.5, 60)])
    want = [catenary_root(gear.warp_stiffness, gear.sag_constant, s) for s in stretches]
    np.testing.assert_allclose(gear.tension(xp, stretches), want, rtol=1e-10)


def test_warp_tension_is_unit_free():
    """The tension solver is dimensionally consistent: the trawler's warp in kN and m (k_w = 140 kN/m,
    a = 1.4630e4 kN^2 m) gives the tensions in kN, 1/1000 of the tensions in N, for any stretch."""
    gear = towed_gear(2.0)
    in_kn = dataclasses.replace(gear, warp_stiffness=K_W / 1e3, sag_constant=SAG / 1e6)
    stretches = np.concatenate([-np.logspace(-6, 3, 40), [0.0], np.logspace(-6, 2.5, 40)])
    np.testing.assert_allclose(in_kn.tension(xp, stretches), gear.tension(xp, stretches) / 1e3, rtol=1e-10)
    np.testing.assert_allclose(in_kn.tension(xp, stretches), [catenary_root(K_W / 1e3, SAG / 1e6, s) for s in stretches],
                               rtol=1e-10)


# ------------------------------------------------------------------------------- the gear's initial placement
def three_ships():
    """Numpy rows for initial_gear: (1) SHIP in CURRENT; (2) heading -60 deg, u = 0.5, v = -0.3 m/s in a 0.1 N /
    0.2 E current, under 1 m/s through the water and off its heading; (3) heading 2 rad drifting with a current
    equal to its ground velocity, at rest in the water (so the gear lies along the heading)."""
    state, env = np.zeros((3, len(STATE))), np.zeros((3, len(ENVIRONMENT)))
    for row, (x, y, psi, u, v, cn, ce) in enumerate([(100.0, -50.0, PSI, 1.6, 0.2, *CURRENT),
                                                     (-20.0, 30.0, math.radians(-60.0), 0.5, -0.3, 0.1, 0.2),
                                                     (0.0, 0.0, 2.0, 0.4, 0.1, None, None)]):
        if cn is None:  # the ground velocity, by the same expression as below: through the water exactly 0
            cn, ce = u * np.cos(psi) - v * np.sin(psi), u * np.sin(psi) + v * np.cos(psi)
        state[row, [IDX["x"], IDX["y"], IDX["psi"], IDX["u"], IDX["v"]]] = x, y, psi, u, v
        env[row, [ENV_IDX["current_north"], ENV_IDX["current_east"], ENV_IDX["pull"]]] = cn, ce, PULL
    return state, env


def placement_by_hand(state, env, distance):
    """Gear = towing point - d (unit velocity through the water; the heading at rest in it), d = distance(speed)."""
    out = []
    for row in range(len(state)):
        x, y, psi, u, v = (state[row, IDX[k]] for k in ("x", "y", "psi", "u", "v"))
        vn = u * math.cos(psi) - v * math.sin(psi) - env[row, ENV_IDX["current_north"]]
        ve = u * math.sin(psi) + v * math.cos(psi) - env[row, ENV_IDX["current_east"]]
        speed = math.hypot(vn, ve)
        ahead = (vn / speed, ve / speed) if speed > 0 else (math.cos(psi), math.sin(psi))
        d = distance(speed)
        out.append((x + X_TOW * math.cos(psi) - d * ahead[0], y + X_TOW * math.sin(psi) - d * ahead[1], speed))
    return np.array(out)


def test_initial_gear_lies_astern_along_the_velocity_through_the_water():
    """Both gear forms start in the steady tow: the gear is astern of the towing point along the towing point's
    velocity through the water (the heading when at rest in it), at the warp's length (taut) or at the length plus
    the stretch s = T / k_w - a / T^2 at the steady pull T = P (speed / V_ref)^2 (towed gear), moving with the ship
    over the ground: (u cos psi - v sin psi, u sin psi + v cos psi). Ship 1: (0.9856, 1.1732) m/s through the water,
    1.5323 m/s."""
    taut = TautTrawl(x_tow=X_TOW, warp_length=WARP, reference_speed=V_REF, speed_exponent=2.0)
    state, env = three_ships()
    taut.initial_gear(state, env, IDX, ENV_IDX)
    want = placement_by_hand(state, env, lambda speed: WARP)
    assert want[0, 2] == pytest.approx(1.5323, abs=1e-4) and 0.5 < want[1, 2] < 1.0 and want[2, 2] == 0.0
    np.testing.assert_allclose(state[:, [IDX["gear_x"], IDX["gear_y"]]], want[:, :2], rtol=1e-12)
    distance = taut.initial_distance(np.array([0.0, 1.0, 2.0]), np.full(3, PULL))
    assert distance.shape == (3,) and distance.tolist() == [WARP] * 3  # one per ship

    def towed_distance(speed):
        tension = PULL * (speed / V_REF) ** 2
        return WARP + (tension / K_W - SAG / tension**2 if speed > 0 else 0.0)

    gear = towed_gear(2.0)
    state, env = three_ships()
    gear.initial_gear(state, env, IDX, ENV_IDX)
    want = placement_by_hand(state, env, towed_distance)
    assert 499.0 < towed_distance(want[1, 2]) < WARP < towed_distance(want[0, 2]) < 503.0  # 0.79 m/s sags, 1.53 stretches
    np.testing.assert_allclose(state[:, [IDX["gear_x"], IDX["gear_y"]]], want[:, :2], rtol=1e-12)
    psi, u, v = state[:, IDX["psi"]], state[:, IDX["u"]], state[:, IDX["v"]]
    np.testing.assert_allclose(state[:, IDX["gear_vx"]], [a * math.cos(p) - b * math.sin(p) for p, a, b in zip(psi, u, v)],
                               rtol=1e-12)
    np.testing.assert_allclose(state[:, IDX["gear_vy"]], [a * math.sin(p) + b * math.cos(p) for p, a, b in zip(psi, u, v)],
                               rtol=1e-12)


def test_slow_start_puts_the_gear_under_the_towing_point():
    """Below the warp's pull with the gear right under the towing point, T(-L) = 5.41 kN (T^3 / k_w + L T^2 = a:
    about sqrt(a / L) = 5.409 kN), no distance gives a steady tow: the sag term alone would ask for
    L + s = 500 - a / T^2 < 0 (-4.9 km at 0.1 m/s, where the drag is 1.65 kN). The gear then starts under the towing
    point (d = 0), where the loads stay finite (the direction of a zero-length warp is regularised) and the ship
    feels no pull until the gear falls astern; 1 mm/s (0.16 N) as well. With no drag at all (at rest in the water,
    or no trawl out) the gear is laid out at the warp's length."""
    gear = towed_gear(2.0)
    low = catenary_root(K_W, SAG, -WARP)
    assert low == pytest.approx(math.sqrt(SAG / WARP), rel=1e-3) and low == pytest.approx(5.41e3, rel=1e-3)
    assert PULL * (0.1 / V_REF) ** 2 == pytest.approx(1.647e3, rel=1e-3)
    speeds = np.array([0.0, 1e-3, 0.1, 0.17, 0.5, V_REF])
    np.testing.assert_array_equal(gear.initial_distance(speeds[:4], np.full(4, PULL)), [WARP, 0.0, 0.0, 0.0])
    tension = PULL * (speeds[4:] / V_REF) ** 2
    np.testing.assert_allclose(gear.initial_distance(speeds[4:], np.full(2, PULL)), WARP + tension / K_W - SAG / tension**2,
                               rtol=1e-12)
    np.testing.assert_array_equal(gear.initial_distance(speeds, np.zeros(6)), np.full(6, WARP))
    state, env = three_ships()
    state[0, IDX["u"]], state[0, IDX["v"]] = 0.1, 0.0  # 0.1 m/s through still water
    env[0, ENV_IDX["current_north"]] = env[0, ENV_IDX["current_east"]] = 0.0
    gear.initial_gear(state[:1], env[:1], IDX, ENV_IDX)
    tow = (100.0 + X_TOW * math.cos(PSI), -50.0 + X_TOW * math.sin(PSI))
    np.testing.assert_allclose(state[0, [IDX["gear_x"], IDX["gear_y"]]], tow, rtol=1e-15)
    s = {k: state[:1, IDX[k]] for k in STATE}
    loads = gear.loads(xp, s, {k: env[:1, ENV_IDX[k]] for k in ENVIRONMENT}, 0.25)
    assert np.all(np.isfinite(np.ravel(loads.forces))) and np.ravel(loads.forces).tolist() == [0.0, 0.0, 0.0]
    assert all(np.isfinite(r).all() for r in loads.rates.values())
    np.testing.assert_allclose(loads.tension, [low], rtol=1e-6)


def test_inextensible_warp_does_not_stretch():
    """The taut and the paper's warps are inextensible: no stretch at any tension, none at zero tension either."""
    for trawl in (TautTrawl(X_TOW, WARP, V_REF, 2.0), ConstantPullTrawl(X_TOW, WARP, V_REF, 2.0)):
        np.testing.assert_array_equal(trawl.stretch(np.array([0.0, 1e3, PULL])), np.zeros(3))


def test_towed_gear_config_lists_every_problem():
    """A trawl section the towed gear is asked for (ModelOptions) without two of its fields: one ConfigError listing
    both, each naming its key, separated by '; '."""
    from ship.config import ConfigError, load_vessel_config
    from ship.trawl import build_trawl

    cfg = load_vessel_config("trawler").trawl.model_copy(update={"gear_mass_t": None, "warp_weight_in_water_N_m": None})
    with pytest.raises(ConfigError, match=r"^trawl model 'towed_gear': key 'gear_mass_t' is required; key "
                                          r"'warp_weight_in_water_N_m' is required$"):
        build_trawl(cfg, 78.6)
