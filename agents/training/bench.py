"""Training throughput: env-steps per second of the shipped training configs, learning included.

    python -m agents.training.bench --json [--configs ppo,ppo_lagrangian,sac] [--rollouts 4] [--set KEY=VALUE ...]

For each config: the model and env stack of agents.training.run (VecNormalize, the monitor, the shield when
the config has one), torch threads as the config says (default 1), one warm-up learn() of one rollout
(PPO: n_steps x n_envs env-steps; off-policy: past ``learning_starts`` so gradient steps run), then
``rollouts`` more timed, gradient steps included. One env-step is one ship advanced one 1 s interval. The
machine's load average (1 min) is reported beside the figures: the machine has 2 cores shared with other
work, and a loaded machine divides the figures accordingly.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any

import torch as th
from stable_baselines3.common.logger import Logger

from ship.cli import fail
from ship.configbase import ConfigError

from .cli import parse_set
from .config import PPOConfig, load_train_config
from .run import build_env, build_model


def throughput(name: str, rollouts: int, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Timed env-steps per second of config ``name`` with ``overrides`` (module docstring)."""
    cfg = load_train_config(name, overrides or None)
    th.set_num_threads(cfg.torch_threads)
    env, _, _ = build_env(cfg)
    model = build_model(cfg, env)
    model.set_logger(Logger(folder=None, output_formats=[]))  # a null logger: SB3's default makes <tempdir>/SB3-<date>
    if isinstance(cfg, PPOConfig):
        chunk = cfg.hyperparameters.n_steps * cfg.n_envs
        warm = chunk
    else:
        chunk = 64 * cfg.n_envs
        warm = cfg.hyperparameters.learning_starts + chunk
    model.learn(warm)
    start = time.perf_counter()
    model.learn(rollouts * chunk, reset_num_timesteps=False)
    elapsed = time.perf_counter() - start
    env.close()
    return {"steps_per_s": rollouts * chunk / elapsed, "timed_steps": rollouts * chunk, "n_envs": cfg.n_envs,
            "torch_threads": cfg.torch_threads}


def run(configs: list[str], rollouts: int, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    load0 = os.getloadavg()[0]
    out: dict[str, Any] = {f"{name}_steps_per_s": None for name in configs}
    details = {}
    for name in configs:
        details[name] = dict(throughput(name, rollouts, overrides), overrides=dict(overrides or {}))
        out[f"{name}_steps_per_s"] = details[name]["steps_per_s"]
    out.update(details=details, load_average_1min_start=load0, load_average_1min_end=os.getloadavg()[0],
               cpu_count=os.cpu_count())
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.training.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--configs", default="ppo,ppo_lagrangian,sac", help="comma-separated configs/train names")
    p.add_argument("--rollouts", type=int, default=4, help="rollouts (PPO) or 64-step chunks (off-policy) to time")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of every config timed (dotted, YAML value), e.g. --set n_envs=256")
    args = p.parse_args(argv)
    names = [n for n in args.configs.split(",") if n]
    try:
        if args.rollouts < 1:
            raise ConfigError("argument --rollouts: must be >= 1")
        overrides = parse_set(args.set)
        for name in names:
            load_train_config(name, overrides or None)
    except ConfigError as exc:
        return fail(exc)
    result = run(names, args.rollouts, overrides)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            if key != "details":
                print(f"{key:28s} {value:,.1f}" if isinstance(value, float) else f"{key:28s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
