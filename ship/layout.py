"""The layout of a ship's state, command and environment vectors: the names of their columns, in order.

State of one ship (SI; the batch is an array of shape (N, len(STATE))):

    x, y      position of midships, m, north and east
    psi       heading, rad, clockwise from north
    u, v, r   surge, sway (m/s, ground velocity in body axes) and yaw rate (rad/s)
    delta     rudder angle, rad (> 0 turns to starboard)
    n         propeller rate, rev/s
    azimuth   thruster force direction in body axes, rad, clockwise from ahead
    thrust    thruster effective thrust, N
    gear_x, gear_y   trawl gear position, m, north and east
    gear_vx, gear_vy trawl gear velocity over ground, m/s, north and east (integrated by the towed gear only)
    n_ref     rpm set point after the command rate limit, rev/s
    governor  prime-mover state (ship.plant: PI integral N m, held torque N m or held power W)
    n_2, governor_2  the second shaft of a twin-screw vessel (unused, constant, on a single screw)
    overload_time    cumulative time the engine load has been above its rating, s (the constraint cost)
    overload_excess  cumulative integral of max(L - 1, 0), L the engine load ratio (ship.overload), s

Commands: rudder (rad), propeller rate (rev/s), thruster azimuth (rad), thruster thrust (N).
Environment inputs: current velocity (north, east, m/s, the velocity the water moves with), trawl pull
at the reference gear speed (N), wind speed at 10 m (m/s, instantaneous: mean plus gust) and the
direction it comes from (rad, earth frame), significant wave height (m), peak period (s) and the
direction the waves come from (rad, earth frame).

Everything indexes these vectors by name (IDX, ENV_IDX), never by a literal position.
"""
from __future__ import annotations

STATE = ("x", "y", "psi", "u", "v", "r", "delta", "n", "azimuth", "thrust", "gear_x", "gear_y", "gear_vx", "gear_vy",
         "n_ref", "governor", "n_2", "governor_2", "overload_time", "overload_excess")
COMMANDS = ("delta_cmd", "n_cmd", "azimuth_cmd", "thrust_cmd")
ENVIRONMENT = ("current_north", "current_east", "pull", "wind_speed", "wind_from", "wave_hs", "wave_tp", "wave_from")
KINEMATIC = ("x", "y", "psi", "u", "v", "r", "overload_time", "overload_excess")  # always integrated by RK4 (with the trawl's states, ship.trawl)
IDX = {name: i for i, name in enumerate(STATE)}
ENV_IDX = {name: i for i, name in enumerate(ENVIRONMENT)}
