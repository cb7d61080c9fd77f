"""The shaft-overload signal: one definition used by the model, the environment, the MPC and the studies.

* propeller torque ratio Q_prop / Q_rated: the propeller's torque over the engine's rated torque (largest
  shaft), the torque meter on the propeller shaft;
* engine load ratio L = (Q_prop + Q_PTO) / Q_rated: the main engine's torque against its rating, the shaft
  generator's torque included where a PTO feeds the bow thruster (ship.thruster, physics.md section 10). This is
  the constrained signal: with the thruster idle, or fed by generator sets, it is the propeller torque ratio;
* overload margin L - 1 (> 0 overloaded): written against the xp namespace, so the MPC constrains it on
  CasADi symbols (smooth wherever the namespace's fmax over the shafts is smooth) and the environment and
  studies report it on numpy;
* thruster power ratio P / P_rated = (T / T_max)^(3/2) of the azimuth thruster's motor;
* the constraint cost of a step: the time (s) within the step that the engine load was above its rating,
  so an episode's summed cost is the time spent overloaded. The plant integrates it as the state
  ``overload_time`` (RK4 over ``overload_indicator``), and a step's cost is that state's increase; beside it
  the state ``overload_excess`` integrates max(L - 1, 0) (s: how far over, not only how long).

The functions take the ship model as an argument (anything with ``engine``, ``thruster`` and ``forces``),
so this module sits below ship.model and the model uses it for its own overload timer.
"""
from __future__ import annotations

import numpy as np

from .layout import ENVIRONMENT, IDX, STATE
from .xp import numpy_ops


def propeller_torque_ratio(model, forces: dict, like):
    """Q_prop / Q_rated from an evaluated force dict (any xp namespace); 0 (shaped like ``like``) without an engine
    rating."""
    zero = 0.0 * like
    return forces["prop_torque"] / model.engine.rated_torque + zero if model.engine is not None else zero


def engine_load_ratio(model, forces: dict, like):
    """L = (Q_prop + Q_PTO) / Q_rated from an evaluated force dict (``pto_torque`` absent: no PTO); 0 without an
    engine rating."""
    zero = 0.0 * like
    if model.engine is None:
        return zero
    return (forces["prop_torque"] + forces.get("pto_torque", 0.0)) / model.engine.rated_torque + zero


def overload_margin(model, forces: dict, like):
    """L - 1 (-), > 0 when the engine runs above its rating; -1 without an engine rating."""
    return engine_load_ratio(model, forces, like) - 1.0


def overload_indicator(xp, ratio):
    """1 while L > 1, else 0 (the integrand of the overload timer)."""
    return xp.where(ratio > 1.0, 1.0, 0.0) + 0.0 * ratio


def overload_excess_rate(xp, ratio):
    """max(L - 1, 0) (the integrand of the overload integral, s per s)."""
    return xp.fmax(ratio - 1.0, 0.0)


def power_ratio(xp, model, thrust):
    """P / P_rated of the thruster motor at ``thrust`` (N), in namespace xp; 0 without a thruster."""
    return model.thruster.power_ratio(xp, thrust) if model.thruster is not None else 0.0 * thrust


def _forces(model, state: np.ndarray, env: np.ndarray) -> dict:
    return model.forces(numpy_ops, {n: state[:, i] for i, n in enumerate(STATE)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})


def _per_ship(value, state: np.ndarray) -> np.ndarray:
    return np.broadcast_to(value, state.shape[:1]).copy()


def shaft_torque_ratio(model, state: np.ndarray, env: np.ndarray) -> np.ndarray:
    """Q_prop / Q_rated for each row (N,) of a state batch or a history (numpy); ``env`` of the same rows."""
    return _per_ship(propeller_torque_ratio(model, _forces(model, state, env), state[:, IDX["u"]]), state)


def engine_load(model, state: np.ndarray, env: np.ndarray) -> np.ndarray:
    """L = (Q_prop + Q_PTO) / Q_rated for each row (N,) of a state batch or a history (numpy)."""
    return _per_ship(engine_load_ratio(model, _forces(model, state, env), state[:, IDX["u"]]), state)


def _delivered_power_ratio(model, forces: dict, state: np.ndarray) -> np.ndarray:
    thrust = forces["thruster_thrust"] if "thruster_thrust" in forces else state[:, IDX["thrust"]]
    return _per_ship(power_ratio(numpy_ops, model, thrust), state)


def thruster_power_ratio(model, state: np.ndarray, env: np.ndarray) -> np.ndarray:
    """P / P_rated of the thruster motor for each ship (N,) at the thrust it delivers (numpy): below the set thrust
    where a PTO's power management gives it less (ship.thruster)."""
    return _delivered_power_ratio(model, _forces(model, state, env), state)


def step_cost(previous: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Seconds of engine overload (L > 1) during the step from ``previous`` to ``current`` state (N,)."""
    return current[:, IDX["overload_time"]] - previous[:, IDX["overload_time"]]


def signals(model, state: np.ndarray, env: np.ndarray) -> dict[str, np.ndarray]:
    """All overload signals of a batch, as arrays (N,)."""
    f, u = _forces(model, state, env), state[:, IDX["u"]]  # the force model once for every signal
    q = _per_ship(propeller_torque_ratio(model, f, u), state)
    load = _per_ship(engine_load_ratio(model, f, u), state)
    return {"shaft_torque_ratio": q, "engine_load_ratio": load, "thruster_power_ratio": _delivered_power_ratio(model, f, state),
            "shaft_over_rated": load > 1.0}
