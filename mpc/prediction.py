"""The MPC's prediction model: a *configuration* of the ship model's own force code, not a copy (DESIGN principle 1).

What differs from the plant (ship.integrator over ship.model), and why:

* smooth primitives: the force code runs on ``ship.xp.smooth_casadi_ops(sharpness, blend)`` (abs, fmin, fmax,
  sign rounded over ``sharpness``; ``where`` blended by a sigmoid over ``blend``), so a Gauss-Newton SQP sees
  continuous derivatives (the plant's ~1,300 kinks in a 1 s step make exact-Hessian solvers cycle);
* the rudder and the rpm set point are states and their rates the decision variables (bounded in the optimisation,
  not clipped inside the step): delta' = delta_rate, n_ref' = n_ref_rate;
* the thruster's decision variables are its commanded force vector (force_x, force_y, N, body axes), as the
  environment's action is (issue 18 item 1); the plant's azimuth and thrust stay states and follow it as the plant
  does. The thrust lags the commanded size within the command limit, thrust' = (min(|F|, L) - thrust) / tau; the
  azimuth slews towards the force's direction at the plant's slew rate, azimuth' = slew tanh(err / (slew tau_a)) h(|F|),
  err the angle from the azimuth to F (atan2 of their cross and dot products: no wrap), tau_a = AZIMUTH_TAU_S (the
  plant's ramp reaches the command; the tanh rounds its corner), and h = |F|^8 / (|F|^8 + F_0^8) holds the azimuth
  below the env's deadband F_0 (HOLD_FRACTION of T_max) as the env holds it. |F| is rounded at zero,
  F^2 / sqrt(F^2 + e^2), and has no gradient there, so a plan keeps a force of at least LIFT_N
  (Prediction.lift_forces). (thrust, azimuth rate) as decision variables made the problem bilinear,
  thrust x sin(azimuth), with no azimuth gradient at zero thrust: the cold start's SQP bounced between its step
  limits and never converged (issue 18). A linear lag of the force vector without the slew (a plain T' = (F - T) /
  tau) converges as well but predicts a pod's turn as a vector shrinking through zero: the thrust's size, and with
  it the PTO's torque on the engine, came out up to 3.5 rpm wrong in one second. What a PTO-fed thruster delivers
  of the set thrust, and the shaft generator's torque on the engine, are the force code's (ship.thruster
  ``pto_share``: the engine's spare torque less the governor's reserve), so the plan never counts on more thrust
  than the plant gives. The azimuth is never wrapped;
* the trawl model may be replaced (``PredictionSpec.trawl_model``; the shipped configs predict with
  ``quasi_static_gear``, the plant's towed gear without its inertia, whose warp slackens as the plant's when the
  ship swings back towards its gear: the drag relaxation it drops, 9 1/s, is faster than the 0.625 s RK4 step
  could follow. The ``taut`` warp of before pulled harder the faster the ship closed on its gear, and its
  rollouts from such states left the finite numbers, issue 18 item 4);
* the second shaft, the overload timer and the overload integral are left out (a twin screw is predicted with both shafts at n);
* the shaft and governor ODE are kept in the near horizon (the governor's slow pole, about -0.15 1/s, makes n = n_ref
  a poor prediction of the next seconds). In the far horizon (``PredictionSpec.quasi_steady_from_s``, 25 s in the
  shipped configs: that pole has decayed to 2 %) the shaft is quasi-steady: n = n_ref where an interval starts and
  n' = n_ref' through it, the governor's integral set to the load L Q_rated where it ends (so the demand constraint
  reads the load, as in steady running), and the pod's slew rounded over the far step instead of AZIMUTH_TAU_S.
  Those two fast modes (the shaft's -3.3 1/s, the slew's -2 1/s) are what held the RK4 step at 0.625 s; without
  them the fastest far mode is the thrust's lag (-0.2 1/s, then the yaw pair at |lambda| 0.2), and 5 s steps keep
  |lambda h| <= 1. What it drops is the PI loop's lag behind a ramping set point, q a / k_i (tests/test_mpc_far_horizon.py);
* three body-axis acceleration biases (``bias_u``, ``bias_v`` m/s^2, ``bias_r`` rad/s^2) are added to
  u', v', r' as parameters: the disturbance observer's estimate of what the model does not know.

The continuous dynamics come from the symbolic model bundle (ship.symbolic: ``dynamics`` and ``signals``
built on the smooth namespace), so the forces are the project's one definition.

Vectors: state ``STATE`` names of ``Prediction.state_names``, inputs ``Prediction.input_names``, parameters
``Prediction.parameter_names`` = ship.layout.ENVIRONMENT + BIASES. The model is rotation invariant: the MPC
runs it in the track frame of the active leg (x along, y across to starboard, directions relative to the
leg's course).
"""
from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np

from ship.layout import ENVIRONMENT, IDX, STATE
from ship.model import ShipModel
from ship.symbolic import build_symbolic
from ship.xp import smooth_casadi_ops

from .config import PredictionSpec

LEFT_OUT = ("n_2", "governor_2", "overload_time", "overload_excess")
BIASES = ("bias_u", "bias_v", "bias_r")
PARAMETERS = ENVIRONMENT + BIASES
SIGNALS = ("shaft_torque_ratio", "engine_load_ratio", "overload_margin", "thruster_power_ratio", "u_water_ms", "v_water_ms")
_RATE_OF = {"delta": "delta_rate", "n_ref": "n_ref_rate"}
THRUSTER_INPUTS = ("force_x", "force_y")  # N, body axes: the commanded force vector
AZIMUTH_TAU_S = 0.5  # s: the slew's linear region (an error of slew x 0.5 s = 6 deg) rounds the plant's ramp
HOLD_FRACTION = 0.02  # of T_max: the env's thruster_deadband (envs.config.ActionSpec), below which the azimuth holds
FORCE_ROUNDING_N = 100.0  # N: |F| = F^2 / sqrt(F^2 + e^2), smooth at zero force
LIFT_N = 3.0 * FORCE_ROUNDING_N  # N: the least commanded force a plan keeps (Prediction.lift_forces)
# Prediction.load_constraint: the requested load keeps its gradient up to K (L_cap - limit) past the limit (20: 0.8
# at the trawler's 80 rpm, where L_cap is 0.99), and the constraint lets go where the cap is below the limit
LOAD_CAP_GAIN = 20.0


def prediction_vessel(spec: PredictionSpec, plant: ShipModel) -> ShipModel:
    """The vessel model the prediction is built from: ``spec.vessel`` (a name or path; ``env``: the plant itself)
    with the plant's load-model options and, with ``spec.warp_from_plant``, the plant's warp length (the winch
    counter's reading: the warp's stiffness and sag, which scale with its length, follow it in ship.trawl)."""
    from ship.model import load_model

    if spec.vessel == "env":
        return plant
    model = load_model(spec.vessel, plant.options)
    ours, theirs = model.cfg.trawl, plant.cfg.trawl
    if not spec.warp_from_plant or ours is None or theirs is None or ours.warp_length_m == theirs.warp_length_m:
        return model
    trawl = ours.model_copy(update={"warp_length_m": theirs.warp_length_m})
    return load_model(model.cfg.model_copy(update={"trawl": trawl}), plant.options)


class Prediction:
    """The prediction configuration of a plant model (see the module docstring)."""

    def __init__(self, plant: ShipModel, spec: PredictionSpec = PredictionSpec(), xp=None) -> None:
        """``xp``: the array namespace (default: ship.xp.smooth_casadi_ops at the spec's sharpness and blend; the
        tests pass ship.xp.casadi_ops to separate the smoothing's error from the rest of the configuration)."""
        options = plant.options
        if spec.trawl_model is not None and spec.trawl_model != options.trawl_model:
            options = dataclasses.replace(options, trawl_model=spec.trawl_model)
        self.plant = plant
        self.model = plant if options == plant.options else ShipModel(plant.cfg, options)
        self.spec = spec
        self.xp = smooth_casadi_ops(spec.sharpness, spec.blend) if xp is None else xp
        self.bundle = build_symbolic(self.model, xp=self.xp, name="mpc_prediction")
        m = self.model
        self.has_thruster = m.thruster is not None
        self.ideal_shaft = "n" not in m.integrated
        physical = tuple(n for n in m.integrated if n not in LEFT_OUT)
        actuators = ("delta", "n_ref") + (("azimuth", "thrust") if self.has_thruster else ())
        self.state_names: tuple[str, ...] = physical + actuators
        self.input_names: tuple[str, ...] = ("delta_rate", "n_ref_rate") + (THRUSTER_INPUTS if self.has_thruster else ())
        self.parameter_names: tuple[str, ...] = PARAMETERS
        self.ix = {n: i for i, n in enumerate(self.state_names)}
        self.iu = {n: i for i, n in enumerate(self.input_names)}
        self.ip = {n: i for i, n in enumerate(self.parameter_names)}
        lim = m.limits
        self.input_lower = {"delta_rate": -lim.rudder_rate, "n_ref_rate": -lim.n_rate}
        self.input_upper = {"delta_rate": lim.rudder_rate, "n_ref_rate": lim.n_rate}
        if self.has_thruster:
            th = m.thruster
            self.input_lower.update(force_x=-th.command_limit, force_y=-th.command_limit)
            self.input_upper.update(force_x=th.command_limit, force_y=th.command_limit)

    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.input_names)

    @property
    def np(self) -> int:
        return len(self.parameter_names)

    # ------------------------------------------------------------------ symbolic
    def full_state(self, x):
        """The plant's STATE vector (SX) of a prediction state: the left-out states follow the kept ones."""
        s = {n: x[self.ix[n]] for n in self.state_names}
        zero = 0.0 * x[0]
        cols = []
        for name in STATE:
            if name in s:
                cols.append(s[name])
            elif name == "n":  # ideal shaft: the propeller follows its set point
                cols.append(s["n_ref"])
            elif name == "n_2":
                cols.append(s.get("n", s["n_ref"]))
            elif name == "governor_2" and "governor" in s:
                cols.append(s["governor"])
            else:
                cols.append(zero)
        return ca.vertcat(*cols)

    def thruster_motion(self, x, u, tau_s: float = AZIMUTH_TAU_S) -> tuple:
        """(azimuth rate rad/s, thrust target N) the commanded force of inputs u makes at state x (SX; module
        docstring): the azimuth's slew towards the force's direction, held below the deadband, and the size of the
        force within the command limit, which the thrust lags. ``tau_s``: the slew's linear region (s) that rounds
        the plant's ramp into the command (the far horizon's is longer, ``far_azimuth_tau_s``)."""
        th = self.model.thruster
        fx, fy = u[self.iu["force_x"]], u[self.iu["force_y"]]
        square = fx * fx + fy * fy
        size = square / ca.sqrt(square + FORCE_ROUNDING_N**2)  # |F| (1 - e^2 / 2|F|^2) far from 0, smooth at 0
        a = x[self.ix["azimuth"]]
        cross, dot = ca.cos(a) * fy - ca.sin(a) * fx, ca.cos(a) * fx + ca.sin(a) * fy
        err = ca.atan2(cross, dot + FORCE_ROUNDING_N)  # finite derivatives at F = 0, where the hold is 0
        hold = (HOLD_FRACTION * th.max_thrust) ** 8
        rate = th.slew_rate * ca.tanh(err / (th.slew_rate * tau_s)) * size**8 / (size**8 + hold)
        return rate, self.xp.fmin(size, th.command_limit)

    def continuous(self, x, u, p, quasi_steady: bool = False):
        """dx/dt (SX, order of state_names) at state x, inputs u, parameters p. ``quasi_steady``: the far horizon's
        dynamics (``interval_expression``; the module docstring): the shaft at its set point, n' = n_ref' and the governor held,
        and the pod's slew rounded over ``far_azimuth_tau_s``."""
        xdot_full = self.bundle.dynamics(self.full_state(x), p[: len(ENVIRONMENT)])
        if self.has_thruster:
            tau = self.far_azimuth_tau_s if quasi_steady else AZIMUTH_TAU_S
            azimuth_rate, thrust_target = self.thruster_motion(x, u, tau)
        out = []
        for name in self.state_names:
            if name in _RATE_OF:
                out.append(u[self.iu[_RATE_OF[name]]])
            elif quasi_steady and name == "n":
                out.append(u[self.iu["n_ref_rate"]])
            elif quasi_steady and name == "governor":
                out.append(0.0 * x[0])
            elif name == "azimuth":
                out.append(azimuth_rate)
            elif name == "thrust":
                out.append((thrust_target - x[self.ix["thrust"]]) / self.model.thruster.time_constant)
            else:
                d = xdot_full[IDX[name]]
                bias = {"u": "bias_u", "v": "bias_v", "r": "bias_r"}.get(name)
                out.append(d + p[self.ip[bias]] if bias else d)
        return ca.vertcat(*out)

    def rk4_step(self, x, u, p, h, quasi_steady: bool = False):
        """One RK4 step of length h (s) with the inputs held (``quasi_steady``: of the far horizon's dynamics)."""
        k1 = self.continuous(x, u, p, quasi_steady)
        k2 = self.continuous(x + 0.5 * h * k1, u, p, quasi_steady)
        k3 = self.continuous(x + 0.5 * h * k2, u, p, quasi_steady)
        k4 = self.continuous(x + h * k3, u, p, quasi_steady)
        return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    @property
    def far_azimuth_tau_s(self) -> float:
        """The far horizon's slew rounding (s): the far RK4 step, at least the near one's AZIMUTH_TAU_S (the slew's
        linear region is a mode of rate 1 / tau: RK4 with step h keeps it stable and damped for h / tau <= 1)."""
        return max(AZIMUTH_TAU_S, self.spec.far_rk4_step_s)

    def settle_shaft(self, x):
        """State x (SX) with the shaft at its set point, n = n_ref: where a far interval starts (``interval_expression``)."""
        if "n" not in self.ix:
            return x
        return ca.vertcat(*[x[self.ix["n_ref"]] if name == "n" else x[i] for i, name in enumerate(self.state_names)])

    def settle_governor(self, x, p):
        """State x (SX) with the governor's integral at the steady torque, gov = L Q_rated (the engine load of the
        force code at x: the propeller's and the PTO's torque), so that the governor's demand is the load, as in
        steady running: where a far interval ends (``interval_expression``)."""
        if "governor" not in self.ix:
            return x
        load = self.signal_expressions(x, p)["engine_load_ratio"] * self.model.engine.rated_torque
        gov = self.model.engine.initial_governor(x[self.ix["n"]], load)
        return ca.vertcat(*[gov if name == "governor" else x[i] for i, name in enumerate(self.state_names)])

    def check_quasi_steady(self) -> None:
        """Raise ValueError unless the far horizon's quasi-steady shaft holds for this model's engine: a
        ``constant_rpm`` governor (its integral holds n = n_ref in steady running) or an ideal shaft."""
        engine = self.model.engine
        if engine is not None and not self.ideal_shaft and engine.mode != "constant_rpm":
            raise ValueError(f"prediction.quasi_steady_from_s: the quasi-steady shaft needs a constant_rpm governor or an "
                             f"ideal shaft; vessel {self.model.cfg.name!r} has a {engine.mode} engine (set it to null)")

    def interval_expression(self, x, u, p, duration: float, steps: int, quasi_steady: bool = False):
        """The state (SX) ``duration`` s after x in ``steps`` RK4 steps with the inputs held. ``quasi_steady``: a far
        interval, settled at both ends (the shaft at its set point where it starts, the governor at the load where it
        ends) around the far dynamics: the singular-perturbation limit of the shaft's fast pole (about -3.3 1/s),
        which a far step could not resolve, with its slow pole (about -0.15 1/s) decayed before the far horizon."""
        h = duration / steps
        xn = self.settle_shaft(x) if quasi_steady else x
        for _ in range(steps):
            xn = self.rk4_step(xn, u, p, h, quasi_steady)
        return self.settle_governor(xn, p) if quasi_steady else xn

    def symbols(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        return ca.SX.sym("x", self.nx), ca.SX.sym("u", self.nu), ca.SX.sym("p", self.np)

    def interval_function(self, duration: float, steps: int, quasi_steady: bool = False,
                          name: str = "mpc_interval") -> ca.Function:
        """SX function name(x, u, p) -> x_next over ``duration`` s in ``steps`` RK4 steps (inputs held;
        ``interval_expression``)."""
        x, u, p = self.symbols()
        xn = self.interval_expression(x, u, p, duration, steps, quasi_steady)
        return ca.Function(name, [x, u, p], [xn], ["x", "u", "p"], ["x_next"])

    def signal_expressions(self, x, p) -> dict:
        """SIGNALS of ship.symbolic at state x (SX): torque ratio, overload margin, thruster power ratio, water velocity."""
        values = self.bundle.signals(self.full_state(x), p[: len(ENVIRONMENT)])
        return {n: values[self.bundle.signal_names.index(n)] for n in SIGNALS}

    def _pto_fed(self) -> bool:
        """A thruster on a shaft generator of a rated engine: the load constraint's request form applies."""
        th = self.model.thruster
        return th is not None and th.supply_source == "pto" and self.model.engine is not None

    def _shaft_rate(self, x):
        """The shaft's rate (rev/s) at state x (SX): n, or the set point for an ideal shaft."""
        return x[self.ix["n"]] if "n" in self.ix else x[self.ix["n_ref"]]

    def requested_load_ratio(self, x, sig: dict):
        """The engine load the plan asks for at state x (SX), (Q_prop + Q_PTO request) / Q_rated: the thruster's PTO
        request before the engine's spare torque caps it (ship.thruster pto_request); the load L where the PTO gets
        what it asks, more than L where it does not (``load_constraint``). ``sig``: the signal_expressions at x.
        Without a PTO-fed thruster: L."""
        if not self._pto_fed():
            return sig["engine_load_ratio"]
        request = self.model.thruster.pto_request(self.xp, x[self.ix["thrust"]], self._shaft_rate(x))
        return sig["shaft_torque_ratio"] + request / self.model.engine.rated_torque

    def load_constraint(self, x, sig: dict, limit):
        """The torque constraint's g (<= 0 met) at state x (SX): L <= ``limit`` written so that it keeps a gradient
        in the thrust where the PTO is capped. Constraining L alone had no way out of that cap: once a plan's thrust
        asks more than the engine spares, the PTO takes all of the spare, L sits at Q_max / Q_rated - the reserve
        (1.05) with no gradient in the thrust, and the torque's slack was a constant 0.1 at the far nodes of 1,858 of
        the 1,860 samples of a BF 9 haul turn (issue 18). Where the cap is above the limit (L_cap = Q_max(n) / Q_rated
        - the reserve > limit: above 77 rpm on the trawler) L <= limit is L_req <= limit (``requested_load_ratio``):
        uncapped they are equal, and capped L = L_cap violates it anyway. Where the cap is at or below the limit (the
        task's 76 rpm floor: L_cap 0.942) L cannot exceed it, and a capped request is the plant's business (the PMS
        gives the thruster what is spare), so the constraint must not bind: g = min(L_req - limit, K (L_cap - limit)),
        K = LOAD_CAP_GAIN, which is L_req - limit wherever L_cap is more than (L_req - limit) / K above the limit.
        Without a PTO-fed thruster: L - limit."""
        if not self._pto_fed():
            return sig["engine_load_ratio"] - limit
        engine = self.model.engine
        cap = engine.torque_limit(self.xp, self._shaft_rate(x)) / engine.rated_torque - self.model.thruster.engine_reserve
        return self.xp.fmin(self.requested_load_ratio(x, sig) - limit, LOAD_CAP_GAIN * (cap - limit))

    def engine_demand_ratio(self, x, load):
        """The governor's torque demand over the engine's rating at state x (SX): D / Q_rated, D = k_p (n_ref - n) +
        governor (ship.plant, constant_rpm), the torque it asks of the engine before the torque limiter clips it; in
        steady running the engine's load ``load`` (L). Constraining L alone has no way out of the limiter: once the
        plan's set point asks more than the engine gives, n stops following n_ref, L sits at Q_max / Q_rated with no
        gradient in the set point, and the torque's slack became a constant the QP paid (0.1 over 30 s of a BF 9
        turn, 1.05 Q_rated, issue 18). The demand keeps the set point's gradient k_p there. Other engine modes and
        an ideal shaft: ``load``."""
        engine = self.model.engine
        if engine is None or engine.mode != "constant_rpm" or "governor" not in self.ix:
            return load
        return engine.demand(x[self.ix["n"]], x[self.ix["n_ref"]], x[self.ix["governor"]]) / engine.rated_torque

    def task_expressions(self, x, p) -> dict:
        """What the trawl task scores, at state x (SX, the track frame of the active leg), from the model's own force
        code: ``gear_cross_track`` (m, the gear's y), ``gear_cross_rate`` (m/s, its ground velocity across the track),
        ``trawl_speed`` (m/s, ShipModel.trawl_speed: the gear's speed through the water, the rate of its position
        states less the current) and ``gear_distance`` (m, towing point to gear). Without
        gear states the ship stands in: y, 0, |V_water| and 0."""
        m = self.model
        s = dict(zip(STATE, ca.vertsplit(self.full_state(x))))
        env = dict(zip(ENVIRONMENT, ca.vertsplit(p[: len(ENVIRONMENT)])))
        f = m.forces(self.xp, s, env)
        speed = m.trawl_speed(self.xp, s, env, f) + 0.0 * x[0]
        rates = f.get("gear_rates", {})
        if "gear_y" not in rates or "gear_y" not in self.ix:
            return {"gear_cross_track": x[self.ix["y"]], "gear_cross_rate": 0.0 * x[0], "trawl_speed": speed,
                    "gear_distance": 0.0 * x[0]}
        tx, ty = m.trawl.tow_point(self.xp, s["x"], s["y"], s["psi"])
        dx, dy = s["gear_x"] - tx, s["gear_y"] - ty
        return {"gear_cross_track": s["gear_y"], "gear_cross_rate": rates["gear_y"] + 0.0 * x[0], "trawl_speed": speed,
                "gear_distance": ca.sqrt(dx * dx + dy * dy)}

    def step_scales(self) -> tuple[np.ndarray, np.ndarray]:
        """Typical magnitudes of one SQP step of each state and input (SI), to scale the QP's variables."""
        m, lim = self.model, self.model.limits
        q_rated = m.engine.rated_torque if m.engine is not None else 1e5
        t_max = m.thruster.max_thrust if self.has_thruster else 1e5
        typical = {"x": 10.0, "y": 10.0, "psi": 0.1, "u": 0.2, "v": 0.1, "r": 0.005, "n": 0.05 * lim.n_max,
                   "governor": 0.1 * q_rated, "delta": 0.3 * lim.rudder_max, "n_ref": 0.05 * lim.n_max, "azimuth": 0.5,
                   "thrust": 0.3 * t_max, "delta_rate": lim.rudder_rate, "n_ref_rate": lim.n_rate,
                   "force_x": 0.3 * t_max, "force_y": 0.3 * t_max}
        x = np.array([typical.get(n, 10.0) for n in self.state_names])  # trawl states: positions, m
        return x, np.array([typical[n] for n in self.input_names])

    def lateral_load(self, x, p):
        """The lateral load (N, body axes, > 0 to starboard) on the ship at state x in conditions p without its
        thruster (hull, rudder, trawl, wind, waves, current load), plus the lateral acceleration bias times the sway
        mass (SX): what the thruster (or a crab) would have to hold."""
        m = self.model
        cols = ca.vertsplit(self.full_state(x))
        env = ca.vertsplit(p[: len(ENVIRONMENT)])
        f = m.forces(self.xp, dict(zip(STATE, cols)), dict(zip(ENVIRONMENT, env)))
        total = sum(f[name][1] for name in ("hull", "rudder", "wind", "wave_drift", "current", "trawl") if name in f)
        return total + p[self.ip["bias_v"]] * (m.mass.mass + m.mass.m_y)

    # ------------------------------------------------------------------ numpy
    def from_plant(self, state: np.ndarray) -> np.ndarray:
        """Prediction state (nx,) of one plant state row (len(STATE),)."""
        return np.array([state[IDX[n]] for n in self.state_names], dtype=float)

    def parameters(self, env: np.ndarray, bias=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Parameter vector (np,) from a plant environment row (len(ENVIRONMENT),) and the biases (m/s^2, m/s^2, rad/s^2)."""
        return np.concatenate([np.asarray(env, dtype=float), np.asarray(bias, dtype=float)])

    def inputs_for_commands(self, state: np.ndarray, commands: dict, dt: float) -> np.ndarray:
        """The inputs (nu,) that move the actuators of plant state ``state`` as the plant moves them over ``dt`` s under
        ``commands`` (names of ship.layout.COMMANDS): the rate-limited ramps as rates, the thruster's commands as the
        force vector they set (the thrust command within its limit, in the commanded direction)."""
        m, lim = self.model, self.model.limits
        u = np.zeros(self.nu)
        target = float(np.clip(commands["delta_cmd"], -lim.rudder_max, lim.rudder_max))
        u[self.iu["delta_rate"]] = np.clip((target - state[IDX["delta"]]) / dt, -lim.rudder_rate, lim.rudder_rate)
        target = float(np.clip(commands["n_cmd"], 0.0, lim.n_max))
        u[self.iu["n_ref_rate"]] = np.clip((target - state[IDX["n_ref"]]) / dt, -lim.n_rate, lim.n_rate)
        if self.has_thruster:
            thrust = float(np.clip(commands["thrust_cmd"], 0.0, m.thruster.command_limit))
            self._set_force(u, thrust, commands["azimuth_cmd"])
        return u

    def _set_force(self, u: np.ndarray, thrust: float, azimuth: float) -> None:
        """Write the force of ``thrust`` (N) along ``azimuth`` (rad) into the thruster's inputs of ``u``."""
        u[self.iu["force_x"]], u[self.iu["force_y"]] = thrust * math.cos(azimuth), thrust * math.sin(azimuth)

    def lift_forces(self, U: np.ndarray, azimuths: np.ndarray) -> np.ndarray:
        """Inputs ``U`` (N, nu) with every commanded force smaller than LIFT_N (N) set to LIFT_N along the pod's
        azimuth there (``azimuths``, (N,) rad). The thrust is a function of the force's size, so any smooth rounding
        of |F| has no gradient at F = 0: a plan whose force is zero (the held thruster at an episode's start) would
        never see that the thruster helps. From LIFT_N (1.7e-3 of T_max, below the env's deadband: the pod holds)
        on, the rounded size has its full gradient."""
        if not self.has_thruster:
            return U
        U = np.array(U, dtype=float)
        i, j = self.iu["force_x"], self.iu["force_y"]
        small = np.hypot(U[:, i], U[:, j]) < LIFT_N
        U[small, i], U[small, j] = LIFT_N * np.cos(azimuths[small]), LIFT_N * np.sin(azimuths[small])
        return U

    def holding_inputs(self, x: np.ndarray) -> np.ndarray:
        """The inputs (nu,) that hold the actuators of prediction state ``x`` where they are: rates 0, the force the
        thruster gives now (its thrust along its azimuth)."""
        u = np.zeros(self.nu)
        if self.has_thruster:
            self._set_force(u, float(x[self.ix["thrust"]]), float(x[self.ix["azimuth"]]))
        return u

    def commands_for_inputs(self, x: np.ndarray, u: np.ndarray, dt: float) -> dict:
        """Plant commands that realise inputs ``u`` from prediction state ``x`` over one control interval ``dt`` s:
        the actuator each rate reaches at the end of the interval (the plant ramps to it at that rate); the force's
        size within the command limit, and its direction (the azimuth held below the deadband, as the env holds it)."""
        cmd = {"delta_cmd": x[self.ix["delta"]] + u[self.iu["delta_rate"]] * dt,
               "n_cmd": x[self.ix["n_ref"]] + u[self.iu["n_ref_rate"]] * dt}
        if self.has_thruster:
            th = self.model.thruster
            fx, fy = float(u[self.iu["force_x"]]), float(u[self.iu["force_y"]])
            size = math.hypot(fx, fy)
            cmd["azimuth_cmd"] = math.atan2(fy, fx) if size > HOLD_FRACTION * th.max_thrust else float(x[self.ix["azimuth"]])
            cmd["thrust_cmd"] = min(size, th.command_limit)
        else:
            cmd["azimuth_cmd"] = cmd["thrust_cmd"] = 0.0
        return cmd
