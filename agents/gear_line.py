"""The line a ship steers by so that its gear keeps the track: the skipper's rule, shared by the autopilot and the MPC.

The gear follows the towing point's track through the water over about a warp length (time constant tau = d / V,
d the towing point-gear distance, V the trawling speed), so in a cross current c_n it trawls d c_n / V down-current
of the ship. The ship therefore steers onto the line offset by that much up-current: the cross-track error it
steers by is e + o + k e_g, with

* e the ship's cross-track (m), e_g the gear's (trawl positioning), de_g/dt the gear's rate, low-passed over
  ``rate_time_constant_s``;
* the offset o = e_g + tau de_g/dt - e, low-pass filtered over ``offset_time_constant_s``: for the tractrix of a
  gear towed through the water, e_g + tau de_g/dt is where the gear is heading (the towing point's cross-track plus
  d c_n / V), so o is the ship-gear offset the present weather asks for;
* k (``gain``) the gear's own error: with o = e_g - e in a steady tow the line holds when e_g = 0 for any k, and
  k > 0 answers a gear error before the slow offset estimate has caught up with it.

From a turn's start (the next turn within ``turn_advance_m`` of the ship, the controller's own turn rule) until the gear has followed round (tau after the
ship's last course change) the ship's and the gear's legs differ and the offset estimate is held. Engaging is
bumpless: the first line steered by is the gear's own cross-track (as the ship's would be on the ship's task).

Why a cascade and not the gear in a controller's cost directly: the gear's answer takes ~350 s, and a controller
that sees a minute ahead can "hold" a gear lead by running the ship across the warp (a tractrix gear does not move
while the towing point moves square to the warp) while the gear drifts off: measured with the MPC's 60 s horizon on
the BF 7 port-bow haul, the ship ran 400 m off and the trawl speed fell to 0.25 m/s (docs in mpc.shooting).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from envs.config import NonNegative, Positive
from ship.configbase import Frozen


class GearLineSpec(Frozen):
    """The gear's line (module docstring): the offset estimate's low-pass time constant (s), the gear cross-track
    rate's filter time constant (s) and the gain k of the gear's own error (e + o + k e_g)."""

    offset_time_constant_s: Positive = 300.0
    rate_time_constant_s: Positive = 30.0
    gain: NonNegative = 2.0


class GearLine:
    """Per-ship state of the gear's line estimate, batched over ``n`` ships (module docstring)."""

    def __init__(self, spec: GearLineSpec, dt: float, speed: float, turn_advance_m: float) -> None:
        """``dt``: the control interval (s); ``speed``: the trawling speed (m/s) that sets tau = d / V;
        ``turn_advance_m``: how far before a waypoint the controller starts its turn (m)."""
        self.spec, self.dt, self.speed, self.turn_advance_m = spec, dt, speed, turn_advance_m
        self.reset(0)

    def reset(self, n: int) -> None:
        """A new episode for ``n`` ships: the state of a fresh estimate (engaging on the next call)."""
        self.offset = np.zeros(n)  # m, o of the module docstring
        self.rate = np.zeros(n)  # m/s, filtered de_g/dt
        self.last = np.zeros(n)  # m, the gear's cross-track at the last call
        self.since_turn = np.full(n, np.inf)  # s since the ship's leg last turned under it
        self.engaging = np.ones(n, dtype=bool)

    def steering_error(self, m: Mapping[str, np.ndarray]) -> np.ndarray:
        """The cross-track error (m, + to starboard) the ship steers by, e + o + k e_g, from the decoded observation
        ``m`` (``cross_track``, ``gear_cross_track``, ``gear_aft``, ``gear_starboard``, ``next_turn``,
        ``waypoint_distance``); call once per control interval."""
        s, dt = self.spec, self.dt
        e_gear, e_ship = np.asarray(m["gear_cross_track"], float), np.asarray(m["cross_track"], float)
        first = self.engaging
        rate = (e_gear - self.last) / dt
        self.rate = np.where(first, 0.0, self.rate + min(dt / s.rate_time_constant_s, 1.0) * (rate - self.rate))
        self.last = e_gear.copy()
        tau = np.hypot(m["gear_aft"], m["gear_starboard"]) / self.speed
        turning = (np.abs(m["next_turn"]) > 1e-6) & (m["waypoint_distance"] < self.turn_advance_m)
        self.since_turn = np.where(turning, 0.0, self.since_turn + dt)
        measured = e_gear + tau * self.rate - e_ship
        same_leg = self.since_turn > tau
        gain = min(dt / s.offset_time_constant_s, 1.0)
        self.offset = np.where(same_leg, self.offset + gain * (measured - self.offset), self.offset)
        self.offset = np.where(first, e_gear - e_ship - s.gain * e_gear, self.offset)
        self.engaging = np.zeros_like(first)
        return e_ship + self.offset + s.gain * e_gear


__all__ = ["GearLine", "GearLineSpec"]
