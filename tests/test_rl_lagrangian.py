"""PPO-Lagrangian (agents/training/lagrangian.py): the multiplier's update rules by hand, the cost advantages
against a hand GAE loop, the multiplier rising when the cost exceeds the limit and falling otherwise in small
training runs (a few thousand steps), and a save/load round trip."""
from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.logger import Logger

from agents.training.config import ConstraintSpec, parse_train_config
from agents.training.lagrangian import Multiplier, Multipliers, PPOLagrangian
from agents.training.run import build_env, build_model


def test_the_plain_multiplier_steps_by_lr_times_the_excess_cost():
    m = Multiplier(ConstraintSpec(method="lagrangian", cost_limit=2.0, lambda_lr=0.1))
    # lambda <- max(0, lambda + 0.1 (J_C - 2)): 0 + 1.0 = 1.0; 1.0 - 0.2 = 0.8; 0.8 + 0.3 = 1.1; then floored at 0
    assert [m.update(c) for c in (12.0, 0.0, 5.0)] == pytest.approx([1.0, 0.8, 1.1])
    for _ in range(10):
        m.update(0.0)
    assert m.value == 0.0


def test_the_pid_multiplier_by_hand():
    m = Multiplier(ConstraintSpec(method="pid_lagrangian", cost_limit=2.0, kp=0.1, ki=0.01, kd=0.5))
    # e = J_C - 2; I <- max(0, I + e); lambda = 0.1 e + 0.01 I + 0.5 max(0, J_C - J_C,prev)
    # 12: e 10, I 10 -> 1.0 + 0.1 = 1.1;  7: e 5, I 15 -> 0.5 + 0.15 = 0.65
    # 10: e 8, I 23, rise 3 -> 0.8 + 0.23 + 1.5 = 2.53;  0: e -2, I 21 -> -0.2 + 0.21 = 0.01
    assert [m.update(c) for c in (12.0, 7.0, 10.0, 0.0)] == pytest.approx([1.1, 0.65, 2.53, 0.01])


def test_the_pid_integral_clip_makes_the_multiplier_fall_as_fast_as_it_rose():
    spec = dict(method="pid_lagrangian", cost_limit=2.0, kp=0.0, ki=0.1)
    wound, clipped = Multiplier(ConstraintSpec(**spec)), Multiplier(ConstraintSpec(**spec, integral_clip=2.0))
    # five rollouts of an untrained policy at 600 s over rated: unclipped I = 5 x 598 = 2,990 -> lambda 299 (held at
    # lambda_max 100 by the anti-windup clamp, I = 1,000); clipped I = 5 x 2 = 10 -> lambda 1.0
    for _ in range(5):
        wound.update(600.0), clipped.update(600.0)
    assert (wound.value, clipped.value) == pytest.approx((100.0, 1.0))
    # then a safe policy (cost 0, e = -2): the clipped one is back at 0 after five rollouts, the wound-up one has
    # fallen by 5 x 0.1 x 2 = 1.0 only
    for _ in range(5):
        wound.update(0.0), clipped.update(0.0)
    assert (wound.value, clipped.value) == pytest.approx((99.0, 0.0))


def test_the_integral_clip_leaves_the_plain_lagrangian_alone():
    plain = Multiplier(ConstraintSpec(method="lagrangian", cost_limit=2.0, lambda_lr=0.1, integral_clip=1.0))
    assert plain.update(12.0) == pytest.approx(1.0)  # 0.1 x (12 - 2), unclipped


def test_the_pid_multiplier_smooths_the_cost_and_starts_at_lambda_init():
    m = Multiplier(ConstraintSpec(method="pid_lagrangian", cost_limit=0.0, kp=0.0, ki=0.5, ema=0.5, lambda_init=1.0))
    assert m.value == 1.0
    # smoothed: 12, then 0.5 x 12 + 0.5 x 4 = 8; I = 1.0 / 0.5 = 2 at the start -> 14 -> 22; lambda = 0.5 I
    assert [m.update(c) for c in (12.0, 4.0)] == pytest.approx([7.0, 11.0])


def tiny(limit: float, lambda_init: float, lr: float) -> dict:
    """PPO-Lagrangian on 8 ships in BF 9 at 90-100 rpm (the shaft overloads at once), 60 s episodes, 64-step rollouts."""
    return {"algorithm": "ppo", "n_envs": 8, "timesteps": 8 * 64 * 6, "seed": 0,
            "env": {"config": "trackkeeping_bf9", "overrides": {"actions": {"rpm_range": [90, 100]}, "time_limit_s": 60}},
            "policy": {"net_arch": [16, 16]}, "hyperparameters": {"n_steps": 64, "batch_size": 256, "n_epochs": 2},
            "constraint": {"method": "lagrangian", "cost_limit": limit, "lambda_init": lambda_init, "lambda_lr": lr}}


def learn(data: dict) -> PPOLagrangian:
    cfg = parse_train_config(data, "<test>")
    env, _, _ = build_env(cfg)
    model = build_model(cfg, env)
    model.set_logger(Logger(folder=None, output_formats=[]))  # a null logger: no SB3-<date> folder in the temp dir
    model.learn(cfg.timesteps)
    return model


@pytest.fixture(scope="module")
def overloaded() -> PPOLagrangian:
    """A tiny run whose cost always exceeds the limit 0."""
    return learn(tiny(limit=0.0, lambda_init=0.0, lr=0.01))


def test_the_multiplier_rises_while_the_cost_exceeds_the_limit(overloaded):
    model = overloaded
    history = model.multiplier.history
    assert len(history) >= 4  # 60 s episodes end in every 64-step rollout after the first
    costs, lambdas = np.array(history).T
    assert np.all(costs > 0)  # overloaded from the start at 90-100 rpm in BF 9
    assert np.all(np.diff(lambdas) > 0) and lambdas[-1] > 0.1
    np.testing.assert_allclose(np.diff(np.concatenate([[0.0], lambdas])), 0.01 * costs)  # the plain rule, in training


def test_the_multiplier_falls_while_the_cost_is_within_the_limit():
    model = learn(tiny(limit=1000.0, lambda_init=5.0, lr=1e-4))
    costs, lambdas = np.array(model.multiplier.history).T
    assert np.all(costs < 1000.0)  # a 60 s episode cannot be overloaded for 1000 s
    assert lambdas[-1] > 0  # lr small enough to stay above the floor: each update is the plain rule's step down
    np.testing.assert_allclose(np.diff(np.concatenate([[5.0], lambdas])), 1e-4 * (costs - 1000.0))


def test_cost_advantages_are_the_gae_of_the_recorded_costs(overloaded):
    model = overloaded
    for p in model.cost_critic.parameters():  # V_C = 0: the advantage is the discounted (gamma lambda) cost-to-go
        p.data.zero_()
    adv, returns = model._cost_advantages()
    costs, starts = model._costs, model.rollout_buffer.episode_starts
    g = model.cost_gamma * model.constraint.cost_gae_lambda
    expected = np.zeros_like(costs)
    for ship in range(costs.shape[1]):
        acc = 0.0
        for t in reversed(range(costs.shape[0])):
            live = 1.0 - (model._last_dones[ship] if t == costs.shape[0] - 1 else starts[t + 1, ship])
            acc = costs[t, ship] + g * live * acc
            expected[t, ship] = acc
    np.testing.assert_allclose(adv, expected, rtol=1e-6)  # the critic computes in float32
    np.testing.assert_allclose(returns, expected, rtol=1e-6)


def test_save_and_load_keep_the_multiplier_and_the_cost_critic(overloaded, tmp_path):
    model = overloaded
    model.save(tmp_path / "m.zip")
    loaded = PPOLagrangian.load(tmp_path / "m.zip", device="cpu")
    assert loaded.multiplier.value == model.multiplier.value > 0
    obs = np.random.default_rng(0).normal(size=(5, model.observation_space.shape[0])).astype(np.float32)
    np.testing.assert_array_equal(loaded.cost_value(obs), model.cost_value(obs))


def test_per_beaufort_multipliers_update_each_sea_state_from_its_own_episodes():
    spec = ConstraintSpec(method="lagrangian", cost_limit=2.0, lambda_lr=0.1, lambda_init=0.5, per="beaufort")
    m = Multipliers(spec)
    # BF 6: mean cost 0 -> max(0, 0.5 + 0.1 (0 - 2)) = 0.3; BF 9: mean 12 -> 0.5 + 0.1 (12 - 2) = 1.5
    m.update([6, 9, 9], [0.0, 10.0, 14.0])
    assert m.by_group() == pytest.approx({"bf6": 0.3, "bf9": 1.5})
    # each step weighted by its own sea state's lambda; a BF not yet seen starts at lambda_init
    np.testing.assert_allclose(m.values([[6, 9], [7, 9]]), [[0.3, 1.5], [0.5, 1.5]])
    assert m.value == pytest.approx(1.5) and m.history == [pytest.approx((8.0, 1.5))]
    m.update([9], [2.0])  # only BF 9 ended: BF 6 and 7 keep theirs
    assert m.by_group() == pytest.approx({"bf6": 0.3, "bf7": 0.5, "bf9": 1.5})
    m.update([], [])  # no episode ended: nothing moves, no history entry
    assert len(m.history) == 2


def test_one_multiplier_for_all_is_the_multiplier_of_the_mean_episode_cost():
    spec = ConstraintSpec(method="pid_lagrangian", cost_limit=2.0, kp=0.1, ki=0.01, kd=0.5)
    together, single = Multipliers(spec), Multiplier(spec)
    for bfs, costs in (([6, 9], [0.0, 24.0]), ([7], [7.0]), ([8, 8, 6], [10.0, 20.0, 0.0])):
        together.update(bfs, costs)
        single.update(float(np.mean(costs)))
        assert together.value == pytest.approx(single.value)
    assert list(together.by_group()) == ["all"]
    np.testing.assert_allclose(together.values([[6, 9]]), [[single.value, single.value]])


@pytest.fixture(scope="module")
def per_beaufort() -> PPOLagrangian:
    """A tiny run in BF 6-9 (one draw an episode) at 90-100 rpm with one multiplier per BF and the limit 0."""
    data = tiny(limit=0.0, lambda_init=0.0, lr=0.01)
    data["env"]["config"] = "trackkeeping"
    data["constraint"]["per"] = "beaufort"
    return learn(data)


def test_per_beaufort_training_updates_each_sea_state_by_the_plain_rule(per_beaufort):
    groups = per_beaufort.multiplier.groups
    assert set(groups) <= {6, 7, 8, 9} and len(groups) >= 2  # 8 ships x 5 rollouts of 60 s episodes
    for bf, multiplier in groups.items():
        costs, lambdas = np.array(multiplier.history).T
        # each group's lambda moves by lr times its own episodes' mean cost (limit 0), never another group's
        np.testing.assert_allclose(np.diff(np.concatenate([[0.0], lambdas])), 0.01 * costs)
    # the last rollout's steps were weighted by their own episode's BF (the adapter's info["beaufort"])
    assert set(np.unique(per_beaufort._beaufort)) <= set(groups)


def test_per_beaufort_multipliers_survive_save_and_load_and_an_old_zip_loads_as_one_group(per_beaufort, overloaded,
                                                                                          tmp_path):
    per_beaufort.save(tmp_path / "bf.zip")
    loaded = PPOLagrangian.load(tmp_path / "bf.zip", device="cpu")
    assert loaded.multiplier.by_group() == per_beaufort.multiplier.by_group()
    old = Multiplier(overloaded.constraint)  # what a model saved before per-condition multipliers holds
    old.update(5.0)
    overloaded.multiplier, kept = old, overloaded.multiplier
    try:
        overloaded.save(tmp_path / "old.zip")
    finally:
        overloaded.multiplier = kept
    restored = PPOLagrangian.load(tmp_path / "old.zip", device="cpu").multiplier
    assert restored.by_group() == {"all": old.value} and restored.history == old.history


def test_time_to_target_is_the_first_validation_at_the_success_and_within_the_limit():
    from agents.training.evaluation import time_to_target

    rows = [{"timesteps": 5e5, "time_s": 100.0, "success": 0.99, "cost": 9.0},   # successful but over the limit
            {"timesteps": 1e6, "time_s": 210.0, "success": 0.90, "cost": 0.0},   # within it, not successful enough
            {"timesteps": 1.5e6, "time_s": 320.0, "success": 0.98, "cost": 2.0},  # both, at the bounds: the target
            {"timesteps": 2e6, "time_s": 430.0, "success": 1.00, "cost": 0.0}]
    assert time_to_target(rows, 0.98, 2.0) == {"timesteps": 1.5e6, "time_s": 320.0, "success": 0.98, "cost": 2.0}
    assert time_to_target(rows, 0.98, None)["time_s"] == 100.0  # no constraint: the success alone
    assert time_to_target(rows, 1.0, 1.0)["timesteps"] == 2e6
    assert time_to_target(rows[:2], 0.98, 2.0) is None


def test_the_policy_and_value_networks_both_have_the_configured_hidden_layers():
    """policy.net_arch [16, 16] gives the actor and the critic (and the cost critic) two hidden layers of 16 each."""
    cfg = parse_train_config(tiny(limit=1.0, lambda_init=0.0, lr=0.01), "<test>")
    env, _, _ = build_env(cfg)
    model = build_model(cfg, env)
    extractor = model.policy.mlp_extractor
    for net in (extractor.policy_net, extractor.value_net):
        widths = [layer.out_features for layer in net if isinstance(layer, th.nn.Linear)]
        assert widths == [16, 16]
    env.close()
