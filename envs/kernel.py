"""The step kernel: everything a step computes after the plant moved, in one compiled call for N ships.

From the states before and after the step, the active track segments of the ship and of its gear (each on
its own leg: the gear reaches a waypoint about a warp length after the ship) and the environment inputs of the
interval, it evaluates the instrument signals (envs.signals), the two track frames (envs.track.segment_frame),
the schedule's pace on the task point's leg (envs.schedule.pace), the observation (envs.observations.columns)
and the weighted reward terms (envs.rewards.weighted_terms). The task point is the gear or the ship (config
``task.reference``, the constant ``gear_reference`` 1 or 0): its frame gives the task's cross-track error, the
corridor, the progress and the finish; the paid speed is the trawl speed or the surge log (``trawl_speed_task``).
Those functions are written once against the xp namespace; here they are traced on CasADi symbols and
compiled to C with ``ship.codegen.compile_batch``, the simulator's own fast path. The numpy backend
evaluates the same functions on arrays (the reference the tests compare with).

Why compiled: for one ship, each numpy operation costs about a microsecond whatever its size, and this
bookkeeping is ~150 of them, which alone held a single environment near 6,500 steps/s; as one C call it
costs a few microseconds. The layout of a row: inputs X_FIELDS, constants C_FIELDS, environment
ENVIRONMENT; outputs OUT_FIELDS.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ship.cache import cache_stem
from ship.codegen import compile_batch
from ship.model import ENVIRONMENT, STATE, ShipModel
from ship.xp import casadi_ops, numpy_ops, wrap_angle

from . import observations, rewards
from .schedule import pace
from .signals import SIGNALS, instrument_signals
from .track import SEGMENT_FIELDS, segment_frame

GEAR_SEGMENT_FIELDS = tuple(f"gear_{n}" for n in SEGMENT_FIELDS)
X_FIELDS = (tuple(f"prev_{n}" for n in STATE) + STATE + SEGMENT_FIELDS + GEAR_SEGMENT_FIELDS
            + ("along_prev", "along_plan"))
"""along_prev: the task point's along-track position before the step (m); along_plan: the planned schedule's (m)."""
TASK_CONSTANTS = ("gear_reference", "trawl_speed_task")
C_FIELDS = tuple(dict.fromkeys(observations.SCALES + rewards.CONSTANTS + TASK_CONSTANTS))
OUT_FIELDS = (SIGNALS + tuple(f"obs_{n}" for n in observations.NAMES) + tuple(f"reward_{t}" for t in rewards.TERMS)
              + ("reward", "cross_track", "along_local", "along", "finished", "exited", "heading_error",
                 "ship_cross_track", "ship_along_local", "ship_along", "gear_cross_track", "gear_along_local", "gear_along"))
"""cross_track, along_local, along, finished, exited: the task point's (m, 1.0/0.0); ship_* and gear_*: each on its leg."""
X_IDX = {n: i for i, n in enumerate(X_FIELDS)}
OUT_IDX = {n: i for i, n in enumerate(OUT_FIELDS)}


def span(index: dict, names) -> slice:
    """The slice of consecutive fields ``names`` in a layout ``index``."""
    first, last = index[names[0]], index[names[-1]]
    assert last - first + 1 == len(names), "fields are not consecutive"
    return slice(first, last + 1)


def outputs(xp, model: ShipModel, x: dict, c: dict, env: dict) -> dict:
    """OUT_FIELDS from the inputs ``x`` (X_FIELDS), constants ``c`` (C_FIELDS) and ``env`` (ENVIRONMENT), in xp."""
    s = {n: x[n] for n in STATE}
    sig = instrument_signals(xp, model, s, env)
    ship_segment = {n: x[n] for n in SEGMENT_FIELDS}
    gear_segment = {n: x[f"gear_{n}"] for n in SEGMENT_FIELDS}
    frame = segment_frame(xp, ship_segment, s["x"], s["y"])
    gear_frame = segment_frame(xp, gear_segment, s["gear_x"], s["gear_y"])
    g = c["gear_reference"]
    task = {k: g * gear_frame[k] + (1.0 - g) * frame[k] for k in ("cross_track", "along_local", "along", "finished")}
    task_segment = {n: g * gear_segment[n] + (1.0 - g) * ship_segment[n] for n in ("cos", "sin")}
    heading_error = wrap_angle(xp, s["psi"] - frame["course"])
    cos_psi, sin_psi = xp.cos(s["psi"]), xp.sin(s["psi"])
    tow_n, tow_e = model.trawl.tow_point(xp, s["x"], s["y"], s["psi"]) if model.trawl is not None else (s["x"], s["y"])
    dn, de = s["gear_x"] - tow_n, s["gear_y"] - tow_e
    gear_body = (dn * cos_psi + de * sin_psi, -dn * sin_psi + de * cos_psi)
    obs = observations.columns(xp, s, sig, frame, gear_frame, gear_body, task["along"] - x["along_plan"], heading_error, c)
    # the corridor: within the half-width of the track, and not more than the half-width back past its start
    outside = xp.fmax(xp.abs(task["cross_track"]), -task["along"])
    exited = xp.where(outside > c["corridor"], 1.0, 0.0)
    leg_pace = pace(xp, task_segment["cos"], task_segment["sin"], env["current_north"], env["current_east"], c["speed"],
                    model.options.current == "relative_velocity")
    paid_speed = c["trawl_speed_task"] * sig["trawl_speed"] + (1.0 - c["trawl_speed_task"]) * sig["u_water"]
    terms = rewards.weighted_terms(xp, {
        "progress": task["along"] - x["along_prev"], "pace": leg_pace, "cross_track": task["cross_track"],
        "heading_error": heading_error,
        "speed": paid_speed, "d_delta": s["delta"] - x["prev_delta"], "d_n_ref": s["n_ref"] - x["prev_n_ref"],
        "thruster_power": sig["thruster_power_ratio"], "exited": exited, "finished": task["finished"]}, c)
    out = dict(sig)
    out.update({f"obs_{n}": v for n, v in zip(observations.NAMES, obs)})
    out.update({f"reward_{t}": terms[t] for t in rewards.TERMS})
    out["reward"] = sum(terms[t] for t in rewards.TERMS)
    out.update(cross_track=task["cross_track"], along_local=task["along_local"], along=task["along"],
               finished=task["finished"], exited=exited, heading_error=heading_error,
               ship_cross_track=frame["cross_track"], ship_along_local=frame["along_local"], ship_along=frame["along"],
               gear_cross_track=gear_frame["cross_track"], gear_along_local=gear_frame["along_local"],
               gear_along=gear_frame["along"])
    return out


class StepKernel:
    """``kernel(X (N, len(X_FIELDS)), C (N, len(C_FIELDS)), env (N, len(ENVIRONMENT)))`` -> (N, len(OUT_FIELDS)) float64."""

    def __init__(self, model: ShipModel, backend: str = "compiled") -> None:
        if backend not in ("compiled", "numpy"):
            raise ValueError(f"backend must be 'compiled' or 'numpy', got {backend!r}")
        self.model, self.backend = model, backend
        if backend == "compiled":
            stem = cache_stem("trawlgym_envkernel", model.cfg.name, model.options.tag)
            (self._fn,) = compile_batch([self._symbolic(f"{stem}_kernel")], stem)

    def _symbolic(self, name: str) -> ca.Function:
        x = ca.SX.sym("x", len(X_FIELDS))
        c = ca.SX.sym("c", len(C_FIELDS))
        p = ca.SX.sym("p", len(ENVIRONMENT))
        out = outputs(casadi_ops, self.model, {n: x[i] for i, n in enumerate(X_FIELDS)},
                      {n: c[i] for i, n in enumerate(C_FIELDS)}, {n: p[i] for i, n in enumerate(ENVIRONMENT)})
        return ca.Function(name, [x, c, p], [ca.vertcat(*[out[n] for n in OUT_FIELDS])])

    def __call__(self, X: np.ndarray, C: np.ndarray, env: np.ndarray) -> np.ndarray:
        if self.backend == "compiled":
            return self._fn(X, C, np.ascontiguousarray(env, dtype=np.float64))
        out = outputs(numpy_ops, self.model, {n: X[:, i] for i, n in enumerate(X_FIELDS)},
                      {n: C[:, i] for i, n in enumerate(C_FIELDS)}, {n: env[:, i] for i, n in enumerate(ENVIRONMENT)})
        result = np.zeros((X.shape[0], len(OUT_FIELDS)))
        for i, n in enumerate(OUT_FIELDS):
            result[:, i] = out[n]
        return result
