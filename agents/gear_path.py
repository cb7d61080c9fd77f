"""The path a ship sails so that its gear keeps the track, turns included: the skipper's rule, shared by the autopilot
and the MPC.

A trawl gear towed through the water on a taut warp moves along the warp (ship/trawl.py): in the water's frame it is
the tractrix of the towing point, which is always the warp's length d ahead of it along the gear's own velocity
through the water. So the towing point that makes the gear sail a wanted ground path g(sigma) (sigma its arc length,
unit tangent t) at the trawling speed V through the water in a current c is

    tow(sigma) = g(sigma) + d w / V,   w = s t - c,   s = c.t + sqrt(V^2 - (c.n)^2)      (|w| = V)

with w the gear's water velocity and s its ground speed (envs.schedule's pace), and midships is the towing point's
lever |x_tow| further along the ship's heading (the towing point's own water velocity). On a straight leg this is the
line offset up-current by d c_n / V (the gear trawls that far down-current of the ship); round a corner the gear's
path is an arc tangent to both legs (``turn_radius_over_distance`` x d, at most what the corner's legs leave room for,
envs.turns.corner_radii), and the ship's path (``ship_route``) then runs on past the corner by about d - R tan(theta/2),
turns hard into a circle of radius sqrt(R^2 + d^2) about the arc's centre, and straightens onto the next leg offset as
before: sailing past the mark and coming round, as a skipper leads a trawl round a turn. Turning at the waypoint
instead drags the gear across the corner: 150 m and the corridor edge for every controller in the default suite's
60 deg turns (README, issue 18).

The radius. The gear's arc of radius R is sailed by the towing point on sqrt(R^2 + d^2), so the gear goes at
R / sqrt(R^2 + d^2) of the towing point's speed, and it lies up to R (1 - sqrt(1 - tan^2(theta/2))) off its first leg
where the env changes its leg (the perpendicular through the waypoint): a tight arc keeps the gear near the legs but
slows it, a wide one keeps it at speed but swings it out. The default R = d keeps the gear at 0.71 of the ship's
speed (the shaft's margin makes up some of it) and within 0.18 d (about 100 m of a 157 m corridor) round a 60 deg
corner.

What the path's geometry leaves out (the plant's gear has mass and drag, its warp sags; the current estimate lags) is
measured and fed back as in a steady tow: the steering error is e_P + delta + k e_g, with

* e_P the ship's distance (m, + to starboard) from its path (``GuideState.path_error``);
* delta a slow estimate of e_g + tau de_g/dt - e_P (low-passed over ``offset_time_constant_s``): for a gear on its
  tractrix e_g + tau de_g/dt is where it is heading (tau = d / V), so delta is how far the ship must sit off its
  modelled path for its gear to head onto the track. It is held while the gear is on or within d after an arc (the
  legs of ship and gear differ there) of a corner that swings the gear more than the trawl positioning resolves
  (``hold_swing_m``: a 60 deg turn holds, the 5 deg chord corners of a long arc do not, so round the haul turn's half
  circle delta goes on learning), and starts bumpless: the first error steered by is the gear's own cross-track;
* k (``gain``) the gear's own error e_g, which answers before the slow delta has caught up.

The current is measured as a bridge measures it, ground velocity (GNSS) minus water velocity (the two-axis log) in
earth axes, low-passed over ``current_time_constant_s``; d is the trawl positioning's towing point-gear distance,
low-passed likewise. Positions: the ship's leg and along-track position (``LegTracker``: the leg changes when the
distance to the next waypoint jumps up; the along-track position from it within the observation's saturation, dead
reckoned from the ground velocity before), its cross-track and heading from the observation, so earth (north, east)
coordinates follow; the gear's from the trawl positioning (``gear_aft``, ``gear_starboard`` from the towing point).
Units SI: m, s, rad (clockwise from north), m/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from envs.config import NonNegative, Positive
from envs.track import Track
from envs.turns import corner_radii
from ship.configbase import Frozen

LEG_JUMP_M = 50.0  # m: a rise of the waypoint distance by more than this is a new leg
SAMPLE_M = 5.0  # m between the gear path's samples on its straight parts
ARC_STEP_RAD = math.radians(1.0)  # the gear path's samples on an arc
SEARCH_BACK, SEARCH_AHEAD = 10, 30  # samples a ship's projection may move per call (it moves a few)
AT_WINDOW = 64  # samples searched ahead of a ship's projection for a point on its path (PathBatch.at)
REBUILD_CURRENT_MS, REBUILD_DISTANCE_M = 0.01, 2.0  # a path is rebuilt when its current or distance moved this much
ROUTE_DISTANCE_M = 10.0  # gear routes are kept per this step of the towing point-gear distance


class GearLineSpec(Frozen):
    """The gear's path and the feedback round it (module docstring): delta's low-pass time constant (s), the gear
    cross-track rate's filter time constant (s), the gain k of the gear's own error, the gear's arc radius at a
    corner over the towing point-gear distance, the current and distance filters' time constant (s), how often the
    path is rebuilt from the filtered current and distance (s), how far ahead on its path the autopilot takes
    the course it steers about (m) and the width (m) over which the ship's path is rounded (``smoothed``)."""

    offset_time_constant_s: Positive = 300.0
    rate_time_constant_s: Positive = 30.0
    gain: NonNegative = 2.0
    turn_radius_over_distance: Positive = 1.0
    current_time_constant_s: Positive = 60.0
    rebuild_s: Positive = 10.0
    preview_m: NonNegative = 100.0
    smooth_m: NonNegative = 60.0
    # a corner holds delta only where its arc swings the gear more than this off its first leg (gear_route): the
    # trawl positioning's accuracy (5 m, mpc ObserverSpec.measured_gear_m). A 60 deg corner with R = d swings it 0.18 d
    # (90 m) and holds; the 5 deg corners of a polygon arc (the haul turn's 36 segments) swing it 0.5 m and do not, so
    # round a long arc delta goes on learning what the path leaves out, as on a straight leg
    hold_swing_m: NonNegative = 5.0


@dataclass(frozen=True)
class Polyline:
    """A sampled path: ``points`` (K, 2) (north, east) m, ``s`` (K,) cumulative length m, ``course`` (K,) rad of the
    segment from each sample to the next (the last repeats), ``hold`` (K,) bool: the feedback's delta is held there."""

    points: np.ndarray
    s: np.ndarray
    course: np.ndarray
    hold: np.ndarray

    @classmethod
    def through(cls, points: np.ndarray, hold: np.ndarray) -> "Polyline":
        points = np.asarray(points, dtype=float)
        step = np.diff(points, axis=0)
        length = np.hypot(step[:, 0], step[:, 1])
        keep = np.concatenate([[True], length > 1e-9])  # repeated points (a kink's two ends) carry no course
        points, hold = points[keep], np.asarray(hold)[keep]
        step = np.diff(points, axis=0)
        course = np.arctan2(step[:, 1], step[:, 0])
        s = np.concatenate([[0.0], np.cumsum(np.hypot(step[:, 0], step[:, 1]))])
        return cls(points, s, np.concatenate([course, course[-1:]]), hold)

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(north, east, course) at arc lengths ``s`` (m; clamped to the path), interpolated along its segments."""
        s = np.minimum(np.maximum(np.asarray(s, dtype=float), self.s[0]), self.s[-1])
        k = np.minimum(np.maximum(np.searchsorted(self.s, s, side="right") - 1, 0), len(self.s) - 2)
        f = (s - self.s[k]) / np.maximum(self.s[k + 1] - self.s[k], 1e-12)
        a, b = self.points[k], self.points[k + 1]
        return a[..., 0] + f * (b[..., 0] - a[..., 0]), a[..., 1] + f * (b[..., 1] - a[..., 1]), self.course[k]


def corner_swing(radius_m: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """How far (m) a gear on an arc of ``radius_m`` round a corner turning ``theta`` (rad) lies off its first leg where
    the env changes its leg: R (1 - sqrt(1 - tan^2(theta / 2))) (module docstring), R where tan(theta / 2) >= 1."""
    t2 = np.tan(0.5 * np.abs(theta)) ** 2
    return radius_m * (1.0 - np.sqrt(np.clip(1.0 - t2, 0.0, 1.0)))


def gear_route(points: np.ndarray, radius_m: float, extend_m: float, hold_after_m: float,
               hold_swing_m: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The gear's wanted path along the track ``points`` ((K, 2) north, east, m): the legs, each corner rounded by an arc
    of ``radius_m`` tangent to both legs (at most the radius the corner's legs leave room for), the first and last legs
    extended by ``extend_m`` (the ship sails ahead of its gear). Returns samples (M, 2), their tangent course (M,, rad)
    and whether the feedback's delta is held at each (M,, bool): on an arc or within ``hold_after_m`` after one, for
    the corners whose arc swings the gear more than ``hold_swing_m`` off its first leg (``corner_swing``)."""
    points = np.asarray(points, dtype=float)
    delta = np.diff(points, axis=0)
    course = np.arctan2(delta[:, 1], delta[:, 0])
    tangent = np.stack([np.cos(course), np.sin(course)], axis=1)
    theta, _, room_radius = corner_radii(points)
    turn = np.angle(np.exp(1j * np.diff(course))) if len(course) > 1 else np.zeros(0)
    radius = np.minimum(radius_m, room_radius)
    cut = np.where(np.isfinite(room_radius), radius * np.tan(0.5 * theta), 0.0)  # tangent length of each corner
    holds_corner = corner_swing(radius, theta) > hold_swing_m
    out, courses, on_arc = [], [], []

    def straight(a: np.ndarray, b: np.ndarray, chi: float) -> None:
        n = max(int(math.ceil(np.hypot(*(b - a)) / SAMPLE_M)), 1)
        f = np.arange(n)[:, None] / n
        out.append(a + f * (b - a))
        courses.append(np.full(n, chi))
        on_arc.append(np.zeros(n, dtype=bool))

    start = points[0] - extend_m * tangent[0]
    for leg in range(len(course)):
        end = points[leg + 1] - (cut[leg] if leg < len(cut) else 0.0) * tangent[leg]
        if leg == len(course) - 1:
            end = points[-1] + extend_m * tangent[-1]
        straight(start, end, course[leg])
        if leg < len(cut) and cut[leg] > 0.0:
            side = math.copysign(1.0, turn[leg])  # + turning to starboard
            normal = np.array([-tangent[leg][1], tangent[leg][0]]) * side  # towards the arc's centre
            centre = end + radius[leg] * normal
            n = max(int(math.ceil(abs(turn[leg]) / ARC_STEP_RAD)), 1)
            phi = np.arange(n) / n * turn[leg]  # the course turned so far
            chi = course[leg] + phi
            # the point on the circle where the course is chi: centre - R (normal rotated by phi)
            radial = np.stack([-np.sin(chi), np.cos(chi)], axis=1) * side
            out.append(centre - radius[leg] * radial)
            courses.append(chi)
            on_arc.append(np.full(n, bool(holds_corner[leg])))
            start = points[leg + 1] + cut[leg] * tangent[leg + 1]
        else:
            start = end
    out.append(start[None, :])
    courses.append(np.array([course[-1]]))
    on_arc.append(np.zeros(1, dtype=bool))
    samples, chi, arc = np.concatenate(out), np.concatenate(courses), np.concatenate(on_arc)
    # hold from a holding arc's first sample to hold_after_m past its last
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(samples, axis=0).T))])
    hold = arc.copy()
    for end in np.flatnonzero(arc[:-1] & ~arc[1:]):
        hold |= (along > along[end]) & (along <= along[end] + hold_after_m)
    return samples, chi, hold


def ship_route(gear: np.ndarray, course: np.ndarray, distance_m: float, lever_m: float,
               current: tuple[float, float], speed: float) -> np.ndarray:
    """Midships positions (M, 2) (north, east, m) that make a gear on a taut warp of ``distance_m`` (towing point to
    gear) sail the samples ``gear`` with tangent ``course`` at ``speed`` through the water in ``current`` (north,
    east, m/s): the towing point d w / V ahead of the gear (module docstring), midships ``lever_m`` further along the
    towing point's water velocity."""
    t = np.stack([np.cos(course), np.sin(course)], axis=1)
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    c = np.asarray(current, dtype=float)
    c_t, c_n = t @ c, n @ c
    s = c_t + np.sqrt(np.maximum(speed**2 - c_n**2, (0.1 * speed) ** 2))
    w = s[:, None] * t - c
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    tow = gear + distance_m * w
    # the towing point's ground velocity: d tow / d sigma times the gear's ground speed s (sigma the gear's arc length)
    dsigma = np.hypot(*np.gradient(gear, axis=0).T)
    dtow = np.gradient(tow, axis=0) / np.maximum(dsigma, 1e-9)[:, None]
    water = dtow * s[:, None] - c
    heading = water / np.maximum(np.linalg.norm(water, axis=1, keepdims=True), 1e-9)
    return tow + lever_m * heading


def smoothed(points: np.ndarray, hold: np.ndarray, width_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The path through ``points`` resampled every SAMPLE_M m of its length and low-passed along it by a Gaussian of
    standard deviation ``width_m`` (m; 0: as is), with its ``hold`` flags carried over. Where the gear's curvature
    jumps (an arc's ends) the ship's path has a kink of atan(d / R) (61 deg for R = 0.55 d): no ship turns on the spot,
    and one that lags a kink drags its gear off; rounded over a width w the ship sits about w / 3 off the kink, which
    the tractrix passes to the gear reduced by about w / d."""
    step = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(step)])
    grid = np.arange(0.0, s[-1], SAMPLE_M)
    pts = np.stack([np.interp(grid, s, points[:, 0]), np.interp(grid, s, points[:, 1])], axis=1)
    flags = hold[np.clip(np.searchsorted(s, grid, side="right") - 1, 0, len(s) - 1)]
    if width_m <= 0.0:
        return pts, flags
    half = int(math.ceil(3.0 * width_m / SAMPLE_M))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) * SAMPLE_M / width_m) ** 2)
    kernel /= kernel.sum()
    padded = np.concatenate([np.repeat(pts[:1], half, axis=0), pts, np.repeat(pts[-1:], half, axis=0)])
    # the ends extend straight (the route's first and last legs), so edge padding keeps them on their lines
    first, last = pts[1] - pts[0], pts[-1] - pts[-2]
    padded[:half] = pts[0] - first * np.arange(half, 0, -1)[:, None]
    padded[-half:] = pts[-1] + last * np.arange(1, half + 1)[:, None]
    out = np.stack([np.convolve(padded[:, 0], kernel, "valid"), np.convolve(padded[:, 1], kernel, "valid")], axis=1)
    return out, flags


class LegTracker:
    """Each ship's active leg and along-track position on it, followed from the observation as the env moves them (it
    moves a ship on past the perpendicular at its leg's end: the distance to the next waypoint jumps up).

    The along-track position is exact within the observation's waypoint-distance saturation (the leg's length minus
    that distance) and dead reckoned from the ground velocity along the track elsewhere. It starts from the gear's:
    the episode's schedule starts at 0, so the first observed along-track error is the gear's along-track position,
    and midships is (gear_aft + lever) cos(psi~) + gear_starboard sin(psi~) further on (psi~ the heading error; without
    a towed gear, ``lever_m`` None, it starts at 0). A new leg takes the position over through earth axes."""

    def __init__(self, track: Track, dt: float, waypoint_scale_m: float, lever_m: Optional[float] = None) -> None:
        self.track, self.dt, self.waypoint_scale, self.lever = track, dt, waypoint_scale_m, lever_m
        self.reset(0)

    def reset(self, n: int) -> None:
        self.leg = np.zeros(n, dtype=int)
        self.along = np.zeros(n)
        self._to_go = np.full(n, np.nan)
        self._sog = np.full(n, np.nan)
        self._e = np.zeros(n)
        self.changed = np.zeros(n, dtype=bool)  # the last update moved the ship onto a new leg

    def reset_ships(self, ships: np.ndarray) -> None:
        """New episodes for the ``ships`` (bool (n,)) alone: their rows as after ``reset``."""
        self.leg[ships], self.along[ships], self._e[ships], self.changed[ships] = 0, 0.0, 0.0, False
        self._to_go[ships], self._sog[ships] = np.nan, np.nan

    def update(self, decoded: Mapping[str, np.ndarray]) -> None:
        """Advance legs and along-track positions by one control interval (call once per ``act``)."""
        to_go, sog = decoded["waypoint_distance"], decoded["sog_along_track"]
        e = np.asarray(decoded["cross_track"], dtype=float)
        col = self.track.column
        started = np.isfinite(self._sog)
        along = self.along + 0.5 * (sog + np.where(started, self._sog, sog)) * self.dt
        self.changed = (np.isfinite(self._to_go) & (to_go > self._to_go + LEG_JUMP_M)
                        & (self.leg < self.track.n_segments - 1))
        if self.changed.any():  # the reckoned position on the old leg (last cross-track), in the new leg's frame
            nxt = np.minimum(self.leg + 1, self.track.n_segments - 1)
            moved, _ = to_frame(*to_earth(along, self._e, legs_of(self.track, self.leg)), legs_of(self.track, nxt))
            along = np.where(self.changed, moved, along)
            self.leg = np.where(self.changed, nxt, self.leg)
        self._to_go = np.asarray(to_go, dtype=float).copy()
        self._e = e.copy()
        if not started.all():
            first = np.zeros_like(along)
            if self.lever is not None and "gear_aft" in decoded:
                he = decoded["heading_error"]
                first = (decoded["along_track"] + (decoded["gear_aft"] + self.lever) * np.cos(he)
                         + decoded["gear_starboard"] * np.sin(he))
            along = np.where(started, along, first)
        # the distance is exact inside its saturation; past the last waypoint it stays 0 (reckoning takes over)
        past_end = (self.leg == self.track.n_segments - 1) & (to_go <= 1e-9) & (along > col["length"][self.leg])
        inside = (to_go < 0.999 * self.waypoint_scale) & ~past_end
        self.along = np.where(inside, col["length"][self.leg] - to_go, along)
        self._sog = np.asarray(sog, dtype=float).copy()

    def leg_pose(self, i: int) -> tuple[float, float, float]:
        """Ship i's active leg: its start (north, east, m) and course (rad)."""
        return tuple(float(v) for v in legs_of(self.track, self.leg[i]))


def to_frame(north, east, leg):
    """Earth (north, east) positions in a leg's track frame (x along from its start, y to starboard), m. ``leg``: its
    start (north, east, m) and course (rad), numbers or arrays (one leg per position)."""
    c, s = np.cos(leg[2]), np.sin(leg[2])
    dn, de = np.asarray(north) - leg[0], np.asarray(east) - leg[1]
    return dn * c + de * s, de * c - dn * s


def to_earth(x, y, leg):
    """Track-frame positions (x along the leg from its start, y to starboard, m) as earth (north, east), m; ``leg`` as
    in ``to_frame``."""
    c, s = np.cos(leg[2]), np.sin(leg[2])
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    return leg[0] + x * c - y * s, leg[1] + x * s + y * c


def legs_of(track: Track, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The legs ``k`` of a track: starts (north, east, m) and courses (rad), arrays as ``k``."""
    col = track.column
    return col["start_n"][k], col["start_e"][k], col["course"][k]


@dataclass
class GuideState:
    """One call's result for every ship (arrays (n,)): ``steering_error`` e_P + delta + k e_g (m), ``path_error`` e_P
    (m), ``shift`` delta + k e_g (m), ``path_s`` the projection's arc length (m), ``course`` the path's course there
    (rad), ``preview_course`` the course from there to the point ``preview_m`` ahead (rad), earth ``north``, ``east``
    (m) and ``heading`` (rad) of midships, ``gear_leg`` the gear's active leg, ``gear_error`` the gear's distance from
    its wanted path (m, + to starboard of it)."""

    steering_error: np.ndarray
    path_error: np.ndarray
    shift: np.ndarray
    path_s: np.ndarray
    course: np.ndarray
    preview_course: np.ndarray
    north: np.ndarray
    east: np.ndarray
    heading: np.ndarray
    gear_leg: np.ndarray
    gear_error: np.ndarray


def nearest(path: Polyline, north: float, east: float) -> int:
    """The index of the path's sample nearest to (north, east) (the first projection's hint)."""
    return int(np.argmin(np.hypot(path.points[:, 0] - north, path.points[:, 1] - east)))


class PathBatch:
    """One Polyline per ship held as padded arrays, so that every ship's projection and lookup is one numpy call:
    ``project`` gives each ship the nearest point of its path among the segments [hint - SEARCH_BACK, hint +
    SEARCH_AHEAD), ``at`` what ``Polyline.at`` gives for its path."""

    def __init__(self, n: int) -> None:
        self.n, self.size = n, np.zeros(n, dtype=int)
        self.points, self.s = np.zeros((n, 2, 2)), np.zeros((n, 2))
        self.course, self.hold = np.zeros((n, 2)), np.zeros((n, 2), dtype=bool)
        self._rows = np.arange(n)

    def set(self, i: int, path: Polyline) -> None:
        """Make row i ``path`` (the arrays grow to the longest path; shorter rows repeat their last sample)."""
        k = len(path.s)
        if k > self.s.shape[1]:
            grow = k - self.s.shape[1]
            self.points = np.concatenate([self.points, np.repeat(self.points[:, -1:], grow, axis=1)], axis=1)
            for name in ("s", "course", "hold"):
                a = getattr(self, name)
                setattr(self, name, np.concatenate([a, np.repeat(a[:, -1:], grow, axis=1)], axis=1))
        self.points[i, :k], self.points[i, k:] = path.points, path.points[-1]
        for name in ("s", "course", "hold"):
            row = getattr(self, name)[i]
            row[:k], row[k:] = getattr(path, name), getattr(path, name)[-1]
        self.size[i] = k

    def project(self, north: np.ndarray, east: np.ndarray, hint: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per ship: the segment index, the arc length (m) and the signed distance (m, + to starboard) of the point
        of its path nearest to (north, east) among the segments near ``hint`` (arrays (n,))."""
        lo = np.maximum(hint - SEARCH_BACK, 0)
        hi = np.minimum(hint + SEARCH_AHEAD, self.size - 1)
        j = np.minimum(lo[:, None] + np.arange(SEARCH_BACK + SEARCH_AHEAD), self.s.shape[1] - 2)
        r = self._rows[:, None]
        a, b = self.points[r, j], self.points[r, j + 1]
        an, ae = a[..., 0], a[..., 1]
        dn, de = b[..., 0] - an, b[..., 1] - ae
        length2 = np.maximum(dn * dn + de * de, 1e-12)
        rn, re = north[:, None] - an, east[:, None] - ae
        t = np.clip((rn * dn + re * de) / length2, 0.0, 1.0)
        fn, fe = rn - t * dn, re - t * de
        d2 = np.where(j < hi[:, None], fn * fn + fe * fe, np.inf)
        w = np.argmin(d2, axis=1)
        k, rows = lo + w, self._rows
        chi = self.course[rows, k]
        along = self.s[rows, k] + t[rows, w] * np.sqrt(length2[rows, w])
        return k, along, re[rows, w] * np.cos(chi) - rn[rows, w] * np.sin(chi)

    def at(self, s: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per ship (row of ``s``, (n, m) m, clamped to its path, each at or past the row's sample ``start`` (n,)):
        (north, east, course), as Polyline.at. The sample before each s is searched for in the AT_WINDOW samples from
        ``start`` (a preview of 100 m is about 20), in the whole row where it lies further on."""
        rows, last = self._rows[:, None], self.size - 1
        s = np.minimum(np.maximum(s, self.s[:, :1]), self.s[self._rows, last][:, None])
        window = self.s[rows, np.minimum(start[:, None] + np.arange(AT_WINDOW), self.s.shape[1] - 1)]
        k = start[:, None] + np.sum(window[:, None, :] <= s[..., None], axis=2) - 1  # searchsorted(side="right") - 1
        for i in np.flatnonzero(np.any(k == start[:, None] + AT_WINDOW - 1, axis=1)):
            k[i] = np.searchsorted(self.s[i, :self.size[i]], s[i], side="right") - 1
        k = np.minimum(np.maximum(k, 0), (last - 1)[:, None])
        f = (s - self.s[rows, k]) / np.maximum(self.s[rows, k + 1] - self.s[rows, k], 1e-12)
        a, b = self.points[rows, k], self.points[rows, k + 1]
        return a[..., 0] + f * (b[..., 0] - a[..., 0]), a[..., 1] + f * (b[..., 1] - a[..., 1]), self.course[rows, k]


class GearGuide:
    """Per-ship state of the gear's path and its feedback, batched over ships (module docstring)."""

    def __init__(self, spec: GearLineSpec, track: Track, dt: float, speed: float, lever_m: float,
                 waypoint_scale_m: float) -> None:
        """``track``: the env's track; ``dt``: the control interval (s); ``speed``: the trawling speed through the water
        (m/s); ``lever_m``: the towing point's distance aft of midships (m); ``waypoint_scale_m``: the observation's
        waypoint-distance saturation (m)."""
        self.spec, self.track, self.dt, self.speed, self.lever = spec, track, dt, speed, lever_m
        self.legs = LegTracker(track, dt, waypoint_scale_m, lever_m)
        self._routes: dict = {}
        self.reset(0)

    def reset(self, n: int) -> None:
        """A new episode for ``n`` ships: the state of a fresh guide (engaging on the next call)."""
        self.n = n
        self.legs.reset(n)
        self.delta = np.zeros(n)
        self.rate = np.zeros(n)
        self.last = np.zeros(n)
        self.current = np.zeros((n, 2))
        self.distance = np.zeros(n)
        self.gear_leg = np.zeros(n, dtype=int)
        self._paths: list[Optional[Polyline]] = [None] * n
        self._gear_paths: list[Optional[Polyline]] = [None] * n
        self._ship_batch, self._gear_batch = PathBatch(n), PathBatch(n)
        self._unbuilt = np.ones(n, dtype=bool)
        self.hint = np.zeros(n, dtype=int)
        self.gear_hint = np.zeros(n, dtype=int)
        self.age = np.zeros(n)
        self.built = np.zeros((n, 3))  # the current (north, east) and distance each ship's path was built for
        self.engaging = np.ones(n, dtype=bool)
        self.last_state: Optional[GuideState] = None

    def reset_ships(self, ships: np.ndarray) -> None:
        """New episodes for the ``ships`` (bool (n,)) alone: their rows as after ``reset`` (the path rebuilt and
        the feedback engaged afresh at their next update)."""
        self.legs.reset_ships(ships)
        for a in (self.delta, self.rate, self.last, self.current, self.distance, self.age, self.built):
            a[ships] = 0.0
        self.gear_leg[ships], self.hint[ships], self.gear_hint[ships] = 0, 0, 0
        for i in np.flatnonzero(ships):
            self._paths[i] = self._gear_paths[i] = None
        self._unbuilt[ships], self.engaging[ships] = True, True

    @property
    def paths(self) -> tuple[Optional[Polyline], ...]:
        """Each ship's path (midships; None before its first update)."""
        return tuple(self._paths)

    @property
    def gear_paths(self) -> tuple[Optional[Polyline], ...]:
        """Each ship's gear's wanted path (None before its first update)."""
        return tuple(self._gear_paths)

    def set_paths(self, i: int, ship: Polyline, gear: Polyline) -> None:
        """Make ship i follow ``ship`` with its gear on ``gear`` (until its next rebuild)."""
        self._paths[i], self._gear_paths[i] = ship, gear
        self._ship_batch.set(i, ship)
        self._gear_batch.set(i, gear)
        self._unbuilt[i] = False

    def path(self, current: tuple[float, float], distance_m: float, speed: float) -> tuple[Polyline, Polyline]:
        """The ship's path (midships) and its gear's for a towing point-gear distance ``distance_m`` (m), a current
        (north, east, m/s) and the gear's speed through the water ``speed`` (m/s). The guide builds it at the trawling
        speed, the speed the task asks for: built at the measured trawl speed (a slow gear trails further down-current)
        the path moved the ship further across the current as the gear slowed, which slowed it more (BF 7 port beam
        turn: 24 -> 73 m RMS)."""
        key = round(distance_m / ROUTE_DISTANCE_M)
        if key not in self._routes:  # the gear's route for this distance (the track's, the same for every ship)
            d = key * ROUTE_DISTANCE_M
            self._routes[key] = gear_route(self.track.points, self.spec.turn_radius_over_distance * d,
                                           2.0 * (d + self.lever) + 500.0, d, self.spec.hold_swing_m)
        gear, course, hold = self._routes[key]
        ship = smoothed(ship_route(gear, course, distance_m, self.lever, current, speed), hold, self.spec.smooth_m)
        return Polyline.through(*ship), Polyline.through(gear, hold)

    def update(self, m: Mapping[str, np.ndarray]) -> GuideState:
        """The guide's state after one control interval, from the decoded observation ``m`` (call once per ``act``)."""
        s, dt, n = self.spec, self.dt, self.n
        self.legs.update(m)
        leg = legs_of(self.track, self.legs.leg)
        chi = leg[2]
        cc, cs = np.cos(chi), np.sin(chi)
        north, east = to_earth(self.legs.along, m["cross_track"], leg)
        psi = chi + np.asarray(m["heading_error"], float)
        hc, hs = np.cos(psi), np.sin(psi)
        # the current: ground velocity (GNSS, track axes) minus water velocity (log, body axes), earth axes
        sa, sc = m["sog_along_track"], m["sog_cross_track"]
        uw, vw = m["speed_through_water"], m["transverse_log"]
        measured = np.stack([sa * cc - sc * cs - (uw * hc - vw * hs), sa * cs + sc * cc - (uw * hs + vw * hc)], axis=1)
        distance = np.hypot(m["gear_aft"], m["gear_starboard"])
        first = self.engaging
        k = min(dt / s.current_time_constant_s, 1.0)
        self.current = np.where(first[:, None], measured, self.current + k * (measured - self.current))
        self.distance = np.where(first, distance, self.distance + k * (distance - self.distance))
        # the gear's earth position and its leg (the env's rule: on past the perpendicular at the leg's end)
        tow_n, tow_e = north - self.lever * hc, east - self.lever * hs
        gear_n = tow_n - m["gear_aft"] * hc - m["gear_starboard"] * hs
        gear_e = tow_e - m["gear_aft"] * hs + m["gear_starboard"] * hc
        self.gear_leg = self.track.advance(self.gear_leg, gear_n, gear_e)
        self.age += dt
        due = self.age >= s.rebuild_s
        stale = due & ((np.hypot(*(self.current - self.built[:, :2]).T) > REBUILD_CURRENT_MS)
                       | (np.abs(self.distance - self.built[:, 2]) > REBUILD_DISTANCE_M))
        self.age[due] = 0.0
        for i in np.flatnonzero(stale | self._unbuilt):
            ship, gear = self.path(tuple(self.current[i]), float(self.distance[i]), self.speed)
            self.set_paths(int(i), ship, gear)
            self.built[i] = (*self.current[i], self.distance[i])
            self.age[i] = 0.0
            self.hint[i] = nearest(ship, north[i], east[i])
            self.gear_hint[i] = nearest(gear, gear_n[i], gear_e[i])
        self.hint, path_s, path_error = self._ship_batch.project(north, east, self.hint)
        course = self._ship_batch.course[np.arange(n), self.hint]
        if s.preview_m > 0:
            pn, pe, _ = self._ship_batch.at(np.stack([path_s, path_s + s.preview_m], axis=1), self.hint)
            preview_course = np.arctan2(pe[:, 1] - pe[:, 0], pn[:, 1] - pn[:, 0])
        else:
            preview_course = course
        self.gear_hint, _, e_gear = self._gear_batch.project(gear_n, gear_e, self.gear_hint)
        rows = np.arange(n)
        hold = self._ship_batch.hold[rows, self.hint] | self._gear_batch.hold[rows, self.gear_hint]
        # the feedback (module docstring): delta from where the gear is heading, held round the turns. The gear's error
        # is its distance from its own wanted path (on a straight leg the env's gear cross-track; on an arc the arc's)
        rate = (e_gear - self.last) / dt
        self.rate = np.where(first, 0.0, self.rate + min(dt / s.rate_time_constant_s, 1.0) * (rate - self.rate))
        self.last = e_gear.copy()
        tau = self.distance / self.speed
        measured_delta = e_gear + tau * self.rate - path_error
        gain = min(dt / s.offset_time_constant_s, 1.0)
        self.delta = np.where(hold, self.delta, self.delta + gain * (measured_delta - self.delta))
        self.delta = np.where(first, e_gear - path_error - s.gain * e_gear, self.delta)
        self.engaging = np.zeros(n, dtype=bool)
        shift = self.delta + s.gain * e_gear
        self.last_state = GuideState(path_error + shift, path_error, shift, path_s, course, preview_course, north, east,
                                     psi, self.gear_leg.copy(), e_gear)
        return self.last_state


__all__ = ["GearGuide", "GearLineSpec", "GuideState", "LegTracker", "PathBatch", "Polyline", "gear_route", "legs_of", "ship_route",
           "to_earth", "to_frame"]
