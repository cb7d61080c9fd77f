"""Reward terms of track keeping; reward = sum over terms of weight x term (weights: config ``reward.weights``).

What a skipper pays for: the line held at the trawling speed through the water (the net's shape needs
it), the haul finished, the gear handled smoothly. Each term is dimensionless and bounded; ``info["rewards"]``
reports every term already multiplied by its weight, so the terms of a step add up to its reward. The
shaft-overload cost is NOT a reward term: it is ``info["cost"]`` (envs.core), for a constrained learner.

    progress       + ds / (g dt), clipped to [-1, 1]: along-track progress over ground against the schedule's
                   pace g on the ship's leg (envs.schedule: the line held at V_trawl through the water in the
                   episode's current), so 1 per step on schedule in any current and nothing more for running
                   faster; a ship that finishes the track without ever outrunning the schedule collects
                   sum ds / (g dt) = the schedule's time in steps, whatever its speed
    cross_track    - min(|e|, w) / cross_track_scale: tracking of the task point (the gear, config ``task.reference``;
                   or the ship), linear over the whole corridor (half-width w; the
                   default scale is w, so the term runs from 0 on the line to -1 at the corridor edge, where the
                   episode ends: it never saturates while the ship is in the corridor)
    heading        - |heading - track course| / pi (weight 0 by default: holding a track in a cross current
                   or wind needs a crab angle, which this term would punish)
    speed          - min(|V_g - V_trawl|, V_trawl) / speed_scale: the trawl speed V_g, the gear's speed through the
                   water (the net's shape needs it; config ``task.speed: log`` pays the surge log u_w instead; default
                   scale V_trawl: -1 at a standstill or at twice the trawling speed), so a sprint costs, and
                   dawdling both costs and prolongs the penalties
    rudder         - |d delta| / (rudder rate dt): rudder movement, 1 at full rate
    rpm            - |d n_ref| / (rpm rate dt): rpm set-point movement, 1 at full rate
    thruster       - P / P_rated of the thruster motor, (T / T_max)^1.5
    corridor_exit  - 1 on the step the ship leaves the corridor (the episode then terminates)
    finish         - min(|e|, w) / e_success on the step the ship passes the last waypoint (the episode then
                   terminates; e_success = ``success_cross_track_m``, 25 m): the haul ends with the gear on the
                   line. Weight 0 by default (the task's return is unchanged); the training configs weight it,
                   because without it a policy lets the line go over the last minutes, when the per-step
                   penalties it still faces no longer outweigh the effort of holding it

Default weights (config ``reward.weights``): progress 1, cross_track 0.5, speed 0.5, so a step on schedule pays
1, less up to a half for the cross-track error (at the corridor edge) and up to a half for the speed error
(at a standstill): a ship moving along the corridor on schedule never earns less than 0 a step, and leaving
the corridor (-50 and the rest of the episode's pay) never pays. The return of an episode that finishes is
about (the schedule's time in steps) minus the summed errors: controllers are ranked by how far off the line
and off the trawling speed they were, linearly, without saturating (agents.reward_ordering shows it on
scripted controllers), and a head current lengthens the schedule instead of timing the episode out.
"""
from __future__ import annotations

import math

from ship import units

from .config import RewardSpec, RewardWeights

TERMS = ("progress", "cross_track", "heading", "speed", "rudder", "rpm", "thruster", "corridor_exit", "finish")
CONSTANTS = ("speed", "corridor", "dt", "cross_track_scale", "speed_scale", "rudder_step", "rpm_step", "finish_scale") + tuple(
    f"w_{t}" for t in TERMS)
"""speed: trawling speed m/s; corridor: its half-width m; dt: control interval s; cross_track_scale m; speed_scale
m/s; rudder_step, rpm_step: the largest rudder (rad) and rpm set-point (rev/s) movement in one interval;
finish_scale: the success distance m; w_<term>: the weights."""


TABLE = (  # term, definition (the README's reward table; a test keeps it equal to the README)
    ("progress", "+ clip(ds / (g dt), -1, 1): along-track progress over ground against the pace g of the line held at "
                 "V_trawl through the water in the episode's current (g = c_t + sqrt(V^2 - c_n^2)); 1 per step on "
                 "schedule, nothing more for running faster"),
    ("cross_track", "- min(\\|e\\|, w) / w (`reward.cross_track_scale_m`, default the corridor half-width w = 157 m): "
                    "linear over the whole corridor; e the gear's cross-track (`task.reference: ship`: the ship's)"),
    ("heading", "- \\|heading error\\| / pi (0 by default: a cross current needs a crab angle)"),
    ("speed", "- min(\\|V_g - V_trawl\\|, V_trawl) / V_trawl (`reward.speed_scale_kn`, default V_trawl = 3 kn): the "
              "trawl speed V_g, the gear's speed through the water (`task.speed: log`: the surge log u_w)"),
    ("rudder", "- \\|d delta\\| / (2.32 deg/s x dt), rudder movement"),
    ("rpm", "- \\|d n_ref\\| / (10 rpm/s x dt), rpm set-point movement"),
    ("thruster", "- P / P_rated = -(T / T_max)^1.5"),
    ("corridor_exit", "- 1 on the step the ship leaves the corridor"),
    ("finish", "- min(\\|e\\|, w) / `success_cross_track_m` (25 m) on the step the ship passes the last waypoint: the "
               "haul ends on the line (weighted in training only)"),
)


def markdown_table() -> str:
    """The reward table as Markdown with the default weights (README and envs/README.md carry it; a test checks)."""
    defaults = RewardWeights()
    lines = ["| term | definition | default weight |", "|---|---|---|"]
    lines += [f"| `{term}` | {what} | {getattr(defaults, term):g} |" for term, what in TABLE]
    return "\n".join(lines)


def weighted_terms(xp, q: dict, c: dict) -> dict:
    """Weight x term for every TERMS entry, in xp. ``q``: progress (m along the track this step), pace (m/s, the
    schedule's ground speed on the task point's leg), cross_track (m, the task point's), heading_error (rad), speed
    (m/s: the paid speed, the trawl speed or the surge log), d_delta (rad),
    d_n_ref (rev/s), thruster_power (P / P_rated), exited and finished (1.0 or 0.0); ``c``: CONSTANTS."""
    raw = {
        "progress": xp.fmax(xp.fmin(q["progress"] / (q["pace"] * c["dt"]), 1.0), -1.0),
        "cross_track": -xp.fmin(xp.abs(q["cross_track"]), c["corridor"]) / c["cross_track_scale"],
        "heading": -xp.abs(q["heading_error"]) / math.pi,
        "speed": -xp.fmin(xp.abs(q["speed"] - c["speed"]), c["speed"]) / c["speed_scale"],
        "rudder": -xp.abs(q["d_delta"]) / c["rudder_step"],
        "rpm": -xp.abs(q["d_n_ref"]) / c["rpm_step"],
        "thruster": -q["thruster_power"],
        "corridor_exit": -q["exited"],
        "finish": -q["finished"] * xp.fmin(xp.abs(q["cross_track"]), c["corridor"]) / c["finish_scale"],
    }
    return {name: c[f"w_{name}"] * raw[name] for name in TERMS}


def constants(spec: RewardSpec, speed: float, corridor: float, dt: float, rudder_rate: float,
              rpm_rate: float, success_cross_track: float) -> dict[str, float]:
    """CONSTANTS of a reward config: speed (m/s), corridor half-width (m), dt (s), rudder rate (rad/s), rpm rate
    (rev/s^2), success distance (m); the scales default to the corridor half-width and the trawling speed."""
    out = {"speed": speed, "corridor": corridor, "dt": dt, "finish_scale": success_cross_track,
           "cross_track_scale": spec.cross_track_scale_m if spec.cross_track_scale_m is not None else corridor,
           "speed_scale": units.knots_to_ms(spec.speed_scale_kn) if spec.speed_scale_kn is not None else speed,
           "rudder_step": rudder_rate * dt, "rpm_step": rpm_rate * dt}
    out.update({f"w_{name}": float(getattr(spec.weights, name)) for name in TERMS})
    return out
