"""One training run into a run folder: env stack, SB3 model, callbacks, learn, save; or the resume of one.

Run folder (``out``):

    config.yaml        the resolved training config (every key, defaults filled in), under a header saying the
                       timesteps requested and run (agents.training.runfolder.write_config)
    command.txt        the exact command line (one line per invocation: the first, then each --resume);
                       git.txt the revision of the first (and whether the tree had changes)
    spaces.json        observation and action names and shapes the policy was trained for, and its task
    model.zip          the final model; vecnormalize.pkl its normaliser (observation statistics)
    best/              model.zip + vecnormalize.pkl of the best validation result
    curves.csv         training curves (agents.training.callbacks.CURVE_COLUMNS), eval.csv validation rows
    monitor.csv        every training episode in stable-baselines3's Monitor format (results_plotter reads it)
    checkpoints/latest the last checkpoint (agents.training.runfolder): what train.py --resume continues from
    summary.json       steps run and requested, wall time, throughput, load average, best validation result,
                       what stopped it (stopped_by: null, wall_limit or callback) and the segments (invocations)
    tb/                TensorBoard logs (return, cost, RMS cross-track, success, multiplier; one event file, one
                       run: a resume copies the events up to its checkpoint into its own file)

The env stack: TrackKeepingSB3VecEnv (n_envs ships), or for an ``env.mixture`` one per entry side by side in a
MixtureVecEnv (envs.mixture) -> ShieldVecEnv (if the shield is on) -> ResidualVecEnv (if ``policy.residual``) ->
EpisodeMonitor -> VecNormalize (observations
and reward; the cost is read from the infos, never normalised). A mixture's validation runs each entry on its share of
the validation seeds (agents.training.config.validation_seeds).

A resume loads the checkpoint's model (SB3 ``load``, its step count with it) and normaliser, and the replay buffer
when the checkpoint has one, and learns the rest of ``timesteps`` with ``reset_num_timesteps=False``: the curves,
validation rows, monitor rows and TensorBoard steps continue the run's. The ships start fresh episodes from
seeds of their own (``resume_seeds``), not the first invocation's again.
"""
from __future__ import annotations

import csv
import json
import os
import shlex
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Optional, TextIO, Union

import numpy as np
import torch as th
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import HumanOutputFormat, Logger, TensorBoardOutputFormat
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from envs import observations
from envs.actions import action_mirror, action_names
from envs.config import EnvConfig
from envs.mixture import MixtureVecEnv
from envs.sb3 import TrackKeepingSB3VecEnv
from ship.configbase import ConfigError

from .callbacks import Carry, Checkpointer, CurveLogger, ValidationCallback, WallLimit
from .config import EnvPart, PPOConfig, SACConfig, TD3Config, env_parts, validation_seeds
from .evaluation import time_to_target
from .lagrangian import PPOLagrangian
from .symmetric import MirroredRunningMeanStd, MirrorSymmetricPolicy
from .runfolder import (MODEL_FILE, NORMALIZER_FILE, REPLAY_FILE, RESUME_OVERRIDES, ResumePoint, changed_keys,
                        check_new_run_folder, copy_best, find_resume_point, remaining_steps, restore_files,
                        write_checkpoint, write_config)
from .user_callbacks import build_user_callbacks
from .wrappers import MONITOR_FILE, EpisodeMonitor, MonitorCsv, ResidualVecEnv, ShieldVecEnv, adapters
from ..residual import base_names

AnyConfig = Union[PPOConfig, SACConfig, TD3Config]
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}


def env_config(cfg: AnyConfig) -> EnvConfig:
    """The training environment's config (the named config with the overrides merged); of a mixture, its first
    entry's (``env_parts`` gives them all)."""
    return env_parts(cfg)[0].config


def algorithm_class(cfg: AnyConfig) -> type[BaseAlgorithm]:
    """The SB3 class a config trains (PPO-Lagrangian for PPO with a constraint)."""
    if isinstance(cfg, PPOConfig):
        return PPOLagrangian if cfg.constraint is not None else PPO
    return SAC if isinstance(cfg, SACConfig) else TD3


def build_base(cfg: AnyConfig, n_envs: Optional[int] = None, source: str = "<training config>"):
    """The training ships' VecEnv: one TrackKeepingSB3VecEnv of n_envs (or ``n_envs``) ships, or for a mixture a
    MixtureVecEnv of one per entry (its ships fixed by the entries: ``n_envs`` must then be None or their sum)."""
    parts = env_parts(cfg, source)
    if cfg.env.mixture is None:
        return TrackKeepingSB3VecEnv(n_envs or cfg.n_envs, parts[0].config)
    if n_envs is not None and n_envs != cfg.n_envs:
        raise ConfigError(f"{source}: key 'n_envs': a mixture's ships are its entries' ({cfg.n_envs}), not {n_envs}")
    return MixtureVecEnv([TrackKeepingSB3VecEnv(p.ships, p.config) for p in parts], source, "env.mixture")


def build_env(cfg: AnyConfig, n_envs: Optional[int] = None, normalizer: Optional[Path] = None):
    """(VecNormalize-wrapped env, EpisodeMonitor, ShieldVecEnv or None) for a config; ``normalizer``: a saved
    vecnormalize.pkl whose statistics go on (a resumed run) instead of fresh ones."""
    base = build_base(cfg, n_envs)
    shield = ShieldVecEnv(base, cfg.shield.margin) if cfg.shield.enabled else None
    below = shield if shield is not None else base
    if cfg.policy.residual is not None:
        below = ResidualVecEnv(below, cfg.policy.residual)
    monitor = EpisodeMonitor(below, cfg.evaluation.settle_s)
    if normalizer is not None:
        return VecNormalize.load(str(normalizer), monitor), monitor, shield
    gamma = cfg.hyperparameters.gamma
    norm = VecNormalize(monitor, norm_obs=cfg.normalize.observations, norm_reward=cfg.normalize.rewards,
                        clip_obs=cfg.normalize.clip_obs, clip_reward=cfg.normalize.clip_reward, gamma=gamma)
    if cfg.policy.mirror_symmetric:
        norm.obs_rms = MirroredRunningMeanStd(observation_mirror(cfg))
    return norm, monitor, shield


def observation_mirror(cfg: AnyConfig) -> tuple[float, ...]:
    """The sign of each of the policy's observation columns in the mirror image: the env's (envs.observations.MIRROR),
    and a residual policy's base actions as actions mirror."""
    signs = tuple(observations.MIRROR)
    if cfg.policy.residual is not None:
        signs += action_mirror(action_names(env_config(cfg).actions))
    return signs


def build_model(cfg: AnyConfig, env, tensorboard_log: Optional[str] = None) -> BaseAlgorithm:
    """The SB3 model of a config on ``env`` (seeded with cfg.seed; CPU)."""
    arch, act = list(cfg.policy.net_arch), ACTIVATIONS[cfg.policy.activation]
    hp = cfg.hyperparameters.model_dump()
    common = dict(seed=cfg.seed, device="cpu", verbose=0, tensorboard_log=tensorboard_log)
    if isinstance(cfg, PPOConfig):
        policy_kwargs: dict[str, Any] = dict(net_arch=dict(pi=arch, vf=arch), activation_fn=act,
                                             log_std_init=cfg.policy.log_std_init)
        policy: Any = "MlpPolicy"
        if cfg.policy.mirror_symmetric:
            policy = MirrorSymmetricPolicy
            policy_kwargs.update(obs_mirror=list(observation_mirror(cfg)),
                                 act_mirror=list(action_mirror(action_names(env_config(cfg).actions))))
        kwargs = dict(policy_kwargs=policy_kwargs, **hp, **common)
        if cfg.constraint is not None:
            return PPOLagrangian(policy, env, constraint=cfg.constraint, cost_net_arch=arch, **kwargs)
        return PPO(policy, env, **kwargs)
    if cfg.policy.mirror_symmetric:
        raise ConfigError(f"key 'policy.mirror_symmetric': PPO's policies only (agents.training.symmetric), not "
                          f"{type(cfg).__name__.removesuffix('Config')}'s")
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


def write_run_header(out: Path, cfg: AnyConfig, command: str, env_cfg: EnvConfig, act_names: tuple[str, ...],
                     mixture: Optional[list[EnvPart]] = None) -> None:
    """config.yaml, command.txt, git.txt and spaces.json of a new run folder (``mixture``: its entries, whose
    spaces and task are ``env_cfg``'s, the first's)."""
    out.mkdir(parents=True, exist_ok=True)
    write_config(out, cfg.model_dump(mode="json"), 0, "running")
    (out / "command.txt").write_text(command + "\n")
    (out / "git.txt").write_text(json.dumps(git_revision(), indent=1) + "\n")
    spaces = {"observation_names": list(observations.NAMES), "action_names": list(act_names),
              "observation_clip": env_cfg.observation.clip, "env_config": env_cfg.name,
              "task": env_cfg.task.model_dump(mode="json")}
    if cfg.policy.residual is not None:  # the policy's observation: observation_names, then these
        spaces["residual"] = dict(cfg.policy.residual.model_dump(mode="json"), base_names=list(base_names(act_names)))
    if mixture is not None:
        spaces["env_config"] = "mixture"
        spaces["mixture"] = [{"env_config": p.name, "ships": p.ships} for p in mixture]
    (out / "spaces.json").write_text(json.dumps(spaces, indent=1) + "\n")


def resume_seeds(seed: int, timesteps: int) -> tuple[int, int]:
    """(generator seed < 2**32, first ship seed >= 2**32) of a run resumed at ``timesteps``: fresh episodes rather
    than the first invocation's again, and never a seed a config or benchmark suite names (all below 2**32)."""
    rng, ships = np.random.SeedSequence([int(seed), int(timesteps)]).generate_state(2)
    return int(rng), (int(ships) + 1) << 32


def load_model(cfg: AnyConfig, env: VecNormalize, point: ResumePoint) -> BaseAlgorithm:
    """The model of a resume point on ``env`` (its step count with it), reseeded, with its replay buffer if saved."""
    model = algorithm_class(cfg).load(point.folder / MODEL_FILE, env=env, device="cpu")
    rng_seed, ship_seed = resume_seeds(cfg.seed, point.timesteps)
    model.set_random_seed(rng_seed)
    env.seed(ship_seed)
    if isinstance(model, OffPolicyAlgorithm):
        if point.replay_buffer is not None:
            model.load_replay_buffer(point.replay_buffer)
        else:
            warnings.warn(f"{point.folder} holds no {REPLAY_FILE} (checkpoint.replay_buffer was false, or the run "
                          f"predates checkpoints): the resumed {type(model).__name__} starts with an empty replay buffer")
    return model


class _RunTensorBoard(TensorBoardOutputFormat):
    """SB3's TensorBoard output into a run's event folder. On a resume (``keep_until``: the checkpoint's step), the
    events the run logged up to its checkpoint are copied into the new event file and the old files removed, so that
    the folder holds one file with the run's events in order and none of those logged past the checkpoint.

    TensorBoard's own ``purge_step`` is not used: it purges only events read before it, and event files are read in
    the order of their names, which does not follow time when two invocations start in the same second."""

    def __init__(self, folder: str, keep_until: Optional[int] = None) -> None:  # noqa: super().__init__ has no keep_until
        from torch.utils.tensorboard import SummaryWriter

        old = event_files(folder) if keep_until is not None else []
        kept = [e for path in old for e in read_events(path) if e.step <= keep_until]
        self.writer = SummaryWriter(log_dir=folder)  # as TensorBoardOutputFormat.__init__ does
        for event in kept:
            self.writer.file_writer.add_event(event, walltime=event.wall_time)
        self.writer.flush()
        for path in old:
            path.unlink()
        self._is_closed = False


def event_files(folder: Union[str, Path]) -> list[Path]:
    """The TensorBoard event files in ``folder``, oldest first (by the wall time of their first event)."""
    paths = [p for p in Path(folder).glob("*tfevents*") if p.is_file()]
    return sorted(paths, key=lambda p: next((e.wall_time for e in read_events(p)), 0.0))


def read_events(path: Path) -> list[Any]:
    """The events of TensorBoard event file ``path`` as written (its file-version header left out; the raw loader,
    since the plain one migrates scalars to tensor summaries, which EventAccumulator.Scalars no longer finds)."""
    from tensorboard.backend.event_processing.event_file_loader import RawEventFileLoader
    from tensorboard.compat.proto.event_pb2 import Event

    events = (Event.FromString(record) for record in RawEventFileLoader(str(path)).Load())
    return [e for e in events if not e.HasField("file_version")]


def run_logger(folder: Path, console: Optional[TextIO], keep_until: Optional[int] = None) -> Logger:
    """SB3's logger of a run: TensorBoard into ``folder`` (one event file for the whole run: a resume copies the
    events up to its checkpoint, ``keep_until``, into its new file) and, given a stream, SB3's console table (format
    "stdout") at every dump."""
    formats: list[Any] = [_RunTensorBoard(str(folder), keep_until)]
    if console is not None:
        formats.append(HumanOutputFormat(console))
    return Logger(folder=str(folder), output_formats=formats)


class Segment:
    """This invocation's part of a run: its command, start, git revision and clock, and the run's state so far."""

    def __init__(self, command: str, point: Optional[ResumePoint]) -> None:
        state = point.state if point is not None else {}
        self.command, self.start = command, int(state.get("timesteps", 0))
        self.before_s = float(state.get("wall_s", 0.0))
        self.previous = list(state.get("segments", []))
        self.git = git_revision().get("revision")
        self.t0, self.t_end = time.perf_counter(), None

    def begin(self) -> None:
        self.t0 = time.perf_counter()

    def end(self) -> None:
        """Stop the clock (learning is over: the final saves are not training time)."""
        self.t_end = time.perf_counter()

    def elapsed_s(self) -> float:
        """Training time of this invocation so far, s."""
        return (self.t_end if self.t_end is not None else time.perf_counter()) - self.t0

    def segments(self, timesteps: int, stopped_by: Optional[str] = None) -> list[dict[str, Any]]:
        """The run's invocations, this one last (up to ``timesteps``)."""
        return [*self.previous, {"command": self.command, "git": self.git, "start_timesteps": self.start,
                                 "end_timesteps": int(timesteps), "wall_s": self.elapsed_s(), "stopped_by": stopped_by}]


def carry_of(point: Optional[ResumePoint]) -> Carry:
    """What the callbacks carry over from a resume point (nothing for a new run)."""
    if point is None:
        return Carry()
    s = point.state
    return Carry(append=True, elapsed_s=float(s.get("wall_s", 0.0)), best=s.get("best_validation"),
                 best_timesteps=int(s.get("best_timesteps") or 0))


def prepare_folder(out: Path, cfg: AnyConfig, command: str, point: Optional[ResumePoint], base) -> None:
    """A new run's header files, or a resumed run's folder put back to its checkpoint and its command recorded
    (``base``: the training ships' TrackKeepingSB3VecEnv or MixtureVecEnv)."""
    if point is None:
        first = adapters(base)[0][1].venv
        write_run_header(out, cfg, command, first.config, tuple(first.core.actions.names),
                         env_parts(cfg) if cfg.env.mixture is not None else None)
        return
    restore_files(point)
    with open(out / "command.txt", "a") as fh:
        fh.write(command + "\n")
    write_config(out, cfg.model_dump(mode="json"), point.timesteps, "running")


def train_run(cfg: AnyConfig, out: Union[str, Path], command: Optional[str] = None, progress_bar: bool = False,
              log_every_steps: Optional[int] = None, console: Optional[TextIO] = None,
              resume: bool = False) -> dict[str, Any]:
    """Train ``cfg`` into the run folder ``out`` (missing or empty), or with ``resume`` continue the run there up
    to ``cfg.timesteps`` in all; returns the summary (also written to summary.json). ``console``: a stream for
    SB3's console log (None: none). A folder that cannot take the run raises ConfigError before anything is written."""
    out = Path(out)
    point = find_resume_point(out) if resume else None
    if point is None:
        check_new_run_folder(out)
    elif changed := changed_keys(point, cfg.model_dump(mode="json")):
        raise ConfigError(f"resume of {out}: the config differs from its config.yaml in {changed}; only "
                          f"{list(RESUME_OVERRIDES)} may change")
    steps = remaining_steps(point, cfg.timesteps) if point is not None else cfg.timesteps
    user_callbacks = build_user_callbacks(cfg.callbacks, str(out / "config.yaml"))
    th.set_num_threads(cfg.torch_threads)
    command = command if command is not None else shlex.join([sys.executable, *sys.argv])
    env, monitor, shield = build_env(cfg, normalizer=point.folder / NORMALIZER_FILE if point is not None else None)
    prepare_folder(out, cfg, command, point, monitor.base)
    parts = env_parts(cfg)
    monitor.monitor_file = MonitorCsv(out / MONITOR_FILE, ",".join(p.name for p in parts))
    model = build_model(cfg, env) if point is None else load_model(cfg, env, point)
    model.set_logger(run_logger(out / "tb", console, point.timesteps if point is not None else None))
    segment, carry = Segment(command, point), carry_of(point)
    every = log_every_steps or (cfg.hyperparameters.n_steps * cfg.n_envs if isinstance(cfg, PPOConfig) else 64 * cfg.n_envs)
    curves = CurveLogger(monitor, out / "curves.csv", every, shield, carry)
    ev = cfg.evaluation
    limit = cost_limit_of(cfg)
    validation = ValidationCallback([(p.name, p.config, seeds) for p, seeds in zip(parts, validation_seeds(cfg))],
                                    ev.every_steps, out / "eval.csv", out / "best", env,
                                    cfg.shield.margin if cfg.shield.enabled else None, limit, ev.settle_s,
                                    lambda folder: save_policy(model, env, folder), carry, cfg.policy.residual)
    replay = isinstance(model, OffPolicyAlgorithm) and cfg.checkpoint.replay_buffer

    def state(stopped_by: Optional[str] = None) -> dict[str, Any]:
        return {"timesteps": int(model.num_timesteps), "wall_s": segment.before_s + segment.elapsed_s(),
                "best_timesteps": validation.best_timesteps, "best_validation": validation.best,
                "rows": {"curves.csv": curves.rows.count, "eval.csv": validation.rows.count,
                         MONITOR_FILE: monitor.monitor_file.count},
                "replay_buffer": replay, "segments": segment.segments(model.num_timesteps, stopped_by)}

    def save_state(folder: Path) -> None:
        save_policy(model, env, folder)
        if replay:
            model.save_replay_buffer(folder / REPLAY_FILE)
        copy_best(out, folder)

    def checkpoint(stopped_by: Optional[str] = None, status: str = "running") -> None:
        write_checkpoint(out, save_state, state(stopped_by))
        write_config(out, cfg.model_dump(mode="json"), int(model.num_timesteps), status)

    callbacks = [curves, validation]
    if cfg.checkpoint.every_steps is not None:
        callbacks.append(Checkpointer(cfg.checkpoint.every_steps, checkpoint))
    wall_limit = WallLimit(cfg.wall_limit_s)
    load0 = os.getloadavg()
    segment.begin()
    model.learn(steps, callback=CallbackList([*callbacks, wall_limit, *user_callbacks]), progress_bar=progress_bar,
                reset_num_timesteps=point is None)
    segment.end()
    curves.flush()
    stopped_by = "wall_limit" if wall_limit.stopped else ("callback" if model.num_timesteps < cfg.timesteps else None)
    save_policy(model, env, out)
    checkpoint(stopped_by, stopped_by or "finished")
    summary = run_summary(cfg, model, state(stopped_by), validation, point, load0)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    model.logger.close()
    env.close()
    return summary


def cost_limit_of(cfg: AnyConfig) -> Optional[float]:
    """The constraint's cost limit (s over rated an episode) of a PPO-Lagrangian config; None for the others."""
    return cfg.constraint.cost_limit if isinstance(cfg, PPOConfig) and cfg.constraint is not None else None


def run_summary(cfg: AnyConfig, model: BaseAlgorithm, state: dict[str, Any], validation: ValidationCallback,
                point: Optional[ResumePoint], load0: tuple[float, float, float]) -> dict[str, Any]:
    """summary.json of a run: steps run and requested, wall time (s, all invocations), throughput (env-steps/s),
    what stopped it, the validation results and the invocations (``segments``)."""
    wall, stopped_by = state["wall_s"], state["segments"][-1]["stopped_by"]
    summary = {"algorithm": algorithm_class(cfg).__name__, "timesteps": state["timesteps"],
               "timesteps_requested": cfg.timesteps, "wall_s": wall, "steps_per_s": state["timesteps"] / wall,
               "torch_threads": cfg.torch_threads, "n_envs": cfg.n_envs, "seed": cfg.seed,
               "stopped_by_wall_limit": stopped_by == "wall_limit", "stopped_by": stopped_by,
               "load_average_start": list(load0), "load_average_end": list(os.getloadavg()),
               "best_timesteps": validation.best_timesteps, "best_validation": validation.best,
               "final_validation": validation.history[-1] if validation.history else None,
               "resumed_from": point.timesteps if point is not None else None,
               "replay_buffer_saved": state["replay_buffer"], "segments": state["segments"]}
    limit = cost_limit_of(cfg)
    with open(validation.rows.path, newline="") as fh:
        summary["time_to_target"] = time_to_target(csv.DictReader(fh), cfg.evaluation.target_success, limit)
    multiplier = getattr(model, "multiplier", None)
    if multiplier is not None:
        summary["final_lambda"] = multiplier.value
        summary["final_lambdas"] = multiplier.by_group()
    return summary
