"""Benchmark metrics, defined once: per episode from its recorded trajectory (``Trajectory``), in SI.

The task's cross-track error e (``cross_track_m``) is the one the env's reward, corridor and success use: the
trawl gear's (the net's) by default, the ship's (midships) with ``task.reference: ship`` (issue 17). The ship's
cross-track is recorded besides it (``ship_cross_track_m``), and so is the gear's (``gear_cross_track_m``). The
trawl speed is the gear's speed through the water; the surge log u_w (the ship's speed through the water ahead)
stays as an instrument. The engine load ratio L = (Q_prop + Q_PTO) / Q_rated is the main engine's torque load
against its rating, the shaft generator (PTO) that feeds the bow thruster included; the env's cost counts the time
with L > 1.

Window: the RMS and max cross-track errors (task and ship) and the RMS speed errors use the samples at
t >= settle_s (the first minute is the approach from the initial offset); an episode that ended before settle_s
uses all its samples. Everything else covers the whole episode.

The episode starts *settled* (the task's default, envs/README.md "Episodes", ship/trim.py): the ship has been
trawling for a while, crabbed into its mean weather with the rudder and rpm of the balance and the gear streamed,
up to 20 m off the line and 10 deg off its course, so there is no start transient beyond that approach.
``rms_cross_track_steady_m`` is the RMS after ``steady_s`` (default 300 s). It matters with the unsettled start
(``initial.settled: false``, the paper presets): straight ahead, rudder amidships, the weather switched on at
t = 0, which sets every controller 25-30 m (BF 6) to 95-140 m (BF 9) off the line from the beam before it has
found its crab angle; there ``rms_cross_track_m`` keeps that transient in and the steady RMS leaves it out. A ship
the trim finds no balance for (none of 20,000 BF 9 draws of the default task; some BF 9 draws of the heavy-gear and
MMG-rudder variants; reset info ``settled``) starts unsettled too.

    rms_cross_track_m        sqrt(mean(e^2)) over the window, e the task's cross-track error (the gear's by default) (m)
    rms_cross_track_steady_m sqrt(mean(e^2)) over t >= steady_s (all samples if the episode ended before) (m)
    max_cross_track_m        max |e| over the window (m)
    rms_ship_cross_track_m   sqrt(mean(e_ship^2)) over the window, e_ship the ship's (midships) cross-track error (m)
    rms_speed_error_m_s      sqrt(mean((V_gear - V_trawl)^2)) over the window, V_gear the trawl speed (the gear's
                             speed through the water), V_trawl the trawling speed (m/s)
    rms_log_speed_error_m_s  sqrt(mean((u_w - V_trawl)^2)) over the window, u_w the surge log (m/s)
    success                  1 if the env reported info["is_success"] at the episode's end (envs: on the line at
                             the end, never out of the corridor, on time), else 0
    corridor_exit            1 if the episode ended by leaving the corridor
    time_over_rated_s        the episode's cost: sum of info["cost"], the seconds with the engine load L > 1
                             (plant-integrated)
    over_rated_fraction      time_over_rated_s / episode duration
    overload_integral_s      the integral of max(L - 1, 0) dt over the episode (s): info["overload_integral_s"] (the
                             episode so far) at its last step; 0 for an episode without steps
    peak_engine_load_ratio   max L over the episode
    p99_engine_load_ratio    the 99th percentile of L over the episode's steps (numpy's linear interpolation): the
                             controller's working margin below the rating
    peak_torque_ratio        max Q_prop / Q_rated, the propeller's torque alone, over the episode
    thruster_energy_MJ       sum of P x dt of the azimuth thruster, P its motor power (MJ; a trajectory without
                             thruster_power_kw: sum of P / P_rated x P_rated x dt)
    rudder_travel_deg        sum |delta_k - delta_(k-1)| of the rudder angle (deg), the start included
    return                   sum of rewards;  cost: = time_over_rated_s (s), named as the env names it
    decision_ms_median/p99   compute time per decision and ship *in the benchmark's batches* (ms), median and 99th
                             percentile: the controller's own per-ship time (last_decision_s) or the batched act
                             call / N (agents.runner; the one-ship figure is the runner's probe, agents.results)
    duration_s, clipped_actions (count over the episode)
    settled_start            1 if the reset found the ship's balance in its weather (reset info ``settled``), else 0: its
                             mean over a BF is the settled fraction (ship.trim; the rest start straight ahead)

A metric whose series the trajectory does not carry (an empty array where the episode has steps) is NaN, the
thruster energy aside (above).
``METRICS`` lists them with units and whether lower is better (for tables and plots).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import NamedTuple

import numpy as np


class Metric(NamedTuple):
    name: str
    unit: str
    label: str
    lower_is_better: bool


METRICS: tuple[Metric, ...] = (
    Metric("rms_cross_track_m", "m", "RMS task cross-track", True),
    Metric("rms_cross_track_steady_m", "m", "RMS task cross-track after the start transient", True),
    Metric("max_cross_track_m", "m", "max task cross-track", True),
    Metric("rms_ship_cross_track_m", "m", "RMS ship cross-track", True),
    Metric("rms_speed_error_m_s", "m/s", "RMS trawl-speed error", True),
    Metric("rms_log_speed_error_m_s", "m/s", "RMS log-speed error (surge log u_w)", True),
    Metric("success", "-", "success", False),
    Metric("corridor_exit", "-", "corridor exits", True),
    Metric("time_over_rated_s", "s", "time over rated engine load", True),
    Metric("over_rated_fraction", "-", "fraction of time over rated engine load", True),
    Metric("overload_integral_s", "s", "overload integral of max(L - 1, 0)", True),
    Metric("peak_engine_load_ratio", "-", "peak engine load L", True),
    Metric("p99_engine_load_ratio", "-", "p99 engine load L", True),
    Metric("peak_torque_ratio", "-", "peak propeller Q/Q_rated", True),
    Metric("thruster_energy_MJ", "MJ", "thruster energy", True),
    Metric("rudder_travel_deg", "deg", "rudder travel", True),
    Metric("return", "-", "episode return", False),
    Metric("cost", "s", "episode cost", True),
    Metric("decision_ms_median", "ms", "decision time per ship in a batch, median", True),
    Metric("decision_ms_p99", "ms", "decision time per ship in a batch, p99", True),
    Metric("duration_s", "s", "episode duration", False),
    Metric("clipped_actions", "-", "clipped action components", True),
    Metric("settled_start", "-", "settled start", False),
)
METRIC_NAMES = tuple(m.name for m in METRICS)
METRIC_LABELS = {m.name: f"{m.label} ({m.unit})" if m.unit != "-" else m.label for m in METRICS}  # for tables, plots


def _unrecorded() -> np.ndarray:
    """The default of a series the trajectory does not carry: empty."""
    return np.zeros(0)


@dataclass
class Trajectory:
    """One episode's record, every array over its steps k = 1..T (the state after step k), SI units.

    time_s, cross_track_m (the task's: the gear's by default), speed_through_water_m_s (the surge log u_w),
    shaft_torque_ratio (the propeller's Q_prop / Q_rated), thruster_power_ratio, rudder_rad, reward, cost (s with
    the engine load over rated in step k), decision_s (compute time of the decision before step k, per ship);
    gear_cross_track_m, ship_cross_track_m (m, > 0 to starboard), trawl_speed_m_s (the gear's speed through the
    water), engine_load_ratio (L = (Q_prop + Q_PTO) / Q_rated), overload_integral_s (the integral of
    max(L - 1, 0) dt so far, s: cumulative, the episode's value is the last sample), thruster_power_kw (the
    thruster motor's power), gear_north_m, gear_east_m, gear_along_m (the gear's position and its along-track
    position on the track, m, for the plots); rudder0_rad: the rudder at the start; success, corridor_exit (at the
    end); clipped_actions (episode total); settled_start: the reset found the ship's balance in its weather (reset
    info ``settled``). The series after decision_s default to empty: not recorded (episode_metrics: NaN).
    """

    time_s: np.ndarray
    cross_track_m: np.ndarray
    speed_through_water_m_s: np.ndarray
    shaft_torque_ratio: np.ndarray
    thruster_power_ratio: np.ndarray
    rudder_rad: np.ndarray
    reward: np.ndarray
    cost: np.ndarray
    decision_s: np.ndarray
    gear_cross_track_m: np.ndarray = field(default_factory=_unrecorded)
    ship_cross_track_m: np.ndarray = field(default_factory=_unrecorded)
    trawl_speed_m_s: np.ndarray = field(default_factory=_unrecorded)
    engine_load_ratio: np.ndarray = field(default_factory=_unrecorded)
    overload_integral_s: np.ndarray = field(default_factory=_unrecorded)
    thruster_power_kw: np.ndarray = field(default_factory=_unrecorded)
    gear_north_m: np.ndarray = field(default_factory=_unrecorded)
    gear_east_m: np.ndarray = field(default_factory=_unrecorded)
    gear_along_m: np.ndarray = field(default_factory=_unrecorded)
    rudder0_rad: float = 0.0
    success: bool = False
    corridor_exit: bool = False
    clipped_actions: int = 0
    settled_start: bool = True


SERIES = tuple(f.name for f in fields(Trajectory) if f.type in ("np.ndarray", np.ndarray))  # the per-step arrays


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else math.nan


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if x.size else math.nan


def _p99(x: np.ndarray) -> float:
    """The 99th percentile (numpy's default, linear interpolation between the order statistics)."""
    return float(np.percentile(x, 99)) if x.size else math.nan


def _window(time_s: np.ndarray, start_s: float) -> np.ndarray:
    """The samples at t >= start_s, or all of them if the episode ended before start_s."""
    window = time_s >= start_s
    return window if window.any() else np.ones_like(time_s, dtype=bool)


def _in(x: np.ndarray, window: np.ndarray) -> np.ndarray:
    """The samples of ``x`` in ``window``; empty if ``x`` was not recorded (empty)."""
    return x[window] if x.size else x


def _last(cumulative: np.ndarray, steps: int) -> float:
    """The episode's value of a cumulative series: its last sample; 0 without steps, NaN if not recorded."""
    if cumulative.size:
        return float(cumulative[-1])
    return math.nan if steps else 0.0


def episode_metrics(tr: Trajectory, speed_m_s: float, settle_s: float, dt_s: float, thruster_rated_w: float,
                    steady_s: float = 300.0) -> dict[str, float]:
    """The METRICS of one episode (module docstring) from its trajectory, the trawling speed V_trawl (m/s), the
    settling window (s), the control interval (s), the thruster's rated power (W; 0 without a thruster: used only
    for a trajectory without ``thruster_power_kw``, whose energy is then sum(P / P_rated) x P_rated x dt) and the
    start of the steady window (s)."""
    window = _window(tr.time_s, settle_s)
    e = tr.cross_track_m[window]
    duration = float(tr.time_s[-1]) if tr.time_s.size else 0.0
    over = float(np.sum(tr.cost))
    if tr.thruster_power_kw.size:
        thruster_mj = float(np.sum(tr.thruster_power_kw)) * dt_s / 1e3  # kW s -> MJ
    else:  # recorded without the thruster's power
        thruster_mj = float(np.sum(tr.thruster_power_ratio)) * thruster_rated_w * dt_s / 1e6
    rudder = np.concatenate([[tr.rudder0_rad], tr.rudder_rad])
    ms = 1e3 * tr.decision_s
    return {
        "rms_cross_track_m": _rms(e),
        "rms_cross_track_steady_m": _rms(tr.cross_track_m[_window(tr.time_s, steady_s)]),
        "max_cross_track_m": _max(np.abs(e)),
        "rms_ship_cross_track_m": _rms(_in(tr.ship_cross_track_m, window)),
        "rms_speed_error_m_s": _rms(_in(tr.trawl_speed_m_s, window) - speed_m_s),
        "rms_log_speed_error_m_s": _rms(tr.speed_through_water_m_s[window] - speed_m_s),
        "success": float(bool(tr.success)),
        "corridor_exit": float(bool(tr.corridor_exit)),
        "time_over_rated_s": over,
        "over_rated_fraction": over / duration if duration > 0 else math.nan,
        "overload_integral_s": _last(tr.overload_integral_s, tr.time_s.size),
        "peak_engine_load_ratio": _max(tr.engine_load_ratio),
        "p99_engine_load_ratio": _p99(tr.engine_load_ratio),
        "peak_torque_ratio": _max(tr.shaft_torque_ratio),
        "thruster_energy_MJ": thruster_mj,
        "rudder_travel_deg": math.degrees(float(np.sum(np.abs(np.diff(rudder))))),
        "return": float(np.sum(tr.reward)),
        "cost": over,
        "decision_ms_median": float(np.median(ms)) if ms.size else math.nan,
        "decision_ms_p99": _p99(ms),
        "duration_s": duration,
        "clipped_actions": float(tr.clipped_actions),
        "settled_start": float(bool(tr.settled_start)),
    }
