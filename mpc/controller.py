"""One ship's MPC track-keeper: measurements in (SI, by name), plant commands out; observer, RTI, fallback, counters.

Each sample (``ShipMpc.step``): the anemometer's true wind is low-passed; the observer (mpc.observer) runs its
time update with the inputs the last commands amounted to and its measurement update; the references are
set from the estimate (the heading: on the gear's line the settled tow's crab in the estimated weather, ship.trim
every ``gear.crab_refresh_s``, else the crab into the estimated cross current; the ship's line the caller passes
in, agents.gear_line; the weather side the thruster should
push from: the side opposite the lateral load on a ship holding the line without a crab in the estimated
conditions, with hysteresis; never hand-set for one side); the plan is shifted by the sample and one
real-time iteration (mpc.planner) is taken; the first interval's inputs become commands. The first sample of an episode finds a plan by the cold start (IPOPT, mpc.nlp, or SQP
iterations). Anything that goes wrong in a sample (a failed or late QP, an exception in the solver or the
filter) applies the shifted previous plan and is counted; nothing propagates to the evaluation.

Each sample is recorded (``ShipMpc.record``, mpc.record: the solver's path, status, iterations, cost, KKT residual,
slacks, the plan's predicted torque, load and power over the horizon, the times) after its commands are final: the
record only reads, so the commands are the same with it or without (``record=False``).

Frame: the active leg's track frame (x along, y across to starboard, angles from the leg's course), in which
the observation's cross-track error and heading error are given directly. A new leg rotates the estimate.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from functools import cached_property
from typing import Optional

import numpy as np

from ship.layout import ENV_IDX, IDX, STATE
from ship.model import ShipModel

from .config import MpcConfig
from .observer import DisturbanceObserver, ObserverFunctions
from .planner import ActuatorBounds, Planner, PlannerCounters, constraint_upper_bounds, node_cost_parameters, slack_penalties
from .prediction import Prediction
from .qp import QpResult
from .record import PATHS, MpcRecord, PlanMetrics, RecordLayout, plan_terms, status_name
from .shooting import COST_PARAMETERS, GEAR_LEG_PARAMETERS, PATH_PARAMETERS, Grid, ShootingFunction

log = logging.getLogger(__name__)

COLD_START_SQP_STEPS = 10  # damped SQP steps before IPOPT polishes the first plan
SIDE_HYSTERESIS_N = 5e3  # N: the weather side flips only when the steady lateral load changes sign by this much


@dataclass(frozen=True)
class TaskLimits:
    """What the task fixes: trawling speed (m/s), corridor half-width (m), control interval (s), the rpm the
    actions can command (rev/s, low and high); whose track is kept (``gear``: the env's task.reference gear, else the
    ship's) and which speed is paid (``trawl_speed``: the gear's through the water, else the surge log)."""

    speed: float
    corridor: float
    dt: float
    rpm_low: float
    rpm_high: float
    gear: bool = False
    trawl_speed: bool = False


class MpcBuild:
    """What the ships of one process share: the prediction, the compiled shooting and observer functions."""

    def __init__(self, model: ShipModel, config: MpcConfig, dt: float) -> None:
        started = time.perf_counter()
        self.model, self.config, self.dt = model, config, dt
        self.pred = Prediction(model, config.prediction)
        self.grid = Grid.of(config)
        self.shooting = ShootingFunction(self.pred, self.grid, threads=config.solver.shooting_threads)
        self.observer_functions = ObserverFunctions(self.pred, dt, config.observer.rk4_step_s)
        self.build_s = time.perf_counter() - started

    @cached_property
    def plan_metrics(self) -> PlanMetrics:
        """The record's compiled evaluation of a plan (mpc.record), built when a ship first records."""
        return PlanMetrics(self.pred, self.grid)


_BUILDS: dict = {}


def build_for(model: ShipModel, config: MpcConfig, dt: float) -> MpcBuild:
    """The shared build of a vessel model and config (one per process and grid; the C is cached on disk)."""
    key = (model.cfg.model_dump_json(), model.options, config.prediction, config.interval_lengths,
           config.rk4_steps, config.quasi_steady, config.solver.shooting_threads, config.observer.rk4_step_s, dt)
    if key not in _BUILDS:
        _BUILDS[key] = MpcBuild(model, config, dt)
    return _BUILDS[key]


@dataclass
class SampleNote:
    """What one sample's solve did, for the record: the path (a name of mpc.record.PATHS), the solver's result, the
    solve's wall time (s), the cost parameters of the sample (None until computed) and, without a result, a status."""

    path: str = "error"
    result: Optional[QpResult] = None
    solve_s: float = 0.0
    c: Optional[np.ndarray] = None
    status: str = ""


@dataclass
class ShipCounters:
    samples: int = 0
    fallbacks: int = 0  # samples that applied the shifted previous plan (all causes)
    errors: int = 0  # exceptions caught inside a sample
    leg_changes: int = 0
    extra_iteration_samples: int = 0  # samples that took extra SQP iterations (SolverSpec.extra_iterations)
    recoveries: int = 0  # cold starts after recover_after_fallbacks fallbacks in a row


class ShipMpc:
    """The MPC of one ship (see the module docstring). ``record``: keep the per-sample record (``self.record``, an
    mpc.record.MpcRecord; None without)."""

    def __init__(self, build: MpcBuild, config: MpcConfig, limits: TaskLimits, record: bool = True) -> None:
        self.build, self.config, self.limits = build, config, limits
        pred = build.pred
        self.pred = pred
        m = pred.model
        lim = m.limits
        lower = {"delta": -lim.rudder_max, "n_ref": limits.rpm_low}
        upper = {"delta": lim.rudder_max, "n_ref": limits.rpm_high}
        if pred.has_thruster:
            lower["thrust"], upper["thrust"] = 0.0, m.thruster.command_limit
        self.bounds = ActuatorBounds(lower, upper, np.array([pred.input_lower[n] for n in pred.input_names]),
                                     np.array([pred.input_upper[n] for n in pred.input_names]))
        self.planner = Planner(build.shooting, config, self.bounds)
        self.observer = DisturbanceObserver(build.observer_functions, config.observer, limits.dt)
        self.constraint_upper = constraint_upper_bounds(config)
        self.pull = m.default_pull
        self.rpm_ref = 0.5 * (limits.rpm_low + limits.rpm_high)
        self.counters = ShipCounters()
        self.started = False
        self.side = 1.0
        self.last_inputs: Optional[np.ndarray] = None
        self.last_commands: Optional[dict] = None
        self.last_x: Optional[np.ndarray] = None
        self.last_p: Optional[np.ndarray] = None
        self.last_sample_s = 0.0
        self.last_sample_cpu_s = 0.0
        self.force_failure = False  # tests: make the next solves fail
        self._shifted = False
        self._fallbacks_in_a_row = 0
        # the settled tow in the estimated weather (heading rad, rudder rad, rpm rev/s; gear.heading_reference)
        self._trim: Optional[tuple[float, float, float]] = None
        self._trim_age = 0.0  # s since it was computed
        self._note = SampleNote()
        self.record: Optional[MpcRecord] = MpcRecord(self._record_layout()) if record else None
        self._plan_terms = plan_terms(self.planner.terminal_factor, slack_penalties(config),
                                      config.constraints.penalty_quadratic, self.planner.input_span)

    def _power_limit(self) -> float:
        """The thruster's planned power limit, P / P_rated (1 without a thruster)."""
        if not self.pred.has_thruster:
            return 1.0
        return self.config.constraints.thruster_power_kw * 1e3 / self.pred.model.thruster.rated_power

    def _record_layout(self) -> RecordLayout:
        c = self.config.constraints
        return RecordLayout(node_times=tuple(self.build.grid.node_times), dt=self.limits.dt,
                            torque_limit=1.0 - c.torque_margin if c.torque else math.inf, power_limit=self._power_limit())

    # ------------------------------------------------------------------ references
    def _holding_the_line(self, x: np.ndarray, env: np.ndarray) -> np.ndarray:
        """The state of a ship holding the line without a crab: on the leg's course (heading 0 in the track frame),
        trawling speed through the water, no ground velocity across the track, no yaw rate, rudder amidships,
        thruster off; position, gear, shaft and rpm as estimated. Its lateral load is the weather's push."""
        ix = self.pred.ix
        ref = x.copy()
        ref[ix["psi"]] = 0.0
        ref[ix["u"]] = self.limits.speed + env[ENV_IDX["current_north"]]
        for name in ("v", "r", "delta", "thrust"):
            if name in ix:
                ref[ix[name]] = 0.0
        return ref

    def references(self, x: np.ndarray, env: np.ndarray, p: np.ndarray, line_m: float = 0.0) -> dict:
        """Cost references of this sample: speed, heading (crab into the cross current), thruster side, rpm, and the
        ship's line y_ref = ``line_m`` (m, track frame; the gear's line of the cascade, mpc.shooting)."""
        cross = env[ENV_IDX["current_east"]]  # track frame: east = across the leg, to starboard
        heading = math.asin(max(-0.9, min(0.9, -cross / self.limits.speed)))
        has_gear = self.limits.gear and self.observer.warp_distance is not None
        lead_mode = has_gear and self.config.gear.steering == "lead"
        line_mode = has_gear and not lead_mode
        if line_mode and self.config.gear.heading_reference == "trim":
            trim = self._settled_tow(env)
            heading = heading if trim is None else trim[0]
        if self.pred.has_thruster:
            load = self.build.observer_functions.lateral_load(self._holding_the_line(x, env), p)
            if self.side * load > SIDE_HYSTERESIS_N:  # the load pushes the way the thrust points: flip
                self.side = -self.side
        az_ref = self.side * math.pi / 2
        az = x[self.pred.ix["azimuth"]] if self.pred.has_thruster else 0.0
        az_ref += 2 * math.pi * round((az - az_ref) / (2 * math.pi))  # the unwrapped azimuth's nearest turn
        c = self.config.constraints
        # the gear's lag tau = d / V (mpc.shooting): d the estimated towing point-gear distance
        lead = (self.observer.warp_distance / self.limits.speed) / (1.0 + self.config.gear.gain) if lead_mode else 0.0
        return {"speed_ref": self.limits.speed, "heading_ref": heading, "azimuth_ref": az_ref, "rpm_ref": self.rpm_ref,
                "cross_track_ref": 0.0 if lead_mode else float(line_m), "gear_task": float(lead_mode),
                "gear_lead_s": lead, "corridor_gear": float(has_gear), "trawl_speed_task": float(self.limits.trawl_speed),
                "scale_rpm": 0.5 * (self.limits.rpm_high - self.limits.rpm_low), "corridor_limit": c.corridor_fraction * self.limits.corridor,
                "torque_limit": 1.0 - c.torque_margin,
                **({"w_heading": math.sqrt(self.config.gear.heading_weight)}  # per second (node_cost_parameters)
                   if line_mode else {}),
                "heading_limit": max(math.radians(c.heading_max_deg), abs(heading) + math.radians(c.heading_margin_deg)),
                "power_limit": self._power_limit()}

    def _settled_tow(self, env: np.ndarray) -> Optional[tuple[float, float, float]]:
        """The settled tow in the estimated weather (ship.trim on the prediction's vessel: mean wind, the waves it
        implies, the current estimate; rpm within the task's range, torque within the margin): its heading (rad from
        the leg's course), rudder (rad) and propeller rate (rev/s), refreshed every ``gear.crab_refresh_s``; None
        while no balance is found."""
        self._trim_age += self.limits.dt
        if self._trim is None or self._trim_age >= self.config.gear.crab_refresh_s:
            from ship.trim import settle

            self._trim_age = 0.0
            try:
                trim = settle(self.build.model, np.zeros(1), self.limits.speed, env[None, :].copy(),
                              rpm_range=(self.limits.rpm_low, self.limits.rpm_high),
                              torque_limit=1.0 - self.config.constraints.torque_margin)
            except ValueError:  # an estimated current across the course as fast as the ship: no steady tow exists
                trim = None
            self._trim = (tuple(float(trim.state[0, IDX[n]]) for n in ("psi", "delta", "n"))
                          if trim is not None and bool(trim.settled[0]) else None)
        return self._trim

    def terminal_references(self) -> dict:
        """The last node's references (``gear.terminal_reference``): with ``trim``, the settled tow's rudder and rpm
        (``rudder_ref``, rad, ``rpm_ref``, rev/s), so that on the steady balance of ship.trim the terminal residuals
        vanish (its heading is already every node's heading reference); empty without a settled tow or with ``none``."""
        if self.config.gear.terminal_reference != "trim" or self._trim is None:
            return {}
        return {"rudder_ref": self._trim[1], "rpm_ref": self._trim[2]}

    # ------------------------------------------------------------------ samples
    def reset(self) -> None:
        """A new episode: the state of a fresh ShipMpc (issue 18 item 8). The next sample starts the filter and
        finds a plan afresh; a new observer (estimate, covariance, the wind filter's mean), the plan and its age,
        the weather side and the counters restart. (``force_failure``, a test switch, is left as set.)"""
        self.started = False
        self.counters = ShipCounters()
        self.observer = DisturbanceObserver(self.build.observer_functions, self.config.observer, self.limits.dt)
        pl = self.planner
        pl.counters = PlannerCounters()
        pl.X = pl.U = pl.S = pl.plan_X = pl.plan_U = None
        pl.age, pl.last_result, pl.last_nlp, pl.last_outcome, pl.last_solve_s = 0.0, None, None, "", 0.0
        self.last_inputs = self.last_commands = self.last_x = self.last_p = None
        self.last_sample_s = self.last_sample_cpu_s = 0.0
        self.side = 1.0
        self._shifted = False
        self._fallbacks_in_a_row = 0
        self._trim, self._trim_age = None, 0.0
        self._note = SampleNote()
        if self.record is not None:
            self.record.clear()

    def step(self, y: dict, wind: tuple[float, float], line_m: float = 0.0, path: Optional[np.ndarray] = None,
             gear_leg: Optional[tuple[float, float, float]] = None) -> dict:
        """Commands (ship.layout.COMMANDS names) for measurements ``y`` (observer MEASUREMENTS names, SI, psi the
        heading from the leg's course), the anemometer ``wind`` (apparent speed m/s, direction it comes from in
        body axes, rad) and the ship's line ``line_m`` (m, + to starboard of its path: where the ship should be for its
        gear to keep the track; 0 on the ship's task). ``path``: the ship's path at the plan's nodes, (intervals + 1,
        3) of (x m, y m, course rad) in the leg's frame (mpc.shooting PATH_PARAMETERS; None: the leg itself);
        ``gear_leg``: the gear's leg (start x m, y m, course rad) in that frame, which the corridor bounds the gear's
        distance from, one for the plan or one row per node, (intervals + 1, 3) (None: the ship's leg)."""
        started, cpu = time.perf_counter(), time.thread_time()
        self.counters.samples += 1
        self._shifted = False
        self._note = SampleNote()
        try:
            commands = self._step(y, wind, line_m, path, gear_leg)
        except (RuntimeError, ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            self.counters.errors += 1
            self.counters.fallbacks += 1
            log.warning("MPC sample failed (%s): applying the shifted previous plan", exc)
            self._note.path, self._note.result, self._note.status = "error", None, f"error: {exc}"
            commands = self._fallback_commands(y)
        self.last_commands = commands
        self.last_sample_s = time.perf_counter() - started
        self.last_sample_cpu_s = time.thread_time() - cpu
        if self.record is not None:
            self._record_sample()
        return commands

    def _step(self, y: dict, wind: tuple[float, float], line_m: float, path: Optional[np.ndarray],
              gear_leg: Optional[tuple[float, float, float]]) -> dict:
        obs, pred, dt = self.observer, self.pred, self.limits.dt
        bad = [k for k, v in y.items() if not math.isfinite(v)] + (["wind"] if not all(map(math.isfinite, wind)) else [])
        if bad:
            raise ValueError(f"non-finite measurements {bad}")
        obs.wind.update(wind[0], wind[1], y["psi"], y["u"], y["v"])
        if not self.started:
            obs.reset(y, self.pull)
        else:
            obs.predict(self.last_inputs, self.last_p)
            obs.update(y, obs.parameters(obs.known_environment(self.pull)))
            if not np.isfinite(obs.z).all():
                self.started = False  # the next sample starts the filter and the plan afresh
                raise FloatingPointError("the observer's estimate is not finite")
        env = obs.known_environment(self.pull)
        p = obs.parameters(env)
        self.last_p = p  # the parameters of this interval, for the filter's next time update
        x = obs.prediction_state()
        refs = self.references(x, env, p, line_m)
        c = node_cost_parameters(self.config, self.build.grid.lengths, refs)  # a row per node
        for name, value in self.terminal_references().items():  # the terminal manifold: the settled tow's
            c[-1, COST_PARAMETERS.index(name)] = value
        if path is not None:  # the path's point and course at each node
            c[:, [COST_PARAMETERS.index(n) for n in PATH_PARAMETERS]] = path
        if gear_leg is not None:  # the gear's leg, for the plan or at each node
            c[:, [COST_PARAMETERS.index(n) for n in GEAR_LEG_PARAMETERS]] = gear_leg
        note = self._note
        note.c = c
        if not self.started:
            solve_started = time.perf_counter()
            note.path, note.result = self._cold_start(x, p, c)
            note.solve_s = time.perf_counter() - solve_started
            self.started = True
        else:
            pl = self.planner
            pl.shift(dt)
            self._shifted = True
            nlp = None
            if self.config.solver.mode == "ipopt":
                from .nlp import solve_ipopt as nlp
            solve_started = time.perf_counter()
            accepted = pl.iterate(x, p, c, self.constraint_upper, force_failure=self.force_failure, nlp=nlp)
            solver = self.config.solver
            if (accepted and nlp is None and solver.extra_iterations
                    and np.max(np.abs(pl.last_result.dU[0]) / pl.input_span) > solver.step_tolerance):
                self.counters.extra_iteration_samples += 1  # far from converged: iterate on now (SolverSpec)
                first = pl.last_result
                pl.converge(x, p, c, self.constraint_upper, solver.extra_iterations, solver.step_tolerance)
                if not pl.last_result.success:  # a failed extra QP leaves the plan of the last accepted one
                    pl.last_result = first
            if accepted:
                self._fallbacks_in_a_row = 0
                note.path = "rti" if nlp is None else "ipopt"
            else:
                self.counters.fallbacks += 1
                self._fallbacks_in_a_row += 1
                note.path = "timeout" if pl.last_outcome == "timeout" else "qp_failed"
            note.result = pl.last_result
            if not accepted and self._fallbacks_in_a_row >= solver.recover_after_fallbacks and not self.force_failure:
                self.counters.recoveries += 1  # the plan afresh from the cold start
                self._fallbacks_in_a_row = 0
                note.path, note.result = self._cold_start(x, p, c)
            note.solve_s = time.perf_counter() - solve_started
        u0 = self.planner.first_inputs()
        self.last_x = x
        commands = pred.commands_for_inputs(x, u0, dt)
        self.last_inputs = self._realised_inputs(x, commands)
        return commands

    def _cold_start(self, x: np.ndarray, p: np.ndarray, c: np.ndarray) -> tuple[str, Optional[QpResult]]:
        """The first plan of an episode: a few damped SQP steps from the held-actuator rollout (they bring the plan
        near the solution cheaply), then IPOPT on the full NLP (``cold_start: ipopt``) or SQP to convergence.
        Returns the record's path (``cold_ipopt``, ``cold_sqp``, ``cold_failed``) and the result of the solve that
        made the plan (IPOPT's, or the last SQP iteration's QP)."""
        pl, solver = self.planner, self.config.solver
        pl.counters.cold_starts += 1
        pl.initial_plan(x, p)
        ok = False
        if solver.cold_start == "ipopt":
            from .nlp import solve_ipopt

            pl.converge(x, p, c, self.constraint_upper, COLD_START_SQP_STEPS)
            ok = solve_ipopt(pl, x, p, c, self.constraint_upper, solver.ipopt_max_iter)
            if ok:
                pl._remember()
                return "cold_ipopt", pl.last_nlp
        ok = pl.converge(x, p, c, self.constraint_upper, solver.cold_start_iterations)
        if not ok:
            pl.counters.cold_start_failures += 1
            if not np.isfinite(pl.X).all():  # the SQP left the finite: start the RTI from the held actuators' rollout
                pl.initial_plan(x, p)
        return ("cold_sqp" if ok else "cold_failed"), pl.last_result

    def _realised_inputs(self, x: np.ndarray, commands: dict) -> np.ndarray:
        """The prediction inputs the plant will realise for ``commands`` from the estimated actuators."""
        row = np.zeros(len(STATE))
        for name in ("delta", "n_ref", "azimuth", "thrust"):
            if name in self.pred.ix:
                row[IDX[name]] = x[self.pred.ix[name]]
        return self.pred.inputs_for_commands(row, commands, self.limits.dt)

    def _fallback_commands(self, y: dict) -> dict:
        """The shifted previous plan's first inputs, from the measured actuators where they are finite (else the last
        estimate's); with no plan yet, hold the actuators (rates 0, the thruster's present force)."""
        pred, dt = self.pred, self.limits.dt
        x = self.last_x.copy() if self.last_x is not None else np.zeros(pred.nx)
        if self.last_x is None:
            x[pred.ix["n_ref"]] = self.rpm_ref
        for name in ("delta", "azimuth", "thrust"):
            if name in pred.ix and math.isfinite(y.get(name, math.nan)):
                x[pred.ix[name]] = y[name]
        if self.planner.U is None:
            u = pred.holding_inputs(x)
        else:
            if not self._shifted:
                self.planner.shift(dt)
            u = self.planner.first_inputs()
        commands = pred.commands_for_inputs(x, u, dt)
        self.last_inputs = self._realised_inputs(x, commands)
        return commands

    def change_leg(self, old: tuple[float, float, float], new: tuple[float, float, float]) -> None:
        """Re-express the estimate, the wind filter and the plan in the frame of a new leg. ``old``, ``new``: the legs'
        (north m, east m, course rad) of their start waypoints (envs.track.Track.column)."""
        self.counters.leg_changes += 1
        if not self.started:
            return
        obs, pl, ix = self.observer, self.planner, self.pred.ix
        turn = old[2] - new[2]  # the rotation from the old frame's axes to the new one's
        c, s = math.cos(turn), math.sin(turn)
        ca, sa, cb, sb = math.cos(old[2]), math.sin(old[2]), math.cos(new[2]), math.sin(new[2])

        def position(x, y):  # old track frame -> earth -> new track frame
            north, east = old[0] + x * ca - y * sa, old[1] + x * sa + y * ca
            dn, de = north - new[0], east - new[1]
            return dn * cb + de * sb, -dn * sb + de * cb

        def vector(vn, ve):
            return vn * c - ve * s, vn * s + ve * c

        def states(z: np.ndarray, index: dict) -> None:  # in place, columns by name; rows are samples or nodes
            for a, b in (("x", "y"), ("gear_x", "gear_y")):
                if a in index:
                    z[..., index[a]], z[..., index[b]] = position(z[..., index[a]], z[..., index[b]])
            z[..., index["psi"]] += turn

        states(obs.z, obs.iz)
        iz = obs.iz
        obs.z[iz["current_north"]], obs.z[iz["current_east"]] = vector(obs.z[iz["current_north"]], obs.z[iz["current_east"]])
        if obs.wind.vector is not None:
            obs.wind.vector = np.array(vector(*obs.wind.vector))
        for plan in (pl.X, pl.plan_X):
            if plan is not None:
                states(plan, ix)
        if self.last_x is not None:
            states(self.last_x, ix)

    def _record_sample(self) -> None:
        """Append this sample's row to the record (mpc.record): the note's path and result, the clocks, and the applied
        plan's evaluation (PlanMetrics: cost, step, slacks, constraints, predicted signals, cross-tracks). Reads only."""
        note, pl, res = self._note, self.planner, self._note.result
        sample = ((self.counters.samples - 1) * self.limits.dt, PATHS.index(note.path), float(res is not None and res.success),
                  res.iterations if res is not None else -1, res.kkt_residual if res is not None else math.nan,
                  note.solve_s, self.last_sample_s, self.last_sample_cpu_s)
        plan = None
        if pl.X is not None and note.c is not None and self.last_p is not None:
            step = res.dU if note.path == "rti" else None
            try:
                plan = self.build.plan_metrics.evaluate(pl.X, pl.U, pl.S, step, self.last_p, note.c, self._plan_terms)
            except (RuntimeError, FloatingPointError) as exc:  # the record never fails a sample: NaN there
                log.warning("MPC record: the plan's evaluation failed (%s)", exc)
        self.record.append(sample, plan, status_name(res.status) if res is not None else note.status)

    def planned_positions(self) -> Optional[dict[str, np.ndarray]]:
        """The present plan's positions at its nodes (``intervals`` + 1 at the grid's node times, the first now), in the
        active leg's track frame (m, x along from the leg's start, y to starboard): ``x``, ``y`` of midships and, when
        the prediction tows a gear, ``gear_x``, ``gear_y``; None before the first sample of an episode. After a sample
        it is the plan whose first inputs were applied (the shifted previous plan after a fallback). Copies."""
        X = self.planner.X
        if X is None:
            return None
        return {name: X[:, self.pred.ix[name]].copy() for name in ("x", "y", "gear_x", "gear_y") if name in self.pred.ix}

    def diagnostics(self) -> dict:
        pc = self.planner.counters
        return {"samples": self.counters.samples, "solves": pc.solves, "failures": pc.failures, "timeouts": pc.timeouts,
                "fallbacks": self.counters.fallbacks, "errors": self.counters.errors, "cold_starts": pc.cold_starts,
                "cold_start_failures": pc.cold_start_failures, "leg_changes": self.counters.leg_changes,
                "extra_iteration_samples": self.counters.extra_iteration_samples, "recoveries": self.counters.recoveries,
                "azimuth_alignments": pc.azimuth_alignments}


__all__ = ["MpcBuild", "ShipMpc", "TaskLimits", "build_for"]
