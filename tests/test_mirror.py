"""Mirror pairs (agents.mirror, agents.suite mirror_of, the env's reset option mirror_start): the start mirrored
about the track, the suite's checks of a pair, and the pair table against the episodes' own metrics."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest
import yaml

from agents.mirror import TOLERANCE, mirror_rows, mirror_table, ratio
from agents.results import write
from agents.runner import run_benchmark
from agents.suite import load_suite, parse_suite
from envs import TrackKeepingEnv, TrackKeepingVectorEnv, load_env_config
from envs.kernel import OUT_IDX
from ship.configbase import ConfigError

STARBOARD = {"scenario": "bf8", "wind_from_deg": 90.0, "wave_from_deg": 60.0, "current_from_deg": 120.0}
PORT = {"scenario": "bf8", "wind_from_deg": 270.0, "wave_from_deg": 300.0, "current_from_deg": 240.0}


def _reset_pair(mirror: list[bool], weather: list[dict]) -> TrackKeepingVectorEnv:
    venv = TrackKeepingVectorEnv(2, config=load_env_config("trackkeeping"))
    venv.reset(seed=[5, 5], options={"weather": weather, "mirror_start": mirror})
    return venv


def test_a_mirrored_start_is_the_same_seed_s_offset_negated():
    # the gear (the task point) is put at the drawn offset abeam of the first waypoint, so its cross-track error
    # at the start is exactly the draw: the same seed gives e and, mirrored, -e; the heading error likewise to
    # within the trim's crab (the propeller makes the two sides' crab differ by about 0.1 deg)
    plain = _reset_pair([False, False], [STARBOARD, STARBOARD])
    mirrored = _reset_pair([False, True], [STARBOARD, PORT])
    e_plain, e_mirror = plain.core.out[:, OUT_IDX["cross_track"]], mirrored.core.out[:, OUT_IDX["cross_track"]]
    assert e_plain[0] == e_plain[1] != 0.0
    assert e_mirror[1] == pytest.approx(-e_mirror[0], abs=1e-9)
    assert abs(e_mirror[0]) > 1.0  # a real offset (the spread is +-20 m), not a trivially symmetric zero


def test_mirror_start_option_is_checked():
    venv = TrackKeepingVectorEnv(2, config=load_env_config("trackkeeping"))
    with pytest.raises(ValueError, match="mirror_start"):
        venv.reset(seed=[0, 1], options={"mirror_start": ["yes", "no"]})
    with pytest.raises(ValueError, match="mirror_start.*one bool per ship"):
        venv.reset(seed=[0, 1], options={"mirror_start": [True]})
    single = TrackKeepingEnv(config=load_env_config("trackkeeping"))
    single.reset(seed=3)
    a = single.core.out[:, OUT_IDX["cross_track"]][0]
    single.reset(seed=3, options={"mirror_start": True})
    assert single.core.out[:, OUT_IDX["cross_track"]][0] == pytest.approx(-a, abs=1e-9)


def _suite(directions: dict, env: str = "trackkeeping") -> dict:
    return {"name": "pairs", "env": env, "scenarios": ["bf6"], "directions": directions, "seeds": [0],
            "duration_s": 90, "settle_s": 10}


BEAM = {"wind_deg": 90, "waves_deg": 60, "current_deg": 120}


@pytest.mark.parametrize("mirror, match", [
    ({"wind_deg": 270, "waves_deg": 300, "current_deg": 240, "mirror_of": "stern"}, "expected another direction"),
    ({"wind_deg": 270, "waves_deg": 290, "current_deg": 240, "mirror_of": "beam"}, "waves_deg 290 does not mirror"),
])
def test_a_pair_that_is_no_mirror_image_is_refused(mirror, match):
    with pytest.raises(ConfigError, match=r"directions\.port\.mirror_of.*" + match):
        parse_suite(_suite({"beam": BEAM, "port": mirror}), "<pairs>")


def test_a_pair_on_a_track_with_turns_is_refused():
    mirror = {"wind_deg": 270, "waves_deg": 300, "current_deg": 240, "mirror_of": "beam"}
    with pytest.raises(ConfigError, match="straight track"):
        parse_suite(_suite({"beam": BEAM, "port": mirror}, env="trackkeeping_dogleg_port"), "<pairs>")


def test_the_shipped_mirror_suite_pairs_every_port_direction_with_its_starboard_one():
    suite = load_suite("mirror")
    pairs = {name: d.mirror_of for name, d in suite.config.directions.items() if d.mirror_of}
    assert pairs == {"port_bow": "starboard_bow", "port_beam": "starboard_beam", "port_quarter": "starboard_quarter"}
    assert all(e.mirror_start == (e.direction in pairs) for e in suite.episodes)


def test_ratio_by_hand():
    assert ratio(2.0, 4.0) == ratio(4.0, 2.0) == 2.0
    assert ratio(0.0, 0.0) == 1.0 and ratio(0.0, 0.5) == math.inf


@pytest.fixture(scope="module")
def autopilot_pair(tmp_path_factory):
    # course 030 tests the mirror about the track's course, not about north: a' = 60 - a
    data = _suite({"beam": {"wind_deg": 120, "waves_deg": 90, "current_deg": 150},
                   "port": {"wind_deg": 300, "waves_deg": 330, "current_deg": 270, "mirror_of": "beam"}})
    data.update(scenarios=["bf6", "bf8"], seeds=[0, 1],
                env_overrides={"track": {"kind": "straight", "length_m": 1500, "course_deg": 30}})
    suite = parse_suite(data, "<pairs>")
    runs = run_benchmark(["autopilot"], suite, progress=False)
    out = tmp_path_factory.mktemp("mirror")
    write(out, suite, runs, {}, "test")
    return suite, runs, out


def test_mirror_rows_are_the_episodes_means_side_by_side(autopilot_pair):
    suite, runs, out = autopilot_pair
    rows = mirror_rows(runs, suite)
    assert [(r["scenario"], r["direction"], r["mirror"], r["seeds"]) for r in rows] == [
        ("bf6", "beam", "port", 2), ("bf8", "beam", "port", 2)]
    episodes = runs[0].episodes
    for row in rows:
        for name in ("rms_cross_track_m", "time_over_rated_s"):
            side = np.mean([r.metrics[name] for r in episodes if (r.episode.scenario, r.episode.direction) == (row["scenario"], "beam")])
            other = np.mean([r.metrics[name] for r in episodes if (r.episode.scenario, r.episode.direction) == (row["scenario"], "port")])
            assert (row[name], row[f"{name}_mirror"]) == pytest.approx((side, other))
            assert row[f"{name}_ratio"] == pytest.approx(ratio(side, other))
        # the autopilot (LOS and PID: symmetric laws) on the symmetric ship from mirrored starts: the two sides
        # agree to within the 15 %
        assert row["rms_cross_track_m_ratio"] <= 1.0 + TOLERANCE
    with open(out / "mirror.csv") as f:
        assert len(list(csv.DictReader(f))) == len(rows)
    assert "Mirror pairs" in (out / "table.md").read_text()


def test_a_suite_without_pairs_writes_no_mirror_files(tmp_path):
    suite = parse_suite(_suite({"beam": BEAM}) | {"duration_s": 20}, "<plain>")
    runs = run_benchmark(["zero"], suite, progress=False)
    write(tmp_path, suite, runs, {}, "test")
    assert not (tmp_path / "mirror.csv").exists() and "Mirror pairs" not in (tmp_path / "table.md").read_text()


class _Result:
    """What agents.mirror reads of an episode's result: the episode and its metrics."""

    def __init__(self, episode, rms: float, over: float) -> None:
        self.episode, self.metrics = episode, {"rms_cross_track_m": rms, "time_over_rated_s": over}


class _Run:
    def __init__(self, name: str, episodes: list) -> None:
        self.name, self.episodes = name, episodes


def _fake_run(suite, values: dict) -> _Run:
    """A run whose episodes have the metrics ``values[(direction, seed)]`` = (rms, over)."""
    return _Run("fake", [_Result(e, *values[(e.direction, e.seed)]) for e in suite.episodes])


def test_within_tolerance_by_hand():
    suite = parse_suite(_suite({"beam": BEAM, "port": {"wind_deg": 270, "waves_deg": 300, "current_deg": 240,
                                                      "mirror_of": "beam"}}) | {"seeds": [0, 1]}, "<pairs>")
    edge = 8.0 * (1.0 + TOLERANCE)  # a ratio of exactly 1 + TOLERANCE: within
    cases = {  # (beam rms, over) and (port rms, over) per seed -> the means' ratios -> within?
        "at the edge": ({("beam", 0): (6.0, 0.0), ("beam", 1): (10.0, 0.0), ("port", 0): (edge, 0.0), ("port", 1): (edge, 0.0)}, True),
        "rms 1.5 apart": ({("beam", 0): (8.0, 0.0), ("beam", 1): (8.0, 0.0), ("port", 0): (12.0, 0.0), ("port", 1): (12.0, 0.0)}, False),
        "overload on one side only": ({("beam", 0): (8.0, 0.0), ("beam", 1): (8.0, 0.0), ("port", 0): (8.0, 2.0), ("port", 1): (8.0, 0.0)}, False),
    }
    for name, (values, within) in cases.items():
        (row,) = mirror_rows([_fake_run(suite, values)], suite)
        assert row["within_tolerance"] is within, name
    (row,) = mirror_rows([_fake_run(suite, cases["overload on one side only"][0])], suite)
    assert (row["time_over_rated_s"], row["time_over_rated_s_mirror"], row["time_over_rated_s_ratio"]) == (0.0, 1.0, math.inf)
    (row,) = mirror_rows([_fake_run(suite, cases["at the edge"][0])], suite)
    assert mirror_table([row]).split("\n") == [
        "| controller | BF | pair | rms_cross_track_m (ratio) | time_over_rated_s (ratio) | within 15% |",
        "|---|---|---|---|---|---|",
        "| fake | 6 | beam / port | 8.0 / 9.2 (1.15) | 0.0 / 0.0 (1.00) | yes |"]
    (row,) = mirror_rows([_fake_run(suite, cases["rms 1.5 apart"][0])], suite)
    assert mirror_table([row]).split("\n")[-1] == "| fake | 6 | beam / port | 8.0 / 12.0 (1.50) | 0.0 / 0.0 (1.00) | no |"


def test_a_suite_of_random_directions_has_no_pairs():
    suite = parse_suite(_suite("random"), "<random>")
    assert mirror_rows([_fake_run(suite, {("random", 0): (1.0, 0.0)})], suite) == []


def test_the_pairs_of_a_composite_suite_are_kept_apart_by_condition(tmp_path):
    mirrored = {"beam": BEAM, "port": {"wind_deg": 270, "waves_deg": 300, "current_deg": 240, "mirror_of": "beam"}}
    for name in ("near", "far"):
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(_suite(mirrored) | {"name": name}))
    (tmp_path / "plain.yaml").write_text(yaml.safe_dump(_suite({"beam": BEAM}) | {"name": "plain"}))
    suite = parse_suite({"name": "both", "parts": ["near.yaml", "far.yaml", "plain.yaml"]}, "<composite>", tmp_path)
    values = {"near": (4.0, 0.0), "far": (20.0, 0.0), "plain": (1.0, 0.0)}
    run = _Run("fake", [_Result(e, values[e.condition][0] * (2.0 if e.direction == "port" else 1.0), 0.0)
                        for e in suite.episodes])
    rows = mirror_rows([run], suite)
    assert [(r["condition"], r["rms_cross_track_m"], r["rms_cross_track_m_mirror"]) for r in rows] == [
        ("near", 4.0, 8.0), ("far", 20.0, 40.0)]
    assert "| fake | 6 | far: beam / port |" in mirror_table(rows)
