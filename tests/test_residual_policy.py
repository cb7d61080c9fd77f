"""Residual policies on the autopilot (agents.residual): the autopilot restarting single ships as a fresh one would,
the training env passing down the autopilot's action plus the scaled correction (a zero correction is the
autopilot, bit for bit, through episode ends), the policy's observation and its mirror signs, and a trained
residual policy acting in the benchmark as its training composed it."""
from __future__ import annotations

import pickle

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnvWrapper

from agents import ControllerContext, instrument_info, make, reset_instruments
from agents.residual import ResidualBase, ResidualSpec
from agents.training.config import parse_train_config
from agents.training.run import build_env, observation_mirror, train_run
from agents.training.wrappers import ResidualVecEnv
from envs import TrackKeepingVectorEnv, load_env_config, observations
from envs.actions import action_mirror
from envs.sb3 import TrackKeepingSB3VecEnv
from ship.configbase import ConfigError

from .test_rl_policy import spec_file

NAMES = ("rudder", "rpm", "thrust_ahead", "thrust_starboard")


def _streams(config: str, seeds: list[int], steps: int) -> list[tuple[np.ndarray, list[dict]]]:
    """Each seed's episode of one ship under a fixed action, as (observations (steps, obs dim), instrument infos):
    open-loop streams to feed a controller."""
    out = []
    for seed in seeds:
        env = TrackKeepingVectorEnv(1, load_env_config(config))
        obs, _ = env.reset(seed=[seed])
        seen, infos = [obs[0].copy()], [reset_instruments(env)]
        for _ in range(steps - 1):
            obs, _, _, _, info = env.step(np.array([[0.1, 0.2, 0.0, 0.3]], np.float32))
            seen.append(obs[0].copy())
            infos.append(instrument_info(info))
        out.append((np.array(seen), infos))
        env.close()
    return out


def test_the_autopilot_restarts_one_ship_as_a_fresh_autopilot_would():
    """Ship 1 switches from episode b to episode c at step 40 (reset_ships); its actions from there on are those of
    a fresh autopilot on episode c, and ship 0's those of an autopilot that only ever saw episode a. The haul turn
    exercises the gear's path and its leg tracking."""
    config, split, steps = "trackkeeping_haul_turn", 40, 100
    (a, ia), (b, ib), (c, ic) = _streams(config, [3, 4, 5], steps)
    ctx = ControllerContext.from_env(TrackKeepingVectorEnv(1, load_env_config(config)))
    both, alone_a, alone_c = make("autopilot", ctx), make("autopilot", ctx), make("autopilot", ctx)
    both.reset(2), alone_a.reset(1)
    got = []
    for t in range(steps):
        if t == split:
            both.reset_ships(np.array([False, True]))
            alone_c.reset(1)
        obs1, info1 = (b[t], ib[t]) if t < split else (c[t - split], ic[t - split])
        info = {k: np.concatenate([ia[t][k], info1[k]]) for k in ia[t]}
        got.append(both.act(np.stack([a[t], obs1]), info))
        np.testing.assert_array_equal(got[-1][0], alone_a.act(a[t][None], ia[t])[0])
        if t >= split:
            np.testing.assert_array_equal(got[-1][1], alone_c.act(c[t - split][None], ic[t - split])[0])
    # the restart mattered: continuing ship 1's controller on episode c without it acts otherwise
    stale = make("autopilot", ctx)
    stale.reset(1)
    for t in range(split):
        stale.act(b[t][None], ib[t])
    assert not np.array_equal(stale.act(c[0][None], ic[0])[0], got[split][1])
    with pytest.raises(ValueError, match=r"bool mask of shape \(2,\)"):
        both.reset_ships(np.array([True]))


def test_the_base_must_be_a_scripted_controller_that_restarts_single_ships():
    ctx = ControllerContext.from_env(TrackKeepingVectorEnv(1, "trackkeeping"))
    with pytest.raises(ConfigError, match=r"policy.residual.controller': 'ppo' is a learned policy"):
        ResidualBase(ResidualSpec(controller="ppo"), ctx, "cfg.yaml")
    with pytest.raises(ConfigError, match=r"cfg.yaml: key 'policy.residual.controller': 'mpc' \(MPCController\) cannot "
                                          r"restart single ships"):
        ResidualBase(ResidualSpec(controller="mpc"), ctx, "cfg.yaml")
    with pytest.raises(ConfigError, match="policy.residual.controller"):
        ResidualBase(ResidualSpec(controller="no_such_controller"), ctx, "cfg.yaml")
    with pytest.raises(ConfigError, match="policy.residual.scale"):
        parse_train_config({"algorithm": "ppo", "policy": {"residual": {"scale": 0}}}, "cfg.yaml")


class _Recorder(VecEnvWrapper):
    """Records the actions passed down to the env beneath."""

    def __init__(self, venv):
        super().__init__(venv)
        self.actions = []

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions):
        self.actions.append(np.array(actions))
        self.venv.step_async(actions)

    def step_wait(self):
        return self.venv.step_wait()


SHORT = {"time_limit_s": 25}  # both ships' episodes end together at step 25: a second episode follows


def test_a_zero_correction_is_the_autopilot_through_episode_ends_and_a_correction_is_scaled():
    spec = ResidualSpec(controller="autopilot", scale=0.5)
    recorder = _Recorder(TrackKeepingSB3VecEnv(2, "trackkeeping", **SHORT))
    residual = ResidualVecEnv(recorder, spec)
    dim = len(observations.NAMES)
    assert residual.observation_space.shape == (dim + 4,)
    recorder.venv.seed(7)
    obs = residual.reset()
    # the autopilot driving the same ships directly, restarted whole when both episodes end
    direct = TrackKeepingSB3VecEnv(2, "trackkeeping", **SHORT)
    direct.seed(7)
    d_obs = direct.reset()
    pilot = make("autopilot", ControllerContext.from_env(direct.venv))
    pilot.reset(2)
    info = reset_instruments(direct.venv)
    ended = 0
    for _ in range(40):
        expected = pilot.act(d_obs, info)
        np.testing.assert_array_equal(obs[:, :dim], d_obs)
        np.testing.assert_array_equal(obs[:, dim:], expected)  # the base columns: the autopilot's action
        obs, _, dones, infos = residual.step(np.zeros((2, 4), np.float32))
        np.testing.assert_array_equal(recorder.actions[-1], expected)
        d_obs, _, d_dones, _ = direct.step(expected)
        np.testing.assert_array_equal(dones, d_dones)
        info = instrument_info(direct.last_info)
        if dones.any():
            assert dones.all()
            ended += 1
            pilot.reset(2)
            info = reset_instruments(direct.venv)
            assert infos[0]["terminal_observation"].shape == (dim + 4,)
    assert ended == 1
    base = obs[:, dim:].copy()
    correction = np.array([[1.0, -0.4, 0.6, -2.0], [-0.3, 0.2, -1.0, 0.5]], np.float32)
    residual.step(correction)
    np.testing.assert_allclose(recorder.actions[-1], np.clip(base + 0.5 * np.clip(correction, -1, 1), -1, 1), atol=1e-7)
    # a NaN correction goes on to the env, which refuses it by name, as it refuses any policy's NaN action
    with pytest.raises(ValueError, match="action 'rudder' of ship 1 is nan"):
        residual.step(np.where(np.eye(2, 4, -1, dtype=bool), np.nan, correction).astype(np.float32))


def test_the_base_columns_mirror_as_the_actions_do():
    cfg = parse_train_config({"algorithm": "ppo", "policy": {"residual": {}}}, "<test>")
    signs = observation_mirror(cfg)
    assert signs == tuple(observations.MIRROR) + action_mirror(NAMES)
    assert observation_mirror(parse_train_config({"algorithm": "ppo"}, "<test>")) == tuple(observations.MIRROR)


TINY_RESIDUAL = {"algorithm": "ppo", "n_envs": 4, "timesteps": 512, "seed": 1,
                 "env": {"config": "trackkeeping", "overrides": {"time_limit_s": 60}},
                 "policy": {"net_arch": [8, 8], "mirror_symmetric": True, "residual": {"controller": "autopilot", "scale": 0.5}},
                 "hyperparameters": {"n_steps": 64, "batch_size": 128, "n_epochs": 1},
                 "shield": {"enabled": True, "margin": 0.05},
                 "evaluation": {"episodes": 2, "every_steps": 100000, "settle_s": 20}}


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("residual")
    train_run(parse_train_config(TINY_RESIDUAL, "<test>"), out, "test")
    return out


def test_a_trained_residual_policy_acts_in_the_benchmark_as_its_training_composed_it(tmp_path, residual_run):
    env = TrackKeepingVectorEnv(3, "trackkeeping")
    ctx = ControllerContext.from_env(env)
    ctl = make(spec_file(tmp_path, residual_run), ctx)
    assert ctl.residual is not None and ctl.shield is not None
    assert ctl.model.observation_space.shape == (len(observations.NAMES) + 4,)
    obs, _ = env.reset(seed=[5, 6, 7])
    ctl.reset(3, [5, 6, 7])
    info = reset_instruments(env)
    actions = ctl.act(obs, info)
    pilot = make("autopilot", ctx)
    pilot.reset(3)
    base = pilot.act(obs, info)
    with open(residual_run / "vecnormalize.pkl", "rb") as fh:
        norm = pickle.load(fh)
    correction = ctl.model.predict(norm.normalize_obs(np.concatenate([obs, base], axis=1)), deterministic=True)[0]
    summed = np.clip(base + 0.5 * np.clip(correction, -1, 1), -1, 1)
    expected = ctl.shield.project_obs(summed, obs, ctx.scales).actions
    np.testing.assert_allclose(actions, expected, rtol=0, atol=1e-6)
    assert ctl.model.policy.obs_mirror == tuple(observations.MIRROR) + action_mirror(NAMES)


def test_the_autopilot_s_heading_integral_takes_back_a_persistent_rudder_correction():
    """Integral action rejects a constant input disturbance (control.md section 2: the heading PID's integral holds
    the steady crab): with +0.05 (1.75 deg) added to every rudder command the autopilot ends up commanding 0.05
    less, and the rudder the ship carries is the uncorrected run's. So an action-level residual on the autopilot
    shapes its transients, not the steady rudder (docs/training.md)."""
    weather = {"scenario": "bf7", "wind_from_deg": 60.0, "wave_from_deg": 60.0, "current_from_deg": 90.0}
    carried, commanded = [], []
    for bias in (0.0, 0.05):
        env = TrackKeepingVectorEnv(1, "trackkeeping")
        obs, _ = env.reset(seed=[910001], options={"weather": [weather]})
        pilot = make("autopilot", ControllerContext.from_env(env))
        pilot.reset(1)
        info, applied, base = reset_instruments(env), [], []
        for _ in range(600):
            a = pilot.act(obs, info)
            action = a + np.float32([bias, 0, 0, 0])
            obs, _, _, _, step_info = env.step(action)
            info = instrument_info(step_info)
            applied.append(action[0, 0]), base.append(a[0, 0])
        carried.append(np.mean(applied[300:])), commanded.append(np.mean(base[300:]))
    assert abs(carried[1] - carried[0]) < 0.005  # the same steady rudder, to 0.2 deg
    assert commanded[1] - commanded[0] == pytest.approx(-0.05, abs=0.005)  # the integral supplies the difference


def test_a_residual_policy_loads_in_one_call_with_its_autopilot(residual_run):
    """agents.load_policy restores the residual policy with its base: on a plain single env its action is the
    benchmark controller's on the same observation."""
    from agents import load_policy

    pilot = load_policy(residual_run)
    env = pilot.env
    obs, info = env.reset(seed=11)
    action = pilot.predict(obs, info)
    ctl = make(str(residual_run), ControllerContext.from_env(env))
    ctl.reset(1)
    np.testing.assert_allclose(action, ctl.act(obs[None], reset_instruments(env))[0], rtol=0, atol=1e-6)
    assert pilot.controller.residual is not None
