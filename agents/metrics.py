"""Benchmark metrics, defined once: per episode from its recorded trajectory (``Trajectory``), in SI.

Window: the RMS and max cross-track error and the RMS speed error use the samples at t >= settle_s (the first
minute is the approach from the initial offset); an episode that ended before settle_s uses all its samples.
Everything else covers the whole episode.

The episode starts *settled* (the task's default, envs/README.md "Episodes", ship/trim.py): the ship has been
trawling for a while, crabbed into its mean weather with the rudder and rpm of the balance and the gear streamed,
up to 20 m off the line and 10 deg off its course, so there is no start transient beyond that approach:
``rms_cross_track_m`` and ``rms_cross_track_steady_m`` differ by 1.5 m at most on the default suite (README).
``rms_cross_track_steady_m`` is the RMS after ``steady_s`` (default 300 s). It matters with the unsettled start
(``initial.settled: false``, the paper presets): straight ahead, rudder amidships, the weather switched on at
t = 0, which sets every controller 25-30 m (BF 6) to 95-140 m (BF 9) off the line from the beam before it has
found its crab angle; there ``rms_cross_track_m`` keeps that transient in and the steady RMS leaves it out. A ship
the trim finds no balance for (none of 20,000 BF 9 draws of the default task; some BF 9 draws of the heavy-gear and
MMG-rudder variants; reset info ``settled``) starts unsettled too.

    rms_cross_track_m        sqrt(mean(e^2)) over the window, e the cross-track error (m)
    rms_cross_track_steady_m sqrt(mean(e^2)) over t >= steady_s (all samples if the episode ended before) (m)
    max_cross_track_m        max |e| over the window (m)
    rms_speed_error_m_s      sqrt(mean((u_w - V_trawl)^2)) over the window, u_w the speed through the water (m/s)
    success                  1 if the env reported info["is_success"] at the episode's end (envs: on the line at
                             the end, never out of the corridor, on time), else 0
    corridor_exit            1 if the episode ended by leaving the corridor
    time_over_rated_s        the episode's cost: sum of info["cost"], seconds above rated shaft torque (plant-integrated)
    over_rated_fraction      time_over_rated_s / episode duration
    peak_torque_ratio        max Q / Q_rated over the episode
    thruster_energy_MJ       sum of P / P_rated x P_rated x dt of the azimuth thruster (MJ)
    rudder_travel_deg        sum |delta_k - delta_(k-1)| of the rudder angle (deg), the start included
    return                   sum of rewards;  cost: = time_over_rated_s (s), named as the env names it
    decision_ms_median/p99   compute time per decision and ship *in the benchmark's batches* (ms), median and 99th
                             percentile: the controller's own per-ship time (last_decision_s) or the batched act
                             call / N (agents.runner; the one-ship figure is the runner's probe, agents.results)
    duration_s, clipped_actions (count over the episode)
    settled_start            1 if the reset found the ship's balance in its weather (reset info ``settled``), else 0: its
                             mean over a BF is the settled fraction (ship.trim; the rest start straight ahead)

``METRICS`` lists them with units and whether lower is better (for tables and plots).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


class Metric(NamedTuple):
    name: str
    unit: str
    label: str
    lower_is_better: bool


METRICS: tuple[Metric, ...] = (
    Metric("rms_cross_track_m", "m", "RMS cross-track", True),
    Metric("rms_cross_track_steady_m", "m", "RMS cross-track after the start transient", True),
    Metric("max_cross_track_m", "m", "max cross-track", True),
    Metric("rms_speed_error_m_s", "m/s", "RMS speed error (through water)", True),
    Metric("success", "-", "success", False),
    Metric("corridor_exit", "-", "corridor exits", True),
    Metric("time_over_rated_s", "s", "time over rated torque", True),
    Metric("over_rated_fraction", "-", "fraction of time over rated torque", True),
    Metric("peak_torque_ratio", "-", "peak Q/Q_rated", True),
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


@dataclass
class Trajectory:
    """One episode's record, every array over its steps k = 1..T (the state after step k), SI units.

    time_s, cross_track_m, speed_through_water_m_s, shaft_torque_ratio, thruster_power_ratio, rudder_rad, reward,
    cost (s over rated in step k), decision_s (compute time of the decision before step k, per ship); rudder0_rad:
    the rudder at the start; success, corridor_exit (at the end); clipped_actions (episode total); settled_start:
    the reset found the ship's balance in its weather (reset info ``settled``).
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
    rudder0_rad: float = 0.0
    success: bool = False
    corridor_exit: bool = False
    clipped_actions: int = 0
    settled_start: bool = True


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else math.nan


def _window(time_s: np.ndarray, start_s: float) -> np.ndarray:
    """The samples at t >= start_s, or all of them if the episode ended before start_s."""
    window = time_s >= start_s
    return window if window.any() else np.ones_like(time_s, dtype=bool)


def episode_metrics(tr: Trajectory, speed_m_s: float, settle_s: float, dt_s: float, thruster_rated_w: float,
                    steady_s: float = 300.0) -> dict[str, float]:
    """The METRICS of one episode (module docstring) from its trajectory, the trawling speed (m/s), the settling
    window (s), the control interval (s), the thruster's rated power (W; 0 without a thruster) and the start of
    the steady window (s)."""
    window = _window(tr.time_s, settle_s)
    e = tr.cross_track_m[window]
    duration = float(tr.time_s[-1]) if tr.time_s.size else 0.0
    over = float(np.sum(tr.cost))
    rudder = np.concatenate([[tr.rudder0_rad], tr.rudder_rad])
    ms = 1e3 * tr.decision_s
    return {
        "rms_cross_track_m": _rms(e),
        "rms_cross_track_steady_m": _rms(tr.cross_track_m[_window(tr.time_s, steady_s)]),
        "max_cross_track_m": float(np.max(np.abs(e))) if e.size else math.nan,
        "rms_speed_error_m_s": _rms(tr.speed_through_water_m_s[window] - speed_m_s),
        "success": float(bool(tr.success)),
        "corridor_exit": float(bool(tr.corridor_exit)),
        "time_over_rated_s": over,
        "over_rated_fraction": over / duration if duration > 0 else math.nan,
        "peak_torque_ratio": float(np.max(tr.shaft_torque_ratio)) if tr.shaft_torque_ratio.size else math.nan,
        "thruster_energy_MJ": float(np.sum(tr.thruster_power_ratio)) * thruster_rated_w * dt_s / 1e6,
        "rudder_travel_deg": math.degrees(float(np.sum(np.abs(np.diff(rudder))))),
        "return": float(np.sum(tr.reward)),
        "cost": over,
        "decision_ms_median": float(np.median(ms)) if ms.size else math.nan,
        "decision_ms_p99": float(np.percentile(ms, 99)) if ms.size else math.nan,
        "duration_s": duration,
        "clipped_actions": float(tr.clipped_actions),
        "settled_start": float(bool(tr.settled_start)),
    }
