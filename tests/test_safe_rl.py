"""The safe-RL bridges (issue 20): safety-gymnasium's six-tuple step and OmniSafe's CMDP interface (OmniSafe 0.5:
``omnisafe.envs.core.CMDP``; it does not install beside gymnasium 1.x, so the class is held to that interface)."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import envs  # noqa: F401
from envs.safe_rl import SafetyGymnasiumStep, TrawlCMDP, register_with_omnisafe, trawlgym_ids
from ship.configbase import ConfigError

HEAD_SEAS = {"scenario": "bf9", "wind_from_deg": 0.0, "wave_from_deg": 0.0, "current_from_deg": 0.0}
FULL_RPM = np.array([0.0, 1.0, 0.0, 0.0], dtype=np.float32)  # 100 rpm into BF 9 head seas with the gear: over rated


def test_the_six_tuple_step_is_the_envs_step_with_the_cost_pulled_out():
    plain = gym.make("trawlgym/TrackKeeping-v0")
    bridged = SafetyGymnasiumStep(gym.make("trawlgym/TrackKeeping-v0"))
    plain.reset(seed=2, options={"weather": HEAD_SEAS})
    bridged.reset(seed=2, options={"weather": HEAD_SEAS})
    costs = []
    for _ in range(40):
        obs_a, reward_a, term_a, trunc_a, info_a = plain.step(FULL_RPM)
        obs_b, reward_b, cost_b, term_b, trunc_b, info_b = bridged.step(FULL_RPM)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert (reward_a, term_a, trunc_a) == (reward_b, term_b, trunc_b)
        assert cost_b == info_a["cost"] == info_b["cost"]
        costs.append(cost_b)
    assert sum(costs) > 0  # the shaft ran over rated: the cost the safe-RL algorithms constrain


def test_the_cmdp_has_omnisafes_interface():
    for name in ("step", "reset", "set_seed", "render", "save", "close", "support_envs"):
        assert callable(getattr(TrawlCMDP, name))
    for name in ("action_space", "observation_space", "max_episode_steps", "metadata", "num_envs", "time_limit"):
        assert isinstance(getattr(TrawlCMDP, name), property)
    assert TrawlCMDP.need_auto_reset_wrapper and not TrawlCMDP.need_time_limit_wrapper
    assert "trawlgym/TrackKeeping-BF9-v0" in TrawlCMDP.support_envs() == trawlgym_ids()


def test_the_cmdp_steps_in_tensors_and_ends_its_episodes_itself():
    cmdp = TrawlCMDP("trawlgym/TrackKeeping-BF9-v0", config={"time_limit_s": 30})
    obs, info = cmdp.reset(seed=1, options={"weather": HEAD_SEAS})
    assert isinstance(obs, torch.Tensor) and obs.dtype == torch.float32 and obs.shape == cmdp.observation_space.shape
    assert cmdp.num_envs == 1 and cmdp.max_episode_steps == 30
    total_cost, steps = 0.0, 0
    while True:
        obs, reward, cost, terminated, truncated, info = cmdp.step(torch.as_tensor(FULL_RPM))
        for value in (reward, cost, terminated, truncated):
            assert isinstance(value, torch.Tensor) and value.dtype == torch.float32 and value.shape == ()
        total_cost += float(cost)
        steps += 1
        if terminated or truncated:
            break
    assert steps == 30 and bool(truncated)  # the env's own time limit: OmniSafe needs no TimeLimit wrapper
    assert total_cost == pytest.approx(info["overload_time_s"])  # the episode's cost is its seconds over rated


@pytest.mark.parametrize("kwargs, message", [({"env_id": "CartPole-v1"}, "unknown env_id 'CartPole-v1'"),
                                             ({"env_id": "trawlgym/TrackKeeping-v0", "num_envs": 4}, "num_envs must be 1")])
def test_bad_cmdp_arguments_are_clear_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        TrawlCMDP(**kwargs)


def test_register_with_omnisafe_says_how_to_install_it_when_it_is_missing():
    try:
        import omnisafe  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install omnisafe"):
            register_with_omnisafe()
    else:  # pragma: no cover - OmniSafe installed: the class registers under its CMDP
        from omnisafe.envs.core import CMDP

        assert issubclass(register_with_omnisafe(), CMDP)
