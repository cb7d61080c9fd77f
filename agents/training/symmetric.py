"""A PPO policy that is port-starboard symmetric by construction, and the observation statistics that keep it so.

The trawler, its gear and the task are mirror-symmetric about the ship's centreline (to within the propeller's
hand: the settled crab differs by about 0.1 deg between sides): mirroring the weather and the start mirrors the
whole episode (agents.mirror). A policy ought then to be *equivariant*: in the mirror image of a situation it does
the mirror image of what it does in the situation, pi(A a | M o) = pi(a | o), with M = diag(envs.observations.MIRROR)
and A = diag(envs.actions.ACTION_MIRROR) (sign flips, so M M = A A = I). An unconstrained network need not be,
and the shipped ones are not: they learnt one side better by up to 4.6 times (docs/benchmark.md, mirror pairs).

``MirrorSymmetricPolicy`` makes any actor-critic MLP equivariant by averaging it over the group {I, mirror} (Yu,
Turk and Liu 2018 ask the same mirror symmetry of a locomotion policy through a loss term, which leaves it
approximate; van der Pol et al. 2020 build such symmetries into the layers): with f the network's action mean and
v its value,

    mean(o) = (f(o) + A f(M o)) / 2,        value(o) = (v(o) + v(M o)) / 2,

and the state-independent diagonal Gaussian of PPO around the mean. Then mean(M o) = A mean(o) and value(M o) =
value(o) exactly, whatever the weights, and every episode teaches both sides. The price is one network pass on
twice the batch.

The observations reach the policy normalised by VecNormalize's running mean and variance; (M o - mu) / sigma is
M ((o - mu) / sigma) only if mu is 0 in every column M flips. ``MirroredRunningMeanStd`` updates its statistics
with every batch and its mirror image, so it is (to rounding): the statistics of the symmetric distribution the
training draws come from anyway (envs/weather.py: directions uniform, turns both ways).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import torch as th
from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd


def _signs(values: Sequence[float], size: int, what: str) -> np.ndarray:
    signs = np.asarray(values, dtype=np.float64).reshape(-1)
    if signs.size != size or not np.all(np.abs(signs) == 1.0):
        raise ValueError(f"{what}: expected {size} signs of +1 or -1 (one a component), got {list(np.ravel(values))}")
    return signs


class MirrorSymmetricPolicy(ActorCriticPolicy):
    """SB3's ActorCriticPolicy with its action mean and value symmetrised (module docstring). ``obs_mirror`` and
    ``act_mirror``: the sign of each observation and action component in the mirror image (+-1)."""

    def __init__(self, observation_space: Any, action_space: Any, lr_schedule: Any, *args: Any,
                 obs_mirror: Sequence[float] = (), act_mirror: Sequence[float] = (), **kwargs: Any) -> None:
        obs_signs = _signs(obs_mirror, int(np.prod(observation_space.shape)), "obs_mirror")
        act_signs = _signs(act_mirror, int(np.prod(action_space.shape)), "act_mirror")
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)
        if type(self.action_dist) is not DiagGaussianDistribution:
            raise ValueError(f"MirrorSymmetricPolicy needs a diagonal Gaussian (a Box action space without gSDE), "
                             f"got {type(self.action_dist).__name__}")
        self.obs_mirror, self.act_mirror = tuple(obs_signs.tolist()), tuple(act_signs.tolist())
        self.register_buffer("_obs_signs", th.as_tensor(obs_signs, dtype=th.float32))
        self.register_buffer("_act_signs", th.as_tensor(act_signs, dtype=th.float32))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return dict(super()._get_constructor_parameters(), obs_mirror=self.obs_mirror, act_mirror=self.act_mirror)

    def mean_and_value(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """The symmetrised action mean (N, act dim) and value (N, 1) of observations (N, obs dim)."""
        n = obs.shape[0]
        both = th.cat([obs, obs * self._obs_signs.to(obs.dtype)])
        features = self.extract_features(both)
        if self.share_features_extractor:
            latent_pi, latent_vf = self.mlp_extractor(features)
        else:
            latent_pi = self.mlp_extractor.forward_actor(features[0])
            latent_vf = self.mlp_extractor.forward_critic(features[1])
        mean, value = self.action_net(latent_pi), self.value_net(latent_vf)
        return 0.5 * (mean[:n] + mean[n:] * self._act_signs), 0.5 * (value[:n] + value[n:])

    def _distribution(self, mean: th.Tensor) -> Distribution:
        return self.action_dist.proba_distribution(mean, self.log_std)

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        mean, values = self.mean_and_value(obs)
        distribution = self._distribution(mean)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        return actions.reshape((-1, *self.action_space.shape)), values, log_prob

    def evaluate_actions(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        mean, values = self.mean_and_value(obs)
        distribution = self._distribution(mean)
        return values, distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs: th.Tensor) -> Distribution:
        return self._distribution(self.mean_and_value(obs)[0])

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        return self.mean_and_value(obs)[1]


class MirroredRunningMeanStd(RunningMeanStd):
    """VecNormalize's running mean and variance of the observations, updated with each batch and its mirror image
    (``signs``: envs.observations.MIRROR), so the mean of every column the mirror flips stays 0."""

    def __init__(self, signs: Sequence[float], epsilon: float = 1e-4) -> None:
        signs = np.asarray(signs, dtype=np.float64).reshape(-1)
        super().__init__(epsilon=epsilon, shape=signs.shape)
        self.signs = signs

    def update(self, arr: np.ndarray) -> None:
        arr = np.asarray(arr, dtype=np.float64)
        super().update(np.concatenate([arr, arr * self.signs]))
