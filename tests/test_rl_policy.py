"""Learned controllers (agents/sb3_policy.py): a trained run folder as a controller of the benchmark: its actions
are the model's on the training normaliser's observations (and the training shield's projection), a missing or
mismatched policy is a clear error, the benchmark runner runs it, and its decision time is measured per ship."""
from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import ControllerContext, is_learned, make, reset_instruments
from agents.registry import KINDS
from agents.runner import run_controller
from agents.suite import load_suite
from agents.training.config import parse_train_config
from agents.training.run import train_run
from envs.vector import TrackKeepingVectorEnv
from ship.configbase import ConfigError

TINY = {"algorithm": "ppo", "n_envs": 4, "timesteps": 512, "seed": 1,
        "env": {"config": "trackkeeping", "overrides": {"time_limit_s": 60}},
        "policy": {"net_arch": [8, 8]}, "hyperparameters": {"n_steps": 64, "batch_size": 128, "n_epochs": 1},
        "shield": {"enabled": True, "margin": 0.05}, "evaluation": {"episodes": 2, "every_steps": 100000, "settle_s": 20}}


def spec_file(folder: Path, policy: Path, **params) -> Path:
    path = folder / f"learned_{len(list(folder.glob('*.yaml')))}.yaml"
    path.write_text(yaml.safe_dump({"controller": "sb3", "description": "test policy",
                                    "params": {"policy": str(policy), **params}}))
    return path


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("policy")
    train_run(parse_train_config(TINY, "<test>"), out, "test")
    return out


@pytest.fixture(scope="module")
def context() -> ControllerContext:
    return ControllerContext.from_env(TrackKeepingVectorEnv(3, "trackkeeping"))


def test_the_sb3_kind_is_registered_as_learned(tmp_path, run_folder):
    assert KINDS["sb3"].entry_point == "agents.sb3_policy:SB3Policy" and KINDS["sb3"].learned
    for name in ("ppo", "ppo_lagrangian", "ppo_shield", "sac"):
        if (Path(__file__).resolve().parents[1] / "configs" / "agents" / f"{name}.yaml").is_file():
            assert is_learned(name)


def test_the_controller_acts_as_the_trained_model_behind_its_shield(tmp_path, run_folder, context):
    ctl = make(spec_file(tmp_path, run_folder), context)
    assert ctl.shield is not None and ctl.shield.margin == 0.05  # the shield the policy was trained behind
    env = TrackKeepingVectorEnv(3, "trackkeeping")
    obs, _ = env.reset(seed=[5, 6, 7])
    ctl.reset(3, [5, 6, 7])
    actions = ctl.act(obs, reset_instruments(env))
    with open(run_folder / "vecnormalize.pkl", "rb") as fh:
        norm = pickle.load(fh)
    raw = np.clip(ctl.model.predict(norm.normalize_obs(obs), deterministic=True)[0], -1, 1)
    expected = ctl.shield.project_obs(raw, obs, context.scales).actions
    # to float32 rounding: the controller's copy of the columns may take another BLAS kernel than ``obs`` itself
    np.testing.assert_allclose(actions, expected, rtol=0, atol=1e-6)
    assert actions.dtype == np.float32 and actions.shape == (3, 4)
    assert ctl.last_decision_s.shape == (3,) and np.all(ctl.last_decision_s > 0)
    unshielded = make(spec_file(tmp_path, run_folder, shield={"enabled": False}), context)
    unshielded.reset(3)
    np.testing.assert_allclose(unshielded.act(obs, reset_instruments(env)), raw.astype(np.float32), rtol=0, atol=1e-6)


def test_a_missing_policy_is_a_clear_error(tmp_path, context):
    with pytest.raises(ConfigError, match=r"key 'params.policy': policy folder .*nowhere lacks \['model.zip'"):
        make(spec_file(tmp_path, tmp_path / "nowhere"), context)


def test_a_policy_trained_for_another_action_space_is_refused(tmp_path, context):
    data = dict(TINY, env={"config": "trackkeeping", "overrides": {"time_limit_s": 60, "actions": {"thruster": False}}},
                shield={"enabled": False}, timesteps=256)
    out = tmp_path / "rudder_rpm_only"
    train_run(parse_train_config(data, "<test>"), out, "test")
    with pytest.raises(ConfigError, match=r"spaces.json: key 'action_names': the policy was trained for \['rudder', 'rpm'\]"):
        make(spec_file(tmp_path, out), context)


def test_unknown_params_are_refused(tmp_path, run_folder, context):
    with pytest.raises(ConfigError, match="key 'polcy': unknown key"):
        make(spec_file(tmp_path, run_folder, polcy="x"), context)


def test_the_benchmark_runner_runs_a_learned_policy(tmp_path, run_folder):
    run = run_controller(str(spec_file(tmp_path, run_folder)), load_suite("smoke"))
    assert run.act_errors == 0 and len(run.episodes) == 4
    assert all(np.isfinite(e.metrics["rms_cross_track_m"]) for e in run.episodes)
    assert all(e.metrics["decision_ms_median"] > 0 for e in run.episodes)
    # counts over the batch: one decision per ship and act call (the smoke suite's 4 ships share one batch)
    assert run.diagnostics["shield_decisions"] == 4 * run.act_calls
    assert 0 <= run.diagnostics["shield_projections"] <= run.diagnostics["shield_decisions"]
