"""Propulsion plant: main engine, governor, torque limiter and shaft dynamics (physics.md section 4, papers 000, 003).

Shaft: 2 pi I dn/dt = Q_engine - Q_prop (n in rev/s, torques in N m, I in kg m^2: shaft, engine, propeller and
entrained water). Prime-mover modes (paper 000):

* ``ideal``: the shaft follows its rate-limited rpm set point exactly (the MMG standard's assumption);
* ``constant_rpm``: a PI governor on rpm (paper 003's RPM controller, set point rate-limited at the vessel's
  rpm rate) commands engine torque, capped by the torque-limiter envelope Q_max(n);
* ``constant_torque``: the engine holds the torque it had at the start of the run;
* ``constant_power``: the engine holds the power it had at the start (Q = P / (2 pi n)).

The governor state carries the PI integral (N m) for ``constant_rpm``, the held torque (N m) for
``constant_torque`` and the held power (W) for ``constant_power``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .xp import clip

MODES = ("ideal", "constant_rpm", "constant_torque", "constant_power")
MIN_SHAFT_RPS = 0.05  # rev/s: below this a constant-power engine is treated as at this speed (no 1/0)


@dataclass(frozen=True)
class Engine:
    mode: str
    rated_torque: float  # N m
    rated_speed: float  # rev/s
    inertia: float  # kg m^2
    kp: float  # N m per rev/s
    ki: float  # N m per rev
    limit_speed: tuple[float, ...]  # rev/s, nodes of the torque-limiter envelope
    limit_torque: tuple[float, ...]  # N m

    def torque_limit(self, xp, n):
        """Q_max(n): piecewise linear through the envelope's nodes, constant beyond its ends."""
        q = 0.0 * n + self.limit_torque[0]
        for (n0, n1), (q0, q1) in zip(zip(self.limit_speed, self.limit_speed[1:]), zip(self.limit_torque, self.limit_torque[1:])):
            q = q + (q1 - q0) / (n1 - n0) * clip(xp, n - n0, 0.0, n1 - n0)
        return q

    def demand(self, n, n_ref, gov):
        """The constant_rpm governor's torque demand (N m) before the torque limiter: k_p (n_ref - n) + gov."""
        return self.kp * (n_ref - n) + gov

    def torque(self, xp, n, n_ref, gov):
        """Engine torque (N m) and the governor state's rate."""
        q_max = self.torque_limit(xp, n)
        if self.mode == "constant_rpm":
            err = n_ref - n
            demand = self.demand(n, n_ref, gov)
            q = clip(xp, demand, 0.0, q_max)
            # conditional integration: stop integrating while saturated in the direction of the error
            winding = xp.where(demand > q_max, xp.fmin(err, 0.0), xp.where(demand < 0.0, xp.fmax(err, 0.0), err))
            return q, self.ki * winding
        if self.mode == "constant_torque":
            return clip(xp, gov, 0.0, q_max), 0.0 * n
        if self.mode == "constant_power":
            return clip(xp, gov / (2 * math.pi * xp.fmax(n, MIN_SHAFT_RPS)), 0.0, q_max), 0.0 * n
        raise ValueError(f"mode {self.mode} has no engine torque")

    def shaft_acceleration(self, q_engine, q_prop):
        """dn/dt in rev/s^2."""
        return (q_engine - q_prop) / (2 * math.pi * self.inertia)

    def initial_governor(self, n, q_prop):
        """Governor state that makes the engine balance ``q_prop`` (N m) at shaft speed ``n`` (rev/s); arrays or floats."""
        if self.mode == "constant_power":
            return 2 * math.pi * n * q_prop
        return q_prop


def build_engine(cfg) -> Engine | None:
    """The vessel's engine (None: no engine section, the ideal shaft)."""
    if cfg is None:
        return None
    rated_speed = cfg.rated_rpm / 60.0
    q_rated = cfg.rated_torque_nm
    kp = 2 * math.pi * cfg.shaft_inertia_kgm2 / cfg.governor.time_constant_s
    return Engine(
        mode=cfg.mode,
        rated_torque=q_rated,
        rated_speed=rated_speed,
        inertia=cfg.shaft_inertia_kgm2,
        kp=kp,
        ki=kp / cfg.governor.integral_time_s,
        limit_speed=tuple(p[0] * rated_speed for p in cfg.torque_limit),
        limit_torque=tuple(p[1] * q_rated for p in cfg.torque_limit),
    )
