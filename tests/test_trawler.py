"""Trawler targets of paper 004 (targets.md T1-T3) and the physics.md checks of the self-propulsion point."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ship import units
from ship.bseries import b_series
from ship.studies.manoeuvre import turning
from ship.selfprop import self_propulsion
from ship.simulator import Simulator

from .conftest import model_from, vessel_dict


def test_T1_self_propulsion_88_rpm_40_t(trawler):
    """88 rpm holds 3 kn with the 40 t pull; t is derived from that condition (physics.md: of order 0.05-0.10)."""
    sp = self_propulsion(trawler, 88.0, units.tonnes_force_to_n(40.0))
    assert sp.speed_kn == pytest.approx(3.00, abs=0.02)
    assert 0.05 <= sp.thrust_deduction <= 0.10
    # physics.md section 4: ~336 kNm at the trawling point (88 % of the assumed 382 kNm rating)
    assert sp.torque_kNm == pytest.approx(336.0, rel=0.03)


def test_T1_thrust_deduction_by_an_independent_balance(trawler):
    """t from (1 - t) T = R_T + F_trawl at 3 kn, 88 rpm (paper 004 section 2.3), every term by hand, not by the solver:

    R_T = 1/2 rho S u^2 (1 + k) C_F (paper 004 eq 5; ITTC 1957 C_F = 0.075 / (log10 Re - 2)^2, S 2110 m^2, k 0.41);
    T = rho n^2 D^4 K_T(J), J = u (1 - w_P0) / (n D) (w_P0 0.319, D 4.5 m; K_T of the B-series Z 4, P/D 1.2,
    AE/A0 0.611, which the paper's cubic fit reproduces exactly); F_trawl = 40 t = 392.27 kN.
    By hand (u = 1.5433 m/s): R_T = 7.545 kN, J = 0.1592, K_T = 0.4782, T = 432.4 kN, t = 1 - 399.8 / 432.4 = 0.0753.
    """
    u, n, D, rho = units.knots_to_ms(3.0), 88.0 / 60.0, 4.5, 1025.0
    re = u * 78.6 / 1.19e-6
    resistance = 0.5 * rho * 2110.0 * u * u * 1.41 * 0.075 / (math.log10(re) - 2.0) ** 2
    J = u * (1.0 - 0.319) / (n * D)
    kt = float(b_series(np.array([J]), 1.2, 0.611, 4)[0][0])
    thrust = rho * n * n * D**4 * kt
    pull = 40.0 * 9.80665e3
    t = 1.0 - (resistance + pull) / thrust
    assert resistance / 1e3 == pytest.approx(7.545, abs=1e-3)
    assert thrust / 1e3 == pytest.approx(432.4, abs=0.1)
    assert trawler.propeller.thrust_deduction == pytest.approx(t, rel=1e-9)
    # the solver, at 88 rpm with that t, finds the same state: thrust and resistance at 3.00 kn
    sp = self_propulsion(trawler, 88.0, pull)
    assert sp.thrust_kN == pytest.approx(thrust / 1e3, rel=1e-6)
    assert sp.resistance_kN == pytest.approx(resistance / 1e3, rel=1e-6)


def test_selfprop_without_pull_is_faster(trawler):
    assert self_propulsion(trawler, 88.0, 0.0).speed_kn > 10.0


def test_selfprop_impossible_pull_is_a_clear_error():
    """A constant pull larger than the bollard thrust has no forward equilibrium (a quadratic gear drag always has one)."""
    data = vessel_dict("trawler")
    data["trawl"]["model"] = "constant_pull"
    with pytest.raises(ValueError, match="cannot overcome a pull"):
        self_propulsion(model_from(data), 30.0, units.tonnes_force_to_n(200.0))


@pytest.fixture(scope="module")
def trawler_turn_runs(trawler, trawler_sim):
    return {side: turning(trawler, 35.0, side, sim=trawler_sim) for side in ("starboard", "port")}


@pytest.fixture(scope="module")
def trawler_turns(trawler_turn_runs):
    return {side: run[0] for side, run in trawler_turn_runs.items()}


def indices_by_hand(hist: dict, lpp: float, sign: float) -> dict:
    """ITTC / IMO turning indices read off a history: advance = distance along the approach heading and transfer =
    distance across it (to the turn's side) when the heading has changed by 90 deg; tactical diameter = the distance
    across at 180 deg; linear interpolation between samples, lengths in Lpp."""
    chg = sign * np.degrees(np.unwrap(hist["psi"]) - hist["psi"][0])
    psi0 = hist["psi"][0]
    dx, dy = hist["x"] - hist["x"][0], hist["y"] - hist["y"][0]
    along = dx * math.cos(psi0) + dy * math.sin(psi0)
    across = sign * (-dx * math.sin(psi0) + dy * math.cos(psi0))
    out = {}
    for key, deg, series in (("advance_L", 90.0, along), ("transfer_L", 90.0, across), ("tactical_diameter_L", 180.0, across)):
        i = int(np.argmax(chg >= deg))
        frac = (deg - chg[i - 1]) / (chg[i] - chg[i - 1])
        out[key] = float(series[i - 1] + frac * (series[i] - series[i - 1])) / lpp
    return out


def test_T2_turning_completes_both_ways(trawler, trawler_turn_runs):
    """Both turns pass 720 deg; the reported indices are the history's, read off by hand, and within the IMO limits
    (advance <= 4.5 L, tactical diameter <= 5 L, MSC.137(76)); the transfer is below the tactical diameter."""
    for side, (res, hist) in trawler_turn_runs.items():
        assert res["heading_change_deg"] >= 720.0, side
        by_hand = indices_by_hand(hist, trawler.lpp, 1.0 if side == "starboard" else -1.0)
        for key, value in by_hand.items():
            assert res[key] == pytest.approx(value, rel=1e-9), (side, key)
        assert 0 < res["transfer_L"] < res["tactical_diameter_L"] <= 5.0 and 0 < res["advance_L"] <= 4.5, side


def test_T2_port_turn_tighter_right_handed_propeller(trawler_turns):
    """K_2 = 1.065 for rudder to port, 0.935 to starboard (paper 004 eq 9): the port turn is the tighter one."""
    assert trawler_turns["port"]["tactical_diameter_L"] < trawler_turns["starboard"]["tactical_diameter_L"]
    assert trawler_turns["port"]["advance_L"] < trawler_turns["starboard"]["advance_L"]


def test_T2_paper_pull_form_turning(trawler_sim):
    """With the paper's constant pull along -x and its Inoue rudder, the ship completes its turns too."""
    data = vessel_dict("trawler")
    data["trawl"]["model"] = "constant_pull"
    model = model_from(data)
    sim = Simulator(model)  # one for both turns: a simulator is stateless between runs, its build costs ~1 s
    for side in ("starboard", "port"):
        res, _ = turning(model, 35.0, side, duration=600.0, sim=sim)
        assert res["heading_change_deg"] >= 360.0


@pytest.mark.parametrize("trawl", ["towed_gear", "taut", "constant_pull"])
def test_T3_thruster_alone_turns_the_ship_monotone_in_thrust(trawl):
    """Rudder 0, thruster at 90 deg: 100 kN turns the ship faster than 50 kN (paper 004 section 4.2)."""
    data = vessel_dict("trawler")
    data["trawl"]["model"] = trawl
    model = model_from(data)
    sim = Simulator(model)  # one for both thrusts (as above)
    res = {T: turning(model, 0.0, "starboard", duration=240.0, thruster_deg=90.0, thrust_kN=T, sim=sim)[0]
           for T in (50.0, 100.0)}
    assert 0 < res[50.0]["heading_change_deg"] < res[100.0]["heading_change_deg"]
    assert res[50.0]["yaw_rate_end_deg_s"] > 0


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="T2 deviation: K_2 = 1.065 / 0.935 (paper 004 eq 9) at slip 0.87 makes the "
                   "port turn 30-50 % tighter; with equal K_2 the turns mirror (test_dynamics)")
def test_T2_port_and_starboard_within_10_percent(trawler_turns):
    st, po = trawler_turns["starboard"], trawler_turns["port"]
    for key in ("advance_L", "transfer_L", "tactical_diameter_L"):
        assert abs(st[key] - po[key]) <= 0.10 * max(st[key], po[key]), key
