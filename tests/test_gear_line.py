"""The gear's line (agents.gear_line), the outer loop the autopilot and the MPC share on the gear's task: hand values.

The line a ship steers by is e + o + k e_g (module docstring): e the ship's cross-track, e_g the gear's, o the
low-passed offset e_g + tau de_g/dt - e, tau = d / V. Every expected number below is computed here from that
definition: the bumpless engage, the first-order approach of the offset (o_n = o_inf + (o_0 - o_inf)(1 - dt/T)^n),
the rate filter, the hold through a turn.
"""
from __future__ import annotations

import numpy as np
import pytest

from agents.gear_line import GearLine, GearLineSpec

V = 1.5433  # m/s, 3 kn
DT = 1.0


def _obs(e_ship, e_gear, aft=500.0, starboard=0.0, next_turn=0.0, to_go=1000.0) -> dict:
    def col(v):
        return np.atleast_1d(np.asarray(v, dtype=float))
    return {"cross_track": col(e_ship), "gear_cross_track": col(e_gear), "gear_aft": col(aft),
            "gear_starboard": col(starboard), "next_turn": col(next_turn), "waypoint_distance": col(to_go)}


def test_engaging_steers_the_gear_s_own_cross_track_first():
    line = GearLine(GearLineSpec(gain=2.0), DT, V, turn_advance_m=100.0)
    line.reset(2)
    out = line.steering_error(_obs([263.0, -40.0], [5.0, 12.0]))
    assert out == pytest.approx([5.0, 12.0])  # e + (e_g - e - k e_g) + k e_g = e_g


def test_the_offset_approaches_the_measured_one_with_its_time_constant():
    spec = GearLineSpec(offset_time_constant_s=300.0, rate_time_constant_s=30.0, gain=2.0)
    line = GearLine(spec, DT, V, turn_advance_m=100.0)
    line.reset(1)
    e, eg = 263.0, 5.0
    line.steering_error(_obs(e, eg))  # engage: o_0 = e_g - e - k e_g
    o0, o_inf = eg - e - 2.0 * eg, eg - e  # a still gear: tau de_g/dt = 0
    n = 300
    for _ in range(n):
        out = line.steering_error(_obs(e, eg))
    expected_o = o_inf + (o0 - o_inf) * (1.0 - DT / 300.0) ** n
    assert line.offset[0] == pytest.approx(expected_o, rel=1e-12)
    assert out[0] == pytest.approx(e + expected_o + 2.0 * eg, rel=1e-12)
    # in the limit the ship steers e_g + k e_g: the gear's error, amplified, and no ship-gear offset left in it
    for _ in range(5000):
        out = line.steering_error(_obs(e, eg))
    assert out[0] == pytest.approx(3.0 * eg, abs=1e-6)


def test_a_moving_gear_adds_tau_times_its_filtered_rate():
    spec = GearLineSpec(offset_time_constant_s=1.0, rate_time_constant_s=1.0, gain=0.0)  # no filtering at dt = 1 s
    line = GearLine(spec, DT, V, turn_advance_m=100.0)
    line.reset(1)
    line.steering_error(_obs(0.0, 0.0, aft=300.0, starboard=400.0))
    out = line.steering_error(_obs(0.0, 0.5, aft=300.0, starboard=400.0))  # moved 0.5 m in 1 s
    tau = 500.0 / V  # d = hypot(300, 400)
    assert out[0] == pytest.approx(0.5 + tau * 0.5, rel=1e-12)  # e + o, o = e_g + tau de_g/dt - e


def test_the_offset_is_held_through_a_turn_until_the_gear_has_followed_round():
    spec = GearLineSpec(offset_time_constant_s=10.0, gain=0.0)
    line = GearLine(spec, DT, V, turn_advance_m=100.0)
    line.reset(1)
    line.steering_error(_obs(100.0, 0.0))
    held = line.offset.copy()
    # inside the turn advance with a turn ahead: frozen, whatever the ship and gear do
    for k in range(20):
        line.steering_error(_obs(100.0 + k, 30.0, next_turn=1.0, to_go=50.0))
    assert line.offset == pytest.approx(held)
    # past the turn: frozen for tau = d / V more seconds, then it moves again
    tau = 500.0 / V
    for _ in range(int(tau) - 1):
        line.steering_error(_obs(120.0, 30.0))
    assert line.offset == pytest.approx(held)
    for _ in range(3):
        line.steering_error(_obs(120.0, 30.0))
    assert abs(line.offset[0] - held[0]) > 1.0
