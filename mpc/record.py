"""The MPC's per-sample record (issue 18 item 6): what each sample's solve did and what its plan predicts, as arrays.

mpc.controller.ShipMpc appends one row per sample once the sample's commands are final (it only reads: the plan, the
solver's result, the clocks), and ``reset()`` empties it; agents.mpc_controller.MPCController.record(ship) hands it
out. ``MpcRecord.as_arrays()`` gives numpy arrays, one row per sample (``n`` samples, ``K`` shooting intervals):

=========================  =========  ==========================================================================
key                        shape      what (units)
=========================  =========  ==========================================================================
time_s                     (n,)       the sample's time from the episode's first sample (s), the control interval apart
path                       (n,) int8  how the applied plan came about: an index into ``PATHS`` (names in ``PATH_DOC``)
status                     (n,) str   the solve's status: HPIPM's (``HPIPM_STATUS`` names), IPOPT's return status, ...
success                    (n,) bool  the solver reported success (a success over the time budget is still ``timeout``)
iterations                 (n,) int   the solve's iterations (HPIPM's interior-point, IPOPT's); -1 without a solve
cost                       (n,)       the NLP's objective (mpc.nlp's J) at the applied plan, the model evaluated at its
                                      nodes, with the least slacks that make it feasible (s = max(0, g))
cost_penalty               (n,)       the slacks' part of ``cost`` (L1 + quadratic): what the plan's violations cost
kkt_residual               (n,)       stationarity: |grad_w Lagrangian|_inf of the NLP at the QP's linearisation point
                                      with the QP's multipliers, = |H w|_inf (mpc.qp; the QP's scaled variables: 0
                                      when the RTI has converged); IPOPT: its final inf_du; NaN without a solve
step                       (n,)       the RTI step's largest input change over the input's range (the SQP
                                      convergence test of Planner.converge); NaN on other paths
slack                      (n, 4)     the solver's slacks of the applied plan, largest over the horizon, per ``SLACKS``
                                      group (units of the constraint: ratio, ratio, m, rad), >= 0 (IPOPT's bound
                                      relaxation, -1e-8, clipped); after a fallback those of the plan it shifts
slack_max, slack_constraint (n,)      the largest of ``slack`` and its group (index into ``SLACKS``; -1: none above
                                      ``SLACK_ZERO``, the solvers' tolerance: an interior point leaves ~1e-10)
constraint                 (n, 6)     each soft constraint's g (<= 0: met; > 0: by how much it is violated) at the
                                      applied plan, largest over the nodes 1..K, per ``CONSTRAINTS``
shaft_torque_ratio         (n, K+1)   the plan's predicted propeller torque / Q_rated at its nodes (the first now)
engine_load_ratio          (n, K+1)   predicted engine load (Q_prop + Q_PTO) / Q_rated (the torque constraint reads the
                                      requested load, Prediction.requested_load_ratio: the same unless the PTO is capped)
thruster_power_ratio       (n, K+1)   predicted thruster power / rated power
<signal>_max               (n,)       the largest of each of the three over the planned nodes 1..K (node 0 is now)
cross_track_m              (n, K+1)   the plan's midships y (m, to starboard) in the active leg's track frame
gear_cross_track_m         (n, K+1)   the plan's gear y (m; NaN when the prediction tows no gear)
solve_s                    (n,)       wall time of the sample's solve (s): the cold start, the RTI (shooting + QP) or
                                      the IPOPT solve; 0 when the sample had none
sample_s, sample_cpu_s     (n,)       the whole sample's wall and thread-CPU time (s), the record itself excluded
=========================  =========  ==========================================================================

A sample without a plan to evaluate (an error before its references) has NaN in the fields from ``cost`` on. The nodes
are at ``node_time_s`` (0 and the grid's interval ends) from the sample. The plan's path over the ground in
earth coordinates, for plotting over a chart, is agents.mpc_controller.MPCController.predicted_paths (the last plan
of every ship); ``cross_track_m`` here keeps every sample's. ``to_csv(path)`` writes the stored columns (one per
horizon node: ``engine_load_ratio_0`` ...), ``read_csv(path)`` reads them back to the same arrays, ``plot(path)``
draws the key series against time (matplotlib, Agg).

Rows are numpy float rows appended to a list (one per sample, stacked when read): a 3,000-sample episode holds
3,000 x 86 floats (K = 12), 2 MB. The plan part of a row is one compiled call (PlanMetrics).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Union

import casadi as ca
import numpy as np

from ship.cache import cache_stem
from ship.codegen import compile_batch

from .prediction import Prediction
from .shooting import (COST_PARAMETERS, CONSTRAINT_SLACK, CONSTRAINTS, SLACKS, STATE_RESIDUALS, Grid,
                       constraint_expressions, node_parameters, residual_expressions)

PATHS = ("rti", "ipopt", "cold_ipopt", "cold_sqp", "cold_failed", "qp_failed", "timeout", "error")
PATH_DOC = {
    "rti": "one real-time iteration: the Gauss-Newton QP (HPIPM) accepted",
    "ipopt": "solver mode ipopt: the full NLP solved by IPOPT this sample",
    "cold_ipopt": "the episode's first plan: damped SQP steps, then IPOPT converged",
    "cold_sqp": "the episode's first plan by SQP iterations to convergence (cold_start sqp, or IPOPT failed)",
    "cold_failed": "the cold start did not converge: its last plan is applied (counted as cold_start_failures)",
    "qp_failed": "the solve failed (status not success, non-finite step, solver error): the shifted previous plan",
    "timeout": "the solve took longer than solver.time_budget_s: discarded, the shifted previous plan",
    "error": "an exception in the sample (observer, measurements): the shifted previous plan, or held actuators",
}
SLACK_ZERO = 1e-6  # a slack at most this is no softening: the QP's and IPOPT's tolerances (mpc.qp, mpc.nlp)
HPIPM_STATUS = {0: "SUCCESS", 1: "MAX_ITER", 2: "MIN_STEP", 3: "NAN_SOL", 4: "INCONS_EQ"}  # hpipm_status enum
SIGNALS = ("shaft_torque_ratio", "engine_load_ratio", "thruster_power_ratio")
# a row: the SAMPLE fields (the solve and the clocks, from ShipMpc), then PlanMetrics' outputs (PLAN_SCALARS, GROUPS,
# HORIZON: the applied plan evaluated; NaN when the sample had no plan or failed before its references)
SAMPLE = ("time_s", "path", "success", "iterations", "kkt_residual", "solve_s", "sample_s", "sample_cpu_s")
PLAN_SCALARS = ("cost", "cost_penalty", "step")
SCALARS = SAMPLE + PLAN_SCALARS
GROUPS = {"slack": SLACKS, "constraint": CONSTRAINTS}  # (n, len) columns, named by these
HORIZON = SIGNALS + ("cross_track_m", "gear_cross_track_m")


def status_name(status: str) -> str:
    """A QpResult status as a name: HPIPM's integer codes by ``HPIPM_STATUS`` (``"0"`` -> ``"SUCCESS"``), else as is."""
    return HPIPM_STATUS.get(int(status), status) if status.isdigit() else status


def plan_terms(terminal_factor: float, penalty: np.ndarray, penalty_quadratic: float,
               input_span: np.ndarray) -> np.ndarray:
    """The config-side inputs of PlanMetrics (one ship's): the terminal residuals' factor sqrt(terminal / the last interval),
    the slacks' quadratic weight, the L1 penalty per SLACKS group (mpc.nlp's objective) and each input's bound range
    (the step's unit, Planner.step_size)."""
    return np.concatenate([[terminal_factor, penalty_quadratic], np.asarray(penalty, dtype=float),
                           np.asarray(input_span, dtype=float)])


class PlanMetrics:
    """The compiled evaluation of an applied plan for the record: one C call gives the plan part of a row (the
    PLAN_SCALARS, GROUPS and HORIZON fields in that order), shared by the ships of a build.

    From the plan's nodes X (K+1, nx), inputs U (K, nu), the solver's slacks S (K, ns), the step dU (K, nu; None: no
    RTI step, ``step`` NaN), the prediction's and the cost's parameters p, c and ``terms`` (``plan_terms``): ``cost``
    = mpc.nlp's objective 1/2 sum_k |r_k|^2 + 1/2 |t_f r_K|^2 + sum rho s + 1/2 q |s|^2 with the model at the nodes
    and the least slacks that make the plan feasible, s_k = max(0, g at node k+1) per group; ``cost_penalty`` its
    slack part; ``step`` max |dU| / span; ``slack`` the solver's, max(0, largest over the horizon) per group;
    ``constraint`` each g's largest over nodes 1..K; the SIGNALS, midships y and gear y (NaN without a gear) at every
    node. (The arithmetic is in the C: numpy's per-call overhead on a dozen small arrays cost more than the model.)"""

    def __init__(self, pred: Prediction, grid: Grid) -> None:
        self.pred, self.grid = pred, grid
        K, nx, nu, ns = grid.intervals, pred.nx, pred.nu, len(SLACKS)
        self.sizes = {"X": (K + 1) * nx, "U": K * nu, "S": K * ns, "dU": K * nu}
        self.width = len(PLAN_SCALARS) + sum(len(v) for v in GROUPS.values()) + len(HORIZON) * (K + 1)
        f = self._function()
        stem = cache_stem("trawlgym_mpc_record", pred.model.cfg.name, pred.model.options.tag, f"N{K}",
                          f"s{pred.spec.sharpness:g}", f"b{pred.spec.blend:g}")
        self._fn = compile_batch([f], stem)[0]
        self._unused = np.zeros((1, 1))
        self._zero_step = np.zeros((K, nu))

    def _function(self) -> ca.Function:
        pred, K = self.pred, self.grid.intervals
        nx, nu, ns, npar, nc = pred.nx, pred.nu, len(SLACKS), pred.np, len(COST_PARAMETERS)
        x, u, p = pred.symbols()
        c = ca.SX.sym("c", nc)
        sig = pred.signal_expressions(x, p)
        node = ca.Function("mpc_record_node", [x, u, p, c], [residual_expressions(pred, x, u, p, c),
                           constraint_expressions(pred, x, p, c), ca.vertcat(*[sig[n] for n in SIGNALS])])
        row = ca.SX.sym("plan", sum(self.sizes.values()))
        parts, k = {}, 0
        for name, rows in (("X", nx), ("U", nu), ("S", ns), ("dU", nu)):  # node-major rows of numpy's (K(+1), n) arrays
            parts[name] = ca.reshape(row[k:k + self.sizes[name]], rows, self.sizes[name] // rows)
            k += self.sizes[name]
        X, U, S, dU = parts["X"], parts["U"], parts["S"], parts["dU"]
        nC = nc * (K + 1)  # a column of cost parameters per node (mpc.shooting.node_parameters)
        prow = ca.SX.sym("p", npar + nC + 2 + ns + nu)
        P, C = prow[:npar], ca.reshape(prow[npar:npar + nC], nc, K + 1)
        tf, q = prow[npar + nC], prow[npar + nC + 1]
        rho, span = prow[npar + nC + 2:npar + nC + 2 + ns], prow[npar + nC + 2 + ns:]
        nodes = [node(X[:, j], U[:, j] if j < K else ca.SX.zeros(nu), P, C[:, j]) for j in range(K + 1)]
        R = ca.horzcat(*[n[0] for n in nodes])
        G = ca.horzcat(*[n[1] for n in nodes[1:]])  # (ng, K): the constrained nodes 1..K
        SIG = ca.horzcat(*[n[2] for n in nodes])
        least = ca.vertcat(*[_group_max(G, s) for s in SLACKS])
        least = ca.fmax(least, 0.0)
        penalty = ca.dot(rho, ca.sum2(least)) + 0.5 * q * ca.sumsqr(least)
        cost = 0.5 * ca.sumsqr(R[:, :K]) + 0.5 * tf**2 * ca.sumsqr(R[:len(STATE_RESIDUALS), K])
        step = ca.mmax(ca.fabs(dU) / ca.repmat(span, 1, K))
        slack = ca.vertcat(*[ca.fmax(ca.mmax(S[j, :]), 0.0) for j in range(ns)])
        worst = ca.vertcat(*[ca.mmax(G[i, :]) for i in range(len(CONSTRAINTS))])
        ix = pred.ix
        gear_y = X[ix["gear_y"], :] if "gear_y" in ix else ca.SX.ones(1, K + 1) * np.nan
        signals = [SIG[i, :].T for i in range(len(SIGNALS))]
        out = ca.vertcat(cost + penalty, penalty, step, slack, worst, *signals, X[ix["y"], :].T, gear_y.T)
        return ca.Function("mpc_plan_record", [row, ca.SX.sym("unused", 1), prow], [out], {"cse": True})

    def evaluate(self, X: np.ndarray, U: np.ndarray, S: np.ndarray, dU: Optional[np.ndarray], p: np.ndarray,
                 c: np.ndarray, terms: np.ndarray) -> np.ndarray:
        """The plan part of a record row (``width`` values; see the class docstring)."""
        step = self._zero_step if dU is None else dU
        row = np.concatenate([X.ravel(), U.ravel(), S.ravel(), step.ravel()])[None, :]
        out = self._fn(row, self._unused, np.concatenate([p, node_parameters(c, self.grid.intervals).ravel(), terms])[None, :])[0]
        if dU is None:
            out[PLAN_SCALARS.index("step")] = np.nan
        return out


def _group_max(G: ca.SX, slack: str) -> ca.SX:
    """The largest of the constraint rows of G that share ``slack`` (SLACKS), node by node."""
    rows = [G[i, :] for i, name in enumerate(CONSTRAINTS) if CONSTRAINT_SLACK[name] == slack]
    out = rows[0]
    for r in rows[1:]:
        out = ca.fmax(out, r)
    return out


@dataclass(frozen=True)
class RecordLayout:
    """What a record's rows mean: K + 1 horizon nodes at ``node_times`` (s from the sample; mpc.shooting.Grid), the
    control interval ``dt`` (s), the planned limits ``torque_limit`` (engine load / Q_rated; inf when the torque is
    unconstrained) and ``power_limit`` (thruster power / rated)."""

    node_times: tuple[float, ...]
    dt: float
    torque_limit: float
    power_limit: float

    @property
    def nodes(self) -> int:
        return len(self.node_times)

    @property
    def columns(self) -> dict[str, slice]:
        """Each field's columns of a row."""
        widths = {**{n: 1 for n in SCALARS}, **{n: len(names) for n, names in GROUPS.items()},
                  **{n: self.nodes for n in HORIZON}}
        out, k = {}, 0
        for name, width in widths.items():
            out[name] = slice(k, k + width)
            k += width
        return out

    @property
    def width(self) -> int:
        return len(SCALARS) + sum(len(v) for v in GROUPS.values()) + len(HORIZON) * self.nodes


class MpcRecord:
    """One ship's per-sample record (see the module docstring): ``append`` a row per sample, read it ``as_arrays``."""

    def __init__(self, layout: RecordLayout) -> None:
        self.layout = layout
        self._columns = layout.columns
        self._rows: list[np.ndarray] = []
        self._status: list[str] = []

    def __len__(self) -> int:
        return len(self._rows)

    @property
    def node_time_s(self) -> np.ndarray:
        """The horizon nodes' times from the sample (s), (K + 1,)."""
        return np.asarray(self.layout.node_times, dtype=float)

    def append(self, sample: Sequence[float], plan: Optional[np.ndarray], status: str) -> None:
        """One sample's row: ``sample`` the SAMPLE fields (in that order), ``plan`` PlanMetrics' part (None: no plan to
        evaluate, NaN), ``status`` the solve's."""
        row = np.empty(self.layout.width)
        n = len(SAMPLE)
        if len(sample) != n:
            raise ValueError(f"a record row starts with the {n} SAMPLE fields {SAMPLE}, got {len(sample)} values")
        row[:n] = sample
        row[n:] = np.nan if plan is None else plan
        self._rows.append(row)
        self._status.append(status)

    def clear(self) -> None:
        self._rows.clear()
        self._status.clear()

    def _stored(self) -> dict[str, np.ndarray]:
        """The stored fields as float columns (scalars (n,), groups and horizons (n, width))."""
        table = np.vstack(self._rows) if self._rows else np.zeros((0, self.layout.width))
        return {name: table[:, cols.start] if name in SCALARS else table[:, cols] for name, cols in self._columns.items()}

    def as_arrays(self) -> dict[str, np.ndarray]:
        """The record as arrays, one row per sample (keys and units: the module docstring). Copies."""
        return _typed({**self._stored(), "status": np.array(self._status, dtype=str)})

    def to_csv(self, path: Union[str, Path]) -> Path:
        """Write the stored columns (a header row; groups as ``slack_torque``..., horizons as ``<name>_<node>``), the
        floats exactly (repr); ``read_csv`` reads them back to the arrays of ``as_arrays``."""
        stored = self._stored()
        header = list(SCALARS) + ["status"]
        columns = [stored[n][:, None] for n in SCALARS]
        for name, names in GROUPS.items():
            header += [f"{name}_{n}" for n in names]
            columns.append(stored[name])
        for name in HORIZON:
            header += [f"{name}_{k}" for k in range(self.layout.nodes)]
            columns.append(stored[name])
        table = np.hstack(columns)
        split = len(SCALARS)
        path = Path(path)
        with path.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            for row, status in zip(table.tolist(), self._status):
                writer.writerow([repr(v) for v in row[:split]] + [status] + [repr(v) for v in row[split:]])
        return path

    def plot(self, path: Union[str, Path], title: Optional[str] = None) -> Path:
        """A PNG of the key series against time: the planned engine load and shaft torque (largest over the horizon)
        with the torque limit, the thruster's planned power with its limit, the largest slack and constraint
        violation, the cost, the KKT residual with the iterations, and the solve time with the non-RTI samples."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        a, lay = self.as_arrays(), self.layout
        t = a["time_s"]
        fig = Figure(figsize=(9, 11), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.subplots(5, 1, sharex=True)
        ax[0].plot(t, a["engine_load_ratio_max"], label="engine load, planned max")
        ax[0].plot(t, a["shaft_torque_ratio_max"], label="shaft torque, planned max")
        ax[0].plot(t, a["engine_load_ratio"][:, 0], lw=0.8, label="engine load, now (estimate)")
        if math.isfinite(lay.torque_limit):
            ax[0].axhline(lay.torque_limit, color="k", ls="--", lw=0.8, label="limit")
        ax[0].set_ylabel("/ Q_rated")
        ax[1].plot(t, a["thruster_power_ratio_max"], label="thruster power, planned max")
        ax[1].axhline(lay.power_limit, color="k", ls="--", lw=0.8, label="limit")
        ax[1].set_ylabel("/ P_rated")
        ax[2].plot(t, a["slack_max"], label="largest slack")
        ax[2].plot(t, np.maximum(a["constraint"].max(axis=1), 0.0), ls=":", label="largest violation (plan)")
        ax[2].set_ylabel("constraint units")
        ax[3].semilogy(t, a["cost"], label="cost")
        ax[3].semilogy(t, a["kkt_residual"], label="KKT residual")
        twin = ax[3].twinx()
        twin.plot(t, a["iterations"], color="0.6", lw=0.7, label="iterations")
        twin.set_ylabel("iterations")
        ax[4].plot(t, 1e3 * a["solve_s"], label="solve")
        ax[4].plot(t, 1e3 * a["sample_s"], lw=0.7, label="sample")
        other = a["path"] != PATHS.index("rti")
        ax[4].plot(t[other], 1e3 * a["solve_s"][other], "rx", label="not RTI (path)")
        ax[4].set_yscale("log")
        ax[4].set_ylabel("ms")
        ax[4].set_xlabel("time (s)")
        for axis in ax:
            axis.legend(loc="upper right", fontsize=7)
            axis.grid(alpha=0.3)
        fig.suptitle(title or f"MPC record: {len(t)} samples")
        path = Path(path)
        fig.savefig(path, dpi=90)
        return path


def read_csv(path: Union[str, Path]) -> dict[str, np.ndarray]:
    """The arrays of ``MpcRecord.as_arrays`` from a file its ``to_csv`` wrote."""
    with Path(path).open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    missing = [n for n in SCALARS + ("status",) if n not in header]
    if missing:
        raise ValueError(f"{path}: not an MPC record (no columns {missing})")
    index = {name: i for i, name in enumerate(header)}

    def column(name: str) -> list[str]:
        return [row[index[name]] for row in body]

    def block(names: list[str]) -> np.ndarray:
        return np.array([[float(row[index[n]]) for n in names] for row in body]).reshape(len(body), len(names))

    nodes = sum(1 for n in header if n.startswith(f"{HORIZON[0]}_"))
    out = {n: np.array([float(v) for v in column(n)]) for n in SCALARS}
    out["status"] = np.array(column("status"), dtype=str)
    out.update({name: block([f"{name}_{n}" for n in names]) for name, names in GROUPS.items()})
    out.update({name: block([f"{name}_{k}" for k in range(nodes)]) for name in HORIZON})
    return _typed(out)


def _typed(arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Integer and boolean columns as such, and the derived columns (largest slack and its group, signal maxima)."""
    out = dict(arrays)
    out["path"] = out["path"].astype(np.int8)
    out["iterations"] = out["iterations"].astype(np.int64)
    out["success"] = out["success"].astype(bool)
    slack = out["slack"]
    out["slack_max"] = slack.max(axis=1, initial=0.0)
    largest = np.argmax(slack, axis=1) if slack.size else np.zeros(0, dtype=np.int64)
    out["slack_constraint"] = np.where(out["slack_max"] > SLACK_ZERO, largest, -1).astype(np.int64)
    for name in SIGNALS:
        out[f"{name}_max"] = out[name][:, 1:].max(axis=1, initial=-np.inf)
    return out
