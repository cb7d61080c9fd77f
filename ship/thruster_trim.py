"""The settled tow with the bow thruster's help, for the ships whose rudder alone cannot hold it (ship.trim).

ship.trim balances the mean weather with heading, rudder and propeller rate, the thruster idle. A rudder with less
authority at a large crab (the MMG 2015 rudder's flow straightening, alpha_R = delta - gamma_R beta_R, at the 68 deg
crab of a BF 9 stern-quartering sea) can need more than its 35 deg: then no rudder-only balance exists, though a
trawler in that weather holds its tow with the thruster pushing the bow. This module finds that balance
(``settle_with_thruster``: ship.trim.settle first, this for the ships it leaves unsettled).

Unknowns per ship: drift (heading less the flow direction through the water, rad), rudder delta (rad), propeller
rate n (rev/s), thruster azimuth (rad, clockwise from ahead) and effective thrust T (N). Equations: du/dt = dv/dt =
dr/dt = 0 at r = 0 (ShipModel.derivatives, the plant's force code with the PTO share of ship.thruster); the ground
velocity and the gear's place astern are ship.trim's (they do not depend on the unknowns). Bounds: |delta| <= the
rudder's limit, n in the allowed range, 0 <= T <= the thruster's limit, engine load L <= the torque limit. Of the
balances, the one with the least (delta / delta_max)^2 + (T / T_max)^2: each actuator as far from its stop as the
other, so both keep room for the gusts (a balance at the rudder's stop is no trim a skipper would hold).

Solved by IPOPT (one small NLP per ship, from four starts: the thrust pushing the bow either way, with a little or
more rudder; the best converged one). Used only where ship.trim finds nothing: the default trawler never (none of
20,000 random BF 9 draws), the MMG rudder's BF 9 quartering and crossed seas (tests/test_thruster_trim.py).
"""
from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import casadi as ca
import numpy as np

from .integrator import as_mapping
from .layout import ENVIRONMENT, IDX, STATE
from .model import ShipModel
from .overload import engine_load_ratio
from .trim import _KNOWN, SETTLE_METHODS, Trim, _known_at, _trim_state, settle
from .xp import casadi_ops, numpy_ops, wrap_angle

UNKNOWNS = ("drift", "delta", "n", "azimuth", "thrust")
RESIDUAL_TOLERANCE = 1e-6  # m/s^2 (surge, sway) and rad/s^2 x Lpp (yaw): as ship.trim's
# the starts (drift rad, delta as a fraction of its limit, azimuth rad, T as a fraction of its limit)
STARTS = ((0.0, 0.3, math.pi / 2, 0.5), (0.0, -0.3, -math.pi / 2, 0.5), (0.2, 0.6, math.pi / 2, 0.2), (-0.2, -0.6, -math.pi / 2, 0.2))


@lru_cache(maxsize=8)
def _problem(model: ShipModel):
    """The parametric NLP of a model (IPOPT) and the residual function, (z, known, p) -> (residual (3,), L)."""
    z = ca.SX.sym("z", len(UNKNOWNS))
    known = ca.SX.sym("known", len(_KNOWN))  # ship.trim's known inputs; psi0 is the flow direction through the water
    p = ca.SX.sym("p", len(ENVIRONMENT))
    drift, delta, n, azimuth, thrust = ca.vertsplit(z)
    k = as_mapping(_KNOWN, ca.vertsplit(known))
    s = _trim_state(casadi_ops, model, k["psi0"] + drift, delta, n, k)
    s.update(azimuth=azimuth, thrust=thrust)
    env = as_mapping(ENVIRONMENT, ca.vertsplit(p))
    d = model.derivatives(casadi_ops, s, env)
    residual = ca.vertcat(d["u"], d["v"], d["r"] * model.lpp)
    load = engine_load_ratio(model, model.forces(casadi_ops, s, env), drift)
    th = model.thruster
    effort = (delta / model.limits.rudder_max) ** 2 + (thrust / th.command_limit) ** 2
    nlp = {"x": z, "p": ca.vertcat(known, p), "f": effort, "g": ca.vertcat(residual, load)}
    opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.max_iter": 300, "ipopt.tol": 1e-10,
            "ipopt.constr_viol_tol": 1e-9, "ipopt.bound_relax_factor": 0.0}  # the thrust stays >= 0: its PTO power has T^1.5
    return ca.nlpsol("thruster_trim", "ipopt", nlp, opts), ca.Function("thruster_trim_residual", [z, known, p], [residual, load])


def assist(model: ShipModel, known: np.ndarray, env: np.ndarray, lo: float, hi: float, limit: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Thruster-assisted balances of ships with ship.trim's ``known`` inputs (N, 7; the flow direction in column 4)
    in ``env`` (N, len(ENVIRONMENT)), rpm within [lo, hi] rev/s, engine load at most ``limit``: the unknowns (N, 5)
    in UNKNOWNS order (NaN where none), whether each ship found one (N,) bool, the engine load there and the largest
    acceleration left (N,; m/s^2, yaw as r_dot Lpp)."""
    if model.thruster is None:
        raise ValueError(f"vessel '{model.cfg.name}' has no thruster to assist the trim")
    solver, residual_function = _problem(model)
    th, rudder = model.thruster, model.limits.rudder_max
    lbx = [-math.pi / 2, -rudder, lo, -2 * math.pi, 0.0]
    ubx = [math.pi / 2, rudder, hi, 2 * math.pi, th.command_limit]
    out = np.full((known.shape[0], len(UNKNOWNS)), math.nan)
    found = np.zeros(known.shape[0], dtype=bool)
    loads, residuals = np.full(known.shape[0], math.nan), np.full(known.shape[0], math.inf)
    for i in range(known.shape[0]):
        best = None
        for drift, rudder_share, azimuth, thrust_share in STARTS:
            x0 = [drift, rudder_share * rudder, 0.5 * (lo + hi), azimuth, thrust_share * th.command_limit]
            sol = solver(x0=x0, p=np.concatenate([known[i], env[i]]), lbx=lbx, ubx=ubx,
                         lbg=[0.0, 0.0, 0.0, -math.inf], ubg=[0.0, 0.0, 0.0, limit])
            z = np.asarray(sol["x"]).ravel()
            res, load = (np.asarray(v).ravel() for v in residual_function(z, known[i], env[i]))
            ok = (np.isfinite(z).all() and np.abs(res).max() <= RESIDUAL_TOLERANCE and float(load[0]) <= limit * (1 + 1e-9))
            if ok and (best is None or float(sol["f"]) < best[0]):
                best = (float(sol["f"]), z, float(load[0]), float(np.abs(res).max()))
        if best is not None:
            out[i], found[i], loads[i], residuals[i] = best[1], True, best[2], best[3]
    return out, found, loads, residuals


def assisted_state(model: ShipModel, known: np.ndarray, z: np.ndarray, env: np.ndarray) -> np.ndarray:
    """The STATE rows (N, len(STATE)) of balances ``z`` (N, 5, from ``assist``), the governor holding their load."""
    s = _trim_state(numpy_ops, model, known[:, 4] + z[:, 0], z[:, 1], z[:, 2], as_mapping(_KNOWN, list(known.T)))
    state = np.column_stack([np.broadcast_to(s[name], z.shape[:1]) for name in STATE])
    state[:, IDX["azimuth"]], state[:, IDX["thrust"]] = z[:, 3], z[:, 4]
    return model.balance_governor(state, env)


def settle_with_thruster(model: ShipModel, course: np.ndarray, speed: float, env: np.ndarray,
                         rpm_range: tuple[float, float] | None = None, torque_limit: float | None = None) -> Trim:
    """ship.trim.settle, and for the ships it leaves unsettled the thruster-assisted balance at ``speed`` (m/s
    through the water; method ``thruster`` in Trim.method, the thruster's azimuth and thrust in the state). The same
    arguments as settle; a vessel without a thruster gets settle's answer."""
    trim = settle(model, course, speed, env, rpm_range, torque_limit)
    redo = np.flatnonzero(~trim.settled)
    if model.thruster is None or not redo.size:
        return trim
    course = np.asarray(course, dtype=np.float64).reshape(-1)
    env = np.ascontiguousarray(env, dtype=np.float64)
    lo, hi = rpm_range if rpm_range is not None else (0.0, model.limits.n_max)
    limit = math.inf if torque_limit is None else float(torque_limit)
    known = _known_at(model, course[redo], np.full(redo.size, speed), env[redo], np.full(redo.size, 0.5 * (lo + hi)))
    z, found, loads, residuals = assist(model, known, env[redo], lo, hi, limit)
    if not found.any():
        return trim
    ships, known, z = redo[found], known[found], z[found]
    out = {f.name: np.array(getattr(trim, f.name)) for f in dataclasses.fields(Trim)}  # copies
    out["state"][ships] = assisted_state(model, known, z, env[ships])
    out["settled"][ships], out["residual"][ships], out["speed"][ships] = True, residuals[found], speed
    out["torque_ratio"][ships], out["drift_deg"][ships] = loads[found], np.degrees(wrap_angle(numpy_ops, z[:, 0]))
    out["method"][ships] = SETTLE_METHODS.index("thruster")
    return Trim(**out)
