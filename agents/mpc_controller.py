"""The NMPC track-keeper (mpc/) behind the controller interface (agents.base): one MPC per ship, batched act.

params (configs/agents/mpc*.yaml): ``config`` (an MPC config name in configs/mpc/ or a YAML path) and optional
``overrides`` (top-level MPC config keys merged over it). Each ship gets its own ``mpc.controller.ShipMpc``
(observer, plan, counters); the compiled prediction is shared. The observation is read by name through the
context's decode (the gear's position from the trawl positioning columns ``gear_aft``, ``gear_starboard``), the torque
meter from the instrument info; the env's ``task`` says whose track the cost keeps (the gear's or the ship's) and
which speed it pays (the trawl speed or the surge log), mpc.shooting; the commands go out as env actions (rudder,
rpm, thruster force vector), so the env's actuator limits and clip counting apply as to every controller.
``last_decision_s`` holds each ship's sample time (observer included); ``diagnostics()`` sums the ships'
counters (solves, failures, timeouts, fallbacks, errors, cold starts); ``predicted_paths()`` gives each ship's last plan
of midships and gear in earth coordinates (m), which agents.enjoy draws over the frames; ``record(ship)`` the ship's
per-sample record since its last reset (mpc.record.MpcRecord: ``as_arrays()``, ``to_csv``, ``plot``; params
``record: false`` keeps none).
"""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence

import numpy as np
from pydantic import Field

from ship.configbase import Frozen, parse_mapping


from .base import Controller, ControllerContext
from .gear_path import GearGuide, GearLineSpec, LegTracker, legs_of, to_earth, to_frame
from .guidance import wrap

if TYPE_CHECKING:
    from mpc.record import MpcRecord


PATH_KEYS = ("ship_north_m", "ship_east_m", "gear_north_m", "gear_east_m")  # MPCController.predicted_paths


class MPCParams(Frozen):
    """``config``: the MPC config (configs/mpc/); ``overrides``: its top-level keys merged over it; ``gear``: the
    gear's path (agents.gear_path) the ship keeps on the gear's task with the MPC config's ``gear.steering: line``;
    ``record``: keep each ship's per-sample record (mpc.record; it only observes: the actions are the same without)."""

    config: str = "mpc"
    overrides: dict[str, Any] = Field(default_factory=dict)
    gear: GearLineSpec = GearLineSpec()
    record: bool = True


def measurements(decoded: Mapping[str, np.ndarray], info: Mapping[str, np.ndarray], i: int, azimuth_prev: float | None,
                 along: float) -> tuple[dict, tuple[float, float]]:
    """Ship i's observer measurements (mpc.observer.MEASUREMENTS, SI, track frame) and anemometer reading."""
    psi = float(decoded["heading_error"][i])
    sa, sc = float(decoded["sog_along_track"][i]), float(decoded["sog_cross_track"][i])
    c, s = math.cos(psi), math.sin(psi)
    az = math.atan2(float(decoded["thruster_azimuth_sin"][i]), float(decoded["thruster_azimuth_cos"][i]))
    if azimuth_prev is not None:  # unwrapped: the prediction's azimuth never jumps by a turn
        az = azimuth_prev + math.remainder(az - azimuth_prev, 2 * math.pi)
    torque = info.get("shaft_torque_ratio")
    y = {"x": along, "y": float(decoded["cross_track"][i]), "psi": psi, "u": sa * c + sc * s, "v": -sa * s + sc * c,
         "r": float(decoded["yaw_rate"][i]), "u_water": float(decoded["speed_through_water"][i]), "n": float(decoded["rpm"][i]),
         "shaft_torque_ratio": float(torque[i]) if torque is not None else float(decoded["shaft_torque"][i]),
         "delta": float(decoded["rudder"][i]), "azimuth": az, "thrust": float(decoded["thruster_thrust"][i])}
    if "transverse_log" in decoded:  # the two-axis log's sway through the water, > 0 to starboard
        y["v_water"] = float(decoded["transverse_log"][i])
    if "gear_aft" in decoded:  # trawl positioning: the gear from the towing point, body axes
        y.update(gear_aft=float(decoded["gear_aft"][i]), gear_starboard=float(decoded["gear_starboard"][i]))
    wind = (float(decoded["apparent_wind_speed"][i]),
            math.atan2(float(decoded["apparent_wind_sin"][i]), float(decoded["apparent_wind_cos"][i])))
    return y, wind


class MPCController(Controller):
    """N ships, each with its own MPC (see the module docstring)."""

    def __init__(self, context: ControllerContext, params: Mapping[str, Any] | None = None, source: str = "<dict>") -> None:
        super().__init__(context, params, source)
        from mpc.config import load_mpc_config
        from mpc.controller import TaskLimits, build_for
        from mpc.prediction import prediction_vessel

        self.params = parse_mapping(MPCParams, dict(params or {}), source, "mpc controller params")
        self.config = load_mpc_config(self.params.config, **self.params.overrides)
        sc = context.scales
        task = context.env_config.task  # whose track is kept, which speed is paid (the env's, issue 17)
        self.limits = TaskLimits(speed=context.speed, corridor=context.corridor, dt=context.dt,
                                 rpm_low=sc["n_mid"] - sc["n_half"], rpm_high=sc["n_mid"] + sc["n_half"],
                                 gear=task.reference == "gear", trawl_speed=task.speed == "trawl")
        # the prediction model is the configured vessel (the default trawler) with the env's load-model options and
        # warp length, whatever variant the plant is; or, with prediction.vessel "env", the env's own model
        self.build = build_for(prediction_vessel(self.config.prediction, context.model), self.config, context.dt)
        trawl = context.model.trawl
        lever = -trawl.x_tow if trawl is not None and trawl.states else None
        waypoint_scale = context.scales["waypoint_scale"]
        self.guide = (GearGuide(self.params.gear, context.track, context.dt, context.speed, lever, waypoint_scale)
                      if self.limits.gear and self.config.gear.steering == "line" and lever is not None else None)
        self.legs = self.guide.legs if self.guide is not None else LegTracker(context.track, context.dt, waypoint_scale, lever)
        self.ships: list = []
        self._azimuth: list[Optional[float]] = []
        self._ended = np.zeros(0, dtype=bool)  # ships whose episodes have ended (end_episodes)

    def reset(self, n: int, seeds: Optional[Sequence[Optional[int]]] = None) -> None:
        from mpc.controller import ShipMpc

        self._check_reset(n, seeds)
        while len(self.ships) < n:
            self.ships.append(ShipMpc(self.build, self.config, self.limits, record=self.params.record))
        self.ships = self.ships[:n]
        for ship in self.ships:
            ship.reset()
        self._azimuth = [None] * n
        self._ended = np.zeros(n, dtype=bool)
        self.last_decision_s = np.zeros(n)
        if self.guide is not None:
            self.guide.reset(n)
        else:
            self.legs.reset(n)

    def _follow_legs(self, decoded: Mapping[str, np.ndarray]) -> None:
        """Follow each ship's active leg and along-track position (agents.gear_path.LegTracker, through the guide when
        there is one); a ship's MPC re-expresses its estimate and plan in the frame of a new leg."""
        old = self.legs.leg.copy()
        if self.guide is not None:
            self.guide.update(decoded)
        else:
            self.legs.update(decoded)
        for i in np.flatnonzero(self.legs.changed):
            self.ships[i].change_leg(legs_of(self.context.track, old[i]), self.legs.leg_pose(i))

    def _path_references(self, i: int, decoded: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Ship i's path at the plan's nodes, (K + 1, 3): (x, y) m and course rad in its leg's frame, where the ship
        would be at its present ground speed along the path; and its gear's leg at each node, (K + 1, 3): start (x, y)
        m and course rad in that frame (``_gear_legs``)."""
        st, grid = self.guide.last_state, self.build.grid
        leg = self.legs.leg_pose(i)
        turn = leg[2] - st.course[i]  # leg frame -> the path's frame
        sa, sc = float(decoded["sog_along_track"][i]), float(decoded["sog_cross_track"][i])
        speed = max(sa * math.cos(turn) - sc * math.sin(turn), 0.3 * self.context.speed)
        s = st.path_s[i] + speed * grid.node_times
        north, east, course = self.guide.paths[i].at(s)
        x, y = to_frame(north, east, leg)
        gn, ge, gc = legs_of(self.context.track, self._gear_legs(i, leg))
        gx, gy = to_frame(gn, ge, leg)
        return np.stack([x, y, wrap(course - leg[2])], axis=1), np.stack([gx, gy, wrap(gc - leg[2])], axis=1)

    def _gear_legs(self, i: int, leg: tuple[float, float, float]) -> np.ndarray:
        """The leg (index) ship i's gear is on at each of the plan's nodes, (K + 1,): the gear's active leg now, and
        (MPC config ``gear.corridor_leg: node``) at each later node the leg the env would give the gear where the
        last plan put it then (envs.track.advance: past a waypoint's perpendicular, the next leg). The corridor
        bounds each node's gear against that leg: against the present leg throughout, a plan that takes the gear
        round a corner pays the next leg's positions as corridor exits and holds the ship back from the turn."""
        legs = np.full(self.build.grid.intervals + 1, self.guide.last_state.gear_leg[i])
        plan = self.ships[i].planned_positions() if self.config.gear.corridor_leg == "node" else None
        if plan is not None and "gear_x" in plan and np.isfinite([plan["gear_x"], plan["gear_y"]]).all():
            north, east = to_earth(plan["gear_x"], plan["gear_y"], leg)
            legs = self.context.track.advance(legs, north, east)
        return legs

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        a = self._check_obs(obs)
        decoded = self.context.decode(a)
        self._follow_legs(decoded)
        ctx, m = self.context, self.context.model
        actions = np.zeros((self.n, ctx.act_dim), dtype=np.float32)
        sc = ctx.scales
        for i, ship in enumerate(self.ships):
            if self._ended[i]:  # its episode is over (end_episodes): no solve, no counts, a zero action
                self.last_decision_s[i] = 0.0
                continue
            started = time.perf_counter()
            y, wind = measurements(decoded, info, i, self._azimuth[i], float(self.legs.along[i]))
            self._azimuth[i] = y["azimuth"]
            if self.guide is not None:  # the ship's path for its gear (agents.gear_path), shifted by the feedback
                path, gear_leg = self._path_references(i, decoded)
                cmd = ship.step(y, wind, -float(self.guide.last_state.shift[i]), path=path, gear_leg=gear_leg)
            else:
                cmd = ship.step(y, wind)
            row = np.zeros(ctx.act_dim)
            row[0] = cmd["delta_cmd"] / m.limits.rudder_max
            row[1] = (cmd["n_cmd"] - sc["n_mid"]) / sc["n_half"]
            if ctx.has_thruster:
                fraction = cmd["thrust_cmd"] / sc["max_thrust"]
                row[2], row[3] = fraction * math.cos(cmd["azimuth_cmd"]), fraction * math.sin(cmd["azimuth_cmd"])
            actions[i] = np.clip(row, -1.0, 1.0)
            self.last_decision_s[i] = time.perf_counter() - started
        return actions

    def predicted_paths(self, north_m: Optional[np.ndarray] = None,
                        east_m: Optional[np.ndarray] = None) -> dict[str, np.ndarray]:
        """Every ship's last plan in earth coordinates, per-ship arrays (n, K + 1) over the plan's K + 1 nodes (the
        first now, then at the MPC grid's node times): ``ship_north_m``, ``ship_east_m`` (midships) and ``gear_north_m``,
        ``gear_east_m`` (the gear; NaN when the prediction tows none), and ``time_s`` (K + 1,), each node's time from
        now; a ship without a plan yet (before its first ``act``) has NaN rows.

        The plan is the MPC's own: its estimate, in the track frame of the leg it follows. Its along-track position
        there is its reckoning (exact only within ``waypoint_distance_scale_m`` of a waypoint, where the observation
        gives it; before that dead reckoning from where the episode started), so a caller that knows where the ships
        are, the renderer (agents.enjoy), passes their midships ``north_m``, ``east_m`` ((n,), m): each plan is then slid
        along its leg to start abeam of that position (nothing else changes: the cross-track is the MPC's)."""
        grid = self.build.grid
        nodes = grid.intervals + 1
        out = {key: np.full((self.n, nodes), np.nan) for key in PATH_KEYS}
        for i, ship in enumerate(self.ships):
            plan = ship.planned_positions()
            if plan is None:
                continue
            leg = self.legs.leg_pose(i)
            slide = 0.0
            if north_m is not None and east_m is not None:
                along, _ = to_frame(north_m[i], east_m[i], leg)
                slide = float(along - plan["x"][0])
            out["ship_north_m"][i], out["ship_east_m"][i] = to_earth(plan["x"] + slide, plan["y"], leg)
            if "gear_x" in plan:
                out["gear_north_m"][i], out["gear_east_m"][i] = to_earth(plan["gear_x"] + slide, plan["gear_y"], leg)
        out["time_s"] = grid.node_times.copy()
        return out

    def record(self, ship: int = 0) -> "MpcRecord":
        """Ship ``ship``'s per-sample record since the last ``reset`` (an mpc.record.MpcRecord, live: it grows with
        each ``act``): ``.as_arrays()`` gives one row per sample (solver path, status, iterations, cost, KKT residual,
        slacks, the predicted torque, load and power over the horizon, times; keys and units in mpc.record),
        ``.to_csv(path)``, ``.plot(path)``. The plans' paths in earth coordinates: ``predicted_paths``."""
        if not 0 <= ship < len(self.ships):
            raise IndexError(f"ship {ship}: the controller has {len(self.ships)} ships (reset(n) sets them)")
        rec = self.ships[ship].record
        if rec is None:
            raise RuntimeError("this MPC keeps no record (params record: false)")
        return rec

    def end_episodes(self, ended: np.ndarray) -> None:
        """Stop the MPC of the ships whose episodes have ended (Controller.end_episodes): a ship the vector env has
        reset under it would otherwise plan on from a jump its plan cannot explain: failed QPs and recoveries the
        diagnostics counted on ships the runner no longer scored (docs/benchmark.md, "The MPC's far horizon")."""
        ended = np.asarray(ended, dtype=bool)
        if ended.shape != (self.n,):
            raise ValueError(f"{self.name}.end_episodes: expected a bool mask of shape ({self.n},), got {ended.shape}")
        self._ended = self._ended | ended

    def diagnostics(self) -> dict[str, float]:
        total: dict[str, float] = {}
        for ship in self.ships:
            for key, value in ship.diagnostics().items():
                total[key] = total.get(key, 0.0) + float(value)
        return total
