"""Line-of-sight guidance: the desired heading from the track, kept apart from control (colav-simulator style).

All angles are relative to the course of the active track segment (the env's frame: ``heading_error`` = heading
minus that course), so the guidance needs no absolute heading. For a ship at cross-track error e (m, > 0 to
starboard) and a lookahead Delta (Fossen 2011, ch. 10; control.md section 2):

    desired course      chi_d = atan(-(e + sigma e_int) / Delta)                 (integral LOS, sigma >= 0)
    integral            e_int' = Delta e / (Delta^2 + (e + sigma e_int)^2)       (Borhaug, Pavlov, Pettersen 2008)
    crab (drift) angle  beta = course over ground - heading = atan2(v_cross, v_along) - heading_error,
                        low-pass filtered (time constant T) from its first measurement, bounded, frozen below a
                        ground speed
    desired heading     psi_d = chi_d - beta_c, at most max_offset_deg off the leg's course

Before a waypoint (distance to go below ``turn_advance_m``) it steers onto the next leg: the ship's
position in the next leg's frame is (along, cross) rotated by the course change at that waypoint, and
chi_d = turn + atan(-e_next / Delta); the integral is held there. Everything is arrays over ships.
"""
from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field

from envs.config import Number, NonNegative, Positive
from ship.configbase import Frozen



class CrabSpec(Frozen):
    """Drift-angle compensation: low-pass time constant (s), bound (deg), ground speed below which it is held (m/s)."""

    enabled: bool = True
    time_constant_s: Positive = 30.0
    max_deg: Annotated[Number, Field(gt=0, le=90)] = 45.0
    min_speed_m_s: NonNegative = 0.3


class LOSSpec(Frozen):
    """LOS guidance: lookahead in ship lengths, integral-LOS gain sigma (0: plain LOS), crab compensation, and the
    distance before a waypoint at which it steers onto the next leg (m), and the largest desired heading off the
    leg's course (deg; a trawler turned far across a gale loses its speed through the water)."""

    lookahead_lpp: Positive = 2.0
    integral_gain: NonNegative = 0.0
    crab: CrabSpec = CrabSpec()
    turn_advance_m: NonNegative = 100.0
    max_offset_deg: Annotated[Number, Field(gt=0, le=180)] = 90.0  # bound on |desired heading - leg course|


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angle wrapped to [-pi, pi) (rad)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class LOSGuidance:
    """Integral LOS with crab compensation for n ships (``reset(n)``, then ``references`` once per control step)."""

    def __init__(self, spec: LOSSpec, lpp_m: float, dt: float) -> None:
        self.spec = spec
        self.lookahead = spec.lookahead_lpp * lpp_m
        self.dt = dt
        self.max_crab = math.radians(spec.crab.max_deg)
        self.e_int = np.zeros(0)
        self.crab = np.zeros(0)
        self.started = np.zeros(0, dtype=bool)

    def reset(self, n: int) -> None:
        self.e_int = np.zeros(n)
        self.crab = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)  # the crab filter starts from its first measurement

    def reset_ships(self, ships: np.ndarray) -> None:
        """New episodes for the ``ships`` (bool (n,)) alone: their rows as after ``reset``."""
        self.e_int[ships], self.crab[ships], self.started[ships] = 0.0, 0.0, False

    def references(self, m: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Desired heading (rad, relative to the segment course) and the errors it used, from decoded observations ``m``
        (cross_track, heading_error, sog_along_track, sog_cross_track, waypoint_distance, next_turn; SI)."""
        s, delta = self.spec, self.lookahead
        e, to_go, turn = m["cross_track"], m["waypoint_distance"], m["next_turn"]
        turning = (to_go < s.turn_advance_m) & (np.abs(turn) > 1e-6)
        # the ship in the next leg's frame (origin at the waypoint, rotated by the course change)
        e_next = to_go * np.sin(turn) + e * np.cos(turn)
        e_used = np.where(turning, e_next, e)
        offset = np.where(turning, turn, 0.0)
        bias = np.where(turning, 0.0, s.integral_gain * self.e_int)
        chi_d = offset + np.arctan(-(e_used + bias) / delta)
        if s.integral_gain > 0:
            rate = delta * e / (delta**2 + (e + s.integral_gain * self.e_int) ** 2)
            self.e_int = np.where(turning, self.e_int, self.e_int + self.dt * rate)
        if s.crab.enabled:
            v_along, v_cross = m["sog_along_track"], m["sog_cross_track"]
            measured = wrap(np.arctan2(v_cross, v_along) - m["heading_error"])
            moving = np.hypot(v_along, v_cross) > s.crab.min_speed_m_s
            gain = np.where(self.started, min(self.dt / s.crab.time_constant_s, 1.0), 1.0)
            self.crab = np.clip(np.where(moving, self.crab + gain * wrap(measured - self.crab), self.crab),
                                -self.max_crab, self.max_crab)
            self.started = self.started | moving
        bound = math.radians(s.max_offset_deg)
        psi_d = np.clip(wrap(chi_d - self.crab - offset), -bound, bound) + offset
        return {"heading": psi_d, "course": chi_d, "cross_track": e_used, "crab": self.crab.copy()}
