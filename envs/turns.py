"""Which turns a track may ask of a trawler towing its gear: one rule for the haul turn and a waypoint's corner.

The rule (ship/trawl.py; tests/test_trawl.py::test_haul_turn_radius_is_one_the_gear_follows): a gear towed through
the water on L m of warp behind a towing point that sails a steady circle of radius R_t follows on the circle of
radius sqrt(R_t^2 - L^2), at sqrt(1 - (L / R_t)^2) of the ship's speed; for R_t <= L there is no such circle: the
gear spirals into the turn and stops. The towing point, x_tow from midships on the centreline, sails
R_t = sqrt(R^2 + x_tow^2) when midships sails R, so a turn of radius R is refused when sqrt(R^2 + x_tow^2) <= L,
i.e. R <= sqrt(L^2 - x_tow^2) (``least_turn_radius``). The trawler (configs/vessels/trawler.yaml): L = 500 m,
x_tow = -0.5 x 78.6 m, least radius 498.5 m. A sound turn keeps the otter doors above 2.5 kn at a 3 kn trawl:
R >= L / sqrt(1 - (2.5 / 3)^2) = 1.81 L (configs/envs/trackkeeping_haul_turn.yaml).

The radius a track asks for:

* the haul turn: its half circle, radius = spacing_m / 2;
* a waypoint where the course changes by theta: the largest circle tangent to both legs with both tangent points on
  them, R = a / tan(theta / 2), with a the shorter of the lengths the turn may use of its two legs: a whole leg where
  its other end is the track's start or end or a waypoint without a course change, half a leg it shares with another
  turn (``corner_radii``). A 180 deg hairpin of two 90 deg corners 10 m apart asks for 5 m, the same as a haul turn of
  10 m spacing; k chords round a circle of radius R_arc ask for R_arc cos(pi / 2k) at each corner.

Vessels whose trawl does not move its gear (constant_pull) or without a trawl have no such limit.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ship.trawl import Trawl

from .config import ConfigError, HaulTurnTrack, TrackSpec, WaypointTrack

SOUND_RADIUS_OVER_WARP = 1.81  # 1 / sqrt(1 - (2.5 / 3)^2): the doors' 2.5 kn at a 3 kn trawl
STRAIGHT_ON_RAD = 1e-9  # a course change below this (rad) is no turn


def towing_point_radius(turn_radius_m: float, trawl: Trawl) -> float:
    """The radius (m) the towing point sails when midships sails a steady circle of ``turn_radius_m`` (m)."""
    return math.hypot(turn_radius_m, trawl.x_tow)


def least_turn_radius(trawl: Trawl) -> float:
    """The radius (m, midships) at and below which the gear spirals in: sqrt(L^2 - x_tow^2), 0 if the warp is shorter
    than the towing point's lever."""
    return math.sqrt(max(trawl.warp_length**2 - trawl.x_tow**2, 0.0))


def gear_spirals(turn_radius_m: float, trawl: Optional[Trawl]) -> Optional[str]:
    """Why the gear cannot follow a steady turn of ``turn_radius_m`` (m, midships), or None when it can (or the vessel
    tows no gear that moves)."""
    if trawl is None or not trawl.states:
        return None
    radius = towing_point_radius(turn_radius_m, trawl)
    if radius > trawl.warp_length:
        return None
    return (f"turns the towing point on a {radius:.0f} m radius, not more than the {trawl.warp_length:g} m of warp out: "
            f"the gear spirals into the turn and stops")


def corner_radii(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At each inner waypoint of ``points`` ((K, 2), (north, east) m): the course change theta (rad, >= 0), the length
    a (m) the turn may use of its legs and the radius a / tan(theta / 2) (m; inf where the course does not change),
    each (K - 2,), waypoint 1 first."""
    points = np.asarray(points, dtype=float)
    delta = np.diff(points, axis=0)
    length = np.hypot(delta[:, 0], delta[:, 1])
    course = np.arctan2(delta[:, 1], delta[:, 0])
    theta = np.abs(np.angle(np.exp(1j * np.diff(course))))
    turning = np.concatenate([[False], theta > STRAIGHT_ON_RAD, [False]])  # per waypoint, the ends never turn
    share_in = np.where(turning[:-2], 0.5, 1.0)  # leg i-1 into waypoint i: half of it if waypoint i-1 turns too
    share_out = np.where(turning[2:], 0.5, 1.0)  # leg i out of waypoint i: half of it if waypoint i+1 turns too
    room = np.minimum(share_in * length[:-1], share_out * length[1:])
    with np.errstate(divide="ignore"):
        radius = np.where(theta > STRAIGHT_ON_RAD, room / np.tan(0.5 * theta), np.inf)
    return theta, room, radius


def check_turns(spec: TrackSpec, trawl: Optional[Trawl]) -> None:
    """ConfigError naming the key when the track asks for a turn the gear cannot follow (``gear_spirals``): the haul
    turn's half circle, or the first waypoint whose corner leaves too little room."""
    if isinstance(spec, HaulTurnTrack):
        reason = gear_spirals(0.5 * spec.spacing_m, trawl)
        if reason:
            raise ConfigError(f"key 'track.spacing_m': {spec.spacing_m:g} m spacing {reason} (sound: radius >= "
                              f"{SOUND_RADIUS_OVER_WARP:g} x the warp, spacing >= "
                              f"{2 * SOUND_RADIUS_OVER_WARP * trawl.warp_length:.0f} m, for the doors' 2.5 kn at 3 kn)")
    elif isinstance(spec, WaypointTrack) and len(spec.points_m) > 2:
        theta, room, radius = corner_radii(np.array(spec.points_m, dtype=float))
        for k in range(radius.size):
            reason = gear_spirals(float(radius[k]), trawl)
            if reason:
                raise ConfigError(
                    f"key 'track.points_m': the {math.degrees(theta[k]):.0f} deg course change at waypoint {k + 1} "
                    f"leaves room for a turn of at most {radius[k]:.3g} m radius ({room[k]:.3g} m of its legs / "
                    f"tan({math.degrees(theta[k]) / 2:.3g} deg)), which {reason}; the gear follows a turn of more than "
                    f"{least_turn_radius(trawl):.0f} m radius (sound: radius >= {SOUND_RADIUS_OVER_WARP:g} x the warp "
                    f"= {SOUND_RADIUS_OVER_WARP * trawl.warp_length:.0f} m, for the doors' 2.5 kn at 3 kn)")
