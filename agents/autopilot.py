"""The autopilot a trawler has today: LOS guidance (agents.guidance) plus three loops, batched over ships.

What it steers for (the env's ``task``): with the gear as the task's reference (the default), the line of
agents.gear_line (the skipper's rule: the ship steers the line offset up-current by where its gear is heading, so
that the gear, a warp length behind, trawls the track). It steers midships, not the towing point: the towing point,
39 m aft, swings the other way as the bow turns, which closes the loop through the yaw and makes it ring. With the
ship as the reference, the ship's cross-track error. The speed loop holds the trawl speed (the gear through the
water; task.speed log: the surge log).

Control, from the guidance's desired heading (rad, relative to the track course) and the decoded observation:

* heading on the rudder (PID, control.md section 2): delta_c = -(K_p psi~ + K_d r + K_i int psi~), psi~ the wrapped
  heading error, the derivative on the measured yaw rate; the integral is held while the rudder is saturated
  in the direction it would push (anti-windup). The trawl's warp pulls the heading back towards its own
  direction like a spring, so the integral is what holds a steady crab.
* the trawl speed on the rpm (PI about the trawling rpm) with a torque guard on the engine's load: the
  propeller torque goes about as n^2 at a given inflow, so the rpm that would bring the engine's load L (the
  propeller's q plus the thruster's PTO share L - q) to the limit L_lim is n sqrt((L_lim - (L - q)) / q); the
  rpm command never exceeds it, and the speed integral is held while the guard binds. The guard reads the
  torque meter and the engine load (info ``shaft_torque_ratio``, ``engine_load_ratio``).
* thrust ahead on the speed deficit (``thruster.ahead_gain_per_m_s``): while the guard holds the rpm and the
  trawl speed is short, the thruster pushes ahead in proportion to the deficit, as every other controller may;
  its power comes from the same engine (the PTO), so the guard takes it back off the propeller.
* the bow azimuth thruster takes the lateral demand the rudder can't meet: a PD on the cross-track error and
  its rate (the ground velocity across the track) engaged beyond a deadband (ramped in over ``ramp_m``), plus
  the yaw demand beyond the rudder's limit (the PID's unsaturated output minus the saturated one), as a
  sideways force at the bow (a force to starboard at the bow turns the bow to starboard, as positive rudder).
  The force vector is emitted as the env's (ahead, starboard) thruster action.

Engaging is bumpless (as a ship's autopilot is switched in while trawling): on the first act of an episode the
heading and speed integrals are set so that the loops ask for the rudder angle and rpm the ship already has (within
the integrals' bounds), and the guidance's crab filter starts from the measured drift. From a settled start (envs
config ``initial.settled``) the autopilot then holds the balance it finds instead of first undoing it.

Everything is an env action, so the rate limits, the thruster's slew and lag and the clip counting of
envs.actions apply to the autopilot as to every other controller. Params: configs/agents/autopilot*.yaml.
"""
from __future__ import annotations

import math
from typing import Annotated, Any, Mapping, Optional, Sequence

import numpy as np
from pydantic import Field

from ship import units
from envs.config import Number, NonNegative, Positive
from ship.configbase import ConfigError, Frozen, parse_mapping

from .base import Controller, ControllerContext
from .gear_path import GearGuide, GearLineSpec
from .guidance import LOSGuidance, LOSSpec, wrap



class HeadingSpec(Frozen):
    """Rudder PID: kp (rad rudder per rad heading error), ki (per s), kd (s: rad rudder per rad/s yaw rate); the
    rudder the autopilot uses, deg (at most the vessel's maximum); the integral's bound, deg of rudder."""

    kp: NonNegative = 2.0
    ki: NonNegative = 0.05
    kd: NonNegative = 20.0
    rudder_limit_deg: Positive = 35.0
    integral_limit_deg: Positive = 20.0


class SpeedSpec(Frozen):
    """rpm for speed through the water: PI gains (rpm per m/s of speed error; rpm per m of integrated error), the
    rpm it works about (default the vessel's trawling rpm) and the torque guard's limit (Q / Q_rated).
    enabled false holds the trawling rpm."""

    enabled: bool = True
    kp_rpm_per_m_s: NonNegative = 10.0
    ki_rpm_per_m: NonNegative = 0.2
    base_rpm: Optional[Positive] = None
    torque_limit: Annotated[Number, Field(gt=0, le=1.5)] = 0.95
    integral_limit_rpm: Positive = 12.0


class ThrusterSpec(Frozen):
    """Thruster on the lateral demand: force fraction of T_max per m of cross-track error and per m/s of its rate,
    engaged beyond deadband_m and ramped in over ramp_m; yaw_gain: force fraction per unit of rudder demand beyond the
    limit (as a fraction of the limit); max_fraction: the largest force it asks for."""

    enabled: bool = True
    lateral_gain_per_m: NonNegative = 0.02
    rate_gain_per_m_s: NonNegative = 0.5
    deadband_m: NonNegative = 3.0
    ramp_m: Positive = 5.0
    yaw_gain: NonNegative = 1.0
    ahead_gain_per_m_s: NonNegative = 0.0  # force fraction ahead per m/s of trawl-speed deficit while the guard binds
    max_fraction: Annotated[Number, Field(gt=0, le=1)] = 1.0


class AutopilotParams(Frozen):
    guidance: LOSSpec = LOSSpec()
    heading: HeadingSpec = HeadingSpec()
    speed: SpeedSpec = SpeedSpec()
    thruster: ThrusterSpec = ThrusterSpec()
    gear: GearLineSpec = GearLineSpec()


class Autopilot(Controller):
    """LOS guidance, rudder PID, rpm PI with torque guard and thruster allocation (module docstring)."""

    def __init__(self, context: ControllerContext, params: Mapping[str, Any] | None = None, source: str = "<dict>") -> None:
        super().__init__(context, params, source)
        p = parse_mapping(AutopilotParams, dict(params or {}), f"{source}: params", "autopilot params")
        model = context.model
        limit = math.radians(p.heading.rudder_limit_deg)
        if limit > model.limits.rudder_max * (1 + 1e-9):
            raise ConfigError(f"{source}: key 'params.heading.rudder_limit_deg': {p.heading.rudder_limit_deg} deg is beyond "
                              f"the vessel's rudder maximum {math.degrees(model.limits.rudder_max):g} deg")
        if p.thruster.enabled and not context.has_thruster:
            raise ConfigError(f"{source}: key 'params.thruster.enabled': the environment's actions have no thruster "
                              f"(actions {list(context.action_names)}); set it false")
        self.p = p
        self.rudder_limit = limit
        self.guidance = LOSGuidance(p.guidance, model.lpp, context.dt)
        self.gear_guide = GearGuide(p.gear, context.track, context.dt, context.speed, -model.trawl.x_tow,
                                    context.scales["waypoint_scale"]) if model.trawl is not None and model.trawl.states else None
        self.base_n = units.rpm_to_rps(p.speed.base_rpm if p.speed.base_rpm is not None else model.cfg.approach.rpm)
        task = context.env_config.task
        self.follow_gear = task.reference == "gear" and self.gear_guide is not None
        self.speed_name = "trawl_speed" if task.speed == "trawl" else "speed_through_water"
        self.heading_int = np.zeros(0)
        self.speed_int = np.zeros(0)
        self.last_references: dict[str, np.ndarray] = {}  # the guidance's output of the last act (for plots)

    def reset(self, n: int, seeds: Optional[Sequence[Optional[int]]] = None) -> None:
        self._check_reset(n, seeds)
        self.guidance.reset(self.n)
        self.heading_int = np.zeros(self.n)
        self.speed_int = np.zeros(self.n)
        if self.gear_guide is not None:
            self.gear_guide.reset(self.n)
        self.engaging = np.ones(self.n, dtype=bool)  # the next act is the episode's first: engage bumplessly

    def reset_ships(self, ships: np.ndarray) -> None:
        ships = self._check_ships(ships)
        self.guidance.reset_ships(ships)
        self.heading_int[ships], self.speed_int[ships] = 0.0, 0.0
        if self.gear_guide is not None:
            self.gear_guide.reset_ships(ships)
        self.engaging[ships] = True

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        ctx = self.context
        m = ctx.decode(self._check_obs(obs))
        if self.follow_gear:
            m = self._on_gear_path(m)
        ref = self.guidance.references(m)
        self.last_references = ref
        if self.engaging.any():
            self._engage(m, ref, self.engaging)
            self.engaging = np.zeros(self.n, dtype=bool)
        rudder, demand = self._rudder(m, ref)
        actions = np.zeros((self.n, ctx.act_dim))
        actions[:, ctx.action_names.index("rudder")] = rudder / ctx.scales["rudder_max"]
        rpm, short = self._rpm(m, info)
        actions[:, ctx.action_names.index("rpm")] = (rpm - ctx.scales["n_mid"]) / ctx.scales["n_half"]
        if ctx.has_thruster and self.p.thruster.enabled:
            actions[:, ctx.action_names.index("thrust_starboard")] = self._lateral_force(m, ref, demand - rudder)
            actions[:, ctx.action_names.index("thrust_ahead")] = np.minimum(self.p.thruster.ahead_gain_per_m_s * short,
                                                                              self.p.thruster.max_fraction)
        return np.clip(actions, -1.0, 1.0).astype(np.float32)

    def _on_gear_path(self, m: dict) -> dict:
        """The observation as the guidance sees it on the gear's path (agents.gear_path): the steering error as its
        cross-track, the heading and the ground velocity in the frame of the path's course ``preview_m`` ahead, and no
        waypoint of its own (the path has the turns in it)."""
        st = self.gear_guide.update(m)
        turn = self.context.track.column["course"][self.gear_guide.legs.leg] - st.preview_course  # leg frame -> path frame
        c, s = np.cos(turn), np.sin(turn)
        sa, sc = m["sog_along_track"], m["sog_cross_track"]
        return dict(m, cross_track=st.steering_error, heading_error=wrap(m["heading_error"] + turn),
                    sog_along_track=sa * c - sc * s, sog_cross_track=sa * s + sc * c,
                    next_turn=np.zeros(self.n), waypoint_distance=np.full(self.n, 1e9))

    # ------------------------------------------------------------------ the loops
    def _engage(self, m: dict, ref: dict, ships: np.ndarray) -> None:
        """Set the integrals of ``ships`` (bool mask) so the loops' first demands are the present rudder and rpm."""
        h, s = self.p.heading, self.p.speed
        error = wrap(m["heading_error"] - ref["heading"])
        if h.ki > 0:  # -(kp e + kd r + ki I) = delta
            bound = math.radians(h.integral_limit_deg) / h.ki
            held = np.clip(-(m["rudder"] + h.kp * error + h.kd * m["yaw_rate"]) / h.ki, -bound, bound)
            self.heading_int = np.where(ships, held, self.heading_int)
        if s.enabled and s.ki_rpm_per_m > 0:  # base + kp err + ki I = n (rpm)
            bound = s.integral_limit_rpm / s.ki_rpm_per_m
            err = self.context.speed - m[self.speed_name]
            held = (units.rps_to_rpm(m["rpm"] - self.base_n) - s.kp_rpm_per_m_s * err) / s.ki_rpm_per_m
            self.speed_int = np.where(ships, np.clip(held, -bound, bound), self.speed_int)

    def _rudder(self, m: dict, ref: dict) -> tuple[np.ndarray, np.ndarray]:
        """Saturated rudder command and the PID's unsaturated demand (rad)."""
        h, dt = self.p.heading, self.context.dt
        error = wrap(m["heading_error"] - ref["heading"])
        demand = -(h.kp * error + h.kd * m["yaw_rate"] + h.ki * self.heading_int)
        rudder = np.clip(demand, -self.rudder_limit, self.rudder_limit)
        # anti-windup: integrate unless saturated and the error pushes further into the saturation
        pushing = (np.abs(demand) > self.rudder_limit) & (np.sign(-error) == np.sign(demand))
        bound = math.radians(h.integral_limit_deg) / max(h.ki, 1e-12)
        self.heading_int = np.where(pushing, self.heading_int, np.clip(self.heading_int + dt * error, -bound, bound))
        return rudder, demand

    def _rpm(self, m: dict, info: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """rpm command (rev/s): PI on the trawl speed (or the log), capped by the torque guard on the engine's load; and
        the speed deficit (m/s, >= 0) while the guard binds (0 elsewhere), which the thruster may push ahead on."""
        s, ctx = self.p.speed, self.context
        if not s.enabled:
            return np.full(self.n, self.base_n), np.zeros(self.n)
        error = ctx.speed - m[self.speed_name]
        pi = self.base_n + units.rpm_to_rps(s.kp_rpm_per_m_s * error + s.ki_rpm_per_m * self.speed_int)
        q = np.maximum(np.asarray(info["shaft_torque_ratio"], dtype=np.float64), 1e-3)
        pto = np.maximum(np.asarray(info["engine_load_ratio"], dtype=np.float64) - q, 0.0)
        guard = m["rpm"] * np.sqrt(np.maximum(s.torque_limit - pto, 1e-3) / q)
        command = np.minimum(pi, guard)
        held = (pi > guard) & (error > 0)
        bound = s.integral_limit_rpm / max(s.ki_rpm_per_m, 1e-12)
        self.speed_int = np.where(held, self.speed_int, np.clip(self.speed_int + ctx.dt * error, -bound, bound))
        return command, np.where(held, error, 0.0)

    def _lateral_force(self, m: dict, ref: dict, excess: np.ndarray) -> np.ndarray:
        """Thruster force to starboard as a fraction of T_max: lateral PD beyond the deadband plus the yaw excess."""
        t = self.p.thruster
        e, rate = ref["cross_track"], m["sog_cross_track"]
        engage = np.clip((np.abs(e) - t.deadband_m) / t.ramp_m, 0.0, 1.0)
        lateral = -engage * (t.lateral_gain_per_m * e + t.rate_gain_per_m_s * rate)
        yaw = t.yaw_gain * excess / self.rudder_limit
        return np.clip(lateral + yaw, -t.max_fraction, t.max_fraction)
