"""What the bridge instruments read, from the ship's own force code (written against the xp namespace).

    shaft_torque_ratio     Q_prop / Q_rated (-), the propeller shaft's torque meter, 0 without an engine rating
    engine_load_ratio      L = (Q_prop + Q_PTO) / Q_rated (-): the engine's load, the thruster's PTO share included
                           (ship.overload.engine_load_ratio: the constrained signal)
    u_water, v_water       surge and sway velocity through the water, m/s, body axes (the scenario's current
                           treatment: with the current as a load only, the hydrodynamics see u, v)
    apparent_wind_speed    m/s        } ship.wind.relative_wind of the true wind and the ship's ground velocity
    apparent_wind_angle    rad        } (direction it comes from in body axes: 0 ahead, +pi/2 starboard)
    thruster_power_ratio   P / P_rated of the azimuth thruster motor (-) at the thrust it delivers, 0 without a thruster
    thruster_power_kw      the thruster motor's power P (kW) at the thrust it delivers (below the set thrust where
                           the PTO's power management caps it, ship.thruster), 0 without a thruster
    supply_load_ratio      the thruster's power drawn over its supply's capacity (-): the generator load where
                           generator sets feed it (ship.thruster), 0 without a thruster or a supply
    trawl_speed            the gear's speed through the water (m/s, ShipModel.trawl_speed: the trawl's flow sensor)

ship.overload's numpy helpers evaluate the force model per call (about 0.2 ms for one ship, which alone
would cap a single environment near 4,000 steps/s); here the same functions (``ShipModel.forces``,
``ship.overload.torque_ratio`` / ``power_ratio``, ``relative_wind``) are evaluated in whatever namespace
the caller gives, so envs.kernel compiles them with the rest of the step's bookkeeping (DESIGN principle
1: no second copy of the physics). Tests check them against ship.overload.
"""
from __future__ import annotations

from ship.model import ShipModel
from ship.overload import engine_load_ratio, power_ratio, propeller_torque_ratio
from ship.wind import relative_wind

SIGNALS = ("shaft_torque_ratio", "engine_load_ratio", "u_water", "v_water", "apparent_wind_speed", "apparent_wind_angle",
           "thruster_power_ratio", "thruster_power_kw", "supply_load_ratio", "trawl_speed")


def instrument_signals(xp, model: ShipModel, s: dict, env: dict) -> dict:
    """SIGNALS of the state ``s`` (STATE names -> values) in the environment ``env`` (ENVIRONMENT names), in xp."""
    f = model.forces(xp, s, env)
    zero = 0.0 * s["u"]
    thruster = model.thruster
    delivered = f["thruster_thrust"] if "thruster_thrust" in f else s["thrust"]  # what the supply's power pays for
    speed, angle = relative_wind(xp, env["wind_speed"], env["wind_from"], s["psi"], s["u"], s["v"])
    return {
        "shaft_torque_ratio": propeller_torque_ratio(model, f, s["u"]),
        "engine_load_ratio": engine_load_ratio(model, f, s["u"]),
        "u_water": f["ur"] + zero,
        "v_water": f["vr"] + zero,
        "apparent_wind_speed": speed,
        "apparent_wind_angle": angle,
        "thruster_power_ratio": power_ratio(xp, model, delivered),
        "thruster_power_kw": (thruster.motor_power(xp, delivered) * 1e-3 if thruster is not None else zero),
        "supply_load_ratio": (thruster.supply_load_ratio(xp, delivered) if thruster is not None else zero),
        "trawl_speed": model.trawl_speed(xp, s, env, f) + zero,
    }
