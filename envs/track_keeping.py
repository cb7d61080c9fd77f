"""``TrackKeepingEnv``: one trawler keeping a trawl track in BF 6-9 weather (gymnasium 1.x ``Env``).

It is the batch of one of envs.core (DESIGN principle 2): the same step code as the vector environment.

    env = gym.make("trawlgym/TrackKeeping-v0")                       # BF 6-9, random directions
    env = gym.make("trawlgym/TrackKeeping-BF9-v0", track={"kind": "haul_turn"})  # time limit from the track
    env = gym.make("trawlgym/TrackKeeping-BF9-v0", config={"time_limit_s": 900})  # merged over the BF 9 preset
    env = gym.make("trawlgym/TrackKeeping-v0", config="my_env.yaml")  # a whole config of its own

A registered id passes its config as ``preset``; ``config`` as a mapping and every other keyword argument
(top-level config keys) are merged over it (envs.config), a config name, path or EnvConfig replaces it;
unknown keys raise ConfigError naming them. ``max_episode_steps`` fixes the time limit in control
intervals; ``spec.max_episode_steps`` is the longest episode the config allows. ``reset(options={"weather":
{...}})`` fixes an episode's weather (envs.weather). Observation and action tables: the project README.
``info`` carries ``cost`` (s of shaft overload in the step, safety-gymnasium convention; never in the
reward), ``rewards`` (each weighted reward term), ``is_success`` (at the episode end) and diagnostics
(envs.core). Environments pickle and deep-copy (the compiled plant is rebuilt on load).
"""
from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from typing import Any, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from .config import EnvConfig, load_env_config
from .core import TrackKeepingCore
from .overlays import OverlayHost, Overlays

_SHIP = np.zeros(1, dtype=np.intp)
RESET_OPTIONS = ("weather", "mirror_start")


def check_options(options: Optional[dict]) -> tuple[Optional[Any], Optional[Any]]:
    """The reset options ``weather`` (envs.weather.FIXED_KEYS) and ``mirror_start`` (a bool, or one per ship: the
    seed's start offset and heading offset drawn as usual and then negated, so that a seed's episode in weather
    mirrored about the track starts as the mirror image of the same seed's; a straight track's mirror pair is then
    exact), each None if absent; any other option is refused."""
    if not options:
        return None, None
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"reset options: unknown keys {unknown}; supported: {list(RESET_OPTIONS)}")
    mirror = options.get("mirror_start")
    if mirror is not None:
        flags = [mirror] if np.ndim(mirror) == 0 else list(mirror)
        if not all(isinstance(f, (bool, np.bool_)) for f in flags):
            raise ValueError(f"reset option 'mirror_start': expected a bool or one bool per ship, got {mirror!r}")
    return options.get("weather"), mirror


def info_row(info: dict[str, Any], i: int) -> dict[str, Any]:
    """The info of ship ``i`` from a batched info dict (arrays -> Python scalars; nested dicts likewise)."""
    return {k: info_row(v, i) if isinstance(v, dict) else v.tolist()[i] for k, v in info.items()}


class LimitedSpec:
    """``spec`` with ``max_episode_steps`` filled in from the core (gymnasium's make and make_vec set the spec
    after construction, without the limit, which only the built environment knows)."""

    core: TrackKeepingCore
    _spec: Optional[EnvSpec] = None

    @property
    def spec(self) -> Optional[EnvSpec]:
        return self._spec

    @spec.setter
    def spec(self, value: Optional[EnvSpec]) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=self.core.max_episode_steps)
        self._spec = value


class TrackKeepingEnv(OverlayHost, LimitedSpec, gym.Env[np.ndarray, np.ndarray]):
    """Track keeping with rudder, rpm and bow azimuth thruster under a shaft-overload cost (see module docstring).

    ``set_overlay(name, north_m, east_m)`` draws a path (m, earth frame) over the episode's frames, e.g. a controller's
    predicted path (envs.overlays; cleared at reset)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, config: Union[str, Path, dict, EnvConfig, None] = None, render_mode: Optional[str] = None,
                 preset: Optional[str] = None, max_episode_steps: Optional[int] = None, **overrides: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.config = load_env_config(config, preset=preset, **overrides)
        self.core = TrackKeepingCore(self.config, 1, max_episode_steps)
        self.render_mode = render_mode
        self.action_space = spaces.Box(-1.0, 1.0, (self.core.actions.dim,), dtype=np.float32)
        clip = self.config.observation.clip
        self.observation_space = spaces.Box(-clip, clip, (self.core.n_obs,), dtype=np.float32)
        self._renderer = None
        self.overlays = Overlays(1)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[np.ndarray, dict]:
        """A new episode; ``options={"weather": {...}}`` fixes its weather (envs.weather.FIXED_KEYS, any subset),
        ``options={"mirror_start": True}`` mirrors the seed's start about the track (``check_options``)."""
        super().reset(seed=seed)
        fixed, mirror = check_options(options)
        self.core.rngs[0] = self.np_random
        info = info_row(self.core.reset(_SHIP, None if fixed is None else [fixed],
                                        None if mirror is None else np.atleast_1d(mirror)), 0)
        self._forget()
        if self.render_mode == "human":
            self.render()
        return self.core.obs[0].copy(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        a = np.asarray(action)
        if a.shape != (self.core.actions.dim,):
            raise ValueError(f"action must have shape ({self.core.actions.dim},) with components {self.core.actions.names}, "
                             f"got shape {a.shape}")
        res = self.core.step(a.reshape(1, -1))
        if self.render_mode == "human":
            self.render()
        return res.obs[0], float(res.reward[0]), bool(res.terminated[0]), bool(res.truncated[0]), info_row(res.info, 0)

    def render(self) -> Optional[np.ndarray]:
        """The frame of the present state (one frame per control interval: call it after every step for a video)."""
        if self.render_mode is None:
            warnings.warn("render() called with render_mode None: pass render_mode='rgb_array' or 'human' to gym.make",
                          UserWarning, stacklevel=2)  # plain: gymnasium's logger.warn adds terminal colour codes
            return None
        if self._renderer is None:
            from .render import Renderer

            self._renderer = Renderer(self.core, human=self.render_mode == "human", overlays=self.overlays)
        frame = self._renderer.draw(0)
        return frame if self.render_mode == "rgb_array" else None

    @property
    def model(self):
        """The vessel model this env simulates (ship.model.ShipModel: hull, propulsion, gear; no weather in it)."""
        return self.core.model

    def symbolic_model(self, xp=None):
        """The CasADi bundle of this env's ship (ship.symbolic.SymbolicModel: ``dynamics`` and ``signals``
        functions, the ``substep`` and the ``control_step`` of one control interval) for a controller of one's
        own; ``xp``: the namespace (default ship.xp.casadi_ops, exact; the project's MPC predicts with
        ship.xp.smooth_casadi_ops, mpc.prediction). Built on each call (a few seconds)."""
        from ship.symbolic import build_symbolic
        from ship.xp import casadi_ops

        return build_symbolic(self.core.model, xp=casadi_ops if xp is None else xp, name="env_ship")

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        """Picklable: the renderer (matplotlib figure, window) is left out and made again on the next render()."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state
