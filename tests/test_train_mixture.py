"""Training on a task distribution (issue 19 item 1; envs/mixture.py, agents/training/config.py ``env.mixture``): the
mixture concatenates its parts in order, each reset with its own ships' seeds and its infos naming each ship's
config; parts whose spaces differ are refused naming the entry; the rpm shield and the episode monitor work on it;
a training config with a mixture validates (a broken one names the key), trains and resumes; and the shipped mixture
has weather from both sides and keeps the generalisation suite's held-out variants out.

Small parts on the nominal trawler (one compiled plant), 15-20 s episodes."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest
import yaml

from agents.training.cli import main as train_main
from agents.training.config import env_parts, load_train_config, parse_train_config, validation_seeds
from agents.training.wrappers import EpisodeMonitor, ShieldVecEnv
from envs.config import load_env_config
from envs.mixture import MixtureVecEnv
from envs.sb3 import TrackKeepingSB3VecEnv
from ship.configbase import ConfigError

STRAIGHT = load_env_config("trackkeeping", time_limit_s=20)
# another track, another rpm range (so other action scales: each part's shield must use its own)
DOGLEG = load_env_config("trackkeeping_dogleg_port", time_limit_s=15, actions={"rpm_range": [70, 100]})
NAMES = ["trackkeeping"] * 2 + ["trackkeeping_dogleg_port"] * 3


@pytest.fixture(scope="module")
def mixture():
    return MixtureVecEnv.from_configs([(STRAIGHT, 2), (DOGLEG, 3)])


def separate():
    """The two parts as plain adapters, seeded as the mixture seeds them with seed 5: ships 0-1 and 2-4."""
    a, b = TrackKeepingSB3VecEnv(2, STRAIGHT), TrackKeepingSB3VecEnv(3, DOGLEG)
    a.seed(5)
    b.seed(7)
    return a, b


def actions(steps: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (steps, 5, 4)).astype(np.float32)


def without_wall_time(infos):
    """The infos but their wall-clock time (``episode.t``) and the mixture's ``env_config``, arrays as lists."""
    def plain(key, value):
        return {**value, "t": None} if key == "episode" else value.tolist() if isinstance(value, np.ndarray) else value

    return [{k: plain(k, v) for k, v in info.items() if k != "env_config"} for info in infos]


def test_the_mixture_concatenates_its_parts_in_order_each_reset_with_its_own_seeds(mixture):
    assert (mixture.num_envs, mixture.names, mixture.ship_env) == (5, ["trackkeeping", "trackkeeping_dogleg_port"], NAMES)
    assert mixture.slices == [slice(0, 2), slice(2, 5)]
    mixture.seed(5)  # ship i: seed 5 + i, so the dog-leg's ships 7, 8, 9
    obs = mixture.reset()
    a, b = separate()
    assert np.array_equal(obs, np.concatenate([a.reset(), b.reset()]))
    assert [i["env_config"] for i in mixture.reset_infos] == NAMES
    assert [{k: v for k, v in i.items() if k != "env_config"} for i in mixture.reset_infos] == a.reset_infos + b.reset_infos
    ended = set()
    for act in actions(22):
        obs, rewards, dones, infos = mixture.step(act)
        oa, ra, da, ia = a.step(act[:2])
        ob, rb, db, ib = b.step(act[2:])
        assert np.array_equal(obs, np.concatenate([oa, ob])) and np.array_equal(rewards, np.concatenate([ra, rb]))
        assert np.array_equal(dones, np.concatenate([da, db])) and rewards.dtype == np.float32
        assert [i["env_config"] for i in infos] == NAMES
        assert without_wall_time(infos) == without_wall_time(ia + ib)
        ended |= {(NAMES[i], infos[i]["episode"]["l"]) for i in np.flatnonzero(dones)}
    assert ended == {("trackkeeping", 20), ("trackkeeping_dogleg_port", 15)}  # each part's own time limit
    assert mixture.env_is_wrapped(object) == [False] * 5
    assert mixture.get_attr("num_envs", [4, 0]) == [3, 2]  # in the order asked, from each ship's part


def test_parts_of_other_spaces_or_one_name_are_refused_naming_the_entry():
    no_thruster = load_env_config("trackkeeping", name="no_thruster", time_limit_s=20, actions={"thruster": False})
    wider = load_env_config("trackkeeping", name="wider", observation={"clip": 8})
    with pytest.raises(ConfigError, match=r"^mix.yaml: key 'env.mixture.1': entry 1 \('no_thruster'\) has the action "
                                          r"space Box\(-1.0, 1.0, \(2,\), float32\), entry 0 \('trackkeeping'\)"):
        MixtureVecEnv.from_configs([(STRAIGHT, 1), (no_thruster, 1)], "mix.yaml", "env.mixture")
    with pytest.raises(ConfigError, match=r"key 'mixture.2': entry 2 \('wider'\) has the observation space"):
        MixtureVecEnv.from_configs([(STRAIGHT, 1), (DOGLEG, 1), (wider, 1)])
    with pytest.raises(ConfigError, match=r"key 'mixture.1': entries 0 and 1 are both named 'trackkeeping'"):
        MixtureVecEnv.from_configs([(STRAIGHT, 1), ("trackkeeping", 1)])
    # built parts are checked too (the class itself, not only the configs)
    with pytest.raises(ConfigError, match=r"key 'mixture.1': entry 1 \('no_thruster'\) has the action space"):
        MixtureVecEnv([TrackKeepingSB3VecEnv(1, STRAIGHT), TrackKeepingSB3VecEnv(1, no_thruster)])


def test_the_shield_and_the_monitor_work_on_the_mixture(mixture):
    shielded = ShieldVecEnv(mixture, 0.05)
    monitor = EpisodeMonitor(shielded, settle_s=5.0)
    assert [s.n_half for _, s, _ in shielded.parts] == pytest.approx([0.2, 0.25])  # each part's own rpm scaling
    a, b = separate()
    alone = [EpisodeMonitor(ShieldVecEnv(env, 0.05), settle_s=5.0) for env in (a, b)]
    monitor.seed(5)
    monitor.reset()
    for m in alone:
        m.reset()
    full = np.ones((5, 4), dtype=np.float32)  # full rpm: the shield lowers it
    for _ in range(21):
        _, _, _, infos = monitor.step(full)
        ia = alone[0].step(full[:2])[3]
        ib = alone[1].step(full[2:])[3]
        keys = ("shield_projected", "shield_requested_rpm", "shield_feasible_rpm")
        assert [[i[k] for k in keys] for i in infos] == [[i[k] for k in keys] for i in ia + ib]
    assert shielded.projections > 0 and shielded.steps == 5 * 21
    finished = monitor.drain()
    assert [list(f["env_config"]) for f in finished] == [NAMES[2:], NAMES[:2]]  # the dog-leg's end first (15 s)
    own = [alone[1].drain()[0], alone[0].drain()[0]]
    for f, o in zip(finished, own):
        assert {k: list(f[k]) for k in o} == {k: list(o[k]) for k in o}


MIXED = {"algorithm": "ppo", "timesteps": 96, "seed": 3,  # one rollout of 32 steps of 3 ships
         "env": {"mixture": [{"config": "trackkeeping", "overrides": {"time_limit_s": 30}, "ships": 2},
                             {"config": "trackkeeping_dogleg_starboard", "overrides": {"time_limit_s": 20}, "ships": 1}]},
         "policy": {"net_arch": [8, 8]}, "hyperparameters": {"n_steps": 32, "batch_size": 32, "n_epochs": 1},
         "constraint": {"cost_limit": 1.0}, "shield": {"enabled": True},
         "evaluation": {"episodes": 3, "every_steps": 96, "settle_s": 10}, "checkpoint": {"every_steps": 96}}


def test_a_training_config_with_a_mixture_validates():
    cfg = parse_train_config(MIXED, "mixed.yaml")
    assert cfg.n_envs == 3  # the entries' ships
    assert [(p.name, p.ships, p.config.time_limit_s) for p in env_parts(cfg, "mixed.yaml")] == [
        ("trackkeeping", 2, 30.0), ("trackkeeping_dogleg_starboard", 1, 20.0)]
    assert validation_seeds(cfg) == [[900000, 900001], [900002]]
    assert parse_train_config(cfg.model_dump(mode="json"), "config.yaml") == cfg  # what a run folder's config.yaml reads
    single = parse_train_config({"algorithm": "ppo"}, "single.yaml")  # the one-config form stays as it was
    assert (single.env.config, single.env.mixture, single.n_envs) == ("trackkeeping", None, 64)
    shipped = load_train_config("ppo_lagrangian_haul")
    assert shipped.n_envs == 64 and len(env_parts(shipped)) == 8


def entry(i: int, **change):
    data = json.loads(json.dumps(MIXED))
    data["env"]["mixture"][i].update(change)
    return data


@pytest.mark.parametrize("data, message", [
    (entry(1, ships=0), "key 'env.mixture.1.ships': Input should be greater than or equal to 1"),
    ({**MIXED, "env": {"mixture": [{"config": "trackkeeping"}]}}, "key 'env.mixture.0.ships': Field required"),
    (entry(0, colour="red"), "key 'env.mixture.0.colour': unknown key"),
    ({**MIXED, "env": {"mixture": []}}, "key 'env.mixture': List should have at least 1 item"),
    ({**MIXED, "env": {**MIXED["env"], "config": "trackkeeping"}}, "key 'env': Value error, give either 'config'"),
    ({**MIXED, "n_envs": 4}, "key 'n_envs': 4, but the ships of 'env.mixture' sum to 3 (2 + 1)"),
    ({**MIXED, "evaluation": {"episodes": 1}}, "key 'evaluation.episodes': 1 validation episodes for 2 mixture entries"),
])
def test_a_broken_mixture_config_names_the_key(data, message):
    with pytest.raises(ConfigError) as err:
        parse_train_config(data, "mixed.yaml")
    assert str(err.value).startswith("mixed.yaml: key ") and message in str(err.value)


@pytest.mark.parametrize("change, message", [
    ({"config": "no_such_env"}, "mixed.yaml: key 'env.mixture.1': unknown env 'no_such_env'"),
    ({"overrides": {"actions": {"thruster": False}}}, "mixed.yaml: key 'env.mixture.1': entry 1 "
                                                      "('trackkeeping_dogleg_starboard') has the action space"),
    ({"config": "trackkeeping"}, "mixed.yaml: key 'env.mixture.1': entries 0 and 1 are both named 'trackkeeping'"),
    ({"overrides": {"task": {"reference": "ship"}}}, "key 'env.mixture.1': entry 1 ('trackkeeping_dogleg_starboard') "
                                                     "has the task"),
])
def test_a_mixture_of_bad_or_mismatched_environments_names_the_entry(change, message):
    with pytest.raises(ConfigError) as err:
        env_parts(parse_train_config(entry(1, **change), "mixed.yaml"), "mixed.yaml")
    assert message in str(err.value)


def test_train_py_refuses_a_mismatched_mixture_before_writing(tmp_path, capsys):
    config = tmp_path / "mixed.yaml"
    config.write_text(yaml.safe_dump(entry(1, overrides={"observation": {"clip": 8}})))
    assert train_main(["--config", str(config), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert f"{config}: key 'env.mixture.1': entry 1 ('trackkeeping_dogleg_starboard') has the observation space" in err
    assert not (tmp_path / "run").exists()


def test_a_mixture_trains_validates_each_entry_and_resumes(tmp_path):
    from agents.training.run import train_run

    out, console = tmp_path / "run", io.StringIO()
    summary = train_run(parse_train_config(MIXED, "mixed.yaml"), out, "test", console=console)
    # the console's table (keys cut at 36 characters) leaves the per-entry curves to TensorBoard
    assert "total_timesteps" in console.getvalue() and "_by_env" not in console.getvalue()
    assert summary["timesteps"] == 96 and summary["n_envs"] == 3
    by_env = summary["final_validation"]["by_env"]
    assert {k: v["episodes"] for k, v in by_env.items()} == {"trackkeeping": 2.0, "trackkeeping_dogleg_starboard": 1.0}
    assert {k: v["length"] for k, v in by_env.items()} == {"trackkeeping": 30.0, "trackkeeping_dogleg_starboard": 20.0}
    spaces = json.loads((out / "spaces.json").read_text())
    assert spaces["env_config"] == "mixture" and spaces["mixture"] == [
        {"env_config": "trackkeeping", "ships": 2}, {"env_config": "trackkeeping_dogleg_starboard", "ships": 1}]
    assert len(spaces["action_names"]) == 4
    header = (out / "monitor.csv").read_text().splitlines()[0]
    assert '"env_id": "trackkeeping,trackkeeping_dogleg_starboard"' in header
    resumed = train_run(parse_train_config({**MIXED, "timesteps": 192}, "mixed.yaml"), out, "test", resume=True)
    assert (resumed["timesteps"], resumed["resumed_from"]) == (192, 96)


def test_the_shipped_mixture_has_weather_from_both_sides_and_keeps_the_held_out_variants_out():
    cfg = load_train_config("ppo_lagrangian_haul")
    parts = env_parts(cfg)
    ships = {p.name: p.ships for p in parts}
    # every entry draws its directions each episode: wind from U[0, 360), the waves +-30 deg off it, the current
    # U[0, 360), so from port and from starboard alike
    assert all(p.config.weather.random_directions and p.config.weather.wave_spread_deg == 30 for p in parts)
    assert all(p.config.weather.scenarios == ["bf6", "bf7", "bf8", "bf9"] for p in parts)
    # the turns both ways, in equal shares
    assert ships["trackkeeping_haul_turn"] == ships["trackkeeping_haul_turn_port"] == 4
    assert ships["trackkeeping_dogleg_port"] == ships["trackkeeping_dogleg_starboard"] == 8
    turns = {p.name: getattr(p.config.track, "turn", None) for p in parts if p.config.track.kind == "haul_turn"}
    assert turns == {"trackkeeping_haul_turn": "starboard", "trackkeeping_haul_turn_port": "port"}
    # training variants; the generalisation suite's long warp, cubic hull and fouled propeller stay held out
    assert {p.config.vessel_source() for p in parts} == {"trawler", "trawler_heavy_gear", "trawler_mmg_rudder"}
    assert len({p.config.model_dump_json(exclude={"name"}) for p in parts}) == len(parts)  # no two entries alike
