"""Any controller in a plain Gymnasium loop: ``predict(obs, info)`` on one ``gym.make`` env (issue 20).

The project's controllers are batched (agents.base: ``reset(n, seeds)``, ``act(obs (n, obs_dim), info)``), which
is what the benchmark needs; a user with one environment wants this:

    import gymnasium as gym, envs, agents
    env = gym.make("trawlgym/TrackKeeping-BF9-v0")
    pilot = agents.controller_for(env, "mpc")            # any name of configs/agents, a YAML, a policy folder
    obs, info = env.reset(seed=1)
    while True:
        obs, reward, terminated, truncated, info = env.step(pilot.predict(obs, info))
        if terminated or truncated:
            break

``predict`` takes one observation (obs_dim,) and returns one action (act_dim,), or a batch (n, obs_dim) with a
vector env's info and returns (n, act_dim). The info of ``env.reset`` (it has no instrument keys) starts a new
episode for the controller, with the instruments of the ship at rest (``agents.base.reset_instruments``); so
does a batch of another size, or a step info whose clock went back. A controller restarts all its ships at
once: for a vector env whose ships end at different steps (autoreset), drive the batched interface as
agents.runner does, which ignores a ship once its episode has ended. ``load_policy(folder)`` is the one call that
restores a shipped or trained SB3 policy with its algorithm class, its observation normaliser and the shield it
was trained behind, so that it acts exactly as in the benchmark (tests/test_single_ship.py compares them).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Optional, Union

import numpy as np

from .base import INSTRUMENT_KEYS, Controller, ControllerContext, instrument_info, reset_instruments
from .registry import LoadedSpec, make, policy_folder_spec


class SingleShip:
    """A batched ``Controller`` driven by ``predict(obs, info)`` in a plain loop over ``env`` (module docstring).

    env: the environment the observations come from (a ``gym.make`` env, a TrackKeepingVectorEnv or a core); its
    reset instruments feed the first decision of each episode. ``controller``: built for that env's context.
    """

    def __init__(self, controller: Controller, env: Any) -> None:
        self.controller = controller
        self.env = env
        self.n = 0
        self._time_s: Optional[np.ndarray] = None

    @property
    def name(self) -> str:
        return self.controller.name

    def reset(self, n: int = 1, seed: Union[None, int, list] = None) -> None:
        """Start new episodes for ``n`` ships (``seed``: an int for one ship, a list of n, or None)."""
        seeds = [seed] * n if seed is None or isinstance(seed, (int, np.integer)) else list(seed)
        self.controller.reset(n, seeds)
        self.n = n
        self._time_s = None

    def predict(self, obs: np.ndarray, info: Optional[Mapping[str, Any]] = None) -> np.ndarray:
        """The action (act_dim,) float32 for one observation (obs_dim,), or (n, act_dim) for a batch (n, obs_dim);
        ``info`` is the env's last reset or step info (module docstring: when a new episode starts)."""
        array = np.asarray(obs, dtype=np.float64)
        single = array.ndim == 1
        batch = array[None, :] if single else array
        if batch.ndim != 2 or batch.shape[1] != self.controller.context.obs_dim:
            raise ValueError(f"{self.name}.predict: obs must have shape ({self.controller.context.obs_dim},) or "
                             f"(n, {self.controller.context.obs_dim}), got {array.shape}")
        instruments = self._instruments(info, batch.shape[0])
        actions = np.asarray(self.controller.act(batch, instruments), dtype=np.float32)
        return actions[0] if single else actions

    def _instruments(self, info: Optional[Mapping[str, Any]], n: int) -> dict[str, np.ndarray]:
        """The instrument info of this decision, resetting the controller where a new episode starts."""
        stepping = info is not None and all(key in info for key in INSTRUMENT_KEYS)
        if stepping:
            instruments = instrument_info(info)
            clock = instruments["time_s"]
            went_back = self._time_s is not None and clock.shape == self._time_s.shape and bool((clock < self._time_s).any())
            if n != self.n or went_back:
                self.reset(n)
            self._time_s = clock
            return instruments
        self.reset(n)
        instruments = reset_instruments(self.env)
        if n != next(iter(instruments.values())).shape[0]:
            raise ValueError(f"{self.name}.predict: a batch of {n} observations but the env has "
                             f"{next(iter(instruments.values())).shape[0]} ships")
        self._time_s = instruments["time_s"]
        return instruments


def controller_for(env: Any, controller: Union[str, Path, LoadedSpec] = "autopilot") -> SingleShip:
    """The controller ``controller`` (a configs/agents name, a YAML path, a policy or run folder, a LoadedSpec)
    built for ``env`` (a gym.make env, gym wrappers allowed, or a vector env), ready for ``predict(obs, info)``."""
    return SingleShip(make(controller, ControllerContext.from_env(env)), env)


def load_policy(folder: Union[str, Path], env: Any = None) -> SingleShip:
    """A shipped (policies/...) or trained (runs/...) SB3 policy in one call: algorithm class, normaliser and the
    shield of its training restored (agents.sb3_policy). ``env``: the environment it will see; default a
    ``gym.make``-style env of its training config (the config.yaml in the folder)."""
    loaded = policy_folder_spec(folder)
    if env is None:
        env = _training_env(Path(loaded.spec.params["policy"]))
    return controller_for(env, loaded)


def _training_env(folder: Path) -> Any:
    """A TrackKeepingEnv of the env config the policy in ``folder`` was trained on (its config.yaml's ``env``)."""
    from envs.config import load_env_config
    from envs.track_keeping import TrackKeepingEnv
    from ship.configbase import ConfigError, parse_mapping, read_yaml

    from .training.config import EnvSource

    path = folder / "config.yaml"
    if not path.is_file():
        raise ConfigError(f"policy folder {folder}: no config.yaml (a train.py run or a policies/ folder is expected)")
    data = read_yaml(path)
    source = parse_mapping(EnvSource, (data or {}).get("env", {}) if isinstance(data, dict) else data, f"{path}: key 'env'",
                           "environment source")
    return TrackKeepingEnv(config=load_env_config(source.config, **source.overrides))


__all__ = ["SingleShip", "controller_for", "load_policy"]
