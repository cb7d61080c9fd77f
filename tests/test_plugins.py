"""A user's controller in the benchmark without editing the project (issue 20): an entry point in a controller
YAML (the documented example, docs/examples/cross_track_pd.py, run through evaluate.py from the user's working
directory), ``register_controller``, and a policy folder named straight in ``--controllers``."""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from agents import registry
from agents.base import Controller
from agents.benchmark import main
from ship.configbase import ConfigError

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "docs" / "examples" / "cross_track_pd.py"
SMOKE = ["--suite", "smoke", "--no-plots", "--quiet", "--jobs", "1"]


def _summary(out: Path) -> dict:
    """controllers.json's per-controller reports (episodes, act calls and errors, diagnostics)."""
    return json.loads((out / "controllers.json").read_text())["controllers"]


@pytest.fixture
def user_folder(tmp_path, monkeypatch):
    """The user's working directory with their controller module and YAML, not on sys.path."""
    shutil.copy(EXAMPLE, tmp_path / "cross_track_pd.py")
    (tmp_path / "my_pd.yaml").write_text("controller: cross_track_pd:CrossTrackPD\n"
                                         "description: a user's PD\nparams: {kp: 0.01, kg: 3.0, kd: 2.0}\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    monkeypatch.delitem(sys.modules, "cross_track_pd", raising=False)
    return tmp_path


def test_the_example_controller_runs_through_evaluate_py_from_the_users_folder(user_folder, capsys):
    assert main(["--controllers", "my_pd.yaml,zero", "--out", "results", *SMOKE]) == 0
    rows = _summary(user_folder / "results")
    assert set(rows) == {"my_pd", "zero"}
    assert rows["my_pd"]["act_errors"] == 0 and rows["my_pd"]["act_calls"] > 0
    assert rows["my_pd"]["episodes"] == rows["zero"]["episodes"] == 4  # the smoke suite: 2 scenarios x 2 seeds
    episodes = json.loads((user_folder / "results" / "episodes.json").read_text())
    rudder = {e["controller"]: e["rudder_travel_deg"] for e in episodes}
    assert rudder["my_pd"] > 2 * rudder["zero"]  # the user's law steers; the zero action only returns from the settled angle
    assert "my_pd" in capsys.readouterr().out  # in the printed table


def test_the_example_steers_the_rudder_the_way_its_law_says():
    sys.path.insert(0, str(EXAMPLE.parent))
    try:
        from cross_track_pd import CrossTrackPD
    finally:
        sys.path.remove(str(EXAMPLE.parent))
    from agents.base import ControllerContext
    from envs.vector import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2)
    ctx = ControllerContext.from_env(venv)
    pd = CrossTrackPD(ctx, {"kp": 0.01, "kg": 3.0, "kd": 2.0})
    pd.reset(2)
    obs, _ = venv.reset(seed=[0, 1])
    seen = ctx.decode(obs)
    expected = np.clip(-(0.01 * (seen["cross_track"] + 3.0 * seen["gear_cross_track"]) + 2.0 * seen["heading_error"]), -1, 1)
    actions = pd.act(obs, {})
    np.testing.assert_allclose(actions[:, 0], expected, rtol=1e-6)
    assert np.all(actions[:, 1:] == 0.0)


class Halt(Controller):
    """Rudder amidships, trawling rpm (a registered class in a test module)."""

    def reset(self, n, seeds=None):
        self._check_reset(n, seeds)

    def act(self, obs, info):
        self._check_obs(obs)
        return np.zeros((self.n, self.context.act_dim), dtype=np.float32)


def test_a_registered_kind_name_serves_a_yaml(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "KINDS", dict(registry.KINDS))
    registry.register_controller("halt", "tests.test_plugins:Halt")
    path = tmp_path / "halt.yaml"
    path.write_text("controller: halt\n")
    assert main(["--controllers", str(path), "--out", str(tmp_path / "out"), *SMOKE]) == 0
    assert _summary(tmp_path / "out")["halt"]["episodes"] == 4


def test_a_registered_class_object_is_built_and_learned_follows_the_class(monkeypatch, tmp_path):
    monkeypatch.setattr(registry, "KINDS", dict(registry.KINDS))
    registry.register_controller("halt_class", Halt)
    assert registry.controller_class("halt_class") is Halt
    path = tmp_path / "h.yaml"
    path.write_text("controller: halt_class\n")
    assert registry.is_learned(str(path)) is False


@pytest.mark.parametrize("name, entry, message", [
    ("autopilot", "tests.test_plugins:Halt", "already agents.autopilot:Autopilot"),
    ("not a name", "tests.test_plugins:Halt", "must be an identifier"),
    ("halt2", "tests.test_plugins", "must be 'package.module:Class'"),
])
def test_register_controller_refuses_bad_names_and_entry_points(monkeypatch, name, entry, message):
    monkeypatch.setattr(registry, "KINDS", dict(registry.KINDS))
    with pytest.raises(ValueError, match=message):
        registry.register_controller(name, entry)


@pytest.mark.parametrize("controller, error, message", [
    ("no_such_module_xyz:Thing", ImportError, r"no_such_module_xyz:Thing\) cannot be imported"),
    ("tests.test_plugins:Nothing", ImportError, "cannot be imported"),
    ("tests.test_plugins:ROOT", ConfigError, "not a subclass of agents.base.Controller"),
    ("mypd", ConfigError, "unknown controller kind 'mypd'.*or an entry point 'package.module:Class'"),
])
def test_a_bad_entry_point_is_a_clear_error_naming_it(tmp_path, controller, error, message):
    path = tmp_path / "bad.yaml"
    path.write_text(f"controller: '{controller}'\n")
    with pytest.raises(error, match=message):
        registry.make(str(path), None) if error is not ConfigError or ":" in controller else registry.load_spec(path)


def test_evaluate_py_exits_2_for_an_unimportable_plugin(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("controller: 'no_such_module_xyz:Thing'\n")
    assert main(["--controllers", str(path), "--out", str(tmp_path / "out"), *SMOKE]) == 2
    assert "no_such_module_xyz:Thing" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # nothing half-written


def test_a_policy_folder_is_a_controller_named_after_it(tmp_path):
    folder = ROOT / "policies" / "ppo_shield"
    loaded = registry.load_spec(folder)
    assert (loaded.name, loaded.spec.controller) == ("ppo_shield", "sb3")
    assert registry.is_learned(str(folder))
    assert main(["--controllers", str(folder), "--out", str(tmp_path / "out"), *SMOKE]) == 0
    assert _summary(tmp_path / "out")["ppo_shield"]["episodes"] == 4


def test_an_unknown_name_in_controllers_lists_the_forms_accepted(tmp_path, capsys):
    assert main(["--controllers", "no_such_controller", "--out", str(tmp_path / "out"), *SMOKE]) == 2
    assert "policy folders" in capsys.readouterr().err
