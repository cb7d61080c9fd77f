"""Benchmark suites: YAML files (configs/benchmarks/) naming the environment, weather, directions and seeds.

    # configs/benchmarks/smoke.yaml
    name: smoke
    description: two short episodes for the tests
    env: trackkeeping              # env config name, YAML path or preset id (trawlgym/TrackKeeping-v0)
    env_overrides: {}              # top-level env keys merged over it (envs.config), e.g. {initial: {...}}
    scenarios: [bf6, bf8]          # weather scenarios (configs/scenarios); each gives its Beaufort number
    directions:                    # name -> where wind, waves and current come FROM (deg, earth frame), or `random`
      beam: {wind_deg: 90, waves_deg: 90, current_deg: 90}
    seeds: [0]
    duration_s: 120                # episode time limit (s); null: the environment's own
    settle_s: 60                   # metrics (RMS and max cross-track, speed error) start after this time
    steady_s: 300                  # the steady RMS cross-track starts after this time (past the start transient)
    max_batch: 64                  # ships stepped together in one vector env

A direction may name the one it mirrors about the track (a straight track only: the line's course chi, every angle
a' = 2 chi - a, to 1e-6 deg): ``port_beam: {wind_deg: 270, waves_deg: 270, current_deg: 270, mirror_of: beam}``.
Its episodes start mirrored (the env's reset option ``mirror_start``: the seed's offset and heading offset
negated), so each seed's pair of episodes are mirror images of each other and a symmetric controller on the
symmetric ship scores the same in both; agents.mirror compares them (mirror.csv).

The suite expands to episodes: every scenario x direction x seed, the same for every controller (a paired
comparison). A scenario x direction pair is a *case* (the stratum of the bootstrap); the seed draws the
initial offset and heading and the gusts (the env's seeding: the same seed, the same draws). Unknown keys,
unknown scenarios or a bad direction fail at load with the file and the key (ship.configbase).

A *composite* suite joins plain suites as the conditions of one comparison (one vector env holds one vessel and
one track, so each condition is a suite of its own, run in its own envs):

    # configs/benchmarks/generalisation.yaml
    name: generalisation
    description: ...
    parts: [generalisation/reference, generalisation/haul_turn, ...]   # suite names (configs/benchmarks) or
                                                                         # .yaml paths (relative: to this file)
    reference: reference           # optional: the condition the others are compared with (same controller, BF)

Each part's file stem is its *condition* (``haul_turn``). The composite's episodes are the parts' in order,
numbered 0..N-1 across them, each carrying its condition, and its cases are ``<condition>/<scenario>/<direction>``
(so the bootstrap strata never mix conditions). A part runs exactly as it does alone: its own env config,
settle_s, steady_s and max_batch. A composite takes no suite keys of its own (scenarios, seeds, ...), its parts
are plain suites (no nesting), and condition names are distinct; any of these, an unknown key, a missing part or
a reference that names no part fails at load with the composite's file and the key.
"""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple, Optional, Union

from pydantic import Field, field_validator

from envs import PRESETS
from envs.config import Count, EnvConfig, Finite, NonNegative, Positive, load_env_config
from ship.configbase import ConfigError, Frozen, available, parse_mapping, read_yaml, resolve_config_path
from ship.scenario import load_scenario

Degrees = Finite


class Directions(Frozen):
    """Directions the weather comes from (deg, earth frame, clockwise from north; the env's convention)."""

    wind_deg: Degrees
    waves_deg: Degrees
    current_deg: Degrees
    mirror_of: Optional[str] = None  # another direction of the suite whose weather this one mirrors (module docstring)


class SuiteConfig(Frozen):
    name: str
    description: str = ""
    env: str = "trackkeeping"
    env_overrides: dict[str, Any] = Field(default_factory=dict)
    scenarios: list[str] = Field(min_length=1)
    directions: Union[Literal["random"], dict[str, Directions]] = "random"
    seeds: list[Annotated[Count, Field(ge=0)]] = Field(min_length=1)
    duration_s: Optional[Positive] = None
    settle_s: NonNegative = 60.0
    steady_s: NonNegative = 300.0
    max_batch: Annotated[Count, Field(ge=1, le=4096)] = 64

    @field_validator("directions")
    @classmethod
    def _named(cls, value):
        if isinstance(value, dict) and not value:
            raise ValueError("give at least one named set of directions, or `random`")
        return value

    @field_validator("seeds")
    @classmethod
    def _distinct(cls, value):
        if len(set(value)) != len(value):
            raise ValueError(f"seeds must be distinct, got {value}")
        return value


class CompositeConfig(Frozen):
    """A suite made of plain suites, one per condition (module docstring)."""

    name: str
    description: str = ""
    parts: list[str] = Field(min_length=1)
    reference: Optional[str] = None


class Episode(NamedTuple):
    """One episode of a suite: its index, case (scenario x direction), Beaufort number, seed, weather override,
    in a composite suite its condition, and whether it starts mirrored (its direction mirrors another)."""

    index: int
    case: str  # "<scenario>/<direction>"; in a composite suite "<condition>/<scenario>/<direction>"
    scenario: str
    beaufort: Optional[int]
    direction: str
    seed: int
    weather: dict  # the env's reset option for this ship (envs: reset(options={"weather": [...]}))
    condition: Optional[str] = None  # the part of a composite suite it belongs to (None in a plain suite)
    mirror_start: bool = False  # the env's reset option mirror_start (its direction has mirror_of)


class Suite(NamedTuple):
    """A validated suite and its episodes. A plain suite has its env config and no parts; a composite one has
    ``env_config`` None and its ``parts`` (plain suites whose episodes are the composite's, renumbered)."""

    config: Union[SuiteConfig, CompositeConfig]
    source: str
    env_config: Optional[EnvConfig]
    episodes: list[Episode]
    parts: tuple["Suite", ...] = ()
    reference: Optional[str] = None  # a composite's reference condition

    @property
    def cases(self) -> list[str]:
        return list(dict.fromkeys(e.case for e in self.episodes))

    @property
    def composite(self) -> bool:
        return bool(self.parts)

    @property
    def conditions(self) -> list[str]:
        """A composite's conditions in suite order (empty for a plain suite)."""
        return [part.episodes[0].condition for part in self.parts]

    def batches(self) -> list[tuple["Suite", list[Episode]]]:
        """The work units of a run, in suite order: (plain suite, up to its max_batch consecutive episodes), each
        run in one vector env of that suite's env config (agents.runner; the Ray backend runs the same units)."""
        out = []
        for part in self.parts or (self,):
            size = part.config.max_batch
            out.extend((part, part.episodes[s:s + size]) for s in range(0, len(part.episodes), size))
        return out


def _env_config(cfg: SuiteConfig, source: str) -> EnvConfig:
    name = PRESETS.get(cfg.env, cfg.env)
    overrides = dict(cfg.env_overrides)
    weather = dict(overrides.pop("weather", {}) or {})
    # directions stay random in the env (the suite's fixed ones replace the draws at reset): the same seed then gives
    # the same initial offset, heading and gusts as the plain environment
    weather.update(scenarios=list(cfg.scenarios), random_directions=True)
    overrides["weather"] = weather
    if cfg.duration_s is not None:
        overrides["time_limit_s"] = cfg.duration_s
    try:
        return load_env_config(name, **overrides)
    except ConfigError as exc:
        raise ConfigError(f"{source}: keys 'env' / 'env_overrides' / 'scenarios': {exc}") from None


def _episodes(cfg: SuiteConfig) -> list[Episode]:
    beaufort = {name: load_scenario(name).beaufort for name in cfg.scenarios}
    directions = {"random": None} if cfg.directions == "random" else cfg.directions
    out = []
    for scenario in cfg.scenarios:
        for dname, d in directions.items():
            for seed in cfg.seeds:
                weather = {"scenario": scenario}
                if d is not None:
                    weather.update(wind_from_deg=d.wind_deg % 360.0, wave_from_deg=d.waves_deg % 360.0,
                                   current_from_deg=d.current_deg % 360.0)
                out.append(Episode(len(out), f"{scenario}/{dname}", scenario, beaufort[scenario], dname, seed, weather,
                                   mirror_start=d is not None and d.mirror_of is not None))
    return out


def _check_mirrors(cfg: SuiteConfig, env_config: EnvConfig, source: str) -> None:
    """Each ``mirror_of`` names another, unmirrored direction whose angles it mirrors about a straight track."""
    if cfg.directions == "random":
        return
    for name, d in cfg.directions.items():
        if d.mirror_of is None:
            continue
        key = f"{source}: key 'directions.{name}.mirror_of'"
        other = cfg.directions.get(d.mirror_of)
        if other is None or other.mirror_of is not None:  # naming itself is naming a mirrored one
            raise ConfigError(f"{key}: expected another direction of this suite that mirrors none itself, got "
                              f"{d.mirror_of!r} (directions: {list(cfg.directions)})")
        if env_config.track.kind != "straight":
            raise ConfigError(f"{key}: a mirror pair needs a straight track (the env's is {env_config.track.kind!r}: "
                              f"its turns go one way in both)")
        chi = env_config.track.course_deg
        for angle in ("wind_deg", "waves_deg", "current_deg"):
            expected = (2.0 * chi - getattr(other, angle)) % 360.0
            gap = abs((getattr(d, angle) - expected + 180.0) % 360.0 - 180.0)
            if gap > 1e-6:
                raise ConfigError(f"{key}: {angle} {getattr(d, angle):g} does not mirror {d.mirror_of}'s "
                                  f"{getattr(other, angle):g} about the track's course {chi:g} deg (expected {expected:g})")


def parse_suite(data: Any, source: str = "<dict>", base_dir: Optional[Path] = None) -> Suite:
    """Validate a mapping as a benchmark suite, plain or composite (a mapping with ``parts``); errors name the
    source, the key and the reason. A composite's relative part paths are taken from ``base_dir`` (default: the
    current directory)."""
    if isinstance(data, dict) and "parts" in data:
        return _composite(data, source, base_dir)
    cfg = parse_mapping(SuiteConfig, data, source, "benchmark suite")
    for i, name in enumerate(cfg.scenarios):
        try:
            load_scenario(name)
        except ConfigError as exc:
            raise ConfigError(f"{source}: key 'scenarios.{i}': {exc}") from None
    env_config = _env_config(cfg, source)
    _check_mirrors(cfg, env_config, source)
    return Suite(cfg, source, env_config, _episodes(cfg))


def _part_path(ref: Any, base_dir: Optional[Path]) -> Path:
    """A part reference: a suite name under configs/benchmarks or a .yaml path (a relative one from base_dir)."""
    if not isinstance(ref, str) or not ref:
        raise ConfigError(f"expected a suite name or a .yaml path, got {ref!r}")
    candidate = Path(ref)
    if candidate.suffix in (".yaml", ".yml") and not candidate.is_absolute() and base_dir is not None:
        candidate = base_dir / candidate
    return resolve_config_path("benchmarks", candidate if candidate.suffix in (".yaml", ".yml") else ref)


def _composite(data: dict, source: str, base_dir: Optional[Path]) -> Suite:
    own = [k for k in data if k in SuiteConfig.model_fields and k not in CompositeConfig.model_fields]
    if own:
        raise ConfigError(f"{source}: key '{own[0]}': a composite suite (with 'parts') takes no {own[0]} of its own; "
                          f"each part sets its own")
    cfg = parse_mapping(CompositeConfig, data, source, "composite benchmark suite")
    parts, seen, offset = [], {}, 0
    for i, ref in enumerate(cfg.parts):
        key = f"{source}: key 'parts.{i}'"
        try:
            path = _part_path(ref, base_dir)
            raw = read_yaml(path)
        except ConfigError as exc:
            raise ConfigError(f"{key}: {exc}") from None
        if isinstance(raw, dict) and "parts" in raw:
            raise ConfigError(f"{key}: {path} is itself a composite suite; the parts of a composite must be plain suites")
        condition = path.stem
        if condition in seen:
            raise ConfigError(f"{key}: condition '{condition}' (the file stem) is already part {seen[condition]}; "
                              f"conditions must be distinct")
        seen[condition] = i
        try:
            part = parse_suite(raw, str(path))
        except ConfigError as exc:
            raise ConfigError(f"{key}: {exc}") from None
        episodes = [e._replace(index=offset + j, case=f"{condition}/{e.case}", condition=condition)
                    for j, e in enumerate(part.episodes)]
        offset += len(episodes)
        parts.append(part._replace(episodes=episodes))
    if cfg.reference is not None and cfg.reference not in seen:
        raise ConfigError(f"{source}: key 'reference': '{cfg.reference}' is not a condition of this suite; "
                          f"expected one of {list(seen)}")
    return Suite(cfg, source, None, [e for part in parts for e in part.episodes], tuple(parts), cfg.reference)


def load_suite(name_or_path: Union[str, Path]) -> Suite:
    """A shipped suite name (configs/benchmarks) or a YAML path, validated and expanded into episodes."""
    path = resolve_config_path("benchmarks", name_or_path)
    return parse_suite(read_yaml(path), str(path), path.parent)


def available_suites() -> list[str]:
    return available("benchmarks")

