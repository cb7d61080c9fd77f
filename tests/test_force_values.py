"""Force components by value against hand calculations (issue 12 items 3 and 5).

Each expected number is written out from the published formula (physics.md sections 3, 4, 6 and 9;
paper 000 for the twin-screw inflow; MMG 2015 for KVLCC2) in plain ``math``; the code under test is
only asked for its result. Inputs (dimensions, coefficients) come from the vessel configs, whose values
test_config pins to their sources. The open-water K_T is the B-series polynomial of ship.bseries, which
test_propeller pins to the published table.

What each test pins, by name: the twin-screw yaw moment of unequal shaft thrusts (its sign), the
asymmetric-wake inflow of paper 000, the sign of x_P r in the propeller's inflow angle (cross-flow and
MMG hulls) and in the lateral inflow of the side force, the propeller side force's lever arm, the
thruster's moment, the hull force formulas (MMG cubic, cross-flow extension, ITTC 1957 resistance), the
engine and governor of each plant mode, and the overload signals.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ship import overload
from ship.bseries import b_series
from ship.layout import ENVIRONMENT, IDX, STATE
from ship.thruster import AzimuthThruster
from ship.xp import numpy_ops as xp

from .conftest import cached_scope, model_from, vessel_dict

RHO = 1025.0  # kg/m^3, sea water (every vessel config)


def forces_at(model, **values):
    """model.forces at one hand-made state (zeros elsewhere), calm water, no trawl pull."""
    s = {name: np.zeros(1) for name in STATE}
    s.update({k: np.array([float(v)]) for k, v in values.items()})
    env = dict(zip(ENVIRONMENT, model.environment(1, pull=0.0).T))
    return model.forces(xp, s, env)


def components(f, name):
    return tuple(float(np.asarray(c).ravel()[0]) for c in f[name])


def _variant(vessel: str, section: str, **changes):
    data = vessel_dict(vessel)
    data[section].update(changes)
    return model_from(data)


# --------------------------------------------------------------------------- twin screw (issue 12 item 3)
TWIN = {"D": 3.8, "P/D": 1.3, "AE/A0": 0.65, "Z": 5, "w_p0": 0.05, "t": 0.08, "y": (-4.2, 4.2), "x_lpp": -0.45,
        "lpp": 130.0}  # configs/vessels/twin_screw_a.yaml


def twin_thrust_and_torque(u_p: float, n: float) -> tuple[float, float]:
    """T = rho n^2 D^4 K_T(J), Q = rho n^2 D^5 K_Q(J), J = u_P / (n D), K_T, K_Q of the B-series Z 5, P/D 1.3,
    AE/A0 0.65, held at their values at J = -0.5 and 1.6 beyond those (ship/propeller.py); nothing at n = 0."""
    if n == 0.0:
        return 0.0, 0.0
    J = min(max(u_p / (n * TWIN["D"]), -0.5), 1.6)
    kt, kq = (float(c[0]) for c in b_series(np.array([J]), TWIN["P/D"], TWIN["AE/A0"], TWIN["Z"]))
    return RHO * n * n * TWIN["D"] ** 4 * kt, RHO * n * n * TWIN["D"] ** 5 * kq


def twin_thrust(u_p: float, n: float) -> float:
    return twin_thrust_and_torque(u_p, n)[0]


def test_twin_screw_yaw_moment_of_unequal_shaft_thrusts(twin_screw):
    """Straight ahead (no wake asymmetry at r = 0), starboard shaft faster than port.

    X_P = (1 - t)(T_port + T_stbd); N_P = -sum y_i (1 - t) T_i = -(1 - t) 4.2 (T_stbd - T_port) < 0:
    the stronger starboard screw turns the bow to port.
    """
    assert twin_screw.propellers.side_force is None  # the config has no side force: N_P is the thrust moment alone
    u, n_port, n_stbd = 7.0, 2.5, 3.2
    X, Y, N = components(forces_at(twin_screw, u=u, n=n_port, n_2=n_stbd), "propeller")
    u_p = u * (1.0 - TWIN["w_p0"])  # beta_P = 0: w_P = w_P0
    t_port, t_stbd = twin_thrust(u_p, n_port), twin_thrust(u_p, n_stbd)
    assert t_stbd > t_port > 0
    k = 1.0 - TWIN["t"]
    assert X == pytest.approx(k * (t_port + t_stbd), rel=1e-9)
    assert N == pytest.approx(-(TWIN["y"][0] * k * t_port + TWIN["y"][1] * k * t_stbd), rel=1e-9)
    assert N == pytest.approx(-k * 4.2 * (t_stbd - t_port), rel=1e-9)
    assert N < 0 and Y == 0.0
    # and the mirror: the port shaft faster turns the bow to starboard by the same moment
    _, _, N_mirror = components(forces_at(twin_screw, u=u, n=n_stbd, n_2=n_port), "propeller")
    assert N_mirror == pytest.approx(-N, rel=1e-9)


TURN = {"u": 6.0, "v": -0.9, "r_nd": 0.3, "n": 3.0}  # the twin in a starboard turn, both shafts at 3 rev/s


def twin_turn_inflow(r_nd: float = TURN["r_nd"]) -> dict:
    """The turn's kinematics by hand: r = r' U / L, v_P = v + x_P r, 1 - w_P = 1 - w_P0 exp(-4 atan2(-v_P, u)^2)."""
    u, v = TURN["u"], TURN["v"]
    U = math.hypot(u, v)
    r = r_nd * U / TWIN["lpp"]
    v_p = v + TWIN["x_lpp"] * TWIN["lpp"] * r
    return {"r": r, "v_p": v_p, "one_minus_wp": 1.0 - TWIN["w_p0"] * math.exp(-4.0 * math.atan2(-v_p, u) ** 2)}


def inner_weight(y: float, r_nd: float = TURN["r_nd"]) -> float:
    """1 on the shaft nearer the turning centre: 0.5 + 0.5 tanh(sign(y) r' / 0.02) (ship/propulsors.py blend)."""
    return 0.5 + 0.5 * math.tanh(math.copysign(1.0, y) * r_nd / 0.02)


def assert_twin_propeller_forces(f, thrusts: list[float]) -> float:
    """X_P = (1 - t) sum T_i, N_P = -(1 - t) sum y_i T_i; returns N_P."""
    X, _, N = components(f, "propeller")
    k = 1.0 - TWIN["t"]
    assert X == pytest.approx(k * sum(thrusts), rel=1e-9)
    assert N == pytest.approx(-k * sum(y * t for y, t in zip(TWIN["y"], thrusts)), rel=1e-9)
    return N


@pytest.mark.parametrize("r_nd", [0.3, 0.9, 0.01])  # 0.01: inside the inner/outer blend (|r'| ~ 0.02)
def test_twin_screw_asymmetric_wake_in_a_turn(twin_screw, r_nd):
    """Paper 000 eq 4-5, Table 3 (Fn 0.23): J_i = u (1 - w_P + dw_i) / (n D), dw_inner +0.32, dw_outer -0.03,
    brought in with min(|r'| / 0.583, 1) (0.583 = the measured turn's r'); inner = the shaft nearer the turning
    centre. Here r' = 0.3 and 0.9 (in full) to starboard: the starboard shaft is the inner one."""
    k = twin_turn_inflow(r_nd)
    f = forces_at(twin_screw, u=TURN["u"], v=TURN["v"], r=k["r"], n=TURN["n"], n_2=TURN["n"])
    scale = min(r_nd / 0.583, 1.0)
    thrusts = []
    for y in TWIN["y"]:
        dw = scale * (inner_weight(y, r_nd) * 0.32 + (1.0 - inner_weight(y, r_nd)) * (-0.03))
        thrusts.append(twin_thrust(TURN["u"] * (k["one_minus_wp"] + dw), TURN["n"]))
    N = assert_twin_propeller_forces(f, thrusts)
    # dw_inner > 0 lightens the inner (starboard) shaft and dw_outer < 0 loads the outer one (paper 000's S2):
    # the port screw pushes harder, which turns the bow to starboard, into the turn
    assert thrusts[0] > thrusts[1] and N > 0
    assert 0.5 < inner_weight(TWIN["y"][1], r_nd) < 1.0 if r_nd < 0.02 else inner_weight(TWIN["y"][1], r_nd) > 1 - 1e-9


# at 0.25 rev/s some blade positions see n_theta < 0 (held at 0); at r' = 0 (pure drift) neither shaft is inner
@pytest.mark.parametrize("n, r_nd", [(3.0, 0.3), (0.25, 0.3), (3.0, 0.0)])
def test_flow_straightening_inflow_by_hand(n, r_nd):
    """Paper 000 eq 6-9: n_theta = n - gamma v_P sin(theta) / (0.7 pi D) at each of the blade positions
    theta_k = 2 pi (k + 1/2) / K, gamma = gamma_inner on the inner shaft, on the outer gamma_outer_upper
    (cos theta >= 0) or gamma_outer_lower; thrust and torque averaged over the revolution. v_P = v + x_P r.

    (The positions come in pairs theta, 2 pi - theta of equal cos and opposite sin, so the average does not
    depend on the sign of the sin term: a flipped sign is an equivalent mutant, see tests/mutation_equivalents.md.)"""
    model = _variant("twin_screw_a", "propeller", asymmetry={"model": "flow_straightening", "gamma_inner": 0.2,
                                                             "gamma_outer_lower": 1.5, "gamma_outer_upper": 0.8,
                                                             "blade_positions": 8})
    k = twin_turn_inflow(r_nd)
    f = forces_at(model, u=TURN["u"], v=TURN["v"], r=k["r"], n=n, n_2=n)
    u_p = TURN["u"] * k["one_minus_wp"]
    thrusts, torques, clipped = [], [], 0
    for y in TWIN["y"]:
        inner = inner_weight(y, r_nd)
        total_t = total_q = 0.0
        for j in range(8):
            th = 2 * math.pi * (j + 0.5) / 8
            gamma = inner * 0.2 + (1.0 - inner) * (0.8 if math.cos(th) >= 0 else 1.5)
            n_th = n - gamma * k["v_p"] * math.sin(th) / (0.7 * math.pi * TWIN["D"])
            clipped += n_th < 0
            t, q = twin_thrust_and_torque(u_p, max(n_th, 0.0))
            total_t, total_q = total_t + t, total_q + q
        thrusts.append(total_t / 8)
        torques.append(total_q / 8)
    assert_twin_propeller_forces(f, thrusts)
    for got, want in zip(f["shaft_torques"], torques):
        assert float(np.asarray(got).ravel()[0]) == pytest.approx(want, rel=1e-9)
    assert (clipped > 0) == (n < 1.0)


# --------------------------------------------------------------------------- propeller inflow: the sign of x_P r
def test_propeller_inflow_angle_crossflow_hull(trawler):
    """Trawler (cross-flow hull): beta_P = atan2(-(v + x_P r), u), x_P = -0.48 Lpp = -37.728 m (physics.md
    section 4; paper 004 eq 12 to first order); w_P = 0.319 exp(-4 beta_P^2); J = u (1 - w_P) / (n D), D 4.5 m.

    At u 1.5, v -0.3 m/s, r 0.01 rad/s the stern moves to port at v + x_P r = -0.677 m/s (beta_P = +24.3 deg);
    with the sign of x_P r flipped it would be +0.077 m/s (beta_P = -2.9 deg), w_P 0.319 instead of 0.153.
    """
    u, v, r, n = 1.5, -0.3, 0.01, 88.0 / 60.0
    x_p = -0.48 * 78.6
    beta_p = math.atan2(-(v + x_p * r), u)
    J = u * (1.0 - 0.319 * math.exp(-4.0 * beta_p**2)) / (n * 4.5)
    f = forces_at(trawler, u=u, v=v, r=r, n=n)
    assert float(f["J"][0]) == pytest.approx(J, rel=1e-9)
    flipped = u * (1.0 - 0.319 * math.exp(-4.0 * math.atan2(-(v - x_p * r), u) ** 2)) / (n * 4.5)
    assert abs(flipped / J - 1.0) > 0.15  # the test tells the two signs apart by far more than its tolerance


@pytest.mark.parametrize("r", [0.05, -0.05])
def test_propeller_inflow_angle_mmg_hull(kvlcc2_l7, r):
    """KVLCC2 L7 (MMG standard): beta_P = beta - x'_P r', x'_P -0.48, r' = r L / U;
    1 - w_P = (1 - w_P0)[1 + (1 - exp(-C1 |beta_P|))(C2 - 1)], w_P0 0.40, C1 2.0, C2 1.6 (beta_P > 0) / 1.1;
    J = u (1 - w_P) / (n D), D 0.216 m (Yasukawa & Yoshimura 2015). In a starboard turn (r > 0) with no
    drift, beta_P = +0.48 r L / U > 0: the C2 = 1.6 branch; a port turn takes the 1.1 branch."""
    u, v, n = 1.179, 0.0, 11.85
    U = math.hypot(u, v)
    beta_p = math.atan2(-v, u) - (-0.48) * r * 7.0 / U
    c2 = 1.6 if beta_p > 0 else 1.1
    one_minus_wp = 0.6 * (1.0 + (1.0 - math.exp(-2.0 * abs(beta_p))) * (c2 - 1.0))
    f = forces_at(kvlcc2_l7, u=u, v=v, r=r, n=n)
    assert float(f["J"][0]) == pytest.approx(u * one_minus_wp / (n * 0.216), rel=1e-9)
    assert float(f["J"][0]) > u * 0.6 / (n * 0.216)  # C2 > 1 on either branch: the wake weakens off the straight course


def test_side_force_sees_the_lateral_inflow_v_plus_xP_r_and_acts_at_x_P():
    """Ribner side force (paper 001) with the lateral inflow v_P = v + x_P r, and its moment N_P = x_P Y_P
    on a single centreline screw (no thrust moment): both signs of x_P pinned by value."""
    model = _variant("trawler", "propeller", side_force={"enabled": True})
    u, v, r, n = 1.5, -0.3, 0.01, 88.0 / 60.0
    x_p = -0.48 * 78.6
    v_p = v + x_p * r
    one_minus_wp = 1.0 - 0.319 * math.exp(-4.0 * math.atan2(-v_p, u) ** 2)
    u_p = u * one_minus_wp
    J = u_p / (n * 4.5)
    kt = float(model.propeller.chart.thrust_coefficient(xp, np.array([J]))[0])
    # the side force of paper 001 for this propeller, built here from its geometry (Z 4, D 4.5 m, sea water, k_s = k_a = 1)
    from ship.bemt import blade_geometry_from_config
    from ship.side_force import RibnerSideForce, blade_side_area_ratio

    ribner = RibnerSideForce(4, blade_side_area_ratio(blade_geometry_from_config(model.cfg.propeller)), 4.5, RHO, 1.0, 1.0)
    assert model.propellers.side_force == ribner
    # the named corrections k_s (hub) and k_a (slipstream) reach it as given
    tuned = _variant("trawler", "propeller", side_force={"enabled": True, "k_s": 1.2, "k_a": 0.8}).propellers.side_force
    assert (tuned.k_s, tuned.k_a) == (1.2, 0.8)
    want_y = float(ribner.force(xp, np.array([u_p]), np.array([v_p]), np.array([n]), np.array([kt]))[0])
    _, Y, N = components(forces_at(model, u=u, v=v, r=r, n=n), "propeller")
    assert Y == pytest.approx(want_y, rel=1e-9)
    assert Y > 0  # the stern moving to port meets flow from port: the propeller is pushed to starboard
    assert N == pytest.approx(x_p * Y, rel=1e-9)  # aft of midships: a push to starboard turns the bow to port


# --------------------------------------------------------------------------- thruster
def test_thruster_force_and_moment_at_its_position():
    """A thrust T pointing at azimuth a (clockwise from ahead) at (x, y): X = T cos a, Y = T sin a, N = x Y - y X."""
    th = AzimuthThruster(x=31.44, y=2.0, nominal_thrust=2e5, max_thrust=1.75e5, rated_power=1.2e6, slew_rate=0.2,
                         time_constant=5.0, command_limit=1.75e5)
    T, a = 1.2e5, math.radians(30.0)
    X, Y, N = (float(c) for c in th.forces(xp, np.array(a), np.array(T)))
    assert (X, Y) == (pytest.approx(T * math.cos(a), rel=1e-12), pytest.approx(T * math.sin(a), rel=1e-12))
    assert N == pytest.approx(31.44 * T * math.sin(a) - 2.0 * T * math.cos(a), rel=1e-12)


def test_trawler_thruster_as_built(trawler):
    """DNV-ST-0111 nominal thrust eta1 eta2 (D P eta_M)^(2/3) of the ducted 2.0 m, 1200 kW unit (eta1 1200, eta2 1,
    eta_M 0.93) = 204.9 kN; times the losses 0.90 * 0.94875 = the paper's effective 175 kN (physics.md section 6);
    rated power 1.2 MW; slew 12 deg/s; thrust time constant 5 s; commands up to the effective thrust."""
    from ship.thruster import dnv_nominal_thrust

    th = trawler.thruster
    nominal = 1200.0 * 1.0 * (2.0 * 1200.0 * 0.93) ** (2.0 / 3.0)
    assert th.nominal_thrust == pytest.approx(nominal, rel=1e-12) and nominal == pytest.approx(204.9e3, rel=1e-3)
    assert th.max_thrust == pytest.approx(nominal * 0.90 * 0.94875, rel=1e-12)
    assert th.max_thrust == pytest.approx(175e3, rel=1e-3)
    assert th.command_limit == th.max_thrust
    assert th.rated_power == pytest.approx(1.2e6, rel=1e-12)
    assert (th.x, th.y) == (pytest.approx(0.40 * 78.6, rel=1e-12), 0.0)
    assert th.slew_rate == pytest.approx(math.radians(12.0), rel=1e-12) and th.time_constant == 5.0
    # eta2 (DNV: 1 for a thruster without a nozzle interaction loss) multiplies
    assert dnv_nominal_thrust(2.0, 1200.0, 1200.0, 0.9, 0.93) == pytest.approx(0.9 * nominal, rel=1e-12)


def test_trawler_bow_thruster_to_starboard_turns_the_bow_to_starboard():
    """x_T = +0.40 Lpp = 31.44 m, centreline (physics.md section 6): 175 kN at 90 deg gives Y = 175 kN, N = 5502 kN m
    (its power from outside the model: the geometry alone; tests/test_trawl_task.py has the PTO's share)."""
    from ship.model import ModelOptions, load_model

    outside = load_model("trawler", ModelOptions(thruster_supply=False))
    X, Y, N = components(forces_at(outside, azimuth=math.pi / 2, thrust=175e3), "thruster")
    assert abs(X) < 1e-9 * 175e3
    assert Y == pytest.approx(175e3, rel=1e-12)
    assert N == pytest.approx(0.40 * 78.6 * 175e3, rel=1e-12)


# --------------------------------------------------------------------------- hull forces
def test_mmg_cubic_hull_forces_by_hand(kvlcc2_l7):
    """physics.md section 3 (Yasukawa & Yoshimura 2015), KVLCC2 L7 at u 1.1, v -0.15 m/s, r 0.03 rad/s:
    X_H = 1/2 rho L d U^2 (-R'_0 + X'_vv v'^2 + X'_vr v' r' + X'_rr r'^2 + X'_vvvv v'^4), Y_H and N_H cubic, v' = v/U, r' = r L/U."""
    L, d = 7.0, 0.46
    u, v, r = 1.1, -0.15, 0.03
    U = math.hypot(u, v)
    vp, rp = v / U, r * L / U
    q = 0.5 * RHO * L * d * U * U
    X = q * (-0.022 - 0.040 * vp**2 + 0.002 * vp * rp + 0.011 * rp**2 + 0.771 * vp**4)
    Y = q * (-0.315 * vp + 0.083 * rp - 1.607 * vp**3 + 0.379 * vp**2 * rp - 0.391 * vp * rp**2 + 0.008 * rp**3)
    N = q * L * (-0.137 * vp - 0.049 * rp - 0.030 * vp**3 - 0.294 * vp**2 * rp + 0.055 * vp * rp**2 - 0.013 * rp**3)
    got = kvlcc2_l7.hull.forces(xp, np.array(u), np.array(v), np.array(r))
    for g, w in zip(got, (X, Y, N)):
        assert float(g) == pytest.approx(w, rel=1e-9)


def ittc_resistance_coefficient(u: float) -> float:
    """Paper 004 eq 5 by 1/2 rho L d u^2: S/(L d) (1 + k) C_F, C_F = 0.075 / (log10 Re - 2)^2 (ITTC 1957), trawler
    S 2110 m^2, L 78.6, d 6.4, k 0.41, nu 1.19e-6 m^2/s, dC_F 0."""
    re = max(abs(u) * 78.6 / 1.19e-6, 1e5)
    return 2110.0 / (78.6 * 6.4) * 1.41 * 0.075 / (math.log10(re) - 2.0) ** 2


def test_ittc_friction_line_and_its_floor():
    """C_F = 0.075 / (log10 Re - 2)^2; Re held at >= 1e5 (C_F = 0.075 / 9), so a ship at rest has a finite C_F."""
    from ship.hull import ittc1957_cf

    np.testing.assert_allclose(ittc1957_cf(xp, np.array([0.0, 1e5, 1e8])), [0.075 / 9.0, 0.075 / 9.0, 0.075 / 36.0],
                               rtol=1e-12)


def test_bernstein_basis_of_the_sectional_drag():
    """C_D(xi) = sum_j c_j B_j(t), t = (xi + 1) / 2 on xi in [-1, 1], B_j = C(n, j) t^j (1 - t)^(n - j):
    a partition of unity, B_0 = 1 at the stern (xi = -1), B_n = 1 at the bow; degree 2 at xi = 0: 1/4, 1/2, 1/4."""
    from ship.hull import _bernstein

    xi = np.linspace(-1.0, 1.0, 9)
    for degree in (1, 2, 3):
        basis = np.array([_bernstein(degree, j, xi) for j in range(degree + 1)])
        np.testing.assert_allclose(basis.sum(axis=0), 1.0, rtol=1e-12)
        assert basis[0, 0] == 1.0 and basis[-1, -1] == 1.0
    np.testing.assert_allclose([_bernstein(2, j, np.array(0.0)) for j in range(3)], [0.25, 0.5, 0.25], rtol=1e-12)
    t = 0.5 * (xi + 1.0)
    np.testing.assert_allclose(_bernstein(3, 1, xi), 3 * t * (1 - t) ** 2, rtol=1e-12, atol=1e-15)


def test_ittc_resistance_at_trawling_speed(trawler):
    """Straight ahead at 3 kn the hull force is the viscous resistance alone: R_T = 1/2 rho S u^2 (1 + k) C_F.

    By hand: Re = 1.5432 * 78.6 / 1.19e-6 = 1.0193e8, C_F = 0.075 / 6.0083^2 = 2.0776e-3,
    R_T = 1/2 1025 * 2110 * 1.5432^2 * 1.41 * 2.0776e-3 = 7.544 kN."""
    u = 1.5432
    X, Y, N = (float(c) for c in trawler.hull.forces(xp, np.array(u), np.array(0.0), np.array(0.0)))
    want = -0.5 * RHO * 78.6 * 6.4 * ittc_resistance_coefficient(u) * u * u
    assert X == pytest.approx(want, rel=1e-9)
    assert -X / 1e3 == pytest.approx(7.544, abs=0.001)
    assert Y == 0.0 and N == 0.0
    Xa = float(trawler.hull.forces(xp, np.array(-u), np.array(0.0), np.array(0.0))[0])
    assert Xa == pytest.approx(-want, rel=1e-12)  # astern the resistance pushes ahead


@pytest.fixture(scope=cached_scope("module"))
def trawler_with_surge_coupling():
    """The trawler's hull with KVLCC2's X'_vr 0.002 and X'_rr 0.011 (the trawler's regressions have none), so those
    terms of the cross-flow model's X count."""
    data = vessel_dict("trawler")
    data["hull"]["derivatives"].update(X_vr=0.002, X_rr=0.011)
    return model_from(data)


@pytest.mark.parametrize("coupled", [False, True])
@pytest.mark.parametrize("u, v, r", [(1.5432, -0.4, 0.006), (0.3, 1.2, -0.01), (-1.0, 0.5, 0.02), (0.0, 0.0, 0.01)])
def test_crossflow_hull_forces_by_hand(trawler, trawler_with_surge_coupling, coupled, u, v, r):
    """The cross-flow extension (ship/hull.py docstring, physics.md section 3), written out with the fitted
    stations x_i and weights w_i = C_D(xi_i) dxi_i of the sectional drag:

    X = -1/2 rho L d R'(u) u |u| + 1/2 rho L d (X'_vv v^2 + X'_vr v r L + X'_rr (r L)^2 + X'_vvvv v^4 / U^2)
    Y = 1/2 rho L d (Y'_v v U + Y'_r r L u) - 1/2 rho d (L/2) sum_i w_i v_i^3 / sqrt(u^2 + v_i^2)
    N = 1/2 rho L^2 d (N'_v v u + N'_r r L U) - 1/2 rho d (L/2) sum_i x_i w_i v_i^3 / sqrt(u^2 + v_i^2),  v_i = v + x_i r
    """
    model = trawler_with_surge_coupling if coupled else trawler
    hull = model.hull
    L, d = 78.6, 6.4
    dv = model.cfg.hull.derivatives
    U = math.sqrt(u * u + v * v + 1e-12)
    half = 0.5 * RHO * d
    X = -half * L * ittc_resistance_coefficient(u) * u * abs(u)
    X += half * L * (dv.X_vv * v * v + dv.X_vr * v * r * L + dv.X_rr * (r * L) ** 2 + dv.X_vvvv * v**4 / (U * U))
    Y = half * L * (dv.Y_v * v * U + dv.Y_r * r * L * u)
    N = half * L * L * (dv.N_v * v * u + dv.N_r * r * L * U)
    for x, w in zip(hull.stations, hull.station_weights):
        vi = v + x * r
        f = w * vi**3 / math.sqrt(u * u + vi * vi + 1e-12)
        Y -= half * 0.5 * L * f
        N -= half * 0.5 * L * x * f
    got = hull.forces(xp, np.array(u), np.array(v), np.array(r))
    scale = half * L * (u * u + v * v + (r * L) ** 2)
    for k, (g, want) in enumerate(zip(got, (X, Y, N))):
        assert float(g) == pytest.approx(want, rel=1e-9, abs=1e-12 * scale * (L if k == 2 else 1.0)), "XYN"[k]


def test_crossflow_stations_span_the_hull(trawler):
    """Gauss-Legendre stations over -L/2..L/2 (10 points), with non-negative drag weights."""
    st = np.array(trawler.hull.stations)
    assert len(st) == 10 and np.all(np.diff(st) > 0)
    nodes = np.polynomial.legendre.leggauss(10)[0]
    np.testing.assert_allclose(st, 0.5 * 78.6 * nodes, rtol=1e-12)
    assert np.all(np.array(trawler.hull.station_weights) >= 0)


# --------------------------------------------------------------------------- plant: engine and governor
def test_constant_rpm_governor_by_hand(trawler):
    """PI governor (physics.md section 4, paper 003): K_p = 2 pi I / tau = 2 pi 30000 / 1.0 N m per rev/s,
    K_i = K_p / T_i (T_i 2 s); demand = K_p (n_ref - n) + integral, clipped to [0, Q_max(n)]; the integral
    stops winding in the direction of a saturated error."""
    e = trawler.engine
    kp = 2 * math.pi * 30000.0 / 1.0
    ki = kp / 2.0
    q_rated = 4000e3 / (2 * math.pi * 100 / 60)
    assert (e.kp, e.ki) == (pytest.approx(kp, rel=1e-12), pytest.approx(ki, rel=1e-12))
    n = 88.0 / 60.0  # 0.88 n_rated: on the flat top of the limiter, Q_max = 1.1 Q_rated
    q_max = 1.1 * q_rated
    cases = [  # (n_ref, integral) -> (torque, integral rate)
        (90 / 60, 300e3),  # inside the envelope: demand = kp * 1/30 + 300e3 = 313.1 kN m
        (100 / 60, 400e3),  # demand above Q_max, error > 0: torque Q_max, integral held
        (80 / 60, 450e3),  # demand above Q_max (450e3 - 25.1e3), error < 0: unwinds at ki err
        (60 / 60, 10e3),  # demand below 0: torque 0, error < 0: integral held
        (80 / 60, kp * 8 / 60 + 0.5),  # demand 0.5 N m, just inside: it integrates the (negative) error
    ]
    for n_ref, gov in cases:
        err = n_ref - n
        demand = kp * err + gov
        q = min(max(demand, 0.0), q_max)
        rate = ki * (min(err, 0.0) if demand > q_max else max(err, 0.0) if demand < 0 else err)
        got_q, got_rate = e.torque(xp, np.array(n), np.array(n_ref), np.array(gov))
        assert float(got_q) == pytest.approx(q, rel=1e-12), (n_ref, gov)
        assert float(got_rate) == pytest.approx(rate, rel=1e-12, abs=1e-9), (n_ref, gov)
    # the ideal shaft has no engine torque to ask for
    ideal = _variant("trawler", "engine", mode="ideal").engine
    with pytest.raises(ValueError, match="^mode ideal has no engine torque$"):
        ideal.torque(xp, np.array(n), np.array(n), np.array(0.0))
    # shaft: 2 pi I dn/dt = Q_engine - Q_prop
    assert e.shaft_acceleration(400e3, 336e3) == pytest.approx(64e3 / (2 * math.pi * 30000.0), rel=1e-12)


def test_constant_torque_and_power_engines_by_hand():
    """constant_torque holds the governor's torque, constant_power P / (2 pi max(n, 0.05)), both within [0, Q_max(n)];
    the initial governor balances the propeller torque (held torque, or held power 2 pi n Q)."""
    for mode in ("constant_torque", "constant_power"):
        model = _variant("trawler", "engine", mode=mode)
        e = model.engine
        for n, gov in ((1.4, 320e3), (1.4, 600e3), (0.02, 5e3), (0.0, 5e3), (1.0, -10.0)):
            q_max = float(e.torque_limit(xp, np.array(n)))
            want = gov if mode == "constant_torque" else gov / (2 * math.pi * max(n, 0.05))
            got, rate = e.torque(xp, np.array(n), np.array(1.4), np.array(gov))
            assert float(got) == pytest.approx(min(max(want, 0.0), q_max), rel=1e-12), (mode, n, gov)
            assert float(rate) == 0.0
        init = e.initial_governor(1.4, 336e3)
        assert init == pytest.approx(336e3 if mode == "constant_torque" else 2 * math.pi * 1.4 * 336e3, rel=1e-12)


def test_torque_limiter_between_its_nodes(trawler):
    """Piecewise linear through (n/n_rated, Q/Q_rated) = (0, 0.5), (0.6, 0.8), (0.85, 1.1), (1.1, 1.1):
    at 0.3 n_rated 0.65, at 0.7 n_rated 0.8 + 0.3 * 0.1 / 0.25 = 0.92, below 0 and above 1.1 the end values."""
    e = trawler.engine
    assert e.rated_speed == pytest.approx(100.0 / 60.0, rel=1e-12)  # rev/s
    n = np.array([-0.2, 0.3, 0.7, 0.95, 2.0]) * 100.0 / 60.0
    np.testing.assert_allclose(e.torque_limit(xp, n) / e.rated_torque, [0.5, 0.65, 0.92, 1.1, 1.1], rtol=1e-12)
    # the governor's gains from its own time constants: K_p = 2 pi I / tau, K_i = K_p / T_i (here tau 2.5 s, T_i 4 s)
    slow = _variant("trawler", "engine", governor={"time_constant_s": 2.5, "integral_time_s": 4.0}).engine
    assert slow.kp == pytest.approx(2 * math.pi * 30000.0 / 2.5, rel=1e-12)
    assert slow.ki == pytest.approx(2 * math.pi * 30000.0 / 2.5 / 4.0, rel=1e-12)


# --------------------------------------------------------------------------- overload signals
def test_overload_signals_by_hand(trawler):
    """Q / Q_rated (largest shaft), margin Q / Q_rated - 1, indicator 1 above the rating, thruster (T / T_max)^1.5,
    and a step's cost = the increase of overload_time."""
    q_rated = trawler.engine.rated_torque
    f = {"prop_torque": np.array([0.5, 1.0, 1.25]) * q_rated}
    like = np.full(3, 7.0)  # any array of the batch's shape: only its shape counts
    np.testing.assert_allclose(overload.propeller_torque_ratio(trawler, f, like), [0.5, 1.0, 1.25], rtol=1e-12)
    np.testing.assert_allclose(overload.engine_load_ratio(trawler, f, like), [0.5, 1.0, 1.25], rtol=1e-12)  # no PTO load
    np.testing.assert_allclose(overload.overload_margin(trawler, f, like), [-0.5, 0.0, 0.25], rtol=1e-12, atol=1e-15)
    # a PTO torque of 0.1 Q_rated adds to the engine's load and margin, not to the propeller's ratio
    with_pto = dict(f, pto_torque=np.full(3, 0.1 * q_rated))
    np.testing.assert_allclose(overload.engine_load_ratio(trawler, with_pto, like), [0.6, 1.1, 1.35], rtol=1e-12)
    np.testing.assert_allclose(overload.overload_margin(trawler, with_pto, like), [-0.4, 0.1, 0.35], rtol=1e-12)
    np.testing.assert_allclose(overload.propeller_torque_ratio(trawler, with_pto, like), [0.5, 1.0, 1.25], rtol=1e-12)
    np.testing.assert_allclose(overload.overload_excess_rate(xp, np.array([0.9, 1.0, 1.35])), [0.0, 0.0, 0.35], atol=1e-15)
    np.testing.assert_array_equal(overload.overload_indicator(xp, np.array([0.99, 1.0, 1.01])), [0.0, 0.0, 1.0])
    t_max = trawler.thruster.max_thrust
    np.testing.assert_allclose(overload.power_ratio(xp, trawler, np.array([-1e3, 0.5 * t_max, t_max])),
                               [0.0, 0.5**1.5, 1.0], rtol=1e-12)
    prev, cur = np.zeros((2, len(STATE))), np.zeros((2, len(STATE)))
    prev[:, IDX["overload_time"]] = [3.0, 10.0]
    cur[:, IDX["overload_time"]] = [3.75, 10.0]
    np.testing.assert_allclose(overload.step_cost(prev, cur), [0.75, 0.0])
    # a vessel without a thruster (KVLCC2) has no thruster power: 0 for any thrust
    from ship.model import load_model

    no_thruster = load_model("kvlcc2_l7")
    np.testing.assert_array_equal(overload.power_ratio(xp, no_thruster, np.array([0.0, 1e5])), [0.0, 0.0])
    # the model's own torque ratio at 100 rpm, zero speed: 475 kNm / 382 kNm (physics.md section 4)
    s = np.zeros((1, len(STATE)))
    s[0, IDX["n"]] = 100 / 60
    ratio = overload.shaft_torque_ratio(trawler, s, trawler.environment(1, pull=0.0))
    _, q, _ = trawler.propeller.thrust_and_torque(xp, np.array([0.0]), np.array([100 / 60]))
    assert float(ratio[0]) == pytest.approx(float(q[0]) / q_rated, rel=1e-12)
    assert float(ratio[0]) == pytest.approx(1.24, abs=0.02)


# --------------------------------------------------------------------------- equations of motion
def test_equations_of_motion_by_hand(kvlcc2_l7):
    """physics.md section 2 (MMG form, paper 004 eq 1) with x_G = 0.25 m (KVLCC2 L7) and a current, solved by hand:

    (m + m_x) du/dt - (m + m_y) v_r r - x_G m r^2 = X
    (m + m_y) dv/dt + (m + m_x) u_r r + x_G m dr/dt = Y
    (I_zG + x_G^2 m + J_z) dr/dt + x_G m (dv/dt + u_r r) = N
    m_x, m_y = m'_x, m'_y 1/2 rho L^2 d; J_z = J'_z 1/2 rho L^4 d; I_zG = m (0.25 L)^2; the forces are the model's
    components summed; position integrates the ground velocity."""
    model = kvlcc2_l7
    psi, u, v, r = 0.7, 1.0, -0.1, 0.02
    cn, ce = 0.1, -0.05
    s = {name: np.zeros(1) for name in STATE}
    s.update(psi=np.array([psi]), u=np.array([u]), v=np.array([v]), r=np.array([r]), delta=np.array([0.1]),
             n=np.array([10.0]))
    env = dict(zip(ENVIRONMENT, model.environment(1, pull=0.0, current=(cn, ce)).T))
    f = model.forces(xp, s, env)
    X = sum(float(np.asarray(f[k][0]).ravel()[0]) for k in ("hull", "propeller", "rudder"))
    Y = sum(float(np.asarray(f[k][1]).ravel()[0]) for k in ("hull", "propeller", "rudder"))
    N = sum(float(np.asarray(f[k][2]).ravel()[0]) for k in ("hull", "propeller", "rudder"))
    L, d = 7.0, 0.46
    m = 3.35175e3
    scale = 0.5 * RHO * L * L * d
    m_x, m_y, j_z = 0.022 * scale, 0.223 * scale, 0.011 * scale * L * L
    i_zg, x_g = m * (0.25 * L) ** 2, 0.25
    ur = u - (cn * math.cos(psi) + ce * math.sin(psi))
    vr = v - (-cn * math.sin(psi) + ce * math.cos(psi))
    assert float(f["ur"][0]) == pytest.approx(ur, rel=1e-12) and float(f["vr"][0]) == pytest.approx(vr, rel=1e-12)
    du = (X + (m + m_y) * vr * r + x_g * m * r * r) / (m + m_x)
    dv, dr = np.linalg.solve([[m + m_y, x_g * m], [x_g * m, i_zg + x_g**2 * m + j_z]],
                             [Y - (m + m_x) * ur * r, N - x_g * m * ur * r])
    got = model.derivatives(xp, s, env)
    for key, want in (("u", du), ("v", dv), ("r", dr), ("psi", r), ("x", u * math.cos(psi) - v * math.sin(psi)),
                      ("y", u * math.sin(psi) + v * math.cos(psi))):
        assert float(np.asarray(got[key]).ravel()[0]) == pytest.approx(want, rel=1e-9), key


def oblique_thrust(model, u: float, v: float, r: float, n: float, y: float, r_nd: float, gammas, cws) -> tuple:
    """Paper 000 eq 18-24 route by hand for one shaft at lateral offset y: w = w_P (1 + c_w), u_a = u (1 - w),
    lateral inflow gamma v_P (v_P = v + x_P r), J from the total speed sqrt(u_a^2 + (gamma v_P)^2 + 1e-12), signed
    as u_a, over n D (held within [-0.5, 1.6]), inflow angle atan2(|gamma v_P|, |u_a|) into the BEMT chart K_T(J, beta);
    gamma and c_w blend inner / outer by the shaft's inner weight (0.5 on the centreline)."""
    p = model.propeller
    x_p = p.x
    v_p = v + x_p * r
    inner = 0.5 if y == 0.0 else inner_weight(y, r_nd)
    gamma = inner * gammas[0] + (1.0 - inner) * gammas[1]
    cw = inner * cws[0] + (1.0 - inner) * cws[1]
    w_p0, k1 = model.cfg.propeller.wake.w_p0, model.cfg.propeller.wake.k1
    w = w_p0 * math.exp(k1 * math.atan2(-v_p, u) ** 2) * (1.0 + cw)
    u_a = u * (1.0 - w)
    lateral = gamma * v_p
    speed = math.sqrt(u_a**2 + lateral**2 + 1e-12)
    J = min(max(math.copysign(speed, u_a + 1e-12) / (n * p.diameter), -0.5), 1.6)
    beta = math.atan2(abs(lateral), abs(u_a))
    kt = float(np.asarray(p.chart.thrust_coefficient(xp, np.array([J]), np.array([beta]))).ravel()[0])
    kq = float(np.asarray(p.chart.torque_coefficient(xp, np.array([J]), np.array([beta]))).ravel()[0])
    return RHO * n * n * p.diameter**4 * kt, RHO * n * n * p.diameter**5 * kq, J, u_a


OBLIQUE = {"model": "oblique_chart", "gamma_inner": 0.8, "gamma_outer": 1.4, "cw_inner": 0.1, "cw_outer": -0.2}


# ahead, at rest, astern (J = -0.12: below the chart's first J of 0.1, where it is held), slowly astern
@pytest.mark.parametrize("u, v, r", [(1.5, -0.3, 0.01), (0.0, 0.0, 0.0), (-0.8, 0.0, 0.0), (-0.5, 0.2, 0.0)])
def test_oblique_chart_inflow_by_hand(u, v, r):
    """Single centreline screw (trawler): neither inner nor outer, so gamma and c_w are the means of the two. With the
    side force on, its load factor takes K_T(J, 0) of the chart and the axial inflow u_a."""
    model = _variant("trawler", "propeller", chart="bemt", asymmetry=OBLIQUE, side_force={"enabled": True})
    n = 88.0 / 60.0
    f = forces_at(model, u=u, v=v, r=r, n=n)
    X, Y, _ = components(f, "propeller")
    T, Q, J, u_a = oblique_thrust(model, u, v, r, n, 0.0, 0.0, (0.8, 1.4), (0.1, -0.2))
    assert X == pytest.approx((1.0 - model.propeller.thrust_deduction) * T, rel=1e-9)
    assert float(np.asarray(f["shaft_torques"][0]).ravel()[0]) == pytest.approx(Q, rel=1e-9)
    kt0 = float(np.asarray(model.propeller.chart.thrust_coefficient(xp, np.array([J]), np.array([0.0]))).ravel()[0])
    v_p = v + model.propeller.x * r
    want = model.propellers.side_force.force(xp, np.array([u_a]), np.array([v_p]), np.array([n]), np.array([kt0]))
    assert Y == pytest.approx(float(want[0]), rel=1e-9, abs=1e-9)


def test_oblique_chart_inflow_of_a_twin_screw_in_a_turn():
    """Ship A with a BEMT chart in the starboard turn: the inner (starboard) shaft takes gamma_inner and c_w,inner."""
    model = _variant("twin_screw_a", "propeller", chart="bemt", asymmetry=OBLIQUE)
    k = twin_turn_inflow()
    f = forces_at(model, u=TURN["u"], v=TURN["v"], r=k["r"], n=TURN["n"], n_2=TURN["n"])
    shafts = [oblique_thrust(model, TURN["u"], TURN["v"], k["r"], TURN["n"], y, TURN["r_nd"], (0.8, 1.4), (0.1, -0.2))
              for y in TWIN["y"]]
    assert_twin_propeller_forces(f, [sh[0] for sh in shafts])
    for got, sh in zip(f["shaft_torques"], shafts):
        assert float(np.asarray(got).ravel()[0]) == pytest.approx(sh[1], rel=1e-9)


def test_overload_signals_of_a_batch(trawler):
    """signals(): Q / Q_rated per ship from the model's forces, the thruster's (T / T_max)^1.5, and Q > Q_rated;
    at rest the torque is the bollard one, rho n^2 D^5 K_Q(0) (K_Q(0) = 0.09043, physics.md section 4)."""
    s = np.zeros((3, len(STATE)))
    s[:, IDX["n"]] = [60 / 60, 88 / 60, 100 / 60]
    s[:, IDX["thrust"]] = [0.0, 0.25, 1.0]
    s[:, IDX["thrust"]] *= trawler.thruster.max_thrust
    out = overload.signals(trawler, s, trawler.environment(3, pull=0.0))
    kq0 = float(trawler.propeller.chart.torque_coefficient(xp, np.array([0.0]))[0])
    assert kq0 == pytest.approx(0.09043, abs=2e-4)
    want = RHO * s[:, IDX["n"]] ** 2 * 4.5**5 * kq0 / trawler.engine.rated_torque
    np.testing.assert_allclose(out["shaft_torque_ratio"], want, rtol=1e-9)
    # the power the thruster gets: all it asks for where the engine can spare it, none at 100 rpm (over its limiter)
    np.testing.assert_allclose(out["thruster_power_ratio"], [0.0, 0.125, 0.0], rtol=1e-12, atol=1e-12)
    # over rated is the engine's load: the PTO adds P / (0.89 2 pi n), P = 1200 kW (T / T_max)^1.5 (at most its rating,
    # 1500 kW at 100 rpm): at 88 rpm the quarter thrust's 150 kW takes the bollard 0.963 over rated
    p = 1200e3 * np.array([0.0, 0.125, 1.0])
    pto = np.minimum(p / (0.89 * 2 * math.pi * s[:, IDX["n"]]), 1500e3 / (2 * math.pi * 100 / 60))
    # and at most the engine's spare torque under its limiter (1.1 Q_rated from 85 % of rated speed) less the 5 % the
    # power management leaves the governor: none at 100 rpm
    limiter = np.interp(s[:, IDX["n"]] / (100 / 60), [0.0, 0.6, 0.85, 1.1], [0.5, 0.8, 1.1, 1.1])
    pto = np.minimum(pto, np.maximum(limiter - 0.05 - want, 0.0) * trawler.engine.rated_torque)
    load = want + pto / trawler.engine.rated_torque
    np.testing.assert_allclose(out["engine_load_ratio"], load, rtol=1e-9)
    np.testing.assert_array_equal(out["shaft_over_rated"], load > 1.0)
    assert list(out["shaft_over_rated"]) == [False, True, True]
    # physics.md section 4 at zero speed: about 368 kNm at 88 rpm and 475 kNm (124 %) at 100 rpm
    np.testing.assert_allclose(want[1:] * trawler.engine.rated_torque, [368e3, 475e3], rtol=0.01)


def test_twin_screw_inner_outer_split_follows_the_turn(twin_screw):
    """Turning to starboard (r > 0) the starboard shaft (the second, y > 0) is the inner one; to port the port shaft."""
    port, stbd = np.array([1.0, 2.0, 3.0]), np.array([10.0, 20.0, 30.0])
    r = np.array([0.01, -0.01, 0.0])
    inner, outer = twin_screw.propellers.inner_outer([port, stbd], r)
    np.testing.assert_array_equal(inner, [10.0, 2.0, 3.0])
    np.testing.assert_array_equal(outer, [1.0, 20.0, 30.0])


def test_zero_thrust_advance_ratio(trawler, kvlcc2_l7):
    """K_T = 0 at J = 1.287 for the trawler's B-series propeller (physics.md section 4); the MMG quadratic
    0.2931 - 0.2753 J - 0.1385 J^2 of KVLCC2 has its root at J = (-0.2753 + sqrt(0.2753^2 + 4 * 0.1385 * 0.2931)) / (2 * 0.1385)."""
    assert trawler.propeller.chart.zero_thrust_J() == pytest.approx(1.287, abs=2e-3)
    root = (-0.2753 + math.sqrt(0.2753**2 + 4 * 0.1385 * 0.2931)) / (2 * 0.1385)
    assert kvlcc2_l7.propeller.chart.zero_thrust_J() == pytest.approx(root, rel=1e-9)
    from ship.propeller import OpenWaterChart

    # KVLCC2's MMG chart gives no K_Q: no torque, not an error
    np.testing.assert_array_equal(kvlcc2_l7.propeller.chart.torque_coefficient(xp, np.array([0.0, 0.5])), [0.0, 0.0])
    assert OpenWaterChart((0.3, 0.1), None).zero_thrust_J() == math.inf  # K_T never falls to zero
    assert OpenWaterChart((0.5, -1.0, 1.0), None).zero_thrust_J() == math.inf  # (J - 0.5)^2 + 0.25: roots 0.5 +- 0.5i
    assert OpenWaterChart((0.0, 1.0, -1.0), None).zero_thrust_J() == pytest.approx(1.0, rel=1e-12)  # J (1 - J): not J = 0
