"""The disturbance observer: an extended Kalman filter on what the ship measures, with current and bias states.

The MPC does not know the current, the waves or the gusts (agents.base: only the bridge's instruments).
The filter's state is the prediction state (mpc.prediction: ship, gear, shaft, actuators) augmented with
DISTURBANCES, each a random walk (offset-free MPC, Pannocchia & Rawlings 2003; reference/control.md 3):

    current_north, current_east   the water's velocity (m/s, in the frame the filter runs in)
    bias_u, bias_v, bias_r        surge, sway and yaw acceleration biases (m/s^2, m/s^2, rad/s^2; the prediction's
                                  BIASES): the loads the model does not know (wave drift, trawl and hull model
                                  error, a heavier gear)

Why these five: the two-axis log measures the water velocity in body axes (u_w, v_w) and the GNSS the ground
velocity (u, v), so the current is measured, c = ground velocity - water velocity, along and across the ship; the
dynamics of u, v, r then see the remaining loads, each on its own axis. Without the transverse log a lateral force
bias and the lateral current could not be told apart at a steady heading (both shift the sway and yaw balances the
same way up to the hull's N_v/Y_v ratio), so there was no bias_v and the current estimate carried the lateral part
of every unmodelled load (0.15-0.23 m/s mean error when the current was not from ahead, issue 18). A measurement dict
without ``v_water`` still updates with the rest, and then bias_v and the current across share the sway balance as
their priors say (the old ambiguity). The process model is the prediction (smooth force code) over one control
interval with the inputs that reproduce the commands the controller sent; the biases reach the MPC's prediction as
its bias parameters (``parameters``).

The gear's drag is not a separate state, because it is not observable apart from the biases. In the shipped
prediction (the quasi-static gear, ship.trawl) the warp's tension is T(d - L) of the towing point-gear distance d,
whatever the pull, and the pull (ENVIRONMENT ``pull``, the drag at the reference speed) sets only the gear's speed
through the water, V_ref sqrt(T / pull): at a state it moves no acceleration of the ship, only the gear's rates
(tests/test_mpc_observer.py). A heavier gear therefore shows only as a longer warp in the steady tow, 0.6 m for a
20 % heavier gear (2.7 to 3.3 m of stretch on the trawler's 500 m warps), below the 5 m the trawl positioning is
assumed good to. (With the taut prediction, T = pull (v_a / V_ref)^2, d(x')/d(pull) is at every state a combination
of the three bias columns: the direction (d pull, -c d pull) of the augmented filter is unobservable outright.) A
drag state would take whatever share of the surge load its prior gave it, a head-wind error as gear drag as readily
as a heavier net. So a heavier gear is learnt as bias_u (its sway and yaw parts, when the warp is off the
centreline, as bias_v and bias_r): its extra drag, 78 kN or 0.011 m/s^2 on the surge mass for the generalisation
suite's 48 t gear, and the prediction carries it as that bias over the horizon. The elastic warp makes the surge
load depend on the estimated distance (131 kN per metre of stretch at 40 t), so the biases settle more slowly than
with the taut warp, whose tension followed the measured speed: a head wind's drag to within 10 % in 60-90 s rather
than 20 s (tests/test_mpc_observer.py).
Measurements, from envs.observations and agents.base's instruments (SI via decode):

    x (along-track, dead-reckoned / waypoint distance), y (cross-track, GNSS), psi (gyro), u, v (GNSS velocity
    in body axes), r (rate of turn), u_w, v_w (the two-axis log: surge and sway through the water, envs.observations
    ``speed_through_water``, ``transverse_log``), n (shaft rpm), Q_prop / Q_rated (the propeller shaft's torque
    meter), delta, azimuth, thrust (actuator feedback), gear_aft, gear_starboard (trawl positioning: the gear from
    the towing point, body axes)

The wind is not a filter state: the anemometer's apparent wind and the GNSS velocity give the true wind,
low-passed (``wind_filter_s``) so the prediction uses the mean wind, not the gust of the moment; with
``waves_from_wind`` the prediction adds the sea that wind implies (the Beaufort table, from the wind's
direction), as a bridge judges the sea by eye, and the biases carry the difference. The gear is measured as the
trawl positioning system gives it (physics.md section 10; envs.observations ``gear_aft``, ``gear_starboard``): its
position from the towing point in body axes, h = R(psi)^T (gear - towing point), with ``measured_gear_m`` noise on
each axis (ASSUMED 5 m: an acoustic bearing good to about half a degree at 500 m; the env reports it exact). The filter
starts the gear at its measured position (without the measurement: where the steady tow would put it) and keeps
the measured towing point-gear distance low-passed over ``warp_filter_s`` (``warp_distance``: the gear's lag for the
lead steering). The quasi-static gear's distance is a state of its dynamics (the elastic warp's tension depends on
it), which the filter estimates as any other. A taut prediction keeps the distance it starts with (ship.trawl
``fixed_distance``): for it the filter puts the gear back at the low-passed distance after each update (the plant's
warp stretches and sags with its tension, and the update's corrections would otherwise erode it). A
measurement dict without the gear's keys updates with the rest. Initial prior: the current starts at the
measured difference between the GNSS velocity and the two-axis log (without the transverse log: a ship that has been
trawling straight, no drift through the water, so the ground sway across is the current's), the biases at 0.
Compiled (ship.codegen): the step with its Jacobian, the measurement with its Jacobian and the steady lateral
load (for the controller's weather side), one C library.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ship.beaufort import sea_state, tabulated
from ship.cache import cache_stem
from ship.codegen import compile_batch
from ship.layout import ENV_IDX, ENVIRONMENT, IDX, STATE

from .config import ObserverSpec
from .prediction import Prediction

DISTURBANCES = ("current_north", "current_east", "bias_u", "bias_v", "bias_r")
MEASUREMENTS = ("x", "y", "psi", "u", "v", "r", "u_water", "v_water", "n", "shaft_torque_ratio", "delta", "azimuth", "thrust",
                "gear_aft", "gear_starboard")
GEAR_MEASUREMENTS = ("gear_aft", "gear_starboard")
ANGLES = ("psi", "azimuth")


class ObserverFunctions:
    """The compiled process and measurement functions of a prediction, for a control interval ``dt`` (s)."""

    def __init__(self, pred: Prediction, dt: float, rk4_step_s: float) -> None:
        self.pred = pred
        nx, nd = pred.nx, len(DISTURBANCES)
        self.nz = nx + nd
        self.state_names = pred.state_names + DISTURBANCES
        gear = pred.model.trawl is not None and "gear_x" in pred.ix
        signals = ("u_water", "v_water", "shaft_torque_ratio")
        self.measurement_names = tuple(n for n in MEASUREMENTS if n in pred.ix or n in signals or (gear and n in GEAR_MEASUREMENTS))
        z = ca.SX.sym("z", self.nz)
        u = ca.SX.sym("u", pred.nu)
        known = ca.SX.sym("p", pred.np)  # the prediction's parameters; current and biases are replaced by z's
        x = z[:nx]
        d = {n: z[nx + i] for i, n in enumerate(DISTURBANCES)}
        cols = [known[i] for i in range(pred.np)]
        for name in DISTURBANCES:
            cols[pred.ip[name]] = d[name]
        p = ca.vertcat(*cols)
        steps = max(1, math.ceil(dt / rk4_step_s - 1e-9))
        zn = ca.vertcat(pred.rk4_step(x, u, p, dt / steps), z[nx:])
        # one RK4 step and its Jacobian, generated once and chained (the C stays small)
        jstep = ca.Function("mpc_ekf_rk4_jac", [z, u, known], [zn, ca.jacobian(zn, z)], {"cse": True})
        zk, uk, pk = ca.MX.sym("z", self.nz), ca.MX.sym("u", pred.nu), ca.MX.sym("p", pred.np)
        zs, F = zk, ca.MX.eye(self.nz)
        for _ in range(steps):
            zs, jz = jstep(zs, uk, pk)
            F = ca.mtimes(jz, F)
        sig = pred.signal_expressions(x, p)
        values = {n: x[pred.ix[n]] for n in pred.state_names}
        values.update(u_water=sig["u_water_ms"], v_water=sig["v_water_ms"], shaft_torque_ratio=sig["shaft_torque_ratio"])
        if gear:  # the gear from the towing point in body axes: aft along the centreline, to starboard
            psi = x[pred.ix["psi"]]
            tx, ty = pred.model.trawl.tow_point(ca, x[pred.ix["x"]], x[pred.ix["y"]], psi)
            dx, dy = x[pred.ix["gear_x"]] - tx, x[pred.ix["gear_y"]] - ty
            values.update(gear_aft=-(dx * ca.cos(psi) + dy * ca.sin(psi)), gear_starboard=-dx * ca.sin(psi) + dy * ca.cos(psi))
        h = ca.vertcat(*[values[n] for n in self.measurement_names])
        process = ca.Function("mpc_ekf_process", [zk, uk, pk], [ca.vertcat(zs, ca.vec(ca.densify(F)))])
        measure = ca.Function("mpc_ekf_measure", [z, u, known], [ca.vertcat(h, ca.vec(ca.densify(ca.jacobian(h, z))))])
        xl = ca.SX.sym("x", nx)
        lateral = ca.Function("mpc_lateral_load", [xl, u, known], [pred.lateral_load(xl, known)])
        stem = cache_stem("trawlgym_mpc_ekf", pred.model.cfg.name, pred.model.options.tag, f"dt{dt:g}", f"M{steps}",
                          f"s{pred.spec.sharpness:g}", f"b{pred.spec.blend:g}")
        self._process, self._measure, self._lateral = compile_batch([process, measure, lateral], stem)
        self.nh = len(self.measurement_names)

    def process(self, z: np.ndarray, u: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = self._process(z.reshape(1, -1), np.ascontiguousarray(u, dtype=np.float64).reshape(1, -1), p.reshape(1, -1))[0]
        return out[: self.nz], out[self.nz:].reshape(self.nz, self.nz).T

    def lateral_load(self, x: np.ndarray, p: np.ndarray) -> float:
        """Prediction.lateral_load of prediction state x (nx,) in parameters p (np,), N."""
        return float(self._lateral(x.reshape(1, -1), np.zeros((1, self.pred.nu)), p.reshape(1, -1))[0, 0])

    def measure(self, z: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = self._measure(z.reshape(1, -1), np.zeros((1, self.pred.nu)), p.reshape(1, -1))[0]
        return out[: self.nh], out[self.nh:].reshape(self.nz, self.nh).T


def _beaufort_rows() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows = [sea_state(b) for b in tabulated()]
    return (np.array([r.wind_speed for r in rows]), np.array([r.hs for r in rows]), np.array([r.tp for r in rows]))


_SEA_TABLE = _beaufort_rows()


def waves_from_wind(wind_speed: float) -> tuple[float, float]:
    """(Hs m, Tp s) a bridge would expect in a wind of ``wind_speed`` (m/s, mean at 10 m): the Beaufort table
    (paper 004 Table 4) interpolated in the wind speed; below its first row Hs scales as the wind squared (a wind
    sea's Hs ~ U^2) with that row's Tp; above its last row, its last row."""
    speeds, hs, tp = _SEA_TABLE
    if wind_speed <= speeds[0]:
        return float(hs[0] * (wind_speed / speeds[0]) ** 2), float(tp[0])
    return float(np.interp(wind_speed, speeds, hs)), float(np.interp(wind_speed, speeds, tp))


class WindFilter:
    """Low-passed true wind (north, east air velocity, m/s) from the anemometer and the ship's ground velocity."""

    def __init__(self, time_constant_s: float, dt: float) -> None:
        self.alpha = 1.0 - math.exp(-dt / time_constant_s)
        self.vector: np.ndarray | None = None

    def update(self, apparent_speed: float, apparent_angle: float, psi: float, u: float, v: float) -> None:
        """apparent wind speed (m/s) and the body-axis direction it comes from (rad), heading (rad), ground u, v (m/s)."""
        tx = -apparent_speed * math.cos(apparent_angle) + u  # true air velocity, body axes
        ty = -apparent_speed * math.sin(apparent_angle) + v
        c, s = math.cos(psi), math.sin(psi)
        air = np.array([tx * c - ty * s, tx * s + ty * c])
        self.vector = air if self.vector is None else self.vector + self.alpha * (air - self.vector)

    def speed_and_from(self) -> tuple[float, float]:
        """Mean wind speed (m/s) and the direction it comes from (rad, frame of the filter)."""
        if self.vector is None:
            return 0.0, 0.0
        n, e = self.vector
        return float(math.hypot(n, e)), float(math.atan2(-e, -n))


class DisturbanceObserver:
    """One ship's EKF (see the module docstring): ``reset`` from a first measurement, then ``step`` each sample."""

    def __init__(self, functions: ObserverFunctions, spec: ObserverSpec, dt: float) -> None:
        self.f, self.spec, self.dt = functions, spec, dt
        pred = functions.pred
        self.pred = pred
        nx = pred.nx
        self.iz = {n: i for i, n in enumerate(functions.state_names)}
        q = np.zeros(functions.nz)
        deg = math.radians
        q[self.iz["u"]] = q[self.iz["v"]] = spec.velocity_ms**2 * dt
        q[self.iz["r"]] = deg(spec.yaw_rate_degs) ** 2 * dt
        q[self.iz["current_north"]] = q[self.iz["current_east"]] = spec.current_ms**2 * dt
        q[self.iz["bias_u"]] = spec.bias_u_ms2**2 * dt
        q[self.iz["bias_v"]] = spec.bias_v_ms2**2 * dt
        q[self.iz["bias_r"]] = deg(spec.bias_r_degs2) ** 2 * dt
        for name in ("gear_x", "gear_y"):
            if name in self.iz:
                q[self.iz[name]] = spec.gear_ms**2 * dt
        small = {"x": 0.01, "y": 0.01, "psi": 1e-8, "n": 1e-6, "governor": 1e4, "gear_x": 1e-3, "gear_y": 1e-3,
                 "delta": 1e-8, "n_ref": 1e-10, "azimuth": 1e-8, "thrust": 1.0}
        for name in pred.state_names[:nx]:
            if q[self.iz[name]] == 0.0:
                q[self.iz[name]] = small.get(name, 0.01) * dt
        self.Q = np.diag(q)
        r = {"x": 2.0, "y": spec.position_m, "psi": deg(spec.heading_deg), "u": spec.measured_velocity_ms,
             "v": spec.measured_velocity_ms, "r": deg(spec.measured_yaw_rate_degs), "u_water": spec.measured_velocity_ms,
             "v_water": spec.measured_transverse_log_ms, "n": 1e-3, "shaft_torque_ratio": spec.measured_torque_ratio,
             "delta": 1e-4, "azimuth": 1e-3, "thrust": 100.0,
             "gear_aft": spec.measured_gear_m, "gear_starboard": spec.measured_gear_m}
        self.R = np.diag([r[n] ** 2 for n in functions.measurement_names])
        self.z: np.ndarray | None = None
        self.P: np.ndarray | None = None
        self.warp_distance: float | None = None
        self.warp_alpha = 1.0 - math.exp(-dt / spec.warp_filter_s)
        self.wind = WindFilter(spec.wind_filter_s, dt)

    # ------------------------------------------------------------------ state handling
    def parameters(self, env: np.ndarray) -> np.ndarray:
        """The prediction's parameter vector with this filter's estimate of the current and the three biases."""
        p = self.pred.parameters(env)
        for name in DISTURBANCES:
            p[self.pred.ip[name]] = self.z[self.iz[name]]
        return p

    def known_environment(self, pull: float) -> np.ndarray:
        """ENVIRONMENT row of what the ship knows: the filtered wind, the vessel's pull, the waves the wind implies
        (``waves_from_wind``, coming from the wind's direction; none if the spec says so), the current estimate."""
        env = np.zeros(len(ENVIRONMENT))
        speed, source = self.wind.speed_and_from()
        env[ENV_IDX["wind_speed"]], env[ENV_IDX["wind_from"]] = speed, source
        env[ENV_IDX["pull"]] = pull
        env[ENV_IDX["wave_tp"]] = 10.0  # any positive period: Hs = 0 gives no drift
        if self.spec.waves_from_wind:
            env[ENV_IDX["wave_hs"]], env[ENV_IDX["wave_tp"]] = waves_from_wind(speed)
            env[ENV_IDX["wave_from"]] = source
        if self.z is not None:
            env[ENV_IDX["current_north"]] = self.z[self.iz["current_north"]]
            env[ENV_IDX["current_east"]] = self.z[self.iz["current_east"]]
        return env

    def reset(self, y: dict, pull: float) -> None:
        """Start from a first measurement ``y`` (MEASUREMENTS names, SI) and the trawl's pull (N)."""
        pred, spec, m = self.pred, self.spec, self.pred.model
        z = np.zeros(self.f.nz)
        for name in pred.state_names:
            if name in y:
                z[self.iz[name]] = y[name]
        z[self.iz["n_ref"]] = y["n"]
        # the current's prior: c = ground velocity - water velocity, the GNSS less the two-axis log in body axes;
        # without the transverse log, a ship that has been trawling straight has no drift through the water, so its
        # ground sway is the current's across (the update corrects both)
        c_along, c_across = y["u"] - y["u_water"], y["v"] - y.get("v_water", 0.0)
        c, sn = math.cos(y["psi"]), math.sin(y["psi"])
        z[self.iz["current_north"]] = c_along * c - c_across * sn
        z[self.iz["current_east"]] = c_along * sn + c_across * c
        self.z = z
        env = self.known_environment(pull)
        row = np.zeros((1, len(STATE)))
        for name in pred.state_names:
            row[0, IDX[name]] = z[self.iz[name]]
        self.warp_distance = None
        if m.trawl is not None and "gear_x" in self.iz:
            tx, ty = m.trawl.tow_point(np, row[0, IDX["x"]], row[0, IDX["y"]], row[0, IDX["psi"]])
            if all(math.isfinite(y.get(n, math.nan)) for n in GEAR_MEASUREMENTS):  # trawl positioning
                c, sn = math.cos(y["psi"]), math.sin(y["psi"])
                aft, stb = y["gear_aft"], y["gear_starboard"]
                row[0, IDX["gear_x"]], row[0, IDX["gear_y"]] = tx - aft * c - stb * sn, ty - aft * sn + stb * c
            else:
                m.trawl.initial_gear(row, env[None, :], IDX, ENV_IDX)
            z[self.iz["gear_x"]], z[self.iz["gear_y"]] = row[0, IDX["gear_x"]], row[0, IDX["gear_y"]]
            self.warp_distance = math.hypot(row[0, IDX["gear_x"]] - tx, row[0, IDX["gear_y"]] - ty)
        if "governor" in self.iz and m.engine is not None:
            z[self.iz["governor"]] = m.engine.initial_governor(y["n"], y["shaft_torque_ratio"] * m.engine.rated_torque)
        p0 = np.zeros(self.f.nz)
        p0[self.iz["current_north"]] = p0[self.iz["current_east"]] = spec.initial_current_ms**2
        p0[self.iz["bias_u"]] = spec.initial_bias_u_ms2**2
        p0[self.iz["bias_v"]] = spec.initial_bias_v_ms2**2
        p0[self.iz["bias_r"]] = math.radians(spec.initial_bias_r_degs2) ** 2
        for name, var in self.R_diag_by_name().items():
            if name in self.iz:
                p0[self.iz[name]] = var
        for name in ("gear_x", "gear_y"):
            if name in self.iz:
                p0[self.iz[name]] = 25.0
        if "governor" in self.iz and m.engine is not None:
            p0[self.iz["governor"]] = (0.01 * m.engine.rated_torque) ** 2
        for i, value in enumerate(p0):
            if value == 0.0:
                p0[i] = 1e-6
        self.P = np.diag(p0)

    def R_diag_by_name(self) -> dict:
        return {n: self.R[i, i] for i, n in enumerate(self.f.measurement_names)}

    # ------------------------------------------------------------------ filtering
    def predict(self, u: np.ndarray, p: np.ndarray) -> None:
        """Time update over one control interval with the prediction inputs ``u`` the commands amounted to."""
        self.z, F = self.f.process(self.z, u, p)
        self.P = F @ self.P @ F.T + self.Q

    def update(self, y: dict, p: np.ndarray) -> None:
        """Measurement update with ``y`` (MEASUREMENTS names, SI); angles compared on the circle."""
        h, H = self.f.measure(self.z, p)
        names = self.f.measurement_names
        rows = [i for i, n in enumerate(names) if n in y]
        if len(rows) < len(names):  # measured without some instruments (the gear's): update with the rest
            names, h, H = tuple(names[i] for i in rows), h[rows], H[rows]
            R = self.R[np.ix_(rows, rows)]
        else:
            R = self.R
        innovation = np.array([y[n] for n in names]) - h
        for name in ANGLES:
            if name in names:
                i = names.index(name)
                innovation[i] = math.remainder(innovation[i], 2 * math.pi)
        S = H @ self.P @ H.T + R
        K = np.linalg.solve(S, H @ self.P).T
        self.z = self.z + K @ innovation
        IKH = np.eye(self.f.nz) - K @ H
        self.P = IKH @ self.P @ IKH.T + K @ R @ K.T
        self.P = 0.5 * (self.P + self.P.T)
        if self.warp_distance is not None and all(n in y for n in GEAR_MEASUREMENTS):
            self.warp_distance += self.warp_alpha * (math.hypot(y["gear_aft"], y["gear_starboard"]) - self.warp_distance)
        self._keep_warp_length()

    def _keep_warp_length(self) -> None:
        """Put the gear back at the low-passed distance from the towing point when the prediction's trawl keeps its
        distance (the taut warp: the update's corrections of the ship's position and of the gear would otherwise
        erode it); the elastic warp's distance is the filter's estimate, left as it is."""
        if self.warp_distance is None or not self.pred.model.trawl.fixed_distance:
            return
        z, iz = self.z, self.iz
        tx, ty = self.pred.model.trawl.tow_point(np, z[iz["x"]], z[iz["y"]], z[iz["psi"]])
        dx, dy = z[iz["gear_x"]] - tx, z[iz["gear_y"]] - ty
        scale = self.warp_distance / max(math.hypot(dx, dy), 1e-9)
        z[iz["gear_x"]], z[iz["gear_y"]] = tx + dx * scale, ty + dy * scale

    def prediction_state(self) -> np.ndarray:
        return self.z[: self.pred.nx].copy()

    def disturbances(self) -> dict:
        return {n: float(self.z[self.iz[n]]) for n in DISTURBANCES}
