"""The real-time-iteration planner of one ship: the plan (nodes X, inputs U), its shift, one SQP step per sample.

Each sample: shift the plan by the control interval (the last accepted plan sampled that much later: states
interpolated between nodes, inputs piecewise constant on the grid), make the actuator nodes consistent with
the measured actuators (the rudder's and rpm's ramps and the thrust's lag, so that the bounded actuator rows of the
QP start feasible), take one Gauss-Newton QP step (mpc.qp) with per-iteration step limits on the rudder, the rpm and
the thruster's force, and
return the first interval's inputs. A QP that fails, returns non-finite values or takes longer than the time budget (a
wide safety net, mpc.config.SolverSpec) leaves the shifted previous plan in place: its first inputs are applied and the event is counted (``failures``,
``timeouts``). ``converge`` runs SQP iterations to convergence (the cold start without IPOPT).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .config import MpcConfig
from .qp import INF, GaussNewtonQp, QpResult
from .shooting import (COST_PARAMETERS, CONSTRAINT_SLACK, CONSTRAINTS, GEAR_LEG_PARAMETERS, PATH_PARAMETERS, SLACKS,
                       ShootingFunction)


TURN = 2.0 * math.pi


@dataclass
class PlannerCounters:
    solves: int = 0
    failures: int = 0  # QP status not success, or a non-finite step
    timeouts: int = 0  # over the time budget
    fallbacks: int = 0  # samples that applied the shifted previous plan
    cold_starts: int = 0
    cold_start_failures: int = 0
    azimuth_alignments: int = 0  # SQP steps whose plan had azimuth nodes moved by whole turns (align_azimuth)
    statuses: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ActuatorBounds:
    """Absolute bounds on the actuator states (rad, rev/s, rad, N) and the inputs (order of input_names)."""

    state_lower: dict
    state_upper: dict
    input_lower: np.ndarray
    input_upper: np.ndarray


TRUST_GROWTH = 1.2  # a trust region grows by this when its input's step does not reverse (TrustRegions)
RTI_TRUST_FLOOR = 0.125  # the RTI's trust regions never shrink below this share of the step limits (TrustRegions)
SOFTENING = 1e-6  # a slack above this softens a constraint (mpc.record.SLACK_ZERO): the RTI then takes the full step


class TrustRegions:
    """Per-input step limits (N, nu), as Rprop adapts its steps: an input's region halves where its step reverses
    its last one and grows by TRUST_GROWTH where it does not, between ``floor`` x and 1 x the ``base`` limits."""

    def __init__(self, base: np.ndarray, floor: float = 0.0, adapted: np.ndarray | None = None) -> None:
        """``adapted``: the inputs (columns, (nu,) bool) whose regions adapt (default all; the others stay at base)."""
        adapted = np.ones(base.shape[1], dtype=bool) if adapted is None else np.asarray(adapted, dtype=bool)
        self.base = base
        self.floor = np.where(adapted[None, :], floor * base, base)
        self.reset()

    def reset(self) -> None:
        """Every region back to its base limit, with no last step to compare with."""
        self.limit = self.base.copy()
        self.last: np.ndarray | None = None

    def update(self, dU: np.ndarray) -> None:
        """Adapt the regions to the step ``dU`` (N, nu) just taken."""
        if self.last is not None:
            reversed_ = dU * self.last < 0.0
            self.limit = np.clip(np.where(reversed_, 0.5 * self.limit, TRUST_GROWTH * self.limit), self.floor, self.base)
        self.last = dU.copy()


def rk4_lag_factor(h: float, tau: float, steps: int) -> float:
    """How much of a first-order lag's error RK4 leaves after ``steps`` steps of h (s) with time constant tau (s)."""
    z = -h / tau
    return (1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0) ** steps


class Planner:
    """RTI planner over a shooting function and its QP (see the module docstring)."""

    def __init__(self, shooting: ShootingFunction, config: MpcConfig, bounds: ActuatorBounds) -> None:
        self.sh, self.config, self.bounds = shooting, config, bounds
        self.pred = shooting.pred
        self.grid = shooting.grid
        c = config.constraints
        x_scale, u_scale = self.pred.step_scales()
        self.qp = GaussNewtonQp(shooting, slack_penalties(config), c.penalty_quadratic, config.solver.qp_max_iter,
                                x_scale, u_scale, config.solver.proximal_weight)
        self.terminal_factor = math.sqrt(config.weights.terminal / self.grid.lengths[-1])  # the last node's row weighs its interval
        self.X: np.ndarray | None = None
        self.U: np.ndarray | None = None
        self.S: np.ndarray | None = None
        self.plan_X: np.ndarray | None = None
        self.plan_U: np.ndarray | None = None
        self.age = 0.0
        self.counters = PlannerCounters()
        lim = config.solver.step_limits
        ix = self.pred.ix
        self.step_limit = {"delta": lim.rudder_rad, "n_ref": lim.rpm / 60.0}  # on the nodes' states
        self.force_columns = np.isin(self.pred.input_names, ("force_x", "force_y"))  # the thruster's inputs
        self.input_step = np.where(self.force_columns, lim.thrust_kn * 1e3, INF)  # on the intervals' inputs
        self.trust: TrustRegions | None = None  # the per-input step limits in use (converge's, or the RTI's)
        self.rti_trust: TrustRegions | None = None  # the RTI's, from the episode's cold start on
        self.actuators = [n for n in ("delta", "n_ref", "azimuth", "thrust") if n in ix]
        self.last_result: QpResult | None = None  # the last QP's (RTI or SQP iteration), or the NLP's in mode ipopt
        self.last_nlp: QpResult | None = None  # the last IPOPT solve's status, iterations and inf_du (mpc.nlp)
        self.last_outcome = ""  # of the last ``iterate``: "accepted", "failed" or "timeout"
        self.input_span = np.maximum(bounds.input_upper - bounds.input_lower, 1e-9)  # each input's range: a step's unit
        if self.pred.has_thruster:
            tau = self.pred.model.thruster.time_constant
            self._lag_factor = [rk4_lag_factor(t / m, tau, m) for t, m in zip(self.grid.lengths, self.grid.steps)]
        self.last_solve_s = 0.0

    # ------------------------------------------------------------------ plan handling
    def initial_plan(self, x0: np.ndarray, p: np.ndarray) -> None:
        """A plan that holds the actuators where they are (rates 0, the thruster's present force), rolled out from x0."""
        U = np.tile(self.pred.holding_inputs(x0), (self.grid.intervals, 1))
        self.U = U
        self.X = self.sh.rollout(x0, U, p)
        self.S = np.zeros((self.grid.intervals, self.qp.ns))
        self.rti_trust = TrustRegions(self._base_steps(), RTI_TRUST_FLOOR, adapted=self.force_columns)
        self._remember()

    def _base_steps(self) -> np.ndarray:
        """The step limits of every input of every interval (N, nu): the force components' from the config, the
        rates' their whole range."""
        return np.tile(np.where(self.input_step >= INF, self.input_span, self.input_step), (self.grid.intervals, 1))

    def _remember(self) -> None:
        """The present plan becomes the accepted one (the origin of later shifts)."""
        self.plan_X, self.plan_U, self.age = self.X.copy(), self.U.copy(), 0.0

    def shift(self, dt: float) -> None:
        """Move the plan on by dt seconds: the last accepted plan sampled ``age`` seconds later (nodes interpolated
        linearly, the last held; each interval takes the input active at its start). Failed samples keep ageing the
        same accepted plan, so after k failures the plan is that one shifted by k samples."""
        if self.X is None:
            return
        self.age += dt
        N, times = self.grid.intervals, self.grid.node_times
        t = times + self.age
        k = np.minimum(np.searchsorted(times, t + 1e-9, side="right") - 1, N)
        length = np.asarray(self.grid.lengths + (self.grid.lengths[-1],))
        a = np.clip((t - times[k]) / length[k], 0.0, 1.0)[:, None]
        nxt = np.minimum(k + 1, N)
        self.X = (1.0 - a) * self.plan_X[k] + a * self.plan_X[nxt]
        self.U = self.plan_U[np.minimum(k[:N], N - 1)].copy()

    def consistent_actuators(self, x_measured: np.ndarray) -> None:
        """Re-integrate the bounded actuator nodes from the measured actuators under the planned inputs, clipping the
        rates so every node stays inside the actuator bounds: the rudder, the rpm set point and the thrust (the lag of
        the commanded force's size within its limit); the azimuth, unbounded, is left to the QP. Forces below
        mpc.prediction.LIFT_N are lifted to it (Prediction.lift_forces). (Python floats: a dozen nodes.)"""
        ix, iu, N, lengths = self.pred.ix, self.pred.iu, self.grid.intervals, self.grid.lengths
        b = self.bounds
        self.U = np.clip(self.U, b.input_lower, b.input_upper)
        if "azimuth" in ix:
            self.U = self.pred.lift_forces(self.U, self.X[:-1, ix["azimuth"]])
        for name, rate in (("delta", "delta_rate"), ("n_ref", "n_ref_rate")):
            if name not in ix:
                continue
            i, j = ix[name], iu[rate]
            value = float(x_measured[i])
            lo, hi = min(b.state_lower.get(name, -math.inf), value), max(b.state_upper.get(name, math.inf), value)
            rates = self.U[:, j].tolist()
            nodes = [value]
            for k in range(N):
                target = min(max(value + lengths[k] * rates[k], lo), hi)
                rates[k] = (target - value) / lengths[k]
                value = target
                nodes.append(value)
            self.U[:, j] = rates
            self.X[:, i] = nodes
        if "thrust" in ix:
            limit = self.pred.model.thruster.command_limit
            sizes = np.minimum(np.hypot(self.U[:, iu["force_x"]], self.U[:, iu["force_y"]]), limit)
            value = float(x_measured[ix["thrust"]])
            nodes = [value]
            for cmd, phi in zip(sizes.tolist(), self._lag_factor):
                value = cmd + (value - cmd) * phi
                nodes.append(value)
            self.X[:, ix["thrust"]] = nodes

    def qp_bounds(self, x_measured: np.ndarray, constraint_upper: np.ndarray) -> dict:
        """Bounds of one QP: the actuator bounds and step limits on the nodes' steps, the input bounds within the
        inputs' step limits."""
        N, nx = self.grid.intervals, self.pred.nx
        lower, upper = np.full((N + 1, nx), -INF), np.full((N + 1, nx), INF)
        b, ix = self.bounds, self.pred.ix
        for name in self.actuators:
            i, step = ix[name], self.step_limit.get(name, INF)
            lo = np.maximum(-step, b.state_lower.get(name, -INF) - self.X[:, i])
            hi = np.minimum(step, b.state_upper.get(name, INF) - self.X[:, i])
            lower[:, i], upper[:, i] = np.minimum(lo, 0.0), np.maximum(hi, 0.0)
        step = self.input_step if self.trust is None else self.trust.limit  # the adaptive trust regions
        u_lower = np.minimum(np.maximum(b.input_lower, self.U - step), self.U)
        u_upper = np.maximum(np.minimum(b.input_upper, self.U + step), self.U)
        return {"dx_lower": lower, "dx_upper": upper, "u_lower": u_lower, "u_upper": u_upper,
                "constraint_upper": constraint_upper}

    # ------------------------------------------------------------------ iterations
    def align_azimuth(self, data: dict) -> None:
        """Move the plan's azimuth nodes by whole turns so that each lies on the turn its interval's prediction
        arrives at (every gap F_k - X_{k+1} of the azimuth within +-pi); node 0, the measurement's, stays.

        The pod slews the shortest way to its commanded force, so a force that swings across the pod's back makes
        an interval's end azimuth jump by about a turn, and the node after it is left on the other turn: a gap of
        2 pi, which the Gauss-Newton step closed by throwing the far nodes about until the shooting data were NaN
        (issue 18: the failures and recoveries of the turns). Everything the nodes enter is periodic in the azimuth
        (the dynamics through its cosine and sine, the thruster_side residual through 2 sin(d / 2)), so the data move
        with the nodes (F_k by node k's turns) and need no new evaluation (tests/test_mpc_grid.py checks it)."""
        j = self.pred.ix.get("azimuth")
        if j is None:
            return
        F = data["F"]
        turns = np.nan_to_num(np.round((F[:, j] - self.X[1:, j]) / TURN))
        if not turns.any():
            return
        self.counters.azimuth_alignments += 1
        shift = TURN * np.cumsum(turns)  # node k + 1's: its own interval's turns and those of every node before it
        self.X[1:, j] += shift
        F[1:, j] += shift[:-1]

    def _sqp_step(self, x_measured: np.ndarray, p: np.ndarray, c: np.ndarray, constraint_upper: np.ndarray) -> QpResult:
        data = self.sh.evaluate(self.X, self.U, p, c)
        self.align_azimuth(data)
        data["r_N"] = data["r_N"] * self.terminal_factor
        data["Jr_N"] = data["Jr_N"] * self.terminal_factor
        return self.qp.solve(data, self.X, self.U, x_measured, self.qp_bounds(x_measured, constraint_upper))

    def _accept(self, res: QpResult) -> None:
        self.X = self.X + res.dX
        self.U = np.clip(self.U + res.dU, self.bounds.input_lower, self.bounds.input_upper)
        self.S = res.S
        self._remember()

    def iterate(self, x_measured: np.ndarray, p: np.ndarray, c: np.ndarray, constraint_upper: np.ndarray,
                force_failure: bool = False, nlp=None) -> bool:
        """One real-time iteration from the (already shifted) plan; False if it fell back to the plan as it was.

        ``nlp``: instead of the Gauss-Newton QP, solve the full problem with this function (mpc.nlp.solve_ipopt's
        signature: the robust, slow alternative); the same counting and fallback apply."""
        started = time.perf_counter()
        self.consistent_actuators(x_measured)
        self.counters.solves += 1
        try:
            if nlp is not None:
                X, U, S = self.X.copy(), self.U.copy(), self.S
                self.last_nlp = None
                ok = nlp(self, x_measured, p, c, constraint_upper, self.config.solver.ipopt_max_iter)
                stats = self.last_nlp or QpResult(ok, "", None, None, None, -1)  # an nlp that reports no stats
                res = QpResult(ok, "ipopt ok" if ok else "ipopt failed", None, None, None, stats.iterations,
                               stats.kkt_residual)
                if not ok:
                    self.X, self.U, self.S = X, U, S
            else:
                self.trust = self.rti_trust  # the RTI's own trust regions, carried from sample to sample
                try:
                    res = self._sqp_step(x_measured, p, c, constraint_upper)
                finally:
                    self.trust = None
                if self.rti_trust is not None and res.success and np.max(res.S, initial=0.0) > SOFTENING:
                    # the regions kept the plan from its constraints: the full step, and the regions afresh
                    self.rti_trust.reset()
                    res = self._sqp_step(x_measured, p, c, constraint_upper)
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:  # a solver error is a counted failure
            res = QpResult(False, f"error: {exc}", None, None, None, -1)
        if force_failure:
            res = QpResult(False, "forced failure", None, None, None, -1)
        self.last_result = res
        self.last_solve_s = time.perf_counter() - started
        self.counters.statuses[res.status] = self.counters.statuses.get(res.status, 0) + 1
        if not res.success:
            self.counters.failures += 1
            self.counters.fallbacks += 1
            self.last_outcome = "failed"
            return False
        if self.last_solve_s > self.config.solver.time_budget_s:
            self.last_outcome = "timeout"
            self.counters.timeouts += 1
            self.counters.fallbacks += 1
            if nlp is not None:  # the late NLP solution is discarded: back to the shifted plan
                self.X, self.U, self.S = X, U, S
            return False
        if nlp is None:
            self._accept(res)
            if self.rti_trust is not None:
                self.rti_trust.update(res.dU)
        else:
            self._remember()
        self.last_outcome = "accepted"
        return True

    def converge(self, x_measured: np.ndarray, p: np.ndarray, c: np.ndarray, constraint_upper: np.ndarray,
                 iterations: int, tolerance: float = 1e-3) -> bool:
        """SQP iterations (with the step limits) until the input steps are below ``tolerance`` (in units of the
        input bounds' range); True if converged. ``last_result`` is the last iteration's QP.

        Each input of each interval has its own trust region (within the step limits) that halves when its step
        reverses the last one and grows by a fifth when it does not, as Rprop adapts its steps. The plain
        Gauss-Newton iteration bounced between its step limits for ever (issue 18): its model of this problem is
        poor over large steps at the kinks the smoothing leaves sharp (a rudder at its stall, the PTO at its cap,
        the thrust at its command limit) and in the horizon's far intervals, where an input hardly moves the cost.
        Measured from the cold start (BF 8 beam, BF 9 from 045 and 270, seed 3; the 300 s horizon): the plans it
        converges to cost within 3 % of IPOPT's optimum of the same NLP (115.8 / 312.3 / 228.7 against IPOPT's
        112.4 / 312.0 / 228.8). A step that raised an exact-penalty merit of the rolled-out plan was tried as the
        trust regions' test as well, and stopped early, 2 x above the optimum. The RTI (``iterate``) takes one full
        step per sample, as before."""
        self.trust = TrustRegions(self._base_steps())
        try:
            for _ in range(iterations):
                self.consistent_actuators(x_measured)
                try:
                    res = self._sqp_step(x_measured, p, c, constraint_upper)
                except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:  # e.g. a prediction that left the finite
                    res = QpResult(False, f"error: {exc}", None, None, None, -1)
                self.last_result = res
                if not res.success:
                    return False
                self._accept(res)
                if self.step_size(res) < tolerance:
                    return True
                self.trust.update(res.dU)
            return False
        finally:
            self.trust = None

    def step_size(self, res: QpResult) -> float:
        """A QP step's largest input change in units of the input bounds' range (the SQP convergence measure)."""
        return float(np.max(np.abs(res.dU) / self.input_span))

    def first_inputs(self) -> np.ndarray:
        """The inputs of the plan's first interval (to apply over the next control interval)."""
        return self.U[0].copy()


def slack_penalties(config: MpcConfig) -> np.ndarray:
    """The L1 penalty of each slack (order of mpc.shooting.SLACKS): the torque's own, the common one for the rest."""
    c = config.constraints
    return np.array([c.torque_penalty if name == "torque" else c.penalty for name in SLACKS])


def constraint_upper_bounds(config: MpcConfig) -> np.ndarray:
    """Upper bounds of the soft constraints g <= s (0: active; INF: the constraint is off, e.g. torque unconstrained)."""
    up = np.zeros(len(CONSTRAINTS))
    if not config.constraints.torque:
        up[[i for i, name in enumerate(CONSTRAINTS) if CONSTRAINT_SLACK[name] == "torque"]] = INF
    return up


def node_cost_parameters(config: MpcConfig, lengths: tuple[float, ...], refs: dict) -> np.ndarray:
    """The cost parameters of every node, (len(lengths) + 1, len(COST_PARAMETERS)): ``cost_parameters`` with each
    node's residual weights for its interval's length (the last node's for the last interval's, which the terminal
    factor then scales to ``weights.terminal`` seconds)."""
    row = cost_parameters(config, 1.0, refs)
    C = np.tile(row, (len(lengths) + 1, 1))
    weights = [i for i, n in enumerate(COST_PARAMETERS) if n.startswith("w_")]
    C[:, weights] *= np.sqrt(np.asarray(lengths + (lengths[-1],)))[:, None]
    return C


def cost_parameters(config: MpcConfig, interval_s: float, refs: dict) -> np.ndarray:
    """The cost-side parameter vector (COST_PARAMETERS) of a config, the grid's interval (s) and the references
    ``refs``: speed_ref (m/s), heading_ref (rad), azimuth_ref (rad), rpm_ref (rev/s), rudder_ref (rad, default 0), scale_rpm (rev/s),
    corridor_limit (m), torque_limit (Q/Q_rated), power_limit (P/P_rated); the path and the gear's leg default to the
    frame's x axis (mpc.shooting PATH_PARAMETERS, GEAR_LEG_PARAMETERS)."""
    w, s, con = config.weights, config.scales, config.constraints
    values = {f"w_{n}": math.sqrt(getattr(w, n) * interval_s) for n in
              ("cross_track", "speed", "yaw_rate", "rudder", "thrust", "rpm", "heading", "thruster_side",
               "rudder_rate", "rpm_rate", "azimuth_rate", "thrust_rate")}
    values.update(scale_cross_track=s.cross_track_m, scale_speed=s.speed_ms, scale_yaw_rate=math.radians(s.yaw_rate_deg_s),
                  scale_heading=math.radians(s.heading_deg), heading_limit=math.radians(con.heading_max_deg))
    values.update({n: 0.0 for n in PATH_PARAMETERS + GEAR_LEG_PARAMETERS})  # the frame's x axis (mpc.shooting)
    values["rudder_ref"] = 0.0  # amidships (the terminal manifold's last node: the settled tow's, mpc.controller)
    values.update(refs)
    missing = [n for n in COST_PARAMETERS if n not in values]
    if missing:
        raise KeyError(f"cost parameters {missing} are missing")
    return np.array([values[n] for n in COST_PARAMETERS], dtype=float)
