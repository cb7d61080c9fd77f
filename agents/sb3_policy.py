"""A learned policy as a controller: a trained stable-baselines3 model with its observation normaliser.

    # configs/agents/ppo.yaml
    controller: sb3
    description: PPO, unconstrained
    params: {policy: policies/ppo}            # a run folder (agents.training.run) or a shipped policy folder

The folder holds ``model.zip`` (SB3), ``vecnormalize.pkl`` (the VecNormalize of training: its observation
statistics normalise the observations here exactly as in training), ``config.yaml`` (the training config: the
algorithm, and the shield the policy was trained behind) and ``spaces.json`` (the observation and action
names it was trained for, and the task: ``task`` {reference, speed}; a file without it was written before the
gear's task existed, for the ship's track and the surge log). The policy reads its own observation columns by
name from the environment's (a policy trained before the environment gained columns reads the ones it knows);
a folder that lacks a file, or a policy that needs a column or action the environment lacks, is a ConfigError
naming the file and what differs. ``trained_task`` says which task it learned (the benchmark's note).

params: ``policy`` (folder; relative paths from the project root), ``deterministic`` (default true: the
mean action, as the benchmark evaluates learned policies), ``shield`` (null: as trained, on the default vessel;
or ``{enabled, margin, vessel}``), ``torch_threads`` (default 1; torch.set_num_threads is process-wide).
A shielded policy projects its rpm command with agents.shield from the same observation columns as in
training (agents.training.wrappers.ShieldVecEnv). ``shield.vessel`` names the vessel whose propeller chart and
engine rating the shield models, like the MPC's ``prediction.vessel``: default ``trawler`` (the nominal vessel
the policies trained on; a real shield knows the design data, not the plant's state in service), or ``env``
for the environment's own model (exact by construction on every variant); agents/shield.py lists what it
measures and what it assumes. A residual policy (training config ``policy.residual``, agents.residual) acts
through its base controller, built here for the environment: the model sees the observation with the base
action appended and its action is the base's plus the scaled correction, then shielded, as in training.
Decision time: the wall time of the batched forward pass (and base controller and shield) per ship, in
``last_decision_s``.
"""
from __future__ import annotations

import json
import pickle
import time
from pathlib import Path
from typing import Annotated, Any, Mapping, Optional, Sequence

import numpy as np
import yaml
from pydantic import Field

from ship.configbase import CONFIG_ROOT, ConfigError, Frozen, parse_mapping

from .base import Controller, ControllerContext
from .residual import ResidualBase, ResidualSpec
from .shield import DEFAULT_VESSEL, RpmShield, shield_model

PROJECT_ROOT = CONFIG_ROOT.parent
FILES = ("model.zip", "vecnormalize.pkl", "config.yaml", "spaces.json")
LEGACY_TASK = {"reference": "ship", "speed": "log"}  # what a spaces.json without ``task`` was trained for


class ShieldOverride(Frozen):
    """The shield of a policy: on or off, its torque margin (fraction of Q_rated) and the vessel it models."""

    enabled: bool = True
    margin: Annotated[float, Field(ge=0, lt=0.5)] = 0.05
    vessel: Annotated[str, Field(min_length=1)] = DEFAULT_VESSEL  # a configs/vessels name or path, or 'env'


class SB3PolicyParams(Frozen):
    """The ``params`` of a configs/agents YAML of kind sb3 (module docstring)."""

    policy: str
    deterministic: bool = True
    shield: Optional[ShieldOverride] = None
    torch_threads: Annotated[int, Field(ge=1)] = 1


def policy_folder(path: str) -> Path:
    """The folder of a ``policy`` param (relative paths from the project root)."""
    p = Path(path)
    return p if p.is_absolute() else PROJECT_ROOT / p


class SB3Policy(Controller):
    """A loaded SB3 policy (model + normaliser), optionally behind the rpm shield; batched over ships."""

    learned = True

    def __init__(self, context: ControllerContext, params: Mapping[str, Any] | None = None, source: str = "<dict>") -> None:
        super().__init__(context, params, source)
        self.params = parse_mapping(SB3PolicyParams, dict(params or {}), source, "sb3 policy params")
        folder = policy_folder(self.params.policy)
        missing = [f for f in FILES if not (folder / f).is_file()]
        if missing:
            raise ConfigError(f"{source}: key 'params.policy': policy folder {folder} lacks {missing} "
                              "(train one with train.py --out DIR, or give a shipped folder under policies/)")
        self.folder = folder
        self.train_config = yaml.safe_load((folder / "config.yaml").read_text())
        self._check_spaces(json.loads((folder / "spaces.json").read_text()), folder / "spaces.json")
        # before the model: a bad shield vessel or residual base fails fast
        self.shield = policy_shield(self.params.shield, self.train_config, context, source)
        self.residual = policy_residual(self.train_config, context, str(folder / "config.yaml"))
        import torch as th

        th.set_num_threads(self.params.torch_threads)
        self.model = _algorithm(self.train_config, folder / "config.yaml").load(folder / "model.zip", device="cpu")
        self._check_model_spaces(folder / "model.zip")
        with open(folder / "vecnormalize.pkl", "rb") as fh:
            self.normalizer = pickle.load(fh)
        self.projections = 0
        self.decisions = 0

    def _check_spaces(self, spaces: dict, path: Path) -> None:
        ctx = self.context
        trained_actions = tuple(spaces.get("action_names", ()))
        if trained_actions != tuple(ctx.action_names):
            raise ConfigError(f"{path}: key 'action_names': the policy was trained for {list(trained_actions)}, the "
                              f"environment has {list(ctx.action_names)}: retrain it for this environment")
        trained = tuple(spaces.get("observation_names", ()))
        missing = [name for name in trained if name not in ctx.observation_names]
        if not trained or missing:
            raise ConfigError(f"{path}: key 'observation_names': the policy was trained for {list(trained)}, the environment "
                              f"lacks {missing or 'them all'}: retrain it for this environment")
        self.columns = np.array([ctx.observation_names.index(name) for name in trained], dtype=np.intp)
        self.trained_task = dict(spaces.get("task", LEGACY_TASK))

    def _check_model_spaces(self, path: Path) -> None:
        obs, act = self.model.observation_space.shape, self.model.action_space.shape
        width = self.columns.size + (self.context.act_dim if self.residual is not None else 0)
        if obs != (width,) or act != (self.context.act_dim,):
            raise ConfigError(f"{path}: the model's observation/action shapes {obs}/{act} differ from its spaces.json's "
                              f"({width},)/({self.context.act_dim},)")

    def reset(self, n: int, seeds: Optional[Sequence[Optional[int]]] = None) -> None:
        self._check_reset(n, seeds)
        self.projections = self.decisions = 0
        if self.residual is not None:
            self.residual.reset(n, seeds)

    def reset_ships(self, ships: np.ndarray) -> None:
        if self.residual is not None:
            self.residual.reset_ships(self._check_ships(ships))

    def end_episodes(self, ended: np.ndarray) -> None:
        if self.residual is not None:
            self.residual.end_episodes(ended)

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        raw = self._check_obs(obs).astype(np.float32)
        t0 = time.perf_counter()
        own = raw[:, self.columns]
        if self.residual is not None:
            base = self.residual.act(raw, info)
            own = ResidualBase.observe(own, base)
        actions, _ = self.model.predict(self.normalizer.normalize_obs(own), deterministic=self.params.deterministic)
        actions = np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0)
        if self.residual is not None:
            actions = self.residual.combine(base, actions)
        if self.shield is not None:
            projection = self.shield.project_obs(actions, raw, self.context.scales)
            actions = projection.actions
            self.projections += int(projection.projected.sum())
        self.decisions += self.n
        self.last_decision_s = np.full(self.n, (time.perf_counter() - t0) / self.n)
        return actions

    def diagnostics(self) -> dict[str, float]:
        """The shield's projections (rpm commands lowered) and the ship-decisions they are of, since the last reset:
        counts, which the runner adds over batches (a rate would not add up)."""
        if self.shield is None:
            return {}
        return {"shield_projections": float(self.projections), "shield_decisions": float(self.decisions)}


def policy_shield(override: Optional[ShieldOverride], train_config: Any, context: ControllerContext,
                  source: str = "<dict>") -> Optional[RpmShield]:
    """The rpm shield of a policy: ``override`` (``params.shield``), or the training config's ``shield`` (enabled,
    margin) on the default vessel; None when off. Its model is ``shield_model(vessel, context.model)``."""
    trained = train_config.get("shield", {}) if isinstance(train_config, dict) else {}
    shield = override if override is not None else ShieldOverride(
        enabled=bool(trained.get("enabled", False)), margin=float(trained.get("margin", 0.05)))
    if not shield.enabled:
        return None
    model = shield_model(shield.vessel, context.model, source, "params.shield.vessel")
    return RpmShield.from_scales(model, context.scales, shield.margin)


def policy_residual(train_config: Any, context: ControllerContext, source: str = "<dict>") -> Optional[ResidualBase]:
    """The base controller of a residual policy (its training config's ``policy.residual``), built for ``context``;
    None for a policy whose action is the env's."""
    policy = train_config.get("policy", {}) if isinstance(train_config, dict) else {}
    spec = (policy or {}).get("residual")
    if spec is None:
        return None
    return ResidualBase(parse_mapping(ResidualSpec, spec, f"{source}: key 'policy.residual'", "residual policy"), context,
                        source)


def _algorithm(train_config: Any, path: Path):
    """The SB3 class of a training config (PPO-Lagrangian for PPO with a constraint)."""
    if not isinstance(train_config, dict) or train_config.get("algorithm") not in ("ppo", "sac", "td3"):
        raise ConfigError(f"{path}: key 'algorithm': expected ppo, sac or td3 (a training config written by train.py)")
    algorithm = train_config["algorithm"]
    if algorithm == "ppo" and train_config.get("constraint"):
        from .training.lagrangian import PPOLagrangian

        return PPOLagrangian
    import stable_baselines3

    return getattr(stable_baselines3, algorithm.upper())
