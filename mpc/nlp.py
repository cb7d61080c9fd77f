"""The MPC's problem as a full NLP for IPOPT: the cold start of an episode and the robust alternative to RTI.

The same multiple-shooting problem as the RTI QP (mpc.qp) without the linearisation: nodes X, inputs U and
slacks S, the least-squares cost of mpc.shooting's residuals plus the exact L1 penalty on the slacks,
X_{k+1} = F(X_k, U_k) over the prediction's RK4 steps, the soft constraints g(X_{k+1}) <= E S_k, the actuator
and input bounds, X_0 = the estimate. Variables are scaled by the prediction's step scales; the Hessian is
IPOPT's limited-memory approximation (the exact Hessian of the force code is hundreds of thousands of
operations). The CasADi virtual machine evaluates it (no C build), so it costs seconds, once per episode.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .planner import Planner, slack_penalties
from .qp import INF, QpResult
from .shooting import CONSTRAINT_SLACK, CONSTRAINTS, SLACKS, constraint_expressions, node_parameters, residual_expressions


class IpoptProblem:
    """The NLP of a planner's grid (built once per planner's shooting function; see the module docstring)."""

    def __init__(self, planner: Planner, max_iter: int) -> None:
        pred, grid = planner.pred, planner.grid
        N, nx, nu, ns, ng = grid.intervals, pred.nx, pred.nu, len(SLACKS), len(CONSTRAINTS)
        self.N, self.nx, self.nu, self.ns = N, nx, nu, ns
        xs, us = pred.step_scales()
        self.x_scale, self.u_scale = xs, us
        x, u, p = pred.symbols()
        c = ca.SX.sym("c", planner.sh.n_cost)
        F = {kind: pred.interval_function(*kind, name=f"mpc_interval{j}") for j, kind in enumerate(grid.kinds())}
        stage_r = ca.Function("r", [x, u, p, c], [residual_expressions(pred, x, u, p, c)])
        term_r = ca.Function("rN", [x, p, c], [residual_expressions(pred, x, u, p, c, with_inputs=False)])
        cons = ca.Function("g", [x, p, c], [constraint_expressions(pred, x, p, c)])
        E = np.zeros((ng, ns))
        for i, name in enumerate(CONSTRAINTS):
            E[i, SLACKS.index(CONSTRAINT_SLACK[name])] = 1.0
        Xs, Us, Ss = ca.MX.sym("X", nx, N + 1), ca.MX.sym("U", nu, N), ca.MX.sym("S", ns, N)
        P, C = ca.MX.sym("p", pred.np), ca.MX.sym("c", planner.sh.n_cost, N + 1)  # a column per node
        X = Xs * ca.repmat(ca.DM(xs), 1, N + 1)
        U = Us * ca.repmat(ca.DM(us), 1, N)
        Fm = ca.horzcat(*[F[kind](X[:, k], U[:, k], P) for k, kind in enumerate(grid.interval_kinds())])
        r = stage_r.map(N)(X[:, :N], U, P, C[:, :N])
        rN = term_r(X[:, N], P, C[:, N]) * planner.terminal_factor
        g = cons.map(N)(X[:, 1:], P, C[:, 1:]) - ca.mtimes(ca.DM(E), Ss)
        q = planner.config.constraints.penalty_quadratic
        rho = ca.DM(slack_penalties(planner.config))
        J = 0.5 * ca.sumsqr(r) + 0.5 * ca.sumsqr(rN) + ca.dot(rho, ca.sum2(Ss)) + 0.5 * q * ca.sumsqr(Ss)
        gaps = (X[:, 1:] - Fm) / ca.repmat(ca.DM(xs), 1, N)
        w = ca.vertcat(ca.vec(Xs), ca.vec(Us), ca.vec(Ss))
        self.n_gap, self.n_con = nx * N, ng * N
        nlp = {"x": w, "p": ca.vertcat(P, ca.vec(C)), "f": J, "g": ca.vertcat(ca.vec(gaps), ca.vec(g))}
        opts = {"ipopt.max_iter": int(max_iter), "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
                "ipopt.hessian_approximation": "limited-memory", "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4,
                "ipopt.acceptable_iter": 5, "ipopt.mu_strategy": "adaptive"}
        self.solver = ca.nlpsol("mpc_ipopt", "ipopt", nlp, opts)

    def solve(self, planner: Planner, x0: np.ndarray, p: np.ndarray, c: np.ndarray, constraint_upper: np.ndarray) -> bool:
        """Solve from the planner's plan; on success the plan (X, U, S) becomes IPOPT's solution (the caller accepts
        it). True if IPOPT succeeded. The solve's status, iterations and final dual infeasibility go to
        ``planner.last_nlp`` (mpc.record)."""
        N, nx, nu, ns = self.N, self.nx, self.nu, self.ns
        b = planner.bounds
        xl, xu = np.full((N + 1, nx), -INF), np.full((N + 1, nx), INF)
        for name in planner.actuators:
            i = planner.pred.ix[name]
            xl[:, i] = b.state_lower.get(name, -INF)
            xu[:, i] = b.state_upper.get(name, INF)
        xl[0] = xu[0] = x0
        ul, uu = np.tile(b.input_lower, (N, 1)), np.tile(b.input_upper, (N, 1))
        lbw = np.concatenate([(xl / self.x_scale).ravel(), (ul / self.u_scale).ravel(), np.zeros(N * ns)])
        ubw = np.concatenate([(xu / self.x_scale).ravel(), (uu / self.u_scale).ravel(), np.full(N * ns, INF)])
        lbw[lbw < -INF / 1e3], ubw[ubw > INF / 1e3] = -np.inf, np.inf
        w0 = np.concatenate([(planner.X / self.x_scale).ravel(), (planner.U / self.u_scale).ravel(), np.zeros(N * ns)])
        lbg = np.concatenate([np.zeros(self.n_gap), np.full(self.n_con, -np.inf)])
        ubg = np.concatenate([np.zeros(self.n_gap), np.tile(np.where(constraint_upper >= INF, np.inf, constraint_upper), N)])
        sol = self.solver(x0=np.clip(w0, lbw, ubw), lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, p=np.concatenate([p, node_parameters(c, N).ravel()]))
        stats = self.solver.stats()
        ok = bool(stats["success"])
        planner.last_nlp = ipopt_result(stats)
        w = np.asarray(sol["x"]).ravel()
        if ok and np.isfinite(w).all():
            planner.X = w[: (N + 1) * nx].reshape(N + 1, nx) * self.x_scale
            planner.U = w[(N + 1) * nx:(N + 1) * nx + N * nu].reshape(N, nu) * self.u_scale
            planner.S = w[(N + 1) * nx + N * nu:].reshape(N, ns)
            return True
        return False


def ipopt_result(stats: dict) -> QpResult:
    """IPOPT's ``stats()`` as a QpResult without steps: success, return status, iterations and the final dual
    infeasibility inf_du (IPOPT's scaled stationarity residual) as ``kkt_residual``."""
    inf_du = stats.get("iterations", {}).get("inf_du") or [np.nan]
    return QpResult(bool(stats.get("success", False)), str(stats.get("return_status", "")), None, None, None,
                    int(stats.get("iter_count", -1)), float(inf_du[-1]))


_PROBLEMS: dict = {}


def solve_ipopt(planner: Planner, x0: np.ndarray, p: np.ndarray, c: np.ndarray, constraint_upper: np.ndarray,
                max_iter: int) -> bool:
    """IPOPT on the planner's problem from its present plan. The NLP is built once per shooting function, penalty
    and iteration limit and shared by the planners (ships) that have them."""
    con = planner.config.constraints
    key = (planner.sh, con.penalty, con.torque_penalty, con.penalty_quadratic, planner.terminal_factor, max_iter)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = IpoptProblem(planner, max_iter)
    return _PROBLEMS[key].solve(planner, x0, p, c, constraint_upper)
