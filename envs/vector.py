"""``TrackKeepingVectorEnv``: N trawlers in one array step (gymnasium 1.x ``VectorEnv``), with autoreset.

    envs = TrackKeepingVectorEnv(1024)                                    # or:
    envs = gym.make_vec("trawlgym/TrackKeeping-v0", 1024, vectorization_mode="vector_entry_point")

The step is envs.core's batched step: no Python loop over ships (only the ships being reset draw their
new episode from their own generators). Seeding follows gymnasium's SyncVectorEnv: ``reset(seed=s)`` seeds
ship i with s + i (or a list of seeds, one per ship; None keeps a ship's generator), so ship i of a vector
env and a ``TrackKeepingEnv`` reset with seed s + i run the same episodes.

Autoreset (``metadata["autoreset_mode"]``):
* NEXT_STEP (default, as gymnasium's vector envs): the step after a ship's episode ended resets it and
  ignores its action; that step returns the new episode's first observation, reward 0, cost 0.
* SAME_STEP (used by the SB3 adapter): the step that ends an episode resets the ship at once and returns
  the new observation; ``info["final_obs"]`` (object array, None elsewhere) and ``info["final_info"]``
  hold the ended episode's last observation and info, under the masks ``_final_obs`` / ``_final_info``.
In both modes ``info["cost"]`` of a step is the cost of the transitions made in that step, so summing it
over all steps counts every second of overload exactly once, across resets.

``info`` is a dict of arrays (N,) with gymnasium's ``_key`` masks; ``rewards`` is a dict of arrays. The
reset-only keys (``scenario``, ``beaufort``, ``wind_from_deg``, ..., ``time_limit_s``) appear on steps that reset a
ship, masked to those ships.

Also: ``max_episode_steps`` (gymnasium's make_vec passes it) fixes the time limit in steps; ``spec.max_episode_steps``
is the longest episode the config allows; ``reset(options={"weather": [...]})`` fixes the ships' weather
(envs.weather); ``render()`` returns every ship's frame (``render_ships`` a few); the env pickles.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import observations
from .actions import action_names
from .config import ConfigError, EnvConfig, load_env_config
from .core import TrackKeepingCore
from .overlays import OverlayHost, Overlays
from .track_keeping import LimitedSpec, check_options


def config_spaces(config: EnvConfig) -> tuple[spaces.Box, spaces.Box]:
    """One ship's (observation, action) spaces under ``config``, as its environments have them, without building one:
    the observation columns (envs.observations) clipped to +-``observation.clip``, the actions (envs.actions) in [-1, 1]."""
    clip = config.observation.clip
    return (spaces.Box(-clip, clip, (len(observations.FIELDS),), dtype=np.float32),
            spaces.Box(-1.0, 1.0, (len(action_names(config.actions)),), dtype=np.float32))


# ------------------------------------------------------------------ the parts of a mixture (envs.mixture)
def check_parts(names: Sequence[str], observation_spaces: Sequence[gym.Space], action_spaces: Sequence[gym.Space],
                tasks: Sequence[dict], source: str = "<mixture>", key: str = "mixture") -> None:
    """ConfigError naming ``source``, ``<key>.<i>`` and the entry's name unless the parts have distinct names and
    the observation space, action space and task of part 0."""
    for i, name in enumerate(names):
        if name in names[:i]:
            j = list(names).index(name)
            raise ConfigError(f"{source}: key '{key}.{i}': entries {j} and {i} are both named '{name}' (each ship's "
                              f"info names its config): give one of them another name, overrides: {{name: ...}}")
    what = (("observation space", observation_spaces, "observation.clip"),
            ("action space", action_spaces, "actions.thruster"), ("task", tasks, "task"))
    for label, values, keys in what:
        for i in range(1, len(names)):
            if values[i] != values[0]:
                raise ConfigError(f"{source}: key '{key}.{i}': entry {i} ('{names[i]}') has the {label} {values[i]}, "
                                  f"entry 0 ('{names[0]}') {values[0]}: one policy drives every ship of a mixture, so "
                                  f"its entries need one observation space, action space and task (the same {keys})")


def check_configs(configs: Sequence[EnvConfig], source: str = "<mixture>", key: str = "mixture") -> None:
    """``check_parts`` on environment configs, before any environment is built (``config_spaces``)."""
    boxes = [config_spaces(c) for c in configs]
    check_parts([c.name for c in configs], [b[0] for b in boxes], [b[1] for b in boxes],
                [c.task.model_dump() for c in configs], source, key)


def with_masks(info: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """``info`` with a gymnasium ``_key`` mask beside every key (nested dicts get their own)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = with_masks(value, mask) if isinstance(value, dict) else value
        out[f"_{key}"] = mask
    return out


def _select(info: dict[str, Any], rows: np.ndarray, into: dict[str, Any]) -> None:
    """Write the values of ``info`` (arrays over the M selected ships) into the full arrays of ``into`` at ``rows``."""
    for key, value in info.items():
        if isinstance(value, dict):
            _select(value, rows, into[key])
        else:
            into[key][rows] = value


class TrackKeepingVectorEnv(OverlayHost, LimitedSpec, VectorEnv):
    """N ships of one config stepped together; see the module docstring for seeding, autoreset and info.

    ``set_overlay(name, north_m, east_m, ship=i)`` draws a path (m, earth frame) over ship i's frames, e.g. a
    controller's predicted path (envs.overlays; cleared when that ship's episode resets)."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP, "render_fps": 10}

    def __init__(self, num_envs: int = 1, config: Union[str, Path, dict, EnvConfig, None] = None,
                 autoreset_mode: Union[str, AutoresetMode] = AutoresetMode.NEXT_STEP,
                 render_mode: Optional[str] = None, preset: Optional[str] = None,
                 max_episode_steps: Optional[int] = None, **overrides: Any) -> None:
        mode = autoreset_mode if isinstance(autoreset_mode, AutoresetMode) else AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode DISABLED is not supported: use NEXT_STEP or SAME_STEP")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.metadata = dict(self.metadata, autoreset_mode=mode)
        self.autoreset_mode = mode
        self.config = load_env_config(config, preset=preset, **overrides)
        self.core = TrackKeepingCore(self.config, num_envs, max_episode_steps)
        self.num_envs = self.core.n
        self.render_mode = render_mode
        self.single_observation_space, self.single_action_space = config_spaces(self.config)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._pending = np.zeros(self.num_envs, dtype=bool)  # NEXT_STEP: ships to reset on the next step
        self._renderer = None
        self.overlays = Overlays(self.num_envs)

    # ------------------------------------------------------------------ reset
    def _seeds(self, seed: Union[int, Sequence[Optional[int]], None]) -> list[Optional[int]]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed: expected an int or {self.num_envs} seeds, got {len(seeds)}")
        return seeds

    def reset(self, *, seed: Union[int, Sequence[Optional[int]], None] = None,
              options: Optional[dict] = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every ship (seeding as described in the module docstring); ``options={"weather": [mapping or None per
        ship]}`` (or one mapping for all) fixes the weather of the episodes (envs.weather.FIXED_KEYS);
        ``options={"mirror_start": [bool per ship]}`` (or one bool) mirrors their starts (envs.track_keeping.check_options)."""
        seeds = self._seeds(seed)
        super().reset(seed=seeds[0] if isinstance(seed, (int, np.integer)) else None)
        fixed, mirror = check_options(options)
        if isinstance(fixed, dict):
            fixed = [fixed] * self.num_envs
        if mirror is not None:
            mirror = np.broadcast_to(np.asarray(mirror, dtype=bool), (self.num_envs,)) if np.ndim(mirror) == 0 else mirror
        for i, s in enumerate(seeds):
            if s is not None:
                self.core.seed(i, s)
        info = self.core.reset(np.arange(self.num_envs), None if fixed is None else list(fixed), mirror)
        self._forget()
        self._pending = np.zeros(self.num_envs, dtype=bool)
        return self.core.obs.copy(), with_masks(info, np.ones(self.num_envs, dtype=bool))

    # ------------------------------------------------------------------ step
    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One control interval for every ship, with autoreset (module docstring)."""
        actions = np.asarray(actions)
        pending = self._pending
        if pending.any():  # their actions are ignored (NEXT_STEP): do not let them fail the check
            actions = np.array(actions)  # a copy of its own dtype: core.check still refuses what is not real numbers
            if actions.ndim == 2 and actions.shape[0] == self.num_envs:
                actions[pending] = 0.0
        res = self.core.step(actions)
        reward, terminated, truncated, info = res.reward, res.terminated, res.truncated, res.info
        masked = with_masks(info, np.ones(self.num_envs, dtype=bool))
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            if pending.any():  # these ships start their new episode now instead of stepping
                rows = np.flatnonzero(pending)
                reset_info = self.core.reset(rows)
                self._forget(rows)
                _select(self.core.rest_info(rows), rows, info)
                reward[rows] = 0.0
                terminated[rows] = truncated[rows] = False
                masked.update(with_masks(_spread(reset_info, rows, self.num_envs), pending))
            self._pending = terminated | truncated
        else:  # SAME_STEP: the ships whose episode ended start the next one in this step
            done = terminated | truncated
            if done.any():
                rows = np.flatnonzero(done)
                final_obs = np.full(self.num_envs, None, dtype=object)
                for r in rows:  # gymnasium's layout: an object array of the ended ships' observations
                    final_obs[r] = res.obs[r].copy()
                reset_info = self.core.reset(rows)
                self._forget(rows)
                masked.update(final_obs=final_obs, _final_obs=done, final_info=with_masks(info, done), _final_info=done)
                masked.update(with_masks(_spread(reset_info, rows, self.num_envs), done))
        return self.core.obs, reward, terminated, truncated, masked

    def render(self) -> Optional[tuple[np.ndarray, ...]]:
        """rgb_array: the frame of every ship (gymnasium's vector convention), one frame per control interval; each
        costs one Renderer.draw (envs.render; ``python -m envs.bench`` measures it), so render a small batch, or
        ``render_ships``."""
        if self.render_mode is None:
            return None
        return self.render_ships(range(self.num_envs))

    def render_ships(self, ships) -> tuple[np.ndarray, ...]:
        """The frames of the ships ``ships`` (indices), drawn by one renderer that reuses its figure."""
        if self._renderer is None:
            from .render import Renderer

            self._renderer = Renderer(self.core, human=False, overlays=self.overlays)
        return tuple(self._renderer.draw(int(i)) for i in ships)

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        """Picklable: the renderer is left out and made again on the next render()."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state


def _spread(values: dict[str, np.ndarray], rows: np.ndarray, n: int) -> dict[str, np.ndarray]:
    """Arrays over the M ``rows`` as arrays over all n ships (zeros elsewhere)."""
    out = {}
    for key, value in values.items():
        full = np.zeros((n, *np.shape(value)[1:]), dtype=np.asarray(value).dtype)
        full[rows] = value
        out[key] = full
    return out
