"""Validation rollouts during training: a policy on a fixed seed set, deterministic, one episode per ship.

The validation seeds (config ``evaluation``: first_seed .. first_seed + episodes - 1) are never training seeds
(those are seed .. seed + n_envs - 1 and the generators they start), so "best model" is chosen on held-out
episodes; the benchmark suites use their own seeds again. A training mixture is validated on each of its
environments, with its share of the seeds (agents.training.config.validation_seeds): ``validate_parts``.
"""
from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping, Optional, Sequence

import numpy as np

from envs.config import EnvConfig
from envs.vector import TrackKeepingVectorEnv

from ..base import ControllerContext, instrument_info, reset_instruments
from ..residual import ResidualBase, ResidualSpec
from ..shield import ENV, RpmShield, shield_model
from .episodes import EpisodeStats, summarise

Predict = Callable[[np.ndarray], np.ndarray]  # normalised observations (N, obs_dim) -> actions (N, act_dim)


def rollout(predict: Predict, config: EnvConfig, seeds: list[int], normalize: Optional[Callable] = None,
            shield_margin: Optional[float] = None, settle_s: float = 60.0,
            residual: Optional[ResidualSpec] = None) -> dict[str, np.ndarray]:
    """One episode per seed (ship i: TrackKeepingEnv().reset(seed=seeds[i])); per-episode statistics (episodes.FIELDS).
    With ``shield_margin`` the rpm shield of training (agents.training.wrappers.ShieldVecEnv: the env's own vessel);
    with ``residual`` the policy's action is a correction to that base controller's (agents.residual)."""
    return rollout_parts(predict, [(config, seeds)], normalize, shield_margin, settle_s, residual)[0]


def rollout_parts(predict: Predict, parts: Sequence[tuple[EnvConfig, list[int]]], normalize: Optional[Callable] = None,
                  shield_margin: Optional[float] = None, settle_s: float = 60.0,
                  residual: Optional[ResidualSpec] = None) -> list[dict[str, np.ndarray]]:
    """``rollout`` of each (config, seeds) part, stepped together: one vector env per part, one ``predict`` a step for
    the ships of every part still running (a training mixture's validation), each part shielded with its own vessel
    and, for a residual policy, with its own base controller."""
    envs = [TrackKeepingVectorEnv(len(seeds), config) for config, seeds in parts]
    shields = [RpmShield.from_scales(shield_model(ENV, env.core.model), env.core.scales, shield_margin)
               if shield_margin is not None else None for env in envs]
    bases = [ResidualBase(residual, ControllerContext.from_env(env)) if residual is not None else None for env in envs]
    obs = [env.reset(seed=list(seeds))[0] for env, (_, seeds) in zip(envs, parts)]
    instruments = [reset_instruments(env) for env in envs]
    for env, base in zip(envs, bases):
        if base is not None:
            base.reset(env.num_envs)
    stats = [EpisodeStats(env.num_envs, settle_s, env.core.dt) for env in envs]
    active = [np.ones(env.num_envs, dtype=bool) for env in envs]
    collected: list[list[tuple[np.ndarray, dict[str, np.ndarray]]]] = [[] for _ in envs]
    while any(a.any() for a in active):
        running = [k for k, a in enumerate(active) if a.any()]
        base_actions = {k: bases[k].act(obs[k], instruments[k]) for k in running if bases[k] is not None}
        batch = np.concatenate([ResidualBase.observe(obs[k], base_actions[k]) if k in base_actions else obs[k]
                                for k in running])
        actions = predict(normalize(batch) if normalize is not None else batch)
        bounds = np.cumsum([0, *(envs[k].num_envs for k in running)])
        for k, lo, hi in zip(running, bounds[:-1], bounds[1:]):
            env, act = envs[k], actions[lo:hi]
            if k in base_actions:
                act = bases[k].combine(base_actions[k], act)
            if shields[k] is not None:
                act = shields[k].project_obs(act, obs[k], env.core.scales).actions
            obs[k], reward, terminated, truncated, info = env.step(np.clip(act, -1.0, 1.0))
            instruments[k] = instrument_info(info)
            on = active[k]
            stats[k].step(reward[on], info["cost"][on], info["cross_track_m"][on], on)
            ended = on & (terminated | truncated)
            if ended.any():
                ships = np.flatnonzero(ended)
                collected[k].append((ships, stats[k].finish(ships, np.asarray(info["is_success"])[ships])))
                on &= ~ended
    for env in envs:
        env.close()
    results = []
    for env, pieces in zip(envs, collected):
        joined: dict[str, np.ndarray] = {}
        for key in pieces[0][1]:
            joined[key] = np.zeros(env.num_envs)
            for ships, result in pieces:
                joined[key][ships] = result[key]
        results.append(joined)
    return results


def validate(predict: Predict, config: EnvConfig, seeds: list[int], normalize: Optional[Callable] = None,
             shield_margin: Optional[float] = None, settle_s: float = 60.0,
             residual: Optional[ResidualSpec] = None) -> dict[str, float]:
    """Means over the validation episodes (summarise of ``rollout``)."""
    return summarise([rollout(predict, config, seeds, normalize, shield_margin, settle_s, residual)])


def validate_parts(predict: Predict, parts: Sequence[tuple[str, EnvConfig, list[int]]],
                   normalize: Optional[Callable] = None, shield_margin: Optional[float] = None,
                   settle_s: float = 60.0, residual: Optional[ResidualSpec] = None) -> dict[str, Any]:
    """Means over the validation episodes of every (name, config, seeds) part, as ``validate``; with more than one
    part also ``by_env``: each part's own means, by its name."""
    runs = rollout_parts(predict, [(config, seeds) for _, config, seeds in parts], normalize, shield_margin, settle_s,
                         residual)
    result: dict[str, Any] = summarise(runs)
    if len(parts) > 1:
        result["by_env"] = {name: summarise([run]) for (name, _, _), run in zip(parts, runs)}
    return result


def better(candidate: dict[str, float], best: Optional[dict[str, float]], cost_limit: Optional[float]) -> bool:
    """Whether a validation result beats the best so far: with a cost limit, within it first, then the return."""
    if best is None:
        return True

    def key(r: dict[str, float]) -> tuple:
        feasible = cost_limit is None or r["cost"] <= cost_limit
        return (feasible, r["return"] if feasible else -r["cost"])

    return key(candidate) > key(best)


def time_to_target(rows: Iterable[Mapping[str, Any]], success: float,
                   cost_limit: Optional[float]) -> Optional[dict[str, float]]:
    """The first validation that meets the target, from ``rows`` (eval.csv's, in order: timesteps, time_s, success,
    cost): a success share of at least ``success`` and, with a limit, a mean episode cost (s over rated) at most
    ``cost_limit``. Its env-steps and its wall time (s since the run began, training and validations, every
    invocation), or None if no validation met it."""
    for row in rows:
        ok = float(row["success"]) >= success and (cost_limit is None or float(row["cost"]) <= cost_limit)
        if ok:
            return {"timesteps": float(row["timesteps"]), "time_s": float(row["time_s"]), "success": float(row["success"]),
                    "cost": float(row["cost"])}
    return None

