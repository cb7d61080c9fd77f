"""The MPC's prediction vessel (mpc.prediction.prediction_vessel): the configured vessel with the plant's warp length.

The winch counter tells the bridge how much warp is out, so the prediction takes the plant's length; the rest of the
vessel (gear drag and mass, hull, rudder) stays the configured one, a model mismatch like the learned policies'.
The figures are worked from configs/vessels/trawler.yaml and trawler_long_warp.yaml by hand: EA 70 MN, w 53 N/m,
L 800 m instead of 500 m, pull 40 t at 3 kn.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpc.config import PredictionSpec
from mpc.prediction import prediction_vessel
from ship.model import load_model

LONG_WARP_M = 800.0  # configs/vessels/trawler_long_warp.yaml
DEFAULT_WARP_M = 500.0  # configs/vessels/trawler.yaml
EA_N = 70.0e6  # warp_axial_stiffness_MN, the two warps together
W_N_M = 53.0  # warp_weight_in_water_N_m, the two warps together
PULL_N = 40.0 * 9.80665e3  # 40 t at 3 kn, the steady tension of the settled tow


@pytest.fixture(scope="module")
def long_warp_plant():
    return load_model("trawler_long_warp")


def settled_distance(warp_m: float, tension_n: float) -> float:
    """Towing point to gear (m) of a warp of unstretched length ``warp_m`` carrying ``tension_n``: the elastic
    stretch T L / EA less the catenary's take-up w^2 L^3 / (24 T^2) (physics.md s7, worked here, not by ship.trawl)."""
    return warp_m + tension_n * warp_m / EA_N - W_N_M**2 * warp_m**3 / (24.0 * tension_n**2)


def test_the_prediction_takes_the_plants_warp_length(long_warp_plant):
    pred = prediction_vessel(PredictionSpec(), long_warp_plant)
    trawl = pred.trawl
    assert trawl.warp_length == LONG_WARP_M
    assert trawl.warp_stiffness == pytest.approx(EA_N / LONG_WARP_M, rel=1e-12)
    assert trawl.sag_constant == pytest.approx(W_N_M**2 * LONG_WARP_M**3 / 24.0, rel=1e-12)
    # only the warp: the vessel is still the configured trawler (its name, gear and everything else)
    default = load_model("trawler")
    assert pred.cfg.name == default.cfg.name
    assert pred.cfg.model_copy(update={"trawl": default.cfg.trawl}) == default.cfg
    assert pred.cfg.trawl.model_copy(update={"warp_length_m": DEFAULT_WARP_M}) == default.cfg.trawl
    assert pred.options == long_warp_plant.options


def test_the_settled_tow_pulls_its_40_t_only_on_the_plants_warp(long_warp_plant):
    """The gear settled 800 m astern: on the plant's warp the prediction reads the 40 t pull; on the 500 m warp of
    the configured vessel it reads a warp stretched about 300 m past its length (the long-warp failure)."""
    distance = settled_distance(LONG_WARP_M, PULL_N)
    known = prediction_vessel(PredictionSpec(), long_warp_plant).trawl
    assert float(known.tension(np, np.array(distance - known.warp_length))) == pytest.approx(PULL_N, rel=1e-6)
    guessed = prediction_vessel(PredictionSpec(warp_from_plant=False), long_warp_plant).trawl
    assert guessed.warp_length == DEFAULT_WARP_M
    # EA / L x 300 m on the 500 m warp: about 42 MN, a hundred times the pull
    assert float(guessed.tension(np, np.array(distance - guessed.warp_length))) > 50 * PULL_N


def test_the_env_vessel_is_the_plant_and_an_equal_warp_changes_nothing(long_warp_plant):
    assert prediction_vessel(PredictionSpec(vessel="env"), long_warp_plant) is long_warp_plant
    default_plant = load_model("trawler")
    pred = prediction_vessel(PredictionSpec(), default_plant)
    assert pred.cfg == default_plant.cfg and pred is not default_plant


def test_the_controller_builds_on_the_prediction_vessel(monkeypatch):
    """MPCController passes prediction_vessel's model to the build: on the long-warp env the prediction has 800 m."""
    import mpc.controller
    from agents.base import ControllerContext
    from agents.mpc_controller import MPCController
    from envs.vector import TrackKeepingVectorEnv

    built = {}

    def capture(model, config, dt):
        built["model"] = model
        raise RuntimeError("captured")  # stop before compiling: only the model handed to the build is checked

    monkeypatch.setattr(mpc.controller, "build_for", capture)
    env = TrackKeepingVectorEnv(1, config="trackkeeping", vessel="trawler_long_warp")
    with pytest.raises(RuntimeError, match="captured"):
        MPCController(ControllerContext.from_env(env), {"config": "mpc"})
    assert built["model"].trawl.warp_length == LONG_WARP_M
