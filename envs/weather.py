"""Episode weather: which scenario (e.g. BF 6-9) and which directions an episode gets, and its gusts.

The mean conditions of each scenario come from ship.scenario (Beaufort table filled in); an episode draws
one scenario (uniformly or by ``weather.weights``) and, with ``random_directions``, the directions: wind from
U[0, 2 pi), waves from the wind direction + U[-spread, spread], current from U[0, 2 pi) (directions coming
from, earth frame, clockwise from north). Gusty scenarios add gusts about the mean wind (envs.gusts).
Every draw comes from the ship's own seeded generator, in a fixed order, so a ship's episode is the same
whether it runs alone or in a batch.

A benchmark that gives every controller the same weather fixes it per episode (``reset(..., fixed=...)``,
the env's reset option ``weather``): FIXED_KEYS, any subset. The draws are made as usual and then replaced,
so the same seed gives the same gust phases and initial offsets with or without the override.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ship.configbase import did_you_mean
from ship.model import ENV_IDX, ShipModel
from ship.scenario import ScenarioConfig, Weather, resolve_weather

from .config import WeatherSpec
from .gusts import PhasorGusts

FIXED_KEYS = ("scenario", "wind_from_deg", "wave_from_deg", "current_from_deg")
_DIRECTIONS = {"wind_from_deg": "wind_from", "wave_from_deg": "wave_from", "current_from_deg": "current_from"}


def _finite_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) and math.isfinite(value)


@dataclasses.dataclass(frozen=True)
class EpisodeDraw:
    """What one episode's weather draw gave (for info and rendering)."""

    scenario: int  # index into the config's scenario list
    weather: Weather  # mean conditions with the drawn directions


class EpisodeWeather:
    """Draws and holds the weather of N ships: ``env`` (N, len(ENVIRONMENT)) is each ship's present input."""

    def __init__(self, scenarios: list[ScenarioConfig], model: ShipModel, spec: WeatherSpec, n_ships: int, dt: float) -> None:
        self.scenarios = scenarios
        self.spec = spec
        self.means = [resolve_weather(sc, model) for sc in scenarios]
        self.gusty = [sc.wind.enabled and sc.wind.gusts for sc in scenarios]
        self.spectra = [sc.wind.gust_spectrum for sc in scenarios]
        w = np.ones(len(scenarios)) if spec.weights is None else np.asarray(spec.weights, dtype=float)
        self.cumulative = np.cumsum(w / w.sum())
        self.beaufort = np.array([-1 if sc.beaufort is None else sc.beaufort for sc in scenarios])
        self.gusts = PhasorGusts(n_ships, spec.gust_components, dt) if any(self.gusty) else None
        self.env = np.tile(self.means[0].environment(1), (n_ships, 1))
        self.scenario = np.zeros(n_ships, dtype=int)
        self.draws: list[EpisodeDraw | None] = [None] * n_ships

    def check_fixed(self, fixed: dict | None) -> None:
        """Raise ValueError for a fixed-weather mapping with unknown keys, an unknown scenario or a non-finite angle."""
        if fixed is None:
            return
        if not isinstance(fixed, dict):
            raise ValueError(f"reset option 'weather': expected a mapping with keys from {FIXED_KEYS} (or None), "
                             f"got {type(fixed).__name__}")
        unknown = sorted(set(fixed) - set(FIXED_KEYS))
        if unknown:
            raise ValueError(f"reset option 'weather': unknown keys {unknown}; {did_you_mean(unknown[0], FIXED_KEYS)}"
                             f"expected some of {FIXED_KEYS}")
        names = [sc.name for sc in self.scenarios]
        if "scenario" in fixed and fixed["scenario"] not in names:
            raise ValueError(f"reset option 'weather.scenario': {fixed['scenario']!r} is not one of this config's "
                             f"scenarios {names}")
        for key in _DIRECTIONS:
            if key in fixed and not _finite_number(fixed[key]):
                raise ValueError(f"reset option 'weather.{key}': expected a finite angle in degrees, got {fixed[key]!r}")

    def reset(self, ship: int, rng: np.random.Generator, fixed: dict | None = None) -> EpisodeDraw:
        """Draw ship ``ship``'s episode weather from ``rng`` (then apply ``fixed``, checked by ``check_fixed``) and set
        its environment row to t = 0."""
        k = int(np.searchsorted(self.cumulative, rng.random(), side="right"))
        k = min(k, len(self.scenarios) - 1)
        directions = {}
        if self.spec.random_directions:
            wind_from = rng.uniform(0.0, 2.0 * math.pi)
            spread = math.radians(self.spec.wave_spread_deg)
            wave_from = (wind_from + rng.uniform(-spread, spread)) % (2.0 * math.pi)
            directions = {"wind_from": wind_from, "wave_from": wave_from, "current_from": rng.uniform(0.0, 2.0 * math.pi)}
        if fixed:
            if "scenario" in fixed:
                k = [sc.name for sc in self.scenarios].index(fixed["scenario"])
            directions.update({_DIRECTIONS[key]: math.radians(float(fixed[key]) % 360.0) for key in _DIRECTIONS if key in fixed})
        weather = dataclasses.replace(self.means[k], **directions)
        self.env[ship] = weather.environment(1)[0]
        self.scenario[ship] = k
        if self.gusts is not None:
            self.gusts.reset(ship, weather.wind_speed, self.gusty[k], rng, self.spectra[k])
            self.env[ship, ENV_IDX["wind_speed"]] = self.gusts.speed_of(ship)
        draw = EpisodeDraw(k, weather)
        self.draws[ship] = draw
        return draw

    def advance(self) -> None:
        """Move every ship's weather on by one control interval (the gusts; mean conditions are steady)."""
        if self.gusts is not None:
            self.gusts.advance()
            self.env[:, ENV_IDX["wind_speed"]] = self.gusts.speed()
