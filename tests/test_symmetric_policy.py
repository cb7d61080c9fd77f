"""The port-starboard symmetric PPO policy (agents.training.symmetric) and the mirror signs it rests on
(envs.observations.MIRROR, envs.actions.ACTION_MIRROR): the signs against the environment's own mirror image, the
policy's equivariance (and a plain policy's lack of it), the symmetric statistics, save and load."""
from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import VecNormalize

from agents.single_ship import load_policy
from agents.training.cli import main as train_main
from agents.training.config import parse_train_config
from agents.training.run import build_env, build_model
from agents.training.symmetric import MirroredRunningMeanStd, MirrorSymmetricPolicy
from envs import TrackKeepingVectorEnv, load_env_config, observations
from envs.sb3 import TrackKeepingSB3VecEnv
from envs.actions import action_mirror
from ship.configbase import ConfigError

M = np.array(observations.MIRROR)
A = np.array(action_mirror(("rudder", "rpm", "thrust_ahead", "thrust_starboard")))


WEATHER = {"scenario": "bf8", "wind_from_deg": 60.0, "wave_from_deg": 30.0, "current_from_deg": 110.0}
MIRRORED = {"scenario": "bf8", "wind_from_deg": 300.0, "wave_from_deg": 330.0, "current_from_deg": 250.0}


def _mirror_pair(config: str, mirrored_config: str, steps: int, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Observations (steps + 1, obs dim) of one ship and of its mirror image: the weather mirrored about the track
    (north), the start mirrored (the same seed), each action mirrored; the mirror image's track ``mirrored_config``."""
    runs = []
    for name, weather, mirror, a in ((config, WEATHER, False, action), (mirrored_config, MIRRORED, True, A * action)):
        venv = TrackKeepingVectorEnv(1, config=load_env_config(name))
        obs, _ = venv.reset(seed=[20], options={"weather": [weather], "mirror_start": [mirror]})  # gear 19 m off
        seen = [obs[0].copy()]
        for _ in range(steps):
            obs, *_ = venv.step(a[None])
            seen.append(obs[0].copy())
        runs.append(np.array(seen))
    return runs[0], runs[1]


def _assert_mirror_images(first: np.ndarray, second: np.ndarray) -> None:
    """Each column of ``second`` is ``first``'s with MIRROR's sign, to 0.02 plus 20 % of the largest value the column
    has had so far: the propeller's asymmetry (the settled crab differs by about 0.1 deg, and the rudder's inflow
    between sides, so a turn drifts apart by a few per cent a minute) stays inside it, a wrong sign (a column its
    own value's double apart where it is largest) does not."""
    scale = np.maximum.accumulate(np.abs(first), axis=0)
    far = np.abs(second - M * first) > 0.02 + 0.2 * scale
    assert not far.any(), [(int(t), observations.NAMES[c]) for t, c in np.argwhere(far)[:5]]


def test_the_mirror_signs_are_the_environment_s_mirror_image():
    first, second = _mirror_pair("trackkeeping", "trackkeeping", 60, np.array([0.4, 0.3, 0.2, 0.6]))
    _assert_mirror_images(first, second)
    # every flipped column but the next turns (0 on a straight line) was away from 0, so its sign was tested
    tested = (M < 0) & ~np.isin(observations.NAMES, ("next_turn", "gear_next_turn"))
    largest = np.abs(first).max(axis=0)
    assert np.all(largest[tested] > 0.1), [n for n, x, t in zip(observations.NAMES, largest, tested) if t and x <= 0.1]


def test_the_next_turns_signs_are_the_mirrored_dog_leg_s():
    first, second = _mirror_pair("trackkeeping_dogleg_starboard", "trackkeeping_dogleg_port", 30, np.array([0.1, 0.0, 0.0, 0.0]))
    _assert_mirror_images(first, second)
    for name in ("next_turn", "gear_next_turn"):
        turn = observations.NAMES.index(name)
        assert first[0, turn] == pytest.approx(60.0 / 180.0, rel=1e-4) and second[0, turn] == pytest.approx(-60.0 / 180.0, rel=1e-4)


def _tiny(symmetric: bool, algorithm: str = "ppo") -> dict:
    return {"algorithm": algorithm, "n_envs": 4, "timesteps": 4 * 64 * 2, "seed": 0,
            "env": {"config": "trackkeeping_bf8", "overrides": {"time_limit_s": 60}},
            "policy": {"net_arch": [16, 16], "mirror_symmetric": symmetric},
            "hyperparameters": {"n_steps": 64, "batch_size": 128, "n_epochs": 2}}


def _learn(symmetric: bool):
    cfg = parse_train_config(_tiny(symmetric), "<test>")
    env, _, _ = build_env(cfg)
    model = build_model(cfg, env)
    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(cfg.timesteps)
    return model, env


@pytest.fixture(scope="module")
def symmetric():
    return _learn(True)


def _mirror_gaps(policy, obs: th.Tensor) -> tuple[float, float, float]:
    """Largest |mean(M o) - A mean(o)|, |V(M o) - V(o)| and |log pi(A a | M o) - log pi(a | o)|."""
    m, a = th.as_tensor(M, dtype=th.float32), th.as_tensor(A, dtype=th.float32)
    with th.no_grad():  # SB3 hands out one distribution object per policy: read each before the next call
        dist = policy.get_distribution(obs)
        mean, actions = dist.distribution.mean.clone(), dist.get_actions()
        logp = dist.log_prob(actions)
        dist_m = policy.get_distribution(obs * m)
        mean_m, logp_m = dist_m.distribution.mean, dist_m.log_prob(actions * a)
        v, v_m = policy.predict_values(obs), policy.predict_values(obs * m)
    return ((mean_m - mean * a).abs().max().item(), (v_m - v).abs().max().item(), (logp_m - logp).abs().max().item())


def test_the_symmetric_policy_does_the_mirror_image_in_the_mirror_image(symmetric):
    model, _ = symmetric
    assert isinstance(model.policy, MirrorSymmetricPolicy)
    obs = th.as_tensor(np.random.default_rng(0).normal(size=(256, M.size)), dtype=th.float32)
    mean_gap, value_gap, logp_gap = _mirror_gaps(model.policy, obs)
    assert mean_gap < 1e-5 and value_gap < 1e-5 and logp_gap < 1e-4
    # and the symmetry is not trivial: the policy's mean is not 0 in the flipped components
    with th.no_grad():
        mean = model.policy.get_distribution(obs).distribution.mean
    assert mean[:, A < 0].abs().max().item() > 1e-3


def test_a_plain_policy_is_not_symmetric():
    model, _ = _learn(False)
    obs = th.as_tensor(np.random.default_rng(0).normal(size=(256, M.size)), dtype=th.float32)
    assert _mirror_gaps(model.policy, obs)[0] > 1e-3


def test_the_observation_statistics_are_those_of_the_data_and_its_mirror_image():
    rng = np.random.default_rng(1)
    data = rng.normal(loc=np.linspace(-2, 2, M.size), scale=np.linspace(0.5, 3, M.size), size=(500, M.size))
    stats = MirroredRunningMeanStd(M)
    for chunk in np.split(data, 5):
        stats.update(chunk)
    both = np.concatenate([data, data * M])
    np.testing.assert_allclose(stats.mean, both.mean(axis=0), atol=1e-9)
    np.testing.assert_allclose(stats.var, both.var(axis=0), rtol=1e-3)  # RunningMeanStd starts from var 1 at count 1e-4
    assert np.all(np.abs(stats.mean[M < 0]) < 1e-12)
    np.testing.assert_allclose(stats.mean[M > 0], data.mean(axis=0)[M > 0], atol=1e-9)


def test_the_symmetric_policy_survives_save_and_load(symmetric, tmp_path):
    model, env = symmetric
    model.save(tmp_path / "model.zip")
    env.save(str(tmp_path / "vecnormalize.pkl"))
    loaded = PPO.load(tmp_path / "model.zip", device="cpu")
    assert isinstance(loaded.policy, MirrorSymmetricPolicy)
    obs = np.random.default_rng(2).normal(size=(8, M.size)).astype(np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    norm = VecNormalize.load(str(tmp_path / "vecnormalize.pkl"), env.venv)
    assert isinstance(norm.obs_rms, MirroredRunningMeanStd)
    np.testing.assert_array_equal(norm.obs_rms.mean, env.obs_rms.mean)


def test_a_trained_symmetric_run_loads_as_users_load_it_and_stays_symmetric(tmp_path):
    import yaml
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(dict(_tiny(True), evaluation={"episodes": 2, "settle_s": 10})))
    assert train_main(["--config", str(tmp_path / "tiny.yaml"), "--out", str(tmp_path / "run"), "--no-progress",
                       "--quiet"]) == 0
    policy = load_policy(tmp_path / "run")
    for obs in np.random.default_rng(3).normal(size=(4, M.size)).astype(np.float32):
        np.testing.assert_allclose(policy.predict(obs * M), policy.predict(obs) * A, atol=1e-5)


def test_the_symmetric_policy_is_refused_for_sac_and_for_wrong_signs():
    cfg = parse_train_config(_tiny(True, "sac") | {"hyperparameters": {}}, "<test>")
    env, _, _ = build_env(cfg)
    with pytest.raises(ConfigError, match="policy.mirror_symmetric"):
        build_model(cfg, env)
    with pytest.raises(ValueError, match=r"^obs_mirror: expected 26 signs"):
        MirrorSymmetricPolicy(env.observation_space, env.action_space, lambda _: 1e-3, obs_mirror=[1.0] * 3,
                              act_mirror=list(A))


def _plain_parts(policy, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
    """The network's own action mean f(o) and value v(o), through SB3's modules without the symmetrisation."""
    pi, vf = policy.pi_features_extractor(obs), policy.vf_features_extractor(obs)
    return (policy.action_net(policy.mlp_extractor.forward_actor(pi)),
            policy.value_net(policy.mlp_extractor.forward_critic(vf)))


@pytest.mark.parametrize("shared", [True, False])
def test_the_mean_and_value_are_the_network_s_averaged_over_the_mirror_by_hand(shared):
    venv = VecNormalize(TrackKeepingSB3VecEnv(2, load_env_config("trackkeeping")))
    model = PPO(MirrorSymmetricPolicy, venv, n_steps=8, batch_size=16, device="cpu", seed=0,
                policy_kwargs=dict(net_arch=[16], obs_mirror=list(M), act_mirror=list(A), share_features_extractor=shared))
    policy = model.policy
    obs = th.as_tensor(np.random.default_rng(4).normal(size=(32, M.size)), dtype=th.float32)
    m, a = th.as_tensor(M, dtype=th.float32), th.as_tensor(A, dtype=th.float32)
    with th.no_grad():
        f, v = _plain_parts(policy, obs)
        f_m, v_m = _plain_parts(policy, obs * m)
        mean, value = policy.mean_and_value(obs)
        np.testing.assert_allclose(mean.numpy(), (0.5 * (f + a * f_m)).numpy(), atol=1e-6)
        np.testing.assert_allclose(value.numpy(), (0.5 * (v + v_m)).numpy(), atol=1e-6)
        # forward: deterministic gives the mean, the default samples around it; the log-probability is the
        # Gaussian's around the symmetrised mean
        assert th.equal(policy(obs, deterministic=True)[0], mean)
        sampled, values, log_prob = policy(obs)
        assert not th.allclose(sampled, mean) and th.allclose(values, value)
        std = th.exp(policy.log_std)
        expected = th.distributions.Normal(mean, std).log_prob(sampled).sum(dim=1)
        np.testing.assert_allclose(log_prob.numpy(), expected.numpy(), rtol=1e-5)


def test_the_symmetric_policy_saves_and_loads_on_its_own(symmetric, tmp_path):
    model, _ = symmetric
    model.policy.save(str(tmp_path / "policy.pth"))
    loaded = MirrorSymmetricPolicy.load(str(tmp_path / "policy.pth"))
    assert loaded.obs_mirror == tuple(M) and loaded.act_mirror == tuple(A)
    obs = np.random.default_rng(5).normal(size=(6, M.size)).astype(np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])


def test_the_symmetric_policy_refuses_what_it_cannot_mirror(symmetric):
    model, env = symmetric
    space, actions = env.observation_space, env.action_space
    with pytest.raises(ValueError, match=r"act_mirror: expected 4 signs of \+1 or -1"):
        MirrorSymmetricPolicy(space, actions, lambda _: 1e-3, obs_mirror=list(M), act_mirror=[1.0, 0.5, 1.0, 1.0])
    with pytest.raises(ValueError, match="needs a diagonal Gaussian"):
        MirrorSymmetricPolicy(space, actions, lambda _: 1e-3, obs_mirror=list(M), act_mirror=list(A), use_sde=True)


def test_the_statistics_have_one_column_an_observation_from_the_start():
    stats = MirroredRunningMeanStd(M)
    assert stats.mean.shape == stats.var.shape == (M.size,) and stats.signs.dtype == np.float64
