"""Standard manoeuvres (turning circle, zig-zag, self-propulsion) as a library API and a CLI.

    python -m ship.studies.manoeuvre selfprop --vessel trawler --rpm 88 --json
    python -m ship.studies.manoeuvre turning  --vessel kvlcc2_l7 --rudder 35 --side port --json --plot turn.png
    python -m ship.studies.manoeuvre zigzag   --vessel kvlcc2_l7 --angle 20 --first starboard --json

Approach condition unless overridden: the vessel's approach speed, with the propeller at the vessel's
approach rpm or, if it gives none, at the rate that balances straight-ahead surge at that speed
(trawl pull on if the vessel trawls). The rudder moves at its rate from 0 at t = 0. Indices follow
IMO MSC.137(76): advance and transfer at 90 deg heading change, tactical diameter at 180 deg, the steady
turn averaged over 540-720 deg heading change (or the last 90 deg reached).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .. import overload, units
from ..cli import emit, fail
from ..config import ConfigError
from ..model import ENVIRONMENT, IDX, STATE, ShipModel, load_model
from ..selfprop import balancing_rps, self_propulsion
from ..simulator import Simulator
from ..xp import numpy_ops
from .overshoot import first_crossing, heading_change, zigzag_overshoots


@dataclass(frozen=True)
class Approach:
    speed: float  # m/s
    n: float  # rev/s
    pull: float  # N


def approach_condition(model: ShipModel, speed_ms: float | None = None, rpm: float | None = None, pull_N: float | None = None) -> Approach:
    """The approach condition of a manoeuvre (see module docstring); SI in, SI out."""
    a = model.cfg.approach
    speed = units.knots_to_ms(a.speed_kn) if speed_ms is None else speed_ms
    if speed <= 0:
        raise ValueError(f"approach speed must be positive, got {speed} m/s")
    pull = (model.default_pull if a.trawl else 0.0) if pull_N is None else pull_N
    if rpm is not None:
        n = units.rpm_to_rps(rpm)
    elif a.rpm is not None and speed_ms is None:
        n = units.rpm_to_rps(a.rpm)
    else:
        n = balancing_rps(model, speed, pull)
    if n > model.limits.n_max * (1 + 1e-9):
        raise ValueError(f"approach needs {units.rps_to_rpm(n):.1f} rpm, above the vessel's rpm_max "
                         f"{units.rps_to_rpm(model.limits.n_max):.1f} (propeller.rpm_max in {model.cfg.name})")
    return Approach(speed, n, pull)


Controller = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def run(model: ShipModel, sim: Simulator, approach: Approach, duration: float, controller: Controller,
        stop: Callable[[np.ndarray], bool] | None = None, initial_azimuth: float = 0.0,
        env: np.ndarray | None = None, heading: float = 0.0) -> dict:
    """Simulate one ship from the approach condition; ``controller(t, state, commands) -> commands``.

    Commands are decided every substep (so zig-zag switching is not delayed by a control interval);
    ``stop(latest state row)`` may end the run early.
    ``env``: environment inputs (1, len(ENVIRONMENT)); default calm water with the approach's pull.
    Returns the time history: t and every STATE column, plus diagnostics (see ``diagnostics``).
    """
    env = model.environment(1, pull=approach.pull) if env is None else env
    state = model.initial_state(approach.speed, approach.n, psi=heading, env=env)
    state[0, IDX["azimuth"]] = initial_azimuth
    commands = np.array([[0.0, approach.n, initial_azimuth, 0.0]])
    dt = sim.substep_s
    steps = int(math.ceil(duration / dt))
    rows = [state[0].copy()]
    times = [0.0]
    for k in range(steps):
        commands = controller(k * dt, state[0], commands)
        state = sim.substep(state, commands, env)
        if not np.isfinite(state).all():
            raise FloatingPointError(f"the simulation diverged at t = {(k + 1) * dt:.2f} s")
        rows.append(state[0].copy())
        times.append((k + 1) * dt)
        if stop is not None and stop(state[0]):
            break
    hist = {"t": np.asarray(times)}
    arr = np.asarray(rows)
    for i, name in enumerate(STATE):
        hist[name] = arr[:, i]
    hist.update(diagnostics(model, hist, env[0]))
    return hist


def diagnostics(model: ShipModel, hist: dict, env: np.ndarray) -> dict:
    """Propeller thrust, torque and ratios along a history, evaluated with the same force code (numpy)."""
    s = {name: hist[name] for name in STATE}
    ones = np.ones_like(hist["t"])
    f = model.forces(numpy_ops, s, {name: env[i] * ones for i, name in enumerate(ENVIRONMENT)})
    torque = f["prop_torque"]
    over_rated = overload.engine_load_ratio(model, f, ones) if model.engine is not None else np.nan * ones
    shafts = {f"shaft_torque_{i + 1}": np.broadcast_to(q, torque.shape) for i, q in enumerate(f["shaft_torques"])}
    return {
        **shafts,
        "rpm": units.rps_to_rpm(1.0) * hist["n"],
        "shaft_torque_over_rated": over_rated,
        "prop_thrust": f["prop_thrust"],
        "prop_torque": torque,
        "torque_ratio": torque / torque[0] if abs(torque[0]) > 0 else 0.0 * ones,
        "J": f["J"],
        "thrust_T": hist["thrust"],
    }


def _at(series: np.ndarray, frac: float) -> float:
    i = int(math.floor(frac))
    if i >= len(series) - 1:
        return float(series[-1])
    w = frac - i
    return float((1 - w) * series[i] + w * series[i + 1])


def turning_indices(hist: dict, lpp: float, sign: float) -> dict:
    """IMO turning indices from a history; ``sign`` +1 for a starboard turn, -1 for port."""
    chg = sign * heading_change(hist)
    psi0 = hist["psi"][0]
    dx, dy = hist["x"] - hist["x"][0], hist["y"] - hist["y"][0]
    along = dx * math.cos(psi0) + dy * math.sin(psi0)
    across = sign * (-dx * math.sin(psi0) + dy * math.cos(psi0))
    out: dict = {}
    f90, f180 = first_crossing(chg, math.pi / 2), first_crossing(chg, math.pi)
    out["advance_L"] = _at(along, f90) / lpp if f90 is not None else None
    out["transfer_L"] = _at(across, f90) / lpp if f90 is not None else None
    out["tactical_diameter_L"] = _at(across, f180) / lpp if f180 is not None else None
    out["time_to_90_s"] = _at(hist["t"], f90) if f90 is not None else None
    out["heading_change_deg"] = float(math.degrees(chg[-1]))
    # steady turn: 540-720 deg if reached, else the last 90 deg of heading change
    hi = chg[-1]
    lo_level, hi_level = (3 * math.pi, 4 * math.pi) if hi >= 4 * math.pi else (max(hi - math.pi / 2, 0.0), hi)
    mask = (chg >= lo_level) & (chg <= hi_level)
    U = np.hypot(hist["u"], hist["v"])
    r = np.abs(hist["r"][mask]).mean() if mask.any() else 0.0
    Us = U[mask].mean() if mask.any() else U[-1]
    out["steady_from_deg"] = math.degrees(lo_level)
    if "shaft_torque_2" in hist and mask.any():
        # shaft 1 is the port shaft, shaft 2 the starboard: in a starboard turn the starboard shaft is inner
        inner, outer = ("shaft_torque_2", "shaft_torque_1") if sign > 0 else ("shaft_torque_1", "shaft_torque_2")
        out["torque_ratio_inner"] = float(hist[inner][mask].mean() / hist[inner][0])
        out["torque_ratio_outer"] = float(hist[outer][mask].mean() / hist[outer][0])
    out["turning_diameter_L"] = 2 * Us / r / lpp if r > 0 else None
    out["speed_ratio"] = float(Us / U[0])
    out["drift_deg"] = float(np.degrees(np.abs(np.arctan2(-hist["v"][mask], hist["u"][mask]))).mean()) if mask.any() else None
    out["yaw_rate_nd"] = float(r * lpp / Us) if mask.any() else None
    out["yaw_rate_end_deg_s"] = float(math.degrees(hist["r"][-1]))
    out.update(_torque_summary(hist))
    return out


def _torque_summary(hist: dict) -> dict:
    """Q / Q_0 (approach torque) and Q / Q_rated maxima; None where the vessel has no engine rating."""
    rated = hist["shaft_torque_over_rated"]
    return {"torque_ratio_max": float(np.max(hist["torque_ratio"])),
            "shaft_torque_over_rated_max": None if np.isnan(rated).all() else float(np.nanmax(rated)),
            "overload_time_s": float(hist["overload_time"][-1] - hist["overload_time"][0])}


def turning(model: ShipModel, rudder_deg: float = 35.0, side: str = "starboard", speed_ms: float | None = None,
            rpm: float | None = None, duration: float | None = None, thruster_deg: float | None = None,
            thrust_kN: float = 0.0, pull_N: float | None = None, sim: Simulator | None = None) -> tuple[dict, dict]:
    """Turning circle test; returns (indices, history). ``side`` mirrors rudder and thruster angles.

    With ``duration`` None the run continues until 720 deg heading change (or a time limit of 60 L/U).
    ``thruster_deg``/``thrust_kN``: azimuth thruster held at that angle (set before t = 0) with that
    thrust command from t = 0 (its thrust rises with the thruster's time constant).
    """
    if side not in ("starboard", "port"):
        raise ValueError(f"side must be 'starboard' or 'port', got {side!r}")
    _check_angle("rudder", rudder_deg, model)
    sign = 1.0 if side == "starboard" else -1.0
    sim = sim or Simulator(model)
    app = approach_condition(model, speed_ms, rpm, pull_N)
    delta = sign * math.radians(rudder_deg)
    az = sign * math.radians(thruster_deg) if thruster_deg is not None else 0.0
    thrust = thrust_kN * 1e3 if thruster_deg is not None else 0.0
    if thrust and model.thruster is None:
        raise ValueError(f"vessel {model.cfg.name} has no azimuth thruster")
    cmd = np.array([[delta, app.n, az, thrust]])
    limit = duration if duration is not None else 60.0 * model.lpp / app.speed
    stop = None if duration is not None else _heading_change_reaches(sign * (4 * math.pi + 1e-3))
    hist = run(model, sim, app, limit, lambda t, s, c: cmd, stop, initial_azimuth=az)
    idx = turning_indices(hist, model.lpp, sign)
    idx.update(_condition(model, app, rudder_deg=rudder_deg, side=side))
    return idx, hist


def _heading_change_reaches(target: float) -> Callable[[np.ndarray], bool]:
    """A stop test on the latest state row: true once the unwrapped heading change reaches ``target`` (rad, signed)."""
    track = {"prev": None, "change": 0.0}

    def stop(row: np.ndarray) -> bool:
        psi = float(row[IDX["psi"]])
        if track["prev"] is not None:
            track["change"] += math.atan2(math.sin(psi - track["prev"]), math.cos(psi - track["prev"]))
        track["prev"] = psi
        return track["change"] * math.copysign(1.0, target) >= abs(target)

    return stop


def zigzag(model: ShipModel, angle_deg: float = 10.0, first: str = "starboard", rudder_deg: float | None = None,
           speed_ms: float | None = None, rpm: float | None = None, pull_N: float | None = None,
           duration: float | None = None, sim: Simulator | None = None) -> tuple[dict, dict]:
    """Zig-zag angle/angle test (rudder angle = heading check angle unless ``rudder_deg``); returns (result, history)."""
    if first not in ("starboard", "port"):
        raise ValueError(f"first must be 'starboard' or 'port', got {first!r}")
    if not (0 < angle_deg <= 90):
        raise ValueError(f"zig-zag angle must be in (0, 90] deg, got {angle_deg}")
    rudder = angle_deg if rudder_deg is None else rudder_deg
    _check_angle("rudder", rudder, model)
    sign = 1.0 if first == "starboard" else -1.0
    sim = sim or Simulator(model)
    app = approach_condition(model, speed_ms, rpm, pull_N)
    check = math.radians(angle_deg)
    state = {"dir": sign, "switches": 0, "psi0": None, "prev": 0.0, "turns": 0.0}

    def controller(t, s, c):
        psi = s[IDX["psi"]]
        if state["psi0"] is None:
            state["psi0"] = psi
        # unwrapped heading change, tracked incrementally
        step = math.atan2(math.sin(psi - state["prev"]), math.cos(psi - state["prev"])) if t > 0 else 0.0
        state["turns"] += step
        state["prev"] = psi
        chg = state["turns"]
        if state["dir"] * chg >= check:
            state["dir"] = -state["dir"]
            state["switches"] += 1
        out = c.copy()
        out[0, 0] = state["dir"] * math.radians(rudder)
        return out

    limit = duration if duration is not None else 40.0 * model.lpp / app.speed
    stop = (lambda row: state["switches"] >= 3) if duration is None else None
    hist = run(model, sim, app, limit, controller, stop)
    res = zigzag_indices(hist, angle_deg, sign, model.lpp)
    res.update(_torque_summary(hist))
    res.update(_condition(model, app, angle_deg=angle_deg, first=first))
    return res, hist


def zigzag_indices(hist: dict, angle_deg: float, sign: float, lpp: float) -> dict:
    """The first two overshoot angles (deg), their times (s) and the distance to the first check (L).

    Overshoots as ``zigzag_overshoots``; an overshoot the record has not completed is None.
    """
    out = {"overshoot1_deg": None, "overshoot2_deg": None, "t_overshoot1_s": None, "t_overshoot2_s": None,
           "distance_to_first_check_L": None}
    first = first_crossing(sign * np.degrees(heading_change(hist)), angle_deg)
    if first is None:
        return out
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(hist["x"]), np.diff(hist["y"])))])
    out["distance_to_first_check_L"] = _at(dist, first) / lpp
    for k, (angle, time) in enumerate(zigzag_overshoots(hist, angle_deg, sign)[:2]):
        out[f"overshoot{k + 1}_deg"], out[f"t_overshoot{k + 1}_s"] = angle, time
    return out


def _check_angle(label: str, angle_deg: float, model: ShipModel) -> None:
    if not math.isfinite(angle_deg):
        raise ValueError(f"{label} angle must be a finite number of degrees, got {angle_deg}")
    limit = model.cfg.rudder.max_angle_deg
    if abs(angle_deg) > limit:
        raise ValueError(f"{label} angle {angle_deg} deg is beyond the vessel's limit of {limit} deg")


def _condition(model: ShipModel, app: Approach, **extra) -> dict:
    return {"vessel": model.cfg.name, "approach_speed_kn": units.ms_to_knots(app.speed), "rpm": units.rps_to_rpm(app.n),
            "pull_kN": app.pull / 1e3, "lpp_m": model.lpp, **extra}


HISTORY_COLUMNS = ("t", "x", "y", "psi", "u", "v", "r", "delta", "rpm", "thrust_T", "torque_ratio", "shaft_torque_over_rated",
                   "overload_time")


def write_history(hist: dict, path: Path) -> Path:
    """The time history as CSV (SI units; psi, delta in rad; rpm in rev/min), written whole or not at all."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = np.column_stack([hist[c] for c in HISTORY_COLUMNS])
    partial = path.with_name(path.name + ".partial")
    np.savetxt(partial, table, delimiter=",", header=",".join(HISTORY_COLUMNS), comments="", fmt="%.10g")
    partial.replace(path)
    return path


# ---------------------------------------------------------------------------- CLI
def _speed(args) -> float | None:
    if args.speed_ms is not None and args.speed_kn is not None:
        raise ValueError("give --speed-ms or --speed-kn, not both")
    if args.speed_ms is not None:
        return args.speed_ms
    return units.knots_to_ms(args.speed_kn) if args.speed_kn is not None else None


def _pull(args) -> float | None:
    return units.tonnes_force_to_n(args.pull_t) if getattr(args, "pull_t", None) is not None else None


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m ship.studies.manoeuvre", description="Standard manoeuvres of a vessel model.")
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp, with_speed=True):
        sp.add_argument("--vessel", required=True, help="vessel name (configs/vessels) or path to a YAML file")
        sp.add_argument("--json", action="store_true", help="print the result as JSON")
        sp.add_argument("--pull-t", type=float, default=None, help="trawl pull, tonnes-force (default: the vessel's)")
        if with_speed:
            sp.add_argument("--speed-ms", type=float, default=None, help="approach speed, m/s")
            sp.add_argument("--speed-kn", type=float, default=None, help="approach speed, kn")
            sp.add_argument("--rpm", type=float, default=None, help="propeller rpm (default: approach rpm or surge balance)")
            sp.add_argument("--plot", type=Path, default=None, help="write a PNG plot to this file")
            sp.add_argument("--history", type=Path, default=None,
                            help="write the time history (CSV: t, position, velocities, rudder, rpm, Q/Q0, Q/Q_rated) to this file")

    sp = sub.add_parser("selfprop", help="equilibrium straight-ahead speed at an rpm")
    common(sp, with_speed=False)
    sp.add_argument("--rpm", type=float, required=True)
    sp = sub.add_parser("turning", help="turning circle test")
    common(sp)
    sp.add_argument("--rudder", type=float, default=35.0, help="rudder angle, deg")
    sp.add_argument("--side", choices=("starboard", "port"), default="starboard")
    sp.add_argument("--duration", type=float, default=None, help="s (default: until 720 deg heading change)")
    sp.add_argument("--thruster-angle", type=float, default=None, help="azimuth thruster angle, deg (90 = to starboard)")
    sp.add_argument("--thrust-kN", type=float, default=0.0, help="azimuth thruster thrust, kN")
    sp = sub.add_parser("zigzag", help="zig-zag test")
    common(sp)
    sp.add_argument("--angle", type=float, required=True, help="rudder and heading-check angle, deg")
    sp.add_argument("--first", choices=("starboard", "port"), default="starboard")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        model = load_model(args.vessel)
        if args.command == "selfprop":
            result = self_propulsion(model, args.rpm, _pull(args)).as_dict()
        elif args.command == "turning":
            result, hist = turning(model, args.rudder, args.side, _speed(args), args.rpm, args.duration,
                                   args.thruster_angle, args.thrust_kN, _pull(args))
        else:
            result, hist = zigzag(model, args.angle, args.first, speed_ms=_speed(args), rpm=args.rpm, pull_N=_pull(args))
        if getattr(args, "history", None) is not None:
            write_history(hist, args.history)
        if getattr(args, "plot", None) is not None:
            from . import plots

            title = f"{model.cfg.name}: {args.command} " + (f"{args.rudder:g} deg {args.side}" if args.command == "turning" else f"{getattr(args, 'angle', 0):g}/{getattr(args, 'angle', 0):g} {getattr(args, 'first', '')} first")
            if args.command == "zigzag":
                plots.plot_zigzag(hist, args.angle, args.plot, title)
                plots.plot_manoeuvre(hist, model.lpp, model.beam, args.plot.with_name(args.plot.stem + "_track.png"), title)
            else:
                plots.plot_manoeuvre(hist, model.lpp, model.beam, args.plot, title)
    except (ConfigError, ValueError, FloatingPointError) as exc:
        return fail(exc)
    return emit(result, args.json)


if __name__ == "__main__":
    sys.exit(main())
