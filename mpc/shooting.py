"""The multiple-shooting problem's data in one generated, compiled C function (ship.codegen's cache).

For the nodes x_0..x_N and inputs u_0..u_{N-1} of an RTI iterate, one call returns everything the
Gauss-Newton QP needs: per interval the end state F(x_k, u_k, p) (``rk4_steps`` RK4 steps of the prediction)
with its forward sensitivities A_k = dF/dx, B_k = dF/du (the chain rule over the RK4 steps: each step's
Jacobian is generated once and called in a loop, so the C stays small), the least-squares residuals r_k and
their Jacobians, and the soft-constraint functions g_k with dg/dx at every node.

The residuals (all divided by their scales and weighted by sqrt(weight x seconds)) and the constraint rows
are defined here, once, against the prediction's names:

    state residuals   cross_track, speed, yaw_rate, rudder, thrust, rpm, heading, thruster_side
    input residuals   rudder_rate, rpm_rate, azimuth_rate, thrust_rate (the last two: the pod's slew and the thrust's
                      change the commanded force makes, mpc.prediction.Prediction.thruster_motion)
    constraints       torque  L <= limit (L = (Q_prop + Q_PTO) / Q_rated, ship.overload.engine_load_ratio) written
                      with the thruster's PTO request so that it keeps a gradient in the thrust where the engine's
                      spare caps the PTO (Prediction.load_constraint),  torque_demand  the governor's
                      torque demand D / Q_rated - limit (Prediction.engine_demand_ratio; the same slack),
                      power  P / P_rated - limit,
                      corridor  +-e - e_max,  heading  +-psi - psi_max   (each <= its slack; CONSTRAINT_SLACK)

The task's point. The cross-track residual is the ship's y - y_ref: y_ref 0 on the ship's task; on the gear's
(``task.reference: gear``) by default the line of agents.gear_line, the up-current offset where the ship's track
puts its gear on the track (cost parameter ``cross_track_ref``, set each sample by the cascade's outer loop), and
the corridor is then the predicted gear's e_g (``corridor_gear`` 1).

The alternative, ``gear_task`` 1 (MPC config ``gear.steering: lead``), pays the gear's *lead* e_g + t_lead de_g/dt
(the predicted gear's cross-track and its rate, mpc.prediction.task_expressions), t_lead = tau / (1 + k) with the
gear's lag tau = d / V (the tractrix linearised about the steady tow: e_g + tau de_g/dt is where the gear is heading).
It is kept as an ablation because it fails, and why is worth knowing: a 60 s horizon sees the lead but not the gear,
and a tractrix gear does not move while the towing point moves square to the warp, so the plan "holds" the lead by
running the ship across the warp at low speed while the real gear drifts off (BF 7 port-bow haul: the ship 400 m off,
trawl speed 0.25 m/s, corridor exit; the ship's-line cascade holds the same haul, README). The speed residual pays
the trawl speed V_g (``trawl_speed_task`` 1: the gear's speed through the water) or the surge log u_w (0).

Cost-side inputs (weights, scales, references, limits) are parameters of the compiled function, so one
library serves every MPC config with the same horizon grid and prediction (``mpc`` and ``mpc_unconstrained``).
"""
from __future__ import annotations

import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ship.cache import cache_stem
from ship.codegen import compile_batch

from .prediction import Prediction

STATE_RESIDUALS = ("cross_track", "speed", "yaw_rate", "rudder", "thrust", "rpm", "heading", "thruster_side")
INPUT_RESIDUALS = ("rudder_rate", "rpm_rate", "azimuth_rate", "thrust_rate")
CONSTRAINTS = ("torque", "torque_demand", "power", "corridor_starboard", "corridor_port", "heading_starboard", "heading_port")
SLACKS = ("torque", "power", "corridor", "heading")
CONSTRAINT_SLACK = {"torque": "torque", "torque_demand": "torque", "power": "power", "corridor_starboard": "corridor",
                    "corridor_port": "corridor", "heading_starboard": "heading", "heading_port": "heading"}
# per node: the ship's path there (a point, m, and its course, rad, in the MPC's frame): the cross-track residual is the
# distance from the path's tangent line at that point, the heading's reference and bound are about its course. The
# default (0, 0, 0) at every node is the frame's x axis: e = y, as on a straight leg (mpc.controller.straight_path)
PATH_PARAMETERS = ("path_x", "path_y", "path_course")
# the gear's leg (its start, m, and course, rad, in the MPC's frame): the corridor bounds the gear's distance from it
GEAR_LEG_PARAMETERS = ("gear_leg_x", "gear_leg_y", "gear_leg_course")
# cost-side parameters: square-root weights of each residual (x seconds already), references and limits
COST_PARAMETERS = (tuple(f"w_{n}" for n in STATE_RESIDUALS + INPUT_RESIDUALS)
                   + ("speed_ref", "heading_ref", "azimuth_ref", "rpm_ref", "rudder_ref", "cross_track_ref", "gear_task", "gear_lead_s",
                      "corridor_gear", "trawl_speed_task",
                      "scale_cross_track", "scale_speed", "scale_yaw_rate", "scale_heading", "scale_rpm",
                      "torque_limit", "power_limit", "corridor_limit", "heading_limit")
                   + PATH_PARAMETERS + GEAR_LEG_PARAMETERS)


@dataclass(frozen=True)
class Grid:
    """The horizon's shooting grid: intervals of ``lengths`` (s, near first), each of its ``steps`` RK4 steps, and
    which are in the far horizon (``quasi_steady``: Prediction.interval_expression; none by default)."""

    lengths: tuple[float, ...]
    steps: tuple[int, ...]
    quasi_steady: tuple[bool, ...] = ()

    def __post_init__(self) -> None:
        if not self.quasi_steady:
            object.__setattr__(self, "quasi_steady", (False,) * len(self.lengths))
        if not len(self.lengths) == len(self.steps) == len(self.quasi_steady):
            raise ValueError(f"grid of {len(self.lengths)} lengths, {len(self.steps)} step counts and "
                             f"{len(self.quasi_steady)} quasi-steady flags: expected one of each per interval")

    @classmethod
    def of(cls, config) -> "Grid":
        """The grid of an MPC config (mpc.config.MpcConfig.interval_lengths, rk4_steps, quasi_steady)."""
        return cls(tuple(config.interval_lengths), tuple(config.rk4_steps), tuple(config.quasi_steady))

    @property
    def intervals(self) -> int:
        return len(self.lengths)

    @property
    def horizon_s(self) -> float:
        return float(sum(self.lengths))

    @property
    def node_times(self) -> np.ndarray:
        """Each node's time from the first (s), (intervals + 1,)."""
        return np.concatenate([[0.0], np.cumsum(self.lengths)])

    def interval_kinds(self) -> list[tuple[float, int, bool]]:
        """Each interval's (length, steps, quasi_steady), near first."""
        return list(zip(self.lengths, self.steps, self.quasi_steady))

    def kinds(self) -> list[tuple[float, int, bool]]:
        """The distinct (length, steps, quasi_steady) of the intervals, in order of first use (one compiled stage
        each): the arguments of Prediction.interval_function."""
        return list(dict.fromkeys(self.interval_kinds()))

    def tag(self) -> str:
        """A short name of the grid for file names."""
        if len(set(self.lengths)) == 1 and not any(self.quasi_steady):
            return f"N{self.intervals}_dt{self.lengths[0]:g}_M{self.steps[0]}"
        import hashlib
        digest = hashlib.sha256(repr((self.lengths, self.steps, self.quasi_steady)).encode()).hexdigest()[:8]
        return f"N{self.intervals}_T{self.horizon_s:g}_{digest}"


def residual_expressions(pred: Prediction, x, u, p, c, with_inputs: bool = True) -> ca.SX:
    """The least-squares residuals at a node (SX): state terms, then (``with_inputs``) input terms, unweighted
    weights applied: each residual times its sqrt-weight parameter ``w_<name>`` of ``c``."""
    ix, iu = pred.ix, pred.iu
    cp = {n: c[i] for i, n in enumerate(COST_PARAMETERS)}
    lim, m = pred.model.limits, pred.model
    sig = pred.signal_expressions(x, p)
    task = pred.task_expressions(x, p)
    t_max = m.thruster.max_thrust if pred.has_thruster else 1.0
    g, ts = cp["gear_task"], cp["trawl_speed_task"]
    lead = task["gear_cross_track"] + cp["gear_lead_s"] * task["gear_cross_rate"]
    speed = ts * task["trawl_speed"] + (1.0 - ts) * sig["u_water_ms"]
    state = {
        "cross_track": (g * lead + (1.0 - g) * (path_offset(x, ix, cp) - cp["cross_track_ref"])) / cp["scale_cross_track"],
        "speed": (speed - cp["speed_ref"]) / cp["scale_speed"],
        "yaw_rate": x[ix["r"]] / cp["scale_yaw_rate"],
        "rudder": (x[ix["delta"]] - cp["rudder_ref"]) / lim.rudder_max,
        "thrust": x[ix["thrust"]] / t_max if pred.has_thruster else 0.0 * x[0],
        "rpm": (x[ix["n_ref"]] - cp["rpm_ref"]) / cp["scale_rpm"],
        "heading": (x[ix["psi"]] - cp["path_course"] - cp["heading_ref"]) / cp["scale_heading"],
        # 2 sin(d / 2) / pi: d / pi near the reference, and its square 2 (1 - cos d) / pi^2 the same on every turn of
        # the unwrapped azimuth (Planner.align_azimuth moves nodes by whole turns)
        "thruster_side": (2.0 * ca.sin(0.5 * (x[ix["azimuth"]] - cp["azimuth_ref"])) / math.pi if pred.has_thruster
                          else 0.0 * x[0]),
    }
    res = [cp[f"w_{n}"] * state[n] for n in STATE_RESIDUALS]
    if with_inputs:
        rates = {"rudder_rate": u[iu["delta_rate"]] / lim.rudder_rate, "rpm_rate": u[iu["n_ref_rate"]] / lim.n_rate,
                 "azimuth_rate": 0.0 * x[0], "thrust_rate": 0.0 * x[0]}
        if pred.has_thruster:  # what the commanded force makes the pod do (mpc.prediction.thruster_motion)
            azimuth_rate, thrust_target = pred.thruster_motion(x, u)
            rates["azimuth_rate"] = azimuth_rate / m.thruster.slew_rate
            rates["thrust_rate"] = (thrust_target - x[ix["thrust"]]) / t_max
        res += [cp[f"w_{n}"] * rates[n] for n in INPUT_RESIDUALS]
    return ca.vertcat(*res)


def path_offset(x, ix: dict, cp: dict):
    """The ship's distance (m, + to starboard) from the tangent line of its path at the node's path point (SX)."""
    dx, dy = x[ix["x"]] - cp["path_x"], x[ix["y"]] - cp["path_y"]
    return dy * ca.cos(cp["path_course"]) - dx * ca.sin(cp["path_course"])


def constraint_expressions(pred: Prediction, x, p, c) -> ca.SX:
    """The soft-constraint functions g(x) <= slack at a node (SX), order of CONSTRAINTS. The corridor bounds the
    gear's distance from its own leg (GEAR_LEG_PARAMETERS; the ship's y without a gear), the heading its angle from
    the path's course at the node."""
    cp = {n: c[i] for i, n in enumerate(COST_PARAMETERS)}
    sig = pred.signal_expressions(x, p)
    gear = cp["corridor_gear"]
    task = pred.task_expressions(x, p)
    if "gear_x" in pred.ix:
        gx, gy = x[pred.ix["gear_x"]] - cp["gear_leg_x"], x[pred.ix["gear_y"]] - cp["gear_leg_y"]
        gear_e = gy * ca.cos(cp["gear_leg_course"]) - gx * ca.sin(cp["gear_leg_course"])
    else:
        gear_e = task["gear_cross_track"]
    e = gear * gear_e + (1.0 - gear) * x[pred.ix["y"]]
    psi = x[pred.ix["psi"]] - cp["path_course"]
    g = {
        "torque": pred.load_constraint(x, sig, cp["torque_limit"]),
        "torque_demand": pred.engine_demand_ratio(x, sig["engine_load_ratio"]) - cp["torque_limit"],
        "power": sig["thruster_power_ratio"] - cp["power_limit"],
        "corridor_starboard": e - cp["corridor_limit"],
        "corridor_port": -e - cp["corridor_limit"],
        "heading_starboard": psi - cp["heading_limit"],
        "heading_port": -psi - cp["heading_limit"],
    }
    return ca.vertcat(*[g[n] for n in CONSTRAINTS])


def node_parameters(c: np.ndarray, intervals: int) -> np.ndarray:
    """The cost parameters of every node, (intervals + 1, len(COST_PARAMETERS)): ``c`` as is when it has a row per
    node, else its one row repeated (the same references all along the horizon)."""
    c = np.asarray(c, dtype=float)
    if c.ndim == 1:
        return np.broadcast_to(c, (intervals + 1, c.size))
    if c.shape != (intervals + 1, len(COST_PARAMETERS)):
        raise ValueError(f"cost parameters of shape {c.shape}: expected ({len(COST_PARAMETERS)},) or "
                         f"({intervals + 1}, {len(COST_PARAMETERS)}), a row per node")
    return c


class ShootingFunction:
    """The compiled problem-data function of a prediction on a grid (see the module docstring).

    ``evaluate(X (N+1, nx), U (N, nu), p (np,), c)`` returns a dict of arrays (c: the cost parameters, COST_PARAMETERS,
    one row for every node or a row (N+1, nc) per node, ``node_parameters``):
    F (N, nx), A (N, nx, nx), B (N, nx, nu), r (N, nr), Jr_x (N, nr, nx), Jr_u (N, nr, nu) at the nodes 0..N-1,
    r_N (nr_x,), Jr_N (nr_x, nx) at the last node, g (N+1, ng) and G (N+1, ng, nx) at all nodes.

    ``threads`` (1 or 2): the intervals are compiled as that many functions of about equal RK4 work
    (``split_intervals``), evaluated side by side (``evaluate``).
    """

    def __init__(self, pred: Prediction, grid: Grid, name: str = "mpc_shooting", threads: int = 1) -> None:
        if threads not in (1, 2):
            raise ValueError(f"threads must be 1 or 2, got {threads!r}")
        self.pred, self.grid = pred, grid
        nx, nu, npar, N = pred.nx, pred.nu, pred.np, grid.intervals
        self.nr_x, self.nr_u, self.ng = len(STATE_RESIDUALS), len(INPUT_RESIDUALS), len(CONSTRAINTS)
        self.nr = self.nr_x + self.nr_u
        nc = len(COST_PARAMETERS)
        x, u, p = pred.symbols()
        c = ca.SX.sym("c", nc)
        if any(grid.quasi_steady):
            pred.check_quasi_steady()
        h = ca.SX.sym("h")  # the RK4 step, an argument: one generated step serves every interval length
        jstep, step = {}, {}
        for far in sorted(set(grid.quasi_steady)):  # the full dynamics' step, and the far horizon's
            xn = pred.rk4_step(x, u, p, h, far)
            jstep[far] = ca.Function(f"mpc_rk4_jac{int(far)}", [x, u, p, h], [xn, ca.jacobian(xn, x), ca.jacobian(xn, u)],
                                     {"cse": True})
            step[far] = ca.Function(f"mpc_rk4{int(far)}", [x, u, p, h], [xn])
        if any(grid.quasi_steady):  # a far interval's ends (Prediction.interval_expression): the shaft settled where
            # it starts, the governor where it ends; their Jacobians chain with the steps'
            xs_sym = pred.settle_shaft(x)
            settle_in = ca.Function("mpc_settle_shaft", [x], [xs_sym, ca.jacobian(xs_sym, x)])
            xg_sym = pred.settle_governor(x, p)
            settle_out = ca.Function("mpc_settle_governor", [x, p], [xg_sym, ca.jacobian(xg_sym, x)], {"cse": True})
        r = residual_expressions(pred, x, u, p, c)
        r_x = residual_expressions(pred, x, u, p, c, with_inputs=False)
        g = constraint_expressions(pred, x, p, c)
        node = ca.Function("mpc_node", [x, u, p, c], [r, ca.jacobian(r, x), ca.jacobian(r, u), g, ca.jacobian(g, x)])
        terminal = ca.Function("mpc_terminal", [x, p, c], [r_x, ca.jacobian(r_x, x), g, ca.jacobian(g, x)])
        # one interval of each distinct length: chain its RK4 steps and their Jacobians
        xk, uk, pk, ck = ca.MX.sym("x", nx), ca.MX.sym("u", nu), ca.MX.sym("p", npar), ca.MX.sym("c", nc)
        rk, jrx, jru, gk, jgk = node(xk, uk, pk, ck)
        stage, interval = {}, {}
        for j, kind in enumerate(grid.kinds()):
            length, steps, far = kind
            xs, A, B, xe = xk, ca.MX.eye(nx), ca.MX(nx, nu), xk
            if far:
                xs, A = settle_in(xk)
                xe = xs
            for _ in range(steps):
                xs, jx, ju = jstep[far](xs, uk, pk, length / steps)
                A = ca.mtimes(jx, A)
                B = ca.mtimes(jx, B) + ju
                xe = step[far](xe, uk, pk, length / steps)
            if far:
                xs, jg = settle_out(xs, pk)
                A, B = ca.mtimes(jg, A), ca.mtimes(jg, B)
                xe = settle_out(xe, pk)[0]
            stage[kind] = ca.Function(f"mpc_stage{j}", [xk, uk, pk, ck], [xs, A, B, rk, jrx, jru, gk, jgk])
            interval[kind] = ca.Function(f"mpc_interval{j}", [xk, uk, pk], [xe])
        Xin, Uin, Pin = ca.MX.sym("X", nx * (N + 1)), ca.MX.sym("U", nu * N), ca.MX.sym("P", npar + nc * (N + 1))
        Xm = ca.reshape(Xin, nx, N + 1)
        Um = ca.reshape(Uin, nu, N)
        pm, cm = Pin[:npar], ca.reshape(Pin[npar:], nc, N + 1)  # a column of cost parameters per node
        kinds = grid.interval_kinds()
        calls = [stage[kinds[k]](Xm[:, k], Um[:, k], pm, cm[:, k]) for k in range(N)]
        rN, jrN, gN, jgN = terminal(Xm[:, N], pm, cm[:, N])
        self.parts = split_intervals(grid.steps, threads)
        part_functions = []
        for j, (first, last) in enumerate(self.parts):  # each part: its intervals' blocks (the last part: the terminal's too)
            outs = [ca.horzcat(*[call[o] for call in calls[first:last]]) for o in range(8)]
            ends = [rN, jrN, gN, jgN] if last == N else []
            flat = [ca.vec(ca.densify(o)) for o in outs + ends]  # dense: the C writes every entry
            part_functions.append(ca.Function(f"{name}_part{j}", [Xin, Uin, Pin], [ca.vertcat(*flat)]))
        # the rollout: nodes from x_0 and the inputs (an initial guess consistent with the dynamics)
        x0_in = ca.MX.sym("x0", nx)
        nodes = [x0_in]
        for k in range(N):
            nodes.append(interval[kinds[k]](nodes[-1], Um[:, k], pm))
        self.rollout_symbolic = ca.Function(f"{name}_rollout", [x0_in, Uin, Pin], [ca.vertcat(*nodes)])
        stem = cache_stem("trawlgym_mpc", pred.model.cfg.name, pred.model.options.tag, grid.tag(),
                          f"s{pred.spec.sharpness:g}", f"b{pred.spec.blend:g}", f"t{len(self.parts)}")
        started = time.perf_counter()
        *self._parts, self._rollout = compile_batch(part_functions + [self.rollout_symbolic], stem)
        self.build_s = time.perf_counter() - started
        self.n_parameters = npar
        self.n_cost = nc

    def block_sizes(self, intervals: int, terminal: bool) -> list[tuple[str, tuple[int, int]]]:
        """The (name, (rows, columns)) of the column-major blocks a part of ``intervals`` intervals writes, in order."""
        nx, nu, n = self.pred.nx, self.pred.nu, intervals
        sizes = [("F", (nx, n)), ("A", (nx, nx * n)), ("B", (nx, nu * n)), ("r", (self.nr, n)),
                 ("Jr_x", (self.nr, nx * n)), ("Jr_u", (self.nr, nu * n)), ("g", (self.ng, n)), ("G", (self.ng, nx * n))]
        return sizes + ([("r_N", (self.nr_x, 1)), ("Jr_N", (self.nr_x, nx)), ("g_N", (self.ng, 1)), ("G_N", (self.ng, nx))]
                        if terminal else [])

    def rollout(self, x0: np.ndarray, U: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Nodes (N+1, nx) of the prediction from x0 (nx,) under inputs U (N, nu), parameters p (np,)."""
        pin = np.concatenate([p, np.zeros(self.n_cost * (self.grid.intervals + 1))]).reshape(1, -1)
        out = self._rollout(np.ascontiguousarray(x0, dtype=np.float64).reshape(1, -1),
                            np.ascontiguousarray(U, dtype=np.float64).reshape(1, -1), pin)[0]
        return out.reshape(self.grid.intervals + 1, self.pred.nx)

    def evaluate(self, X: np.ndarray, U: np.ndarray, p: np.ndarray, c: np.ndarray) -> dict:
        """Problem data at the iterate (X, U); see the class docstring for the shapes. With two parts, the first is
        evaluated in a worker thread while this one evaluates the second (ctypes releases the GIL): the same C on
        the same numbers, so the data are the same bit for bit."""
        N, nx, nu = self.grid.intervals, self.pred.nx, self.pred.nu
        xin = np.ascontiguousarray(X, dtype=np.float64).reshape(1, -1)  # rows of X are nodes: vec of (nx, N+1) column-major
        uin = np.ascontiguousarray(U, dtype=np.float64).reshape(1, -1)
        pin = np.concatenate([p, node_parameters(c, N).ravel()]).reshape(1, -1)
        if len(self._parts) == 1:
            outs = [self._parts[0](xin, uin, pin)[0]]
        else:
            pending = _worker().submit(self._parts[0], xin, uin, pin)
            last = self._parts[1](xin, uin, pin)[0]
            outs = [pending.result()[0], last]
        blocks: dict[str, list] = {}
        for out, (first, end) in zip(outs, self.parts):
            k = 0
            for key, (rows, cols) in self.block_sizes(end - first, end == N):
                size = rows * cols
                blocks.setdefault(key, []).append(out[k:k + size].reshape(cols, rows).T)  # column-major block
                k += size
        data = {key: v[0] if len(v) == 1 else np.concatenate(v, axis=1) for key, v in blocks.items()}
        return {
            "F": data["F"].T,
            "A": data["A"].reshape(nx, N, nx).transpose(1, 0, 2),
            "B": data["B"].reshape(nx, N, nu).transpose(1, 0, 2),
            "r": data["r"].T,
            "Jr_x": data["Jr_x"].reshape(self.nr, N, nx).transpose(1, 0, 2),
            "Jr_u": data["Jr_u"].reshape(self.nr, N, nu).transpose(1, 0, 2),
            "g": np.vstack([data["g"].T, data["g_N"].T]),
            "G": np.concatenate([data["G"].reshape(self.ng, N, nx).transpose(1, 0, 2), data["G_N"][None]], axis=0),
            "r_N": data["r_N"][:, 0],
            "Jr_N": data["Jr_N"],
        }


def split_intervals(steps: tuple[int, ...], threads: int) -> list[tuple[int, int]]:
    """Contiguous parts [first, end) of the intervals, one per thread (at most one per interval), each with about the
    same number of RK4 steps (the work of an interval's data is its steps')."""
    n = len(steps)
    threads = max(1, min(int(threads), n))
    if threads == 1:
        return [(0, n)]
    total, cuts, done = float(sum(steps)), [0], 0.0
    for k, m in enumerate(steps):
        done += m
        if len(cuts) < threads and done >= total * len(cuts) / threads and k + 1 < n:
            cuts.append(k + 1)
    cuts.append(n)
    return list(zip(cuts[:-1], cuts[1:]))


_WORKER: ThreadPoolExecutor | None = None


def _worker() -> ThreadPoolExecutor:
    """This process's one worker thread for the shooting parts (made when first needed, and afresh after a fork: a
    forked child has none of its parent's threads)."""
    global _WORKER
    if _WORKER is None:
        _WORKER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mpc_shooting")
    return _WORKER


def _forget_worker() -> None:
    global _WORKER
    _WORKER = None


os.register_at_fork(after_in_child=_forget_worker)
