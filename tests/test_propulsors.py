"""Twin-screw asymmetry (S2), propeller side force (S4), the BEMT chart route (S3 in the simulator)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ship.bseries import b_series
from ship.studies.manoeuvre import turning
from ship.side_force import RibnerSideForce
from ship.simulator import Simulator
from ship.xp import numpy_ops as xp

from .conftest import model_from, vessel_dict


def _variant(vessel: str, **propeller):
    data = vessel_dict(vessel)
    data["propeller"].update(propeller)
    return model_from(data)


@pytest.fixture(scope="module")
def twin_turn():
    model = model_from(vessel_dict("twin_screw_a"))
    sim = Simulator(model)
    return model, *turning(model, 35.0, "starboard", sim=sim), sim


def test_S2_outer_shaft_more_loaded_throughout_the_steady_turn(twin_turn):
    model, res, hist, _ = twin_turn
    chg = np.unwrap(hist["psi"]) - hist["psi"][0]
    steady = chg >= math.radians(res["steady_from_deg"])
    inner, outer = hist["shaft_torque_2"][steady], hist["shaft_torque_1"][steady]  # starboard turn: starboard inner
    assert np.all(outer > inner)
    assert res["torque_ratio_outer"] > res["torque_ratio_inner"] > 1.0


def test_twin_screw_turns_mirror(twin_turn):
    model, stbd, _, sim = twin_turn
    port, _ = turning(model, 35.0, "port", sim=sim)  # the fixture's simulator: the same model (its build is ~1 s)
    for key in ("tactical_diameter_L", "torque_ratio_inner", "torque_ratio_outer"):
        assert port[key] == pytest.approx(stbd[key], rel=1e-6)


@pytest.mark.parametrize("asymmetry", [
    {"model": "flow_straightening", "gamma_inner": 1.0, "gamma_outer_lower": 1.5},
    {"model": "none"},
])
def test_other_twin_inflow_models_run(asymmetry):
    """The other inflow models turn ship A within 10 % of paper 000 Table 2's tactical diameter (3.455 L at Fn 0.23;
    here 3.53-3.56 L; the inflow model changes the turn little, the rudder does it); with flow straightening
    (gamma 1.5 on the outer shaft's lower half, 1.0 inner) the outer shaft is the more loaded (S2), with none
    the two shafts carry the same torque."""
    model = _variant("twin_screw_a", asymmetry=asymmetry)
    res, hist = turning(model, 35.0, "starboard", duration=400.0)
    assert res["tactical_diameter_L"] == pytest.approx(3.455, rel=0.10)
    assert np.isfinite(hist["shaft_torque_1"]).all() and np.isfinite(hist["shaft_torque_2"]).all()
    if asymmetry["model"] == "none":  # no inflow asymmetry: the two shafts carry the same torque
        np.testing.assert_allclose(hist["shaft_torque_1"], hist["shaft_torque_2"], rtol=1e-9)
    else:
        assert res["torque_ratio_outer"] > res["torque_ratio_inner"]


def test_ribner_load_factor_and_sign():
    """F(0) = 1 (an unloaded propeller is a plain fin); the force follows the flow relative to the propeller."""
    rib = RibnerSideForce(blades=4, side_area_ratio=0.07, diameter=4.5, density=1025.0)
    zero_load = rib.force(xp, np.array([2.0]), np.array([-0.5]), np.array([1e-9]), np.array([0.0]))
    base = 3 / (4 * math.pi) * 2 * math.pi * 0.07
    expected = 0.5 * 1025 * (4.0 + 0.25) * math.pi * 4.5**2 / 4 * 4 * base / (1 + base) * math.atan2(0.5, 2.0)
    assert zero_load[0] == pytest.approx(expected, rel=1e-6)
    assert zero_load[0] > 0  # the stern moving to port meets flow from port: pushed to starboard
    assert rib.force(xp, np.array([2.0]), np.array([0.0]), np.array([1.5]), np.array([0.4]))[0] == 0.0
    loaded = rib.force(xp, np.array([2.0]), np.array([-0.5]), np.array([1.5]), np.array([0.4]))
    assert loaded[0] > zero_load[0]  # F(a) > 1 for a loaded propeller


@pytest.mark.parametrize("vessel", ["trawler", "twin_screw_a"])
def test_S4_side_force_widens_the_turn(vessel):
    off, _ = turning(_variant(vessel, side_force={"enabled": False}), 35.0, "starboard")
    on, _ = turning(_variant(vessel, side_force={"enabled": True}), 35.0, "starboard")
    assert on["tactical_diameter_L"] > off["tactical_diameter_L"]


def test_bemt_chart_route_for_the_trawler():
    """With the BEMT chart, t follows from (1 - t) T = R_T + F_trawl at 3 kn, 88 rpm like the B-series' (test_trawler):
    by hand with T = rho n^2 D^4 K_T(J, 0) of the chart, J = u (1 - w_P0) / (n D); the chart's K_T there is within
    the 5 % of the B-series that target S3 asks of it."""
    model = _variant("trawler", chart="bemt", asymmetry={"model": "oblique_chart"})
    u, n, D = 3.0 * 1852.0 / 3600.0, 88.0 / 60.0, 4.5
    resistance = 0.5 * 1025.0 * 2110.0 * u * u * 1.41 * 0.075 / (math.log10(u * 78.6 / 1.19e-6) - 2.0) ** 2
    J = u * (1.0 - 0.319) / (n * D)
    kt = float(np.asarray(model.propeller.chart.thrust_coefficient(xp, np.array([J]), np.array([0.0]))).ravel()[0])
    assert kt == pytest.approx(float(b_series(np.array([J]), 1.2, 0.611, 4)[0][0]), rel=0.05)
    t = 1.0 - (resistance + 40.0 * 9.80665e3) / (1025.0 * n * n * D**4 * kt)
    assert model.propeller.thrust_deduction == pytest.approx(t, rel=1e-6)
    res, hist = turning(model, 35.0, "starboard", duration=300.0)
    assert res["torque_ratio_max"] > 1.0 and np.isfinite(hist["prop_torque"]).all()


def test_missing_chart_file_is_a_clear_error(tmp_path):
    missing = tmp_path / "nope.npz"
    with pytest.raises(ValueError, match="nope.npz"):
        _variant("trawler", chart="bemt", chart_file=str(missing), asymmetry={"model": "oblique_chart"})


def test_bemt_chart_needs_the_oblique_route():
    from ship.config import ConfigError

    with pytest.raises(ConfigError, match="go together"):
        _variant("trawler", chart="bemt")
