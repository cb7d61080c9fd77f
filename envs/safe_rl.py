"""Bridges to the safe-RL libraries (issue 20): the task with the ``(obs, reward, cost, terminated, truncated,
info)`` step of safety-gymnasium, and an OmniSafe environment class.

    from envs.safe_rl import SafetyGymnasiumStep, TrawlCMDP
    env = SafetyGymnasiumStep(gym.make("trawlgym/TrackKeeping-BF9-v0"))
    obs, info = env.reset(seed=0)
    obs, reward, cost, terminated, truncated, info = env.step(action)      # cost = info["cost"], s over rated

    cmdp = TrawlCMDP("trawlgym/TrackKeeping-BF9-v0")                       # OmniSafe's CMDP interface, torch tensors
    register_with_omnisafe()                                               # then omnisafe.Agent("PPOLag", env_id)

The cost is the environment's ``info["cost"]``: the seconds of the control interval with the engine above its
rated load (never in the reward; envs.track_keeping). OmniSafe's algorithms sum it per episode and hold the sum
under their ``cost_limit`` (seconds over rated per episode, then).

``TrawlCMDP`` follows ``omnisafe.envs.core.CMDP`` of OmniSafe 0.5 (its ``safety_gymnasium_env.SafetyGymnasiumEnv``
is the pattern): ``_support_envs`` the trawlgym ids, ``step(action: Tensor)`` -> six tensors and the info,
``reset(seed, options)`` -> (Tensor, info), ``set_seed``, ``render``, ``close``, ``max_episode_steps``, one
environment (``num_envs`` 1): the env ends its own episodes (time limit and corridor), so
``need_time_limit_wrapper`` is False, and OmniSafe's AutoReset wrapper restarts it (``need_auto_reset_wrapper``
True). OmniSafe 0.5 does not install beside this project (it pins gymnasium 0.28 through safety-gymnasium and
pandas 2.0.3): ``register_with_omnisafe`` subclasses its CMDP when it is importable, and the tests hold the class to
the interface above otherwise.
"""
from __future__ import annotations

from typing import Any, ClassVar, Optional

import gymnasium as gym
import numpy as np

from ship.configbase import ConfigError


class SafetyGymnasiumStep(gym.Wrapper):
    """A trawlgym env with safety-gymnasium's step: ``(obs, reward, cost, terminated, truncated, info)``, the cost
    ``info["cost"]`` (s over rated in the step; it stays in ``info`` too). Reset as gymnasium's."""

    def step(self, action: Any) -> tuple[np.ndarray, float, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "cost" not in info:
            raise KeyError(f"{type(self.env.unwrapped).__name__}'s step info has no 'cost': not a trawlgym env?")
        return obs, float(reward), float(info["cost"]), bool(terminated), bool(truncated), info


def trawlgym_ids() -> list[str]:
    """The registered trawlgym environment ids (gym.make names)."""
    import envs  # noqa: F401  (registers the ids)

    return sorted(env_id for env_id in gym.registry if env_id.startswith("trawlgym/"))


class TrawlCMDP:
    """OmniSafe's CMDP interface on a trawlgym id (module docstring); tensors on ``device`` (CPU by default)."""

    _support_envs: ClassVar[list[str]] = []  # filled by register_with_omnisafe / support_envs()
    need_auto_reset_wrapper: bool = True
    need_time_limit_wrapper: bool = False

    @classmethod
    def support_envs(cls) -> list[str]:
        return trawlgym_ids()

    def __init__(self, env_id: str, num_envs: int = 1, device: Any = "cpu", **kwargs: Any) -> None:
        import torch

        if env_id not in self.support_envs():
            raise ConfigError(f"TrawlCMDP: unknown env_id '{env_id}', expected one of {self.support_envs()}")
        if num_envs != 1:
            raise ConfigError(f"TrawlCMDP: num_envs must be 1 (OmniSafe's AutoReset wrapper serves one env), got {num_envs}")
        self._torch = torch
        self._device = torch.device(device)
        self._env = SafetyGymnasiumStep(gym.make(env_id, **kwargs))
        self._num_envs = 1
        self._action_space = self._env.action_space
        self._observation_space = self._env.observation_space
        self._metadata = dict(self._env.metadata)
        self._time_limit: Optional[int] = None

    @property
    def action_space(self) -> gym.spaces.Box:
        return self._action_space

    @property
    def observation_space(self) -> gym.spaces.Box:
        return self._observation_space

    @property
    def metadata(self) -> dict[str, Any]:
        return self._metadata

    @property
    def num_envs(self) -> int:
        return self._num_envs

    @property
    def time_limit(self) -> Optional[int]:
        return self._time_limit

    @property
    def max_episode_steps(self) -> Optional[int]:
        """The longest episode in control intervals (the env's own time limit)."""
        spec = self._env.unwrapped.spec
        return None if spec is None else spec.max_episode_steps

    def _tensor(self, value: Any, dtype: Any = None) -> Any:
        return self._torch.as_tensor(np.asarray(value), dtype=dtype or self._torch.float32, device=self._device)

    def step(self, action: Any) -> tuple[Any, Any, Any, Any, Any, dict[str, Any]]:
        """One control interval with ``action`` (a tensor or array in the action space, [-1, 1])."""
        array = action.detach().cpu().numpy() if hasattr(action, "detach") else np.asarray(action)
        obs, reward, cost, terminated, truncated, info = self._env.step(array.astype(np.float32).reshape(self._action_space.shape))
        t = self._tensor
        return t(obs), t(reward), t(cost), t(terminated), t(truncated), info

    def reset(self, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None) -> tuple[Any, dict[str, Any]]:
        obs, info = self._env.reset(seed=seed, options=options)
        return self._tensor(obs), info

    def set_seed(self, seed: int) -> None:
        self.reset(seed=seed)

    def render(self) -> Any:
        return self._env.render()

    def save(self) -> dict[str, Any]:
        return {}

    def close(self) -> None:
        self._env.close()


def register_with_omnisafe() -> type:
    """The OmniSafe CMDP subclass of TrawlCMDP, registered with ``omnisafe.envs.core.env_register`` (then
    ``omnisafe.Agent("PPOLag", "trawlgym/TrackKeeping-BF9-v0")`` trains on the task); ImportError if OmniSafe is
    not installed (module docstring: it does not install beside gymnasium 1.x)."""
    try:
        from omnisafe.envs.core import CMDP, env_register
    except ImportError as exc:
        raise ImportError("register_with_omnisafe needs OmniSafe (pip install omnisafe; it pins gymnasium 0.28)") from exc
    cls = type("TrawlgymOmniSafeEnv", (TrawlCMDP, CMDP), {"_support_envs": trawlgym_ids()})
    return env_register(cls)


__all__ = ["SafetyGymnasiumStep", "TrawlCMDP", "register_with_omnisafe", "trawlgym_ids"]
