"""Training-run configs (configs/train/*.yaml): validated, frozen, one class per algorithm.

    algorithm: ppo                      # ppo | sac | td3 (the discriminator: each has its own hyperparameters)
    env: {config: trackkeeping, overrides: {}}   # a configs/envs name or YAML path, and top-level overrides
    # or a task distribution: several environments side by side, each with its share of the ships (envs.mixture)
    env: {mixture: [{config: trackkeeping, ships: 32}, {config: trackkeeping_haul_turn, overrides: {...}, ships: 32}]}
    n_envs: 64                          # ships stepped together (one batched env; a mixture: its ships' sum, the default)
    timesteps: 8000000                  # env-steps (ship-intervals) of training
    wall_limit_s: null                  # or stop after this many seconds (the summary says where it stopped)
    seed: 0
    torch_threads: 1                    # torch.set_num_threads (two threads on two busy cores run ~7x slower)
    policy: {net_arch: [64, 64], activation: tanh}
    hyperparameters: {learning_rate: 3.0e-4, n_steps: 256, ...}  # the algorithm's, every key named below
    normalize: {observations: true, rewards: true}               # VecNormalize, saved with the model
    constraint: {method: lagrangian, cost_limit: 2.0, ...}       # PPO only: PPO-Lagrangian on info["cost"]
    shield: {enabled: true, margin: 0.05}                         # rpm projection onto the torque-feasible set
    evaluation: {episodes: 32, first_seed: 900000, every_steps: 500000}
    checkpoint: {every_steps: 500000, replay_buffer: true}        # RUN/checkpoints/latest, for train.py --resume RUN
    callbacks: [{entry_point: "mypackage.module:MyCallback", kwargs: {...}}]  # SB3 BaseCallbacks of one's own

Unknown keys, an unknown algorithm, a negative cost limit or a constraint on an off-policy algorithm fail at
load with the file, the dotted key and the reason (ship.configbase.ConfigError); so do a mixture whose ships do not
sum to ``n_envs`` or that has more entries than validation episodes, and (``env_parts``, which train.py runs before
anything is built) an environment that does not load, two mixture entries of one name, or entries whose observation
space, action space or task differ (``env.mixture.<i>``).

Seeds (``training_seeds``, ``validation_seeds``): the training ships start from seed .. seed + n_envs - 1 (ship i of
the vector, a mixture's entries in order) and go on with the generators those start; validation runs
evaluation.first_seed .. first_seed + episodes - 1, a mixture's entries taking consecutive shares in proportion to
their ships; a resumed run's ships take seeds above 2**32 (agents.training.run.resume_seeds). The benchmark suites'
seeds are none of these (tests/test_train_seeds.py, for every shipped config and three training seeds from its own).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import Field, field_validator, model_validator

from ..residual import ResidualSpec
from envs.config import DEFAULT_CONFIG, EnvConfig, load_env_config
from envs.vector import check_configs
from ship.configbase import ConfigError, Frozen, parse_mapping, read_yaml, resolve_config_path

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=1)]
ALGORITHMS = ("ppo", "sac", "td3")


class MixtureEntry(Frozen):
    """One environment of a mixture: a configs/envs name or YAML path, top-level overrides (``name`` among them, to
    tell two entries of one config apart), and the ships that run it."""

    config: str
    overrides: dict[str, Any] = Field(default_factory=dict)
    ships: Count


class EnvSource(Frozen):
    """The environment: a shipped env config name (configs/envs) or a YAML path, with top-level key overrides; or a
    ``mixture`` of several (envs.mixture), each with its ships. ``config`` is the default config when neither is given."""

    config: Optional[str] = None
    overrides: dict[str, Any] = Field(default_factory=dict)
    mixture: Optional[list[MixtureEntry]] = Field(default=None, min_length=1)

    @model_validator(mode="before")
    @classmethod
    def _one_form(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        if data.get("mixture") is not None:
            if data.get("config") is not None or data.get("overrides"):
                raise ValueError("give either 'config' (with 'overrides') for one environment or 'mixture' for "
                                 "several, not both")
            return data
        return data if data.get("config") is not None else {**data, "config": DEFAULT_CONFIG}


class PolicySpec(Frozen):
    """Network: hidden layer sizes (shared shape for actor and critics), activation, initial log std (PPO);
    mirror_symmetric (PPO only): the policy port-starboard equivariant by construction and the observation
    statistics symmetric (agents.training.symmetric); residual: the policy's action a correction to a scripted
    controller's (agents.residual), null: the action itself."""

    net_arch: list[Count] = Field(default_factory=lambda: [64, 64], min_length=1)
    activation: Literal["tanh", "relu"] = "tanh"
    log_std_init: float = 0.0
    mirror_symmetric: bool = False
    residual: Optional[ResidualSpec] = None


class NormalizeSpec(Frozen):
    """VecNormalize: running mean/std of observations and the discounted return (rewards); cost never normalised."""

    observations: bool = True
    rewards: bool = True
    clip_obs: Positive = 10.0
    clip_reward: Positive = 10.0


class PPOParams(Frozen):
    """stable-baselines3 PPO's hyperparameters (their SB3 meaning; n_steps per ship, batch_size in samples)."""

    learning_rate: Positive = 3e-4
    n_steps: Count = 256
    batch_size: Count = 4096
    n_epochs: Count = 10
    gamma: Annotated[float, Field(gt=0, le=1)] = 0.99
    gae_lambda: Fraction = 0.95
    clip_range: Positive = 0.2
    ent_coef: NonNegative = 0.0
    vf_coef: Positive = 0.5
    max_grad_norm: Positive = 0.5
    target_kl: Optional[Positive] = None


class OffPolicyParams(Frozen):
    """SAC/TD3 hyperparameters shared by both (SB3 meaning; train_freq and gradient_steps per vector step)."""

    learning_rate: Positive = 3e-4
    buffer_size: Count = 1_000_000
    learning_starts: Annotated[int, Field(ge=0)] = 10_000
    batch_size: Count = 256
    tau: Annotated[float, Field(gt=0, le=1)] = 0.005
    gamma: Annotated[float, Field(gt=0, le=1)] = 0.99
    train_freq: Count = 1
    gradient_steps: Count = 1


class SACParams(OffPolicyParams):
    ent_coef: Union[Literal["auto"], Positive] = "auto"


class TD3Params(OffPolicyParams):
    policy_delay: Count = 2
    target_policy_noise: NonNegative = 0.2
    target_noise_clip: NonNegative = 0.5
    action_noise_std: NonNegative = 0.1  # Gaussian exploration noise on the actions in [-1, 1]


class ConstraintSpec(Frozen):
    """PPO-Lagrangian on the episode cost (s over rated torque per episode), agents.training.lagrangian.

    method: 'lagrangian' (lambda <- max(0, lambda + lr (J_C - d)) after each rollout) or 'pid_lagrangian'
    (Stooke et al. 2020: lambda = max(0, kp e + ki int e + kd max(0, dJ_C)), e = J_C - d, with the cost
    smoothed by an EMA of factor ``ema``); integral_clip (s, PID only): the error summed into the integral clipped
    to +-integral_clip (null: unclipped). The error is bounded below by -d (a cost is never negative) but not above,
    so an unclipped integral winds up by hundreds of seconds a rollout while an untrained policy overloads the shaft
    and unwinds by at most d a rollout afterwards; integral_clip = d makes it fall as fast as it rose, the P term
    still answering a large violation at once. cost_limit d (s per episode); lambda_init; cost_gamma and
    cost_gae_lambda for the cost advantages; cost_vf_lr and cost_vf_epochs for the cost critic.
    per: 'all' (one multiplier, the constraint on the mean over every episode of the training mix) or 'beaufort'
    (one multiplier per Beaufort number of the episode's weather, each from its own episodes: the constraint held
    in each sea state, not on the average of calm and gale; issue 19 item 2).
    """

    method: Literal["lagrangian", "pid_lagrangian"] = "lagrangian"
    per: Literal["all", "beaufort"] = "all"
    cost_limit: NonNegative = 2.0
    lambda_init: NonNegative = 0.0
    lambda_lr: Positive = 0.01
    kp: NonNegative = 0.0
    ki: NonNegative = 0.01
    kd: NonNegative = 0.0
    integral_clip: Optional[Positive] = None
    ema: Fraction = 0.0
    lambda_max: Positive = 100.0
    cost_gamma: Annotated[float, Field(gt=0, le=1)] = 0.99
    cost_gae_lambda: Fraction = 0.95
    cost_vf_lr: Positive = 1e-3
    cost_vf_epochs: Count = 5


class ShieldSpec(Frozen):
    """The rpm shield (agents.training.shield): the rpm command never above the largest rpm whose quasi-steady
    propeller torque at the present inflow keeps Q / Q_rated <= 1 - margin."""

    enabled: bool = False
    margin: Annotated[float, Field(ge=0, lt=0.5)] = 0.05


class EvaluationSpec(Frozen):
    """Validation on a fixed seed set (first_seed .. first_seed + episodes - 1, never a training seed; a mixture's
    entries take consecutive shares by ships, ``validation_seeds``), every ``every_steps`` env-steps, deterministic;
    the best model is kept. settle_s: RMS cross-track after it. target_success: the success share at which a run
    counts as trained (with the mean episode cost within the constraint's limit, where there is one); the summary's
    ``time_to_target`` is the first validation that met it (issue 19 item 4)."""

    episodes: Count = 32
    first_seed: Annotated[int, Field(ge=0)] = 900_000
    every_steps: Count = 500_000
    settle_s: NonNegative = 60.0
    target_success: Fraction = 0.98


class CheckpointSpec(Frozen):
    """Periodic checkpoints (agents.training.checkpoints): every ``every_steps`` env-steps (null: only the final
    one) the model, its VecNormalize statistics, the best model so far, the row counts of the run's CSV files and,
    for SAC/TD3 with ``replay_buffer`` true, the replay buffer (buffer_size x (2 observations + action + 3) float32,
    about 170 MB at 1 M transitions) go into RUN/checkpoints/latest, replacing the previous one; the end of a run
    writes one too. ``train.py --resume RUN`` continues from it."""

    every_steps: Optional[Count] = 500_000
    replay_buffer: bool = True


ENTRY_POINT = r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$"


class CallbackSpec(Frozen):
    """A user's training callback: ``entry_point`` 'package.module:Class' of a stable-baselines3 BaseCallback
    subclass, built as ``Class(**kwargs)`` and called after the run's own callbacks (agents.training.user_callbacks;
    its module is imported from the Python path or the working directory)."""

    entry_point: str
    kwargs: dict[str, Any] = Field(default_factory=dict)

    @field_validator("entry_point")
    @classmethod
    def _entry_point_form(cls, value: str) -> str:
        if not re.match(ENTRY_POINT, value):
            raise ValueError(f"{value!r} is not an entry point of the form 'package.module:Class'")
        return value


class _TrainBase(Frozen):
    env: EnvSource = EnvSource()
    n_envs: Count = 64
    timesteps: Count = 1_000_000
    wall_limit_s: Optional[Positive] = None  # stop (and save as at the end) once training has run this long, s
    seed: Annotated[int, Field(ge=0)] = 0
    torch_threads: Count = 1
    description: str = ""
    policy: PolicySpec = PolicySpec()
    normalize: NormalizeSpec = NormalizeSpec()
    shield: ShieldSpec = ShieldSpec()
    evaluation: EvaluationSpec = EvaluationSpec()
    checkpoint: CheckpointSpec = CheckpointSpec()
    callbacks: list[CallbackSpec] = Field(default_factory=list)


class PPOConfig(_TrainBase):
    algorithm: Literal["ppo"]
    hyperparameters: PPOParams = PPOParams()
    constraint: Optional[ConstraintSpec] = None


class SACConfig(_TrainBase):
    algorithm: Literal["sac"]
    hyperparameters: SACParams = SACParams()


class TD3Config(_TrainBase):
    algorithm: Literal["td3"]
    hyperparameters: TD3Params = TD3Params()


TrainConfig = Annotated[Union[PPOConfig, SACConfig, TD3Config], Field(discriminator="algorithm")]


class _Wrapper(Frozen):
    run: TrainConfig


AnyConfig = Union[PPOConfig, SACConfig, TD3Config]


def parse_train_config(data: Any, source: str = "<dict>") -> Union[PPOConfig, SACConfig, TD3Config]:
    """Validate a training config mapping; problems raise ConfigError naming ``source``, the key and the reason."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping of training keys at the top level, got {type(data).__name__}")
    algorithm = data.get("algorithm")
    if algorithm not in ALGORITHMS:
        raise ConfigError(f"{source}: key 'algorithm': unknown algorithm {algorithm!r}, expected one of {list(ALGORITHMS)}")
    if algorithm != "ppo" and "constraint" in data:
        raise ConfigError(f"{source}: key 'constraint': constrained training is PPO-Lagrangian (algorithm ppo); "
                          f"for {algorithm} use the shield (key 'shield')")
    run = parse_mapping(_Wrapper, {"run": data}, source, "training", tags=("run", *ALGORITHMS)).run
    if run.env.mixture is not None:
        run = _mixture_ships(run, "n_envs" in data, source)
    if isinstance(run, PPOConfig):
        rollout = run.hyperparameters.n_steps * run.n_envs
        if run.hyperparameters.batch_size > rollout:
            raise ConfigError(f"{source}: key 'hyperparameters.batch_size': {run.hyperparameters.batch_size} exceeds a "
                              f"rollout's n_steps x n_envs = {rollout} samples")
    return run


def _mixture_ships(run: AnyConfig, n_envs_given: bool, source: str) -> AnyConfig:
    """A mixture's run with n_envs its ships' sum (the default; a given n_envs must be that sum), and at least one
    validation episode per entry."""
    ships = [e.ships for e in run.env.mixture]
    if n_envs_given and run.n_envs != sum(ships):
        raise ConfigError(f"{source}: key 'n_envs': {run.n_envs}, but the ships of 'env.mixture' sum to {sum(ships)} "
                          f"({' + '.join(map(str, ships))}): leave n_envs out or change the entries' ships")
    if run.evaluation.episodes < len(ships):
        raise ConfigError(f"{source}: key 'evaluation.episodes': {run.evaluation.episodes} validation episodes for "
                          f"{len(ships)} mixture entries: each entry needs one at least")
    return run.model_copy(update={"n_envs": sum(ships)})


def load_train_config(name_or_path: Union[str, Path], overrides: Optional[dict[str, Any]] = None):
    """A shipped training config (configs/train/<name>.yaml) or a YAML path, with top-level ``overrides`` merged."""
    path = resolve_config_path("train", name_or_path)
    data = read_yaml(path)
    if isinstance(data, dict) and overrides:
        data = merge(data, overrides)
    return parse_train_config(data, str(path))


def merge(base: dict, over: dict) -> dict:
    """``over`` merged into a copy of ``base``, nested mappings key by key."""
    out = dict(base)
    for key, value in over.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


@dataclass(frozen=True)
class EnvPart:
    """One environment of a training config, loaded: its config and the ships that run it."""

    name: str
    config: EnvConfig
    ships: int


def env_parts(cfg: AnyConfig, source: str = "<training config>") -> list[EnvPart]:
    """The training environments of ``cfg``: the one config with its overrides and n_envs ships, or the mixture's
    entries in order. ConfigError naming ``source`` and the key (``env`` or ``env.mixture.<i>``) for an environment that
    does not load; for a mixture also for two entries of one name or entries whose observation space, action space or
    task differ (envs.mixture.check_configs), all before any environment is built."""
    if cfg.env.mixture is None:
        entries = [("env", cfg.env.config, cfg.env.overrides, cfg.n_envs)]
    else:
        entries = [(f"env.mixture.{i}", e.config, e.overrides, e.ships) for i, e in enumerate(cfg.env.mixture)]
    parts = []
    for key, config, overrides, ships in entries:
        try:
            loaded = load_env_config(config, **overrides)
        except ConfigError as exc:
            raise ConfigError(f"{source}: key '{key}': {exc}") from None
        parts.append(EnvPart(loaded.name, loaded, ships))
    if cfg.env.mixture is not None:
        check_configs([p.config for p in parts], source, "env.mixture")
    return parts


def training_seeds(cfg: AnyConfig) -> range:
    """The seeds the training ships start from: ship i of the vector (a mixture's entries in order) seed + i."""
    return range(cfg.seed, cfg.seed + cfg.n_envs)


def validation_seeds(cfg: AnyConfig) -> list[list[int]]:
    """The validation episodes' seeds per environment (``env_parts`` order): first_seed .. first_seed + episodes - 1
    in all, consecutive, a mixture's entries taking shares in proportion to their ships (largest remainder, one at
    least each, the earlier entry first on a tie)."""
    ev = cfg.evaluation
    ships = [e.ships for e in cfg.env.mixture] if cfg.env.mixture is not None else [cfg.n_envs]
    counts = shares(ev.episodes, ships)
    starts = [ev.first_seed + sum(counts[:k]) for k in range(len(counts))]
    return [list(range(s, s + n)) for s, n in zip(starts, counts)]


def shares(total: int, weights: list[int]) -> list[int]:
    """``total`` split over ``weights``: one each, the rest in proportion (largest remainder, ties to the earlier)."""
    if total < len(weights):
        raise ValueError(f"{total} cannot give one to each of {len(weights)}")
    rest, whole = total - len(weights), sum(weights)
    quotas = [rest * w / whole for w in weights]
    counts = [int(q) for q in quotas]
    order = sorted(range(len(weights)), key=lambda k: (-(quotas[k] - counts[k]), k))
    for k in order[:rest - sum(counts)]:
        counts[k] += 1
    return [1 + c for c in counts]
