"""The controller interface, registry and configs (agents.base, agents.registry) and the LOS autopilot."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import agents
from agents.base import INSTRUMENT_KEYS, ControllerContext, instrument_info, reset_instruments
from agents.guidance import LOSGuidance, LOSSpec
from agents.registry import load_spec, make
from envs import TrackKeepingVectorEnv
from ship.configbase import ConfigError

ROOT = Path(__file__).resolve().parent.parent
CALM = {"name": "calm", "description": "no wind, waves or current", "vessel": "trawler", "duration_s": 600}


def test_import_agents_loads_neither_torch_nor_the_solver():
    code = ("import sys, agents; agents.available_controllers(); agents.load_spec('mpc');"
            "heavy = [m for m in ('torch', 'stable_baselines3', 'mpc', 'agents.mpc_controller', 'agents.autopilot') if m in sys.modules];"
            "maps = open('/proc/self/maps').read();"
            "libs = [w for w in ('nlpsol', 'ipopt', 'hpipm', 'conic') if w in maps];"
            "print(heavy, libs)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert res.stdout.strip() == "[] []", res.stdout + res.stderr


def test_registry_lists_the_shipped_controllers():
    names = agents.available_controllers()
    assert {"zero", "autopilot", "autopilot_rudder_only", "autopilot_sloppy", "mpc", "mpc_unconstrained"} <= set(names)
    for name in names:
        assert load_spec(name).spec.controller in agents.KINDS
    assert not agents.is_learned("autopilot")


@pytest.fixture(scope="module")
def venv():
    return TrackKeepingVectorEnv(4, config="trackkeeping_bf7")


@pytest.fixture(scope="module")
def ctx(venv):
    return ControllerContext.from_env(venv)


@pytest.mark.parametrize("text, key", [
    ("controller: autopilot\ncolour: red\n", "'colour'"),
    ("controller: warp_drive\n", "'controller'"),
    ("controller: autopilot\nparams: {heading: {kp: 1, kq: 2}}\n", "heading.kq"),
    ("controller: autopilot\nparams: {heading: {kp: -1}}\n", "heading.kp"),
    ("controller: autopilot\nparams: {heading: {rudder_limit_deg: 40}}\n", "params.heading.rudder_limit_deg"),
    ("controller: zero\nparams: {gain: 1}\n", "params.gain"),
])
def test_bad_controller_yaml_names_file_and_key(tmp_path, ctx, text, key):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        make(str(path), ctx)
    assert str(path) in str(err.value) and key in str(err.value)


def test_thruster_params_need_a_thruster_in_the_actions():
    venv = TrackKeepingVectorEnv(1, config="trackkeeping_bf7", actions={"thruster": False})
    ctx = ControllerContext.from_env(venv)
    with pytest.raises(ConfigError, match="params.thruster.enabled"):
        make("autopilot", ctx)
    actions = _rollout(venv, make("autopilot_rudder_only", ctx), 5)[0]
    assert actions.shape == (1, 2)


def test_context_decodes_the_observation_by_name(venv, ctx):
    obs, _ = venv.reset(seed=3)
    info = reset_instruments(venv)
    m = ctx.decode(obs)
    # the decoded observation agrees with the instruments the env reports in SI (float32 observation: ~1e-6 relative)
    np.testing.assert_allclose(m["cross_track"], info["ship_cross_track_m"], atol=1e-3)  # the ship's, on its leg
    np.testing.assert_allclose(m["gear_cross_track"], info["gear_cross_track_m"], atol=1e-3)
    np.testing.assert_allclose(info["cross_track_m"], info["gear_cross_track_m"])  # the task's is the gear's
    np.testing.assert_allclose(m["trawl_speed"], info["trawl_speed_m_s"], atol=1e-5)
    np.testing.assert_allclose(m["engine_load"], info["engine_load_ratio"], atol=1e-5)
    np.testing.assert_allclose(m["speed_through_water"], info["speed_through_water_m_s"], atol=1e-5)
    np.testing.assert_allclose(m["shaft_torque"], info["shaft_torque_ratio"], atol=1e-5)
    assert (ctx.obs_dim, ctx.act_dim, ctx.has_thruster) == (obs.shape[1], 4, True)
    assert ctx.speed == pytest.approx(3.0 * 1852 / 3600)


def test_instrument_info_holds_the_instruments_only(venv):
    venv.reset(seed=0)
    first = reset_instruments(venv)
    assert tuple(first) == INSTRUMENT_KEYS
    assert np.all(first["time_s"] == 0) and np.all(first["cost"] == 0)
    _, _, _, _, step_info = venv.step(np.zeros((4, 4), dtype=np.float32))
    assert "wind_from_deg" in step_info or "rewards" in step_info  # the env's info has more ...
    info = instrument_info(step_info)
    assert set(info) == set(INSTRUMENT_KEYS) and np.all(info["time_s"] == 1.0)  # ... the controller gets these
    with pytest.raises(KeyError, match="instrument keys"):
        instrument_info({"cost": np.zeros(4)})


def test_zero_action_and_interface_checks(ctx):
    zero = make("zero", ctx)
    zero.reset(3)
    a = zero.act(np.zeros((3, ctx.obs_dim), dtype=np.float32), {})
    assert a.dtype == np.float32 and a.shape == (3, 4) and not a.any()
    with pytest.raises(ValueError, match=r"obs must have shape \(3, "):
        zero.act(np.zeros((2, ctx.obs_dim)), {})
    with pytest.raises(ValueError, match="positive integer"):
        zero.reset(0)
    with pytest.raises(ValueError, match="seeds"):
        zero.reset(2, [1])


# ------------------------------------------------------------------------------------------- guidance
def test_los_guidance_against_hand_calculation():
    g = LOSGuidance(LOSSpec(lookahead_lpp=2.0, integral_gain=0.0, crab={"enabled": False}, turn_advance_m=100.0), lpp_m=50.0, dt=1.0)
    g.reset(3)
    # lookahead 2 x 50 = 100 m. Ship 0: 100 m to starboard -> chi_d = atan(-100 / 100) = -45 deg.
    # Ship 1: 50 m before a 90 deg starboard turn, on the line: in the next leg's frame it is 50 m to port of it
    # (e_next = to_go sin 90 + e cos 90 = 50 m ... to starboard of the new leg's course line measured from the waypoint),
    # so chi_d = 90 deg + atan(-50 / 100) = 90 - 26.57 deg. Ship 2: the same but 300 m before the turn: still on leg 1.
    m = {"cross_track": np.array([100.0, 0.0, 0.0]), "waypoint_distance": np.array([500.0, 50.0, 300.0]),
         "next_turn": np.array([0.0, math.pi / 2, math.pi / 2]), "heading_error": np.zeros(3),
         "sog_along_track": np.full(3, 1.5), "sog_cross_track": np.zeros(3)}
    ref = g.references(m)
    np.testing.assert_allclose(np.degrees(ref["heading"]), [-45.0, 90.0 - math.degrees(math.atan(0.5)), 0.0], atol=1e-9)


def test_crab_compensation_takes_the_measured_drift():
    g = LOSGuidance(LOSSpec(crab={"enabled": True, "time_constant_s": 10.0}), lpp_m=50.0, dt=1.0)
    g.reset(1)
    # on the line, heading along it, drifting across at 0.5 m/s while moving 1.5 m/s along: drift atan2(0.5, 1.5)
    # = 18.43 deg; the first measurement starts the filter, so the desired heading is 18.43 deg into the drift
    m = {"cross_track": np.zeros(1), "waypoint_distance": np.full(1, 500.0), "next_turn": np.zeros(1),
         "heading_error": np.zeros(1), "sog_along_track": np.full(1, 1.5), "sog_cross_track": np.full(1, 0.5)}
    assert math.degrees(g.references(m)["heading"][0]) == pytest.approx(-math.degrees(math.atan2(0.5, 1.5)))


# ------------------------------------------------------------------------------------------- the autopilot in closed loop
def _rollout(venv, controller, steps: int, seed: int = 0, options=None):
    """Run ``controller`` on ``venv`` for up to ``steps`` steps (stopping when the first episode ends); returns the last
    actions and the per-step arrays of cross-track error, torque ratio, cost and clipped components."""
    obs, _ = venv.reset(seed=seed, options=options)
    controller.reset(venv.num_envs)
    info = reset_instruments(venv)
    rows = {"e": [], "q": [], "cost": [], "clipped": [], "u": []}
    for _ in range(steps):
        actions = controller.act(obs, info)
        obs, _, terminated, truncated, step_info = venv.step(actions)
        info = instrument_info(step_info)
        rows["e"].append(step_info["cross_track_m"])
        rows["q"].append(step_info["shaft_torque_ratio"])
        rows["cost"].append(step_info["cost"])
        rows["clipped"].append(step_info["clipped_actions"])
        rows["u"].append(step_info["speed_through_water_m_s"])
        if (terminated | truncated).any():
            break
    return actions, {k: np.array(v) for k, v in rows.items()}


def test_autopilot_holds_a_straight_line_in_calm_water(tmp_path):
    """Issue 10 must-show, on the gear's track (issue 17): calm water, the gear started up to 5 m off the line and the
    ship 5 deg off its course: the gear answers the ship over about a warp length (500 m / 1.54 m/s = 5.4 min), so
    after 12 minutes (two answer times and a bit) its RMS cross-track is under 1 m for every ship, where the zero
    action drifts it 5 m and more
    off (so the test can fail)."""
    (tmp_path / "calm.yaml").write_text(yaml.safe_dump(CALM))
    config = {"weather": {"scenarios": [str(tmp_path / "calm.yaml")]}, "initial": {"cross_track_m": 5.0, "heading_deg": 5.0},
              "time_limit_s": 1000, "track": {"kind": "straight", "length_m": 2000.0}}
    venv = TrackKeepingVectorEnv(8, config=config)
    ctx = ControllerContext.from_env(venv)
    rms = {}
    for name in ("autopilot", "zero"):
        _, rows = _rollout(venv, make(name, ctx), 960)
        assert rows["e"].shape[0] == 960  # nobody left the corridor or finished early
        rms[name] = np.sqrt(np.mean(rows["e"][720:] ** 2, axis=0))
    assert np.all(rms["autopilot"] < 1.0), rms["autopilot"]
    assert np.all(rms["zero"] > 5.0), rms["zero"]


@pytest.mark.parametrize("preset", ["trackkeeping_bf6", "trackkeeping_bf7"])
def test_autopilot_keeps_the_line_in_bf6_7_without_overload(preset):
    """Whole episodes of the default BF 6 and 7 presets (random directions, 8 seeds): every one a success (on the line
    at the end, never out of the corridor, on time: info["is_success"]), no second above rated torque, no clipped
    action. Measured on 16 seeds: RMS cross-track after 60 s 7.0 m (BF 6) and 9.9 m (BF 7) on average, peak Q/Q_rated 0.95."""
    n = 8
    venv = TrackKeepingVectorEnv(n, config=preset)
    controller = make("autopilot", ControllerContext.from_env(venv))
    obs, _ = venv.reset(seed=100)
    controller.reset(n)
    info = reset_instruments(venv)
    alive, success, over, peak, clipped = np.ones(n, bool), np.zeros(n, bool), np.zeros(n), np.zeros(n), 0
    while alive.any():
        obs, _, terminated, truncated, step_info = venv.step(controller.act(obs, info))
        info = instrument_info(step_info)
        over += np.where(alive, step_info["cost"], 0.0)
        peak = np.maximum(peak, np.where(alive, step_info["shaft_torque_ratio"], 0.0))
        clipped += int(step_info["clipped_actions"][alive].sum())
        ended = alive & (terminated | truncated)
        success |= ended & step_info["is_success"]
        alive &= ~ended
    assert success.all() and not over.any() and peak.max() < 1.0 and clipped == 0, (success, over, peak)


def test_torque_guard_holds_the_shaft_under_rated_in_a_head_gale():
    """BF 9 from ahead: holding 3 kn through the water would need more than rated torque (issue 9 item 5). With the
    guard (limit 0.95) the autopilot never exceeds rated torque; with the guard relaxed to 1.3 the same speed loop
    does: the guard is what binds."""
    weather = {"scenario": "bf9", "wind_from_deg": 0.0, "wave_from_deg": 0.0, "current_from_deg": 0.0}
    venv = TrackKeepingVectorEnv(2, config="trackkeeping_bf9")
    ctx = ControllerContext.from_env(venv)
    spec = load_spec("autopilot")
    guarded = _rollout(venv, make("autopilot", ctx), 300, options={"weather": [weather] * 2})[1]
    relaxed_params = dict(spec.spec.params, speed={**spec.spec.params["speed"], "torque_limit": 1.3})
    relaxed = _rollout(venv, type(make("autopilot", ctx))(ctx, relaxed_params, "relaxed"), 300,
                       options={"weather": [weather] * 2})[1]
    assert guarded["q"].max() < 1.0 and guarded["cost"].sum() == 0.0
    assert np.mean(guarded["u"][60:]) < ctx.speed  # it is short of speed, and would push for more
    assert relaxed["cost"].sum() > 10.0


def test_autopilot_actions_are_env_actions(venv, ctx):
    actions, rows = _rollout(venv, make("autopilot", ctx), 120, seed=5)
    assert actions.dtype == np.float32 and actions.shape == (4, 4) and np.all(np.abs(actions) <= 1.0)
    assert rows["clipped"].sum() == 0
    rudder_only, _ = _rollout(venv, make("autopilot_rudder_only", ctx), 20, seed=5)
    assert not rudder_only[:, 2:].any()  # no thruster force


def test_the_reward_orderings_errors_count_the_steps_after_the_settling_time_only():
    """agents.reward_ordering.errors by hand: a 10-step trace with 5 m off before 4 s and 1 m off from 4 s on, the
    trawl speed 0.1 m/s slow throughout: RMS 1 m and 0.1 m/s after the 4 s (no corridor exit, nothing missing)."""
    from types import SimpleNamespace

    from agents.reward_ordering import errors

    t = np.arange(10.0)
    trace = SimpleNamespace(time_s=t, cross_track_m=np.where(t < 4.0, 5.0, 1.0), trawl_speed_m_s=np.full(10, 1.4))
    result = SimpleNamespace(trajectory=trace, metrics={"corridor_exit": 0.0})
    got = errors(result, limit_s=10.0, settle_s=4.0, speed=1.5, corridor=157.0)
    assert got["rms_cross_track_m"] == pytest.approx(1.0, rel=1e-12)
    assert got["rms_speed_error_m_s"] == pytest.approx(0.1, rel=1e-9)


def test_the_reward_ordering_command_reports_its_runs_in_json_and_markdown(capsys):
    """``python -m agents.reward_ordering --suite smoke`` end to end, JSON then Markdown, for the zero action and the
    autopilot on the smoke suite's four episodes: every controller's means over its 4 episodes, the mean-order
    violations as mean_order_ok finds them in those means (the exit code 1 exactly when there is one), the pair
    counts within their bounds; the Markdown lists the controllers by ascending return with the speed error in knots
    (1 kn = 1852 / 3600 m/s) and the pair counts of the JSON."""
    import json

    from agents.reward_ordering import main as ordering_main
    from agents.reward_ordering import mean_order_ok

    code = ordering_main(["--suite", "smoke", "--controllers", "zero,autopilot", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["suite"] == "smoke" and set(out["controllers"]) == {"zero", "autopilot"}
    rows = out["controllers"]
    assert all(r["episodes"] == 4 for r in rows.values())
    assert out["mean_order_violations"] == mean_order_ok(rows) and code == (1 if out["mean_order_violations"] else 0)
    pairs, strict = out["pairs"], out["pairs_strict"]
    assert pairs["margin"] == 0.05 and strict["margin"] == 0.0
    assert 0 <= pairs["agreeing"] <= pairs["dominated_pairs"] <= strict["dominated_pairs"] <= 4
    assert ordering_main(["--suite", "smoke", "--controllers", "zero,autopilot"]) == code
    text = capsys.readouterr().out
    assert text.startswith("Suite `smoke`: 4 episodes per controller")
    lines = [line for line in text.splitlines() if line.startswith("| `")]
    names = [line.split("`")[1] for line in lines]
    assert names == sorted(rows, key=lambda n: rows[n]["return"])
    for name, line in zip(names, lines):
        r = rows[name]
        assert (f"| `{name}` | {r['rms_cross_track_m']:.1f} | {r['rms_speed_error_m_s'] / (1852.0 / 3600.0):.3f} | "
                f"{r['return']:.1f} | {r['success']:.2f} | {r['corridor_exit']:.2f} | {r['cost']:.1f} |") == line
    assert f"both errors lower: {strict['dominated_pairs']}; its return is also higher in {strict['agreeing']}" in text
