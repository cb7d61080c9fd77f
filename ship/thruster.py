"""Bow azimuth thruster: a thrust vector at its position, 360 deg (paper 004 sections 4.2, 6, 7).

Nominal thrust from DNV-ST-0111: T_nom [N] = eta1 eta2 (D [m] P [kW] eta_M)^(2/3); the effective
thrust is T_nom times named loss factors (thruster-hull interaction, ventilation, current), which for
the trawler multiply to the paper's 175 kN from 205 kN. Motor power rises as thrust^(3/2):
P / P_rated = (T / T_max)^(3/2), T_max the effective thrust at full power.

Power supply (``supply``, physics.md section 10): the motor draws P / efficiency from its source. From a shaft
generator on the main engine (``pto``) that power is a torque on the engine, Q_PTO = P / (efficiency 2 pi n)
at shaft speed n, which the engine carries beside the propeller's (ship.model, ship.overload); from generator
sets (``generators``) the engine does not see it. The power management system keeps the demand within what the
source can give, P_avail, by capping the thrust target at T_max (P_avail efficiency / P_rated)^(2/3)
(``thrust_limit``): generator sets give their capacity; a PTO gives its rated torque, capacity / (2 pi n_rated)
at the engine's rated speed, so P_avail = capacity n / n_rated falls with the shaft speed (a shaft generator's
torque limit), and its torque never exceeds that rating. A PTO's power management also sheds the thruster when
the engine cannot carry it: as the shaft speed n falls below its set point n_ref (the governor at the torque
limiter), the thruster's share of P_avail falls linearly to nothing at ``shed_rpm`` below the set point (a
PMS's load reduction on the engine's speed drop); without it a PTO-fed thruster at full power drags the shaft
down the limiter's envelope until the propeller stalls. Without a supply the power comes from outside the
model (no charge, no cap).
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
    shed_speed: float = math.inf  # rev/s below the rpm set point at which a PTO's PMS has shed the thruster entirely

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

    def pto_torque(self, xp, thrust, n):
        """The shaft generator's torque on the main engine (N m) at ``thrust`` (N) and shaft speed ``n`` (rev/s):
        P_drawn / (2 pi n); 0 unless the supply is a PTO."""
        if self.supply_source != "pto":
            return 0.0 * thrust
        rated = self.supply_capacity / (2.0 * math.pi * self.pto_rated_speed)
        return xp.fmin(self.supply_power(xp, thrust) / (2.0 * math.pi * xp.fmax(n, MIN_PTO_SHAFT_RPS)), rated)

    def thrust_limit(self, xp, n, n_ref):
        """The largest thrust target (N) at shaft speed ``n`` and rpm set point ``n_ref`` (rev/s): ``command_limit``, and
        for a PTO supply the thrust its power at n gives after the PMS's shedding, T_max (capacity (n / n_rated) f
        efficiency / P_rated)^(2/3), f = clip(1 - (n_ref - n) / shed, 0, 1) (module docstring)."""
        if self.supply_source != "pto":
            return self.command_limit + 0.0 * n
        kept = xp.fmin(xp.fmax(1.0 - (n_ref - n) * (1.0 / self.shed_speed), 0.0), 1.0)
        share = xp.fmax(n, 0.0) * kept * (self.supply_capacity * self.supply_efficiency / (self.pto_rated_speed * self.rated_power))
        return xp.fmin(self.command_limit + 0.0 * n, self.max_thrust * share ** (2.0 / 3.0))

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
    if supply is not None:  # the power management system's cap: P_drawn <= capacity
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
        shed_speed=math.inf if supply is None else supply.shed_rpm / 60.0,
    )
