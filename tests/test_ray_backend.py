"""Ray as the scale-out engine (agents/ray_backend.py, agents/training/ray_backend.py): the benchmark on Ray gives the
local backend's metrics exactly (decision times aside: wall clock), batches merged in order; train.py --seeds on
Ray trains each seed as the local backend does. Skipped if Ray is not installed (pip install .[ray])."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

ray = pytest.importorskip("ray")

from agents.ray_backend import init, run_benchmark_ray  # noqa: E402
from agents.runner import run_benchmark  # noqa: E402
from agents.suite import parse_suite  # noqa: E402
from agents.training.cli import main as train_main  # noqa: E402
from ship.configbase import CONFIG_ROOT, read_yaml  # noqa: E402

WALL_CLOCK = ("decision_ms_median", "decision_ms_p99")


@pytest.fixture(scope="module")
def cluster():
    init(None)  # a local cluster of the machine's CPUs
    yield
    ray.shutdown()


def test_ray_and_local_backends_give_identical_metrics(cluster):
    data = read_yaml(CONFIG_ROOT / "benchmarks" / "smoke.yaml")
    suite = parse_suite(dict(data, max_batch=3), "smoke (3 ships a batch)")  # 4 episodes: two batches to merge
    names = ["autopilot", "zero"]
    local = run_benchmark(names, suite, progress=False)
    remote = run_benchmark_ray(names, suite, progress=False)
    assert [r.name for r in remote] == names
    for a, b in zip(local, remote):
        assert [e.episode for e in a.episodes] == [e.episode for e in b.episodes]  # same episodes, same order
        assert a.act_calls == b.act_calls and a.act_errors == b.act_errors == 0
        assert a.diagnostics == b.diagnostics
        for ea, eb in zip(a.episodes, b.episodes):
            assert set(ea.metrics) == set(eb.metrics)
            for key in ea.metrics:
                if key not in WALL_CLOCK:
                    assert ea.metrics[key] == eb.metrics[key] or (np.isnan(ea.metrics[key]) and np.isnan(eb.metrics[key])), key
            np.testing.assert_array_equal(ea.north_m, eb.north_m)
        # the one-ship timing probe runs on either backend: the same number of calls, real (positive) times
        assert b.one_ship_error is None and b.one_ship_decision_s.shape == a.one_ship_decision_s.shape
        assert b.one_ship_decision_s.size > 0 and np.all(b.one_ship_decision_s > 0)


def test_ray_and_local_backends_agree_on_a_composite_suite(cluster, tmp_path):
    # two parts of different env configs (the straight line; the haul-turn track, 1 ship a batch): 2 + 2 episodes in
    # three work units, each part's batches run in an env of that part's config on either backend
    beam = {"beam": {"wind_deg": 90, "waves_deg": 90, "current_deg": 90}}
    part = {"scenarios": ["bf8"], "directions": beam, "seeds": [0, 1], "duration_s": 20, "settle_s": 5}
    (tmp_path / "line.yaml").write_text(yaml.safe_dump({**part, "name": "line"}))
    (tmp_path / "turn.yaml").write_text(yaml.safe_dump({**part, "name": "turn", "env": "trackkeeping_haul_turn",
                                                        "max_batch": 1}))
    suite = parse_suite({"name": "both", "parts": ["line.yaml", "turn.yaml"]}, "<composite>", tmp_path)
    local = run_benchmark(["autopilot"], suite, progress=False)
    remote = run_benchmark_ray(["autopilot"], suite, progress=False)
    for a, b in zip(local, remote):
        assert [e.episode for e in a.episodes] == [e.episode for e in b.episodes] == suite.episodes
        assert [e.episode.condition for e in b.episodes] == ["line", "line", "turn", "turn"]
        assert a.act_calls == b.act_calls and a.act_errors == b.act_errors == 0
        for ea, eb in zip(a.episodes, b.episodes):
            assert {k: v for k, v in ea.metrics.items() if k not in WALL_CLOCK} == \
                   {k: v for k, v in eb.metrics.items() if k not in WALL_CLOCK}
            np.testing.assert_array_equal(ea.north_m, eb.north_m)


TINY = {"algorithm": "ppo", "n_envs": 4, "timesteps": 512, "seed": 0,
        "env": {"config": "trackkeeping", "overrides": {"time_limit_s": 60}},
        "policy": {"net_arch": [8, 8]}, "hyperparameters": {"n_steps": 64, "batch_size": 128, "n_epochs": 1},
        "evaluation": {"episodes": 2, "every_steps": 256, "settle_s": 20}}


def rows(path: Path, skip=("time_s", "steps_per_s")) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in skip} for r in csv.DictReader(open(path))]


def test_train_seeds_as_ray_tasks_match_the_local_backend(cluster, tmp_path):
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY))
    assert train_main(["--config", str(config), "--out", str(tmp_path / "ray"), "--seeds", "0", "1",
                       "--backend", "ray", "--no-progress", "--json"]) == 0
    assert train_main(["--config", str(config), "--out", str(tmp_path / "local"), "--seeds", "0",
                       "--no-progress"]) == 0
    for s in (0, 1):
        summary = json.loads((tmp_path / "ray" / f"seed_{s}" / "summary.json").read_text())
        assert summary["seed"] == s and summary["timesteps"] == 512
    # the same seed trains the same policy on either backend: same curves, same validation results
    assert rows(tmp_path / "ray" / "seed_0" / "eval.csv") == rows(tmp_path / "local" / "seed_0" / "eval.csv")
    assert rows(tmp_path / "ray" / "seed_0" / "curves.csv") == rows(tmp_path / "local" / "seed_0" / "curves.csv")
    assert rows(tmp_path / "ray" / "seed_1" / "eval.csv") != rows(tmp_path / "ray" / "seed_0" / "eval.csv")
