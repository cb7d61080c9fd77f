"""The trawl in the water (issue 9 items 1-2): the towed gear with mass on an elastic warp, and the taut form.

Hand numbers used below (trawler.yaml trawl section; ship/trawl.py):
    pull P = 40 t = 392.266 kN at V_ref = 3 kn = 1.5433 m/s through the water, drag P (|w| / V_ref)^2
    gear m + m_a = 30 t + 25 t = 55 t; warp EA = 70 MN over L = 500 m: k_w = EA / L = 140 kN/m
    warp weight in water w_c = 53 N/m: sag constant a = w_c^2 L^3 / 24 = 1.4630e10 N^2 m
    elastic catenary: stretch s = T / k_w - a / T^2; at s = 0, T = (a k_w)^(1/3) = 127.0 kN
    steady tow at 3 kn: s = 392266 / 140e3 - 1.4630e10 / 392266^2 = 2.802 - 0.095 = 2.707 m
    dT/ds = 1 / (1 / k_w + 2 a / T^3) = 131.1 kN/m at 40 t: eigenfrequency sqrt(131.1e3 / 55e3) = 1.544 rad/s
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ship import units
from ship.config import ConfigError
from ship.model import ENVIRONMENT, IDX, STATE, ModelOptions, load_model
from ship.simulator import Simulator
from ship.xp import casadi_ops, numpy_ops

from .conftest import model_from, vessel_dict

PULL = units.tonnes_force_to_n(40.0)
V_REF = units.knots_to_ms(3.0)
K_W, SAG = 70e6 / 500.0, 53.0**2 * 500.0**3 / 24.0
GEAR_INERTIA = 55e3
N88 = 88.0 / 60.0


def hand_tension(stretch: float) -> float:
    """The elastic catenary's tension (N) at ``stretch`` (m), by bracketing the root of T^3 / k - s T^2 - a."""
    return brentq(lambda t: t**3 / K_W - stretch * t * t - SAG, 1e-6, K_W * max(stretch, 0.0) + (SAG * K_W) ** (1 / 3) + 1.0,
                  xtol=1e-9, rtol=1e-14)


def columns(state, env):
    return {n: state[:, i] for i, n in enumerate(STATE)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)}


def forces(model, state, env):
    return model.forces(numpy_ops, *columns(state, env))


@pytest.fixture(scope="module")
def ideal():
    """The trawler with an ideal shaft (n = set point), so a 1D reference needs no governor."""
    model = load_model("trawler", ModelOptions(engine_mode="ideal"))
    return model, Simulator(model)


# ------------------------------------------------------------------------------------------- the warp
def test_warp_tension_is_the_elastic_catenary(trawler):
    tr = trawler.trawl
    assert tr.warp_stiffness == pytest.approx(K_W) and tr.sag_constant == pytest.approx(SAG)
    stretches = np.array([-300.0, -100.0, -20.0, -1.0, 0.0, 0.5, 2.707, 10.0, 40.0])
    got = tr.tension(numpy_ops, stretches)
    want = np.array([hand_tension(s) for s in stretches])
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert got[4] == pytest.approx(127.0e3, rel=1e-3)  # (a k_w)^(1/3)
    wide = np.concatenate([-np.logspace(-6, 3.5, 200), np.logspace(-6, 2.5, 200)])  # 1 um to 3 km short, to 300 m long
    np.testing.assert_allclose(tr.tension(numpy_ops, wide), [hand_tension(s) for s in wide], rtol=1e-10)
    assert np.all(np.diff(got) > 0)  # shorter warp, deeper sag, less pull: no switch anywhere
    assert tr.stretch(PULL) == pytest.approx(2.707, abs=1e-3)
    assert tr.eigenfrequency(PULL) == pytest.approx(1.544, abs=1e-3)


def test_gear_states_are_named_and_integrated(trawler):
    assert {"gear_x", "gear_y", "gear_vx", "gear_vy"} <= set(trawler.integrated)
    taut = load_model("trawler", ModelOptions(trawl_model="taut"))
    assert {"gear_x", "gear_y"} <= set(taut.integrated) and "gear_vx" not in taut.integrated
    paper = load_model("trawler", ModelOptions(trawl_model="constant_pull"))
    assert not {"gear_x", "gear_y", "gear_vx", "gear_vy"} & set(paper.integrated)


# ------------------------------------------------------------------------------------------- steady tow
@pytest.mark.parametrize("trawl", ["towed_gear", "quasi_static_gear", "taut"])
def test_steady_pull_at_3_kn_is_40_t(trawl):
    """88 rpm in calm water settles at 3.00 kn with the warp carrying the 40 t (paper 004 s2.3), the gear astern."""
    model = load_model("trawler", ModelOptions(trawl_model=trawl))
    sim = Simulator(model)
    s, env = model.initial_state(V_REF, N88), model.environment(1)
    cmd = np.array([[0.0, N88, 0.0, 0.0]])
    for _ in range(900):
        s = sim.control_step(s, cmd, env)
    f = forces(model, s, env)
    assert units.ms_to_knots(s[0, IDX["u"]]) == pytest.approx(3.00, abs=0.005)
    assert f["warp_tension"][0] == pytest.approx(PULL, rel=0.005)
    tx = s[0, IDX["x"]] + model.trawl.x_tow
    expected = 500.0 + (0.0 if trawl == "taut" else 2.707)
    assert tx - s[0, IDX["gear_x"]] == pytest.approx(expected, abs=0.02)
    assert abs(s[0, IDX["gear_y"]]) < 1e-6 and abs(s[0, IDX["psi"]]) < 1e-9


def test_no_trawl_out_means_no_pull(trawler):
    s = trawler.initial_state(V_REF, N88)
    f = forces(trawler, s, trawler.environment(1, pull=0.0))
    assert f["trawl"][0][0] == 0.0 and f["warp_tension"][0] == 0.0


# ------------------------------------------------------------------------------------------- item 1: in the water
def hold_heading(model, psi_deg: float, current: tuple, duration: float = 1500.0):
    """Hold heading psi at 88 rpm with a PID on the rudder in a steady uniform current; the final state."""
    sim = Simulator(model)
    psi = math.radians(psi_deg)
    env = model.environment(1, current=current)
    s = model.initial_state(V_REF, N88, psi, 1, env)
    cmd = np.array([[0.0, N88, 0.0, 0.0]])
    integral = 0.0
    for _ in range(int(duration)):
        err = s[0, IDX["psi"]] - psi
        integral += err
        cmd[0, 0] = np.clip(-2.0 * err - 40.0 * s[0, IDX["r"]] - 0.02 * integral, -0.61, 0.61)
        s = sim.control_step(s, cmd, env)
    return s, env


@pytest.mark.parametrize("trawl", ["towed_gear", "quasi_static_gear", "taut"])
def test_warp_lines_up_with_the_water_in_a_cross_current(trawl):
    """A ship making good a ground track north in a 0.75 m/s current setting west heads into it.

    Hand calculation: at 3 kn through the water the heading that makes good north is psi = asin(0.75 / 1.5433)
    = 29.08 deg. The gear is towed through the water, so in the steady tow it trails the towing point along
    the towing point's velocity through the water (the heading): the warp lies along the centreline and gives no
    yaw moment, and the rudder holds none. Before (gear dragged along the ground track; measured with the old
    model: rudder 19.5 deg, trawl moment -7.40 MN m) the warp lay along the ground track, 29.08 deg off the
    centreline, with the gear's speed through the water |(V cos psi, 0.75)| = V, so T = 40 t and
    N = x_tow T sin(psi) = -39.3 m x 392.3 kN x 0.486 = -7.49 MN m for the rudder to hold.
    """
    model = load_model("trawler", ModelOptions(trawl_model=trawl))
    crab = math.degrees(math.asin(0.75 / V_REF))
    assert crab == pytest.approx(29.08, abs=0.01)
    s, env = hold_heading(model, crab, (0.0, -0.75))
    psi, u, v = s[0, IDX["psi"]], s[0, IDX["u"]], s[0, IDX["v"]]
    ground = (u * math.cos(psi) - v * math.sin(psi), u * math.sin(psi) + v * math.cos(psi))
    water = (ground[0], ground[1] + 0.75)
    tx, ty = s[0, IDX["x"]] + model.trawl.x_tow * math.cos(psi), s[0, IDX["y"]] + model.trawl.x_tow * math.sin(psi)
    warp = math.degrees(math.atan2(ty - s[0, IDX["gear_y"]], tx - s[0, IDX["gear_x"]]))
    assert abs(math.degrees(math.atan2(ground[1], ground[0]))) < 0.5  # the ground track is held
    assert warp == pytest.approx(math.degrees(math.atan2(water[1], water[0])), abs=0.2)
    f = forces(model, s, env)
    before = -39.3 * PULL * math.sin(math.radians(crab))
    assert before == pytest.approx(-7.49e6, rel=1e-3)
    assert abs(f["trawl"][2][0]) < 0.01 * abs(before)
    assert abs(f["rudder"][2][0]) < 0.01 * abs(before) and abs(math.degrees(s[0, IDX["delta"]])) < 0.5
    assert f["warp_tension"][0] == pytest.approx(PULL, rel=0.01)


def test_gear_drifts_with_the_current_when_the_ship_stops(trawler, trawler_sim):
    """Propeller stopped, no pull needed to drift: after the warp goes slack the gear moves with the water."""
    env = trawler.environment(1, current=(0.5, 0.0))
    s = trawler.initial_state(V_REF, N88, 0.0, 1, env)
    s[0, IDX["u"]] = s[0, IDX["v"]] = 0.0  # the ship held at rest over ground (the current sets north at 0.5 m/s)
    s[0, IDX["gear_vx"]] = s[0, IDX["gear_vy"]] = 0.0
    s[0, IDX["gear_x"]] += 100.0  # 100 m of slack: the catenary pulls 12 kN
    for _ in range(60):
        s[0, IDX["u"]] = s[0, IDX["v"]] = s[0, IDX["r"]] = 0.0
        s = trawler_sim.control_step(s, np.zeros((1, 4)), env)
    # the gear is dragged through the water only by the hanging warp: |w| = V_ref sqrt(T / P)
    f = forces(trawler, s, env)
    w = math.hypot(s[0, IDX["gear_vx"]] - 0.5, s[0, IDX["gear_vy"]])
    assert w == pytest.approx(V_REF * math.sqrt(f["warp_tension"][0] / PULL), rel=0.02)
    assert s[0, IDX["gear_vx"]] == pytest.approx(0.5 + w, abs=1e-3)  # the current plus the warp's tow towards the ship


# ------------------------------------------------------------------------------------------- item 2: no snatch, no lost pull
def snatch_reference(model, speed: float, n: float, slack: float, duration: float):
    """Independent 1D tow: ship surge (model's hull + propeller + rudder at u = V) and a gear on the hand catenary.

    (m + m_x) dV/dt = X_ship(V) - T,  (m_g + m_a) dv/dt = T - P v |v| / V_ref^2,  T = hand_tension(x_s - x_g - L);
    integrated by scipy's RK45 at 1e-9. Returns (time, tension) on a 0.05 s grid. X_ship(V) is evaluated once on a
    1 cm/s grid from 0 to 2 V + 1 m/s and interpolated by a cubic spline (its error is below 1e-6 of the force, far
    inside the 1 % compared; outside the grid the reference refuses).
    """
    from scipy.interpolate import CubicSpline

    mass = model.mass.mass + model.mass.m_x
    env = dict(zip(ENVIRONMENT, model.environment(1, pull=0.0).T))
    grid = np.arange(0.0, 2.0 * speed + 1.0, 0.01)
    s = {name: np.zeros_like(grid) for name in STATE}
    s.update(u=grid, n=np.full_like(grid, n), n_2=np.full_like(grid, n), n_ref=np.full_like(grid, n))
    f = model.forces(numpy_ops, s, env)
    spline = CubicSpline(grid, f["hull"][0] + f["propeller"][0] + f["rudder"][0])

    def ship_force(v):
        assert grid[0] <= v <= grid[-1], f"the ship's speed {v} m/s left the reference's grid"
        return float(spline(v))

    def rhs(t, y):
        tension = hand_tension(y[0] - y[2] - 500.0)
        return [y[1], (ship_force(y[1]) - tension) / mass, y[3], (tension - PULL * y[3] * abs(y[3]) / V_REF**2) / GEAR_INERTIA]

    sol = solve_ivp(rhs, (0.0, duration), [0.0, speed, -(500.0 - slack), 0.0], rtol=1e-9, atol=1e-9, max_step=0.25,
                    dense_output=True)
    t = np.arange(0.0, duration, 0.05)
    y = sol.sol(t)
    return t, np.array([hand_tension(a - b - 500.0) for a, b in zip(y[0], y[2])])


def snatch_run(model, sim, speed: float, n: float, slack: float, duration: float, dt: float = 0.25,
               accel: bool = True) -> dict:
    """The 3-DOF plant: the ship at ``speed`` ahead, the gear at rest ``slack`` m short of the warp length astern.

    Per substep: ``tension`` (N), ``accel`` (du/dt, m/s^2; NaN with ``accel`` False, which saves the second force
    evaluation), ``closing`` (|u - gear_vx|, m/s), ``u`` (m/s).
    """
    s = model.initial_state(speed, n)
    s[0, IDX["gear_x"]] = s[0, IDX["x"]] + model.trawl.x_tow - (500.0 - slack)
    s[0, IDX["gear_vx"]] = 0.0
    env, cmd = model.environment(1), np.array([[0.0, n, 0.0, 0.0]])
    out = {key: [] for key in ("tension", "accel", "closing", "u")}
    for _ in range(int(round(duration / dt))):
        cols = columns(s, env)
        out["tension"].append(float(model.forces(numpy_ops, *cols)["warp_tension"][0]))
        out["accel"].append(float(model.derivatives(numpy_ops, *cols)["u"][0]) if accel else math.nan)
        out["closing"].append(abs(s[0, IDX["u"]] - s[0, IDX["gear_vx"]]))
        out["u"].append(s[0, IDX["u"]])
        s = sim.substep(s, cmd, env, dt)
    return {key: np.array(value) for key, value in out.items()}


@pytest.mark.parametrize("speed_kn, rpm", [(3.0, 88.0), (6.0, 100.0)])
def test_slack_to_taut_peak_is_the_physics(ideal, speed_kn, rpm):
    """A warp 20 m slack comes taut on a gear at rest in the water: the peak tension is that of the independent
    1D tow (within 1 %), whatever the substep (0.25 s and 0.05 s agree within 1 %), and never above the gear's drag
    at the ship's fastest speed, P (u_max / V_ref)^2: the gear is brought up to the ship's speed, never beyond,
    while the ship slows. Measured: 1.73 x the steady pull at 3 kn / 88 rpm (the ship, relieved of the pull while
    the warp hangs, gains 0.5 m/s first: bound 2.2), 3.3 x at 6 kn / 100 rpm (bound 4.0). Before: the gear jumped
    to the towing point's speed within one RK4 stage (3.5 MN, 8.9 x, in BF 9 with full rudder at 100 rpm).
    """
    model, sim = ideal
    speed, n = units.knots_to_ms(speed_kn), rpm / 60.0
    _, ref = snatch_reference(model, speed, n, 20.0, 50.0)
    run = snatch_run(model, sim, speed, n, 20.0, 50.0)
    fine = snatch_run(model, sim, speed, n, 20.0, 50.0, dt=0.05, accel=False)
    assert run["tension"].max() == pytest.approx(ref.max(), rel=0.01)
    assert fine["tension"].max() == pytest.approx(run["tension"].max(), rel=0.01)
    bound = (run["u"].max() / V_REF) ** 2
    assert 1.0 < run["tension"].max() / PULL < bound


def test_ship_acceleration_is_smooth_through_a_snatch(ideal):
    """No step in the ship's surge acceleration beyond what the warp and gear explain.

    The tension is a function of the stretch, and the stretch changes at the closing speed of the warp's ends,
    so over a substep h it changes by at most k_w |closing speed| h, and the ship's acceleration by that over
    (m + m_x). Before: the tension jumped from 0 to the drag at the towing point's speed within one stage,
    a step of 392 kN / 6825 t = 0.057 m/s^2 at 3 kn.
    """
    model, sim = ideal
    run = snatch_run(model, sim, V_REF, N88, 20.0, 50.0)
    mass = model.mass.mass + model.mass.m_x
    allowed = K_W * run["closing"][:-1] * 0.25 / mass
    steps = np.abs(np.diff(run["accel"]))
    assert np.all(steps <= allowed * 1.05 + 2e-4)  # 2e-4 m/s^2: the hull and propeller's own change in a substep
    assert steps.max() < 0.2 * PULL / mass


def test_no_lost_pull_inside_a_step(trawler):
    """The stern swinging across the warp at 0.3 m/s: one 1 s step of 4 x 0.25 s equals 100 x 0.01 s.

    Before: a 0.5 um taut tolerance inside the RK4 stages dropped the pull in one stage, a surge error of
    0.019 m/s against the fine integration (measured; issue 9 saw 0.03 m/s).
    """
    sim = Simulator(trawler, "numpy")
    s = trawler.initial_state(V_REF, N88)
    s[0, IDX["r"]] = 0.3 / 39.3
    env, cmd = trawler.environment(1), np.array([[0.0, N88, 0.0, 0.0]])
    coarse, fine = s.copy(), s.copy()
    for _ in range(4):
        coarse = sim.substep(coarse, cmd, env, 0.25)
    for _ in range(100):
        fine = sim.substep(fine, cmd, env, 0.01)
    for name in ("u", "v", "r"):
        assert coarse[0, IDX[name]] == pytest.approx(fine[0, IDX[name]], abs=1e-5), name
    for name in ("gear_x", "gear_y"):  # the gear's own 0.1 s drag transient is damped faster at 0.25 s (the floor)
        assert coarse[0, IDX[name]] == pytest.approx(fine[0, IDX[name]], abs=1e-3), name


def rk4_gain(z: complex) -> float:
    return abs(1 + z + z * z / 2 + z**3 / 6 + z**4 / 24)


GEAR = ("gear_x", "gear_y", "gear_vx", "gear_vy")


def gear_eigenvalues(model, state: np.ndarray, env: np.ndarray, substep) -> np.ndarray:
    """Eigenvalues (1/s) of the Jacobian of the gear states' rates in the gear states, the ship held (CasADi AD)."""
    x = ca.SX.sym("g", len(GEAR))
    sym = {n: ca.SX(float(state[0, i])) for i, n in enumerate(STATE)}
    sym.update(dict(zip(GEAR, ca.vertsplit(x))))
    d = model.derivatives(casadi_ops, sym, {n: ca.SX(float(env[0, i])) for i, n in enumerate(ENVIRONMENT)}, substep)
    jac = ca.Function("j", [x], [ca.jacobian(ca.vertcat(*[d[n] for n in GEAR]), x)])
    return np.linalg.eigvals(np.array(jac(np.array([state[0, IDX[n]] for n in GEAR]))))


@pytest.mark.parametrize("speed", [0.2, 1.5433, 3.0, 6.0])
def test_gear_eigenvalues_inside_the_rk4_region(trawler, speed):
    """The linearised gear (gear states, ship held) at a tow at ``speed`` through the water: with the inertia floor
    every eigenvalue lambda has |R(lambda h)| <= 1 for RK4 at h = 0.25 s (R the RK4 stability polynomial); without
    it (the continuous dynamics) the drag's rate 2 P v / (V_ref^2 (m + m_a)) (9.2 1/s at 3 kn, 36 1/s at 6 m/s)
    lies outside the region above 3.6 kn."""
    s, env = trawler.initial_state(speed, N88), trawler.environment(1)
    # hand: the along-warp pair solves M z^2 + c z + k = 0, c = 2 P v / V_ref^2, k = dT/ds at T = P (v / V_ref)^2
    c = 2.0 * PULL * speed / V_REF**2
    tension = PULL * (speed / V_REF) ** 2
    k = 1.0 / (1.0 / K_W + 2.0 * SAG / tension**3)
    fast = (-c - np.sqrt(complex(c * c - 4.0 * GEAR_INERTIA * k))) / (2.0 * GEAR_INERTIA)
    exact = gear_eigenvalues(trawler, s, env, None)
    assert exact.real.min() == pytest.approx(fast.real, rel=1e-3)
    assert (max(rk4_gain(complex(z) * 0.25) for z in exact) > 1.0) == (speed > 1.85)  # unstable without the floor
    assert max(rk4_gain(complex(z) * 0.25) for z in gear_eigenvalues(trawler, s, env, 0.25)) <= 1.0 + 1e-9


def test_warp_gear_eigenfrequency(trawler):
    """Gear at rest in the water on a warp stretched to carry 40 t (no drag): the along-warp pair is +-i omega,
    omega = sqrt(dT/ds / (m + m_a)) = 1.544 rad/s (period 4.1 s), omega h = 0.39 at h = 0.25 s, well inside
    RK4's imaginary interval (2.83); the transverse pair is the string's sqrt(T / d / (m + m_a)) = 0.119 rad/s."""
    stretch = trawler.trawl.stretch(PULL)
    s = trawler.initial_state(0.0, 0.0)
    s[0, IDX["gear_x"]] = s[0, IDX["x"]] + trawler.trawl.x_tow - 500.0 - stretch
    s[0, IDX["gear_vx"]] = s[0, IDX["gear_vy"]] = 0.0
    omega = sorted(np.abs(gear_eigenvalues(trawler, s, trawler.environment(1), 0.25).imag))
    stiffness = 1.0 / (1.0 / K_W + 2.0 * SAG / PULL**3)
    assert stiffness == pytest.approx(131.1e3, rel=1e-3)
    assert omega[-1] == pytest.approx(math.sqrt(stiffness / GEAR_INERTIA), rel=1e-3)
    assert omega[-1] == pytest.approx(1.544, abs=1e-3) and omega[-1] * 0.25 < 2.83
    assert omega[0] == pytest.approx(math.sqrt(PULL / (500.0 + stretch) / GEAR_INERTIA), rel=1e-3)


def test_compiled_equals_numpy_with_the_gear_moving(trawler, trawler_sim):
    """Random ship and gear states (slack and stretched warps, gear moving any way): compiled == numpy (1e-9)."""
    rng = np.random.default_rng(5)
    n = 64
    env = trawler.environment(n, current=(0.4, -0.6))
    s = np.repeat(trawler.initial_state(V_REF, N88), n, axis=0)
    s[:, IDX["psi"]] = rng.uniform(-math.pi, math.pi, n)
    s[:, IDX["r"]] = rng.normal(0, 0.01, n)
    s[:, IDX["gear_x"]] = rng.uniform(-560, -400, n)
    s[:, IDX["gear_y"]] = rng.uniform(-200, 200, n)
    s[:, IDX["gear_vx"]] = rng.uniform(-3, 3, n)
    s[:, IDX["gear_vy"]] = rng.uniform(-3, 3, n)
    cmd = np.column_stack([rng.uniform(-0.6, 0.6, n), np.full(n, N88), np.zeros(n), np.zeros(n)])
    a = trawler_sim.control_step(s, cmd, env)
    b = Simulator(trawler, "numpy").control_step(s, cmd, env)
    assert np.isfinite(a).all()
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_taut_form_is_smooth_where_the_ship_closes_on_the_gear():
    """The MPC's taut form has no switch: its loads are C1 across a zero along-warp speed (the ship backing onto
    the gear), where the towed gear's warp would start to hang; central differences of dX/du agree from both sides."""
    model = load_model("trawler", ModelOptions(trawl_model="taut"))
    env = model.environment(1)

    def surge(u):
        s = model.initial_state(V_REF, N88)
        s[0, IDX["u"]] = u
        return forces(model, s, env)["trawl"][0][0]

    h = 1e-4
    left = (surge(-h) - surge(-3 * h)) / (2 * h)
    right = (surge(3 * h) - surge(h)) / (2 * h)
    assert surge(0.0) == 0.0 and abs(left - right) < 1e-3 * PULL / V_REF


# ------------------------------------------------------------------------------------------- configuration
def test_towed_gear_config_needs_its_fields():
    data = vessel_dict("trawler")
    del data["trawl"]["warp_axial_stiffness_MN"]
    with pytest.raises(ConfigError, match="warp_axial_stiffness_MN"):
        model_from(data)
    data = vessel_dict("trawler")
    data["trawl"]["pull_speed_exponent"] = 0.0
    with pytest.raises(ConfigError, match="pull_speed_exponent"):
        model_from(data)
    data = vessel_dict("trawler")
    for key in ("gear_mass_t", "gear_added_mass_t", "warp_axial_stiffness_MN", "warp_weight_in_water_N_m"):
        del data["trawl"][key]
    data["trawl"]["model"] = "taut"
    model_from(data)  # the taut form needs none of them
    data["trawl"]["model"] = "quasi_static_gear"  # the massless gear needs the warp's fields
    with pytest.raises(ConfigError, match=r"key 'trawl': .*trawl model 'quasi_static_gear': key 'warp_axial_stiffness_MN' is "
                                          r"required; key 'warp_weight_in_water_N_m' is required"):
        model_from(data)
    data["trawl"].update(warp_axial_stiffness_MN=70.0, warp_weight_in_water_N_m=53.0)
    assert model_from(data).trawl.states == ("gear_x", "gear_y")  # and not the gear's mass
    from ship.config import parse_vessel
    from ship.model import ShipModel

    with pytest.raises(ConfigError, match="gear_mass_t"):
        ShipModel(parse_vessel(data), ModelOptions(trawl_model="towed_gear"))
    with pytest.raises(ValueError, match="trawl model must be one of"):
        ModelOptions(trawl_model="tractrix")


# ------------------------------------------------------------------------------------------- item 3: the haul turn
def gear_on_a_circle(trawl, radius: float, turns: float) -> tuple[float, float]:
    """The towed gear behind a ship whose midships sails a circle of ``radius`` (m) at 3 kn (prescribed motion,
    calm water), integrated by scipy (LSODA) from the straight tow; the gear's final radius (m) and tension (N)."""
    env = {"pull": np.array([PULL]), "current_north": np.zeros(1), "current_east": np.zeros(1)}

    def ship(t):
        psi = V_REF * t / radius
        return {"x": np.array([radius * math.sin(psi)]), "y": np.array([radius * (1 - math.cos(psi))]),
                "psi": np.array([psi]), "u": np.array([V_REF]), "v": np.zeros(1), "r": np.array([V_REF / radius])}

    def loads(t, y):
        s = ship(t)
        s.update(gear_x=y[0:1], gear_y=y[1:2], gear_vx=y[2:3], gear_vy=y[3:4])
        return trawl.loads(numpy_ops, s, env)

    def rhs(t, y):
        rates = loads(t, y).rates
        return [float(rates[k][0]) for k in ("gear_x", "gear_y", "gear_vx", "gear_vy")]

    end = turns * 2 * math.pi * radius / V_REF
    y0 = [trawl.x_tow - 500.0 - trawl.stretch(PULL), 0.0, V_REF, 0.0]
    y = solve_ivp(rhs, (0.0, end), y0, method="LSODA", rtol=1e-7, atol=1e-7).y[:, -1]
    return math.hypot(y[0], y[1] - radius), float(loads(end, y).tension[0])


def test_haul_turn_radius_is_one_the_gear_follows(trawler):
    """The haul-turn preset's turn (radius spacing / 2) is one the gear follows at a speed its doors work at.

    Hand calculation (steady tractrix on a circle): the towing point sails radius R_t = sqrt(R^2 + x_tow^2); a gear
    towed through the water behind it on L = 500 m of warp circles at sqrt(R_t^2 - L^2) with the warp tangent to
    its path, at sqrt(1 - (L / R_t)^2) of the ship's speed, so with quadratic drag the pull is P (1 - (L / R_t)^2).
    R = 1,000 m: gear radius 866.9 m, 2.60 kn at 3 kn, pull 0.750 P; otter doors need 2.5 kn or more. For R <= L no
    circle exists: the gear spirals in and stops; the old preset (400 m spacing, R = 200 m) left 2 % of the pull.
    """
    from envs.config import load_env_config

    spec = load_env_config("trackkeeping_haul_turn").track
    radius = spec.spacing_m / 2
    tow = math.hypot(radius, trawler.trawl.x_tow)
    # one turn: the gear's approach to its steady circle decays within a few warp lengths of the towing point's path,
    # and one turn is 12.6 of them (measured: 865.998 m and 0.74996 P after one turn, 865.993 m and 0.74995 P after
    # 1.5); the spiral of the old preset below needs its 1.5 turns to run down
    gear_radius, tension = gear_on_a_circle(trawler.trawl, radius, 1.0)
    assert gear_radius == pytest.approx(math.sqrt(tow**2 - 500.0**2), abs=2.0)
    assert tension == pytest.approx(PULL * (1 - (500.0 / tow) ** 2), rel=0.01)
    assert units.ms_to_knots(V_REF * math.sqrt(tension / PULL)) >= 2.5
    _, old = gear_on_a_circle(trawler.trawl, 200.0, 1.5)
    assert old < 0.05 * PULL
