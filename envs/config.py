"""Environment configs: YAML files (configs/envs/) or dicts, loaded into frozen, validated pydantic objects.

A config names the weather scenarios an episode samples from (configs/scenarios/), the vessel (``vessel``: a
name in configs/vessels/ or a YAML path; default the one the scenarios name), the track, the
corridor, the time limit, the action scaling, the initial-condition spread and the reward weights. Units
are in the key names (``_m``, ``_deg``, ``_kn``, ``_s``, ``rpm``), SI conversion happens where the
environment is built. Unknown keys, wrong types, out-of-range values and impossible tracks (a zero-length
line or segment) fail at load with the source, the dotted key and the reason (DESIGN principle 3); an unknown key or
vessel name lists the valid ones and suggests the closest (ship.configbase). A turn the vessel's gear cannot follow is
refused when the environment is built (envs.turns, it needs the vessel).

``load_env_config(source, preset=None, **overrides)``: ``source`` is a shipped name (``trackkeeping_bf9``), a
path to a YAML file, a mapping, an ``EnvConfig`` or None (the default config); a mapping is merged over
``preset`` (the config a registered id names) when one is given; ``overrides`` are top-level keys merged
over the result (nested mappings merge key by key), which is how ``gym.make(id, **kwargs)`` reaches here.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BeforeValidator, Field, field_validator, model_validator

from ship.config import load_vessel_config
from ship.configbase import (
    ConfigError,
    Frozen,
    available,
    parse_mapping,
    read_yaml,
    resolve_config_path,
)
from ship.scenario import ScenarioConfig, load_scenario, options_for



def _no_bool(value: Any) -> Any:
    """Refuse True/False where a number is expected (pydantic would read them as 1.0/0.0)."""
    if isinstance(value, bool):
        raise ValueError(f"a number is expected, got the boolean {value}")
    return value


Number = Annotated[float, BeforeValidator(_no_bool)]
Positive = Annotated[Number, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[Number, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[Number, Field(allow_inf_nan=False)]
Fraction = Annotated[Number, Field(ge=0, lt=1, allow_inf_nan=False)]
Count = Annotated[int, BeforeValidator(_no_bool)]
DEFAULT_CONFIG = "trackkeeping"


# ---------------------------------------------------------------------------------------- tracks
class StraightTrack(Frozen):
    """A straight trawl line from the origin, ``length_m`` long on course ``course_deg`` (clockwise from north)."""

    kind: Literal["straight"] = "straight"
    length_m: Positive = 800.0
    course_deg: Finite = 0.0


class WaypointTrack(Frozen):
    """A polyline through ``points_m`` ((north, east) in m, at least two; no zero-length segment). A corner the gear
    cannot follow (envs.turns, the haul turn's rule) is refused when the environment is built on its vessel."""

    kind: Literal["waypoints"]
    points_m: list[tuple[Finite, Finite]] = Field(min_length=2)

    @field_validator("points_m")
    @classmethod
    def _no_zero_segment(cls, points):
        for i, (a, b) in enumerate(zip(points, points[1:])):
            if math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-6:
                raise ValueError(f"segment {i} (points {i} and {i + 1}) has zero length: the track is impossible")
        return points


class HaulTurnTrack(Frozen):
    """Two parallel hauls joined by a 180 deg turn: out ``leg_m`` on ``course_deg``, a half circle of diameter
    ``spacing_m`` to ``turn`` (starboard or port) as ``arc_segments`` chords, and back ``leg_m``.

    Defaults: the trawler's turn with 500 m of warp out, radius 1,000 m = 2 x the warp (the gear follows at 87 % of
    the ship's speed, above the 2.5 kn otter doors need; configs/envs/trackkeeping_haul_turn.yaml says why)."""

    kind: Literal["haul_turn"]
    leg_m: Positive = 600.0
    spacing_m: Positive = 2000.0
    turn: Literal["starboard", "port"] = "starboard"
    course_deg: Finite = 0.0
    arc_segments: Annotated[Count, Field(ge=2, le=180)] = 36


TrackSpec = Annotated[Union[StraightTrack, WaypointTrack, HaulTurnTrack], Field(discriminator="kind")]
TRACK_KINDS = ("straight", "waypoints", "haul_turn")


# ---------------------------------------------------------------------------------------- the rest
class WeatherSpec(Frozen):
    """Weather of an episode: one of ``scenarios`` (uniformly, or by ``weights``), directions drawn per episode.

    random_directions: wind from U[0, 360) deg, waves from the wind direction +- U(wave_spread_deg), current
        from U[0, 360) independently; false keeps each scenario's directions.
    gust_components: harmonics of the gust model per ship (scenarios with ``wind.gusts``; see envs.gusts).
    """

    scenarios: list[str] = Field(default_factory=lambda: ["bf6", "bf7", "bf8", "bf9"], min_length=1)
    weights: Optional[list[NonNegative]] = None
    random_directions: bool = True
    wave_spread_deg: Annotated[Number, Field(ge=0, le=180)] = 30.0
    gust_components: Annotated[Count, Field(ge=1, le=2000)] = 200

    @field_validator("scenarios")
    @classmethod
    def _scenarios_load(cls, names: list[str]) -> list[str]:
        loaded = []
        for i, name in enumerate(names):
            try:
                loaded.append(load_scenario(name))
            except ConfigError as exc:
                raise ValueError(f"item {i}: {exc}") from None
        first = loaded[0]
        for i, sc in enumerate(loaded[1:], start=1):
            if sc.vessel != first.vessel or options_for(sc) != options_for(first):
                raise ValueError(f"item {i}: '{sc.name}' uses another vessel or other load models than '{first.name}' "
                                 "(one environment steps one compiled model)")
        return names

    @model_validator(mode="after")
    def _weights(self) -> "WeatherSpec":
        if self.weights is not None:
            if len(self.weights) != len(self.scenarios):
                raise ValueError(f"weights: {len(self.weights)} weights for {len(self.scenarios)} scenarios")
            if sum(self.weights) <= 0:
                raise ValueError("weights: must not all be zero")
        return self


class ActionSpec(Frozen):
    """Action scaling. rpm_range: the rpm command at action -1 and +1 (linear between); thruster: include the two
    thruster-force components; thruster_deadband: thrust fraction below which the azimuth is held."""

    rpm_range: tuple[NonNegative, Positive] = (76.0, 100.0)
    thruster: bool = True
    thruster_deadband: Fraction = 0.02

    @field_validator("rpm_range")
    @classmethod
    def _ordered(cls, value):
        if not value[0] < value[1]:
            raise ValueError(f"rpm_range: the low end must be below the high end, got {list(value)}")
        return value


class InitialSpec(Frozen):
    """The start of an episode: the spread (uniform, +-) of the cross-track offset (m) and of the heading (deg), and
    whether the ship starts settled in its weather.

    settled (default): the ship has been trawling in the episode's mean weather (ship.trim): it moves over the
        ground on a course ``heading_deg``-spread off the track's, at the trawling speed through the water, crabbed
        into the weather with the rudder and rpm that balance it and the gear streamed astern in the water's flow;
        where that speed needs more than ``settled_torque_ratio`` x the rated shaft torque, or an rpm outside
        ``actions.rpm_range``, at the nearest speed that does not.
    not settled (the paper's runs): heading ``heading_deg``-spread off the track course, 3 kn through the water
        straight ahead, the rudder amidships, the vessel's approach rpm, and the weather switched on at t = 0.
    """

    cross_track_m: NonNegative = 20.0
    heading_deg: Annotated[Number, Field(ge=0, le=90)] = 10.0
    settled: bool = True
    settled_torque_ratio: Annotated[Number, Field(gt=0, le=1.1)] = 0.95


class RewardWeights(Frozen):
    """Weights of the reward terms (envs.rewards documents each term; reward = sum of weight x term)."""

    progress: NonNegative = 1.0
    cross_track: NonNegative = 0.5
    heading: NonNegative = 0.0
    speed: NonNegative = 0.5
    rudder: NonNegative = 0.05
    rpm: NonNegative = 0.05
    thruster: NonNegative = 0.02
    corridor_exit: NonNegative = 50.0
    finish: NonNegative = 0.0


class RewardSpec(Frozen):
    weights: RewardWeights = RewardWeights()
    cross_track_scale_m: Optional[Positive] = None  # cross-track error of a -1 term; None: the corridor half-width
    speed_scale_kn: Optional[Positive] = None  # speed error through the water of a -1 term; None: the trawling speed


class ObservationSpec(Frozen):
    clip: Annotated[Number, Field(ge=1, allow_inf_nan=False)] = 5.0  # observations are clipped to [-clip, clip]
    along_track_scale_m: Optional[Positive] = None  # along-track error against the schedule, m per unit; None: the track length
    waypoint_distance_scale_m: Positive = 500.0  # distance to the next waypoint: saturates at 1 from this distance on


class TaskSpec(Frozen):
    """What the track is kept with (issue 17): ``reference`` gear (default) scores the trawl gear's (the net's) track, as a
    trawl positioning system shows it: its cross-track error is the reward's, the corridor's and success's, its
    along-track position runs the schedule, and it starts on the line with the ship offset up-current where the gear's
    streaming needs it; ship scores the ship's midships track (paper 004's task). ``speed`` trawl (default) pays the
    trawl speed (the gear's speed through the water, the net's flow sensor); log pays the surge log u_w."""

    reference: Literal["gear", "ship"] = "gear"
    speed: Literal["trawl", "log"] = "trawl"


def _path_as_text(value: Any) -> Any:
    """A pathlib.Path given for a file name, as its text (the config stays plain data)."""
    return str(value) if isinstance(value, Path) else value


class EnvConfig(Frozen):
    """One environment's configuration (see the module docstring and configs/envs/).

    vessel: the vessel the environment steps, a name in configs/vessels/ (``trawler_heavy_gear``) or a path to a
        vessel YAML; None (default): the vessel the scenarios name (they name one, WeatherSpec checks). The scenarios
        still give the weather and the load models (wind coefficients, current treatment, trawl form); a scenario's
        ``trawl.pull_t``, when given, still sets the pull, otherwise the vessel's.
    """

    name: str = DEFAULT_CONFIG
    description: str = ""
    vessel: Annotated[Optional[str], BeforeValidator(_path_as_text)] = None
    weather: WeatherSpec = WeatherSpec()
    track: TrackSpec = StraightTrack()
    speed_kn: Optional[Positive] = None  # trawling speed through the water; default: the vessel's approach speed
    corridor_half_width_lpp: Positive = 2.0  # corridor half-width, ship lengths: terminate beyond it off the track
    time_limit_s: Optional[Positive] = None  # truncation; default per episode: the track at the slowest acceptable speed
    # the slowest acceptable speed through the water is (1 - speed_margin) x the trawling speed: the time limit is the
    # track sailed at it in the episode's current (envs.schedule), and "on time" means not behind that slow schedule
    speed_margin: Annotated[Number, Field(ge=0, le=0.8, allow_inf_nan=False)] = 0.25
    success_cross_track_m: Positive = 25.0  # |cross-track| at the episode end for a success ("on the line")
    task: TaskSpec = TaskSpec()
    actions: ActionSpec = ActionSpec()
    initial: InitialSpec = InitialSpec()
    reward: RewardSpec = RewardSpec()
    observation: ObservationSpec = ObservationSpec()

    @field_validator("vessel")
    @classmethod
    def _vessel_loads(cls, value: Optional[str]) -> Optional[str]:
        """An unknown vessel name or a bad vessel file fails here, naming the valid names (ship.configbase)."""
        if value is not None:
            try:
                load_vessel_config(value)
            except ConfigError as exc:
                raise ValueError(str(exc)) from None
        return value

    def scenario_configs(self) -> list[ScenarioConfig]:
        """The loaded scenarios of ``weather.scenarios``, in order."""
        return [load_scenario(name) for name in self.weather.scenarios]

    def vessel_source(self) -> str:
        """The vessel the environment steps (a name or a YAML path): ``vessel``, or the one the scenarios name."""
        return self.vessel if self.vessel is not None else load_scenario(self.weather.scenarios[0]).vessel


# ---------------------------------------------------------------------------------------- loading
def _merge(base: dict, overrides: dict) -> dict:
    """``base`` with ``overrides`` merged in: nested mappings key by key, everything else replaced; a mapping
    that names a ``kind`` (a track) replaces the base's whole mapping, since its keys depend on the kind."""
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict) and "kind" not in value:
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _raw(source: Union[str, Path, dict, EnvConfig, None]) -> tuple[dict, str]:
    if source is None:
        source = DEFAULT_CONFIG
    if isinstance(source, EnvConfig):
        return source.model_dump(mode="python"), f"<EnvConfig {source.name}>"
    if isinstance(source, dict):
        return copy.deepcopy(source), "<dict>"
    if isinstance(source, (str, Path)):
        path = resolve_config_path("envs", source)
        data = read_yaml(path)
        if not isinstance(data, dict):
            raise ConfigError(f"{path}: expected a mapping of environment keys at the top level, got {type(data).__name__}")
        return data, str(path)
    raise ConfigError(f"config: expected a name, a .yaml path, a mapping or an EnvConfig, got {type(source).__name__}")


def parse_env_config(data: Any, source: str = "<dict>") -> EnvConfig:
    """Validate a mapping as an environment config; errors name the source, the key and the reason."""
    return parse_mapping(EnvConfig, data, source, "environment", tuple(TRACK_KINDS))


def load_env_config(source: Union[str, Path, dict, EnvConfig, None] = None, *, preset: Optional[str] = None,
                    **overrides: Any) -> EnvConfig:
    """The validated config of ``source`` (name, YAML path, mapping, EnvConfig or None) with ``overrides`` merged.

    ``preset`` (the config a registered id names): the base a mapping ``source`` is merged over, and the config
    when ``source`` is None; a name, path or EnvConfig ``source`` is a whole config and replaces it."""
    if preset is not None and (source is None or isinstance(source, dict)):
        base, label = _raw(preset)
        if source:
            base, label = _merge(base, source), f"{label} with config {sorted(source)}"
        data = base
    else:
        data, label = _raw(source)
    if overrides:
        data = _merge(data, overrides)
        label = f"{label} with overrides {sorted(overrides)}"
    return parse_env_config(data, label)


def available_env_configs() -> list[str]:
    """Names of the shipped environment configs (configs/envs/*.yaml)."""
    return available("envs")
