"""Scenarios: the weather, current and trawl of a run, as validated YAML (configs/scenarios/).

Directions are "coming from", in the earth frame, degrees clockwise from north (physics.md section 1);
wind, waves and current each have their own. Values not given are filled from the Beaufort table
(paper 004 Table 4). A scenario also selects the load models (wind coefficients, current treatment,
trawl form) by name: ``model_for(scenario)`` builds the ship model with those choices.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Optional

import numpy as np
from pydantic import Field, field_validator

from . import units
from .beaufort import sea_state
from .configbase import ConfigError, Frozen, parse_mapping, read_yaml, resolve_config_path
from .config import TrawlModelName
from .model import ENVIRONMENT, ModelOptions, ShipModel, load_model
from .wind import ONE_MINUTE_TO_HOURLY_FACTOR, height_corrected_speed

NonNegative = Annotated[float, Field(ge=0)]
Direction = Annotated[float, Field(allow_inf_nan=False)]


class WindSpec(Frozen):
    enabled: bool = True
    speed_ms: Optional[NonNegative] = None  # default from the Beaufort table (1-min mean at 10 m)
    height_m: Annotated[float, Field(gt=0)] = 10.0  # height speed_ms was measured at (paper 004 eq 15 brings it to 10 m)
    averaging: Literal["one_minute", "hourly"] = "one_minute"  # averaging time of speed_ms
    from_deg: Direction = 90.0
    model: Literal["dnv", "isherwood", "blendermann"] = "dnv"
    gusts: bool = False
    gust_spectrum: str = "npd"


class WaveSpec(Frozen):
    enabled: bool = True
    hs_m: Optional[NonNegative] = None
    tp_s: Optional[Annotated[float, Field(gt=0)]] = None
    from_deg: Direction = 90.0


class CurrentSpec(Frozen):
    enabled: bool = True
    speed_ms: Optional[NonNegative] = None
    from_deg: Direction = 90.0
    treatment: Literal["relative_velocity", "load"] = "relative_velocity"


class TrawlSpec(Frozen):
    pull_t: Optional[NonNegative] = None  # default: the vessel's
    model: Optional[TrawlModelName] = None  # default: the vessel's (ship.trawl)


class ScenarioConfig(Frozen):
    name: str
    description: str = ""
    vessel: str = "trawler"
    beaufort: Optional[int] = None
    wind: WindSpec = WindSpec(enabled=False)
    waves: WaveSpec = WaveSpec(enabled=False)
    current: CurrentSpec = CurrentSpec(enabled=False)
    trawl: TrawlSpec = TrawlSpec()
    heading_deg: Direction = 0.0
    duration_s: Annotated[float, Field(gt=0)] = 180.0
    rpm: Optional[Annotated[float, Field(gt=0)]] = None  # default: the vessel's approach rpm
    # where the thruster's power comes from: the vessel's supply (thruster.supply: a PTO on the trawler), or from
    # outside the model (paper 004's analyses, which give the thruster's rating but not its supply)
    thruster_supply: Literal["vessel", "outside"] = "vessel"

    @field_validator("beaufort")
    @classmethod
    def _beaufort_range(cls, value):
        if value is not None and not 0 <= value <= 12:
            raise ValueError(f"Beaufort number must be 0-12, got {value}")
        return value


@dataclass(frozen=True)
class Weather:
    """Resolved mean conditions, SI: speeds m/s, directions rad (coming from, earth frame), pull N."""

    wind_speed: float
    wind_from: float
    hs: float
    tp: float
    wave_from: float
    current_speed: float
    current_from: float
    pull: float

    def current_vector(self) -> tuple[float, float]:
        """North and east components of the water velocity (it flows away from where it comes from)."""
        return -self.current_speed * math.cos(self.current_from), -self.current_speed * math.sin(self.current_from)

    def environment(self, n_ships: int = 1) -> np.ndarray:
        """The environment inputs (N, len(ENVIRONMENT)) of the simulator for these mean conditions."""
        values = {"pull": self.pull, "wind_speed": self.wind_speed, "wind_from": self.wind_from, "wave_hs": self.hs,
                  "wave_tp": self.tp, "wave_from": self.wave_from}
        values["current_north"], values["current_east"] = self.current_vector()
        return np.tile([values[name] for name in ENVIRONMENT], (n_ships, 1))


def _fill(value, table_value, what: str, scenario: ScenarioConfig):
    if value is not None:
        return value
    if scenario.beaufort is None:
        raise ConfigError(f"scenario '{scenario.name}': {what} is not given and there is no 'beaufort' to take it from")
    try:
        return table_value(sea_state(scenario.beaufort))
    except ValueError as exc:
        raise ConfigError(f"scenario '{scenario.name}': {exc}") from None


def resolve_weather(scenario: ScenarioConfig, model: ShipModel) -> Weather:
    """The scenario's mean conditions, Beaufort-table values filled in."""
    w, wv, c = scenario.wind, scenario.waves, scenario.current
    wind = _fill(w.speed_ms, lambda s: s.wind_speed, "wind.speed_ms", scenario) if w.enabled else 0.0
    if w.speed_ms is not None:  # the loads use the 1-minute mean at 10 m (the Beaufort table's)
        wind = height_corrected_speed(wind, w.height_m) * (ONE_MINUTE_TO_HOURLY_FACTOR if w.averaging == "hourly" else 1.0)
    hs = _fill(wv.hs_m, lambda s: s.hs, "waves.hs_m", scenario) if wv.enabled else 0.0
    tp = _fill(wv.tp_s, lambda s: s.tp, "waves.tp_s", scenario) if wv.enabled else 10.0
    cur = _fill(c.speed_ms, lambda s: s.current_speed, "current.speed_ms", scenario) if c.enabled else 0.0
    pull = model.default_pull if scenario.trawl.pull_t is None else units.tonnes_force_to_n(scenario.trawl.pull_t)
    return Weather(wind, math.radians(w.from_deg), hs, tp, math.radians(wv.from_deg), cur, math.radians(c.from_deg), pull)


def options_for(scenario: ScenarioConfig) -> ModelOptions:
    return ModelOptions(wind_model=scenario.wind.model, current=scenario.current.treatment, trawl_model=scenario.trawl.model,
                        thruster_supply=scenario.thruster_supply == "vessel")


def model_for(scenario: ScenarioConfig, vessel=None) -> ShipModel:
    """The ship model with the scenario's load-model choices (``vessel``: a VesselConfig replacing the scenario's)."""
    return load_model(scenario.vessel if vessel is None else vessel, options_for(scenario))


def parse_scenario(data: Any, source: str = "<dict>") -> ScenarioConfig:
    scenario = parse_mapping(ScenarioConfig, data, source, "scenario")
    if scenario.beaufort is not None and any(v is None for v in _missing(scenario)):
        try:
            sea_state(scenario.beaufort)
        except ValueError as exc:
            raise ConfigError(f"{source}: key 'beaufort': {exc}") from None
    return scenario


def _missing(s: ScenarioConfig) -> list:
    out = []
    if s.wind.enabled:
        out.append(s.wind.speed_ms)
    if s.waves.enabled:
        out += [s.waves.hs_m, s.waves.tp_s]
    if s.current.enabled:
        out.append(s.current.speed_ms)
    return out


def load_scenario(name_or_path: str | Path) -> ScenarioConfig:
    path = resolve_config_path("scenarios", name_or_path)
    return parse_scenario(read_yaml(path), str(path))
