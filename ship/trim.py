"""Settled trawling: the steady straight-line state of a ship in its mean weather.

A trawler that has been towing along a line for a while is in balance with its weather: it moves over the
ground along the line's course at the trawling speed through the water, not turning; its heading is crabbed
into the weather by the drift angle at which the hull's lift balances the side loads, the rudder holds the
yaw moment left over, the propeller rate the surge force, and the gear streams astern in the water's flow at
the steady tow's distance. This module finds that state.

Unknowns per ship: heading psi (rad), rudder angle delta (rad) and propeller rate n (rev/s), the thruster
idle. Equations: du/dt = dv/dt = dr/dt = 0 at r = 0 (ShipModel.derivatives, the plant's own force code).
Known: the ground velocity g, along the course with |g - c| = V through the water (c the current), so the
water's flow past the ship, and with it the gear's place astern of the towing point (the trawl's
``initial_distance`` along -(g - c)/V) and the gear's velocity (g), do not depend on the unknowns.

The solve is a Newton iteration with limited steps, unrolled a fixed number of times into one CasADi
expression and compiled (ship.codegen), so a batch of ships settles in one call, started from no drift.

In following and stern-quartering weather of BF 9 (3.6 % of the task's random BF 9 draws, none of BF 6-8) that
iteration does not converge: the rudder and the warp both act at the stern, so the side load is held by the hull's
lift alone, and the sway acceleration is nearly flat in the drift angle about zero; its nearest sign change is at crabs
of 13-51 deg (median 33; ship.studies.settled_fraction). For the ships the first solve leaves unsettled a second,
slower solve scans the drift angle (SCAN_DRIFT_DEG): at each drift it solves the surge and yaw balance for rudder
and rpm (a 2 x 2 Newton iteration on the compiled residual and Jacobian), and refines the sign changes of the sway
acceleration (and the drifts where it is least) nearest the preferred drift with the full Newton iteration. The
speed rules below are applied the same way, each trial speed solved from the balance at the last one (the Newton
iteration, CONTINUATION_DEG) or, where that moves away, by a new scan. A balance that would need the rudder exactly
amidships does not exist in the model (the slipstream factor K_2 switches with the rudder's side, ship.rudder: a
step in the yaw moment); such a near balance (NEAR_RESIDUAL) steers the speed search but is never the answer.
``Trim.method`` says which solve settled a ship; the ships the first solve settles keep its answer bit for bit.

A ship whose balance needs more rudder than the vessel has, or a propeller rate outside the allowed range, or
that neither solve converges for, is reported as not settled (``Trim.settled``); the state returned for it is
then the last iterate, clamped to the limits, which the caller should not use as an equilibrium.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from .cache import cache_stem
from .codegen import compile_batch
from .integrator import as_mapping
from .layout import ENV_IDX, ENVIRONMENT, STATE
from .model import ShipModel
from .overload import engine_load_ratio
from .xp import casadi_ops, numpy_ops, wrap_angle

NEWTON_ITERATIONS = 40
MAX_STEP = (0.08, 0.08, 0.15)  # rad, rad, rev/s: the largest change of an unknown in the first Newton iteration
STEP_DECAY = 0.94  # and in iteration k, MAX_STEP x STEP_DECAY^k
N_FLOOR = 0.2  # rev/s: the lowest propeller rate an iterate takes
RESIDUAL_TOLERANCE = 1e-6  # m/s^2 (surge, sway) and rad/s^2 x Lpp (yaw): accelerations left at the trim
# known inputs of the compiled solve, per ship: ground velocity (north, east, m/s), gear offset from the towing
# point (north, east, m), initial guess of the unknowns
_KNOWN = ("g_north", "g_east", "gear_dn", "gear_de", "psi0", "delta0", "n0")


@dataclass(frozen=True)
class Trim:
    """Settled states of a batch of ships (arrays over ships)."""

    state: np.ndarray  # (N, len(STATE)): the settled state at the origin (x = y = 0), actuators at their trim
    settled: np.ndarray  # (N,) bool: converged, rudder within its limit and rpm within the allowed range
    residual: np.ndarray  # (N,) largest remaining acceleration (m/s^2; yaw as r_dot Lpp)
    drift_deg: np.ndarray  # (N,) heading minus the direction of the velocity through the water (deg, > 0: bow to starboard)
    speed: np.ndarray  # (N,) speed through the water the ship settled at (m/s)
    torque_ratio: np.ndarray  # (N,) shaft torque over its rating at the trim
    method: np.ndarray | None = None  # (N,) int: index into SETTLE_METHODS of the solve that settled the ship


# Trim.method: not settled, the compiled Newton, the drift scan, the thruster-assisted balance (ship.thruster_trim)
SETTLE_METHODS = ("none", "newton", "drift_scan", "thruster")


def current_across(course: np.ndarray, current_north: np.ndarray, current_east: np.ndarray) -> np.ndarray:
    """The current's component across ``course`` (rad), m/s, > 0 to starboard of it."""
    return -current_north * np.sin(course) + current_east * np.cos(course)


def ground_velocity(course: np.ndarray, speed, current_north: np.ndarray, current_east: np.ndarray) -> np.ndarray:
    """Ground velocity (N, 2) (north, east, m/s) along ``course`` (rad) that is ``speed`` (m/s, scalar or (N,)) through
    the water.

    g = s t with |s t - c| = V: s = c.t + sqrt(V^2 - (c.n)^2). ValueError where the current across the course is as
    fast as the ship (no ground velocity along the course exists)."""
    t_n, t_e = np.cos(course), np.sin(course)
    along = current_north * t_n + current_east * t_e
    across = current_across(course, current_north, current_east)
    if np.any(np.abs(across) >= speed):
        k = int(np.argmax(np.abs(across) - speed))
        raise ValueError(f"a current of {abs(across[k]):.2f} m/s across the course is not slower than the "
                         f"{np.broadcast_to(speed, across.shape)[k]:.2f} m/s through the water: no ground track along "
                         "the course")
    s = along + np.sqrt(speed * speed - across * across)
    return np.column_stack([s * t_n, s * t_e])


def _trim_state(xp, model: ShipModel, psi, delta, n, k: dict) -> dict:
    """The STATE (by name, in xp) of a ship at the origin heading ``psi`` with rudder ``delta`` and rate ``n``, moving
    with the ground velocity of ``k`` (_KNOWN by name) and its gear streamed at the offset of ``k``."""
    c, sn = xp.cos(psi), xp.sin(psi)
    s = {name: 0.0 * psi for name in STATE}
    s.update(psi=psi, delta=delta + 0.0 * psi, n=n + 0.0 * psi, n_ref=n + 0.0 * psi, n_2=n + 0.0 * psi,
             u=k["g_north"] * c + k["g_east"] * sn, v=-k["g_north"] * sn + k["g_east"] * c)
    if model.trawl is not None:
        tx, ty = model.trawl.tow_point(xp, 0.0, 0.0, psi)
        s.update(gear_x=tx + k["gear_dn"], gear_y=ty + k["gear_de"])
        if "gear_vx" in model.trawl.states:  # a gear with inertia moves with the ship
            s.update(gear_vx=k["g_north"] + 0.0 * psi, gear_vy=k["g_east"] + 0.0 * psi)
    return s


def _residual_function(model: ShipModel) -> ca.Function:
    """(z = (psi, delta, n), known, p) -> (residual (3,), Jacobian (3, 3), Q / Q_rated) of the trim equations."""
    z = ca.SX.sym("z", 3)
    known = ca.SX.sym("k", len(_KNOWN))
    p = ca.SX.sym("p", len(ENVIRONMENT))
    psi, delta, n = ca.vertsplit(z)
    s = _trim_state(casadi_ops, model, psi, delta, n, as_mapping(_KNOWN, ca.vertsplit(known)))
    d = model.derivatives(casadi_ops, s, as_mapping(ENVIRONMENT, ca.vertsplit(p)))
    residual = ca.vertcat(d["u"], d["v"], d["r"] * model.lpp)
    torque = engine_load_ratio(model, model.forces(casadi_ops, s, as_mapping(ENVIRONMENT, ca.vertsplit(p))), psi)
    return ca.Function("trim_residual", [z, known, p], [residual, ca.jacobian(residual, z), torque])


def _solve(a: ca.SX, b: ca.SX) -> ca.SX:
    """x with a x = b for a 3 x 3 system, by Cramer's rule (no pivoting: the trim Jacobian is well conditioned)."""
    det = ca.det(a)
    cols = []
    for j in range(3):
        aj = ca.horzcat(*[b if i == j else a[:, i] for i in range(3)])
        cols.append(ca.det(aj) / det)
    return ca.vertcat(*cols)


def _newton_function(model: ShipModel) -> ca.Function:
    """(known, unused, p) -> (psi, delta, n, max |residual|, Q / Q_rated): the unrolled, step-limited Newton iteration."""
    res = _residual_function(model)
    known = ca.SX.sym("k", len(_KNOWN))
    unused = ca.SX.sym("unused", 1)
    p = ca.SX.sym("p", len(ENVIRONMENT))
    z = known[4:7]
    limit = ca.DM(MAX_STEP)
    # the iterates stay where the model is defined and the answer can lie: the propeller turning ahead (a balance
    # below the allowed rpm is searched at a higher speed), the rudder a little past its stops
    lower = ca.DM([-ca.inf, -model.limits.rudder_max - 0.2, N_FLOOR])
    upper = ca.DM([ca.inf, model.limits.rudder_max + 0.2, 1.2 * model.limits.n_max])
    for k in range(NEWTON_ITERATIONS):
        r, jac, _ = res(z, known, p)
        step = _solve(jac, r)
        reach = limit * STEP_DECAY**k  # shrinking: a Newton iteration that cycles between two points settles between them
        z = ca.fmin(ca.fmax(z - ca.fmin(ca.fmax(step, -reach), reach), lower), upper)
    r, _, torque = res(z, known, p)
    return ca.Function("trim_newton", [known, unused, p], [ca.vertcat(z, ca.mmax(ca.fabs(r)), torque)], ["x", "u", "p"], ["z"])


@lru_cache(maxsize=8)
def _compiled(model: ShipModel):
    return compile_batch([_newton_function(model)], cache_stem("trawlgym_trim", model.cfg.name, model.options.tag))[0]


def _current(model: ShipModel, env: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The current (north, east, m/s) in the kinematics: the environment's, or none with the current as a load."""
    if model.options.current == "relative_velocity":
        return env[:, ENV_IDX["current_north"]], env[:, ENV_IDX["current_east"]]
    return np.zeros(env.shape[0]), np.zeros(env.shape[0])


def _flow(model: ShipModel, known: np.ndarray, env: np.ndarray) -> np.ndarray:
    """The direction (rad) of the ships' velocity through the water, from the ground velocities in ``known``."""
    cn, ce = _current(model, env)
    return np.arctan2(known[:, 1] - ce, known[:, 0] - cn)


def _known_at(model: ShipModel, course: np.ndarray, speed: np.ndarray, env: np.ndarray, n0: np.ndarray,
              guess: np.ndarray | None = None) -> np.ndarray:
    """The known inputs (N, 7) of the compiled solve at ``speed`` (N,) m/s through the water from the initial guess
    (N, 3) of (drift rad, delta rad, n rev/s) (default: no drift, rudder amidships, ``n0``)."""
    m = course.size
    cn, ce = _current(model, env)
    g = ground_velocity(course, speed, cn, ce)
    w_n, w_e = (g[:, 0] - cn) / speed, (g[:, 1] - ce) / speed  # unit flow direction through the water
    distance = model.trawl.initial_distance(speed, env[:, ENV_IDX["pull"]]) if model.trawl else np.zeros(m)
    flow = np.arctan2(w_e, w_n)
    start = np.column_stack([flow, np.zeros(m), n0]) if guess is None else guess + np.column_stack([flow, 0 * flow, 0 * flow])
    return np.column_stack([g[:, 0], g[:, 1], -distance * w_n, -distance * w_e, start])


def _solve_at(model: ShipModel, course: np.ndarray, speed: np.ndarray, env: np.ndarray, n0: np.ndarray,
              guess: np.ndarray | None = None):
    """One compiled solve at ``speed`` (N,) m/s through the water from the initial guess (N, 3) of (drift rad, delta
    rad, n rev/s) (default: no drift, rudder amidships, ``n0``): (known inputs (N, 7), solution (N, 5))."""
    known = _known_at(model, course, speed, env, n0, guess)
    return known, _compiled(model)(np.ascontiguousarray(known), np.zeros((course.size, 1)), env)


SPEED_SEARCH_STEPS = 12  # bisections of the speed bracket: 2^-12 of it, under 1 mm/s
SPEED_BRACKET = (0.3, 1.6)  # the speed search looks within these multiples of the wanted speed
ACROSS_MARGIN = 1.05  # and no slower than this multiple of the current across the course


def settle(model: ShipModel, course: np.ndarray, speed: float, env: np.ndarray,
           rpm_range: tuple[float, float] | None = None, torque_limit: float | None = None) -> Trim:
    """The settled state (module docstring) of ships on ``course`` (N,) rad in ``env`` (N, len(ENVIRONMENT), the mean
    weather), at ``speed`` m/s through the water where they can hold it.

    ``rpm_range``: (low, high) rev/s allowed, default (0, n_max); ``torque_limit``: the largest Q / Q_rated allowed,
    default none. Where the balance at ``speed`` needs a propeller rate above the range or a torque above the limit,
    the ship settles at the highest speed that keeps within them (against the weather); where it needs a rate below
    the range, at the lowest speed the lowest rate gives (before the weather). With the current as a load
    (ModelOptions.current = 'load') the water is at rest in the kinematics and the current acts as a force.
    (ship.thruster_trim.settle_with_thruster adds the thruster's help for the ships this leaves unsettled.)"""
    course = np.asarray(course, dtype=np.float64).reshape(-1)
    env = np.ascontiguousarray(env, dtype=np.float64)
    m = course.size
    if env.shape != (m, len(ENVIRONMENT)):
        raise ValueError(f"env must have shape ({m}, {len(ENVIRONMENT)}), got {env.shape}")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a positive number of m/s, got {speed!r}")
    lo, hi = rpm_range if rpm_range is not None else (0.0, model.limits.n_max)
    limit = math.inf if torque_limit is None else float(torque_limit)
    n0 = np.full(m, 0.5 * (lo + hi))
    known, z, speeds = _speed_rules(model, course, speed, env, n0, lo, hi, limit, _solve_at)
    settled = _settled(model, z, lo, hi, limit)
    method = np.where(settled, SETTLE_METHODS.index("newton"), SETTLE_METHODS.index("none"))
    redo = np.flatnonzero(~settled)
    if redo.size:  # no balance near zero drift: scan the drift angle for these ships
        k2, z2, v2 = _speed_rules(model, course[redo], speed, env[redo], n0[redo], lo, hi, limit, _scan_solve_at, True)
        take = _settled(model, z2, lo, hi, limit)
        better = redo[take]
        known[better], z[better], speeds[better] = k2[take], z2[take], v2[take]
        method[better] = SETTLE_METHODS.index("drift_scan")
    trim = _trim(model, known, z, speeds, lo, hi, limit, env)
    return dataclasses.replace(trim, method=method)


def _speed_rules(model: ShipModel, course: np.ndarray, speed: float, env: np.ndarray, n0: np.ndarray, lo: float,
                 hi: float, limit: float, solve, steer_by_near: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The balances (known (N, 7), compiled solution (N, 5), speed (N,)) at ``speed`` where they keep within the rpm
    range (lo, hi) and the torque limit, else at the speed (bisected) where the rate or torque reaches its limit
    (settle's docstring), each speed solved by ``solve`` (_solve_at or _scan_solve_at). ``steer_by_near``: a speed
    with only a near balance (residual <= NEAR_RESIDUAL; the scan's answer where the balance would need the rudder
    amidships, where the rudder's slipstream factor switches sides) steers the bisection by its rpm and torque, but
    is never the answer."""
    m = course.size
    speeds = np.full(m, float(speed))
    known, z = solve(model, course, speeds, env, n0)

    def too_fast(z):  # more rpm or torque than allowed
        return (z[:, 2] > hi) | (z[:, 4] > limit)

    def too_slow(z):  # less rpm than allowed
        return z[:, 2] < lo

    for wrong, bracket in ((too_fast, (SPEED_BRACKET[0], 1.0)), (too_slow, (1.0, SPEED_BRACKET[1]))):
        ships = np.flatnonzero(wrong(z) & np.isfinite(z).all(axis=1))
        if ships.size == 0:
            continue
        faster = wrong is too_slow  # the acceptable end of the bracket: the fast end before the weather
        a, b = np.full(ships.size, bracket[0] * speed), np.full(ships.size, bracket[1] * speed)
        if not faster:  # the slowest speed tried still makes way across the current
            a = np.maximum(a, np.fmin(ACROSS_MARGIN * np.abs(current_across(course[ships], *_current(model, env[ships]))),
                                      0.999 * speed))
        good_k, good_z, good_v = known[ships].copy(), z[ships].copy(), speeds[ships].copy()
        found = np.zeros(ships.size, dtype=bool)
        for _ in range(SPEED_SEARCH_STEPS):
            mid = 0.5 * (a + b)
            guess = np.column_stack([good_z[:, 0] - _flow(model, good_k, env[ships]), good_z[:, 1], good_z[:, 2]])
            k_mid, z_mid = solve(model, course[ships], mid, env[ships], n0[ships], guess)
            ok = ~wrong(z_mid) & _balanced(model, z_mid)
            side = ok | (~wrong(z_mid) & (z_mid[:, 3] <= NEAR_RESIDUAL)) if steer_by_near else ok
            if faster:  # the smallest acceptable speed: ok -> look slower
                a, b = np.where(side, a, mid), np.where(side, mid, b)
            else:  # the largest acceptable speed: ok -> look faster
                a, b = np.where(side, mid, a), np.where(side, b, mid)
            good_k[ok], good_z[ok], good_v[ok] = k_mid[ok], z_mid[ok], mid[ok]
            found |= ok
        known[ships[found]], z[ships[found]], speeds[ships[found]] = good_k[found], good_z[found], good_v[found]
    return known, z, speeds


# ------------------------------------------------------------------------------------------- the drift scan
SCAN_DRIFT_DEG = np.arange(-72.0, 72.0 + 1e-9, 3.0)  # drift angles the scan solves the surge / yaw pair at (deg)
PAIR_ITERATIONS = 16  # Newton iterations of the surge / yaw pair (rudder, rpm) at a fixed drift
SCAN_CANDIDATES = 6  # starts refined per ship (sway sign changes and least sway), nearest the preferred drift first
NEAR_RESIDUAL = 1e-3  # m/s^2: a refined scan answer this close to a balance steers the speed search (_speed_rules)
CONTINUATION_DEG = 25.0  # a balance at a nearby speed is followed by the Newton iteration if it moves no further (deg)


def _residual_batch_function(model: ShipModel) -> ca.Function:
    """(x = known with the unknowns (psi, delta, n) in place of the guess, unused, p) -> (residual (3,), Jacobian
    (3 x 3, column-major), Q / Q_rated): the trim equations at one point, for the scan's own iterations."""
    res = _residual_function(model)
    x = ca.SX.sym("x", len(_KNOWN))
    unused = ca.SX.sym("unused", 1)
    p = ca.SX.sym("p", len(ENVIRONMENT))
    r, jac, torque = res(x[4:7], x, p)
    return ca.Function("trim_point", [x, unused, p], [ca.vertcat(r, ca.vec(jac), torque)], ["x", "u", "p"], ["y"])


@lru_cache(maxsize=8)
def _compiled_point(model: ShipModel):
    return compile_batch([_residual_batch_function(model)],
                         cache_stem("trawlgym_trim_point", model.cfg.name, model.options.tag))[0]


def _pair_solve(model: ShipModel, known: np.ndarray, env: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rudder and rate balancing surge and yaw at the headings known[:, 4] (kept), from the guesses known[:, 5:7]:
    the points (N, 7) and their residual, Jacobian and torque (N, 13)."""
    f = _compiled_point(model)
    x = np.ascontiguousarray(known, dtype=np.float64)
    unused = np.zeros((x.shape[0], 1))
    lower = np.array([-model.limits.rudder_max - 0.2, N_FLOOR])
    upper = np.array([model.limits.rudder_max + 0.2, 1.2 * model.limits.n_max])
    limit = np.array(MAX_STEP[1:])
    for k in range(PAIR_ITERATIONS):
        y = f(x, unused, env)
        jac = y[:, 3:12].reshape(-1, 3, 3).transpose(0, 2, 1)  # [ship, equation, unknown]
        a, b, c, d = jac[:, 0, 1], jac[:, 0, 2], jac[:, 2, 1], jac[:, 2, 2]  # d(u, r)/d(delta, n)
        ru, rr = y[:, 0], y[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            det = a * d - b * c
            step = np.column_stack([(d * ru - b * rr) / det, (a * rr - c * ru) / det])
        step = np.where(np.isfinite(step), step, 0.0)
        reach = limit * STEP_DECAY**k
        x[:, 5:7] = np.clip(x[:, 5:7] - np.clip(step, -reach, reach), lower, upper)
    return x, f(x, unused, env)


def _scan_solve_at(model: ShipModel, course: np.ndarray, speed: np.ndarray, env: np.ndarray, n0: np.ndarray,
                   guess: np.ndarray | None = None):
    """_solve_at's answer, robustly: with a ``guess`` (N, 3) (a balance at a nearby speed) the compiled solve from it
    where that converges within CONTINUATION_DEG of its drift, else (and without a guess) a scan of the drift angle
    (module docstring) for the balance nearest the guess's drift (default: no drift); where no start refines to a
    balance, the nearest balance within NEAR_RESIDUAL found (not balanced), else NaN."""
    m = course.size
    speed = np.broadcast_to(np.asarray(speed, dtype=np.float64), (m,))
    known = _known_at(model, course, speed, env, n0)
    z = np.full((m, 5), math.nan)
    flow = _flow(model, known, env)
    preferred = np.zeros(m) if guess is None else guess[:, 0]
    scan = np.arange(m)
    if guess is not None:  # continuation from the balance at a nearby speed
        _, z_c = _solve_at(model, course, speed, env, n0, guess)
        near = _balanced(model, z_c) & (np.abs(wrap_angle(numpy_ops, z_c[:, 0] - flow - preferred))
                                        <= math.radians(CONTINUATION_DEG))
        z[near] = z_c[near]
        scan = np.flatnonzero(~near)
    if scan.size:
        z[scan] = _scan(model, course[scan], speed[scan], env[scan], n0[scan], known[scan], flow[scan], preferred[scan])
    return known, z


def _scan(model: ShipModel, course: np.ndarray, speed: np.ndarray, env: np.ndarray, n0: np.ndarray, known: np.ndarray,
          flow: np.ndarray, preferred: np.ndarray) -> np.ndarray:
    """The drift scan of _scan_solve_at: compiled solutions (N, 5); where no start refines to a balance, the nearest
    within NEAR_RESIDUAL, else NaN."""
    m = course.size
    z = np.full((m, 5), math.nan)
    drifts = np.radians(SCAN_DRIFT_DEG)
    g = drifts.size
    points = np.repeat(known, g, axis=0)
    points[:, 4] = np.repeat(flow, g) + np.tile(drifts, m)
    points[:, 5], points[:, 6] = 0.0, np.repeat(n0, g)
    points, y = _pair_solve(model, points, np.repeat(env, g, axis=0))
    shape = (m, g)
    delta, n = points[:, 5].reshape(shape), points[:, 6].reshape(shape)
    dv = y[:, 1].reshape(shape)
    paired = (np.fmax(np.abs(y[:, 0]), np.abs(y[:, 2])).reshape(shape) <= RESIDUAL_TOLERANCE) & np.isfinite(dv)
    # candidates: neighbouring drifts where surge and yaw balance and the sway acceleration changes sign (started at
    # the linear interpolation), and drifts where its size is least and below NEAR_RESIDUAL (a sway balance that
    # touches zero between two drifts of the grid, with no sign change to show)
    bracket = paired[:, :-1] & paired[:, 1:] & (np.sign(dv[:, :-1]) != np.sign(dv[:, 1:]))
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.clip(dv[:, :-1] / (dv[:, :-1] - dv[:, 1:]), 0.0, 1.0)
    w = np.where(bracket, w, 0.0)
    size = np.where(paired, np.abs(dv), np.inf)
    least = np.zeros(shape, dtype=bool)
    least[:, 1:-1] = (size[:, 1:-1] <= NEAR_RESIDUAL) & (size[:, 1:-1] <= size[:, :-2]) & (size[:, 1:-1] <= size[:, 2:])
    start = np.concatenate([_between(drifts, delta, n, w), np.stack([np.broadcast_to(drifts, shape), delta, n], -1)], 1)
    distance = np.where(np.concatenate([bracket, least], 1), np.abs(start[:, :, 0] - preferred[:, None]), np.inf)
    order = np.argsort(distance, axis=1, kind="stable")
    todo = np.ones(m, dtype=bool)
    for c in range(min(SCAN_CANDIDATES, order.shape[1])):
        j = order[:, c]
        rows = np.flatnonzero(todo & np.isfinite(distance[np.arange(m), j]))
        if rows.size == 0:
            break
        _, z_c = _solve_at(model, course[rows], speed[rows], env[rows], n0[rows], start[rows, j[rows]])
        ok = _balanced(model, z_c)
        near = ~ok & np.isfinite(z_c).all(axis=1) & (z_c[:, 3] <= NEAR_RESIDUAL) & ~(z[rows, 3] <= z_c[:, 3])
        z[rows[ok | near]] = z_c[ok | near]  # a balance, or the nearest one yet
        todo[rows[ok]] = False
    return z


def _between(drifts: np.ndarray, delta: np.ndarray, n: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(N, G - 1, 3): (drift, delta, n) the fraction ``w`` (N, G - 1) of the way from each grid drift to the next."""
    def lerp(a):
        return a[..., :-1] + w * (a[..., 1:] - a[..., :-1])
    return np.stack([lerp(np.broadcast_to(drifts, delta.shape)), lerp(delta), lerp(n)], -1)


def _settled(model: ShipModel, z: np.ndarray, lo: float, hi: float, limit: float) -> np.ndarray:
    """Compiled solutions (N, 5) that are balances within the rudder, rpm and torque limits."""
    return (_balanced(model, z) & (z[:, 2] >= lo * (1 - 1e-9)) & (z[:, 2] <= hi * (1 + 1e-9))
            & (z[:, 4] <= limit * (1 + 1e-9)))


def _balanced(model: ShipModel, z: np.ndarray) -> np.ndarray:
    """Compiled solutions (N, 5) that converged within the rudder's reach."""
    return np.isfinite(z).all(axis=1) & (z[:, 3] <= RESIDUAL_TOLERANCE) & (np.abs(z[:, 1]) <= model.limits.rudder_max)


def _trim(model: ShipModel, known: np.ndarray, z: np.ndarray, speeds: np.ndarray, lo: float, hi: float, limit: float,
          env: np.ndarray) -> Trim:
    """The Trim of the compiled solutions: the states, with the actuators clamped to their limits where unsettled."""
    psi, delta, n, residual, torque = z.T
    finite = np.isfinite(z).all(axis=1)
    settled = _settled(model, z, lo, hi, limit)
    flow = _flow(model, known, env)
    psi = np.where(finite, psi, flow)
    delta = np.clip(np.where(finite, delta, 0.0), -model.limits.rudder_max, model.limits.rudder_max)
    n = np.clip(np.where(finite, n, known[:, 6]), lo, hi)
    s = _trim_state(numpy_ops, model, psi, delta, n, as_mapping(_KNOWN, list(known.T)))
    state = model.balance_governor(np.column_stack([s[name] for name in STATE]), env)
    drift = np.degrees(wrap_angle(numpy_ops, psi - flow))
    return Trim(state, settled, np.where(finite, residual, math.inf), drift, speeds, np.where(finite, torque, math.nan))
