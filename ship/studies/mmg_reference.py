"""Independent reference implementation of the MMG standard method for the KVLCC2.

Written from the equations of Yasukawa H. & Yoshimura Y. (2015), "Introduction of
MMG standard method for ship maneuvering predictions", J Mar Sci Technol 20:37-52,
as transcribed in the brief and in ``/work/shared/reference/physics.md`` section 3.
It shares no code with the project's simulator (``ship/``) and uses only numpy,
scipy and the standard library, so that the KVLCC2 tests (tests/test_kvlcc2.py) and the validation table
(ship.studies.validation) can compare the two; tests/test_layout.py holds it to importing nothing of the project.

Conventions (those of the paper)
--------------------------------
* Midship-fixed body axes: x forward, y to starboard, z down; r > 0 turns the bow
  to starboard; delta > 0 turns the ship to starboard.  The reference point of the
  motion (and of the trajectory) is midships, not the centre of gravity.
* Earth axes: x0 along the initial heading, y0 to starboard of it; psi is the
  heading measured from x0, positive to starboard.
* v is the sway velocity at midships (the paper's v_m); U = sqrt(u^2 + v^2);
  drift angle beta = atan2(-v, u) (the paper's tan^-1(-v_m/u) for u > 0);
  v' = v / U, r' = r Lpp / U.
* SI units throughout: m, s, kg, N, N m, rad, rev/s.  Degrees and knots only at
  the edges (function arguments and the returned dictionaries, where the names
  say ``_deg``).

Model
-----
Equations of motion::

    (m + m_x) du/dt - (m + m_y) v r - x_G m r^2          = X_H + X_R + X_P
    (m + m_y) dv/dt + (m + m_x) u r + x_G m dr/dt        = Y_H + Y_R
    (I_zG + x_G^2 m + J_z) dr/dt + x_G m (dv/dt + u r)   = N_H + N_R

Hull: X_H = 1/2 rho L d U^2 (-R'_0 + X'_vv v'^2 + X'_vr v' r' + X'_rr r'^2
+ X'_vvvv v'^4); Y_H (same factor) and N_H (factor 1/2 rho L^2 d U^2) are the
third-order polynomials in v', r' with the coefficients of :class:`MMGCoefficients`.

Propeller: X_P = (1 - t_P) rho n^2 D_P^4 K_T(J_P), K_T = k0 + k1 J + k2 J^2,
J_P = u (1 - w_P) / (n D_P), beta_P = beta - x'_P r',
1 - w_P = (1 - w_P0) [1 + (1 - exp(-C1 |beta_P|)) (C2 - 1)], C2 = 1.6 for
beta_P > 0 and 1.1 otherwise.

Rudder: X_R = -(1 - t_R) F_N sin(delta), Y_R = -(1 + a_H) F_N cos(delta),
N_R = -(x_R + a_H x_H) F_N cos(delta), with x_R = x'_R L and x_H = x'_H L both
dimensional.  F_N = 1/2 rho A_R U_R^2 f_alpha sin(alpha_R),
U_R^2 = u_R^2 + v_R^2, alpha_R = delta - atan2(v_R, u_R),
u_R = eps u (1 - w_P) sqrt(eta {1 + kappa (sqrt(1 + 8 K_T / (pi J_P^2)) - 1)}^2
+ (1 - eta)), eta = D_P / H_R, v_R = U gamma_R beta_R, beta_R = beta - l'_R r',
gamma_R = 0.395 for beta_R < 0 and 0.640 otherwise.

Numerical treatment
-------------------
* The rudder angle is an exact piecewise-linear function of time: it moves from
  its value at a command change towards the command at the rudder rate.  It is not
  an ODE state; each run is integrated in segments whose boundaries are the
  instants the rudder reaches its command (computed in closed form) and the
  zig-zag switching instants (located by ``solve_ivp`` events, terminal).  Inside
  a segment the right-hand side is smooth in t apart from the kinks below.
* gamma_R and C2 switch with the signs of beta_R and beta_P.  Both switches are
  continuous (v_R = 0 at beta_R = 0 whichever gamma_R is used; 1 - exp(-C1|b|) = 0
  at b = 0 whichever C2 is used), so the right-hand side only has a kink there;
  the adaptive RK step handles a kink without loss of the requested tolerance,
  so these are not made segment boundaries.
* ``solve_ivp`` with DOP853, rtol 1e-9, component-scaled atol 1e-10 (x, y and
  distance in units of Lpp, velocities in units of U0), max_step = Lpp/U0/50.
* The states are [x0, y0, psi, u, v, r, s, B], where s = int U dt (distance run
  through the water) and B = int beta dt.  They make the 540-720 deg averages
  exact: U_mean = delta s / delta t, r_mean = pi / delta t,
  beta_mean = delta B / delta t.  All heading crossings (90, 180, 540, 720 deg,
  the zig-zag switches, the yaw-rate zeros at the heading extremes) are located
  by event root-finding on the dense output, not by nearest sample.

Definitions of the indices returned (the project's)
---------------------------------------------------
Turning: advance = x0 at heading change 90 deg; transfer = y0 (towards the turn)
at 90 deg; tactical diameter = y0 (towards the turn) at 180 deg; turning
diameter = 2 U_mean / |r_mean| over 540-720 deg; all divided by Lpp, midship
point.  Zig-zag: overshoot 1 = heading extreme after the first rudder reversal
minus the switching angle, overshoot 2 = magnitude of the heading extreme after
the second reversal minus the angle.  The propeller rate is constant over each
run and balances straight-ahead surge at U0: (1 - t_P) rho n^2 D^4 K_T(J) =
1/2 rho L d U0^2 R'_0 with J = U0 (1 - w_P0) / (n D_P).

Check against the published paper, and what was found
-----------------------------------------------------
The paper's own text could not be retrieved through the search corpora (only its
introduction came back from the stored Springer page).  The equations were checked
against the brief, against physics.md section 3, and against public
implementations that cite the paper (read for comparison only, nothing copied):

* ShipMMG.jl (``src/mmg.jl``, ``src/data.jl``): hull,
  rudder, u_R, v_R, alpha_R, F_N, X_R/Y_R/N_R and the motion equations agree
  with the form used here.  It lists the same coefficients (k2 = -0.1385,
  gamma_R 0.395/0.640, l'_R -0.710, eps 1.09, kappa 0.50, f_alpha 2.747) but
  uses the older wake model w_P = w_P0 exp(-4 beta_P^2) instead of the MMG-2015
  C1/C2 formula, and x'_P = -0.690 instead of -0.48, and its test runs the L7
  turning with n = 17.95 rps.  Its data file dimensionalises m_x, m_y with
  1/2 rho L^2 d and J_z with 1/2 rho L^4 d, as done here.
* ShipMMG (Python) issue #31: the Python code had N_R = -(x'_R + a_H x_H) F_N
  with x'_R left nondimensional (-0.5 instead of -0.5 L); the maintainer agreed
  the paper uses the dimensional x_R = -0.5 L, as done here (both noted that
  the turning circles then came out "way too small"; that code ran at
  17.95 rps, which also makes them small here, see below).
* mmgdynamics / TUD_RL KVLCC2 tables list k2 = -0.1359 (not -0.1385) and a
  full-scale w_P0 = 0.35; TUD_RL's C1/C2 wake line has a misplaced parenthesis
  (exp(...) multiplies (C2 - 1) inside the bracket), the error physics.md warns
  of.  We use k2 = -0.1385 and w_P0 = 0.40 at both scales, as the brief says.
* beta: the brief's atan2(-v, u) equals ShipMMG.jl's asin(-v/U) for u > 0, so
  there is no disagreement there.
* The C2 branch at beta_P = 0 exactly and the gamma_R branch at beta_R = 0
  exactly do not matter (both formulas are continuous there), so the brief's
  "beta_P <= 0" and physics.md's "beta_P < 0" are equivalent.

Sanity figures (results of this module, ``python -m ship.studies.mmg_reference``)
--------------------------------------------------------------------------------
Balancing propeller rate: L7 11.852 rps (J_P 0.276, K_T 0.206, R_0 = 50.5 N);
full scale 1.7502 rps (105.0 rpm).

L7, 35 deg turning, starboard / port: advance 3.080 / 3.091 L, transfer
1.331 / 1.332 L, tactical diameter 3.118 / 3.105 L, steady turning diameter
2.324 / 2.257 L, U/U0 0.383 / 0.384, drift 18.96 / 19.24 deg, r' 0.861 / 0.886.
These sit inside the band the brief quotes for the paper's simulation (advance
about 3.0-3.2 L, tactical diameter about 3.1-3.4 L).  The paper's own table or
figure values could not be retrieved through the search corpora, so they are
not independently confirmed here.
L7 zig-zag overshoots (first, second), deg: 10/10 starboard-first 4.94, 13.58;
port-first 7.01, 8.78; 20/20 starboard-first 10.48, 15.64; port-first 13.66,
11.66.  The port/starboard asymmetry comes only from gamma_R (0.395 / 0.640)
and C2 (1.1 / 1.6): with symmetric values the port and starboard results mirror
exactly (checked).  Full scale agrees with L7 within 0.5 % on the turning
indices and within 3 % on the overshoots (the two data sets are not exactly
geometrically similar: x_G, d, rudder rate).

The propeller rate 17.95 rps quoted for the paper's L7 runs (and used by
ShipMMG.jl's tests) is NOT consistent with R'_0 = 0.022, this K_T curve,
w_P0 = 0.40 and D_P = 0.216 m at U0 = 1.179 m/s: at 17.95 rps the propeller
gives X_P = 133.6 N against X_H = -50.5 N, a net +83 N (see
:func:`surge_imbalance_at`); balancing 17.95 rps would need R'_0 of about
0.058.  Run at 17.95 rps the L7 35 deg starboard turn gives advance 2.59 L,
tactical diameter 2.80 L, U/U0 0.58 (outside the band above), which is why the
balancing rate is the default here.  The brief's check "balancing rate close
to 17.95 rps" therefore fails.  The mismatch is between the quoted rate and
the quoted R'_0, K_T, w_P0 and D_P; no equation choice enters the
straight-ahead balance, so it is not an equation error.  ``n_rps`` can be passed to every manoeuvre to reproduce a run at a
given rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Literal, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

KNOT: float = 0.514444
"""One knot in m/s."""

RHO_SEA: float = 1025.0
"""Sea water density used by the paper's simulations, kg/m^3."""

Side = Literal["starboard", "port"]
VesselName = Literal["L7", "full"]


# --------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class MMGCoefficients:
    """Nondimensional MMG-2015 coefficients of the KVLCC2 (paper's tables).

    Hull derivatives are nondimensionalised by 1/2 rho L d U^2 (forces) and
    1/2 rho L^2 d U^2 (moment); added masses m'_x, m'_y by 1/2 rho L^2 d and the
    added moment of inertia J'_z by 1/2 rho L^4 d.
    """

    R0: float = 0.022
    X_vv: float = -0.040
    X_vr: float = 0.002
    X_rr: float = 0.011
    X_vvvv: float = 0.771
    Y_v: float = -0.315
    Y_r: float = 0.083
    Y_vvv: float = -1.607
    Y_vvr: float = 0.379
    Y_vrr: float = -0.391
    Y_rrr: float = 0.008
    N_v: float = -0.137
    N_r: float = -0.049
    N_vvv: float = -0.030
    N_vvr: float = -0.294
    N_vrr: float = 0.055
    N_rrr: float = -0.013
    m_x: float = 0.022
    m_y: float = 0.223
    J_z: float = 0.011
    # propeller
    k0: float = 0.2931
    k1: float = -0.2753
    k2: float = -0.1385
    t_P: float = 0.220
    w_P0: float = 0.40
    x_P: float = -0.48
    C1: float = 2.0
    C2_pos: float = 1.6  # beta_P > 0
    C2_neg: float = 1.1  # beta_P <= 0
    # rudder
    t_R: float = 0.387
    a_H: float = 0.312
    x_H: float = -0.464
    x_R: float = -0.5
    gamma_R_neg: float = 0.395  # beta_R < 0
    gamma_R_pos: float = 0.640  # beta_R >= 0
    l_R: float = -0.710
    epsilon: float = 1.09
    kappa: float = 0.50
    f_alpha: float = 2.747


@dataclass(frozen=True)
class Vessel:
    """Principal particulars of one KVLCC2 scale (SI units).

    Attributes:
        name: label.
        Lpp: length between perpendiculars, m.
        B: breadth, m.
        d: draught, m.
        volume: displacement volume, m^3.
        x_G: longitudinal centre of gravity from midships (forward +), m.
        D_P: propeller diameter, m.
        H_R: rudder span, m.
        A_R: rudder area, m^2.
        U0: approach speed, m/s.
        rudder_rate: rudder rate, rad/s.
        k_zz: yaw radius of gyration / Lpp (I_zG = m (k_zz Lpp)^2).
        rho: water density, kg/m^3.
        coef: nondimensional coefficients.
    """

    name: str
    Lpp: float
    B: float
    d: float
    volume: float
    x_G: float
    D_P: float
    H_R: float
    A_R: float
    U0: float
    rudder_rate: float
    k_zz: float = 0.25
    rho: float = RHO_SEA
    coef: MMGCoefficients = field(default_factory=MMGCoefficients)

    @property
    def m(self) -> float:
        """Mass, kg."""
        return self.rho * self.volume

    @property
    def I_zG(self) -> float:
        """Yaw moment of inertia about the centre of gravity, kg m^2."""
        return self.m * (self.k_zz * self.Lpp) ** 2

    @property
    def m_x(self) -> float:
        """Surge added mass, kg."""
        return self.coef.m_x * 0.5 * self.rho * self.Lpp**2 * self.d

    @property
    def m_y(self) -> float:
        """Sway added mass, kg."""
        return self.coef.m_y * 0.5 * self.rho * self.Lpp**2 * self.d

    @property
    def J_z(self) -> float:
        """Yaw added moment of inertia, kg m^2."""
        return self.coef.J_z * 0.5 * self.rho * self.Lpp**4 * self.d

    @property
    def eta(self) -> float:
        """Propeller diameter / rudder span, -."""
        return self.D_P / self.H_R


L7 = Vessel(
    name="KVLCC2 L7",
    Lpp=7.00,
    B=1.27,
    d=0.46,
    volume=3.27,
    x_G=0.25,
    D_P=0.216,
    H_R=0.345,
    A_R=0.0539,
    U0=1.179,
    rudder_rate=math.radians(15.8),
)
"""KVLCC2 model L7 (scale 1/45.7) as in the paper."""

FULL = Vessel(
    name="KVLCC2 full scale",
    Lpp=320.0,
    B=58.0,
    d=20.8,
    volume=312600.0,
    x_G=11.2,
    D_P=9.86,
    H_R=15.8,
    A_R=112.5,
    U0=15.5 * KNOT,
    rudder_rate=math.radians(2.32),
)
"""KVLCC2 full scale as in the paper."""

VESSELS: dict[str, Vessel] = {"L7": L7, "full": FULL}


def get_vessel(vessel: VesselName | Vessel) -> Vessel:
    """Return the :class:`Vessel` for ``'L7'``, ``'full'`` or a Vessel itself."""
    if isinstance(vessel, Vessel):
        return vessel
    try:
        return VESSELS[vessel]
    except KeyError:
        raise ValueError(f"unknown vessel {vessel!r}; use 'L7' or 'full'") from None


# --------------------------------------------------------------------------
# Forces
# --------------------------------------------------------------------------
def thrust_coefficient(J: float, coef: MMGCoefficients = MMGCoefficients()) -> float:
    """Open-water thrust coefficient K_T(J) = k0 + k1 J + k2 J^2, -."""
    return coef.k0 + coef.k1 * J + coef.k2 * J * J


def wake_factor(beta_P: float, coef: MMGCoefficients = MMGCoefficients()) -> float:
    """Return 1 - w_P for the geometric inflow angle beta_P (rad) at the propeller.

    1 - w_P = (1 - w_P0) [1 + (1 - exp(-C1 |beta_P|)) (C2 - 1)], C2 = 1.6 for
    beta_P > 0, 1.1 otherwise.  Equals 1 - w_P0 at beta_P = 0.
    """
    C2 = coef.C2_pos if beta_P > 0.0 else coef.C2_neg
    return (1.0 - coef.w_P0) * (1.0 + (1.0 - math.exp(-coef.C1 * abs(beta_P))) * (C2 - 1.0))


def forces(vessel: Vessel, u: float, v: float, r: float, delta: float, n: float) -> dict[str, float]:
    """All MMG force components and intermediate quantities at one state.

    Args:
        vessel: the ship.
        u: surge velocity, m/s (must be > 0).
        v: sway velocity at midships, m/s.
        r: yaw rate, rad/s.
        delta: rudder angle, rad.
        n: propeller rate, rev/s (> 0).

    Returns:
        dict with X_H, Y_H, N_H, X_P, X_R, Y_R, N_R (N, N m), X, Y, N (sums),
        and U, beta, v_nd, r_nd, beta_P, one_minus_wP, J_P, K_T, beta_R, gamma_R,
        u_R, v_R, U_R, alpha_R, F_N.
    """
    c = vessel.coef
    L, d, rho = vessel.Lpp, vessel.d, vessel.rho
    U = math.hypot(u, v)
    beta = math.atan2(-v, u)
    vn = v / U
    rn = r * L / U
    q = 0.5 * rho * L * d * U * U

    X_H = q * (-c.R0 + c.X_vv * vn * vn + c.X_vr * vn * rn + c.X_rr * rn * rn + c.X_vvvv * vn**4)
    Y_H = q * (
        c.Y_v * vn
        + c.Y_r * rn
        + c.Y_vvv * vn**3
        + c.Y_vvr * vn * vn * rn
        + c.Y_vrr * vn * rn * rn
        + c.Y_rrr * rn**3
    )
    N_H = q * L * (
        c.N_v * vn
        + c.N_r * rn
        + c.N_vvv * vn**3
        + c.N_vvr * vn * vn * rn
        + c.N_vrr * vn * rn * rn
        + c.N_rrr * rn**3
    )

    beta_P = beta - c.x_P * rn
    one_wP = wake_factor(beta_P, c)
    J_P = u * one_wP / (n * vessel.D_P)
    K_T = thrust_coefficient(J_P, c)
    X_P = (1.0 - c.t_P) * rho * n * n * vessel.D_P**4 * K_T

    eta = vessel.eta
    slip = math.sqrt(1.0 + 8.0 * K_T / (math.pi * J_P * J_P))
    u_R = c.epsilon * u * one_wP * math.sqrt(eta * (1.0 + c.kappa * (slip - 1.0)) ** 2 + (1.0 - eta))
    beta_R = beta - c.l_R * rn
    gamma_R = c.gamma_R_neg if beta_R < 0.0 else c.gamma_R_pos
    v_R = U * gamma_R * beta_R
    U_R2 = u_R * u_R + v_R * v_R
    alpha_R = delta - math.atan2(v_R, u_R)
    F_N = 0.5 * rho * vessel.A_R * U_R2 * c.f_alpha * math.sin(alpha_R)
    X_R = -(1.0 - c.t_R) * F_N * math.sin(delta)
    Y_R = -(1.0 + c.a_H) * F_N * math.cos(delta)
    N_R = -(c.x_R * L + c.a_H * c.x_H * L) * F_N * math.cos(delta)

    return {
        "X_H": X_H, "Y_H": Y_H, "N_H": N_H,
        "X_P": X_P,
        "X_R": X_R, "Y_R": Y_R, "N_R": N_R,
        "X": X_H + X_P + X_R, "Y": Y_H + Y_R, "N": N_H + N_R,
        "U": U, "beta": beta, "v_nd": vn, "r_nd": rn,
        "beta_P": beta_P, "one_minus_wP": one_wP, "J_P": J_P, "K_T": K_T,
        "beta_R": beta_R, "gamma_R": gamma_R,
        "u_R": u_R, "v_R": v_R, "U_R": math.sqrt(U_R2), "alpha_R": alpha_R, "F_N": F_N,
    }  # fmt: skip


class _Dynamics:
    """Fast right-hand side of the MMG equations for one vessel and propeller rate."""

    def __init__(self, vessel: Vessel, n: float) -> None:
        self.vessel = vessel
        self.n = n
        m, xG = vessel.m, vessel.x_G
        self.m11 = m + vessel.m_x
        self.m22 = m + vessel.m_y
        self.m23 = xG * m
        self.m33 = vessel.I_zG + xG * xG * m + vessel.J_z
        self.det = self.m22 * self.m33 - self.m23 * self.m23
        self.m_x_tot = m + vessel.m_x
        self.m_y_tot = m + vessel.m_y
        self.xGm = xG * m

    def accelerations(self, u: float, v: float, r: float, delta: float) -> tuple[float, float, float]:
        """Return (du/dt, dv/dt, dr/dt) in m/s^2, m/s^2, rad/s^2."""
        f = forces(self.vessel, u, v, r, delta, self.n)
        b1 = f["X"] + self.m_y_tot * v * r + self.xGm * r * r
        b2 = f["Y"] - self.m_x_tot * u * r
        b3 = f["N"] - self.xGm * u * r
        du = b1 / self.m11
        dv = (self.m33 * b2 - self.m23 * b3) / self.det
        dr = (self.m22 * b3 - self.m23 * b2) / self.det
        return du, dv, dr

    def rhs(self, delta_of_t: Callable[[float], float]) -> Callable[[float, np.ndarray], np.ndarray]:
        """ODE right-hand side for states [x0, y0, psi, u, v, r, s, B]."""

        def f(t: float, y: np.ndarray) -> np.ndarray:
            _, _, psi, u, v, r, _, _ = y
            du, dv, dr = self.accelerations(u, v, r, delta_of_t(t))
            cp, sp = math.cos(psi), math.sin(psi)
            return np.array(
                [
                    u * cp - v * sp,
                    u * sp + v * cp,
                    r,
                    du,
                    dv,
                    dr,
                    math.hypot(u, v),
                    math.atan2(-v, u),
                ]
            )

        return f


def accelerations(
    vessel: VesselName | Vessel, u: float, v: float, r: float, delta: float, n: float
) -> tuple[float, float, float]:
    """(du/dt, dv/dt, dr/dt) of the MMG equations, SI units (rudder angle in rad)."""
    return _Dynamics(get_vessel(vessel), n).accelerations(u, v, r, delta)


# --------------------------------------------------------------------------
# Propeller rate
# --------------------------------------------------------------------------
def surge_imbalance_at(vessel: VesselName | Vessel, n: float, U: float | None = None) -> float:
    """X_H + X_P (N) straight ahead at speed U (default U0) and rate n (rev/s)."""
    ves = get_vessel(vessel)
    f = forces(ves, ves.U0 if U is None else U, 0.0, 0.0, 0.0, n)
    return f["X_H"] + f["X_P"]


def balance_rps(vessel: VesselName | Vessel) -> float:
    """Propeller rate (rev/s) balancing straight-ahead surge at U0.

    Solves (1 - t_P) rho n^2 D^4 K_T(J) = 1/2 rho L d U0^2 R'_0 with
    J = U0 (1 - w_P0) / (n D_P) by brentq.
    """
    ves = get_vessel(vessel)
    c = ves.coef
    resistance = 0.5 * ves.rho * ves.Lpp * ves.d * ves.U0**2 * c.R0
    Va = ves.U0 * (1.0 - c.w_P0)

    def g(n: float) -> float:
        J = Va / (n * ves.D_P)
        return (1.0 - c.t_P) * ves.rho * n * n * ves.D_P**4 * thrust_coefficient(J, c) - resistance

    # lower bound: the rate at which K_T = 0 (no thrust); upper: generous
    disc = c.k1 * c.k1 - 4.0 * c.k2 * c.k0
    J0 = (-c.k1 - math.sqrt(disc)) / (2.0 * c.k2)
    n_lo = Va / (J0 * ves.D_P) * (1.0 + 1e-9)
    n_hi = n_lo * 100.0
    return brentq(g, n_lo, n_hi, xtol=1e-14, rtol=1e-14, maxiter=200)


# --------------------------------------------------------------------------
# Integration machinery
# --------------------------------------------------------------------------
@dataclass
class _Rudder:
    """Exact rate-limited rudder: from ``delta0`` at ``t0`` towards ``cmd``."""

    t0: float
    delta0: float
    cmd: float
    rate: float

    @property
    def t_reach(self) -> float:
        """Time at which the rudder reaches its command, s."""
        return self.t0 + abs(self.cmd - self.delta0) / self.rate

    def angle(self, t: float) -> float:
        """Rudder angle at time t, rad."""
        if t >= self.t_reach:
            return self.cmd
        return self.delta0 + math.copysign(self.rate * (t - self.t0), self.cmd - self.delta0)


def _event(fun: Callable[[float, np.ndarray], float], terminal: bool, direction: float) -> Callable:
    fun.terminal = terminal  # type: ignore[attr-defined]
    fun.direction = direction  # type: ignore[attr-defined]
    return fun


@dataclass
class _History:
    """Accumulated time history of a run."""

    t: list[np.ndarray] = field(default_factory=list)
    y: list[np.ndarray] = field(default_factory=list)
    delta: list[np.ndarray] = field(default_factory=list)

    def add(self, sol, rudder: _Rudder) -> None:
        t, y = sol.t, sol.y
        if self.t:  # drop the duplicated segment start
            t, y = t[1:], y[:, 1:]
        self.t.append(t)
        self.y.append(y)
        self.delta.append(np.array([rudder.angle(ti) for ti in t]))

    def as_dict(self) -> dict[str, np.ndarray]:
        t = np.concatenate(self.t)
        y = np.concatenate(self.y, axis=1)
        return {
            "t": t,
            "x": y[0],
            "y": y[1],
            "psi": y[2],
            "u": y[3],
            "v": y[4],
            "r": y[5],
            "delta": np.concatenate(self.delta),
        }


class _Runner:
    """Segment-wise integrator of one manoeuvre at constant propeller rate."""

    RTOL = 1e-9

    def __init__(self, vessel: Vessel, n: float, method: str = "DOP853") -> None:
        self.vessel = vessel
        self.dyn = _Dynamics(vessel, n)
        self.method = method
        L, U0 = vessel.Lpp, vessel.U0
        self.max_step = L / U0 / 50.0
        self.atol = 1e-10 * np.array([L, L, 1.0, U0, U0, U0 / L, L, 1.0])
        self.history = _History()

    def segment(
        self,
        rudder: _Rudder,
        y0: np.ndarray,
        t0: float,
        t1: float,
        events: Sequence[Callable],
    ):
        """Integrate from t0 to t1 (or a terminal event) with the given rudder."""
        sol = solve_ivp(
            self.dyn.rhs(rudder.angle),
            (t0, t1),
            y0,
            method=self.method,
            rtol=self.RTOL,
            atol=self.atol,
            max_step=self.max_step,
            events=list(events) if events else None,
        )
        if sol.status < 0:
            raise RuntimeError(f"integration failed: {sol.message}")
        self.history.add(sol, rudder)
        return sol


def _initial_state(vessel: Vessel) -> np.ndarray:
    return np.array([0.0, 0.0, 0.0, vessel.U0, 0.0, 0.0, 0.0, 0.0])


def _side_sign(side: Side) -> float:
    if side == "starboard":
        return 1.0
    if side == "port":
        return -1.0
    raise ValueError(f"side must be 'starboard' or 'port', not {side!r}")


# --------------------------------------------------------------------------
# Manoeuvres
# --------------------------------------------------------------------------
def turning(
    side: Side = "starboard",
    rudder_deg: float = 35.0,
    vessel: VesselName | Vessel = "L7",
    duration: float | None = None,
    n_rps: float | None = None,
    return_history: bool = False,
) -> dict:
    """Turning-circle manoeuvre from straight running at U0.

    Args:
        side: 'starboard' (rudder +rudder_deg) or 'port' (-rudder_deg).
        rudder_deg: rudder command magnitude, deg.
        vessel: 'L7', 'full' or a :class:`Vessel`.
        duration: run length, s.  Default: until the heading has changed by
            720 deg.  If given it must be long enough for 720 deg.
        n_rps: propeller rate, rev/s; default :func:`balance_rps`.
        return_history: also return the time history under key 'history'
            (dict of arrays t [s], x, y [m], psi [rad], u, v [m/s], r [rad/s],
            delta [rad]).

    Returns:
        dict with advance_L, transfer_L, tactical_diameter_L, turning_diameter_L,
        speed_ratio, drift_deg, yaw_rate_nd, n_rps, and t90_s, t180_s (times of
        the 90 and 180 deg heading changes, s).
    """
    ves = get_vessel(vessel)
    sgn = _side_sign(side)
    n = balance_rps(ves) if n_rps is None else float(n_rps)
    run = _Runner(ves, n)
    rudder = _Rudder(0.0, 0.0, sgn * math.radians(rudder_deg), ves.rudder_rate)

    targets = {90: math.pi / 2, 180: math.pi, 540: 3 * math.pi, 720: 4 * math.pi}
    hits: dict[int, tuple[float, np.ndarray]] = {}

    def make(target: float, terminal: bool) -> Callable:
        return _event(lambda t, y: sgn * y[2] - target, terminal, 1.0)

    ev_keys = list(targets)
    stop_at_720 = duration is None
    events = [make(targets[k], terminal=(k == 720 and stop_at_720)) for k in ev_keys]
    t_max = duration if duration is not None else 500.0 * ves.Lpp / ves.U0

    y, t = _initial_state(ves), 0.0
    bounds = [rudder.t_reach, t_max]
    for t_end in bounds:
        if t_end <= t:
            continue
        sol = run.segment(rudder, y, t, t_end, events)
        for k, te, ye in zip(ev_keys, sol.t_events, sol.y_events):
            if len(te) and k not in hits:
                hits[k] = (float(te[0]), np.asarray(ye[0]))
        t, y = float(sol.t[-1]), sol.y[:, -1]
        if sol.status == 1:
            break
    missing = [k for k in ev_keys if k not in hits]
    if missing:
        raise RuntimeError(f"heading change did not reach {missing} deg within {t_max:.1f} s")

    t90, y90 = hits[90]
    t180, y180 = hits[180]
    t540, y540 = hits[540]
    t720, y720 = hits[720]
    dt = t720 - t540
    U_mean = (y720[6] - y540[6]) / dt
    r_mean = (y720[2] - y540[2]) / dt
    beta_mean = (y720[7] - y540[7]) / dt
    L = ves.Lpp
    out = {
        "advance_L": float(y90[0] / L),
        "transfer_L": float(sgn * y90[1] / L),
        "tactical_diameter_L": float(sgn * y180[1] / L),
        "turning_diameter_L": float(2.0 * U_mean / abs(r_mean) / L),
        "speed_ratio": float(U_mean / ves.U0),
        "drift_deg": float(abs(math.degrees(beta_mean))),
        "yaw_rate_nd": float(abs(r_mean) * L / U_mean),
        "n_rps": n,
        "t90_s": t90,
        "t180_s": t180,
    }
    if return_history:
        out["history"] = run.history.as_dict()
    return out


def zigzag(
    angle_deg: float = 10.0,
    first: Side = "starboard",
    vessel: VesselName | Vessel = "L7",
    n_rps: float | None = None,
    duration: float | None = None,
    return_history: bool = False,
) -> dict:
    """Zig-zag manoeuvre angle/angle from straight running at U0.

    The rudder is commanded to +angle (starboard first; all signs mirrored for
    port first) at t = 0; when the heading change reaches +angle the command
    becomes -angle; when it reaches -angle it becomes +angle again, and so on.
    Switching instants and heading extremes (r = 0) are located by events.

    Args:
        angle_deg: rudder angle and switching heading, deg.
        first: 'starboard' or 'port'.
        vessel: 'L7', 'full' or a :class:`Vessel`.
        n_rps: propeller rate, rev/s; default :func:`balance_rps`.
        duration: run length, s.  Default: stop at the second heading extreme.
        return_history: also return the time history under key 'history'.

    Returns:
        dict with overshoot1_deg, overshoot2_deg (deg), t_extreme1_s,
        t_extreme2_s (s), psi_extreme1_deg, psi_extreme2_deg (signed, deg),
        t_switch_s (list of switching times, s) and n_rps.
    """
    ves = get_vessel(vessel)
    sgn = _side_sign(first)
    n = balance_rps(ves) if n_rps is None else float(n_rps)
    a = math.radians(angle_deg)
    run = _Runner(ves, n)

    cmd = sgn * a
    rudder = _Rudder(0.0, 0.0, cmd, ves.rudder_rate)
    y, t = _initial_state(ves), 0.0
    k = 0  # number of rudder reversals so far
    extremes: list[tuple[float, float]] = []
    switches: list[float] = []
    t_max = duration if duration is not None else 200.0 * ves.Lpp / ves.U0
    found_extreme_this_phase = False

    while t < t_max:
        s = math.copysign(1.0, cmd)
        events = [_event(lambda tt, yy, s=s: yy[2] - s * a, True, s)]
        watch_extreme = k >= 1 and not found_extreme_this_phase
        if watch_extreme:
            last = duration is None and len(extremes) == 1
            events.append(_event(lambda tt, yy: yy[5], last, s))
        t_end = min(rudder.t_reach if rudder.t_reach > t else t_max, t_max)
        sol = run.segment(rudder, y, t, t_end, events)
        if watch_extreme and len(sol.t_events[1]):
            extremes.append((float(sol.t_events[1][0]), float(sol.y_events[1][0][2])))
            found_extreme_this_phase = True
        t, y = float(sol.t[-1]), sol.y[:, -1]
        if duration is None and len(extremes) >= 2:
            break
        if len(sol.t_events[0]):  # heading reached the switching angle
            t, y = float(sol.t_events[0][0]), np.asarray(sol.y_events[0][0])
            switches.append(t)
            cmd = -cmd
            rudder = _Rudder(t, rudder.angle(t), cmd, ves.rudder_rate)
            k += 1
            found_extreme_this_phase = False
    if len(extremes) < 2:
        raise RuntimeError("zig-zag did not reach its second heading extreme")

    (t1, psi1), (t2, psi2) = extremes[0], extremes[1]
    out = {
        "overshoot1_deg": math.degrees(sgn * psi1 - a),
        "overshoot2_deg": math.degrees(-sgn * psi2 - a),
        "t_extreme1_s": t1,
        "t_extreme2_s": t2,
        "psi_extreme1_deg": math.degrees(psi1),
        "psi_extreme2_deg": math.degrees(psi2),
        "t_switch_s": switches,
        "n_rps": n,
    }
    if return_history:
        out["history"] = run.history.as_dict()
    return out


def trajectory(
    rudder_deg: float,
    duration: float,
    vessel: VesselName | Vessel = "L7",
    n_rps: float | None = None,
) -> dict[str, np.ndarray]:
    """Time history for a constant rudder command (rate-limited from 0 at t = 0).

    Args:
        rudder_deg: rudder command, deg (> 0 starboard).
        duration: run length, s.
        vessel: 'L7', 'full' or a :class:`Vessel`.
        n_rps: propeller rate, rev/s; default :func:`balance_rps`.

    Returns:
        dict of arrays t [s], x, y [m], psi [rad], u, v [m/s], r [rad/s],
        delta [rad] at the integrator's steps.
    """
    ves = get_vessel(vessel)
    n = balance_rps(ves) if n_rps is None else float(n_rps)
    run = _Runner(ves, n)
    rudder = _Rudder(0.0, 0.0, math.radians(rudder_deg), ves.rudder_rate)
    y, t = _initial_state(ves), 0.0
    for t_end in (min(rudder.t_reach, duration), duration):
        if t_end <= t:
            continue
        sol = run.segment(rudder, y, t, t_end, [])
        t, y = float(sol.t[-1]), sol.y[:, -1]
    return run.history.as_dict()


# --------------------------------------------------------------------------
# Script
# --------------------------------------------------------------------------
def _table() -> None:
    """Print the balancing rates and all manoeuvre indices for L7 and full scale."""
    for name in ("L7", "full"):
        ves = VESSELS[name]
        n = balance_rps(ves)
        f = forces(ves, ves.U0, 0.0, 0.0, 0.0, n)
        print(f"\n=== {ves.name}: U0 = {ves.U0:.4f} m/s, balancing n = {n:.4f} rps "
              f"({n * 60:.2f} rpm), J = {f['J_P']:.4f}, K_T = {f['K_T']:.4f}, "
              f"X_H = {f['X_H']:.4g} N")  # fmt: skip
        print(f"{'turning 35 deg':<16}{'advance':>9}{'transfer':>9}{'tactical':>9}"
              f"{'diameter':>9}{'U/U0':>7}{'drift':>7}{'r_nd':>7}{'t90 s':>9}{'t180 s':>9}")
        for side in ("starboard", "port"):
            res = turning(side, 35.0, ves)
            print(f"{side:<16}{res['advance_L']:9.3f}{res['transfer_L']:9.3f}"
                  f"{res['tactical_diameter_L']:9.3f}{res['turning_diameter_L']:9.3f}"
                  f"{res['speed_ratio']:7.3f}{res['drift_deg']:7.2f}{res['yaw_rate_nd']:7.3f}"
                  f"{res['t90_s']:9.2f}{res['t180_s']:9.2f}")
        print(f"{'zig-zag':<16}{'OS1 deg':>9}{'OS2 deg':>9}{'t_ext1 s':>10}{'t_ext2 s':>10}")
        for ang in (10.0, 20.0):
            for first in ("starboard", "port"):
                res = zigzag(ang, first, ves)
                label = f"{ang:.0f}/{ang:.0f} {first}"
                print(f"{label:<16}{res['overshoot1_deg']:9.3f}{res['overshoot2_deg']:9.3f}"
                      f"{res['t_extreme1_s']:10.2f}{res['t_extreme2_s']:10.2f}")


if __name__ == "__main__":
    _table()
