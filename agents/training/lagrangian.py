"""PPO-Lagrangian on stable-baselines3's PPO: the episode cost ``info["cost"]`` under a limit, with a cost critic.

Constrained MDP (control.md section 4): maximise J_R subject to J_C = E[sum of cost over an episode] <= d, the
cost being the seconds the shaft torque is above rated. Lagrangian relaxation (Ray, Achiam, Amodei 2019):

* a separate cost critic V_C(s) (an MLP on the same normalised observation, its own Adam optimiser), trained
  on the cost returns of each rollout; cost advantages A_C by GAE(cost_gamma, cost_gae_lambda), with the
  time-limit truncations bootstrapped by V_C of the terminal observation, as SB3 does for the reward;
* the policy step of PPO on A = (A_R - lambda A_C) / (1 + lambda): the reward advantages of SB3's own buffer
  (VecNormalize scales the reward) and the raw cost advantages (the cost is never normalised, so d stays in
  seconds per episode), kept separate until this mix;
* the multiplier after each rollout from the measured mean cost of the episodes that ended in it
  (``Multiplier``): plain, lambda <- max(0, lambda + lr (J_C - d)), or PID (Stooke, Achiam, Abbeel 2020),
  lambda = max(0, kp e + ki I + kd max(0, J_C - J_C,prev)), I <- max(0, I + clip(e, +-integral_clip)),
  e = J_C - d; the measured cost optionally smoothed by an EMA. A rollout in which no episode ended leaves lambda where it is.
* with ``per: beaufort`` one multiplier per Beaufort number of the episode's weather (``Multipliers``): each
  updated from the episodes of its own sea state, and each step's cost advantage weighted by the multiplier of
  its episode's sea state, so the constraint holds in each BF rather than on the mean of the mix (a policy that is
  safe in BF 6 and overloads in BF 9 meets a mean limit; it cannot meet this one).

Only ``learn``'s callback (a cost recorder goes first) and ``train`` are extended; SB3's PPO does the rest.
"""
from __future__ import annotations

import warnings
import zipfile
from pathlib import Path
from typing import Any, Optional

import numpy as np
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from torch import nn

from .config import ConstraintSpec


class Multiplier:
    """The Lagrange multiplier lambda >= 0, PID form (plain Lagrangian: kp = kd = 0, ki = lr)."""

    def __init__(self, spec: ConstraintSpec) -> None:
        self.spec = spec
        if spec.method == "lagrangian":
            self.kp, self.ki, self.kd = 0.0, spec.lambda_lr, 0.0
        else:
            self.kp, self.ki, self.kd = spec.kp, spec.ki, spec.kd
        self.integral = spec.lambda_init / self.ki if self.ki > 0 else 0.0
        self.value = float(spec.lambda_init)
        self.smoothed: Optional[float] = None
        self.previous: Optional[float] = None
        self.history: list[tuple[float, float]] = []  # (measured episode cost, lambda after the update) per update

    def update(self, episode_cost: float) -> float:
        """lambda after a rollout whose ended episodes cost ``episode_cost`` (s) on average."""
        a = self.spec.ema
        self.smoothed = episode_cost if self.smoothed is None else a * self.smoothed + (1.0 - a) * episode_cost
        error = self.smoothed - self.spec.cost_limit
        clip = self.spec.integral_clip if self.spec.method == "pid_lagrangian" else None
        self.integral = max(0.0, self.integral + (error if clip is None else float(np.clip(error, -clip, clip))))
        if self.ki > 0:  # anti-windup: no integral beyond what lambda_max needs
            self.integral = min(self.integral, self.spec.lambda_max / self.ki)
        rise = 0.0 if self.previous is None else max(0.0, self.smoothed - self.previous)
        self.previous = self.smoothed
        self.value = float(min(self.spec.lambda_max, max(0.0, self.kp * error + self.ki * self.integral + self.kd * rise)))
        self.history.append((float(episode_cost), self.value))
        return self.value


ALL = -1  # the one group of ``per: all``


class Multipliers:
    """The constraint's multipliers: one (``per: all``) or one per Beaufort number (``per: beaufort``), each a
    ``Multiplier`` updated from the ended episodes of its group only; a group first seen starts at lambda_init."""

    def __init__(self, spec: ConstraintSpec, groups: Optional[dict[int, Multiplier]] = None) -> None:
        self.spec = spec
        self.groups: dict[int, Multiplier] = dict(groups or {})
        self.history: list[tuple[float, float]] = []  # (mean cost of the ended episodes, largest lambda) per update

    def group_of(self, beaufort: np.ndarray) -> np.ndarray:
        """The group of each step or episode from its Beaufort number (integers, any shape)."""
        beaufort = np.asarray(beaufort, dtype=np.int64)
        return beaufort if self.spec.per == "beaufort" else np.full_like(beaufort, ALL)

    def _multiplier(self, group: int) -> Multiplier:
        if group not in self.groups:
            self.groups[group] = Multiplier(self.spec)
        return self.groups[group]

    def update(self, beaufort: np.ndarray, costs: np.ndarray) -> None:
        """After a rollout: each group's multiplier from the mean cost (s) of its ended episodes (``beaufort`` and
        ``costs`` one entry an episode: its Beaufort number and cost); a group with no ended episode keeps its lambda."""
        groups, costs = self.group_of(beaufort), np.asarray(costs, dtype=np.float64)
        if costs.size == 0:
            return
        for group in np.unique(groups):
            self._multiplier(int(group)).update(float(costs[groups == group].mean()))
        self.history.append((float(costs.mean()), self.value))

    def values(self, beaufort: np.ndarray) -> np.ndarray:
        """lambda of each entry of ``beaufort`` (Beaufort numbers, any shape; the same shape back)."""
        groups = self.group_of(beaufort)
        out = np.empty(groups.shape, dtype=np.float64)
        for group in np.unique(groups):
            out[groups == group] = self._multiplier(int(group)).value
        return out

    @property
    def value(self) -> float:
        """The largest lambda (the binding group's; lambda_init before any update)."""
        return max((m.value for m in self.groups.values()), default=float(self.spec.lambda_init))

    def by_group(self) -> dict[str, float]:
        """Each group's lambda by name: ``all``, or ``bf6``, ``bf7``, ...; for logs and the summary."""
        return {("all" if g == ALL else f"bf{g}"): m.value for g, m in sorted(self.groups.items())}


class CostCritic(nn.Module):
    """V_C(s): an MLP from the (normalised) observation to the expected discounted cost-to-go (s)."""

    def __init__(self, obs_dim: int, hidden: list[int], activation: type[nn.Module]) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = obs_dim
        for h in hidden:
            layers += [nn.Linear(width, h), activation()]
            width = h
        layers.append(nn.Linear(width, 1))
        self.net = nn.Sequential(*layers)

    def forward(self, obs: th.Tensor) -> th.Tensor:
        return self.net(obs).squeeze(-1)


class _CostRecorder(BaseCallback):
    """Records each rollout step's cost (from the infos), the terminal cost values and the ended episodes' costs."""

    def __init__(self, algo: "PPOLagrangian") -> None:
        super().__init__()
        self.algo = algo

    def _on_rollout_start(self) -> None:
        self.algo._costs = np.zeros((self.algo.n_steps, self.algo.n_envs))
        self.algo._beaufort = np.full((self.algo.n_steps, self.algo.n_envs), ALL, dtype=np.int64)
        self.algo._ended_costs, self.algo._ended_beaufort = [], []

    def _on_step(self) -> bool:
        algo, infos, dones = self.algo, self.locals["infos"], self.locals["dones"]
        t = self.locals["n_steps"]
        cost = np.array([info["cost"] for info in infos], dtype=np.float64)
        if algo.constraint.per == "beaufort":
            if any("beaufort" not in info for info in infos):
                raise ValueError("constraint.per: beaufort needs info['beaufort'] on every step (the SB3 adapter "
                                 "envs.sb3.TrackKeepingSB3VecEnv gives it); this env's infos lack it")
            algo._beaufort[t] = [info["beaufort"] for info in infos]
        algo._episode_cost += cost
        for i in np.flatnonzero(dones):
            algo._ended_costs.append(algo._episode_cost[i])
            algo._ended_beaufort.append(algo._beaufort[t, i])  # the step's BF is that of the episode it ends
            algo._episode_cost[i] = 0.0
            info = infos[i]
            if info.get("TimeLimit.truncated", False) and info.get("terminal_observation") is not None:
                cost[i] += algo.cost_gamma * algo.cost_value(info["terminal_observation"][None])[0]
        algo._costs[t] = cost
        algo._last_dones = np.asarray(dones, dtype=np.float64)
        return True


def cost_critic_path(path: str | Path) -> Path:
    """Where ``PPOLagrangian.save(path)`` puts the cost critic: ``model.zip`` -> ``model.cost_critic.pt``."""
    zipped = Path(path) if str(path).endswith(".zip") else Path(f"{path}.zip")
    return zipped.with_suffix(".cost_critic.pt")


def _zip_has_cost_critic(path: str | Path) -> bool:
    """Whether an SB3 zip holds the cost critic (saved before it moved beside the zip)."""
    zipped = Path(path) if str(path).endswith(".zip") else Path(f"{path}.zip")
    try:
        with zipfile.ZipFile(zipped) as archive:
            return "cost_critic.pth" in archive.namelist()
    except (OSError, zipfile.BadZipFile):
        return False  # SB3's own load reports the unreadable file


class PPOLagrangian(PPO):
    """SB3 PPO with the constraint ``constraint`` (agents.training.config.ConstraintSpec) on ``info["cost"]``."""

    def __init__(self, policy: Any, env: Any, constraint: Optional[ConstraintSpec] = None,
                 cost_net_arch: Optional[list[int]] = None, **kwargs: Any) -> None:
        constraint = constraint if constraint is not None else ConstraintSpec()
        self.constraint = constraint
        self.cost_gamma = constraint.cost_gamma
        self.cost_net_arch = list(cost_net_arch or [64, 64])
        super().__init__(policy, env, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        activation = self.policy_kwargs.get("activation_fn", nn.Tanh)
        self.cost_critic = CostCritic(self.observation_space.shape[0], self.cost_net_arch, activation).to(self.device)
        self.cost_optimizer = th.optim.Adam(self.cost_critic.parameters(), lr=self.constraint.cost_vf_lr)
        # a loaded model keeps its multipliers (SB3 restores attributes first); one saved before ``per`` existed
        # holds a single Multiplier, which is the group of ``per: all``
        previous = getattr(self, "multiplier", None)
        if isinstance(previous, Multiplier):
            self.multiplier = Multipliers(self.constraint, {ALL: previous})
            self.multiplier.history = list(previous.history)
        elif previous is None:
            self.multiplier = Multipliers(self.constraint)
        self._episode_cost = np.zeros(self.n_envs)
        self._costs = np.zeros((self.n_steps, self.n_envs))
        self._beaufort = np.full((self.n_steps, self.n_envs), ALL, dtype=np.int64)  # each rollout step's episode BF
        self._ended_costs: list[float] = []
        self._ended_beaufort: list[int] = []
        self._last_dones = np.zeros(self.n_envs)
        self.last_episode_cost = float("nan")

    def cost_value(self, obs: np.ndarray) -> np.ndarray:
        """V_C of normalised observations (M, obs_dim), as numpy."""
        with th.no_grad():
            return self.cost_critic(th.as_tensor(np.asarray(obs, dtype=np.float32), device=self.device)).cpu().numpy()

    def _init_callback(self, callback, progress_bar: bool = False) -> BaseCallback:
        """SB3's callback of ``learn`` with the cost recorder in front of it (it sees every rollout step first)."""
        combined = CallbackList([_CostRecorder(self), super()._init_callback(callback, progress_bar)])
        combined.init_callback(self)
        return combined

    def _cost_advantages(self) -> tuple[np.ndarray, np.ndarray]:
        """GAE of the rollout's costs with V_C: (advantages, returns), each (n_steps, n_envs)."""
        buf = self.rollout_buffer
        obs = buf.observations.reshape(-1, buf.observations.shape[-1])
        values = self.cost_value(obs).reshape(self.n_steps, self.n_envs)
        last = self.cost_value(self._last_obs)
        gamma, lam = self.cost_gamma, self.constraint.cost_gae_lambda
        adv = np.zeros_like(values)
        running = np.zeros(self.n_envs)
        for t in reversed(range(self.n_steps)):
            if t == self.n_steps - 1:
                next_live, next_value = 1.0 - self._last_dones, last
            else:
                next_live, next_value = 1.0 - buf.episode_starts[t + 1], values[t + 1]
            delta = self._costs[t] + gamma * next_value * next_live - values[t]
            running = delta + gamma * lam * next_live * running
            adv[t] = running
        return adv, adv + values

    def _fit_cost_critic(self, returns: np.ndarray) -> float:
        """Regress V_C on the rollout's cost returns (cost_vf_epochs passes of minibatches); the last epoch's loss."""
        buf = self.rollout_buffer
        obs = th.as_tensor(buf.observations.reshape(-1, buf.observations.shape[-1]), device=self.device)
        target = th.as_tensor(returns.reshape(-1).astype(np.float32), device=self.device)
        n = target.shape[0]
        loss_sum, batches = 0.0, 0
        for _ in range(self.constraint.cost_vf_epochs):
            order = th.randperm(n, device=self.device)
            loss_sum, batches = 0.0, 0
            for start in range(0, n, self.batch_size):
                idx = order[start:start + self.batch_size]
                loss = nn.functional.mse_loss(self.cost_critic(obs[idx]), target[idx])
                self.cost_optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.cost_critic.parameters(), self.max_grad_norm)
                self.cost_optimizer.step()
                loss_sum, batches = loss_sum + loss.item(), batches + 1
        return loss_sum / max(batches, 1)

    def train(self) -> None:
        if self._ended_costs:
            self.last_episode_cost = float(np.mean(self._ended_costs))
            self.multiplier.update(self._ended_beaufort, self._ended_costs)
        lam = self.multiplier.values(self._beaufort)  # (n_steps, n_envs): each step its episode's group's lambda
        cost_adv, cost_returns = self._cost_advantages()
        buf = self.rollout_buffer
        buf.advantages = ((buf.advantages - lam * cost_adv) / (1.0 + lam)).astype(np.float32)
        super().train()
        cost_loss = self._fit_cost_critic(cost_returns)
        self.logger.record("constraint/lambda", self.multiplier.value)
        if self.constraint.per != "all":
            for name, value in self.multiplier.by_group().items():
                self.logger.record(f"constraint/lambda_{name}", value)
        self.logger.record("constraint/episode_cost", self.last_episode_cost)
        self.logger.record("constraint/cost_limit", self.constraint.cost_limit)
        self.logger.record("constraint/cost_value_loss", cost_loss)

    def save(self, path: Any, exclude: Optional[Any] = None, include: Optional[Any] = None) -> None:
        """SB3's save of the policy (``stable_baselines3.PPO.load`` reads it as a plain PPO), and the cost critic
        with its optimiser beside it in ``cost_critic_path(path)`` (a state SB3's loader would refuse in the zip)."""
        super().save(path, exclude=exclude, include=include)
        if isinstance(path, (str, Path)):
            th.save({"cost_critic": self.cost_critic.state_dict(), "cost_optimizer": self.cost_optimizer.state_dict()},
                    cost_critic_path(path))

    @classmethod
    def load(cls, path: Any, env: Any = None, device: Any = "auto", **kwargs: Any) -> "PPOLagrangian":
        """SB3's load, then the cost critic from ``cost_critic_path(path)`` if it is there. A zip saved before the
        critic moved out holds it inside and loads too; without either the cost critic starts untrained (which
        matters only to continued training) and a warning says so."""
        inside = isinstance(path, (str, Path)) and _zip_has_cost_critic(path)
        cls._zip_holds_cost_critic = inside
        try:
            model = super().load(path, env=env, device=device, **kwargs)
        finally:
            cls._zip_holds_cost_critic = False
        extra = cost_critic_path(path) if isinstance(path, (str, Path)) else None
        if extra is not None and extra.is_file():
            state = th.load(extra, map_location=model.device, weights_only=True)
            model.cost_critic.load_state_dict(state["cost_critic"])
            model.cost_optimizer.load_state_dict(state["cost_optimizer"])
        elif not inside:
            warnings.warn(f"{extra or path}: no cost critic saved with this PPO-Lagrangian: it starts untrained", stacklevel=2)
        return model

    _zip_holds_cost_critic: bool = False  # True only while ``load`` reads a zip that has the critic inside

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        """As PPO's (so the zip is a plain PPO's); with the cost critic only while loading an older zip holding it
        (SB3's ``set_parameters`` matches the zip's names against this list exactly)."""
        state_dicts, variables = super()._get_torch_save_params()
        if self._zip_holds_cost_critic:
            return state_dicts + ["cost_critic", "cost_optimizer"], variables
        return state_dicts, variables

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_costs", "_ended_costs", "_beaufort", "_ended_beaufort"]
