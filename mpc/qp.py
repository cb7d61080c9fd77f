"""One real-time iteration: the Gauss-Newton QP of the multiple-shooting problem, solved by HPIPM.

At the iterate (X, U) the shooting function (mpc.shooting) gives the interval ends F_k, the sensitivities
A_k, B_k, the residuals r and the constraint functions g with their Jacobians. The QP in the steps
(dx_k, du_k) and the slacks s_k (Diehl, Bock, Schloeder 2005; reference/control.md section 3):

    min  sum_k 1/2 |r_k + Jx_k dx_k + Ju_k du_k|^2 + 1/2 |r_N + J_N dx_N|^2 + sum_k (rho 1's_k + 1/2 q |s_k|^2)
         + sum_k 1/2 mu |du_k / du_scale|^2                                      (proximal: damps the steps)
    s.t. dx_{k+1} = A_k dx_k + B_k du_k + (F_k - x_{k+1})                      (gap rows)
         g_{k+1} + G_{k+1} dx_{k+1} <= E s_k,  s_k >= 0                       (soft constraints at node k+1,
                                                                              written through the gap rows)
         dx_0 = x_measured - x_0;  input bounds;  actuator bounds and per-iteration step limits on dx_k

The constraints of node k+1 are expressed in the variables of stage k (substituting its gap row), so the
QP keeps HPIPM's stage structure ([x0 u0 x1 u1 ... xN], rows [gap0 lincon0 gap1 ...]) with the slacks as
extra stage inputs. The L1 penalty is exact: once rho exceeds the largest constraint multiplier, a problem
that is feasible has the same solution with or without the softening (Nocedal & Wright 17.2); the small
quadratic q keeps HPIPM's stage Hessians positive definite and has zero gradient at s = 0.

HPIPM is called directly through ``casadi.conic`` (embedding it in an MX function segfaulted in CasADi
3.8.2). The sparsity patterns are fixed at construction; each iteration fills their nonzeros from numpy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .shooting import CONSTRAINT_SLACK, CONSTRAINTS, SLACKS, ShootingFunction

INF = 1e8  # HPIPM's infinity (casadi's hpipm plugin replaces inf by this)
LEVENBERG = 1e-8  # added to every diagonal of the Gauss-Newton Hessian
SHOOTING_DATA = ("F", "A", "B", "G", "g", "r", "Jr_x", "Jr_u", "r_N", "Jr_N")  # what solve() reads of the shooting data
NONFINITE = "non-finite shooting data"  # QpResult.status when the rollout or the iterate is not finite


def _csc_positions(rows: list, cols: list) -> np.ndarray:
    """The nonzero index (column-major, CasADi's CSC order) of each of a list of distinct (row, col) triplets."""
    order = np.lexsort((np.asarray(rows), np.asarray(cols)))
    position = np.empty(len(rows), dtype=np.intp)
    position[order] = np.arange(len(rows))
    return position


@dataclass
class QpResult:
    success: bool
    status: str
    dX: np.ndarray  # (N+1, nx)
    dU: np.ndarray  # (N, nu)
    S: np.ndarray  # (N, ns) slacks of the constraints at nodes 1..N
    iterations: int
    # the NLP's stationarity at the linearisation point with the QP's multipliers, |grad_w L|_inf = |H w|_inf (the QP's
    # scaled variables; GaussNewtonQp._stationarity); IPOPT: its final dual infeasibility inf_du; NaN when unknown
    kkt_residual: float = math.nan


class GaussNewtonQp:
    """The RTI QP of a shooting function (see the module docstring). ``solve`` returns a QpResult."""

    def __init__(self, shooting: ShootingFunction, penalty, penalty_quadratic: float, max_iter: int = 50,
                 x_scale: np.ndarray | None = None, u_scale: np.ndarray | None = None, proximal: float = 0.0,
                 tolerance: float = 1e-6) -> None:
        self.sh = shooting
        pred, N = shooting.pred, shooting.grid.intervals
        self.N, self.nx, self.nu = N, pred.nx, pred.nu
        self.ns, self.ng = len(SLACKS), len(CONSTRAINTS)
        self.nv = self.nu + self.ns
        # the QP's variables are the steps divided by these scales (states in N m and m next to rad and rad/s)
        self.dx = np.ones(self.nx) if x_scale is None else np.asarray(x_scale, dtype=float)
        self.du = np.ones(self.nu) if u_scale is None else np.asarray(u_scale, dtype=float)
        nx, nv, ng = self.nx, self.nv, self.ng
        self.off_x = np.array([k * (nx + nv) for k in range(N + 1)])
        self.off_u = self.off_x[:N] + nx
        self.n_var = N * (nx + nv) + nx
        self.off_gap = np.array([k * (nx + ng) for k in range(N)])
        self.off_con = self.off_gap + nx
        self.n_con = N * (nx + ng)
        self.E = np.zeros((ng, self.ns))
        for i, name in enumerate(CONSTRAINTS):
            self.E[i, SLACKS.index(CONSTRAINT_SLACK[name])] = 1.0
        # L1 weight per slack (order of SLACKS): a number for all, or one each. The QP sees every slack at the
        # smallest weight, the rows of a slack with a larger weight multiplied by weight / smallest: the same problem
        # (the slack in scaled units), without a 1e5 gradient next to O(1) curvature, which stalls the interior point
        rho = np.broadcast_to(np.asarray(penalty, dtype=float), (self.ns,)).copy()
        self.penalty_quadratic = float(penalty_quadratic)
        self.penalty = np.full(self.ns, rho.min())
        self.slack_scale = rho / rho.min()
        self.row_scale = np.array([self.slack_scale[SLACKS.index(CONSTRAINT_SLACK[name])] for name in CONSTRAINTS])
        # sparsity: dense stage blocks of H; A: [A_k B_k 0 | -I] and [G A_k, G B_k, -E] (triplets in block order)
        h_rows, h_cols, a_rows, a_cols = [], [], [], []
        nb = nx + nv
        for k in range(N):
            idx = np.arange(self.off_x[k], self.off_x[k] + nb)
            rr, cc = np.meshgrid(idx, idx, indexing="ij")
            h_rows.append(rr.ravel()), h_cols.append(cc.ravel())
            rows = np.arange(self.off_gap[k], self.off_gap[k] + nx + ng)
            rr, cc = np.meshgrid(rows, idx, indexing="ij")
            a_rows.append(rr.ravel()), a_cols.append(cc.ravel())
            a_rows.append(np.arange(self.off_gap[k], self.off_gap[k] + nx))
            a_cols.append(np.arange(self.off_x[k + 1], self.off_x[k + 1] + nx))
        idx = np.arange(self.off_x[N], self.off_x[N] + nx)
        rr, cc = np.meshgrid(idx, idx, indexing="ij")
        h_rows.append(rr.ravel()), h_cols.append(cc.ravel())
        hr, hc, ar, ac = (np.concatenate(v).tolist() for v in (h_rows, h_cols, a_rows, a_cols))
        self.h_sp = ca.Sparsity.triplet(self.n_var, self.n_var, hr, hc)
        self.a_sp = ca.Sparsity.triplet(self.n_con, self.n_var, ar, ac)
        self.h_nz, self.a_nz = _csc_positions(hr, hc), _csc_positions(ar, ac)  # triplet (block) order -> nonzero
        opts = {"N": N, "nx": [nx] * (N + 1), "nu": [nv] * N + [0], "ng": [ng] * N + [0], "inf": INF, "error_on_fail": False,
                # speed_abs from mu0 = 100 to residuals of 1e-6 (scaled units): 10 iterations where the defaults take 15,
                # steps within 3e-3 of the tight solution (measured on BF 8 QPs)
                "hpipm": {"iter_max": int(max_iter), "mode": "speed_abs", "mu0": 100.0, "res_g_max": tolerance,
                          "res_b_max": tolerance, "res_d_max": tolerance, "res_m_max": tolerance}}
        self.solver = ca.conic("mpc_qp", "hpipm", {"h": self.h_sp, "a": self.a_sp}, opts)
        # zero-copy calls: the solver reads and writes these arrays (casadi Function.buffer: converting ~10^4
        # numpy values to DM costs more than the QP). The pointers are set again before every call: with the
        # hpipm plugin of CasADi 3.8.2 a later call through the buffer otherwise leaves the outputs unwritten.
        self._buffer, self._call = self.solver.buffer()
        self.args = {name: np.zeros(self.solver.nnz_in(i)) for i, name in enumerate(self.solver.name_in())}
        self.res = {name: np.zeros(self.solver.nnz_out(i)) for i, name in enumerate(self.solver.name_out())}
        self._eye_block = np.eye(nb)
        self._slack_diag = np.zeros(nb)
        self._slack_diag[nx:nx + self.nu] = proximal  # Levenberg-Marquardt on the input steps (scaled)
        self._slack_diag[nx + self.nu:] = penalty_quadratic

    def solve(self, data: dict, X: np.ndarray, U: np.ndarray, x_measured: np.ndarray, bounds: dict) -> QpResult:
        """One QP at the iterate (X, U) with the shooting ``data`` there.

        bounds: ``dx_lower``/``dx_upper`` (N+1, nx) on the state steps (node 0 is set to the measurement here),
        ``u_lower``/``u_upper`` (nu,) or (N, nu) absolute input bounds, ``constraint_upper`` (ng,) upper bounds of g (0 for an
        active soft constraint, INF to drop one), optionally ``slack_upper`` (0 makes every soft constraint hard).
        """
        N, nx, nu, ng, ns = self.N, self.nx, self.nu, self.ng, self.ns
        nb = nx + self.nv
        dx, du = self.dx, self.du
        if not all(np.isfinite(v).all() for v in (*(data[k] for k in SHOOTING_DATA), X, U, x_measured)):
            # a diverged rollout (an overflow in the prediction): no QP to pose; the planner falls back as on a failure
            return QpResult(False, NONFINITE, np.zeros((N + 1, nx)), np.zeros((N, nu)), np.zeros((N, ns)), 0)
        gap = (data["F"] - X[1:]) / dx
        As = data["A"] * dx[None, None, :] / dx[None, :, None]
        Bs = data["B"] * du[None, None, :] / dx[None, :, None]
        rs = self.row_scale
        Gs = data["G"][1:] * dx[None, None, :] * rs[None, :, None]
        # Hessian blocks J'J of the scaled residual Jacobians, the slacks' quadratic, Levenberg on the diagonal
        J = np.concatenate([data["Jr_x"] * dx, data["Jr_u"] * du], axis=2)
        Hb = np.zeros((N, nb, nb))
        Hb[:, :nx + nu, :nx + nu] = np.einsum("kri,krj->kij", J, J)
        Hb += (self._slack_diag + LEVENBERG) * self._eye_block
        gb = np.zeros((N, nb))
        gb[:, :nx + nu] = np.einsum("kri,kr->ki", J, data["r"])
        gb[:, nx + nu:] = self.penalty
        JN = data["Jr_N"] * dx
        HN = JN.T @ JN + LEVENBERG * np.eye(nx)
        # constraint blocks: [A B 0; G A, G B, -E] and the -I of the next node
        M = np.zeros((N, nx + ng, nb))
        M[:, :nx, :nx], M[:, :nx, nx:nx + nu] = As, Bs
        M[:, nx:, :nx] = np.einsum("kgi,kij->kgj", Gs, As)
        M[:, nx:, nx:nx + nu] = np.einsum("kgi,kij->kgj", Gs, Bs)
        M[:, nx:, nx + nu:] = -self.E
        a = self.args
        a["h"][self.h_nz] = np.concatenate([Hb.reshape(-1), HN.reshape(-1)])
        a["a"][self.a_nz] = np.concatenate([M.reshape(N, -1), -np.ones((N, nx))], axis=1).reshape(-1)
        a["g"][:] = np.concatenate([gb.reshape(-1), JN.T @ data["r_N"]])
        lba, uba = np.empty((N, nx + ng)), np.empty((N, nx + ng))
        lba[:, :nx] = uba[:, :nx] = -gap
        lba[:, nx:] = -INF
        uba[:, nx:] = (bounds["constraint_upper"] * rs)[None, :] - data["g"][1:] * rs[None, :] - np.einsum("kgi,ki->kg", Gs, gap)
        a["lba"][:], a["uba"][:] = lba.reshape(-1), np.minimum(uba.reshape(-1), INF)
        lo, hi = np.empty((N, nb)), np.empty((N, nb))
        lo[:, :nx], hi[:, :nx] = bounds["dx_lower"][:N] / dx, bounds["dx_upper"][:N] / dx
        lo[:, nx:nx + nu], hi[:, nx:nx + nu] = (bounds["u_lower"] - U) / du, (bounds["u_upper"] - U) / du
        lo[:, nx + nu:], hi[:, nx + nu:] = 0.0, bounds.get("slack_upper", INF)
        lbx = np.concatenate([lo.reshape(-1), bounds["dx_lower"][N] / dx])
        ubx = np.concatenate([hi.reshape(-1), bounds["dx_upper"][N] / dx])
        lbx[:nx] = ubx[:nx] = (x_measured - X[0]) / dx
        lbx[lbx < -INF / 1e3], ubx[ubx > INF / 1e3] = -INF, INF  # unbounded stays unbounded after scaling
        a["lbx"][:], a["ubx"][:] = lbx, ubx
        for i, name in enumerate(self.solver.name_in()):
            self._buffer.set_arg(i, memoryview(self.args[name]))
        for i, name in enumerate(self.solver.name_out()):
            self._buffer.set_res(i, memoryview(self.res[name]))
        self._call()
        stats = self._buffer.stats()
        w = self.res["x"]
        W = w[:N * nb].reshape(N, nb)
        dX = np.vstack([W[:, :nx], w[N * nb:][None, :]]) * dx
        dU = W[:, nx:nx + nu] * du
        S = W[:, nx + nu:] / self.slack_scale  # back in units of g
        success = bool(stats.get("success", False)) and bool(np.isfinite(w).all())
        return QpResult(success, str(stats.get("return_status", "")), dX, dU, S, int(stats.get("iter_count", -1)),
                        self._stationarity(Hb, HN, W, w[N * nb:]))

    @staticmethod
    def _stationarity(Hb: np.ndarray, HN: np.ndarray, W: np.ndarray, wN: np.ndarray) -> float:
        """The NLP's KKT stationarity at the linearisation point with the QP's multipliers, |grad_w L|_inf (scaled
        variables). The QP's optimality, H w + grad f + A' lam = 0 (lam with the bounds' multipliers), makes it |H w|,
        H the QP's Hessian (Gauss-Newton, Levenberg, proximal) and w its step: 0 when the real-time iterations have
        converged. Computed from H w because CasADi's HPIPM interface returns neither HPIPM's residuals nor the
        dynamics rows' multipliers (its lam_a holds the inequality rows only). Hb (N, nb, nb), HN: the stage and
        terminal Hessian blocks; W (N, nb), wN: the step."""
        stages = np.einsum("kij,kj->ki", Hb, W)
        return float(max(np.abs(stages).max(), np.abs(HN @ wN).max()))
