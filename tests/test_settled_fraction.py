"""ship.studies.settled_fraction: the settled fraction of random episodes (issue 17 item 5).

The study draws the environment's episodes with ship/ alone (a study does not import envs); these tests hold its
task constants to envs.config and its draws, trims and settled flags to the environment's own reset on the same
seeds, then check the command's output and its refusals on a few draws.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ship import units
from ship.layout import IDX
from ship.studies import settled_fraction as sf
from ship.trim import SETTLE_METHODS, settle

# episodes 397-404 of trackkeeping_bf9: three of the eight are following / quartering seas the compiled Newton
# iteration alone leaves unsettled (the drift scan settles them)
SEED, N = 397, 8


def test_the_study_constants_are_the_tasks_defaults():
    from envs.config import load_env_config

    for beaufort in (6, 7, 8, 9):
        cfg = load_env_config(f"trackkeeping_bf{beaufort}")
        assert cfg.weather.scenarios == [f"bf{beaufort}"] and cfg.weather.random_directions
        assert cfg.weather.weights is None
        assert cfg.weather.wave_spread_deg == sf.WAVE_SPREAD_DEG and cfg.weather.gust_components == sf.GUST_COMPONENTS
        assert cfg.initial.settled and cfg.initial.settled_torque_ratio == sf.TORQUE_RATIO
        assert cfg.initial.cross_track_m == sf.CROSS_TRACK_M and cfg.initial.heading_deg == sf.HEADING_DEG
        assert tuple(cfg.actions.rpm_range) == sf.RPM_RANGE
        assert cfg.track.kind == "straight" and cfg.track.course_deg == sf.TRACK_COURSE_DEG
        assert cfg.speed_kn is None  # the vessel's trawling speed


@pytest.fixture(scope="module")
def env_reset():
    from envs.vector import TrackKeepingVectorEnv

    venv = TrackKeepingVectorEnv(N, config="trackkeeping_bf9")
    _, info = venv.reset(seed=SEED)
    return venv.core, info


def test_the_draws_are_the_environments_episodes(env_reset):
    """Draw j of the study is ship j of TrackKeepingVectorEnv(N, 'trackkeeping_bf9').reset(seed=SEED): the same
    directions, the same course over ground, the same trim state (heading, rudder, rpm, velocity) and the same
    settled flag; and the ships the first solve left unsettled settle in the environment too."""
    core, info = env_reset
    ep = sf.draw_episodes(9, N, SEED)
    for key in ("wind_from", "wave_from", "current_from"):
        np.testing.assert_allclose(np.degrees(ep[key]), info[f"{key}_deg"], rtol=0, atol=1e-9, err_msg=key)
    s = core.state
    c, sn = np.cos(s[:, IDX["psi"]]), np.sin(s[:, IDX["psi"]])
    course = np.arctan2(s[:, IDX["u"]] * sn + s[:, IDX["v"]] * c, s[:, IDX["u"]] * c - s[:, IDX["v"]] * sn)
    np.testing.assert_allclose(course, ep["course"], rtol=0, atol=1e-9)
    trim = settle(ep["model"], ep["course"], ep["speed"], ep["env"], tuple(units.rpm_to_rps(v) for v in sf.RPM_RANGE),
                  sf.TORQUE_RATIO)
    assert info["settled"].tolist() == trim.settled.tolist() and trim.settled.all()
    assert (trim.method == SETTLE_METHODS.index("drift_scan")).sum() == 3
    for name in ("psi", "delta", "n", "u", "v"):
        np.testing.assert_allclose(s[:, IDX[name]], trim.state[:, IDX[name]], rtol=0, atol=1e-9, err_msg=name)


def test_json_output_counts_every_draw_once(capsys):
    assert sf.main(["--beaufort", "9", "--draws", str(N), "--seed", str(SEED), "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert (r["beaufort"], r["scenario"], r["draws"], r["seed"]) == (9, "bf9", N, SEED)
    assert r["settled"] == N and r["settled_fraction"] == 1.0
    assert r["newton_settled"] == N - 3 and r["methods"] == {"none": 0, "newton": N - 3, "drift_scan": 3, "thruster": 0}
    lo, hi = r["wilson95"]
    assert lo < r["settled_fraction"] <= hi == 1.0
    assert r["wilson95"] == pytest.approx(list(sf.wilson_interval(N, N)))
    assert len(r["sectors"]) == 10 and {(x["sector"], x["side"]) for x in r["sectors"]} == {
        (name, side) for name, _, _ in sf.SECTORS for side in ("starboard", "port")}
    assert sum(x["draws"] for x in r["sectors"]) == N
    assert sum(x["unsettled"] for x in r["sectors"]) == N - r["settled"]
    assert sum(x["unsettled_newton"] for x in r["sectors"]) == N - r["newton_settled"]
    # the Newton iteration's failures here are all from astern (quarter or following)
    assert all(x["sector"] in ("quarter", "following") for x in r["sectors"] if x["unsettled_newton"])
    crab = r["drift_scan_crab_deg"]
    assert 10.0 < crab["min"] <= crab["median"] <= crab["max"] < 60.0
    assert r["drift_scan_speed_kn"]["min"] >= 3.0  # the rpm floor: faster than 3 kn, never slower


def test_text_output(capsys):
    assert sf.main(["--draws", str(N), "--seed", str(SEED)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"BF 9 (bf9, trawler, 3.00 kn, 76-100 rpm, Q/Q_rated <= 0.95): {N} draws from seed {SEED}")
    assert f"settled:               {N} of {N} = 100.00 % (95 % Wilson interval" in out
    assert f"compiled Newton alone: {N - 3} of {N} = 62.50 %" in out
    assert "settled by:            newton 5, drift_scan 3, thruster 0; not settled 0" in out
    rows = [line.split() for line in out.splitlines() if line.startswith("  ") and line.split()[0] in
            {name for name, _, _ in sf.SECTORS}]
    assert len(rows) == 10 and sum(int(r[3]) for r in rows) == N


@pytest.mark.parametrize("argv, message", [
    (["--draws", "0"], "--draws must be an integer >= 1, got 0"),
    (["--draws", "-5"], "--draws must be an integer >= 1, got -5"),
    (["--seed", "-1", "--draws", "2"], "--seed must be an integer >= 0, got -1"),
    (["--beaufort", "5", "--draws", "2"], "--beaufort 5: no scenario 'bf5'"),
    (["--beaufort", "13", "--draws", "2"], "--beaufort 13: no scenario 'bf13'"),
])
def test_bad_values_name_the_argument(capsys, argv, message):
    assert sf.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err


@pytest.mark.parametrize("argv, name", [(["--draws", "many"], "--draws"), (["--seed", "1.5"], "--seed"),
                                        (["--beaufort", "nine"], "--beaufort"), (["--bf", "9"], "--bf")])
def test_unparsable_arguments_name_the_argument(capsys, argv, name):
    with pytest.raises(SystemExit) as exit_info:
        sf.main(argv)
    assert exit_info.value.code == 2
    assert name in capsys.readouterr().err


def test_wilson_interval_values():
    """Closed forms: k = 0 gives (0, z^2 / (n + z^2)), k = n gives (n / (n + z^2), 1); k = n / 2 is centred on 1/2
    with half-width z sqrt(n / 4 + z^2 / 4) / (n + z^2)."""
    z2 = sf.Z95**2
    assert sf.wilson_interval(0, 4000) == pytest.approx((0.0, z2 / (4000 + z2)), abs=1e-15)
    assert sf.wilson_interval(4000, 4000) == pytest.approx((4000 / (4000 + z2), 1.0), abs=1e-15)
    lo, hi = sf.wilson_interval(5, 10)
    half = sf.Z95 * math.sqrt(10 / 4 + z2 / 4) / (10 + z2)
    assert (lo, hi) == pytest.approx((0.5 - half, 0.5 + half), abs=1e-12)
    assert (lo, hi) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    with pytest.raises(ValueError, match="n must be positive"):
        sf.wilson_interval(0, 0)


def test_sectors_of_the_relative_direction():
    index, starboard = sf.sector_of(np.array([0.0, 22.4, 22.5, 90.0, 157.5, 179.9, 180.0, -10.0, -135.0, 350.0, 200.0]))
    names = [sf.SECTORS[k][0] for k in index]
    assert names == ["head", "head", "bow", "beam", "following", "following", "following", "head", "quarter", "head",
                     "following"]
    assert starboard.tolist() == [True, True, True, True, True, True, False, False, False, False, False]
