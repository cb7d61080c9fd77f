"""A residual policy: a learned correction added to a scripted controller's action (the autopilot's, by default).

    # configs/train/*.yaml
    policy: {residual: {controller: autopilot, scale: 0.5}}

The env's action is ``clip(a_base + scale * clip(a_policy, -1, 1), -1, 1)``, with ``a_base`` what the base
controller (a configs/agents name or YAML of a scripted controller) would do on the same observation, and the
policy observes the env's observation with ``a_base``'s components appended (``base_rudder``, ``base_rpm``, ...).
A zero policy is the base controller, so training starts from a ship that already keeps its gear on the track and
rounds the turns (the autopilot is given the gear's path round a corner, agents.gear_path, which a memoryless
policy has to learn from a few corners a rollout), and what the network learns is what the autopilot gets wrong:
residual policy learning (Silver et al. 2018, "Residual policy learning"; Johannink et al. 2019, "Residual
reinforcement learning for robot control"). ``scale`` bounds the correction (a fraction of each action's half
range: 0.5 lets it move the rudder by 17.5 deg and the rpm by a quarter of the range either way).

The base controller knows only the bridge's knowledge (agents.base), as every controller does, so the residual
policy is one too. It is mirror-equivariant where the base is (the autopilot is), so ``base_*`` mirror as the
actions do (envs.actions.ACTION_MIRROR). One ``ResidualBase`` serves the training (agents.training.wrappers.ResidualVecEnv,
each ship restarted as its episode ends), the training's validation (agents.training.evaluation) and the
benchmark (agents.sb3_policy), so the three see the same observation and action.
"""
from __future__ import annotations

from typing import Annotated, Any, Mapping, Optional, Sequence

import numpy as np
from pydantic import Field

from ship.configbase import ConfigError, Frozen

from .base import Controller, ControllerContext


class ResidualSpec(Frozen):
    """The base controller (a configs/agents name or YAML path of a scripted controller) and the correction's bound
    (a fraction of each action component's half range)."""

    controller: Annotated[str, Field(min_length=1)] = "autopilot"
    scale: Annotated[float, Field(gt=0, le=2)] = 0.5


def base_names(action_names: Sequence[str]) -> tuple[str, ...]:
    """The observation columns a residual policy gains: the base controller's action components."""
    return tuple(f"base_{name}" for name in action_names)


class ResidualBase:
    """The base controller of a residual policy on one environment (its ``context``), batched over ships."""

    def __init__(self, spec: ResidualSpec, context: ControllerContext, source: str = "<dict>") -> None:
        from .registry import is_learned, load_spec, make

        try:
            loaded = load_spec(spec.controller)
            learned = is_learned(spec.controller)
        except (ConfigError, FileNotFoundError, KeyError) as exc:
            raise ConfigError(f"{source}: key 'policy.residual.controller': {exc}") from exc
        if learned:
            raise ConfigError(f"{source}: key 'policy.residual.controller': {spec.controller!r} is a learned policy; the "
                              "base of a residual policy is a scripted controller (e.g. autopilot)")
        self.spec = spec
        self.controller: Controller = make(loaded, context)
        if type(self.controller).reset_ships is Controller.reset_ships:
            raise ConfigError(f"{source}: key 'policy.residual.controller': {spec.controller!r} "
                              f"({type(self.controller).__name__}) cannot restart single ships (reset_ships), which "
                              "training with auto-resetting ships needs")

    def reset(self, n: int, seeds: Optional[Sequence[Optional[int]]] = None) -> None:
        self.controller.reset(n, seeds)

    def reset_ships(self, ships: np.ndarray) -> None:
        self.controller.reset_ships(ships)

    def end_episodes(self, ended: np.ndarray) -> None:
        self.controller.end_episodes(ended)

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """The base controller's actions (n, act_dim), float32 in [-1, 1]."""
        return np.clip(np.asarray(self.controller.act(obs, info), dtype=np.float32), -1.0, 1.0)

    @staticmethod
    def observe(own: np.ndarray, base: np.ndarray) -> np.ndarray:
        """The policy's observation: its own columns of the env's (n, k) and the base actions (n, act_dim)."""
        return np.concatenate([np.asarray(own, dtype=np.float32), base.astype(np.float32)], axis=1)

    def combine(self, base: np.ndarray, correction: Any) -> np.ndarray:
        """The env's action: the base action plus ``scale`` times the policy's correction (each clipped to [-1, 1])."""
        correction = np.clip(np.asarray(correction, dtype=np.float32), -1.0, 1.0)  # a NaN goes on to the env, which handles it
        return np.clip(base + np.float32(self.spec.scale) * correction, -1.0, 1.0).astype(np.float32)


__all__ = ["ResidualBase", "ResidualSpec", "base_names"]
