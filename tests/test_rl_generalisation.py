"""The generalisation suites (configs/benchmarks/generalisation/*.yaml): each loads, and each differs from the
learned policies' training distribution (the shipped policies: configs/envs/trackkeeping.yaml, the trawler) in the
way its description states; their seeds are neither training nor validation seeds. The task-distribution config
(configs/train/ppo_lagrangian_haul.yaml) trains on the haul turn, the heavy gear and the MMG rudder: for it those
three are training conditions, and the suite's long warp, cubic hull, fouled propeller and strong current stay held
out for every shipped config (docs/training.md)."""
from __future__ import annotations

from pathlib import Path

import pytest

from agents.suite import load_suite
from agents.training.config import env_parts, load_train_config, parse_train_config
from ship.config import load_vessel_config
from ship.configbase import CONFIG_ROOT, available, read_yaml
from ship.beaufort import sea_state
from ship.scenario import load_scenario

SUITES = sorted((CONFIG_ROOT / "benchmarks" / "generalisation").glob("*.yaml"))
TRAINED = load_train_config("ppo_lagrangian")


def vessels(suite) -> set[str]:
    return {load_scenario(s).vessel for s in suite.env_config.weather.scenarios}


def test_there_is_a_suite_per_condition_of_issue_11():
    # the six conditions of issue 11, the fouled propeller of issue 19 (item 2) and the reference they are compared
    # with (the training conditions on the same seeds)
    assert {p.stem for p in SUITES} == {"haul_turn", "strong_current", "mmg_rudder", "cubic_hull", "heavy_gear", "long_warp",
                                        "fouled_propeller", "reference"}
    for path in sorted((CONFIG_ROOT.parent / "policies").glob("*/config.yaml")):  # every shipped policy trained on
        env = parse_train_config(read_yaml(path), str(path)).env  # the straight line, or the residual on the mixture
        if path.parent.name == "ppo_lagrangian_residual":
            assert [e.config for e in env.mixture] == [e.config for e in load_train_config("ppo_lagrangian_haul").env.mixture]
        else:
            assert env.config == "trackkeeping", path
    for name in available("train"):
        cfg = load_train_config(name)
        assert cfg.env.config == "trackkeeping" or name in ON_THE_MIXTURE and cfg.env.mixture is not None


ON_THE_MIXTURE = ("ppo_lagrangian_haul", "ppo_lagrangian_residual", "ppo_shield_residual",
                  "ppo_lagrangian_residual_fast")  # the task distribution (the fast one: 4x the ships of each entry)


@pytest.mark.parametrize("name", ON_THE_MIXTURE[1:])
def test_the_residual_configs_train_on_the_haul_mixture_itself(name):
    def entries(config: str) -> list[tuple]:
        return [(p.name, p.config.vessel_source(), p.config.track) for p in env_parts(load_train_config(config))]

    def ships(config: str) -> list[int]:
        return [p.ships for p in env_parts(load_train_config(config))]

    assert entries(name) == entries("ppo_lagrangian_haul")
    factor = 4 if name.endswith("_fast") else 1
    assert ships(name) == [factor * n for n in ships("ppo_lagrangian_haul")]


@pytest.mark.parametrize("path", SUITES, ids=lambda p: p.stem)
def test_each_suite_loads_with_held_out_seeds(path: Path):
    suite = load_suite(path)
    assert len(suite.episodes) >= 8
    ev = TRAINED.evaluation
    validation = set(range(ev.first_seed, ev.first_seed + ev.episodes))
    training = set(range(TRAINED.seed, TRAINED.seed + TRAINED.n_envs))
    assert not {e.seed for e in suite.episodes} & (validation | training)


def test_the_conditions_are_outside_the_training_distribution():
    base = load_vessel_config("trawler")
    by = {p.stem: load_suite(p) for p in SUITES}
    assert by["haul_turn"].env_config.track.kind == "haul_turn"
    (current,) = {load_scenario(s).current.speed_ms for s in by["strong_current"].env_config.weather.scenarios}
    assert current == 1.0  # the BF 9 table's current is 0.75 m/s (configs/scenarios/bf9.yaml takes it from the table)
    (rudder,) = vessels(by["mmg_rudder"])
    assert load_vessel_config(rudder).rudder.model == "mmg2015" != base.rudder.model
    (hull,) = vessels(by["cubic_hull"])
    assert load_vessel_config(hull).hull.model == "mmg_cubic" != base.hull.model
    (heavy,) = vessels(by["heavy_gear"])
    assert load_vessel_config(heavy).trawl.pull_t == 48.0 > base.trawl.pull_t == 40.0
    (long,) = vessels(by["long_warp"])
    assert load_vessel_config(long).trawl.warp_length_m == 800.0 > base.trawl.warp_length_m == 500.0
    (fouled,) = vessels(by["fouled_propeller"])  # issue 19: a chart the rpm shield's model does not know
    fouled_propeller = load_vessel_config(fouled).propeller
    assert (fouled_propeller.thrust_factor, fouled_propeller.torque_factor) == (0.986, 1.054)
    assert (base.propeller.thrust_factor, base.propeller.torque_factor) == (1.0, 1.0)


HELD_OUT = ("long_warp", "cubic_hull", "fouled_propeller")  # vessels no shipped training config uses (and the current)
TRAINED_BY_THE_MIXTURE = ("haul_turn", "heavy_gear", "mmg_rudder")  # the haul mixture's training conditions


def current_ms(scenario: str) -> float:
    """A scenario's current, m/s (the Beaufort table's where it gives none)."""
    sc = load_scenario(scenario)
    if not sc.current.enabled:
        return 0.0
    return sc.current.speed_ms if sc.current.speed_ms is not None else sea_state(sc.beaufort).current_speed


def training_conditions(name: str) -> tuple[set[str], set[str], float]:
    """(vessels, track kinds, the strongest current in m/s) of a shipped training config's environments."""
    parts = env_parts(load_train_config(name))
    currents = [current_ms(s) for p in parts for s in p.config.weather.scenarios]
    return {p.config.vessel_source() for p in parts}, {p.config.track.kind for p in parts}, max(currents)


@pytest.mark.parametrize("name", available("train"))
def test_the_held_out_conditions_stay_outside_every_training_config(name):
    by = {p.stem: load_suite(p) for p in SUITES}
    trained_vessels, tracks, current = training_conditions(name)
    for condition in HELD_OUT:
        assert not vessels(by[condition]) & trained_vessels, (name, condition)
    (strong,) = {current_ms(s) for s in by["strong_current"].env_config.weather.scenarios}
    assert current == 0.75 < strong == 1.0, name
    inside = {c for c in TRAINED_BY_THE_MIXTURE if vessels(by[c]) <= trained_vessels
              and by[c].env_config.track.kind in tracks}
    assert inside == (set(TRAINED_BY_THE_MIXTURE) if name in ON_THE_MIXTURE else set()), name
