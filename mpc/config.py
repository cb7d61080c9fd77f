"""MPC configs: YAML files (configs/mpc/) loaded into frozen, validated objects (DESIGN principle 3).

A config sets the horizon and its shooting intervals, the prediction configuration (smoothing sharpness,
RK4 step), the cost weights, the soft constraints (shaft-torque margin, thruster power, corridor, heading),
the observer's noise levels and the solver. Units are in the key names. A bad file fails at load with the
file, the dotted key and the reason: ``horizon_s: 0``, a negative weight, ``torque_margin`` outside
[0, 0.5), an unknown key.

``load_mpc_config(source, **overrides)``: a shipped name (``mpc``, ``mpc_unconstrained``), a YAML path, a
mapping or an ``MpcConfig``; ``overrides`` are top-level keys merged over it (nested mappings key by key).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import Field

from ship.configbase import ConfigError, Frozen, merge_over, parse_mapping, raw_config

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
DEFAULT_CONFIG = "mpc"


class Weights(Frozen):
    """Cost weights (>= 0). Each term is a squared residual divided by its scale, integrated over the horizon
    (per second), so the weights do not depend on the shooting intervals.

    cross_track: (e / scales.cross_track_m)^2, e the task point's (the gear's lead with the env's task.reference
    gear, mpc.shooting; the ship's cross-track with ship); speed: ((V - V_trawl) / scales.speed_ms)^2, V the trawl
    speed (the gear's speed through the water; the surge log u_w with the env's task.speed log); yaw_rate: (r / scales.yaw_rate_deg_s)^2; rudder, thrust: actuator use
    (delta / delta_max)^2, (T / T_max)^2; rpm: ((n_ref - n_trawl) / half the rpm range)^2; the rates,
    each over its plant limit: rudder_rate, rpm_rate, azimuth_rate (the pod's slew over its slew rate), thrust_rate
    ((min(|F|, L) - T) / T_max: what the thrust's lag behind the commanded force still has to follow); heading:
    (psi - crab)^2 / scales.heading_deg^2 towards the observer's steady crab angle; thruster_side:
    (2 sin((azimuth - side pi/2) / 2) / pi)^2 (about ((azimuth - side pi/2) / pi)^2, the same on every turn) towards the weather side (the side the steady lateral load needs the thrust
    on, from the observer's estimate: never hand-set for one side); terminal: the last node's state terms
    weigh this many seconds.
    """

    cross_track: NonNegative = 1.0
    speed: NonNegative = 1.0
    yaw_rate: NonNegative = 0.1
    rudder: NonNegative = 0.05
    thrust: NonNegative = 0.05
    rpm: NonNegative = 0.02
    rudder_rate: NonNegative = 0.05
    rpm_rate: NonNegative = 0.05
    azimuth_rate: NonNegative = 0.05
    thrust_rate: NonNegative = 0.05
    heading: NonNegative = 0.01
    thruster_side: NonNegative = 0.01
    terminal: NonNegative = 10.0


class GearSpec(Frozen):
    """The gear's track (the env's ``task.reference: gear``; mpc.shooting). steering ``line``: the ship keeps the line
    of agents.gear_line (a cascade: the outer loop sets where the ship should be for its gear to keep the track; its
    gains are the controller's params, configs/agents/mpc.yaml). ``lead``: the ablation that pays the predicted gear's
    lead e_g + tau / (1 + gain) de_g/dt, tau = d / V_trawl (d the towing point-gear distance the observer estimates)
    instead; it fails with a horizon shorter than the gear's answer (mpc.shooting says why)."""

    steering: Literal["line", "lead"] = "line"
    gain: NonNegative = 1.0
    # on the gear's line the heading term's weight (replacing weights.heading) and its reference: ``trim``, the heading
    # of the settled tow in the estimated weather (ship.trim, refreshed every crab_refresh_s), or ``current``, the crab
    # into the estimated current alone. Wind and waves crab the ship further than the current (BF 9 from the starboard
    # quarter: 80 deg against the current's 29): pulled towards 29 deg the plan let the crab go and the gear drifted
    # 157 m off; with no heading term at all the heading ran past the beam in BF 8 (README, the MPC on the gear's task)
    heading_reference: Literal["trim", "current"] = "trim"
    heading_weight: NonNegative = 0.01
    crab_refresh_s: Positive = 30.0
    # the last node's references (the terminal manifold, issue 18 item 2): ``trim``, the settled tow of ship.trim (with
    # heading_reference trim): its rudder and rpm as the rudder's and rpm's references there, so the terminal
    # residuals vanish on the steady balance; ``none``, the stage's (rudder amidships, mid-range rpm)
    terminal_reference: Literal["trim", "none"] = "none"
    # the leg the corridor bounds each node's gear against: ``node``, the leg the env would give the gear where the
    # last plan put it at that node (past a waypoint's perpendicular, the next), or ``present``, the gear's present leg
    # at every node (the ablation: round a corner the plan paid the next leg's positions as corridor exits and held the
    # ship back from the turn, docs/benchmark.md "The MPC round a corner")
    corridor_leg: Literal["node", "present"] = "node"


class Scales(Frozen):
    cross_track_m: Positive = 10.0
    speed_ms: Positive = 0.25
    yaw_rate_deg_s: Positive = 0.5
    heading_deg: Positive = 10.0


class Constraints(Frozen):
    """Soft constraints, each g <= s, s >= 0 with the exact (L1) penalty rho x s in the cost: rho = ``torque_penalty``
    for the shaft torque, ``penalty`` for the others (per unit of g per shooting node).

    torque: constrain the engine load ratio L = (Q_prop + Q_PTO) / Q_rated <= 1 - torque_margin (the propeller's
    torque plus the thruster's shaft generator's, ship.overload; false: the unconstrained variant); thruster_power_kw: thruster motor power limit; corridor_fraction: |e| <= this fraction of the
    environment's corridor half-width; heading_max_deg: |psi - course| bound (keeps the plan away from the
    local minima of running the heading past the beam), raised each sample to the heading reference's |crab| plus
    heading_margin_deg so that it never forbids the settled crab (the BF 9 balances with the weather on the quarter
    crab 70-86 deg; with the bound at 60 deg the MPC let go of them and the gear drifted off: default suite BF 8 / 9
    starboard quarter 35.0 / 66.8 m, README; raised to the present heading instead, it ratcheted past the beam). The torque's penalty is the larger: exactness needs rho
    above the constraint's multiplier, and when the weather sets the ship far off the line the cross-track cost
    makes that multiplier large (with 1e3 the plan bought cross-track with overload in BF 9 from the beam).
    """

    torque: bool = True
    torque_margin: Annotated[float, Field(ge=0, lt=0.5, allow_inf_nan=False)] = 0.05
    thruster_power_kw: Positive = 1200.0
    corridor_fraction: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = 0.8
    heading_max_deg: Annotated[float, Field(gt=0, le=180, allow_inf_nan=False)] = 60.0
    heading_margin_deg: Annotated[float, Field(ge=0, le=90, allow_inf_nan=False)] = 15.0
    penalty: Positive = 1000.0
    torque_penalty: Positive = 1e5
    penalty_quadratic: NonNegative = 1e-3


class StepLimits(Frozen):
    """Per-iteration trust region of the SQP: on the rudder and rpm set point at every node (rad, rpm) and on each
    component of the thruster's commanded force in every interval (kN). RTI diverges without it."""

    rpm: Positive = 3.0
    rudder_rad: Positive = 0.15
    thrust_kn: Positive = 60.0


class PredictionSpec(Frozen):
    """The prediction configuration of the ship model: smooth primitives (ship.xp.smooth_casadi_ops), the
    RK4 step (s; each shooting interval uses ceil(interval / rk4_step_s) equal steps), the trawl model, and the
    vessel the prediction is built from: a vessel name or path (the MPC keeps this model when the plant is a
    variant: in the generalisation suites it faces the same model mismatch as the learned policies), or ``env``:
    the environment's own vessel model (a user's vessel, the env config's ``vessel`` key).

    The far horizon: the intervals that start ``quasi_steady_from_s`` (s) or more after the first node are predicted
    with the quasi-steady shaft and pod (mpc.prediction.Prediction.interval_expression) in steps of at most
    ``far_rk4_step_s``; None predicts every interval with the full dynamics at ``rk4_step_s``.

    ``warp_from_plant``: the prediction's warp length (m of warp out) is the plant's, whatever ``vessel`` says. The
    winch counter tells the bridge how much warp is out, so it is a measurement, not a model the MPC must guess
    (mpc.prediction.prediction_vessel); the gear's mass and drag, the hull and the rudder stay the vessel's."""

    vessel: str = "trawler"
    warp_from_plant: bool = True
    sharpness: Positive = 1e-3
    blend: Positive = 1e-2
    rk4_step_s: Positive = 0.625
    trawl_model: Optional[str] = None
    quasi_steady_from_s: Optional[NonNegative] = None
    far_rk4_step_s: Positive = 5.0


class ObserverSpec(Frozen):
    """Extended Kalman filter noise levels (standard deviations; process noise per sqrt(s)) and the wind filter.

    The disturbance states (current north/east in m/s, surge, sway and yaw acceleration biases) random-walk with
    ``current_ms`` / ``bias_u_ms2`` / ``bias_v_ms2`` / ``bias_r_degs2`` per sqrt(s); the ship's velocities with
    ``velocity_ms`` and ``yaw_rate_degs`` (model error, gusts, waves). ``measured_transverse_log_ms``: the two-axis
    log's sway component v_w (ASSUMED 0.02 m/s white, as the surge log's ``measured_velocity_ms``: a Doppler log
    averaged over the 1 s sample; a calibration offset of the log is not modelled, and it would read as a current
    across the ship; the env reports it exact). The anemometer's true wind is low-passed with time
    constant ``wind_filter_s`` (the MPC predicts with the mean, not the gust of the moment). ``waves_from_wind``:
    predict the wave drift of the sea the mean wind implies (the Beaufort table, from the wind's direction), as a
    bridge judges the sea; the observer's biases carry the difference.
    """

    position_m: Positive = 0.5
    heading_deg: Positive = 0.1
    velocity_ms: Positive = 0.01
    yaw_rate_degs: Positive = 0.01
    current_ms: Positive = 0.01
    bias_u_ms2: Positive = 2e-4
    bias_v_ms2: Positive = 2e-4  # sway acceleration bias random walk, m/s^2 per sqrt(s) (as the surge bias's)
    bias_r_degs2: Positive = 2e-4
    initial_current_ms: Positive = 0.5
    initial_bias_u_ms2: Positive = 5e-3
    initial_bias_v_ms2: Positive = 5e-3  # prior sigma of the sway bias, m/s^2 (about 60 kN on the sway mass)
    initial_bias_r_degs2: Positive = 5e-3
    measured_velocity_ms: Positive = 0.02
    measured_transverse_log_ms: Positive = 0.02  # the two-axis log's sway through the water v_w (see the docstring)
    measured_yaw_rate_degs: Positive = 0.01
    measured_torque_ratio: Positive = 0.01
    gear_ms: Positive = 0.1  # the gear's position random walk (m per sqrt(s)): the massless prediction against a gear with mass
    measured_gear_m: Positive = 5.0  # trawl positioning: the gear's position from the towing point, each body axis
    warp_filter_s: Positive = 60.0  # the measured towing point-gear distance, low-passed (mpc.observer: warp_distance)
    wind_filter_s: Positive = 60.0
    waves_from_wind: bool = True
    rk4_step_s: Positive = 0.25


class SolverSpec(Frozen):
    """rti: one Gauss-Newton SQP step per sample, QP by HPIPM (casadi.conic); ipopt: the full NLP each sample
    (the robust alternative, slow). cold_start: how the first plan of an episode is found (ipopt: IPOPT on the
    NLP; sqp: Gauss-Newton SQP iterations to convergence; both bounded by iteration counts only, never by a clock).
    time_budget_s: a counted safety net, not the normal path: a sample's solve that took longer (wall time) is
    discarded and the shifted previous plan applied (counted as a timeout). It is 5 control intervals by default, so
    that it never fires on an idle or a loaded 2-core machine (a default-suite run at load 4-10: the slowest of 21,949
    RTI samples took 53 ms, of the unconstrained MPC's 21,669 131 ms; the cold starts, which no budget bounds, took
    3.5 s median there): a budget that can fire makes the metrics depend on the machine's load (issue 21). proximal_weight: Levenberg-Marquardt weight on
    each input step (in units of the input's typical step, mpc.prediction.step_scales).

    The RTI's safeguards, counted in the diagnostics: a sample whose RTI step moved an input of the first interval
    (the one applied) by more than ``step_tolerance`` of its range (the plan was far from converged: a new leg, a gust,
    a jump of the references) takes up to ``extra_iterations`` more SQP iterations at once
    (``extra_iteration_samples``); after ``recover_after_fallbacks`` fallbacks in a row the plan is found afresh by
    the cold start (``recoveries``). Extra iterations are off by default: the RTI's steps are routinely large (a BF 7
    turn: median 10 % of an input's range over the horizon, p99 70 %; the two-sample oscillation of issue 18), so a
    trigger at 5 % iterated in 883 of 900 samples and changed every result; the recovery only acts on failures."""

    mode: Literal["rti", "ipopt"] = "rti"
    cold_start: Literal["ipopt", "sqp"] = "ipopt"
    cold_start_iterations: Annotated[int, Field(ge=1, le=1000)] = 60
    qp_max_iter: Annotated[int, Field(ge=1, le=1000)] = 50
    ipopt_max_iter: Annotated[int, Field(ge=1, le=10000)] = 200
    time_budget_s: Positive = 5.0
    proximal_weight: NonNegative = 0.1
    step_limits: StepLimits = StepLimits()
    extra_iterations: Annotated[int, Field(ge=0, le=20)] = 0
    # threads that evaluate the shooting intervals (mpc.shooting.ShootingFunction): 2 splits them in two parts of equal
    # RK4 work, one on a worker thread; the data, and so every result, are the same bit for bit as with 1
    shooting_threads: Annotated[int, Field(ge=1, le=2)] = 1
    step_tolerance: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 0.25
    recover_after_fallbacks: Annotated[int, Field(ge=1, le=1000)] = 5


class MpcConfig(Frozen):
    """One MPC's configuration (see the module docstring and configs/mpc/)."""

    name: str = DEFAULT_CONFIG
    description: str = ""
    horizon_s: Positive = 60.0
    intervals: Annotated[int, Field(ge=1, le=200)] = 12
    first_interval_s: Optional[Positive] = None
    prediction: PredictionSpec = PredictionSpec()
    weights: Weights = Weights()
    scales: Scales = Scales()
    constraints: Constraints = Constraints()
    gear: GearSpec = GearSpec()
    observer: ObserverSpec = ObserverSpec()
    solver: SolverSpec = SolverSpec()

    @property
    def interval_lengths(self) -> tuple[float, ...]:
        """The shooting intervals' lengths (s), near first: ``intervals`` equal ones over ``horizon_s``, or with
        ``first_interval_s`` a geometric series from it (fine near, where the plan is applied, coarse far, where it
        only has to see the gear's answer) summing to ``horizon_s``."""
        n, total = self.intervals, self.horizon_s
        first = self.first_interval_s
        if first is None or n == 1 or abs(first * n - total) < 1e-9:
            return (total / n,) * n
        lo, hi = 1.0, 2.0
        while first * (hi**n - 1.0) / (hi - 1.0) < total:
            hi *= 2.0
        for _ in range(200):  # bisection on the ratio g: first (g^n - 1) / (g - 1) = total
            g = 0.5 * (lo + hi)
            lo, hi = (g, hi) if first * (g**n - 1.0) / (g - 1.0) < total else (lo, g)
        lengths = first * (0.5 * (lo + hi)) ** np.arange(n)
        lengths[-1] = total - lengths[:-1].sum()  # the bisection's last bit of error goes to the coarsest interval
        return tuple(float(v) for v in lengths)

    @property
    def interval_s(self) -> float:
        """Length of the first shooting interval, s (of every one on a uniform grid)."""
        return self.interval_lengths[0]

    @property
    def quasi_steady(self) -> tuple[bool, ...]:
        """Whether each shooting interval is in the far horizon (it starts ``prediction.quasi_steady_from_s`` or more
        after the first node): predicted with the quasi-steady shaft and pod."""
        start = self.prediction.quasi_steady_from_s
        starts = np.concatenate([[0.0], np.cumsum(self.interval_lengths)[:-1]])
        return tuple(bool(start is not None and t >= start - 1e-9) for t in starts)

    @property
    def rk4_steps(self) -> tuple[int, ...]:
        """RK4 steps of each shooting interval: its length over ``prediction.rk4_step_s`` (``far_rk4_step_s`` in the
        far horizon), rounded up."""
        spec = self.prediction
        return tuple(max(1, math.ceil(t / (spec.far_rk4_step_s if far else spec.rk4_step_s) - 1e-9))
                     for t, far in zip(self.interval_lengths, self.quasi_steady))


def load_mpc_config(source: Union[str, Path, dict, MpcConfig, None] = None, **overrides: Any) -> MpcConfig:
    """The validated MPC config of ``source`` with ``overrides`` merged; errors name the file, key and reason."""
    data, label = raw_config("mpc", DEFAULT_CONFIG if source is None else source, MpcConfig, "mpc")
    if overrides:
        data = merge_over(data, overrides)
        label = f"{label} with overrides {sorted(overrides)}"
    config = parse_mapping(MpcConfig, data, label, "mpc")
    if config.first_interval_s is not None and config.first_interval_s * config.intervals > config.horizon_s + 1e-9:
        raise ConfigError(f"{label}: key 'first_interval_s': {config.first_interval_s:g} s x {config.intervals} intervals is "
                          f"more than the horizon_s {config.horizon_s:g} s (the intervals grow from the first)")
    if config.prediction.rk4_step_s > config.interval_s + 1e-12:
        raise ConfigError(f"{label}: key 'prediction.rk4_step_s': {config.prediction.rk4_step_s:g} s is longer than a shooting "
                          f"interval (the first is {config.interval_s:g} s)")
    if config.prediction.far_rk4_step_s < config.prediction.rk4_step_s:
        raise ConfigError(f"{label}: key 'prediction.far_rk4_step_s': {config.prediction.far_rk4_step_s:g} s is shorter than "
                          f"prediction.rk4_step_s {config.prediction.rk4_step_s:g} s (the far horizon's steps are the coarse ones)")
    return config

