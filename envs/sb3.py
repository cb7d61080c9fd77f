"""A stable-baselines3 ``VecEnv`` over the batched environment, so SB3 trains on N ships in one array step.

    from envs.sb3 import TrackKeepingSB3VecEnv
    venv = TrackKeepingSB3VecEnv(64, config="trackkeeping_bf9")
    model = stable_baselines3.PPO("MlpPolicy", venv)          # episode returns logged without VecMonitor

SB3's conventions: the step that ends an episode resets that ship at once and returns the new episode's
observation (the vector env in SAME_STEP mode); ``infos[i]["terminal_observation"]`` is the ended episode's
last observation and ``infos[i]["TimeLimit.truncated"]`` says it was cut by the time limit, not terminated.
The step that ends an episode also carries ``infos[i]["episode"]`` = {"r": return, "l": length (steps),
"t": wall-clock s since the adapter was made, "cost": the episode's summed cost (s overloaded)}, the keys of
SB3's Monitor (so ``ep_info_buffer`` and the ``rollout/ep_rew_mean`` log work without a VecMonitor; a
VecMonitor on top replaces it with its own, which knows no episode cost, and warns so) and ``is_success`` (SB3's
success-rate log and EvalCallback read it at episode ends). So ``env_is_wrapped(Monitor)`` is True: SB3's
``evaluate_policy`` takes the episodes' returns and lengths from ``info["episode"]`` without the "not wrapped
with a Monitor" warning, also under VecNormalize.

Every ``infos[i]`` carries the instruments of its step (INFO_KEYS): ``cost`` (s of shaft overload),
``cross_track_m``, ``corridor_exit``, ``track_end``, ``is_success``, ``overload_time_s`` (episode so far),
``beaufort`` (of the episode the step belongs to) and ``rewards`` (each weighted reward term). SB3 wants a
list of per-ship dicts: building it is the one Python loop over ships per step, imposed by SB3's interface
(written as dict displays, the fastest Python has: about 1 ms for 1024 ships).

Rendering: ``get_images()`` draws every ship (one renderer, one frame each: ``python -m envs.bench`` times one), so
SB3's ``render()`` tiles them in a grid and ``VecVideoRecorder`` records that grid; record with a small N. Rewards are float32,
as SB3's own vector envs give them.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from . import rewards
from .config import EnvConfig
from .vector import TrackKeepingVectorEnv

INFO_KEYS = ("cost", "TimeLimit.truncated", "cross_track_m", "corridor_exit", "track_end", "is_success",
             "overload_time_s", "beaufort", "rewards")
EPISODE_KEYS = ("r", "l", "t", "cost")


def ship_infos(columns: list[list], terms: list[list]) -> list[dict[str, Any]]:
    """Per-ship info dicts from the INFO_KEYS columns (all but rewards) and the reward-term columns (rewards.TERMS)."""
    return [{"cost": c, "TimeLimit.truncated": tl, "cross_track_m": e, "corridor_exit": x, "track_end": f,
             "is_success": ok, "overload_time_s": o, "beaufort": bf,
             "rewards": {"progress": r0, "cross_track": r1, "heading": r2, "speed": r3, "rudder": r4, "rpm": r5,
                         "thruster": r6, "corridor_exit": r7, "finish": r8}}
            for c, tl, e, x, f, ok, o, bf, r0, r1, r2, r3, r4, r5, r6, r7, r8 in zip(*columns, *terms)]


class TrackKeepingSB3VecEnv(VecEnv):
    """SB3 VecEnv of ``num_envs`` ships of one config (keyword arguments as for the gym environment)."""

    def __init__(self, num_envs: int = 1, config: Union[str, Path, dict, EnvConfig, None] = None,
                 render_mode: Optional[str] = None, **overrides: Any) -> None:
        self.venv = TrackKeepingVectorEnv(num_envs, config, autoreset_mode=AutoresetMode.SAME_STEP,
                                          render_mode=render_mode, **overrides)
        self._actions: Optional[np.ndarray] = None
        self._start = time.time()
        n = self.venv.num_envs
        self._return, self._length, self._cost = np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n)
        self._beaufort = np.zeros(n, dtype=np.int64)
        self.last_info: Optional[dict[str, Any]] = None
        super().__init__(n, self.venv.single_observation_space, self.venv.single_action_space)
        self.metadata["render_fps"] = self.venv.metadata["render_fps"]  # VecVideoRecorder's frame rate

    def _episode_beaufort(self) -> np.ndarray:
        weather = self.venv.core.weather
        return weather.beaufort[weather.scenario]

    def reset(self) -> VecEnvObs:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        options = next((o for o in self._options if o), None)
        obs, info = self.venv.reset(seed=seeds, options=options)
        self.reset_infos = [{k: v[i].item() for k, v in info.items() if not k.startswith("_")} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        self._return[:], self._length[:], self._cost[:] = 0.0, 0, 0.0
        self._beaufort = self._episode_beaufort().copy()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        self.last_info = info  # the vector env's step info (arrays), for wrappers that read instruments
        dones = terminated | truncated
        self._return += reward
        self._length += 1
        self._cost += info["cost"]
        columns = [info["cost"].tolist(), (truncated & ~terminated).tolist(), info["cross_track_m"].tolist(),
                   info["corridor_exit"].tolist(), info["track_end"].tolist(), info["is_success"].tolist(),
                   info["overload_time_s"].tolist(), self._beaufort.tolist()]
        infos = ship_infos(columns, [info["rewards"][t].tolist() for t in rewards.TERMS])
        if dones.any():
            elapsed = round(time.time() - self._start, 6)
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = info["final_obs"][i]
                infos[i]["episode"] = {"r": float(self._return[i]), "l": int(self._length[i]), "t": elapsed,
                                       "cost": float(self._cost[i])}
            self._return[dones], self._length[dones], self._cost[dones] = 0.0, 0, 0.0
            self._beaufort[dones] = self._episode_beaufort()[dones]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        """A frame of every ship (SB3's render() tiles them); None for all when render_mode is not rgb_array."""
        if self.venv.render_mode is None:
            return [None] * self.num_envs
        return list(self.venv.render_ships(range(self.num_envs)))

    # attribute access: one batched env stands behind every index
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if indices is not None and len(list(self._get_indices(indices))) != self.num_envs:
            raise ValueError("set_attr: the ships share one batched environment; set attributes for all of them")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        """Whether each ship's env is wrapped in ``wrapper_class``: True for SB3's ``Monitor`` alone, whose job the
        adapter does (every episode end carries ``info["episode"]`` with the raw return, length and time, as a
        Monitor right around each ship would), so ``evaluate_policy`` reads the episodes from it, unaltered by
        the wrappers above (VecNormalize's reward scaling), and does not warn; False for any other wrapper."""
        from stable_baselines3.common.monitor import Monitor

        return [wrapper_class is Monitor for _ in self._get_indices(indices)]
