"""Contracts of the environment layer that the mutation score (``python -m tests.mutation --target envs``) found
unpinned: each test names the behaviour it holds and derives its numbers by hand in the test (conventions as in
tests/test_env_values.py: north x, east y, courses clockwise from north, cross-track > 0 to starboard)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from envs.config import HaulTurnTrack
from envs.track import Track, haul_turn_points


# ------------------------------------------------------------------------------------------- track
def test_port_haul_turn_goes_to_port():
    """A haul turn to port from course 0: out 600 m north, a half circle of diameter 2,000 m about the centre
    (600, -1000) as 36 chords of 5 deg, and back 600 m south on the line 2,000 m to the west. The first waypoint turn
    is half a chord's angle (2.5 deg) to port, so negative; the turns sum to -180 deg."""
    points = haul_turn_points(HaulTurnTrack(kind="haul_turn", turn="port"))
    np.testing.assert_allclose(points[1], [600.0, 0.0], atol=1e-9)  # the end of the outward leg
    np.testing.assert_allclose(points[19], [1600.0, -1000.0], atol=1e-9)  # the arc's midpoint: centre + R ahead
    np.testing.assert_allclose(points[-2], [600.0, -2000.0], atol=1e-9)
    np.testing.assert_allclose(points[-1], [0.0, -2000.0], atol=1e-9)
    turns = Track(points).column["turn_after"]
    assert turns[0] == pytest.approx(-math.radians(2.5), abs=1e-12)
    assert turns[1] == pytest.approx(-math.radians(5.0), abs=1e-12)
    assert turns.sum() == pytest.approx(-math.pi, abs=1e-12)


def test_a_ship_on_a_waypoints_perpendicular_is_on_the_next_leg():
    """Track.advance moves a ship on when it reaches the perpendicular through the segment's end waypoint (along >=
    length, the same boundary as the track end's ``finished``): exactly at (100, 0) of the track (0,0)-(100,0)-(100,100)
    it is on leg 1, 1 mm before it still on leg 0."""
    track = Track(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]))
    seg = track.advance(np.array([0, 0]), np.array([100.0, 99.999]), np.array([0.0, 0.0]))
    assert seg.tolist() == [1, 0]


# ------------------------------------------------------------------------------------------- vector env
def test_autoreset_step_reset_info_keeps_its_types():
    """The reset-only keys that a NEXT_STEP autoreset step carries have the types reset() gives them: the scenario
    index and the Beaufort number are integers (an index into the config's scenario list), the angles floats."""
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2, max_episode_steps=1)
    _, first = venv.reset(seed=0)
    venv.step(np.zeros((2, 4)))  # truncated after one step
    *_, info = venv.step(np.zeros((2, 4)))  # the ships start their next episode
    assert info["_scenario"].all()
    for key in ("scenario", "beaufort"):
        assert first[key].dtype.kind == "i" and info[key].dtype.kind == "i", key
    for key in ("wind_from_deg", "time_limit_s"):
        assert info[key].dtype == np.float64, key


# ------------------------------------------------------------------------------------------- observations
def test_decode_refuses_a_wrong_shape_naming_it():
    """observations.decode takes (N, 26) observations: a 1-D row or a row with a column too many or too few is
    refused with a ValueError that says the shape expected and the shape given."""
    from envs.observations import NAMES, decode

    assert len(NAMES) == 26
    for shape in ((26,), (2, 25), (2, 27)):
        with pytest.raises(ValueError, match=rf"^obs must have shape \(N, 26\), got {re.escape(str(shape))}$"):
            decode(np.zeros(shape), {})


def test_decode_of_float32_observations_is_done_in_float64():
    """The env emits float32 observations; decode returns float64 physical values computed from them without
    rounding back to float32: along_track 0.1f x the 800 m track length = 80.0000011920929 m (float32(0.1) =
    0.100000001490116), rpm -> n = obs x n_half + n_mid exactly in float64."""
    from envs.observations import NAMES, decode

    scales = {"speed": 1.5, "corridor": 157.0, "along_scale": 800.0, "waypoint_scale": 500.0, "rudder_max": 0.6,
              "n_mid": 88.0 / 60.0, "n_half": 12.0 / 60.0, "max_thrust": 175e3, "warp": 500.0, "clip": 5.0}
    obs = np.zeros((1, len(NAMES)), dtype=np.float32)
    obs[0, NAMES.index("along_track")] = 0.1
    obs[0, NAMES.index("rpm")] = 0.3
    value = decode(obs, scales)
    assert value["along_track"].dtype == np.float64
    assert value["along_track"][0] == float(np.float32(0.1)) * 800.0
    assert float(np.float32(0.1)) * 800.0 == pytest.approx(80.0000011920929, abs=1e-12)
    assert value["rpm"][0] == float(np.float32(0.3)) * (12.0 / 60.0) + 88.0 / 60.0


# ------------------------------------------------------------------------------------------- core
def test_rest_info_is_a_step_info_of_ships_that_did_not_move():
    """core.rest_info (the info of ships just reset, and agents.reset_instruments) has the step info's keys with the
    same dtypes: zero cost, zero reward terms, no clipped actions (an integer count), is_success False (a bool)."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    core = TrackKeepingCore(load_env_config(None), 2)
    core.reset(np.arange(2))
    step = core.step(np.zeros((2, 4))).info
    rest = core.rest_info(np.array([1]))
    assert sorted(rest) == sorted(step)
    for key, value in step.items():
        if key == "rewards":
            assert sorted(rest[key]) == sorted(value)
            assert all(rest[key][t].tolist() == [0.0] for t in value)
            continue
        assert rest[key].dtype == value.dtype and rest[key].shape == (1,), key
    assert rest["cost"].tolist() == [0.0] and rest["clipped_actions"].tolist() == [0]
    assert step["clipped_actions"].dtype.kind == "i" and step["clipped_actions_total"].dtype.kind == "i"  # counts
    assert rest["is_success"].tolist() == [False]


def test_vector_env_seeding_of_its_own_generator_and_bad_seed_lists():
    """reset(seed=s) seeds the vector env's own np_random with s (gymnasium's VectorEnv convention; the ships get s + i);
    a list of per-ship seeds seeds only the ships and leaves it alone; a list of the wrong length is refused, naming
    both lengths."""
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2)
    venv.reset(seed=5)
    assert venv.np_random_seed == 5
    venv.reset(seed=[3, 4])
    assert venv.np_random_seed == 5
    with pytest.raises(ValueError, match=r"^seed: expected an int or 2 seeds, got 3$"):
        venv.reset(seed=[1, 2, 3])


def test_nested_reward_info_carries_its_own_masks():
    """with_masks: the step info's nested ``rewards`` dict has a gymnasium ``_term`` mask beside every term, and the
    masks are the ships' mask (all True on a plain step)."""
    from envs import TrackKeepingVectorEnv
    from envs.rewards import TERMS

    venv = TrackKeepingVectorEnv(2)
    venv.reset(seed=0)
    *_, info = venv.step(np.zeros((2, 4)))
    assert sorted(info["rewards"]) == sorted(list(TERMS) + [f"_{t}" for t in TERMS])
    for t in TERMS:
        assert info["rewards"][f"_{t}"].tolist() == [True, True], t


def _autoreset_step_pending():
    """A two-ship vector env whose episodes were just truncated (max_episode_steps 1): its next step resets both."""
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2, max_episode_steps=1)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 4)))
    return venv


def test_autoreset_step_ignores_the_reset_ships_actions_but_not_bad_input():
    """NEXT_STEP: the step that resets a ship ignores its action (a NaN there is not refused, and no component counts
    as clipped), but input that is not an (N, 4) array of real numbers is refused as on any step: booleans, strings and
    complex numbers with the TypeError, a scalar with the shape's ValueError. (Before the fix, the autoreset step's
    float64 copy turned booleans and digit strings into accepted actions.)"""
    venv = _autoreset_step_pending()
    *_, info = venv.step(np.array([[np.nan, 5.0, 0.0, 0.0], [0.0, np.nan, np.inf, 0.0]]))
    assert info["clipped_actions"].tolist() == [0, 0]
    for bad in (np.zeros((2, 4), dtype=bool), np.array([["0"] * 4] * 2), np.zeros((2, 4), dtype=complex)):
        venv = _autoreset_step_pending()
        with pytest.raises(TypeError, match="actions must be real numbers"):
            venv.step(bad)
    with pytest.raises(ValueError, match=r"actions must have shape \(N, 4\)"):
        _autoreset_step_pending().step(np.float32(0.0))


def test_info_masks_are_boolean_arrays_of_the_ships():
    """gymnasium's ``_key`` masks of the reset and step infos are bool arrays over the ships (True: the key holds for
    that ship), not numbers."""
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2)
    _, reset_info = venv.reset(seed=0)
    *_, step_info = venv.step(np.zeros((2, 4)))
    for info, key in ((reset_info, "_scenario"), (reset_info, "_time_limit_s"), (step_info, "_cost"),
                      (step_info, "_is_success")):
        assert info[key].dtype == np.bool_ and info[key].tolist() == [True, True], key


def test_same_step_autoreset_marks_the_final_observation_and_info():
    """SAME_STEP (the SB3 adapter's mode): the step that ends both ships' episodes (max_episode_steps 1) carries
    gymnasium's ``final_obs`` (an object array of each ship's last observation) and ``final_info`` (the ended step's
    info, with its own ``_key`` masks), each under a mask of the ships that ended (``_final_obs``, ``_final_info``)."""
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2, max_episode_steps=1, autoreset_mode="SameStep")
    venv.reset(seed=0)
    *_, truncated, info = venv.step(np.zeros((2, 4)))
    assert truncated.tolist() == [True, True]
    assert info["_final_obs"].tolist() == [True, True] and info["_final_info"].tolist() == [True, True]
    assert info["final_obs"].dtype == object and info["final_obs"][0].shape == (26,)
    assert info["final_info"]["_cost"].tolist() == [True, True]
    assert info["final_info"]["time_s"].tolist() == [1.0, 1.0]  # one control interval of 1 s


def test_sb3_adapter_defaults_to_one_ship():
    """TrackKeepingSB3VecEnv() is one ship of the default config, as the vector env and gym.make give one."""
    from envs.sb3 import TrackKeepingSB3VecEnv

    venv = TrackKeepingSB3VecEnv()
    assert venv.num_envs == 1 and venv.venv.num_envs == 1
    assert venv.venv.config.name == "trackkeeping"


def test_vector_env_spaces_metadata_and_refused_modes():
    """A vector env of 3 ships: batched spaces (3, 4) and (3, 26); its own metadata says its autoreset mode (gymnasium's
    wrappers read it), the class keeps NEXT_STEP; an unsupported render or autoreset mode is refused naming it."""
    from gymnasium.vector import AutoresetMode

    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(3, autoreset_mode="SameStep")
    assert venv.action_space.shape == (3, 4) and venv.observation_space.shape == (3, 26)
    assert venv.single_action_space.low.tolist() == [-1.0] * 4 and venv.single_action_space.high.tolist() == [1.0] * 4
    assert venv.single_observation_space.low.tolist() == [-5.0] * 26  # the default clip
    assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert TrackKeepingVectorEnv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    with pytest.raises(ValueError, match=r"^render_mode must be one of \['rgb_array'\] or None, got 'human'$"):
        TrackKeepingVectorEnv(1, render_mode="human")
    with pytest.raises(ValueError, match="^autoreset_mode DISABLED is not supported: use NEXT_STEP or SAME_STEP$"):
        TrackKeepingVectorEnv(1, autoreset_mode="Disabled")


def test_a_weather_option_that_is_not_a_mapping_is_refused_naming_its_type():
    from envs import TrackKeepingEnv

    with pytest.raises(ValueError, match=r"reset option 'weather': expected a mapping .*\(or None\), got int$"):
        TrackKeepingEnv().reset(options={"weather": 5})


# ------------------------------------------------------------------------------------------- the control interval
def test_a_half_second_control_interval_scales_time_limits_and_rates(tmp_path):
    """The trawler with a 0.5 s control interval (instead of 1 s, where x dt and / dt agree): a step is 0.5 s of
    ``time_s``; the 800 m line at the slowest acceptable 0.75 x 3 kn = 1.1575 m/s takes 691.14 s = 1383 steps; the
    progress term pays 0.5 m / (V x 0.5 s) = 1 / V; the rudder term is -|d delta| / (2.32 deg/s x 0.5 s), the rpm term
    -|d n_ref| / (10 rpm/s x 0.5 s)."""
    from envs import rewards
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from ship import units
    from tests.test_env_values import ALL_ONE, V, calm_env, evaluate, hand_state

    (tmp_path / "trawler_half_second.yaml").write_text(
        "base: trawler\nname: trawler_half_second\nintegration:\n  control_interval_s: 0.5\n")
    (tmp_path / "calm_half.yaml").write_text(f"name: calm_half\ndescription: calm, 0.5 s interval (tests)\nvessel: "
                                             f"{tmp_path / 'trawler_half_second.yaml'}\nduration_s: 600\n")
    config = {"weather": {"scenarios": [str(tmp_path / "calm_half.yaml")], "random_directions": False},
              "initial": {"cross_track_m": 0, "heading_deg": 0}, "reward": {"weights": ALL_ONE},
              "task": {"reference": "ship", "speed": "log"}}
    core = TrackKeepingCore(load_env_config(config), 1)
    assert core.dt == 0.5
    assert core.max_episode_steps == math.ceil(800.0 / (0.75 * V) / 0.5) == 1383
    core.reset(np.array([0]))
    assert core.max_steps[0] == 1383  # this episode's limit: the calm-water schedule
    assert core.step(np.zeros((1, 4))).info["time_s"].tolist() == [0.5]
    prev = hand_state(core, x=100.0, u=V, delta=0.02, n=units.rpm_to_rps(88.0))
    new = hand_state(core, x=100.5, u=V, delta=0.03, n=units.rpm_to_rps(88.0), n_ref=units.rpm_to_rps(89.0))
    o = evaluate(core, "compiled", prev, new, 100.0, 100.5, calm_env(core))
    assert o["reward_progress"] == pytest.approx(0.5 / (V * 0.5), abs=1e-12)
    assert o["reward_rudder"] == pytest.approx(-0.01 / (math.radians(2.32) * 0.5), abs=1e-12)
    assert o["reward_rpm"] == pytest.approx(-1.0 / (10.0 * 0.5), abs=1e-12)
    assert o["reward"] == pytest.approx(sum(o[f"reward_{t}"] for t in rewards.TERMS), abs=1e-12)


def test_a_non_finite_plant_state_is_reported_naming_the_ship_and_the_state():
    """A state the plant overflows on (ship 1 at u = 1e200 m/s) makes the step raise, naming the ship and the first
    non-finite state (in STATE order) of the plant's own answer to the same inputs, then the previous state; ship 0's
    sane state is not blamed."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from ship.model import IDX, STATE

    core = TrackKeepingCore(load_env_config(None), 2)
    core.reset(np.arange(2))
    core.state = core.state.copy()
    core.state[1, IDX["u"]] = 1e200
    cmd, _ = core.actions.commands(np.zeros((2, 4)), core.state)
    answer = core.sim.control_step(core.state, cmd, core.weather.env)
    assert np.isfinite(answer[0]).all()
    first = STATE[int(np.flatnonzero(~np.isfinite(answer[1]))[0])]
    with pytest.raises(RuntimeError, match=rf"^the plant returned a non-finite state '{first}' for ship 1 \(previous "
                                           rf"state \[.*1e\+200.*\], commands \[.*\]\)$"):
        core.step(np.zeros((2, 4)))


def test_stepping_ships_that_were_never_reset_is_refused_listing_the_first_eight():
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    core = TrackKeepingCore(load_env_config(None), 10)
    with pytest.raises(RuntimeError, match=r"^step\(\) before reset\(\): ships \[0, 1, 2, 3, 4, 5, 6, 7\] have no episode; "
                                           r"call reset\(\) first$"):
        core.step(np.zeros((10, 4)))
    core.reset(np.array([0, 1, 2]))
    with pytest.raises(RuntimeError, match=r"ships \[3, 4, 5, 6, 7, 8, 9\] have no episode"):
        core.step(np.zeros((10, 4)))
    core.reset(np.arange(10))
    with pytest.raises(ValueError, match=r"^actions must have one row per ship \(10\), got 3$"):
        core.step(np.zeros((3, 4)))


# ------------------------------------------------------------------------------------------- gusts
def test_gust_speed_of_one_ship_is_its_row_of_the_batch():
    """PhasorGusts: at t = 0 the wind speed of ship i is max(mean_i + sum_k a_ik cos(phi_ik), 0) with ship.gusts'
    drawn amplitudes and phases (envs.gusts: z_k = a_k exp(i phi_k)); ``speed_of(i)`` (used at reset) and ``speed()[i]``
    (every step) agree, before and after the phasors turn."""
    from envs.gusts import PhasorGusts

    gusts = PhasorGusts(3, 50, 1.0)
    for ship, mean in enumerate((8.0, 15.0, 24.4)):
        gusts.reset(ship, mean, True, np.random.default_rng(ship), "npd")
    g = gusts._generator("npd")
    expected = np.maximum([8.0, 15.0, 24.4] + np.sum(g.amplitude * np.cos(g.phase), axis=1), 0.0)
    assert np.abs(expected - [8.0, 15.0, 24.4]).max() > 0.1  # the gusts move the wind
    np.testing.assert_allclose(gusts.speed(), expected, rtol=1e-12)
    for _ in range(2):
        for ship in range(3):
            assert gusts.speed_of(ship) == pytest.approx(gusts.speed()[ship], rel=1e-12)
        gusts.advance()


def test_a_ship_passes_the_waypoint_of_a_two_leg_track():
    """Two legs north, 20 m then 380 m (no turn at the waypoint), BF 6 from its preset directions: the ship starting on
    the line at 3 kn (1.54 m/s)
    is past the waypoint after 20 s and on leg 1, where the along-track distance counts on from the track start
    (s = 20 m + its distance along leg 1); every step's reward and observation, the passing step's too (evaluated again
    on the new leg), are finite."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from envs.kernel import OUT_IDX
    from ship.model import IDX

    config = {"weather": {"scenarios": ["bf6"], "random_directions": False}, "initial": {"cross_track_m": 0, "heading_deg": 0},
              "track": {"kind": "waypoints", "points_m": [[0.0, 0.0], [20.0, 0.0], [400.0, 0.0]]},
              "task": {"reference": "ship", "speed": "log"}}
    core = TrackKeepingCore(load_env_config(config), 1)
    core.reset(np.array([0]))
    segments = []
    for _ in range(20):
        res = core.step(np.zeros((1, 4)))
        segments.append(int(core.segment[0]))
        assert np.isfinite(res.reward).all() and np.isfinite(res.obs).all()  # also on the step that passes the waypoint
    assert segments[0] == 0 and segments[-1] == 1
    north = core.state[0, IDX["x"]]
    assert 25.0 < north < 40.0
    assert core.segment.tolist() == [1]
    assert core.out[0, OUT_IDX["along"]] == pytest.approx(north, abs=1e-9)  # 20 m + (north - 20 m) on leg 1
    assert core.out[0, OUT_IDX["along_local"]] == pytest.approx(north - 20.0, abs=1e-9)


# ------------------------------------------------------------------------------------------- weather draws
def test_episode_weather_draws_in_the_documented_order_and_ranges():
    """envs.weather: an episode draws, from the ship's generator in this order, the scenario (u in [0, 1) against the
    cumulative weights, here 4 equal ones: k = floor(4 u)), the wind direction U[0, 2 pi), the waves' offset from it
    U[-30 deg, 30 deg] (the result wrapped to [0, 2 pi)) and the current direction U[0, 2 pi): the same draws made
    here by hand from a generator with the same seed give the same weather, for 50 seeds."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    core = TrackKeepingCore(load_env_config(None), 1)  # BF 6-9, random directions, 30 deg wave spread
    spread = math.radians(30.0)
    offsets = []
    for seed in range(50):
        draw = core.weather.reset(0, np.random.default_rng(seed))
        rng = np.random.default_rng(seed)
        k = math.floor(4 * rng.random())
        wind = rng.uniform(0.0, 2 * math.pi)
        wave = (wind + rng.uniform(-spread, spread)) % (2 * math.pi)
        current = rng.uniform(0.0, 2 * math.pi)
        assert draw.scenario == k and core.weather.beaufort[k] == 6 + k
        assert (draw.weather.wind_from, draw.weather.wave_from, draw.weather.current_from) == (wind, wave, current)
        offsets.append(math.remainder(wave - wind, 2 * math.pi))
    assert max(np.abs(offsets)) <= spread and min(offsets) < -0.5 * spread and max(offsets) > 0.5 * spread


def test_reset_info_names_the_episodes_draw_and_fixed_scenarios_win():
    """The reset info holds the documented keys (envs.core._reset_info) with the draw in degrees; a fixed scenario
    (reset option weather.scenario) replaces the drawn one whatever the seed: BF 9 in every one of 8 seeded episodes of
    the BF 6-9 config, the directions still drawn (random) and reported."""
    from envs import TrackKeepingEnv

    env = TrackKeepingEnv()
    for seed in range(8):
        _, info = env.reset(seed=seed, options={"weather": {"scenario": "bf9"}})
        assert sorted(info) == sorted(["scenario", "beaufort", "wind_from_deg", "wave_from_deg", "current_from_deg",
                                       "time_limit_s", "settled", "settle_method"])
        assert info["scenario"] == 3 and info["beaufort"] == 9
        w = env.unwrapped.core.weather.draws[0].weather
        assert (info["wind_from_deg"], info["wave_from_deg"], info["current_from_deg"]) == pytest.approx(
            (math.degrees(w.wind_from), math.degrees(w.wave_from), math.degrees(w.current_from)), abs=1e-12)


def test_the_ship_starts_at_the_first_waypoint_of_a_track_off_the_origin():
    """A waypoint track from (100, -50) north-east to (400, 250): with no initial spread the ship starts at the first
    waypoint on the first leg's course (45 deg), 0 m off the line and 0 m along it."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from envs.kernel import OUT_IDX
    from ship.model import IDX

    config = {"initial": {"cross_track_m": 0, "heading_deg": 0, "settled": False},
              "track": {"kind": "waypoints", "points_m": [[100.0, -50.0], [400.0, 250.0]]},
              "task": {"reference": "ship", "speed": "log"}}
    core = TrackKeepingCore(load_env_config(config), 1)
    assert core.track.pose_at_start() == pytest.approx((100.0, -50.0, math.radians(45.0)), abs=1e-12)
    core.reset(np.array([0]))
    assert core.state[0, IDX["x"]] == pytest.approx(100.0, abs=1e-9)
    assert core.state[0, IDX["y"]] == pytest.approx(-50.0, abs=1e-9)
    assert core.state[0, IDX["psi"]] == pytest.approx(math.radians(45.0), abs=1e-12)
    assert core.out[0, OUT_IDX["cross_track"]] == pytest.approx(0.0, abs=1e-9)
    assert core.out[0, OUT_IDX["along"]] == pytest.approx(0.0, abs=1e-9)


def test_initial_offsets_follow_the_documented_draws(tmp_path):
    """In calm water (no wind: no gust draws) with one scenario and fixed directions, a reset draws from the ship's
    generator the scenario's u, then the cross-track offset U[-20, 20] m and the heading offset U[-10, 10] deg: the ship
    starts on the starboard normal n = (-sin chi, cos chi) of the 30 deg leg at that offset, heading chi + the heading
    offset; the kernel's output after the reset is finite, with no progress (along_prev = along at the start)."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from envs.kernel import OUT_IDX
    from ship.model import IDX

    (tmp_path / "calm.yaml").write_text("name: calm\ndescription: calm water (tests)\nvessel: trawler\nduration_s: 600\n")
    config = {"weather": {"scenarios": [str(tmp_path / "calm.yaml")], "random_directions": False},
              "track": {"kind": "straight", "length_m": 800.0, "course_deg": 30.0},
              "task": {"reference": "ship", "speed": "log"}}
    core = TrackKeepingCore(load_env_config(config), 1)
    chi = math.radians(30.0)
    for seed in (1, 2, 3):
        core.seed(0, seed)
        core.reset(np.array([0]))
        rng = np.random.default_rng(seed)
        rng.random()  # the scenario draw
        cross0, dpsi = rng.uniform(-20.0, 20.0), math.radians(rng.uniform(-10.0, 10.0))
        assert core.state[0, IDX["x"]] == pytest.approx(-cross0 * math.sin(chi), abs=1e-9)
        assert core.state[0, IDX["y"]] == pytest.approx(cross0 * math.cos(chi), abs=1e-9)
        assert core.out[0, OUT_IDX["cross_track"]] == pytest.approx(cross0, abs=1e-9)
        assert core.state[0, IDX["psi"]] == pytest.approx(chi + dpsi, abs=1e-12)
        assert np.isfinite(core.out).all()
        assert core.out[0, OUT_IDX["reward_progress"]] == 0.0  # no progress yet: along_prev = along at the start


# ------------------------------------------------------------------------------------------- rewards
def test_reward_scales_from_the_config():
    """reward.cross_track_scale_m and reward.speed_scale_kn replace the defaults (the corridor half-width, the
    trawling speed): at 30 m off the line with a 50 m scale the cross-track term is -30/50 = -0.6; at u_w = 1.3 m/s
    against V = 1.54333 m/s with a 1 kn = 0.514444 m/s scale the speed term is -0.24333/0.514444 = -0.47300."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore
    from ship import units
    from tests.test_env_values import ALL_ONE, V, calm_env, evaluate, hand_state

    config = {"weather": {"scenarios": ["bf6"], "random_directions": False},
              "reward": {"weights": ALL_ONE, "cross_track_scale_m": 50.0, "speed_scale_kn": 1.0},
              "task": {"reference": "ship", "speed": "log"}}
    core = TrackKeepingCore(load_env_config(config), 1)
    s = hand_state(core, x=100.0, y=30.0, u=1.3, n=units.rpm_to_rps(88.0))
    o = evaluate(core, "compiled", s, s, 100.0, 100.0, calm_env(core))
    assert o["reward_cross_track"] == pytest.approx(-30.0 / 50.0, abs=1e-12)
    assert o["reward_speed"] == pytest.approx(-(V - 1.3) / (1852.0 / 3600.0), abs=1e-12)
    assert -(V - 1.3) / (1852.0 / 3600.0) == pytest.approx(-0.47300, abs=1e-5)


def test_scenario_weights_and_a_scenario_without_a_beaufort_number(tmp_path):
    """weather.weights: weights (0, 0, 1) always draw the third scenario; no weights draw uniformly (all three appear
    in 30 seeded episodes: the chance that one is missing is 3 (2/3)^30 = 1.5e-5); a scenario without a Beaufort
    number reports -1."""
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    (tmp_path / "calm.yaml").write_text("name: calm\ndescription: calm water (tests)\nvessel: trawler\nduration_s: 600\n")
    scenarios = [str(tmp_path / "calm.yaml"), "bf6", "bf9"]
    for weights, expected in (([0.0, 0.0, 1.0], {2}), (None, {0, 1, 2})):
        core = TrackKeepingCore(load_env_config({"weather": {"scenarios": scenarios, "weights": weights}}), 1)
        seen = set()
        for seed in range(30):
            core.seed(0, seed)
            seen.add(int(core.reset(np.array([0]))["scenario"][0]))
        assert seen == expected, weights
    assert core.weather.beaufort.tolist() == [-1, 6, 9]
    core.seed(0, 0)
    info = core.reset(np.array([0]), [{"scenario": "calm"}])
    assert info["beaufort"].tolist() == [-1]


@pytest.mark.parametrize("bad", [2.5, "2", True, 0, -1])
def test_a_ship_count_that_is_not_a_positive_integer_is_refused(bad):
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    with pytest.raises(ValueError, match=rf"^n_ships must be a positive integer, got {re.escape(repr(bad))}$"):
        TrackKeepingCore(load_env_config(None), bad)


@pytest.mark.parametrize("bad", [2.5, True, 0])
def test_a_step_limit_that_is_not_a_positive_integer_is_refused(bad):
    from envs.config import load_env_config
    from envs.core import TrackKeepingCore

    with pytest.raises(ValueError, match=rf"^max_episode_steps must be a positive integer or None, got {re.escape(repr(bad))}$"):
        TrackKeepingCore(load_env_config(None), 1, bad)


def test_an_unknown_kernel_backend_is_refused_naming_it():
    from envs.kernel import StepKernel
    from ship.model import load_model

    with pytest.raises(ValueError, match=r"^backend must be 'compiled' or 'numpy', got 'cuda'$"):
        StepKernel(load_model("trawler"), backend="cuda")


def test_track_shape_checks_and_the_finished_flag():
    """Track: points must be (M >= 2, 2) without a zero-length segment, a spec one of the config's track kinds; a ship
    is ``finished`` (1.0, else 0.0) only past the perpendicular through
    the last waypoint, never past an inner one."""
    for bad in (np.zeros((3, 3)), np.zeros((1, 2)), np.zeros(4)):
        with pytest.raises(ValueError, match=rf"^a track needs at least two \(north, east\) points, got shape "
                                             rf"{re.escape(str(bad.shape))}$"):
            Track(bad)
    with pytest.raises(ValueError, match=r"^track segment 1 has zero length: the track is impossible$"):
        Track(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 0.0], [200.0, 0.0]]))
    with pytest.raises(TypeError, match=r"^unknown track spec dict$"):
        Track.from_spec({"kind": "straight"})
    track = Track(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]))
    frame = track.frame(np.array([0, 1, 1]), np.array([150.0, 100.0, 100.0]), np.array([0.0, 99.0, 101.0]))
    assert frame["finished"].tolist() == [0.0, 0.0, 1.0]


# ------------------------------------------------------------------------------------------- config loading
def test_config_sources_that_are_not_mappings_are_refused_naming_what_they_are(tmp_path):
    """A YAML config whose top level is a list, a source that is a number, and a parsed list are refused with a
    ConfigError naming the file (or the source) and the type found."""
    from envs.config import ConfigError, load_env_config, parse_env_config

    path = tmp_path / "listed.yaml"
    path.write_text("- name: x\n")
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(path))}: expected a mapping of environment keys at the top "
                                          r"level, got list$"):
        load_env_config(str(path))
    with pytest.raises(ConfigError, match=r"^config: expected a name, a \.yaml path, a mapping or an EnvConfig, got int$"):
        load_env_config(42)
    with pytest.raises(ConfigError, match=r"^here: expected a mapping of environment keys at the top level, got list$"):
        parse_env_config([1, 2], "here")


def test_starboard_haul_turn_on_an_eastward_course():
    """course 90 deg (east), turn to starboard (south): out 600 m east to (0, 600), the half circle about
    (-1000, 600) (the starboard normal of an eastward leg points south: (-sin 90, cos 90) = (-1, 0)), its midpoint
    1000 m further east at (-1000, 1600), and back west to (-2000, 0); the waypoint turns are to starboard (> 0)."""
    points = haul_turn_points(HaulTurnTrack(kind="haul_turn", course_deg=90.0))
    np.testing.assert_allclose(points[1], [0.0, 600.0], atol=1e-9)
    np.testing.assert_allclose(points[19], [-1000.0, 1600.0], atol=1e-9)
    np.testing.assert_allclose(points[-1], [-2000.0, 0.0], atol=1e-9)
    assert Track(points).column["turn_after"][0] == pytest.approx(math.radians(2.5), abs=1e-12)


def test_same_step_reset_info_only_at_the_rows_of_the_ships_that_ended():
    """SAME_STEP, three ships: ships 0 and 2 are put 10 m beyond the corridor edge and leave it in the step; they are
    reset at once, so the reset keys (``scenario``, ``time_limit_s``, ...) hold their new episodes' values at rows 0
    and 2 under the mask (True, False, True), and zeros at row 1, whose episode goes on."""
    from envs import TrackKeepingVectorEnv
    from ship.model import IDX

    venv = TrackKeepingVectorEnv(3, autoreset_mode="SameStep")
    venv.reset(seed=0)
    core = venv.core
    core.state = core.state.copy()
    core.state[[0, 2], IDX["y"]] += core.corridor + 10.0 - core.state[[0, 2], IDX["gear_y"]]  # the whole tow moves
    core.state[[0, 2], IDX["gear_y"]] = core.corridor + 10.0  # the task point, the gear, beyond the corridor edge
    _, _, terminated, _, info = venv.step(np.zeros((3, 4)))
    assert terminated.tolist() == [True, False, True]
    assert info["_time_limit_s"].tolist() == [True, False, True]
    assert info["time_limit_s"][1] == 0.0 and (info["time_limit_s"][[0, 2]] > 0).all()
    assert info["time_limit_s"][[0, 2]].tolist() == (core.max_steps[[0, 2]] * core.dt).tolist()


def test_gust_speed_is_floored_at_calm_not_above_it():
    """Ships without gusts keep their mean wind (0.5 m/s here: the floor max(., 0) does not lift a light air); a
    hand-set gust sum of -3 m/s on a 1 m/s mean gives calm (0 m/s), not a negative speed."""
    from envs.gusts import PhasorGusts

    gusts = PhasorGusts(2, 4, 1.0)
    gusts.reset(0, 0.5, False, np.random.default_rng(0))
    gusts.reset(1, 1.0, False, np.random.default_rng(1))
    gusts.phasor[1] = [-2.0 + 0.5j, -1.0 - 0.5j, 0.0, 0.0]  # real parts sum to -3 m/s
    assert gusts.speed().tolist() == [0.5, 0.0]
    assert gusts.speed_of(0) == 0.5 and gusts.speed_of(1) == 0.0


def test_single_env_max_episode_steps_truncates_there():
    """TrackKeepingEnv(max_episode_steps=3): the episode is truncated (not terminated) on the third step."""
    from envs import TrackKeepingEnv

    env = TrackKeepingEnv(max_episode_steps=3)
    assert env.core.max_episode_steps == 3
    env.reset(seed=0)
    ends = [env.step(np.zeros(4, np.float32))[2:4] for _ in range(3)]
    assert ends == [(False, False), (False, False), (False, True)]


def test_a_non_finite_action_is_refused_naming_the_component_and_the_ship():
    from envs import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action 'thrust_ahead' of ship 1 is inf: actions must be finite numbers in "
                                         r"\[-1, 1\] \(values outside are clipped, NaN and inf are refused\)$"):
        venv.step(np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, np.inf, 0.0]]))


# ------------------------------------------------------------------------------------------- actions
def test_thruster_actions_on_a_vessel_without_a_thruster_and_rpm_above_its_maximum_are_refused():
    """The KVLCC2 has no azimuth thruster (configs/vessels/kvlcc2.yaml) and a 110 rpm maximum: the default action
    spec (thruster on) is refused naming the key and the vessel; without the thruster, a 120 rpm top is refused
    naming the maximum, and 110 rpm exactly is accepted."""
    from envs.actions import ActionMap
    from envs.config import ActionSpec, ConfigError
    from ship.model import load_model

    kvlcc2 = load_model("kvlcc2")
    with pytest.raises(ConfigError, match=r"^key 'actions\.thruster': vessel 'kvlcc2' has no azimuth thruster; "
                                          r"set it false$"):
        ActionMap(kvlcc2, ActionSpec())
    with pytest.raises(ConfigError, match=r"^key 'actions\.rpm_range': 120\.0 rpm is above the vessel's maximum 110 rpm$"):
        ActionMap(kvlcc2, ActionSpec(thruster=False, rpm_range=(80.0, 120.0)))
    am = ActionMap(kvlcc2, ActionSpec(thruster=False, rpm_range=(80.0, 110.0)))
    assert am.dim == 2 and am.names == ("rudder", "rpm")
    assert am.n_mid * 60 == pytest.approx(95.0, abs=1e-12) and am.n_half * 60 == pytest.approx(15.0, abs=1e-12)


def test_a_haul_turn_too_tight_for_the_warp_is_refused_with_the_sound_spacing():
    """900 m spacing turns the towing point (x_tow behind midships) on sqrt(450^2 + x_tow^2) m, inside the 500 m of
    warp: refused, and the message gives the sound spacing 2 x 1.81 x 500 = 1810 m."""
    from envs.config import ConfigError, load_env_config
    from envs.core import TrackKeepingCore
    from ship.model import load_model

    trawl = load_model("trawler").trawl
    radius = math.hypot(450.0, trawl.x_tow)
    assert trawl.warp_length == 500.0 and radius < 500.0
    with pytest.raises(ConfigError, match=rf"^key 'track\.spacing_m': 900 m spacing turns the towing point on a "
                                          rf"{radius:.0f} m radius, not more than the 500 m of warp out: the gear spirals "
                                          rf"into the turn and stops \(sound: radius >= 1\.81 x the warp, spacing >= "
                                          rf"1810 m, for the doors' 2\.5 kn at 3 kn\)$"):
        TrackKeepingCore(load_env_config({"track": {"kind": "haul_turn", "spacing_m": 900.0}}), 1)


def test_a_start_spread_as_wide_as_the_corridor_is_refused():
    """initial.cross_track_m equal to the corridor half-width (2 x Lpp) would start ships on the corridor edge: refused;
    1 m less is accepted."""
    from envs.config import ConfigError, load_env_config
    from envs.core import TrackKeepingCore
    from ship.model import load_model

    w = 2.0 * load_model("trawler").lpp
    with pytest.raises(ConfigError, match=r"^key 'initial\.cross_track_m': a start up to .* m off the track is outside "
                                          r"the corridor"):
        TrackKeepingCore(load_env_config({"initial": {"cross_track_m": w}}), 1)
    assert TrackKeepingCore(load_env_config({"initial": {"cross_track_m": w - 1.0}}), 1).corridor == w


# ------------------------------------------------------------------------------------------- schedule
def test_pace_with_the_current_as_a_load_only_is_the_speed_through_the_water():
    """envs.schedule.pace without relative current (the current a load only: paper 004 eq 19): g = V on every leg, in
    calm water too (no 0/0), broadcast to the legs' shape."""
    from envs.schedule import pace
    from ship.xp import numpy_ops

    cos, sin = np.array([1.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0])
    for current_north in (0.0, 0.5):
        g = pace(numpy_ops, cos, sin, current_north, 0.0, 1.5, False)
        assert g.tolist() == [1.5, 1.5, 1.5]
