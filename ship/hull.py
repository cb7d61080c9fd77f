"""Hull forces: the MMG cubic model (Yasukawa & Yoshimura 2015) and its cross-flow extension.

Both models return (X_H, Y_H, N_H) in N and N m, body axes at midships, from the velocities
through the water u_r, v_r (m/s) and the yaw rate r (rad/s) (physics.md sections 2-3).

``mmg_cubic`` is the published model, exactly: it is fitted for |beta| up to about 20 deg and is
singular at U = 0 (only a tiny regularisation of U keeps 0/0 away).

``crossflow`` keeps the linear terms dimensional (finite at U = 0) and carries the nonlinear part by a
cross-flow drag integral over the length, Y_cf = -1/2 rho d Int C_D(x) v_l^3 / U_l dx with
v_l = v + x r and U_l = sqrt(u^2 + v_l^2). For small drift this integrand is v_l^3 / U, so it has
the form of the cubic model's nonlinear terms; the sectional drag C_D(x) >= 0 is fitted (non-negative
least squares) so that the model reproduces the cubic model's forces over |beta| <= 20 deg,
|r'| <= 0.4. At beta = 90 deg it becomes the classical cross-flow drag |v| v, at U = 0 it vanishes, and
the integral always dissipates energy. Damping-type linear terms (Y'_v, N'_r) scale with U, the
Munk-type ones (N'_v, Y'_r) with u, so they change sign going astern as an ideal-fluid moment does.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls
from scipy.special import comb

from .configbase import ConfigError
from .registry import Registry

# Regularisation of the speed in denominators (m/s): far below any speed a manoeuvre is run at.
SPEED_EPS = 1e-6


def ittc1957_cf(xp, reynolds):
    """ITTC 1957 friction line C_F = 0.075 / (log10 Re - 2)^2; Re is held >= 1e5 so it stays finite at rest."""
    re = xp.fmax(reynolds, 1e5)
    lg = xp.log10(re) - 2.0
    return 0.075 / (lg * lg)


RESISTANCE: Registry = Registry("resistance")


@RESISTANCE.register("r0")
def _r0(cfg, hull):
    """Constant R'_0: returns the non-dimensional resistance coefficient (by 1/2 rho L d U^2)."""
    return lambda xp, speed: 0.0 * speed + cfg.r0


@RESISTANCE.register("ittc1957")
def _ittc(cfg, hull):
    """Paper 004 eq 5 as a coefficient by 1/2 rho L d u^2: S/(L d) [(1 + k) C_F + dC_F]."""
    if hull.wetted_surface is None:  # the vessel schema refuses this too; a config built past it must not get R = 0
        raise ConfigError("hull.resistance model 'ittc1957' needs key 'hull.wetted_surface_m2' (the hull's wetted "
                          "surface S in m^2, the area of the ITTC 1957 frictional resistance)")
    area_ratio = hull.wetted_surface / (hull.lpp * hull.draught)
    nu, lpp = hull.viscosity, hull.lpp

    def coefficient(xp, speed):
        return area_ratio * ((1.0 + cfg.form_factor) * ittc1957_cf(xp, xp.abs(speed) * lpp / nu) + cfg.delta_cf)

    return coefficient


@dataclass(frozen=True)
class HullGeometry:
    """Main dimensions (m), wetted surface (m^2; None when the vessel gives none), water density (kg/m^3) and
    kinematic viscosity (m^2/s)."""

    lpp: float
    draught: float
    wetted_surface: float | None
    density: float
    viscosity: float


def _cubic_terms(d, vp, rp):
    """Non-dimensional nonlinear cubic terms Y', N' (without the linear ones)."""
    y = d.Y_vvv * vp**3 + d.Y_vvr * vp**2 * rp + d.Y_vrr * vp * rp**2 + d.Y_rrr * rp**3
    n = d.N_vvv * vp**3 + d.N_vvr * vp**2 * rp + d.N_vrr * vp * rp**2 + d.N_rrr * rp**3
    return y, n


class MmgCubicHull:
    """The MMG standard hull model, as published."""

    def __init__(self, cfg, geometry: HullGeometry) -> None:
        self.d = cfg.derivatives
        self.g = geometry
        self.resistance = RESISTANCE.get(cfg.resistance.model)(cfg.resistance, geometry)

    def forces(self, xp, u, v, r):
        g, d = self.g, self.d
        U2 = u * u + v * v
        U = xp.sqrt(U2 + SPEED_EPS**2)
        vp, rp = v / U, r * g.lpp / U
        q = 0.5 * g.density * g.lpp * g.draught * U2
        X = q * (-self.resistance(xp, U) + d.X_vv * vp**2 + d.X_vr * vp * rp + d.X_rr * rp**2 + d.X_vvvv * vp**4)
        y_nl, n_nl = _cubic_terms(d, vp, rp)
        Y = q * (d.Y_v * vp + d.Y_r * rp + y_nl)
        N = q * g.lpp * (d.N_v * vp + d.N_r * rp + n_nl)
        return X, Y, N


def _bernstein(degree: int, j: int, xi: np.ndarray) -> np.ndarray:
    t = 0.5 * (xi + 1.0)
    return comb(degree, j) * t**j * (1.0 - t) ** (degree - j)


# Fit domain of the sectional drag: where the cubic model is valid (paper 004's PMM range and a margin).
FIT_DRIFT_DEG = 20.0
FIT_YAW_ND = 0.4
# N' is about a third of Y' over that domain: weight its rows so both count alike in the fit.
FIT_MOMENT_WEIGHT = 3.0


def fit_sectional_drag(d, degree: int, points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Fit C_D(xi) >= 0 (xi = 2x/L) so the cross-flow model reproduces the cubic model's forces at small drift.

    Both the cubic model and the cross-flow integral are evaluated on a grid of drift angles
    |beta| <= 20 deg and yaw rates |r'| <= 0.4 at unit speed; C_D(xi) is a non-negative combination of
    Bernstein polynomials (so C_D >= 0 everywhere), found by non-negative least squares on the difference
    between the cubic model's Y', N' and the dimensional linear terms of the cross-flow model (which the
    integral has to carry). Returns (quadrature nodes, weights, C_D at the nodes, rms misfit in Y', N').
    """
    betas = np.radians(np.linspace(-FIT_DRIFT_DEG, FIT_DRIFT_DEG, 17))
    yaws = np.linspace(-FIT_YAW_ND, FIT_YAW_ND, 9)
    B, R = (a.ravel() for a in np.meshgrid(betas, yaws))
    u, v, r = np.cos(B), -np.sin(B), R  # unit speed, unit length: v = v', r = r'
    y_nl, n_nl = _cubic_terms(d, v, r)
    # target: cubic model minus the cross-flow model's linear terms (Y'_v v U + Y'_r r u, N'_v v u + N'_r r U)
    y_target = d.Y_v * v + d.Y_r * r + y_nl - (d.Y_v * v + d.Y_r * r * u)
    n_target = d.N_v * v + d.N_r * r + n_nl - (d.N_v * v * u + d.N_r * r)
    nodes, weights = np.polynomial.legendre.leggauss(32)
    x = 0.5 * nodes  # x / L
    vl = v[:, None] + x[None, :] * r[:, None]
    integrand = vl**3 / np.sqrt(u[:, None] ** 2 + vl**2)  # per unit C_D, by 1/2 rho L d U^2 after the 1/2 below
    basis = np.array([_bernstein(degree, j, nodes) for j in range(degree + 1)])
    Ay = -0.5 * (integrand * weights) @ basis.T
    An = -0.5 * (integrand * weights * x) @ basis.T
    A = np.vstack([Ay, FIT_MOMENT_WEIGHT * An])
    b = np.concatenate([y_target, FIT_MOMENT_WEIGHT * n_target])
    coeffs, _ = nnls(A, b)
    misfit = float(np.sqrt(np.mean((A @ coeffs - b) ** 2)))
    q_nodes, q_weights = np.polynomial.legendre.leggauss(points)
    cd = np.array([_bernstein(degree, j, q_nodes) for j in range(degree + 1)]).T @ coeffs
    return q_nodes, q_weights, cd, misfit


class CrossflowHull:
    """Linear MMG terms kept dimensional plus a fitted cross-flow drag integral (see module docstring)."""

    def __init__(self, cfg, geometry: HullGeometry) -> None:
        self.d = cfg.derivatives
        self.g = geometry
        self.resistance = RESISTANCE.get(cfg.resistance.model)(cfg.resistance, geometry)
        nodes, weights, cd, misfit = fit_sectional_drag(cfg.derivatives, cfg.crossflow.basis_degree, cfg.crossflow.quadrature_points)
        self.stations = [float(s) for s in 0.5 * geometry.lpp * nodes]  # x of each station, m
        self.station_weights = [float(w) for w in weights * cd]  # C_D(xi) dxi
        self.fit_rms = misfit

    def forces(self, xp, u, v, r):
        g, d = self.g, self.d
        L = g.lpp
        U = xp.sqrt(u * u + v * v + SPEED_EPS**2)
        half = 0.5 * g.density * g.draught
        # Resistance acts on the surge speed (paper 004 eq 5), sign following u.
        X = -half * L * self.resistance(xp, u) * u * xp.abs(u)
        X = X + half * L * (d.X_vv * v * v + d.X_vr * v * r * L + d.X_rr * (r * L) ** 2 + d.X_vvvv * v**4 / (U * U))
        Y = half * L * (d.Y_v * v * U + d.Y_r * r * L * u)
        N = half * L * L * (d.N_v * v * u + d.N_r * r * L * U)
        y_cf = 0.0 * u
        n_cf = 0.0 * u
        for x, w in zip(self.stations, self.station_weights):
            vl = v + x * r
            f = w * vl * vl * vl / xp.sqrt(u * u + vl * vl + SPEED_EPS**2)
            y_cf = y_cf + f
            n_cf = n_cf + x * f
        # Int over x = (L/2) Int over xi
        Y = Y - half * 0.5 * L * y_cf
        N = N - half * 0.5 * L * n_cf
        return X, Y, N


HULLS: Registry = Registry("hull")
HULLS.register("mmg_cubic")(MmgCubicHull)
HULLS.register("crossflow")(CrossflowHull)


def build_hull(cfg, density: float, viscosity: float):
    """The hull model of a vessel's hull section (``cfg``, ship.config.HullConfig) in water of ``density`` (kg/m^3)
    and kinematic ``viscosity`` (m^2/s)."""
    geometry = HullGeometry(
        lpp=cfg.lpp_m,
        draught=cfg.draught_m,
        wetted_surface=cfg.wetted_surface_m2,
        density=density,
        viscosity=viscosity,
    )
    return HULLS.get(cfg.model)(cfg, geometry)
