"""The batched track-keeping task: N trawlers stepped together, one array operation per quantity.

This is the one implementation of the task (DESIGN principle 2): ``TrackKeepingEnv`` is this batch with
N = 1, ``TrackKeepingVectorEnv`` is it with N ships and autoreset, the SB3 adapter sits on the vector env.
A step validates and maps the actions (envs.actions), advances the plant one control interval
(ship.simulator, compiled), and evaluates the step kernel (envs.kernel, compiled: the instruments of
envs.signals, the track frame of envs.track, the observation of envs.observations and the reward terms of
envs.rewards); then it moves the weather on (envs.weather). Python loops run only over the ships being
reset (drawing their episode from their own generators), never over ships in a step.

Cost: ``info["cost"]`` = ship.overload.step_cost, the seconds within the step the shaft torque was above
its rating (integrated by the plant in its ``overload_time`` state); an episode's summed cost is the time it
spent overloaded. It is never part of the reward.

Start: settled in the episode's mean weather (config ``initial.settled``, ship.trim: crabbed, rudder and rpm
of the balance, gear streamed) or, with it false, straight ahead with the weather switched on (envs/README).

Episode end: terminated when the ship leaves the corridor (|cross-track| > w = corridor_half_width_lpp x Lpp,
or more than w back past the first waypoint) or passes the last waypoint; truncated at the time limit:
``max_episode_steps`` if given, else ``time_limit_s`` if the config sets it, else per episode the time of the
schedule to the last waypoint (envs.schedule: the line held at the slowest acceptable speed, (1 -
``speed_margin``) x the trawling speed, through the water in the episode's current), so a head current
lengthens the episode instead of timing it out. The observed along-track error is the ship's position
against that schedule (>= 0: on time).
``max_episode_steps`` (attribute) is the longest episode the config allows (spec.max_episode_steps).

Success (``info["is_success"]``, True only on the last step of an episode, the gymnasium/SB3 convention): the
ship never left the corridor, ends within ``success_cross_track_m`` of the line, and is on time (it passed
the last waypoint, or it is not behind the schedule).

Nonsense is refused where it is built (DESIGN principle 6): a turn the gear cannot follow (envs.turns: the haul
turn's half circle or a waypoint's corner, by one rule), a track segment shorter than the distance the
ship covers in one control interval at trawling speed, a start spread reaching outside the corridor, a
current the ship cannot hold the line against, stepping before ``reset()``. Pickling and deep copies drop
the compiled plant and rebuild it on load (``plant_for``), so a copy steps exactly like its original.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from ship import units
from ship.model import ENV_IDX, IDX, STATE, ModelOptions, ShipModel, load_model
from ship.overload import step_cost
from ship.scenario import options_for
from ship.simulator import Simulator
from ship.thruster_trim import settle_with_thruster
from ship.trim import settle

from . import observations, rewards
from .actions import ActionMap
from .config import ConfigError, EnvConfig, HaulTurnTrack, StraightTrack
from .kernel import C_FIELDS, GEAR_SEGMENT_FIELDS, OUT_FIELDS, OUT_IDX, X_FIELDS, X_IDX, StepKernel, span
from .schedule import MAX_CURRENT_OVER_SPEED, Schedule, longest_time, steps_for
from .signals import SIGNALS
from .track import SEGMENT_FIELDS, Track
from .turns import check_turns
from .weather import EpisodeWeather


@dataclass(frozen=True)
class Plant:
    """A vessel model with its compiled stepper and step kernel (shared by every env of that model)."""

    model: ShipModel
    sim: Simulator
    kernel: StepKernel


@lru_cache(maxsize=8)
def plant_for(vessel: str, options: ModelOptions) -> Plant:
    """The plant of a vessel and load-model choice, built (and compiled) once per process."""
    model = load_model(vessel, options)
    return Plant(model, Simulator(model), StepKernel(model))


@dataclass
class StepResult:
    """One batched step (arrays over ships)."""

    obs: np.ndarray  # (N, n_obs) float32
    reward: np.ndarray  # (N,) float64
    terminated: np.ndarray  # (N,) bool
    truncated: np.ndarray  # (N,) bool
    info: dict[str, Any]  # arrays (N,), and "rewards": {term: (N,)}


_PREV, _NEW = span(X_IDX, tuple(f"prev_{n}" for n in STATE)), span(X_IDX, STATE)
_SEG, _GEAR_SEG = span(X_IDX, SEGMENT_FIELDS), span(X_IDX, GEAR_SEGMENT_FIELDS)
_OBS = span(OUT_IDX, tuple(f"obs_{n}" for n in observations.NAMES))
_TERMS = span(OUT_IDX, tuple(f"reward_{t}" for t in rewards.TERMS))
_SIG = {n: OUT_IDX[n] for n in SIGNALS}


class TrackKeepingCore:
    """N ships on the track of one config; ``reset(ships)`` and ``step(actions)`` act on arrays of ships.

    Per-ship arrays: ``state`` (N, len(STATE)), ``out`` (N, len(OUT_FIELDS): the last step kernel output,
    OUT_FIELDS), ``obs``, ``segment``, ``steps``, ``along`` (m), ``along0`` (m, at the episode start),
    ``clipped_total``; the weather in ``weather.env``; each ship's generator in ``rngs``.
    """

    def __init__(self, config: EnvConfig, n_ships: int, max_episode_steps: int | None = None) -> None:
        if isinstance(n_ships, bool) or not isinstance(n_ships, (int, np.integer)) or n_ships < 1:
            raise ValueError(f"n_ships must be a positive integer, got {n_ships!r}")
        if max_episode_steps is not None and (isinstance(max_episode_steps, bool)
                                              or not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps must be a positive integer or None, got {max_episode_steps!r}")
        self.config = config
        self.n = int(n_ships)
        scenarios = config.scenario_configs()
        self.vessel, self.options = config.vessel_source(), options_for(scenarios[0])
        self._attach_plant()
        m = self.model
        self.dt = self.sim.control_interval_s
        self.track = Track.from_spec(config.track)
        self.speed = units.knots_to_ms(config.speed_kn if config.speed_kn is not None else m.cfg.approach.speed_kn)
        self.initial_n = units.rpm_to_rps(m.cfg.approach.rpm)
        self.corridor = config.corridor_half_width_lpp * m.lpp
        self.weather = EpisodeWeather(scenarios, m, config.weather, self.n, self.dt)
        relative = m.options.current == "relative_velocity"
        current = max(w.current_speed for w in self.weather.means)
        self._check_task(current, relative, (1.0 - config.speed_margin) * self.speed)
        self.gear_reference = config.task.reference == "gear"
        if self.gear_reference and (m.trawl is None or "gear_x" not in m.trawl.states):
            trawl = "no trawl" if m.trawl is None else f"the '{m.cfg.trawl.model if m.options.trawl_model is None else m.options.trawl_model}' trawl, which does not move its gear"
            raise ConfigError(f"key 'task.reference': 'gear' needs a trawl whose gear moves (towed_gear or taut); the "
                              f"vessel '{m.cfg.name}' has {trawl}: set task.reference: ship")
        self.actions = ActionMap(m, config.actions)
        lengths, courses = self.track.column["length"], self.track.column["course"]
        self.slowest = (1.0 - config.speed_margin) * self.speed  # m/s through the water: time limit and "on time"
        self.schedule = Schedule(lengths, courses, self.slowest, relative, self.n)  # the slowest acceptable schedule
        if max_episode_steps is not None:
            self.fixed_steps: int | None = int(max_episode_steps)
        elif config.time_limit_s is not None:
            self.fixed_steps = int(steps_for(config.time_limit_s, self.dt))
        else:
            self.fixed_steps = None
        longest = longest_time(self.track.total_length, self.slowest, current, relative)
        self.max_episode_steps = self.fixed_steps or int(steps_for(longest, self.dt))
        self.max_steps = np.full(self.n, self.max_episode_steps, dtype=np.int64)  # this episode's limit, per ship
        along_scale = config.observation.along_track_scale_m
        constants = {"speed": self.speed, "corridor": self.corridor,
                     "along_scale": along_scale if along_scale is not None else self.track.total_length,
                     "waypoint_scale": config.observation.waypoint_distance_scale_m,
                     "rudder_max": m.limits.rudder_max, "n_mid": self.actions.n_mid, "n_half": self.actions.n_half,
                     "max_thrust": m.max_thrust if m.max_thrust > 0 else 1.0, "clip": config.observation.clip,
                     "warp": m.trawl.warp_length if m.trawl is not None else 1.0,
                     "gear_reference": float(self.gear_reference), "trawl_speed_task": float(config.task.speed == "trawl")}
        constants.update(rewards.constants(config.reward, self.speed, self.corridor, self.dt, m.limits.rudder_rate,
                                           m.limits.n_rate, config.success_cross_track_m))
        self.scales = {name: float(constants[name]) for name in observations.SCALES}
        self.constants = np.tile([constants[name] for name in C_FIELDS], (self.n, 1))
        self.n_obs = len(observations.FIELDS)
        self.rngs: list[np.random.Generator | None] = [None] * self.n
        self.state = np.zeros((self.n, len(STATE)))
        self.out = np.zeros((self.n, len(OUT_FIELDS)))
        self.obs = np.zeros((self.n, self.n_obs), dtype=np.float32)
        self.segment = np.zeros(self.n, dtype=np.intp)  # the ship's leg
        self.gear_segment = np.zeros(self.n, dtype=np.intp)  # the gear's leg
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.along = np.zeros(self.n)
        self.along0 = np.zeros(self.n)
        self.along_ref = np.zeros(self.n)  # the schedule in the episode's current (time limit, "on time"), m
        self.along_plan = np.zeros(self.n)  # the planned schedule, without the current (the observation's), m
        self.clipped_total = np.zeros(self.n, dtype=np.int64)
        self.started = np.zeros(self.n, dtype=bool)

    def _attach_plant(self) -> None:
        plant = plant_for(self.vessel, self.options)
        self.model, self.sim, self.kernel = plant.model, plant.sim, plant.kernel

    def _check_task(self, current: float, relative: bool, slowest: float) -> None:
        """ConfigError for a task that cannot be sailed: a turn the gear cannot follow (envs.turns), a segment shorter
        than one interval's run, a start spread reaching outside the corridor, a current the ship cannot hold the line
        against."""
        cfg, lengths = self.config, self.track.column["length"]
        check_turns(cfg.track, self.model.trawl)  # a haul turn or a waypoint's corner the gear cannot follow
        shortest, k = float(lengths.min()), int(np.argmin(lengths))
        run = self.speed * self.dt
        if shortest < run:
            key = {StraightTrack: "track.length_m", HaulTurnTrack: "track.spacing_m"}.get(type(cfg.track), "track.points_m")
            raise ConfigError(f"key '{key}': track segment {k} is {shortest:.3g} m long, shorter than the {run:.2f} m the ship "
                              f"runs in one control interval at the trawling speed: the track cannot be followed")
        if cfg.initial.cross_track_m >= self.corridor:
            raise ConfigError(f"key 'initial.cross_track_m': a start up to {cfg.initial.cross_track_m:g} m off the track is "
                              f"outside the corridor (half-width {self.corridor:.1f} m = corridor_half_width_lpp "
                              f"{cfg.corridor_half_width_lpp:g} x Lpp {self.model.lpp:g} m): episodes would end at once")
        if relative and current >= MAX_CURRENT_OVER_SPEED * slowest:
            raise ConfigError(f"key 'weather.scenarios': a {current:.2f} m/s current reaches {MAX_CURRENT_OVER_SPEED:g} x the "
                              f"slowest acceptable speed {slowest:.2f} m/s ((1 - speed_margin) x speed_kn): the line cannot "
                              "be held against it")

    def __getstate__(self) -> dict[str, Any]:
        """Everything but the compiled plant (ctypes handles), which ``__setstate__`` rebuilds."""
        state = self.__dict__.copy()
        for key in ("model", "sim", "kernel"):
            state.pop(key)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._attach_plant()

    def signal(self, name: str, ships=slice(None)) -> np.ndarray:
        """An instrument signal (envs.signals.SIGNALS) of the ships after the last step or reset."""
        return self.out[ships, _SIG[name]]

    # ------------------------------------------------------------------ seeding and reset
    def seed(self, ship: int, seed: int | None) -> None:
        """Give ship ``ship`` a new generator from ``seed`` (None: fresh entropy)."""
        self.rngs[ship], _ = seeding.np_random(seed)

    def reset(self, ships: np.ndarray, fixed: list[dict | None] | None = None,
              mirror: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Start a new episode for the ships (indices (M,)); returns their reset info. Observations in ``self.obs``.

        ``fixed``: per ship a fixed-weather mapping or None (envs.weather.FIXED_KEYS), or None for all.
        ``mirror``: per ship whether its drawn start offset and heading offset are negated (the start mirrored
        about the track; the draws and everything else as without), or None for none."""
        ships = np.asarray(ships, dtype=np.intp).reshape(-1)
        m = ships.size
        if m == 0:
            return {}
        if fixed is not None:
            if len(fixed) != m:
                raise ValueError(f"reset option 'weather': expected one mapping (or None) per ship ({m}), got {len(fixed)}")
            for f in fixed:
                self.weather.check_fixed(f)
        sign = np.ones(m)
        if mirror is not None:
            mirror = np.asarray(mirror, dtype=bool).reshape(-1)
            if mirror.size != m:
                raise ValueError(f"reset option 'mirror_start': expected one bool per ship ({m}), got {mirror.size}")
            sign[mirror] = -1.0
        cross0, dpsi = np.empty(m), np.empty(m)
        spread = self.config.initial
        for j, i in enumerate(ships):  # per-episode draws from each ship's own generator, in a fixed order
            if self.rngs[i] is None:
                self.seed(int(i), None)
            rng = self.rngs[i]
            self.weather.reset(int(i), rng, None if fixed is None else fixed[j])
            cross0[j] = rng.uniform(-spread.cross_track_m, spread.cross_track_m)
            dpsi[j] = math.radians(rng.uniform(-spread.heading_deg, spread.heading_deg))
        cross0, dpsi = sign * cross0, sign * dpsi
        x0, y0, chi0 = self.track.pose_at_start()
        env = self.weather.env[ships]
        self.schedule.set(ships, env[:, ENV_IDX["current_north"]], env[:, ENV_IDX["current_east"]])
        if self.fixed_steps is None:
            self.max_steps[ships] = steps_for(self.schedule.end_time(ships), self.dt)
        state, settled, method = self._initial_state(ships, chi0 + dpsi, env)
        # the task point (the ship's midships, or its gear) goes to the drawn offset abeam of the first waypoint;
        # the whole tow moves with it (the dynamics do not depend on where the tow is)
        point = ("gear_x", "gear_y") if self.gear_reference else ("x", "y")
        dn = x0 - cross0 * math.sin(chi0) - state[:, IDX[point[0]]]
        de = y0 + cross0 * math.cos(chi0) - state[:, IDX[point[1]]]
        for a, b in (("x", "y"), ("gear_x", "gear_y")):
            state[:, IDX[a]] += dn
            state[:, IDX[b]] += de
        first = np.zeros(m, dtype=np.intp)
        segment = self.track.advance(first, state[:, IDX["x"]], state[:, IDX["y"]])
        gear_segment = self.track.advance(first, state[:, IDX["gear_x"]], state[:, IDX["gear_y"]])
        task_segment = gear_segment if self.gear_reference else segment
        task_xy = (state[:, IDX[point[0]]], state[:, IDX[point[1]]])
        along = self.track.frame(task_segment, *task_xy)["along"]
        out = self._kernel(state, state, segment, gear_segment, along, along, env, self.constants[:m])
        self.obs = self.obs.copy()  # copy on write: the last observations were handed out
        self.state[ships], self.out[ships], self.obs[ships] = state, out, out[:, _OBS]
        self.segment[ships], self.gear_segment[ships] = segment, gear_segment
        self.steps[ships], self.clipped_total[ships] = 0, 0
        self.along[ships] = self.along0[ships] = self.along_ref[ships] = self.along_plan[ships] = along
        self.started[ships] = True
        return dict(self._reset_info(ships), settled=settled, settle_method=method)

    def _initial_state(self, ships: np.ndarray, heading: np.ndarray, env: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ships' states at the origin (config ``initial``), whether each is settled in its weather (N,) bool, and
        how (N,) int: the index into ship.trim.SETTLE_METHODS ("none", "newton", "drift_scan") of the solve that
        settled it (reset info ``settle_method``).

        Settled: the trim (ship.trim) in the episode's mean weather on the course ``heading`` (rad, the track's plus
        the drawn offset), so the gusts start from their mean. Otherwise, and for a ship whose trim finds no balance
        (none of 20,000 random BF 9 draws of the default task since the drift-scan fallback; some of the heavier-gear
        variant's BF 9 draws, which need more than the torque limit; reset info ``settled`` False), on ``heading``
        straight ahead. With the thruster in the actions, a ship whose rudder alone cannot hold the balance (the MMG
        rudder's BF 9 quartering and crossed seas) starts in the thruster-assisted balance (ship.thruster_trim)."""
        if not self.config.initial.settled:
            return (self.model.initial_state(self.speed, self.initial_n, heading, ships.size, env), np.zeros(ships.size, bool),
                    np.zeros(ships.size, np.int64))
        means = np.array([self.weather.draws[i].weather.environment(1)[0] for i in ships])
        solve = settle_with_thruster if self.actions.use_thruster else settle
        trim = solve(self.model, heading, self.speed, means, self.actions.rpm_bounds, self.config.initial.settled_torque_ratio)
        state, unsettled = trim.state, ~trim.settled
        if unsettled.any():
            state[unsettled] = self.model.initial_state(self.speed, self.initial_n, heading[unsettled],
                                                        int(unsettled.sum()), env[unsettled])
        return state, trim.settled, np.asarray(trim.method, dtype=np.int64)

    def _reset_info(self, ships: np.ndarray) -> dict[str, np.ndarray]:
        """The episode's draw; its keys are disjoint from the step info's (the vector env puts both in one dict)."""
        draws = [self.weather.draws[i] for i in ships]
        return {
            "scenario": self.weather.scenario[ships].copy(),
            "beaufort": self.weather.beaufort[self.weather.scenario[ships]],
            "wind_from_deg": np.degrees([d.weather.wind_from for d in draws]),
            "wave_from_deg": np.degrees([d.weather.wave_from for d in draws]),
            "current_from_deg": np.degrees([d.weather.current_from for d in draws]),
            "time_limit_s": self.max_steps[ships] * self.dt,
        }

    def _kernel(self, previous, state, segment, gear_segment, along_prev, along_plan, env, constants) -> np.ndarray:
        """The step kernel's output for ships on their legs (``segment`` the ship's, ``gear_segment`` the gear's), with
        the task point's along-track position before the step and the planned schedule's (m)."""
        X = np.zeros((state.shape[0], len(X_FIELDS)))
        X[:, _PREV], X[:, _NEW] = previous, state
        X[:, _SEG], X[:, _GEAR_SEG] = self.track.table[segment], self.track.table[gear_segment]
        X[:, X_IDX["along_prev"]], X[:, X_IDX["along_plan"]] = along_prev, along_plan
        return self.kernel(X, constants, env)

    # ------------------------------------------------------------------ step
    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every ship one control interval with ``actions`` (N, action dim) in [-1, 1]."""
        if not self.started.all():
            raise RuntimeError(f"step() before reset(): ships {np.flatnonzero(~self.started)[:8].tolist()} have no episode; "
                               "call reset() first")
        a = self.actions.check(actions)
        if a.shape[0] != self.n:
            raise ValueError(f"actions must have one row per ship ({self.n}), got {a.shape[0]}")
        previous, env = self.state, self.weather.env
        cmd, clipped = self.actions.commands(a, previous)
        state = self.sim.control_step(previous, cmd, env)
        if not np.isfinite(state).all():
            ship, col = np.argwhere(~np.isfinite(state))[0]
            raise RuntimeError(f"the plant returned a non-finite state '{STATE[col]}' for ship {ship} "
                               f"(previous state {previous[ship].tolist()}, commands {cmd[ship].tolist()})")
        steps = self.steps + 1
        along_ref = self.along0 + self.schedule.reference(steps * self.dt)
        along_plan = self.along0 + self.slowest * steps * self.dt
        out = self._kernel(previous, state, self.segment, self.gear_segment, self.along, along_plan, env, self.constants)
        last = self.track.n_segments - 1
        if last > 0:  # a ship or gear past its segment's end waypoint moves on, and is evaluated there
            length = self.track.column["length"]
            ship_passed = (out[:, OUT_IDX["ship_along_local"]] >= length[self.segment]) & (self.segment < last)
            gear_passed = (out[:, OUT_IDX["gear_along_local"]] >= length[self.gear_segment]) & (self.gear_segment < last)
            if ship_passed.any() or gear_passed.any():
                self.segment = self.track.advance(self.segment, state[:, IDX["x"]], state[:, IDX["y"]])
                self.gear_segment = self.track.advance(self.gear_segment, state[:, IDX["gear_x"]], state[:, IDX["gear_y"]])
                out = self._kernel(previous, state, self.segment, self.gear_segment, self.along, along_plan, env,
                                   self.constants)
        self.weather.advance()
        self.steps = steps
        self.clipped_total = self.clipped_total + clipped
        exited = out[:, OUT_IDX["exited"]] > 0.5
        finished = out[:, OUT_IDX["finished"]] > 0.5
        terminated = exited | finished
        truncated = (steps >= self.max_steps) & ~terminated
        obs = out[:, _OBS].astype(np.float32)
        info = self._info(slice(None), state, out, step_cost(previous, state), clipped)
        self.state, self.out, self.obs, self.along = state, out, obs, out[:, OUT_IDX["along"]].copy()
        self.along_ref, self.along_plan = along_ref, along_plan
        info["is_success"] = self._success(terminated | truncated, exited, finished)
        return StepResult(obs, out[:, OUT_IDX["reward"]].copy(), terminated, truncated, info)

    def _success(self, done: np.ndarray, exited: np.ndarray, finished: np.ndarray) -> np.ndarray:
        """is_success of every ship after the step (module docstring); False for the ships whose episode goes on."""
        if not done.any():
            return np.zeros(self.n, dtype=bool)
        on_line = np.abs(self.out[:, OUT_IDX["cross_track"]]) <= self.config.success_cross_track_m
        on_time = finished | (self.along >= self.along_ref)
        return done & ~exited & on_line & on_time

    def rest_info(self, ships: np.ndarray) -> dict[str, Any]:
        """Step-style info of ships that did not move this step (just reset): zero cost, zero reward terms."""
        out = self.out[ships].copy()
        out[:, _TERMS] = 0.0
        zero = np.zeros(out.shape[0])
        info = self._info(ships, self.state[ships], out, zero, np.zeros(out.shape[0], dtype=np.int64))
        info["is_success"] = np.zeros(out.shape[0], dtype=bool)
        return info

    def _info(self, ships, state: np.ndarray, out: np.ndarray, cost: np.ndarray, clipped: np.ndarray) -> dict[str, Any]:
        """The step info of ``ships`` (a slice or indices) from their state and kernel output (rows of those ships)."""
        terms = out[:, _TERMS].copy()
        return {
            "cost": cost,
            "rewards": {t: terms[:, k] for k, t in enumerate(rewards.TERMS)},
            "overload_time_s": state[:, IDX["overload_time"]].copy(),
            "overload_integral_s": state[:, IDX["overload_excess"]].copy(),
            "shaft_torque_ratio": out[:, _SIG["shaft_torque_ratio"]].copy(),
            "engine_load_ratio": out[:, _SIG["engine_load_ratio"]].copy(),
            "generator_load_ratio": out[:, _SIG["supply_load_ratio"]].copy(),
            "thruster_power_ratio": out[:, _SIG["thruster_power_ratio"]].copy(),
            "thruster_power_kw": out[:, _SIG["thruster_power_kw"]].copy(),
            "cross_track_m": out[:, OUT_IDX["cross_track"]].copy(),
            "gear_cross_track_m": out[:, OUT_IDX["gear_cross_track"]].copy(),
            "ship_cross_track_m": out[:, OUT_IDX["ship_cross_track"]].copy(),
            "trawl_speed_m_s": out[:, _SIG["trawl_speed"]].copy(),
            "speed_through_water_m_s": out[:, _SIG["u_water"]].copy(),
            "clipped_actions": clipped,
            "clipped_actions_total": self.clipped_total[ships].copy(),
            "corridor_exit": out[:, OUT_IDX["exited"]] > 0.5,
            "track_end": out[:, OUT_IDX["finished"]] > 0.5,
            "time_s": self.steps[ships] * self.dt,
        }
