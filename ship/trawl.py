"""The trawl: warp, gear and the pull on the ship (paper 004 section 2.1, physics.md section 7, issue 9).

Frames and units as ship.layout: earth (x north, y east, m), body (x ahead, y to starboard), SI. The warp
runs from a towing point on the centreline at x_tow (the stern) to the gear; its pull acts at the towing
point towards the gear, so it gives a sway force and a yaw moment whenever the heading departs from the
warp. The gear is towed *through the water*: its velocity over ground is the current plus its velocity
through the water w, and its drag depends on w only (the current is uniform here, so the current at the
gear is the environment's current). The drag opposes w with magnitude pull (|w| / V_ref)^k: at the
reference speed through the water (3 kn) it equals the environment's ``pull`` input (40 t), k = 2 is
quadratic drag. A ``pull`` of 0 means no trawl out: no force on the ship.

Models (by name, ``TRAWLS``; ModelOptions.trawl_model selects one, the vessel file gives the default):

``towed_gear`` (the trawler's): the gear is a body of mass m + m_a (gear mass and added mass) on an elastic
    warp. States gear_x, gear_y (position) and gear_vx, gear_vy (velocity over ground, north and east):

        (m + m_a) dV/dt = -T e - pull (|w| / V_ref)^k w / |w|,    w = V - current,    d(gear)/dt = V

    e is the unit vector from the towing point to the gear, d the distance. The warp's horizontal tension
    T(d - L) is that of an elastic catenary (the two warps together, shallow sag): the stretch s = d - L of
    a warp of length L, axial stiffness EA and weight w_c per metre in water under horizontal tension T is

        s = T L / EA - w_c^2 L^3 / (24 T^2)        (elastic stretch minus the length the sag takes up)

    solved for T by Halley's method from an upper bound (converged to 4e-12 in ``HALLEY_ITERATIONS``).
    T is smooth, positive and increasing in d: a warp short of its length hangs in a deeper catenary and
    pulls less (12 kN at 100 m short for the trawler), there is no switch between taut and slack, and the
    tension is bounded by the physics (the gear's inertia and drag and the warp's stiffness EA/L), not by
    the integrator. The steady pull at the trawling speed is the reference pull (the warp stretched 2.7 m).
    The warp-gear eigenfrequency is sqrt(k_w / (m + m_a)), k_w = dT/ds <= EA / L (``eigenfrequency``).

    The drag relaxation rate of the gear, lambda = k pull |w|^(k-1) / V_ref^k / (m + m_a) (9 1/s at 3 kn
    for the trawler: a time constant of 0.11 s), is faster than a 0.25 s RK4 substep can follow above
    3.6 kn. With ``substep`` given (the integrator's dt), the gear's inertia in its velocity equation is
    raised to max(1, dt lambda / RK4_DRAG_LIMIT) (m + m_a), which keeps dt lambda <= RK4_DRAG_LIMIT = 2
    (RK4 is stable to 2.79 on the negative real axis and damps most strongly near 1.6). Steady states are
    unchanged (the acceleration is zero there), the gear keeps its own mass whenever its drag is light (a
    slow gear, as in a snatch), and with ``substep`` None (the continuous dynamics) the physics is exact.

``quasi_static_gear`` (the MPC's prediction form): the towed gear without its inertia, on the same elastic
    catenary warp. States gear_x, gear_y. With m + m_a = 0 the gear's equation is a drag balance, the gear moves
    through the water towards the towing point at the speed whose drag is the warp's tension:

        d(gear)/dt = current - V_ref (T(d - L) / pull)^(1/k) e

    This is the towed gear's slow mode (a singular perturbation: the fast mode is the drag relaxation, 9 1/s at
    3 kn). Linearised along the warp at the steady tow, (m + m_a) z^2 + c z + dT/ds = 0 has the roots -0.265 and
    -8.98 1/s for the trawler (c = k pull / V_ref = 508 kN s/m, dT/ds = 131 kN/m at 40 t, m + m_a = 55 t);
    without the mass the one root is -(dT/ds) / c = -0.258 1/s (tests/test_quasi_static_gear.py). The warp
    slackens as the plant's does: when the towing point moves towards the gear the distance falls below L, the
    catenary's tension drops (12 kN at 100 m short) and the gear creeps on at the speed of that drag (0.27 m/s),
    where the taut model's pull would grow with the approach speed. Steady states are the towed gear's (the same
    distance L + s(T) at the same pull). A pull below ``PULL_FLOOR_N`` (no trawl out) moves the gear with that
    pull's drag coefficient, which keeps its speed bounded.

``taut``: a smooth prediction form (the MPC's before issue 18 item 4): a massless gear on an always taut,
    inextensible warp, dragged along the warp with the towing point's velocity through the water (a tractrix relative to the
    water). States gear_x, gear_y; T = pull (v_a / V_ref)^k with v_a the towing point's velocity through the
    water along the warp. No switching, no projection, smooth in every state (k = 2).

``constant_pull``: the paper's form, a constant pull along -x body; the gear is not moved.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .registry import Registry

TRAWLS: Registry = Registry("trawl")
GEAR_POSITION = ("gear_x", "gear_y")
GEAR_VELOCITY = ("gear_vx", "gear_vy")
SPEED_FLOOR = 1e-3  # m/s: |w| is sqrt(w.w + SPEED_FLOOR^2), so the drag's direction is smooth at rest in the water


@dataclass(frozen=True)
class TrawlLoads:
    """What a trawl gives the model: body-axis (X N, Y N, N N m) on the ship, the rates of its states, the tension."""

    forces: tuple
    rates: dict
    tension: object  # N, the warp's horizontal tension on the ship


@dataclass(frozen=True)
class Trawl:
    """Geometry and drag law shared by the trawl models."""

    x_tow: float  # m from midships, the towing point on the centreline
    warp_length: float  # m, the unstretched horizontal length of warp out
    reference_speed: float  # m/s, gear speed through the water at which the drag equals the reference pull
    speed_exponent: float  # k in pull (V / V_ref)^k
    states: ClassVar[tuple[str, ...]] = ()  # the gear states the model integrates (the others are held)
    fixed_distance: ClassVar[bool] = False  # the kinematics keep the towing point-gear distance (the taut warp's)

    def tow_point(self, xp, x, y, psi):
        """Earth position (m) of the towing point of a ship at (x, y) heading psi."""
        return x + self.x_tow * xp.cos(psi), y + self.x_tow * xp.sin(psi)

    def steady_pull(self, speed, pull):
        """Tension (N) of the steady tow straight ahead at ``speed`` (m/s) through the water: the gear's drag."""
        return self._drag(speed * speed, pull)

    def _drag(self, speed2, pull):
        """pull (|w| / V_ref)^k from |w|^2 (m^2/s^2), with the exponent's common cases written without a power."""
        ratio2 = speed2 * (1.0 / self.reference_speed**2)
        if self.speed_exponent == 0.0:
            return pull + 0.0 * ratio2
        if self.speed_exponent == 2.0:
            return pull * ratio2
        return pull * ratio2 ** (0.5 * self.speed_exponent)

    def _drag_per_speed(self, speed, pull):
        """D / |w| (N s/m) at |w| = ``speed`` > 0: pull |w|^(k-1) / V_ref^k, without a division for k = 1, 2."""
        c = pull * (1.0 / self.reference_speed**self.speed_exponent)
        if self.speed_exponent == 2.0:
            return c * speed
        if self.speed_exponent == 1.0:
            return c + 0.0 * speed
        return c * speed ** (self.speed_exponent - 1.0)

    def _warp(self, xp, s):
        """Towing point (earth, m), unit vector towards the gear, distance (m) and the towing point's ground velocity."""
        psi = s["psi"]
        c, sn = xp.cos(psi), xp.sin(psi)
        tx, ty = s["x"] + self.x_tow * c, s["y"] + self.x_tow * sn
        dx, dy = s["gear_x"] - tx, s["gear_y"] - ty
        dist = xp.sqrt(dx * dx + dy * dy + 1e-12)
        inverse = 1.0 / dist
        vb = s["v"] + self.x_tow * s["r"]
        return dx * inverse, dy * inverse, dist, (s["u"] * c - vb * sn, s["u"] * sn + vb * c), (c, sn)

    def _on_ship(self, xp, tension, ex, ey, cs, pull):
        """Body-axis loads of a tension (N) along (ex, ey) at the towing point; nothing when no trawl is out."""
        c, sn = cs
        t = xp.where(pull > 0.0, 1.0, 0.0) * tension
        Y = t * (-ex * sn + ey * c)
        return (t * (ex * c + ey * sn), Y, self.x_tow * Y), t

    def stretch(self, tension):
        """The warp's stretch (m) at ``tension`` (N): none for an inextensible warp."""
        return 0.0 * tension

    def initial_gear(self, state: np.ndarray, env: np.ndarray, idx: dict, env_idx: dict) -> None:
        """Put the gear (in place, numpy rows) in the steady tow of a ship moving straight through the water.

        The gear is astern of the towing point along the towing point's velocity through the water (ground
        velocity minus current; the heading if that is zero), ``initial_distance`` away.
        """
        psi, u, v = state[:, idx["psi"]], state[:, idx["u"]], state[:, idx["v"]]
        vn = u * np.cos(psi) - v * np.sin(psi) - env[:, env_idx["current_north"]]
        ve = u * np.sin(psi) + v * np.cos(psi) - env[:, env_idx["current_east"]]
        speed = np.hypot(vn, ve)
        moving = speed > 1e-9
        safe = np.where(moving, speed, 1.0)
        ahead_n, ahead_e = np.where(moving, vn / safe, np.cos(psi)), np.where(moving, ve / safe, np.sin(psi))
        length = self.initial_distance(speed, env[:, env_idx["pull"]])
        tx, ty = self.tow_point(np, state[:, idx["x"]], state[:, idx["y"]], psi)
        state[:, idx["gear_x"]], state[:, idx["gear_y"]] = tx - length * ahead_n, ty - length * ahead_e

    def initial_distance(self, speed: np.ndarray, pull: np.ndarray) -> np.ndarray:
        """Towing point to gear (m) in the steady tow at ``speed`` (m/s) through the water: the warp length."""
        return np.full(np.shape(speed), self.warp_length)


@dataclass(frozen=True)
class ElasticWarpTrawl(Trawl):
    """A gear on the elastic catenary warp of the module docstring: the tension law T(d - L) and its inverse."""

    warp_stiffness: float = 0.0  # N/m, EA / L of the warps together
    sag_constant: float = 0.0  # N^2 m, w_c^2 L^3 / 24 (w_c: weight per metre in water, N/m, warps together)
    model_name: ClassVar[str] = "elastic warp"  # the model's name in TRAWLS, for the messages
    HALLEY_ITERATIONS: ClassVar[int] = 3

    def __post_init__(self) -> None:
        if not (self.warp_stiffness > 0 and self.sag_constant > 0):
            raise ValueError(f"{self.model_name} needs a positive warp stiffness and warp weight")
        self._check_exponent()

    def _check_exponent(self) -> None:
        if self.speed_exponent < 1.0:
            raise ValueError(f"{self.model_name} needs a drag speed exponent >= 1 (a drag that vanishes with the "
                             f"gear's speed), got {self.speed_exponent}")

    def tension(self, xp, stretch):
        """Horizontal warp tension (N) at ``stretch`` = d - L (m): the root of f(T) = T^3 / k - s T^2 - a = 0.

        Halley's method (cubic convergence) from k s+ + min((a k)^(1/3), sqrt(a / s-)), an upper bound of the
        root (either term makes f non-negative; s+ = max(s, 0), s- = max(-s, 0)) within 39 % of it: three
        iterations reach 4e-12 relative for any stretch (tests/test_trawl.py).
        """
        k, a = self.warp_stiffness, self.sag_constant
        inv_k = 1.0 / k
        t = k * xp.fmax(stretch, 0.0) + xp.fmin((a * k) ** (1.0 / 3.0) + 0.0 * stretch, xp.sqrt(a / (xp.fmax(-stretch, 0.0) + 1e-9)))
        for _ in range(self.HALLEY_ITERATIONS):
            f = t * t * (t * inv_k - stretch) - a
            df = t * (3.0 * inv_k * t - 2.0 * stretch)
            t = t - 2.0 * f * df / (2.0 * df * df - f * (6.0 * inv_k * t - 2.0 * stretch))
        return t

    def stretch(self, tension):
        """The stretch d - L (m) at which the warp carries ``tension`` (N > 0): the explicit inverse of ``tension``."""
        return tension / self.warp_stiffness - self.sag_constant / (tension * tension)

    def stiffness(self, tension):
        """dT/ds (N/m) at ``tension`` (N): 1 / (1 / k + 2 a / T^3), at most EA / L."""
        return 1.0 / (1.0 / self.warp_stiffness + 2.0 * self.sag_constant / tension**3)

    def initial_distance(self, speed: np.ndarray, pull: np.ndarray) -> np.ndarray:
        """L + s(T) at the steady pull T; L without drag (at rest in the water or no trawl out). A drag below the
        warp's pull with the gear under the towing point, T(-L) (5.4 kN for the trawler, below 0.18 m/s), has no
        steady tow on this warp (the sag term would put the gear ahead of the towing point): the gear starts
        under the towing point, d = 0."""
        tension = self.steady_pull(speed, pull)
        towing = tension > 0.0
        return np.fmax(self.warp_length + np.where(towing, self.stretch(np.where(towing, tension, 1.0)), 0.0), 0.0)


@dataclass(frozen=True)
class TowedGear(ElasticWarpTrawl):
    """A gear of mass and added mass on an elastic catenary warp, towed through the water (module docstring)."""

    gear_mass: float = 0.0  # kg, in air
    added_mass: float = 0.0  # kg
    states: ClassVar[tuple[str, ...]] = GEAR_POSITION + GEAR_VELOCITY
    model_name: ClassVar[str] = "towed_gear"
    RK4_DRAG_LIMIT: ClassVar[float] = 2.0

    def __post_init__(self) -> None:
        if not (self.gear_mass > 0 and self.added_mass >= 0 and self.warp_stiffness > 0 and self.sag_constant > 0):
            raise ValueError("towed_gear needs a positive gear mass, warp stiffness and warp weight and a non-negative added mass")
        self._check_exponent()

    @property
    def inertia(self) -> float:
        """m + m_a (kg)."""
        return self.gear_mass + self.added_mass

    def eigenfrequency(self, tension) -> float:
        """Undamped warp-gear eigenfrequency (rad/s) at ``tension`` (N): sqrt(dT/ds / (m + m_a))."""
        return math.sqrt(self.stiffness(tension) / self.inertia)

    def drag_relaxation_rate(self, speed, pull) -> float:
        """The drag's relaxation rate (1/s) of the gear at ``speed`` (m/s) through the water: dD/d|w| / (m + m_a)."""
        return self.speed_exponent * self._drag(speed * speed, pull) / max(speed, SPEED_FLOOR) / self.inertia

    def loads(self, xp, s: dict, env: dict, substep=None) -> TrawlLoads:
        ex, ey, dist, _, cs = self._warp(xp, s)
        tension = self.tension(xp, dist - self.warp_length)
        pull = env["pull"]
        wn, we = s["gear_vx"] - env["current_north"], s["gear_vy"] - env["current_east"]
        speed = xp.sqrt(wn * wn + we * we + SPEED_FLOOR * SPEED_FLOOR)
        drag_per_speed = self._drag_per_speed(speed, pull)  # N s/m: the drag is -drag_per_speed w
        if substep is None:
            inverse_mass = 1.0 / self.inertia
        else:  # the inertia floor of the module docstring: dt lambda <= RK4_DRAG_LIMIT
            floor = substep * (self.speed_exponent / self.RK4_DRAG_LIMIT) * drag_per_speed
            inverse_mass = 1.0 / xp.fmax(self.inertia, floor)
        rates = {"gear_x": s["gear_vx"] + 0.0 * dist, "gear_y": s["gear_vy"] + 0.0 * dist,
                 "gear_vx": (-tension * ex - drag_per_speed * wn) * inverse_mass,
                 "gear_vy": (-tension * ey - drag_per_speed * we) * inverse_mass}
        forces, on_ship = self._on_ship(xp, tension, ex, ey, cs, pull)
        return TrawlLoads(forces, rates, on_ship)

    def initial_gear(self, state: np.ndarray, env: np.ndarray, idx: dict, env_idx: dict) -> None:
        """As Trawl.initial_gear, with the warp at the stretch of the steady tow and the gear moving with the ship."""
        super().initial_gear(state, env, idx, env_idx)
        psi, u, v = state[:, idx["psi"]], state[:, idx["u"]], state[:, idx["v"]]
        state[:, idx["gear_vx"]] = u * np.cos(psi) - v * np.sin(psi)
        state[:, idx["gear_vy"]] = u * np.sin(psi) + v * np.cos(psi)


@dataclass(frozen=True)
class QuasiStaticGear(ElasticWarpTrawl):
    """The towed gear without its inertia: in drag balance with the elastic warp at every instant (module docstring)."""

    states: ClassVar[tuple[str, ...]] = GEAR_POSITION
    model_name: ClassVar[str] = "quasi_static_gear"
    PULL_FLOOR_N: ClassVar[float] = 1e4  # N: the drag coefficient of a gear lighter than this (none out) is this one's

    def loads(self, xp, s: dict, env: dict, substep=None) -> TrawlLoads:
        ex, ey, dist, _, cs = self._warp(xp, s)
        tension = self.tension(xp, dist - self.warp_length)
        # the drag pull (|w| / V_ref)^k balances the tension: the gear moves through the water towards the towing
        # point at the speed whose drag is the tension
        ratio = tension / xp.fmax(env["pull"], self.PULL_FLOOR_N)
        speed = self.reference_speed * (xp.sqrt(ratio) if self.speed_exponent == 2.0 else ratio ** (1.0 / self.speed_exponent))
        rates = {"gear_x": env["current_north"] - speed * ex, "gear_y": env["current_east"] - speed * ey}
        forces, on_ship = self._on_ship(xp, tension, ex, ey, cs, env["pull"])
        return TrawlLoads(forces, rates, on_ship)


@dataclass(frozen=True)
class TautTrawl(Trawl):
    """Massless gear on an always taut, inextensible warp, a tractrix relative to the water (module docstring)."""

    states: ClassVar[tuple[str, ...]] = GEAR_POSITION
    fixed_distance: ClassVar[bool] = True

    def loads(self, xp, s: dict, env: dict, substep=None) -> TrawlLoads:
        ex, ey, dist, (vn, ve), cs = self._warp(xp, s)
        # the towing point's velocity through the water along the warp; the gear moves with it, through the water
        along = (vn - env["current_north"]) * ex + (ve - env["current_east"]) * ey
        rates = {"gear_x": env["current_north"] + along * ex, "gear_y": env["current_east"] + along * ey}
        forces, on_ship = self._on_ship(xp, self._drag(along * along, env["pull"]), ex, ey, cs, env["pull"])
        return TrawlLoads(forces, rates, on_ship)


@dataclass(frozen=True)
class ConstantPullTrawl(Trawl):
    """The paper's pull: constant, along -x body, whatever the ship does; no gear states."""

    def loads(self, xp, s: dict, env: dict, substep=None) -> TrawlLoads:
        zero = 0.0 * s["u"]
        return TrawlLoads((-env["pull"] + zero, zero, zero), {}, env["pull"] + zero)

    def steady_pull(self, speed, pull):
        return pull + 0.0 * speed


TRAWLS.register("towed_gear")(TowedGear)
TRAWLS.register("quasi_static_gear")(QuasiStaticGear)
TRAWLS.register("taut")(TautTrawl)
TRAWLS.register("constant_pull")(ConstantPullTrawl)


def build_trawl(cfg, lpp: float) -> Trawl:
    """The trawl model of a vessel's trawl section (``cfg``, ship.config.TrawlConfig) for a ship of length ``lpp`` (m)."""
    from .configbase import ConfigError
    from .units import knots_to_ms

    problems = cfg.problems()
    if problems:
        raise ConfigError(f"trawl model '{cfg.model}': " + "; ".join(problems))
    common = dict(x_tow=cfg.tow_point_x_lpp * lpp, warp_length=cfg.warp_length_m,
                  reference_speed=knots_to_ms(cfg.reference_speed_kn), speed_exponent=cfg.pull_speed_exponent)
    cls = TRAWLS.get(cfg.model)
    if not issubclass(cls, ElasticWarpTrawl):
        return cls(**common)
    weight = cfg.warp_weight_in_water_N_m
    common.update(warp_stiffness=cfg.warp_axial_stiffness_MN * 1e6 / cfg.warp_length_m,
                  sag_constant=weight * weight * cfg.warp_length_m**3 / 24.0)
    if issubclass(cls, TowedGear):
        common.update(gear_mass=cfg.gear_mass_t * 1e3, added_mass=cfg.gear_added_mass_t * 1e3)
    return cls(**common)
