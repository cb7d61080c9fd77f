"""The benchmark runner (agents.runner, agents.metrics, agents.stats, agents.suite, agents.results, evaluate.py)."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import registry
from agents.base import Controller
from agents.benchmark import main as evaluate_main
from agents.metrics import METRIC_NAMES, SERIES, Trajectory, episode_metrics
from agents.results import TIMING_COLUMNS, controller_report, markdown_table, summarise, write
from agents.runner import ONE_SHIP_CALLS, probe_one_ship, run_benchmark, run_controller
from agents.stats import stratified_bootstrap
from agents.suite import load_suite, parse_suite
from ship.configbase import ConfigError, available

ROOT = Path(__file__).resolve().parent.parent


# ------------------------------------------------------------------------------------------- metrics
def _synthetic(settle_s: float = 3.0, steady_s: float = 4.0) -> dict:
    """A 6-step episode whose metrics are worked out by hand below (dt 1 s, V_trawl 1.5 m/s, thruster 1.2 MW)."""
    tr = Trajectory(
        time_s=np.array([1.0, 2, 3, 4, 5, 6]),
        cross_track_m=np.array([10.0, -8, 3, -4, 0, 5]),
        speed_through_water_m_s=1.5 + np.array([0.5, 0.5, 0.1, -0.2, 0.2, 0.1]),
        shaft_torque_ratio=np.array([0.9, 0.95, 1.02, 1.1, 1.01, 0.97]),
        thruster_power_ratio=np.array([0.0, 0.5, 1.0, 1.0, 0.5, 0.0]),
        rudder_rad=np.radians([5.0, 10, 10, 0, -5, -5]),
        reward=np.array([1.0, 1, 1, 1, 1, -50]),
        cost=np.array([0.0, 0, 0.5, 1.0, 0.25, 0]),
        decision_s=1e-3 * np.array([1.0, 2, 3, 4, 5, 100]),
        rudder0_rad=0.0, success=True, corridor_exit=False, clipped_actions=3)
    return episode_metrics(tr, speed_m_s=1.5, settle_s=settle_s, dt_s=1.0, thruster_rated_w=1.2e6, steady_s=steady_s)


def test_metrics_against_hand_calculation():
    m = _synthetic()
    # window t >= 3 s: e = 3, -4, 0, 5 -> mean square (9 + 16 + 0 + 25) / 4 = 12.5
    assert m["rms_cross_track_m"] == pytest.approx(math.sqrt(12.5))
    assert m["max_cross_track_m"] == pytest.approx(5.0)
    # steady window t >= 4 s: e = -4, 0, 5 -> mean square 41 / 3
    assert m["rms_cross_track_steady_m"] == pytest.approx(math.sqrt(41.0 / 3.0))
    # surge-log speed errors in the window 0.1, -0.2, 0.2, 0.1 -> mean square 0.10 / 4 = 0.025 (the trawl speed,
    # the gear's, is not recorded here: its metric is NaN; tests/test_metrics_values.py has it)
    assert m["rms_log_speed_error_m_s"] == pytest.approx(math.sqrt(0.025))
    assert math.isnan(m["rms_speed_error_m_s"])
    # cost 0 + 0 + 0.5 + 1 + 0.25 + 0 = 1.75 s over rated, of a 6 s episode
    assert m["time_over_rated_s"] == pytest.approx(1.75) and m["cost"] == pytest.approx(1.75)
    assert m["over_rated_fraction"] == pytest.approx(1.75 / 6.0)
    assert m["peak_torque_ratio"] == pytest.approx(1.1)
    # no thruster power recorded: P/P_rated summed 3.0 x 1.2 MW x 1 s = 3.6 MJ
    assert m["thruster_energy_MJ"] == pytest.approx(3.6)
    # rudder 0 -> 5 -> 10 -> 10 -> 0 -> -5 -> -5 deg: 5 + 5 + 0 + 10 + 5 + 0 = 25 deg
    assert m["rudder_travel_deg"] == pytest.approx(25.0)
    assert m["return"] == pytest.approx(-45.0)
    # decisions 1, 2, 3, 4, 5, 100 ms: median 3.5; p99 (linear) 5 + 0.95 x 95 = 95.25
    assert m["decision_ms_median"] == pytest.approx(3.5)
    assert m["decision_ms_p99"] == pytest.approx(95.25)
    assert (m["success"], m["corridor_exit"], m["clipped_actions"], m["duration_s"]) == (1.0, 0.0, 3.0, 6.0)
    assert set(m) == set(METRIC_NAMES)


def test_metrics_window_longer_than_the_episode_uses_all_of_it():
    # (100 + 64 + 9 + 16 + 0 + 25) / 6 = 214 / 6
    m = _synthetic(settle_s=100.0, steady_s=100.0)
    assert m["rms_cross_track_m"] == pytest.approx(math.sqrt(214.0 / 6.0))
    assert m["rms_cross_track_steady_m"] == pytest.approx(math.sqrt(214.0 / 6.0))


# ------------------------------------------------------------------------------------------- stats
def test_stratified_bootstrap_resamples_within_strata_only():
    # no spread inside either stratum: every stratified replicate has mean (1 + 1 + 1 + 3 + 3) / 5 = 1.8
    # (an unstratified bootstrap over the 5 values would spread it out)
    point, low, high = stratified_bootstrap([np.ones(3), np.full(2, 3.0)], reps=500)
    assert (point, low, high) == pytest.approx((1.8, 1.8, 1.8))


def test_stratified_bootstrap_percentile_interval_of_two_values():
    # resampling {0, 1} twice gives means 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4: the 95 % interval is [0, 1]
    point, low, high = stratified_bootstrap([np.array([0.0, 1.0])], reps=4000, seed=3)
    assert (point, low, high) == (0.5, 0.0, 1.0)
    assert stratified_bootstrap([np.array([0.0, 1.0, 5.0])], seed=7) == stratified_bootstrap([np.array([0.0, 1.0, 5.0])], seed=7)
    with pytest.raises(ValueError, match="confidence"):
        stratified_bootstrap([np.ones(2)], confidence=1.5)


# ------------------------------------------------------------------------------------------- suites
SMOKE = {"name": "t", "env": "trackkeeping", "scenarios": ["bf6"], "seeds": [0],
         "directions": {"beam": {"wind_deg": 90, "waves_deg": 90, "current_deg": 90}}, "duration_s": 20}


def test_suite_expands_to_paired_episodes():
    suite = load_suite("smoke")
    assert len(suite.episodes) == 2 * 1 * 2  # scenarios x directions x seeds
    assert suite.cases == ["bf6/beam", "bf8/beam"]
    assert [e.beaufort for e in suite.episodes] == [6, 6, 8, 8]
    assert suite.episodes[0].weather == {"scenario": "bf6", "wind_from_deg": 90.0, "wave_from_deg": 90.0, "current_from_deg": 90.0}
    default = load_suite("default")  # a trawler's day (issue 17 item 6)
    assert sorted({e.beaufort for e in default.episodes}) == [6, 7, 8, 9]
    assert default.conditions == ["haul", "turn_starboard", "turn_port"]
    weather = [e.weather for e in default.episodes]
    east = [math.sin(math.radians(w["wind_from_deg"])) for w in weather]
    assert min(east) < -0.4 and max(east) > 0.4  # weather from both sides
    off = [abs((w["wave_from_deg"] - w["wind_from_deg"] + 180.0) % 360.0 - 180.0) for w in weather]
    assert all(d == pytest.approx(30.0) for d in off)  # the waves 30 deg off the wind
    # its seeds are held out: no training run's ships (seed .. seed + n_envs - 1) or validation episodes use them
    # (every suite against every shipped config: tests/test_train_seeds.py)
    from agents.training.config import load_train_config, training_seeds, validation_seeds

    for name in available("train"):
        cfg = load_train_config(name)
        used = set(training_seeds(cfg)) | {s for part in validation_seeds(cfg) for s in part}
        assert not used & {e.seed for e in default.episodes}, name


@pytest.mark.parametrize("change, key", [
    ({"colour": "red"}, "colour"),
    ({"scenarios": ["bf6", "no_such_weather"]}, "scenarios.1"),
    ({"directions": {"beam": {"wind_deg": 90, "waves_deg": 90}}}, "directions"),
    ({"directions": {"beam": {"wind_deg": 90, "waves_deg": 90, "current_deg": 90, "gusts": 1}}}, "gusts"),
    ({"seeds": [0, 0]}, "seeds"),
    ({"duration_s": -5}, "duration_s"),
    ({"env_overrides": {"no_such_env_key": 1}}, "no_such_env_key"),
    ({"seeds": [True]}, "seeds.0"),
    ({"max_batch": 0}, "max_batch"),
])
def test_bad_suite_names_file_and_key(tmp_path, change, key):
    path = tmp_path / "bad.yaml"
    import yaml

    path.write_text(yaml.safe_dump({**SMOKE, **change}))
    with pytest.raises(ConfigError) as err:
        load_suite(path)
    assert str(path) in str(err.value) and key in str(err.value)


def test_unknown_suite_name():
    with pytest.raises(ConfigError, match="unknown benchmark 'nope'"):
        load_suite("nope")


# ------------------------------------------------------------------------------------------- the runner
@pytest.fixture(scope="module")
def smoke_runs():
    suite = load_suite("smoke")
    return suite, run_benchmark(["zero", "autopilot"], suite, progress=False)


def test_runner_covers_every_episode(smoke_runs):
    suite, runs = smoke_runs
    assert [r.name for r in runs] == ["zero", "autopilot"]
    for run in runs:
        assert [r.episode.index for r in run.episodes] == list(range(len(suite.episodes)))
        assert run.act_errors == 0
        for r in run.episodes:
            # 90 s limit at a 1 s interval: the episodes are truncated there unless they left the corridor
            assert r.trajectory.time_s[-1] == 90.0 or r.metrics["corridor_exit"] == 1.0
            assert np.all(np.diff(r.trajectory.time_s) == 1.0) and r.trajectory.time_s[0] == 1.0
            assert np.all(np.isfinite(list(r.metrics.values())))


def test_runner_records_the_gear_the_ship_and_the_engine_load(smoke_runs):
    """The issue-17 series from the step info and the state (agents.runner): one sample a step each, the task's
    cross-track the gear's (the default reference), the gear trailing the ship along the track, the engine load at
    least the propeller's share, the overload integral non-decreasing with the episode's value its last sample."""
    suite, runs = smoke_runs
    dt = 1.0
    for run in runs:
        for r in run.episodes:
            tr, m = r.trajectory, r.metrics
            assert all(getattr(tr, name).shape == tr.time_s.shape for name in SERIES)
            np.testing.assert_array_equal(tr.cross_track_m, tr.gear_cross_track_m)
            assert np.all(tr.gear_along_m < r.along_m - 100.0)  # the net is about a warp length astern
            assert np.all(tr.engine_load_ratio >= tr.shaft_torque_ratio - 1e-9)
            assert np.all(np.diff(tr.overload_integral_s) >= 0.0) and tr.overload_integral_s[0] >= 0.0
            assert m["overload_integral_s"] == tr.overload_integral_s[-1]
            assert m["peak_engine_load_ratio"] == np.max(tr.engine_load_ratio)
            assert m["thruster_energy_MJ"] == pytest.approx(np.sum(tr.thruster_power_kw) * dt / 1e3)
            assert np.all(tr.trawl_speed_m_s > 0.0) and np.all(tr.thruster_power_kw >= 0.0)


# wall-clock figures: per episode (metrics) and per summary row / controller report (agents.results); every other
# figure of a run is compared for determinism (decision_one_ship_calls, a count, included)
WALL_CLOCK = ("decision_ms_median", "decision_ms_p99", "decision_ms_one_ship_median", "decision_ms_one_ship_p99",
              "decision_ms_batched_per_ship_median", "decision_ms_batched_per_ship_p99", "wall_s")


def _untimed(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in WALL_CLOCK}


def test_runner_is_deterministic(smoke_runs):
    suite, runs = smoke_runs
    again = run_controller("autopilot", suite)
    for a, b in zip(runs[1].episodes, again.episodes):
        assert _untimed(a.metrics) == _untimed(b.metrics)
        np.testing.assert_array_equal(a.trajectory.cross_track_m, b.trajectory.cross_track_m)
    assert [_untimed(r) for r in summarise([runs[1]])] == [_untimed(r) for r in summarise([again])]
    assert _untimed(controller_report(runs[1])) == _untimed(controller_report(again))
    assert set(TIMING_COLUMNS) - {"decision_one_ship_calls"} <= set(WALL_CLOCK)


def test_decision_time_columns(smoke_runs, tmp_path):
    """Both footings (agents.runner) in the summary rows, the controller reports, summary.csv/json and the table:
    present, positive and finite (no test asserts a time)."""
    suite, runs = smoke_runs
    result = write(tmp_path, suite, runs, {}, "test")
    rows = json.loads((tmp_path / "summary.json").read_text())["rows"]
    header = (tmp_path / "summary.csv").read_text().splitlines()[0].split(",")
    reports = json.loads((tmp_path / "controllers.json").read_text())["controllers"]
    for row in rows + list(reports.values()):
        for key in TIMING_COLUMNS:
            assert math.isfinite(row[key]) and row[key] > 0, (key, row)
        assert row["decision_ms_one_ship_p99"] >= row["decision_ms_one_ship_median"]
        assert row["decision_ms_batched_per_ship_p99"] >= row["decision_ms_batched_per_ship_median"]
        # the smoke suite's 90 s episodes: the probe steps its episode to the end, one act call a step
        assert row["decision_one_ship_calls"] == min(ONE_SHIP_CALLS, 90)
        assert "decision_ms_median" not in row  # the ambiguous name is gone from the aggregates
    assert set(TIMING_COLUMNS) <= set(header)
    assert all(r["one_ship_error"] is None for r in reports.values())
    assert "decision ms, one ship a call (median / p99)" in result["table"]
    assert "decision ms per ship in a batch (median / p99)" in result["table"]


def test_summary_without_a_probe_has_nan_one_ship_columns(smoke_runs):
    # a run merged from batches (the Ray backend) has no probe: its one-ship columns are NaN, the table says nan
    from dataclasses import replace

    suite, runs = smoke_runs
    bare = replace(runs[0], one_ship_decision_s=np.zeros(0))
    (row, _) = summarise([bare])
    assert math.isnan(row["decision_ms_one_ship_median"]) and row["decision_one_ship_calls"] == 0
    assert math.isfinite(row["decision_ms_batched_per_ship_median"])
    assert "| nan / nan |" in markdown_table([row], {"zero": {"act_errors": 0}})


class Recording(Controller):
    """The zero action; records the number of ships of every act call (a class list: the probe builds its own)."""

    sizes: list = []
    configs: list = []
    ended: list = []  # the masks of every end_episodes call

    def __init__(self, context, params=None, source="<dict>"):
        super().__init__(context, params, source)
        Recording.configs.append(context.env_config)

    def reset(self, n, seeds=None):
        self._check_reset(n, seeds)

    def act(self, obs, info):
        Recording.sizes.append(len(obs))
        return np.zeros((len(obs), self.context.act_dim), dtype=np.float32)

    def end_episodes(self, ended):
        Recording.ended.append(np.array(ended))


@pytest.fixture()
def recording(tmp_path, monkeypatch):
    monkeypatch.setitem(registry.KINDS, "recording", registry.Kind("tests.test_benchmark:Recording"))
    monkeypatch.setattr(Recording, "sizes", [])
    monkeypatch.setattr(Recording, "configs", [])
    monkeypatch.setattr(Recording, "ended", [])
    spec = tmp_path / "recording.yaml"
    spec.write_text("controller: recording\ndescription: records its batch sizes\n")
    return str(spec)


def test_the_probe_calls_act_with_one_ship(recording):
    # 2 scenarios x 1 direction x 2 seeds in batches of 3: 3 + 1 ships for 20 steps, then the probe: 1 ship, 20 steps
    suite = parse_suite({**SMOKE, "scenarios": ["bf6", "bf8"], "seeds": [0, 1], "duration_s": 20, "max_batch": 3}, "<test>")
    run = run_controller(recording, suite, one_ship_calls=7)
    assert Recording.sizes == [3] * 20 + [1] * 20 + [1] * 7
    # the runner tells the controller which ships' episodes have ended (here all of a batch at its 20th step)
    assert [m.tolist() for m in Recording.ended] == [[True] * 3, [True]]
    assert run.act_calls == 40  # the probe's calls are not the benchmark's
    assert run.one_ship_decision_s.shape == (7,) and np.all(run.one_ship_decision_s > 0)
    Recording.sizes.clear()
    run = run_controller(recording, suite)  # the default probe runs the first episode to its end (20 steps)
    assert Recording.sizes[-20:] == [1] * 20 and run.one_ship_decision_s.shape == (20,)


def test_the_probe_changes_no_metric():
    suite = parse_suite({**SMOKE, "duration_s": 30}, "<test>")
    with_probe, without = run_controller("autopilot", suite), run_controller("autopilot", suite, one_ship_calls=0)
    assert without.one_ship_decision_s.size == 0 and with_probe.one_ship_decision_s.size == 30
    assert (with_probe.act_calls, with_probe.act_errors, with_probe.diagnostics) == (without.act_calls, without.act_errors,
                                                                                      without.diagnostics)
    for a, b in zip(with_probe.episodes, without.episodes):
        assert _untimed(a.metrics) == _untimed(b.metrics)
        np.testing.assert_array_equal(a.north_m, b.north_m)


def test_the_probe_of_a_composite_suite_runs_in_its_first_part(recording, tmp_path):
    import yaml

    part = {**SMOKE, "duration_s": 5}
    (tmp_path / "line.yaml").write_text(yaml.safe_dump({**part, "name": "line"}))
    (tmp_path / "turn.yaml").write_text(yaml.safe_dump({**part, "name": "turn", "env": "trackkeeping_haul_turn"}))
    (tmp_path / "both.yaml").write_text(yaml.safe_dump({"name": "both", "parts": ["turn.yaml", "line.yaml"]}))
    suite = load_suite(tmp_path / "both.yaml")
    times, error = probe_one_ship(registry.load_spec(recording), suite, calls=3)
    assert error is None and times.shape == (3,) and Recording.sizes == [1, 1, 1]
    assert Recording.configs[-1] == suite.parts[0].env_config and Recording.configs[-1].track.kind == "haul_turn"


def test_results_files(smoke_runs, tmp_path):
    suite, runs = smoke_runs
    result = write(tmp_path, suite, runs, {"mpc": "not importable"}, "python evaluate.py --suite smoke")
    for name in ("episodes.csv", "episodes.json", "summary.csv", "summary.json", "controllers.json", "run.json", "table.md",
                 "trajectories.npz"):
        assert (tmp_path / name).is_file(), name
    episodes = json.loads((tmp_path / "episodes.json").read_text())
    assert len(episodes) == 2 * len(suite.episodes)
    assert len((tmp_path / "episodes.csv").read_text().strip().splitlines()) == 1 + 2 * len(suite.episodes)
    summary = json.loads((tmp_path / "summary.json").read_text())["rows"]
    assert [(r["controller"], r["beaufort"]) for r in summary] == [("zero", "6"), ("zero", "8"), ("autopilot", "6"),
                                                                  ("autopilot", "8")]
    # the summary's mean is the mean of the episodes' values
    rms = [e["rms_cross_track_m"] for e in episodes if e["controller"] == "zero" and e["beaufort"] == "6"]
    assert summary[0]["rms_cross_track_m"] == pytest.approx(np.mean(rms))
    assert summary[0]["rms_cross_track_m_ci_low"] <= summary[0]["rms_cross_track_m"] <= summary[0]["rms_cross_track_m_ci_high"]
    controllers = json.loads((tmp_path / "controllers.json").read_text())
    assert controllers["skipped"] == {"mpc": "not importable"} and controllers["controllers"]["zero"]["act_errors"] == 0
    assert "| autopilot | 8 |" in result["table"]
    series = np.load(tmp_path / "trajectories.npz")
    for name in SERIES + ("north_m", "east_m", "along_m"):
        assert series[f"zero/0/{name}"].shape == series["zero/0/time_s"].shape, name


class Flaky(Controller):
    """A controller that raises on every third call and otherwise asks for the zero action (for the error path)."""

    def reset(self, n, seeds=None):
        self._check_reset(n, seeds)
        self.calls = 0

    def act(self, obs, info):
        self.calls += 1
        if self.calls % 3 == 0:
            raise RuntimeError("solver blew up")
        self.last_decision_s = np.full(self.n, 0.25)
        return np.zeros((self.n, self.context.act_dim), dtype=np.float32)

    def diagnostics(self):
        return {"calls": float(self.calls)}


def test_a_controller_that_raises_is_counted_not_fatal(tmp_path, monkeypatch):
    monkeypatch.setitem(registry.KINDS, "flaky", registry.Kind("tests.test_benchmark:Flaky"))
    spec = tmp_path / "flaky.yaml"
    spec.write_text("controller: flaky\ndescription: raises every third call\n")
    suite = parse_suite({**SMOKE, "duration_s": 30}, "<test>")
    run = run_controller(str(spec), suite)
    assert run.act_calls == 30 and run.act_errors == 10  # calls 3, 6, ..., 30
    assert run.messages and "RuntimeError: solver blew up" in run.messages[0]
    assert run.diagnostics == {"calls": 30.0}
    # its own per-ship timing is used where it gave one (20 of the 30 decisions took 250 ms)
    assert run.episodes[0].metrics["decision_ms_median"] == pytest.approx(250.0)
    # the one-ship probe (a fresh controller) times calls 1 and 2; the third raises and ends it, reported apart
    assert run.one_ship_decision_s.shape == (2,) and "RuntimeError: solver blew up" in run.one_ship_error


# ------------------------------------------------------------------------------------------- the CLI
def test_the_cli_warns_of_a_controllers_failed_calls(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(registry.KINDS, "flaky", registry.Kind("tests.test_benchmark:Flaky"))
    spec = tmp_path / "flaky.yaml"
    spec.write_text("controller: flaky\ndescription: raises every third call\n")
    suite = tmp_path / "short.yaml"
    suite.write_text(yaml.safe_dump({**SMOKE, "name": "short", "duration_s": 30}))
    assert evaluate_main(["--controllers", str(spec), "--suite", str(suite), "--out", str(tmp_path / "out"), "--quiet",
                          "--no-plots", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "WARNING flaky: 10 of 30 act calls failed (previous actions applied)" in out and "solver blew up" in out
    machine = json.loads((tmp_path / "out" / "run.json").read_text())["machine"]
    assert {"platform", "processor", "cpu", "cpus", "python", "numerics"} <= set(machine)


def test_the_run_record_names_the_cpu_vendor_and_model(tmp_path):
    """MKL dispatches by the CPU's vendor and OpenBLAS by its model: run.json's machine says both, read from
    /proc/cpuinfo's first processor (a missing file gives None, not an error)."""
    from agents.results import cpu_model

    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: GenuineIntel\nmodel name\t: Intel(R) Xeon(R) Gold 6338\n\n"
                    "processor\t: 1\nvendor_id\t: GenuineIntel\nmodel name\t: Intel(R) Xeon(R) Gold 6338\n")
    assert cpu_model(info) == {"vendor": "GenuineIntel", "model": "Intel(R) Xeon(R) Gold 6338"}
    assert cpu_model(tmp_path / "absent") == {"vendor": None, "model": None}


def test_the_suites_episodes_carry_their_direction_names():
    suite = parse_suite({**SMOKE, "directions": {"bow": {"wind_deg": 30, "waves_deg": 30, "current_deg": 30},
                                                 "beam": {"wind_deg": 90, "waves_deg": 90, "current_deg": 90}}}, "<test>")
    assert {e.direction for e in suite.episodes} == {"bow", "beam"}
    assert all(e.case.endswith("/" + e.direction) for e in suite.episodes)


def test_a_direction_s_angles_are_taken_modulo_360():
    """-30 deg and 390 deg are the compass's 330 and 30 deg, for the wind, the waves and the current alike."""
    suite = parse_suite({**SMOKE, "directions": {"odd": {"wind_deg": -30, "waves_deg": 390, "current_deg": -400}}}, "<test>")
    for e in suite.episodes:
        assert (e.weather["wind_from_deg"], e.weather["wave_from_deg"], e.weather["current_from_deg"]) == pytest.approx(
            (330.0, 30.0, 320.0))


def test_evaluate_cli_runs_the_smoke_suite(tmp_path, capsys):
    assert evaluate_main(["--controllers", "zero", "--suite", "smoke", "--out", str(tmp_path), "--quiet", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "| zero | 6 |" in out and (tmp_path / "metrics_by_bf.png").is_file() and (tmp_path / "trajectories.png").is_file() and (tmp_path / "tradeoff.png").is_file()


def test_worker_processes_give_the_in_process_runner_s_metrics(tmp_path):
    """``--jobs 2`` (agents.process_backend: each controller x batch in a spawned worker) reproduces the in-process
    runner's episode metrics exactly, for a controller with state (the autopilot's integrals and gear line) and a
    stateless one, in suite order; only wall-clock figures may differ."""
    from agents.process_backend import run_benchmark_processes

    suite = load_suite("smoke")
    local = run_benchmark(["autopilot", "zero"], suite, progress=False)
    pooled = run_benchmark_processes(["autopilot", "zero"], suite, jobs=2, progress=False)
    timing = {"decision_ms_median", "decision_ms_p99"}
    for a, b in zip(local, pooled):
        assert a.name == b.name and len(a.episodes) == len(b.episodes) == len(suite.episodes)
        for ea, eb in zip(a.episodes, b.episodes):
            assert ea.episode.index == eb.episode.index
            for key, value in ea.metrics.items():
                if key not in timing:
                    assert eb.metrics[key] == value or (math.isnan(value) and math.isnan(eb.metrics[key])), (a.name, key)
    with pytest.raises(ValueError, match="--jobs"):
        run_benchmark_processes(["zero"], suite, jobs=0, progress=False)


@pytest.mark.parametrize("argv, message", [
    (["--jobs", "0"], "--jobs: expected a positive number"),
    (["--controllers", "autopilot,warp_drive"], "--controllers: unknown controller 'warp_drive'"),
    (["--controllers", "zero,zero"], "named twice"),
    (["--suite", "no_such_suite"], "unknown benchmark 'no_such_suite'"),
])
def test_evaluate_cli_bad_input(tmp_path, capsys, argv, message):
    assert evaluate_main(argv + ["--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_evaluate_py_is_the_benchmark_cli(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--controllers", "nope", "--out", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 2 and "--controllers: unknown controller 'nope'" in res.stderr
