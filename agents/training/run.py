"""One training run into a run folder: env stack, SB3 model, callbacks, learn, save.

Run folder (``out``):

    config.yaml        the resolved training config (every key, defaults filled in)
    command.txt        the exact command line; git.txt the revision (and whether the tree had changes)
    spaces.json        observation and action names and shapes the policy was trained for, and its task
    model.zip          the final model; vecnormalize.pkl its normaliser (observation statistics)
    best/              model.zip + vecnormalize.pkl of the best validation result
    curves.csv         training curves (agents.training.callbacks.CURVE_COLUMNS), eval.csv validation rows
    summary.json       steps, wall time, throughput, load average, best validation result
    tb/                TensorBoard logs (return, cost, RMS cross-track, success, multiplier)

The env stack: TrackKeepingSB3VecEnv (n_envs ships) -> ShieldVecEnv (if the shield is on) -> EpisodeMonitor ->
VecNormalize (observations and reward; the cost is read from the infos, never normalised).
"""
from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np
import torch as th
import yaml
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from envs import observations
from envs.config import EnvConfig, load_env_config
from envs.sb3 import TrackKeepingSB3VecEnv

from .callbacks import CurveLogger, ValidationCallback, WallLimit
from .config import PPOConfig, SACConfig, TD3Config
from .lagrangian import PPOLagrangian
from .wrappers import EpisodeMonitor, ShieldVecEnv

AnyConfig = Union[PPOConfig, SACConfig, TD3Config]
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}
MODEL_FILE, NORMALIZER_FILE = "model.zip", "vecnormalize.pkl"


def env_config(cfg: AnyConfig) -> EnvConfig:
    """The training environment's config (the named config with the overrides merged)."""
    return load_env_config(cfg.env.config, **cfg.env.overrides)


def algorithm_class(cfg: AnyConfig) -> type[BaseAlgorithm]:
    """The SB3 class a config trains (PPO-Lagrangian for PPO with a constraint)."""
    if isinstance(cfg, PPOConfig):
        return PPOLagrangian if cfg.constraint is not None else PPO
    return SAC if isinstance(cfg, SACConfig) else TD3


def build_env(cfg: AnyConfig, n_envs: Optional[int] = None):
    """(VecNormalize-wrapped env, EpisodeMonitor, ShieldVecEnv or None) for a config."""
    base = TrackKeepingSB3VecEnv(n_envs or cfg.n_envs, env_config(cfg))
    shield = ShieldVecEnv(base, cfg.shield.margin) if cfg.shield.enabled else None
    monitor = EpisodeMonitor(shield if shield is not None else base, cfg.evaluation.settle_s)
    gamma = cfg.hyperparameters.gamma
    norm = VecNormalize(monitor, norm_obs=cfg.normalize.observations, norm_reward=cfg.normalize.rewards,
                        clip_obs=cfg.normalize.clip_obs, clip_reward=cfg.normalize.clip_reward, gamma=gamma)
    return norm, monitor, shield


def build_model(cfg: AnyConfig, env, tensorboard_log: Optional[str] = None) -> BaseAlgorithm:
    """The SB3 model of a config on ``env`` (seeded with cfg.seed; CPU)."""
    arch, act = list(cfg.policy.net_arch), ACTIVATIONS[cfg.policy.activation]
    hp = cfg.hyperparameters.model_dump()
    common = dict(seed=cfg.seed, device="cpu", verbose=0, tensorboard_log=tensorboard_log)
    if isinstance(cfg, PPOConfig):
        kwargs = dict(policy_kwargs=dict(net_arch=dict(pi=arch, vf=arch), activation_fn=act,
                                         log_std_init=cfg.policy.log_std_init), **hp, **common)
        if cfg.constraint is not None:
            return PPOLagrangian("MlpPolicy", env, constraint=cfg.constraint, cost_net_arch=arch, **kwargs)
        return PPO("MlpPolicy", env, **kwargs)
    policy_kwargs = dict(net_arch=arch, activation_fn=act)
    if isinstance(cfg, SACConfig):
        return SAC("MlpPolicy", env, policy_kwargs=policy_kwargs, **hp, **common)
    noise_std = hp.pop("action_noise_std")
    dim = env.action_space.shape[0]
    noise = NormalActionNoise(np.zeros(dim), noise_std * np.ones(dim)) if noise_std > 0 else None
    return TD3("MlpPolicy", env, policy_kwargs=policy_kwargs, action_noise=noise, **hp, **common)


def git_revision() -> dict[str, Any]:
    """The checkout's revision and whether its tree had uncommitted changes (read-only git calls)."""
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        return {"revision": None, "error": str(exc)}
    return {"revision": rev, "dirty": bool(status.strip()), "changed_files": len(status.splitlines())}


def save_policy(model: BaseAlgorithm, env: VecNormalize, folder: Path) -> None:
    """model.zip and vecnormalize.pkl into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / MODEL_FILE)
    env.save(str(folder / NORMALIZER_FILE))


def write_run_header(out: Path, cfg: AnyConfig, command: str, env_cfg: EnvConfig, act_names: tuple[str, ...]) -> None:
    """config.yaml, command.txt, git.txt and spaces.json of a run folder."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False))
    (out / "command.txt").write_text(command + "\n")
    (out / "git.txt").write_text(json.dumps(git_revision(), indent=1) + "\n")
    spaces = {"observation_names": list(observations.NAMES), "action_names": list(act_names),
              "observation_clip": env_cfg.observation.clip, "env_config": env_cfg.name,
              "task": env_cfg.task.model_dump(mode="json")}
    (out / "spaces.json").write_text(json.dumps(spaces, indent=1) + "\n")


def train_run(cfg: AnyConfig, out: Union[str, Path], command: Optional[str] = None, progress_bar: bool = False,
              log_every_steps: Optional[int] = None) -> dict[str, Any]:
    """Train ``cfg`` into the run folder ``out``; returns the summary (also written to summary.json)."""
    out = Path(out)
    th.set_num_threads(cfg.torch_threads)
    command = command if command is not None else shlex.join([sys.executable, *sys.argv])
    env, monitor, shield = build_env(cfg)
    base = monitor.base
    write_run_header(out, cfg, command, base.venv.config, tuple(base.venv.core.actions.names))
    model = build_model(cfg, env)
    model.set_logger(configure(str(out / "tb"), ["tensorboard"]))
    every = log_every_steps or (cfg.hyperparameters.n_steps * cfg.n_envs if isinstance(cfg, PPOConfig) else 64 * cfg.n_envs)
    curves = CurveLogger(monitor, out / "curves.csv", every, shield)
    ev = cfg.evaluation
    limit = cfg.constraint.cost_limit if isinstance(cfg, PPOConfig) and cfg.constraint is not None else None
    validation = ValidationCallback(env_config(cfg), list(range(ev.first_seed, ev.first_seed + ev.episodes)),
                                    ev.every_steps, out / "eval.csv", out / "best", env,
                                    cfg.shield.margin if cfg.shield.enabled else None, limit, ev.settle_s,
                                    lambda folder: save_policy(model, env, folder))
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    wall_limit = WallLimit(cfg.wall_limit_s)
    model.learn(cfg.timesteps, callback=CallbackList([curves, validation, wall_limit]), progress_bar=progress_bar)
    wall = time.perf_counter() - t0
    curves.flush()
    save_policy(model, env, out)
    summary = {"algorithm": algorithm_class(cfg).__name__, "timesteps": int(model.num_timesteps), "wall_s": wall,
               "steps_per_s": model.num_timesteps / wall, "torch_threads": cfg.torch_threads, "n_envs": cfg.n_envs,
               "seed": cfg.seed, "stopped_by_wall_limit": wall_limit.stopped, "load_average_start": list(load0), "load_average_end": list(os.getloadavg()),
               "best_timesteps": validation.best_timesteps, "best_validation": validation.best,
               "final_validation": validation.history[-1] if validation.history else None}
    multiplier = getattr(model, "multiplier", None)
    if multiplier is not None:
        summary["final_lambda"] = multiplier.value
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    env.close()
    return summary
