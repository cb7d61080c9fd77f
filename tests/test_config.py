"""Vessel configs: they load, the assumed values follow their stated sources, bad files fail clearly; an unknown key
or name in any config suggests the closest valid one (issue 20)."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from ship.config import ConfigError, available_vessels, load_vessel_config, parse_vessel
from ship.thruster import dnv_nominal_thrust

from .conftest import vessel_dict


def test_shipped_vessels_load():
    assert {"trawler", "kvlcc2_l7", "kvlcc2"} <= set(available_vessels())
    for name in available_vessels():
        assert load_vessel_config(name).name == name


def test_unknown_vessel_name_is_named():
    with pytest.raises(ConfigError, match=r"unknown vessel 'trawlr'.*trawler"):
        load_vessel_config("trawlr")


def test_unknown_key_names_file_and_key(tmp_path):
    data = vessel_dict("trawler")
    data["hull"]["lenght_m"] = 80.0
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_vessel_config(path)
    assert str(path) in str(err.value) and "hull.lenght_m" in str(err.value) and "unknown key" in str(err.value)


def test_negative_length_names_key(tmp_path):
    data = vessel_dict("kvlcc2_l7")
    data["hull"]["lpp_m"] = -7.0
    path = tmp_path / "neg.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"neg.yaml: key 'hull.lpp_m': Input should be greater than 0"):
        load_vessel_config(path)


def test_broken_yaml_and_wrong_top_level(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("hull: [unclosed\n")
    with pytest.raises(ConfigError, match="broken.yaml: not valid YAML"):
        load_vessel_config(path)
    with pytest.raises(ConfigError, match="expected a mapping"):
        parse_vessel([1, 2, 3], "list.yaml")


def test_missing_file():
    with pytest.raises(ConfigError, match="vessel file not found"):
        load_vessel_config("/nonexistent/vessel.yaml")


def test_control_interval_must_be_multiple_of_substep():
    data = vessel_dict("trawler")
    data["integration"]["control_interval_s"] = 1.1
    with pytest.raises(ConfigError, match="whole multiple"):
        parse_vessel(data, "x.yaml")


def test_trawler_derivatives_follow_yoshimura_masumoto_regressions():
    """physics.md section 3: the fishing-vessel regressions, recomputed from L, B, d, CB (Table 1)."""
    c = load_vessel_config("trawler")
    h = c.hull
    L, B, d, CB = h.lpp_m, h.beam_m, h.draught_m, h.block_coefficient
    k, cbl = 2 * d / L, CB * B / L
    expected = {
        "Y_v": -(math.pi * k / 2 + 1.4 * cbl), "Y_vvv": -0.185 * L / B + 0.48, "Y_vrr": -(0.26 * (1 - CB) * L / B + 0.11),
        "N_v": -k, "N_r": -(0.54 * k - k * k), "N_vvv": -(0.66 - 0.69 * CB), "N_vvr": 1.55 * cbl - 0.76,
        "N_vrr": -0.075 * (1 - CB) * L / B - 0.098, "N_rrr": 0.25 * cbl - 0.056, "X_vv": 1.15 * cbl - 0.18,
        "X_vvvv": -6.68 * cbl + 1.1, "Y_vvr": -0.75, "Y_rrr": -0.051,
        "Y_r": 0.5 * cbl + h.added_mass.m_x,  # the regression gives Y'_r - m'_x
    }
    for key, value in expected.items():
        assert getattr(h.derivatives, key) == pytest.approx(value, abs=6e-4), key


def test_trawler_added_masses_follow_clarke_1983():
    c = load_vessel_config("trawler")
    h = c.hull
    L, B, d, CB = h.lpp_m, h.beam_m, h.draught_m, h.block_coefficient
    S = math.pi * (d / L) ** 2
    m_prime = h.displacement_t * 1000 / (0.5 * c.water.density_kg_m3 * L * L * d)
    assert h.added_mass.m_y == pytest.approx(S * (1 + 0.16 * CB * B / d - 5.1 * (B / L) ** 2) * L / d, rel=1e-4)
    assert h.added_mass.j_z == pytest.approx(S * (1 / 12 + 0.017 * CB * B / d - 0.33 * B / L) * L / d, rel=1e-4)
    assert h.added_mass.m_x == pytest.approx(0.05 * m_prime, rel=1e-3)
    assert c.rudder.a_h == pytest.approx(0.62 * (CB - 0.6) + 0.227, abs=1e-5)  # paper 004 eq 7


def test_thruster_nominal_and_effective_thrust():
    """DNV-ST-0111 nominal thrust of a ducted 2.0 m, 1200 kW unit ~ 205 kN; losses give the paper's 175 kN."""
    c = load_vessel_config("trawler").thruster
    nominal = dnv_nominal_thrust(c.nominal.diameter_m, c.nominal.power_kw, c.nominal.eta1, c.nominal.eta2, c.nominal.eta_m)
    assert nominal == pytest.approx(204.9e3, rel=1e-3)
    assert nominal * math.prod(c.loss_factors.values()) == pytest.approx(175e3, rel=1e-3)


ITTC_SURFACE = (r"resistance model 'ittc1957' needs key 'hull.wetted_surface_m2': the hull's wetted surface S in m\^2 "
                r"\(the area of the ITTC 1957 frictional resistance\)")


def test_ittc_resistance_needs_the_wetted_surface(tmp_path):
    """The ITTC 1957 friction R_F = 1/2 rho S u^2 (1 + k) C_F (paper 004 eq 5) scales with the wetted surface S: a
    vessel file without S is refused, naming the file, the key and what it holds (not given R_F = 0), and so is a
    hull built past the schema (a validated config copied with S removed), by the hull model itself. A hull with
    the constant R'_0 (the KVLCC2s) needs no S."""
    from ship.hull import build_hull

    data = vessel_dict("trawler")
    del data["hull"]["wetted_surface_m2"]
    path = tmp_path / "no_surface.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=rf"no_surface.yaml: key 'hull': .*{ITTC_SURFACE}"):
        load_vessel_config(path)
    bypassed = load_vessel_config("trawler").hull.model_copy(update={"wetted_surface_m2": None})
    with pytest.raises(ConfigError, match=r"^hull.resistance model 'ittc1957' needs key 'hull.wetted_surface_m2' \(the "
                                          r"hull's wetted surface S in m\^2, the area of the ITTC 1957 frictional "
                                          r"resistance\)$"):
        build_hull(bypassed, 1025.0, 1.19e-6)
    r0_hull = load_vessel_config("kvlcc2_l7").hull
    assert r0_hull.resistance.model == "r0" and r0_hull.wetted_surface_m2 is None
    assert build_hull(r0_hull, 1000.0, 1.14e-6).g.wetted_surface is None


# ------------------------------------------------------------------------------------------- "did you mean" (issue 20)
# An unknown key in any config (pydantic's extra=forbid, through ship.configbase.parse_mapping) names the key, lists the
# valid keys at its place and suggests the closest; an unknown shipped name does the same. The valid keys are checked
# against the shipped YAML files, read here with yaml.
CONFIGS = Path(__file__).resolve().parent.parent / "configs"


def _shipped(kind: str, name: str) -> dict:
    """A shipped config file as plain YAML (configs/<kind>/<name>.yaml)."""
    return yaml.safe_load((CONFIGS / kind / f"{name}.yaml").read_text(encoding="utf-8"))


def test_an_unknown_env_key_suggests_the_closest_and_lists_the_valid_ones():
    from envs.config import load_env_config

    with pytest.raises(ConfigError) as err:
        load_env_config("trackkeeping", corridor_halfwidth=3.0)
    message = str(err.value)
    assert "key 'corridor_halfwidth': unknown key; did you mean 'corridor_half_width_lpp'? valid keys: [" in message
    listed = message.split("valid keys: ", 1)[1]
    for key in _shipped("envs", "trackkeeping"):  # every key the shipped full config uses is a valid one
        assert f"'{key}'" in listed, key
    assert "'vessel'" in listed


def test_an_unknown_key_inside_a_track_lists_that_kind_s_keys():
    """The track is a union tagged by ``kind``: a haul turn's typo lists the haul turn's keys, not the waypoints'."""
    from envs.config import load_env_config

    with pytest.raises(ConfigError) as err:
        load_env_config(None, track={"kind": "haul_turn", "spacing": 2000.0})
    message = str(err.value)
    assert "key 'track.spacing': unknown key; did you mean 'spacing_m'?" in message
    listed = message.split("valid keys: ", 1)[1]
    assert all(f"'{key}'" in listed for key in _shipped("envs", "trackkeeping_haul_turn")["track"])
    assert "'points_m'" not in listed
    with pytest.raises(ConfigError, match=r"key 'reward\.weights\.progres': unknown key; did you mean 'progress'\?"):
        load_env_config(None, reward={"weights": {"progres": 1.0}})


def test_an_unknown_vessel_key_suggests_and_a_far_one_only_lists(tmp_path):
    data = vessel_dict("trawler")
    data["trawl"]["warp_length"] = 500.0
    path = tmp_path / "typo.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=rf"^{path}: key 'trawl\.warp_length': unknown key; did you mean "
                                          r"'warp_length_m'\? valid keys: \[.*'warp_length_m'"):
        load_vessel_config(path)
    data = vessel_dict("trawler")
    data["hull"]["zzzz"] = 1.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_vessel_config(path)
    assert "key 'hull.zzzz': unknown key; valid keys: [" in str(err.value) and "did you mean" not in str(err.value)
    assert all(f"'{key}'" in str(err.value) for key in _shipped("vessels", "trawler")["hull"])


def test_an_unknown_name_suggests_the_closest_shipped_one():
    with pytest.raises(ConfigError, match=r"unknown vessel 'trawler_heavy': did you mean 'trawler_heavy_gear'\? expected "
                                          r"one of \["):
        load_vessel_config("trawler_heavy")
    with pytest.raises(ConfigError) as err:
        load_vessel_config("catamaran")
    assert "did you mean" not in str(err.value)


def test_did_you_mean_is_difflib_s_closest():
    from ship.configbase import did_you_mean

    assert did_you_mean("corridor_halfwidth", ["speed_kn", "corridor_half_width_lpp", "time_limit_s"]) == \
        "did you mean 'corridor_half_width_lpp'? "
    assert did_you_mean("xyz", ["speed_kn", "corridor_half_width_lpp"]) == ""


def test_an_unknown_reset_weather_key_suggests_the_closest():
    from envs import TrackKeepingEnv

    with pytest.raises(ValueError, match=r"reset option 'weather': unknown keys \['scenarion'\]; did you mean 'scenario'\? "
                                         r"expected some of \('scenario', "):
        TrackKeepingEnv().reset(options={"weather": {"scenarion": "bf9"}})
