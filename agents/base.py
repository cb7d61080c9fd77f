"""The one controller interface: batched ``reset(n, seeds)`` and ``act(obs, info) -> actions``.

Every controller of the project (the zero action, the LOS autopilot, the MPC, the learned policies) is a
``Controller``: it steers N ships at once and emits *environment actions* (float32 (N, act_dim) in the env's
action space, [-1, 1]), so all of them pass the same actuator limits, rate limits and clip counting of
envs.actions. A controller is built from a ``ControllerContext`` (what it may know before the first step) and
the ``params`` mapping of its YAML file (configs/agents/<name>.yaml), which it validates itself.

What a controller may know (the bridge's knowledge, nothing the sea keeps to itself):
* before the episode: the ``ControllerContext``: the environment's static config (track, corridor, trawling
  speed, action and observation scaling), the vessel model (``ShipModel``: hull, propeller, rudder, thruster,
  engine rating, trawl) and the control interval. Not the weather of the episode (Beaufort number, the
  directions of wind, waves and current), not the gusts, not the true current.
* each step: the observation ``obs`` (N, obs_dim) (envs.observations: GNSS, gyro, log, anemometer, shaft
  torque meter, actuator feedback, track frame; ``ControllerContext.decode`` turns it into SI values by
  name, envs.observations.decode) and ``info``, a dict of (N,) arrays holding only the instrument keys ``INSTRUMENT_KEYS``:

      cost                     s the engine load was above rated in the last step (0 after a reset)
      overload_time_s          s above rated so far this episode (engine monitoring)
      overload_integral_s      s, the integral of max(L - 1, 0) so far this episode
      shaft_torque_ratio       Q_prop / Q_rated (-), the propeller shaft's torque meter, unclipped
      engine_load_ratio        L = (Q_prop + Q_PTO) / Q_rated (-), the engine's load with the thruster's PTO share
      thruster_power_ratio     P / P_rated of the thruster motor (-)
      thruster_power_kw        the thruster motor's power, kW
      speed_through_water_m_s  surge log u_w, m/s
      trawl_speed_m_s          the gear's speed through the water (the trawl's flow sensor), m/s
      cross_track_m            m, > 0 to starboard: the task's (the gear's by default; GNSS, trawl positioning, track)
      gear_cross_track_m       m, the gear's cross-track (trawl positioning)
      ship_cross_track_m       m, the ship's cross-track (GNSS)
      time_s                   s since the episode started

  ``instrument_info`` builds this dict from a vector env's step info (it drops the reward terms and the
  episode's weather draw), and for the first step of an episode from the env core (``reset_instruments``).

A controller must not raise for any observation in the space; the benchmark runner counts and reports an
exception inside ``act`` (DESIGN principle 6) and holds the previous action for that step. Counters of a
controller's own fallbacks (e.g. an MPC's failed solves) go in ``diagnostics()``. A controller that times its
decisions per ship (one solve per ship) may keep ``last_decision_s`` ((N,) seconds, updated by every ``act``; the
runner reads it after each call); otherwise (None, the default) the runner takes the wall time of ``act`` / N.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping, Optional, Sequence

import numpy as np

from envs import observations
from envs.config import EnvConfig
from envs.track import Track
from ship.model import ShipModel

INSTRUMENT_KEYS = ("cost", "overload_time_s", "overload_integral_s", "shaft_torque_ratio", "engine_load_ratio",
                   "thruster_power_ratio", "thruster_power_kw", "speed_through_water_m_s", "trawl_speed_m_s", "cross_track_m",
                   "gear_cross_track_m", "ship_cross_track_m", "time_s")


@dataclass(frozen=True)
class ControllerContext:
    """What a controller knows before the first step (SI units).

    env_config: the environment's validated config; model: the vessel model (static: no weather in it);
    track: the track geometry; dt: control interval, s; speed: trawling speed through the water, m/s;
    corridor: corridor half-width, m; scales: the observation scales (envs.observations.SCALES names);
    observation_names / action_names: the columns of obs and actions.
    """

    env_config: EnvConfig
    model: ShipModel
    track: Track
    dt: float
    speed: float
    corridor: float
    scales: Mapping[str, float]
    observation_names: tuple[str, ...] = observations.NAMES
    action_names: tuple[str, ...] = ()
    obs_index: Mapping[str, int] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obs_index", {n: i for i, n in enumerate(self.observation_names)})

    @property
    def obs_dim(self) -> int:
        return len(self.observation_names)

    @property
    def act_dim(self) -> int:
        return len(self.action_names)

    @property
    def has_thruster(self) -> bool:
        """Whether the action has the two thruster-force components."""
        return "thrust_starboard" in self.action_names

    def decode(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """The observation (N, obs_dim) as SI values by name (envs.observations.decode)."""
        return observations.decode(obs, self.scales)

    @classmethod
    def from_env(cls, env: Any) -> "ControllerContext":
        """The context of a TrackKeepingEnv, TrackKeepingVectorEnv (gym wrappers allowed) or TrackKeepingCore."""
        core = _core_of(env)
        return cls(env_config=core.config, model=core.model, track=core.track, dt=float(core.dt), speed=float(core.speed),
                   corridor=float(core.corridor), scales=dict(core.scales), observation_names=tuple(observations.NAMES),
                   action_names=tuple(core.actions.names))


def _core_of(env: Any):
    for candidate in (env, getattr(env, "unwrapped", None), getattr(env, "venv", None)):
        if candidate is not None and hasattr(candidate, "core"):
            return candidate.core
        if candidate is not None and hasattr(candidate, "actions") and hasattr(candidate, "track"):
            return candidate
    raise TypeError(f"expected a track-keeping env, vector env or core, got {type(env).__name__}")


def instrument_info(info: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The INSTRUMENT_KEYS of a step info as float64 (N,) arrays (a single env's scalars become (1,)); other keys
    are dropped."""
    missing = [k for k in INSTRUMENT_KEYS if k not in info]
    if missing:
        raise KeyError(f"the step info lacks the instrument keys {missing} (is it a reset info? use reset_instruments)")
    return {k: np.atleast_1d(np.asarray(info[k], dtype=np.float64)) for k in INSTRUMENT_KEYS}


def reset_instruments(env: Any) -> dict[str, np.ndarray]:
    """The INSTRUMENT_KEYS of every ship right after a reset (zero cost and time), from the env's core."""
    core = _core_of(env)
    return instrument_info(core.rest_info(np.arange(core.n)))


class Controller(ABC):
    """A batched controller (see the module docstring for what it receives and may know).

    Subclasses set ``name`` (from the YAML), implement ``reset`` and ``act``; ``learned`` marks learned
    policies (evaluate.py's default list leaves them out). Construction: ``cls(context, params, source)``
    with ``params`` the YAML's ``params`` mapping and ``source`` its file (for error messages).
    """

    learned: ClassVar[bool] = False

    def __init__(self, context: ControllerContext, params: Mapping[str, Any] | None = None, source: str = "<dict>") -> None:
        self.context = context
        self.source = source
        self.name = type(self).__name__
        self.n = 0
        self.last_decision_s: Optional[np.ndarray] = None

    @abstractmethod
    def reset(self, n: int, seeds: Optional[Sequence[Optional[int]]] = None) -> None:
        """Start n new episodes (one per ship); ``seeds`` (n, or None) for controllers that draw random numbers."""

    @abstractmethod
    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """Actions (n, act_dim) float32 in [-1, 1] for observations (n, obs_dim) and instrument ``info``."""

    def diagnostics(self) -> dict[str, float]:
        """Counters of the controller's own fallbacks and events since ``reset`` (e.g. failed solves); default none."""
        return {}

    def end_episodes(self, ended: np.ndarray) -> None:
        """The ships whose episodes have ended (bool (n,)), as the benchmark's runner learns them: their actions are
        ignored from now until the next ``reset`` (the vector env goes on stepping them). A controller may stop its
        work for them, and its ``diagnostics`` then count the episodes alone; default: nothing."""

    def reset_ships(self, ships: np.ndarray) -> None:
        """New episodes for the ``ships`` (bool (n,)) alone, the others going on (a vector env that resets each ship
        as its episode ends, as SB3's does); their next ``act`` is as a fresh controller's first. Controllers that can
        serve as a residual policy's base (agents.residual) implement it; default: refused."""
        raise NotImplementedError(f"{self.name} cannot start single ships' episodes (reset_ships); it restarts all "
                                  "its ships at once with reset(n)")

    def _check_ships(self, ships: np.ndarray) -> np.ndarray:
        """``ships`` as a bool (n,) mask; a wrong shape is an error naming the controller."""
        mask = np.asarray(ships, dtype=bool)
        if mask.shape != (self.n,):
            raise ValueError(f"{self.name}: expected a bool mask of shape ({self.n},) after reset({self.n}), got {mask.shape}")
        return mask

    def _check_reset(self, n: int, seeds: Optional[Sequence[Optional[int]]]) -> None:
        """Validate reset's arguments and remember n (helper for subclasses)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"{self.name}.reset: n must be a positive integer, got {n!r}")
        if seeds is not None and len(seeds) != n:
            raise ValueError(f"{self.name}.reset: expected {n} seeds or None, got {len(seeds)}")
        self.n = int(n)

    def _check_obs(self, obs: np.ndarray) -> np.ndarray:
        """obs as float64 (n, obs_dim); a wrong shape is an error naming the controller."""
        a = np.asarray(obs, dtype=np.float64)
        if a.shape != (self.n, self.context.obs_dim):
            raise ValueError(f"{self.name}.act: obs must have shape ({self.n}, {self.context.obs_dim}) after reset({self.n}), "
                             f"got {a.shape}")
        return a
