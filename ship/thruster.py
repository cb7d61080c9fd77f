"""Bow azimuth thruster: a thrust vector at its position, 360 deg (paper 004 sections 4.2, 6, 7).

Nominal thrust from DNV-ST-0111: T_nom [N] = eta1 eta2 (D [m] P [kW] eta_M)^(2/3); the effective
thrust is T_nom times named loss factors (thruster-hull interaction, ventilation, current), which for
the trawler multiply to the paper's 175 kN from 205 kN. Motor power rises as thrust^(3/2):
P / P_rated = (T / T_max)^(3/2), T_max the effective thrust at full power.

Power supply (``supply``, physics.md section 10): the motor draws P / efficiency from its source. From a shaft
generator on the main engine (``pto``) that power is a torque on the engine, Q_PTO = P / (efficiency 2 pi n)
at shaft speed n, which the engine carries beside the propeller's (ship.model, ship.overload); from generator
sets (``generators``) the engine does not see it, and their capacity caps the thrust command
(``command_limit`` = T_max (capacity efficiency / P_rated)^(2/3) when that is below T_max). A PTO's power
management gives the thruster only what the engine can spare (``pto_share``): the PTO's torque is at most its
rating, capacity / (2 pi n_rated), and at most the engine's spare torque, Q_max(n) - Q_prop - r Q_rated (its
torque limiter less the propeller's, less a reserve r, ``engine_reserve``, that the governor keeps to hold the
rpm: without it the PTO would take the torque the governor needs to recover a sag, and the shaft would settle
wherever the limiter caught it); where that binds the thruster gets the power the PTO delivers, P = Q_PTO 2 pi n
efficiency, and the thrust it makes, T_max (P / P_rated)^(2/3), below its lagged set point. So the engine's
load never exceeds its limiter through the PTO (a PTO-fed thruster at full power cannot drag the shaft down
until the propeller stalls), and the thrust delivered always has its power paid for. Without a supply the power
comes from outside the model (no charge, no cap).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

MIN_PTO_SHAFT_RPS = 0.05  # rev/s: below this the PTO torque is taken at this shaft speed (no 1/0 at a stopped engine)


def dnv_nominal_thrust(diameter_m: float, power_kw: float, eta1: float, eta2: float, eta_m: float) -> float:
    """DNV-ST-0111 nominal thrust in N of a thruster of diameter D (m) and power P (kW)."""
    return eta1 * eta2 * (diameter_m * power_kw * eta_m) ** (2.0 / 3.0)


@dataclass(frozen=True)
class AzimuthThruster:
    """Thrust direction ``azimuth`` is the direction the force points, in body axes, clockwise from ahead."""

    x: float  # m from midships, forward positive
    y: float  # m, starboard positive
    nominal_thrust: float  # N
    max_thrust: float  # N, effective, after losses
    rated_power: float  # W
    slew_rate: float  # rad/s
    time_constant: float  # s
    command_limit: float  # N, largest thrust command accepted: max_thrust, the supply's cap, or a study's limit
    supply_source: Optional[str] = None  # "pto", "generators" or None (ship.config.ThrusterSupply)
    supply_efficiency: float = 1.0  # motor output over the power drawn from the source, -
    supply_capacity: float = math.inf  # W the source can give the thruster (a PTO: at the engine's rated speed)
    pto_rated_speed: float = 1.0  # rev/s: the engine's rated speed, where a PTO gives its capacity
    engine_reserve: float = 0.0  # share of the engine's rated torque a PTO's power management leaves the governor

    def forces(self, xp, azimuth, thrust):
        X = thrust * xp.cos(azimuth)
        Y = thrust * xp.sin(azimuth)
        return X, Y, self.x * Y - self.y * X

    def power_ratio(self, xp, thrust):
        """Motor power over rated power, (T / T_max)^(3/2)."""
        t = xp.fmax(thrust, 0.0) / self.max_thrust
        return t * xp.sqrt(t)

    def motor_power(self, xp, thrust):
        """The motor's output power (W) at ``thrust`` (N): P_rated (T / T_max)^(3/2)."""
        return self.rated_power * self.power_ratio(xp, thrust)

    def supply_power(self, xp, thrust):
        """The power drawn from the supply (W): motor power / efficiency (the motor power without a supply)."""
        return self.motor_power(xp, thrust) * (1.0 / self.supply_efficiency)

    def pto_request(self, xp, thrust, n):
        """The shaft torque (N m) a PTO supply asks of the engine for the set thrust ``thrust`` (N) at shaft speed ``n``
        (rev/s): the demand P(T) / (efficiency 2 pi n), at most the PTO's rating; before the engine's spare torque
        caps it (``pto_share``). Without a PTO: none."""
        if self.supply_source != "pto":
            return 0.0 * thrust
        omega = 2.0 * math.pi * xp.fmax(n, MIN_PTO_SHAFT_RPS)
        return xp.fmin(self.supply_power(xp, thrust) / omega, self.supply_capacity / (2.0 * math.pi * self.pto_rated_speed))

    def pto_share(self, xp, thrust, n, spare):
        """(Q_PTO N m, thrust delivered N) of a PTO supply at the thruster's set thrust ``thrust`` (N), shaft speed ``n``
        (rev/s) and the engine's spare torque ``spare`` (N m, Q_max(n) - Q_prop - r Q_rated): the request
        (``pto_request``: the demand P(T) / (efficiency 2 pi n), at most the PTO's rating), at most the spare torque;
        where it is capped, the thrust the delivered power makes (module docstring). Without a PTO: no torque, the
        set thrust."""
        if self.supply_source != "pto":
            return 0.0 * thrust, thrust
        omega = 2.0 * math.pi * xp.fmax(n, MIN_PTO_SHAFT_RPS)
        demand = self.supply_power(xp, thrust) / omega
        cap = xp.fmin(xp.fmax(spare, 0.0), self.supply_capacity / (2.0 * math.pi * self.pto_rated_speed))
        torque = xp.fmin(demand, cap)
        delivered = xp.fmax(torque * omega * self.supply_efficiency / self.rated_power, 0.0)
        limited = self.max_thrust * delivered ** (2.0 / 3.0)
        return torque, xp.where(demand > cap, xp.fmin(limited, thrust), thrust)

    def supply_load_ratio(self, xp, thrust):
        """Power drawn over the supply's capacity (-): the generator load of a ``generators`` supply; 0 without one."""
        if self.supply_source is None:
            return 0.0 * thrust
        return self.supply_power(xp, thrust) * (1.0 / self.supply_capacity)


def build_thruster(cfg, lpp: float, engine_rated_rps: float | None = None) -> AzimuthThruster:
    """The thruster of a vessel's thruster section; ``engine_rated_rps``: the main engine's rated speed (rev/s), which
    a PTO supply needs."""
    nominal = dnv_nominal_thrust(cfg.nominal.diameter_m, cfg.nominal.power_kw, cfg.nominal.eta1, cfg.nominal.eta2, cfg.nominal.eta_m)
    losses = math.prod(cfg.loss_factors.values())
    max_thrust = nominal * losses
    rated = cfg.nominal.power_kw * 1e3
    supply = cfg.supply
    if supply is not None and supply.source == "pto" and engine_rated_rps is None:
        from .configbase import ConfigError
        raise ConfigError("key 'thruster.supply.source': 'pto' needs the main engine it hangs on: add an engine section")
    limit = max_thrust
    if supply is not None and supply.source == "generators":  # the power management's cap: P_drawn <= capacity
        limit = min(max_thrust, max_thrust * (supply.capacity_kw * 1e3 * supply.efficiency / rated) ** (2.0 / 3.0))
    return AzimuthThruster(
        x=cfg.x_lpp * lpp,
        y=cfg.y_m,
        nominal_thrust=nominal,
        max_thrust=max_thrust,
        rated_power=rated,
        slew_rate=math.radians(cfg.slew_rate_deg_s),
        time_constant=cfg.time_constant_s,
        command_limit=limit,
        supply_source=None if supply is None else supply.source,
        supply_efficiency=1.0 if supply is None else supply.efficiency,
        supply_capacity=math.inf if supply is None else supply.capacity_kw * 1e3,
        pto_rated_speed=engine_rated_rps or 1.0,
        engine_reserve=0.0 if supply is None else supply.engine_reserve,
    )
