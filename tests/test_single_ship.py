"""Every controller in a plain Gymnasium loop (issue 20): ``agents.controller_for(env, name).predict(obs, info)``,
the one-call policy loader with its shield, PPO.load of the shipped PPO-Lagrangian, the env's symbolic model.

The reference for "acts as in the benchmark" is the benchmark's own path: the controller built on a
TrackKeepingVectorEnv(1) and fed ``reset_instruments`` / ``instrument_info`` (agents.runner), same seed and weather.
"""
from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import agents
import envs  # noqa: F401  (registers the ids)
from agents.base import ControllerContext, instrument_info, reset_instruments
from envs.vector import TrackKeepingVectorEnv

ROOT = Path(__file__).resolve().parent.parent
WEATHER = {"scenario": "bf8", "wind_from_deg": 0.0, "wave_from_deg": 20.0, "current_from_deg": 30.0}  # head seas: rpm binds


def _benchmark_actions(name_or_folder, steps: int, seed: int) -> np.ndarray:
    """The actions of the controller on one ship as the benchmark runner computes them."""
    venv = TrackKeepingVectorEnv(1, config="trackkeeping")
    controller = agents.make(agents.load_spec(name_or_folder), ControllerContext.from_env(venv))
    obs, _ = venv.reset(seed=[seed], options={"weather": [WEATHER]})
    controller.reset(1, [seed])
    info, out = reset_instruments(venv), []
    for _ in range(steps):
        action = controller.act(obs, info)
        out.append(action[0])
        obs, _, _, _, step_info = venv.step(action)
        info = instrument_info(step_info)
    return np.array(out)


def _gym_actions(pilot: agents.SingleShip, env, steps: int, seed: int) -> np.ndarray:
    obs, info = env.reset(seed=seed, options={"weather": WEATHER})
    out = []
    for _ in range(steps):
        action = pilot.predict(obs, info)
        assert action.shape == env.action_space.shape and action.dtype == np.float32
        out.append(action)
        obs, _, _, _, info = env.step(action)
    return np.array(out)


@pytest.mark.parametrize("name", ["autopilot", "zero"])
def test_a_scripted_controller_in_a_gym_make_loop_acts_as_in_the_benchmark(name):
    env = gym.make("trawlgym/TrackKeeping-v0")
    got = _gym_actions(agents.controller_for(env, name), env, 40, seed=5)
    np.testing.assert_array_equal(got, _benchmark_actions(name, 40, seed=5))


def test_the_mpc_in_a_gym_make_loop_acts_as_in_the_benchmark():
    env = gym.make("trawlgym/TrackKeeping-v0")
    pilot = agents.controller_for(env, "mpc")
    got = _gym_actions(pilot, env, 12, seed=5)
    np.testing.assert_allclose(got, _benchmark_actions("mpc", 12, seed=5), rtol=0, atol=1e-6)
    assert pilot.controller.diagnostics()["samples"] == 12


def test_a_new_episode_resets_the_controller_and_the_second_episode_repeats_the_first():
    env = gym.make("trawlgym/TrackKeeping-v0")
    pilot = agents.controller_for(env, "autopilot")
    first = _gym_actions(pilot, env, 30, seed=9)
    second = _gym_actions(pilot, env, 30, seed=9)  # the reset info restarts the autopilot's integrators
    np.testing.assert_array_equal(first, second)


def test_the_loaded_shield_policy_keeps_its_shield_and_acts_as_in_the_benchmark():
    folder = ROOT / "policies" / "ppo_shield"
    policy = agents.load_policy(folder)
    assert policy.controller.shield is not None  # trained behind the shield (its config.yaml): restored
    env = gym.make("trawlgym/TrackKeeping-v0")
    got = _gym_actions(agents.load_policy(folder, env), env, 60, seed=3)
    np.testing.assert_array_equal(got, _benchmark_actions(folder, 60, seed=3))
    projected = agents.load_policy(folder, env)
    _gym_actions(projected, env, 60, seed=3)
    assert projected.controller.diagnostics()["shield_projections"] > 0  # BF 8 head seas: the shield lowers rpm


def test_predict_takes_a_batch_with_a_vector_env_info():
    venv = TrackKeepingVectorEnv(3, config="trackkeeping")
    pilot = agents.controller_for(venv, "autopilot")
    obs, reset_info = venv.reset(seed=[1, 2, 3])
    actions = pilot.predict(obs, reset_info)
    assert actions.shape == (3, venv.single_action_space.shape[0])
    obs, _, _, _, info = venv.step(actions)
    assert pilot.predict(obs, info).shape == (3, venv.single_action_space.shape[0])


def test_predict_refuses_a_wrong_observation_shape():
    env = gym.make("trawlgym/TrackKeeping-v0")
    pilot = agents.controller_for(env, "zero")
    with pytest.raises(ValueError, match=r"obs must have shape \(26,\) or \(n, 26\)"):
        pilot.predict(np.zeros(5), None)


def test_instrument_info_takes_a_single_env_step_info():
    env = gym.make("trawlgym/TrackKeeping-v0")
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    instruments = instrument_info(info)
    assert all(v.shape == (1,) for v in instruments.values())
    assert instruments["cross_track_m"][0] == info["cross_track_m"]


def test_stable_baselines3_loads_the_shipped_ppo_lagrangian_as_a_plain_ppo():
    from stable_baselines3 import PPO

    from agents.training.lagrangian import PPOLagrangian

    zipped = ROOT / "policies" / "ppo_lagrangian" / "model.zip"
    plain = PPO.load(zipped, device="cpu")
    full = PPOLagrangian.load(zipped, device="cpu")
    obs = np.random.default_rng(0).normal(size=(16, plain.observation_space.shape[0])).astype(np.float32)
    np.testing.assert_array_equal(plain.predict(obs, deterministic=True)[0], full.predict(obs, deterministic=True)[0])
    assert full.multiplier.value > 0  # the multiplier of its training travels in the zip's data


def test_ppo_lagrangian_saves_its_cost_critic_beside_the_zip_and_loads_it_back(tmp_path):
    import torch as th

    from agents.training.lagrangian import PPOLagrangian, cost_critic_path

    model = PPOLagrangian.load(ROOT / "policies" / "ppo_lagrangian" / "model.zip", device="cpu")
    with th.no_grad():
        for p in model.cost_critic.parameters():
            p.add_(0.5)  # a critic that differs from the shipped one
    model.save(tmp_path / "model.zip")
    assert cost_critic_path(tmp_path / "model.zip") == tmp_path / "model.cost_critic.pt"
    again = PPOLagrangian.load(tmp_path / "model.zip", device="cpu")
    for a, b in zip(model.cost_critic.parameters(), again.cost_critic.parameters()):
        assert th.equal(a, b)
    (tmp_path / "model.cost_critic.pt").unlink()
    with pytest.warns(UserWarning, match="cost critic"):
        PPOLagrangian.load(tmp_path / "model.zip", device="cpu")


def test_the_env_exposes_its_model_and_a_symbolic_model_that_is_the_plant():
    env = gym.make("trawlgym/TrackKeeping-BF7-v0")
    env.reset(seed=4)
    core = env.unwrapped.core
    assert env.unwrapped.model is core.model
    bundle = env.unwrapped.symbolic_model()
    action = np.array([0.3, 0.2, 0.1, -0.2], dtype=np.float32)
    previous, weather = core.state.copy(), core.weather.env.copy()
    commands, _ = core.actions.commands(core.actions.check(action[None]), previous)
    env.step(action)
    predicted = np.asarray(bundle.control_step(previous[0], commands[0], weather[0])).ravel()
    np.testing.assert_allclose(predicted, core.state[0], rtol=1e-9, atol=1e-9)
    # exact CasADi (the default namespace), its functions named after the env: no clash with the MPC's prediction
    # functions (mpc_prediction_*) or a bundle of one's own (ship.symbolic's default "ship_*") in one CasADi graph or
    # one generated C file
    assert bundle.xp_name == "casadi"
    assert [f.name() for f in (bundle.substep, bundle.control_step, bundle.dynamics, bundle.signals)] == [
        "env_ship_sub", "env_ship_ctrl", "env_ship_dynamics", "env_ship_signals"]


def test_the_symbolic_model_is_built_in_the_namespace_given(monkeypatch):
    """``symbolic_model(xp)`` builds the env's own model in ``xp`` (default ship.xp.casadi_ops); the build itself is
    recorded, not run (it takes seconds: the test above runs one), on a stand-in for the env (all the method reads of
    it is ``core.model``), so no env is built either."""
    from types import SimpleNamespace

    import ship.symbolic
    from envs import TrackKeepingEnv
    from ship.xp import casadi_ops, smooth_casadi_ops

    calls = []
    monkeypatch.setattr(ship.symbolic, "build_symbolic", lambda model, **kwargs: calls.append((model, kwargs)) or "built")
    env = SimpleNamespace(core=SimpleNamespace(model=object()))
    smooth = smooth_casadi_ops()
    assert TrackKeepingEnv.symbolic_model(env) == "built" and TrackKeepingEnv.symbolic_model(env, xp=smooth) == "built"
    assert len(calls) == 2 and all(model is env.core.model for model, _ in calls)
    assert [sorted(kwargs) for _, kwargs in calls] == [["name", "xp"], ["name", "xp"]]
    assert calls[0][1]["xp"] is casadi_ops and calls[1][1]["xp"] is smooth
    assert calls[0][1]["name"] == calls[1][1]["name"] == "env_ship"
