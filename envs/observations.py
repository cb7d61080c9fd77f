"""Observations: what a bridge knows, normalised float32, defined in ONE table (FIELDS; the project README shows it).

Current and waves are not observed: the ship sees their effect (speed through the water against speed over
ground, drift, heading needed), as a crew does from the two-axis log, the GNSS and the gyro. The gear is
observed as a trawler's bridge sees it (physics.md section 10): its position relative to the ship and to the
track from the trawl positioning system (modelled exact: the acoustic bearing and the warp length out, with
GNSS and heading, place it to a few metres, well inside the gear's own metres-per-minute motion), and its
speed through the water from the flow sensor in the trawl. Each column is
(value - centre) / scale of a physical value (SI), with its centre and scale in FIELDS (numbers, or names of
SCALES that the environment fills in), so that the normal range is about [-1, 1]; it is clipped to
[-clip, clip] (config ``observation.clip``, default 5). ``decode`` inverts the map (exact inside the clip).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Union

import numpy as np

YAW_RATE_SCALE = math.radians(2.0)  # rad/s: about the trawler's rate of turn at 35 deg rudder and 3 kn
TORQUE_BAND = 0.25  # (Q / Q_rated - 1) per unit: -1 at 75 %, 0 at rated, +1 at 125 %
WIND_SCALE = 25.0  # m/s: BF 9 mean wind 24.4 m/s


@dataclass(frozen=True)
class Field:
    name: str
    quantity: str
    unit: str
    normalised: str
    scale: Union[float, str]  # a number (SI) or a SCALES name
    centre: Union[float, str] = 0.0
    mirror: float = 1.0  # the column's sign in the port-starboard mirror image of the ship's situation (MIRROR)


FIELDS: tuple[Field, ...] = (
    Field("cross_track", "the ship's (midships) cross-track error e, > 0 to starboard of its leg", "m",
          "e / corridor half-width (default 2 L = 157 m; +-1 = corridor edge)", "corridor", mirror=-1.0),
    Field("along_track", "the task point's (the gear's, or the ship's with task.reference ship) along-track position s "
          "against the planned schedule s_plan (envs.schedule: the track at the slowest acceptable speed, 0.75 x 3 kn, "
          "over the ground as planned, without the current nobody measures); >= 0: ahead of the plan", "m",
          "(s - s_ref) / along_track_scale_m (default: the track length, so -1 = stopped at the start when time is up)",
          "along_scale"),
    Field("heading_error", "heading minus track course, wrapped", "rad", "/ pi", math.pi, mirror=-1.0),
    Field("speed_through_water", "surge speed through the water u_w (log)", "m/s", "u_w / V_trawl - 1 (V_trawl default 3 kn)",
          "speed", "speed"),
    Field("sog_along_track", "ground velocity along the track (GNSS)", "m/s", "/ V_trawl - 1", "speed", "speed"),
    Field("sog_cross_track", "ground velocity across the track, > 0 to starboard", "m/s", "/ V_trawl", "speed", mirror=-1.0),
    Field("yaw_rate", "rate of turn r", "rad/s", "/ 2 deg/s", YAW_RATE_SCALE, mirror=-1.0),
    Field("rudder", "rudder angle delta", "rad", "/ rudder max (35 deg)", "rudder_max", mirror=-1.0),
    Field("rpm", "propeller rate n", "rev/s", "(n - centre of rpm_range) / half of rpm_range", "n_half", "n_mid"),
    Field("shaft_torque", "shaft torque ratio Q / Q_rated", "-", "(Q / Q_rated - 1) / 0.25 (0 = rated)", TORQUE_BAND, 1.0),
    Field("thruster_azimuth_sin", "sin of the thruster force direction (clockwise from ahead)", "-", "as is", 1.0, mirror=-1.0),
    Field("thruster_azimuth_cos", "cos of the thruster force direction", "-", "as is", 1.0),
    Field("thruster_thrust", "thruster thrust T", "N", "T / T_max (175 kN effective)", "max_thrust"),
    Field("apparent_wind_speed", "anemometer: apparent wind speed (true wind of the interval just ended, gusts included)",
          "m/s", "/ 25 m/s", WIND_SCALE),
    Field("apparent_wind_sin", "sin of the apparent wind direction (coming from, body axes, + from starboard)", "-", "as is", 1.0, mirror=-1.0),
    Field("apparent_wind_cos", "cos of the apparent wind direction (1 = from ahead)", "-", "as is", 1.0),
    Field("waypoint_distance", "the ship's distance along the track to its next waypoint, saturated at waypoint_distance_scale_m", "m",
          "min(d, D) / D, D = waypoint_distance_scale_m (default 500 m): 1 far from the waypoint, 0 at it (and past the last)", "waypoint_scale"),
    Field("next_turn", "course change at the ship's next waypoint, > 0 to starboard (0 at the last)", "rad", "/ pi", math.pi, mirror=-1.0),
    Field("gear_cross_track", "the gear's cross-track error, > 0 to starboard of its leg (trawl positioning)", "m",
          "/ corridor half-width", "corridor", mirror=-1.0),
    Field("gear_aft", "the gear's distance aft of the towing point along the ship's centreline (trawl positioning)", "m",
          "/ warp length out - 1 (0 = one warp length astern)", "warp", "warp"),
    Field("gear_starboard", "the gear's distance to starboard of the ship's centreline line (trawl positioning)", "m",
          "/ warp length out", "warp", mirror=-1.0),
    Field("trawl_speed", "the gear's speed through the water (flow sensor in the trawl)", "m/s", "/ V_trawl - 1",
          "speed", "speed"),
    Field("transverse_log", "sway speed through the water v_w, > 0 to starboard (two-axis log)", "m/s", "/ V_trawl", "speed", mirror=-1.0),
    Field("engine_load", "engine load ratio L = (Q_prop + Q_PTO) / Q_rated, the thruster's shaft generator included", "-",
          "(L - 1) / 0.25 (0 = rated)", TORQUE_BAND, 1.0),
    Field("gear_waypoint_distance", "the gear's distance along its leg to its next waypoint, saturated at "
          "waypoint_distance_scale_m (the plotter: the gear's position against the track's corners)", "m",
          "min(d, D) / D, as waypoint_distance", "waypoint_scale"),
    Field("gear_next_turn", "course change at the gear's next waypoint, > 0 to starboard (0 at the last): the ship "
          "passes a corner a warp length before its gear does", "rad", "/ pi", math.pi, mirror=-1.0),
)
NAMES = tuple(f.name for f in FIELDS)
MIRROR = tuple(f.mirror for f in FIELDS)
"""Each column's sign when the ship's situation is mirrored port to starboard (track, weather, gear and ship): -1 for
the quantities that are > 0 to starboard (cross-track errors, the heading error, the rate of turn, the rudder, sway
and transverse speeds, the starboard components of the thruster's and the wind's directions, the next turn), +1 for
the rest (speeds ahead, rpm, torque, loads, the wind speed, distances). The ship is symmetric to within its
propeller, so a policy that is right on one side is right on the other with these signs (agents.training.symmetric)."""


SCALES = ("speed", "corridor", "along_scale", "waypoint_scale", "rudder_max", "n_mid", "n_half", "max_thrust", "warp", "clip")
"""The physical scales of the normalisation (SI): trawling speed m/s, corridor half-width m, along-track scale m (the
track length by default),
waypoint-distance saturation m, rudder max rad, rpm-range centre and half-width rev/s, thruster T_max N (1 if
none), the trawl's warp length out m (1 if none), clip."""


def _number(value: Union[float, str], c: Mapping):
    return c[value] if isinstance(value, str) else value


def physical(xp, s: dict, sig: dict, frame: dict, gear_frame: dict, gear_body: tuple, along_error, heading_error,
             c: Mapping) -> dict:
    """The physical value (SI) behind every column, from the state ``s`` (STATE names), the instrument ``sig``
    (envs.signals), the ship's and the gear's track frames (envs.track.segment_frame, each on its own leg), the gear's
    position from the towing point in body axes ``gear_body`` (ahead m, starboard m), the task point's along-track
    error against the planned schedule (m), the heading error (rad, wrapped) and the scales ``c`` (SCALES names); in
    xp."""
    cos, sin = xp.cos(heading_error), xp.sin(heading_error)
    u, v, az = s["u"], s["v"], s["azimuth"]
    wind_angle = sig["apparent_wind_angle"]
    return {
        "cross_track": frame["cross_track"],
        "along_track": along_error,
        "heading_error": heading_error,
        "speed_through_water": sig["u_water"],
        "sog_along_track": u * cos - v * sin,
        "sog_cross_track": u * sin + v * cos,
        "yaw_rate": s["r"],
        "rudder": s["delta"],
        "rpm": s["n"],
        "shaft_torque": sig["shaft_torque_ratio"],
        "thruster_azimuth_sin": xp.sin(az),
        "thruster_azimuth_cos": xp.cos(az),
        "thruster_thrust": s["thrust"],
        "apparent_wind_speed": sig["apparent_wind_speed"],
        "apparent_wind_sin": xp.sin(wind_angle),
        "apparent_wind_cos": xp.cos(wind_angle),
        "waypoint_distance": xp.fmin(xp.fmax(frame["to_go"], 0.0), c["waypoint_scale"]),
        "next_turn": frame["next_turn"] + 0.0 * u,
        "gear_cross_track": gear_frame["cross_track"],
        "gear_aft": -gear_body[0],
        "gear_starboard": gear_body[1],
        "trawl_speed": sig["trawl_speed"],
        "transverse_log": sig["v_water"],
        "engine_load": sig["engine_load_ratio"],
        "gear_waypoint_distance": xp.fmin(xp.fmax(gear_frame["to_go"], 0.0), c["waypoint_scale"]),
        "gear_next_turn": gear_frame["next_turn"] + 0.0 * u,
    }


def columns(xp, s: dict, sig: dict, frame: dict, gear_frame: dict, gear_body: tuple, along_error, heading_error,
            c: Mapping) -> list:
    """The observation values in FIELDS order, normalised and clipped to +-clip (arguments as ``physical``); in xp."""
    value = physical(xp, s, sig, frame, gear_frame, gear_body, along_error, heading_error, c)
    out = []
    for f in FIELDS:
        x = (value[f.name] - _number(f.centre, c)) / _number(f.scale, c)
        out.append(xp.fmin(xp.fmax(x, -c["clip"]), c["clip"]))
    return out


def decode(obs: np.ndarray, scales: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The physical values (SI, as ``physical``) of observations ``obs`` (N, len(NAMES)); exact inside the clip."""
    obs = np.asarray(obs, dtype=np.float64)
    if obs.ndim != 2 or obs.shape[1] != len(FIELDS):
        raise ValueError(f"obs must have shape (N, {len(FIELDS)}), got {obs.shape}")
    return {f.name: obs[:, k] * _number(f.scale, scales) + _number(f.centre, scales) for k, f in enumerate(FIELDS)}


def markdown_table() -> str:
    """The observation table as Markdown (the project README carries this text; a test keeps them equal)."""
    lines = ["| # | name | quantity | unit | normalised |", "|---|---|---|---|---|"]
    lines += [f"| {i} | `{f.name}` | {f.quantity} | {f.unit} | {f.normalised} |" for i, f in enumerate(FIELDS)]
    return "\n".join(lines)
