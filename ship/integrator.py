"""Fixed-step RK4 over the batched state, with exact rate-limited actuators (physics.md, DESIGN conventions).

Written once against the xp namespace, so it runs on numpy columns (N ships at once) and on CasADi
symbols (compiled fast path, MPC). Actuators are not part of the RK4 stages' unknowns: over one substep
each moves along its exact path (rate-limited ramp for rudder, rpm and azimuth; first-order lag for thrust)
and the RK4 stages see the actuator value at the stage time, so a rudder moving at its rate is integrated
without the lag a zero-order hold would add.
"""
from __future__ import annotations

from .model import COMMANDS, ENVIRONMENT, STATE, ShipModel
from .xp import clip, wrap_angle


def actuator_paths(xp, model: ShipModel, s: dict, cmd: dict, dt):
    """Functions of the stage fraction c in [0, 1] giving each actuator's value within the substep."""
    lim = model.limits
    d0 = s["delta"]
    d_step = clip(xp, clip(xp, cmd["delta_cmd"], -lim.rudder_max, lim.rudder_max) - d0, -lim.rudder_rate * dt, lim.rudder_rate * dt)
    r0 = s["n_ref"]
    r_step = clip(xp, clip(xp, cmd["n_cmd"], 0.0, lim.n_max) - r0, -lim.n_rate * dt, lim.n_rate * dt)
    paths = {
        "delta": lambda c: d0 + c * d_step,
        "n_ref": lambda c: r0 + c * r_step,
    }
    if "n" not in model.integrated:  # ideal shaft: the propeller follows the set point exactly
        paths["n"] = paths["n_2"] = paths["n_ref"]
    th = model.thruster
    if th is not None:
        a0 = s["azimuth"]
        a_step = clip(xp, wrap_angle(xp, cmd["azimuth_cmd"] - a0), -th.slew_rate * dt, th.slew_rate * dt)
        t0 = s["thrust"]
        t_target = clip(xp, cmd["thrust_cmd"], 0.0, th.command_limit)
        paths["azimuth"] = lambda c: a0 + c * a_step
        paths["thrust"] = lambda c: t_target + (t0 - t_target) * xp.exp(-c * dt / th.time_constant)
    else:
        paths["azimuth"] = lambda c: 0.0 * d0
        paths["thrust"] = lambda c: 0.0 * d0
    return paths


def rk4_substep(xp, model: ShipModel, s: dict, cmd: dict, env: dict, dt) -> dict:
    """Advance the state mapping ``s`` by one substep ``dt`` (s); returns the new state mapping."""
    paths = actuator_paths(xp, model, s, cmd, dt)

    def stage(base: dict, k: dict | None, h, c):
        st = dict(base)
        if k is not None:
            for name in model.integrated:
                st[name] = base[name] + h * k[name]
        for name, path in paths.items():
            st[name] = path(c)
        return model.derivatives(xp, st, env, dt)

    k1 = stage(s, None, 0.0, 0.0)
    k2 = stage(s, k1, 0.5 * dt, 0.5)
    k3 = stage(s, k2, 0.5 * dt, 0.5)
    k4 = stage(s, k3, dt, 1.0)
    new = dict(s)
    for name in model.integrated:
        new[name] = s[name] + dt / 6.0 * (k1[name] + 2.0 * k2[name] + 2.0 * k3[name] + k4[name])
    for name, path in paths.items():
        new[name] = path(1.0)
    new["azimuth"] = wrap_angle(xp, new["azimuth"])
    return new


def as_mapping(names, columns) -> dict:
    """Name the columns (arrays or symbols) of a state, command or environment vector."""
    return {name: columns[i] for i, name in enumerate(names)}


def substeps(xp, model: ShipModel, state_cols, cmd_cols, env_cols, dt, count: int):
    """``count`` RK4 substeps of ``dt`` with commands held; columns in, columns out (order of STATE)."""
    s = as_mapping(STATE, state_cols)
    cmd = as_mapping(COMMANDS, cmd_cols)
    env = as_mapping(ENVIRONMENT, env_cols)
    for _ in range(count):
        s = rk4_substep(xp, model, s, cmd, env, dt)
    return [s[name] for name in STATE]
