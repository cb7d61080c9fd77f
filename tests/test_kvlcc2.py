"""KVLCC2 (MMG standard) against an independent implementation of the published equations.

ship/studies/mmg_reference.py integrates the MMG 2015 equations with scipy's adaptive DOP853 (rtol 1e-9) and
locates every event exactly; the simulator uses its own fixed-step RK4 (substep 0.05 s model, 0.25 s full
scale) and decides the rudder command at each substep. Bands (issue 12 item 4) are set just above the
agreement measured on this code:

* turning indices (advance, transfer, tactical and steady turning diameter, 35 deg both ways, model and
  full scale) agree to 4e-6 relative (largest: advance 3.7e-6): band 1e-5. A wrong wake or rudder-inflow
  term moves them by per cents.
* zig-zag overshoots (10/10 and 20/20, both ways) agree to 0.18 deg (largest 0.174 deg, L7 20/20 second
  overshoot), ours always the larger: the simulator reverses the rudder at the first substep after the
  heading passes the check, up to one substep late, where the reference reverses at the event. Halving the
  L7 substep to 0.025 s brings the differences to 0.02-0.05 deg. Band 0.25 deg.
"""
from __future__ import annotations

import pytest

from ship.studies.manoeuvre import turning, zigzag
from ship.selfprop import balancing_rps
from ship.studies import mmg_reference as ref

TURNING_KEYS = ("advance_L", "transfer_L", "tactical_diameter_L", "turning_diameter_L")
TURNING_REL = 1e-5  # measured agreement <= 3.7e-6 (module docstring)
OVERSHOOT_DEG = 0.25  # measured agreement <= 0.174 deg, explained by the substep switching (module docstring)


@pytest.fixture(scope="module")
def reference_turns():
    return {side: ref.turning(side) for side in ("starboard", "port")}


def test_balancing_rate_matches_reference(kvlcc2_l7):
    assert balancing_rps(kvlcc2_l7, 1.179) == pytest.approx(ref.balance_rps("L7"), rel=1e-6)


@pytest.mark.parametrize("side", ["starboard", "port"])
def test_turning_35_deg(kvlcc2_l7, l7_sim, reference_turns, side):
    ours, _ = turning(kvlcc2_l7, 35.0, side, sim=l7_sim)
    theirs = reference_turns[side]
    for key in TURNING_KEYS:
        assert ours[key] == pytest.approx(theirs[key], rel=TURNING_REL), key


@pytest.mark.parametrize("angle", [10.0, 20.0])
@pytest.mark.parametrize("first", ["starboard", "port"])
def test_zigzag(kvlcc2_l7, l7_sim, angle, first):
    ours, _ = zigzag(kvlcc2_l7, angle, first, sim=l7_sim)
    theirs = ref.zigzag(angle, first)
    for key in ("overshoot1_deg", "overshoot2_deg"):
        assert ours[key] == pytest.approx(theirs[key], abs=OVERSHOOT_DEG), key


def test_reference_is_not_trivially_ours():
    """Guard: the reference module must not import the simulator it checks."""
    import inspect

    source = inspect.getsource(ref)
    assert "from ship" not in source and "import ship" not in source


def test_full_scale_turning_and_zigzag(kvlcc2):
    """Full scale at the 15.5 kn service speed, against the same reference."""
    from ship.simulator import Simulator

    sim = Simulator(kvlcc2)
    for side in ("starboard", "port"):
        ours, _ = turning(kvlcc2, 35.0, side, sim=sim)
        theirs = ref.turning(side, vessel="full")
        for key in TURNING_KEYS:
            assert ours[key] == pytest.approx(theirs[key], rel=TURNING_REL), (side, key)
    for angle, first in ((10.0, "port"), (20.0, "starboard")):
        ours, _ = zigzag(kvlcc2, angle, first, sim=sim)
        theirs = ref.zigzag(angle, first, vessel="full")
        for key in ("overshoot1_deg", "overshoot2_deg"):
            assert ours[key] == pytest.approx(theirs[key], abs=OVERSHOOT_DEG), (angle, first, key)


def test_approach_above_rpm_limit_is_refused():
    from .conftest import model_from, vessel_dict

    data = vessel_dict("kvlcc2")
    data["propeller"]["rpm_max"] = 90.0
    with pytest.raises(ValueError, match="above the vessel's rpm_max"):
        turning(model_from(data), 35.0, "starboard", duration=10)
