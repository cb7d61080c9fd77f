"""train.py and its configs (agents/training/cli.py, config.py, run.py): the shipped configs load, bad input names
the file and key, and a tiny run writes a complete run folder whose curves and validation rows are consistent."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from agents.training.cli import main, parse_set
from agents.training.config import ALGORITHMS, PPOConfig, SACConfig, TD3Config, load_train_config, parse_train_config
from ship.configbase import ConfigError, available

ROOT = Path(__file__).resolve().parents[1]


def test_every_shipped_training_config_loads():
    names = available("train")
    assert {"ppo", "ppo_lagrangian", "ppo_shield", "sac", "td3"} <= set(names)
    kinds = {type(load_train_config(n)) for n in names}
    assert kinds == {PPOConfig, SACConfig, TD3Config}
    assert load_train_config("ppo_lagrangian").constraint is not None
    assert load_train_config("ppo_shield").shield.enabled


@pytest.mark.parametrize("data, key", [
    ({"algorithm": "dqn"}, "'algorithm': unknown algorithm 'dqn'"),
    ({"algorithm": "ppo", "learning_rate": 1e-3}, "'learning_rate': unknown key"),
    ({"algorithm": "ppo", "hyperparameters": {"n_step": 8}}, "'hyperparameters.n_step': unknown key"),
    ({"algorithm": "ppo", "constraint": {"cost_limit": -1.0}}, "'constraint.cost_limit': Input should be greater than or equal to 0"),
    ({"algorithm": "sac", "constraint": {"cost_limit": 1.0}}, "'constraint': constrained training is PPO-Lagrangian"),
    ({"algorithm": "ppo", "n_envs": 2, "hyperparameters": {"n_steps": 8}}, "'hyperparameters.batch_size': 4096 exceeds"),
    ({"algorithm": "td3", "shield": {"margin": 0.7}}, "'shield.margin'"),
])
def test_bad_training_configs_name_the_file_and_key(data, key):
    with pytest.raises(ConfigError) as err:
        parse_train_config(data, "configs/train/bad.yaml")
    assert str(err.value).startswith("configs/train/bad.yaml: key ") and key in str(err.value)


def test_algorithms_listed():
    assert ALGORITHMS == ("ppo", "sac", "td3")


def test_set_overrides_nest_and_bad_ones_are_refused():
    assert parse_set(["constraint.cost_limit=1.5", "n_envs=4", "policy.net_arch=[8, 8]"]) == {
        "constraint": {"cost_limit": 1.5}, "n_envs": 4, "policy": {"net_arch": [8, 8]}}
    with pytest.raises(ConfigError, match="--set"):
        parse_set(["n_envs"])


def test_the_cli_exits_2_naming_file_and_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"algorithm": "ppo", "constraint": {"cost_limit": -0.5}}))
    assert main(["--config", str(bad), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "'constraint.cost_limit'" in err
    assert main(["--config", "nonexistent_config", "--out", str(tmp_path / "run")]) == 2
    assert "unknown train 'nonexistent_config'" in capsys.readouterr().err
    assert main(["--config", "ppo", "--out", str(tmp_path / "run"), "--set", "env.config=no_such_env"]) == 2
    assert "no_such_env" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()  # nothing written before the config is valid


TINY = {"algorithm": "ppo", "n_envs": 4, "timesteps": 1024, "seed": 3,
        "env": {"config": "trackkeeping", "overrides": {"time_limit_s": 60}},
        "policy": {"net_arch": [8, 8]}, "hyperparameters": {"n_steps": 64, "batch_size": 128, "n_epochs": 1},
        "constraint": {"cost_limit": 1.0}, "shield": {"enabled": True},
        "evaluation": {"episodes": 2, "every_steps": 512, "settle_s": 20}}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    """train.py's main on the tiny config, in this process (train.py is ``sys.exit(main())``; its own process is
    tested below): a fresh interpreter cost 15-60 s more (torch,
    torch._dynamo at the first optimizer, the env kernel's trace) and ran the same code."""
    folder = tmp_path_factory.mktemp("run")
    config = folder / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY))
    out = folder / "out"
    assert main(["--config", str(config), "--out", str(out), "--no-progress", "--json"]) == 0
    return out


def test_train_py_runs_main_and_exits_with_its_code(tmp_path, monkeypatch, capsys):
    """The script itself, run as ``python train.py`` runs it (runpy, as __main__): it exits with main's code and
    message (2, naming the unknown config)."""
    import runpy

    monkeypatch.setattr(sys, "argv", ["train.py", "--config", "nonexistent_config", "--out", str(tmp_path / "run")])
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(ROOT / "train.py"), run_name="__main__")
    assert exc.value.code == 2
    assert "unknown train 'nonexistent_config'" in capsys.readouterr().err and not (tmp_path / "run").exists()


def test_a_tiny_run_writes_a_complete_run_folder(tiny_run):
    for name in ("config.yaml", "command.txt", "git.txt", "spaces.json", "model.zip", "vecnormalize.pkl",
                 "curves.csv", "eval.csv", "summary.json", "best/model.zip", "best/vecnormalize.pkl"):
        assert (tiny_run / name).is_file(), name
    events = list((tiny_run / "tb").glob("events.out.tfevents.*"))
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tags = EventAccumulator(str(events[0])).Reload().Tags()["scalars"]
    for tag in ("episode/return", "episode/cost", "episode/rms_cross_track_m", "episode/success", "constraint/lambda",
                "eval/return", "eval/cost", "eval/rms_cross_track_m", "eval/success", "shield/projection_rate"):
        assert tag in tags, tag
    resolved = yaml.safe_load((tiny_run / "config.yaml").read_text())
    assert resolved["seed"] == 3 and resolved["hyperparameters"]["gamma"] == 0.99  # defaults filled in
    assert parse_train_config(resolved, "config.yaml") == parse_train_config(TINY, "tiny")
    assert "train.py --config" in (tiny_run / "command.txt").read_text()
    git = json.loads((tiny_run / "git.txt").read_text())
    assert len(git["revision"]) == 40
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summary["timesteps"] == 1024 and summary["algorithm"] == "PPOLagrangian" and summary["steps_per_s"] > 0
    # time to target: the first eval.csv row at the target success within the cost limit, or null
    rows = list(csv.DictReader(open(tiny_run / "eval.csv")))
    met = [r for r in rows if float(r["success"]) >= 0.98 and float(r["cost"]) <= TINY["constraint"]["cost_limit"]]
    expected = {k: float(met[0][k]) for k in ("timesteps", "time_s", "success", "cost")} if met else None
    assert summary["time_to_target"] == expected


def test_the_curves_and_validation_rows_are_consistent(tiny_run):
    curves = list(csv.DictReader(open(tiny_run / "curves.csv")))
    assert [int(r["timesteps"]) for r in curves] == [256, 512, 768, 1024]  # one row per rollout (4 ships x 64 steps)
    assert all(r["lambda"] != "" and float(r["lambda"]) >= 0 for r in curves)
    assert all(0 <= float(r["shield_rate"]) <= 1 for r in curves)
    ended = [r for r in curves if r["episodes"]]
    assert ended and all(0 <= float(r["success"]) <= 1 and float(r["cost"]) >= 0 for r in ended)
    assert all(float(r["length"]) <= 60 for r in ended)  # 60 s episodes at 1 s intervals
    rows = list(csv.DictReader(open(tiny_run / "eval.csv")))
    assert [int(r["timesteps"]) for r in rows] == [512, 1024]
    assert rows[0]["best"] == "1" and all(float(r["episodes"]) == 2 for r in rows)


@pytest.mark.parametrize("algorithm", ["sac", "td3"])
def test_off_policy_algorithms_train_and_keep_their_best_model(algorithm, tmp_path):
    from agents.training.run import train_run

    data = {"algorithm": algorithm, "n_envs": 4, "timesteps": 256, "seed": 0,
            "env": {"config": "trackkeeping", "overrides": {"time_limit_s": 60}}, "policy": {"net_arch": [8, 8]},
            "hyperparameters": {"learning_starts": 64, "batch_size": 32, "buffer_size": 1000},
            "shield": {"enabled": True}, "evaluation": {"episodes": 2, "every_steps": 128, "settle_s": 20}}
    summary = train_run(parse_train_config(data, "<test>"), tmp_path, "test", log_every_steps=64)
    assert summary["algorithm"] == algorithm.upper() and summary["timesteps"] == 256
    assert (tmp_path / "best" / "model.zip").is_file()
    assert len(list(csv.DictReader(open(tmp_path / "curves.csv")))) == 4  # a row every 64 env-steps


def test_the_wall_limit_stops_a_run_and_still_saves_it(tmp_path):
    from agents.training.run import train_run

    data = dict(TINY, timesteps=10_000_000, wall_limit_s=3.0, constraint=None, shield={"enabled": False})
    summary = train_run(parse_train_config({k: v for k, v in data.items() if v is not None}, "<test>"), tmp_path, "test")
    assert summary["stopped_by_wall_limit"] and summary["timesteps"] < 10_000_000
    assert summary["wall_s"] < 60  # stopped at the first step past 3 s (plus the final validation)
    assert (tmp_path / "model.zip").is_file() and summary["final_validation"]["timesteps"] == summary["timesteps"]


def test_the_training_cli_parses_both_backends():
    from agents.training.cli import build_parser

    for backend in ("local", "ray"):
        assert build_parser().parse_args(["--config", "ppo", "--backend", backend]).backend == backend


def test_the_training_bench_times_a_config_with_overrides(capsys):
    """agents.training.bench with --set: the overridden config is the one timed (its ships and rollout), the
    overrides are reported beside the figure; a malformed --set is refused naming the argument."""
    from agents.training import bench

    code = bench.main(["--configs", "ppo", "--rollouts", "1", "--json", "--set", "n_envs=4", "--set", "hyperparameters.n_steps=16",
                       "--set", "hyperparameters.batch_size=64", "--set", "hyperparameters.n_epochs=1"])
    out = json.loads(capsys.readouterr().out)
    details = out["details"]["ppo"]
    assert code == 0 and details["n_envs"] == 4 and details["timed_steps"] == 4 * 16
    assert details["overrides"] == {"n_envs": 4, "hyperparameters": {"n_steps": 16, "batch_size": 64, "n_epochs": 1}}
    assert out["ppo_steps_per_s"] == details["steps_per_s"] > 0
    assert bench.main(["--configs", "ppo", "--set", "n_envs"]) != 0
    assert "argument --set: expected key=value" in capsys.readouterr().err


def test_the_training_curves_plot_against_wall_time(tmp_path):
    """agents.training.plots --x wall: the time-to-target axis (minutes of the run); an unknown axis is refused."""
    from agents.training.plots import main as plots_main, plot_runs

    from ship.configbase import ConfigError

    run = tmp_path / "run"
    run.mkdir()
    (run / "curves.csv").write_text("timesteps,time_s,return,cost,lambda\n" + "".join(
        f"{16384 * k},{12.0 * k},{100 + k},{max(5 - k, 0)},{0.5}\n" for k in range(1, 12)))
    (run / "eval.csv").write_text("timesteps,time_s,return,cost\n163840,130.0,150,0\n")
    out = tmp_path / "curves.png"
    assert plots_main(["--runs", f"r={run}", "--out", str(out), "--x", "wall"]) == 0 and out.stat().st_size > 10_000
    with pytest.raises(ConfigError, match="argument --x: expected one of"):
        plot_runs({"r": run}, out, x="minutes")
