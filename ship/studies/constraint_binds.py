"""Where the engine constraint binds: the settled tow's torque per weather direction and Beaufort force.

    python -m ship.studies.constraint_binds [--json | --markdown] [--scenarios bf6 bf7 bf8 bf9] [--margin 0.05]

Issue 17 item 7. For each scenario's mean weather (Beaufort-table wind, waves and current, no gusts), with wind,
waves and current all from one direction relative to a line running north (head 0, bow 45, beam 90, quarter 135,
following 180 deg; the weather is symmetric port/starboard), the ship is settled on the line (ship.trim: the
straight tow in balance, crabbed into the weather, thruster idle) twice:

* at the **trawl speed**, 3 kn of the gear through the water (the task's speed; in the settled tow the gear moves
  with the ship over the ground in the same current, so its speed through the water is the ship's |V_w|);
* at 3 kn of the **surge log** u_w = |V_w| cos(beta) (the old task's speed): |V_w| = 3 kn / cos(beta), iterated on
  the settled drift angle beta.

Reported per case: the drift angle, the rpm and the torque ratio Q / Q_rated each needs, whether the plant can hold
it at all (rpm within the vessel's maximum, torque within the limiter's Q_max(n)), and whether it needs more than
the controllers' margin (Q / Q_rated > 1 - margin, the constraint binds). The rpm is left free (up to twice the
vessel's maximum), so a case that needs more than the plant has is reported with what it would need; where the trim
finds no balance at that speed at all (the rudder runs out first) the row says so and shows the last iterate.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from .. import units
from ..cli import report
from ..layout import ENVIRONMENT, IDX
from ..scenario import load_scenario, model_for, resolve_weather
from ..trim import settle
from ..xp import numpy_ops

DEFAULT_SCENARIOS = ("bf6", "bf7", "bf8", "bf9")
DIRECTIONS_DEG = {"head": 0.0, "bow": 45.0, "beam": 90.0, "quarter": 135.0, "following": 180.0}
LOG_ITERATIONS = 40  # at most this many fixed-point steps of |V_w| = V / cos(beta)
LOG_TOLERANCE_MS = 1e-5  # until |V_w| moves by less than this


def _environment(model, scenario_name: str, from_deg: float) -> np.ndarray:
    """The scenario's mean environment (1, len(ENVIRONMENT)) with wind, waves and current from ``from_deg``."""
    weather = resolve_weather(load_scenario(scenario_name), model)
    env = weather.environment(1)
    a = math.radians(from_deg)
    env[0, ENVIRONMENT.index("wind_from")] = env[0, ENVIRONMENT.index("wave_from")] = a
    env[0, ENVIRONMENT.index("current_north")] = -weather.current_speed * math.cos(a)
    env[0, ENVIRONMENT.index("current_east")] = -weather.current_speed * math.sin(a)
    return env


def _case(model, env: np.ndarray, speed: float, margin: float) -> dict:
    """One settled tow at ``speed`` (m/s) through the water: drift, rpm, torque ratio and the flags."""
    trim = settle(model, np.zeros(1), speed, env, rpm_range=(0.0, 2.0 * model.limits.n_max))
    n = float(trim.state[0, IDX["n"]])
    q = float(trim.torque_ratio[0])
    q_max = float(model.engine.torque_limit(numpy_ops, np.array([n]))[0]) / model.engine.rated_torque
    held = bool(trim.settled[0]) and abs(float(trim.speed[0]) - speed) < 1e-3
    return {"settled": held, "drift_deg": float(trim.drift_deg[0]), "speed_kn": units.ms_to_knots(float(trim.speed[0])),
            "rpm": units.rps_to_rpm(n), "torque_ratio": q, "limiter_ratio": q_max,
            "holdable": held and n <= model.limits.n_max * (1 + 1e-12) and q <= q_max,
            "binds": q > 1.0 - margin}


def _log_case(model, env: np.ndarray, speed: float, margin: float) -> dict:
    """The settled tow whose surge log reads ``speed``: |V_w| = speed / cos(beta), iterated on the drift beta."""
    water = speed
    case = _case(model, env, water, margin)
    for _ in range(LOG_ITERATIONS):
        if not case["settled"]:
            break
        previous, water = water, speed / max(math.cos(math.radians(case["drift_deg"])), 0.2)
        case = _case(model, env, water, margin)
        if abs(water - previous) < LOG_TOLERANCE_MS:
            break
    return dict(case, water_speed_kn=units.ms_to_knots(water))


def study(scenarios=DEFAULT_SCENARIOS, speed_kn: float = 3.0, margin: float = 0.05, vessel: str | None = None) -> dict:
    """The table: per scenario and direction, the settled tow at the trawl speed and at the surge-log speed."""
    if not speed_kn > 0:
        raise ValueError(f"--speed-kn must be positive, got {speed_kn}")
    if not 0 <= margin < 1:
        raise ValueError(f"--margin must be in [0, 1), got {margin}")
    speed = units.knots_to_ms(speed_kn)
    rows = []
    model = None
    for name in scenarios:
        sc = load_scenario(name)
        model = model_for(sc, vessel)
        if model.engine is None:
            raise ValueError(f"vessel '{model.cfg.name}' has no engine section: no torque rating to compare with")
        for direction, deg in DIRECTIONS_DEG.items():
            env = _environment(model, name, deg)
            rows.append({"scenario": name, "beaufort": sc.beaufort, "direction": direction, "from_deg": deg,
                         "trawl_speed": _case(model, env, speed, margin), "surge_log": _log_case(model, env, speed, margin)})
    count = {key: sum(r[key]["binds"] for r in rows) for key in ("trawl_speed", "surge_log")}
    return {"vessel": model.cfg.name, "speed_kn": speed_kn, "margin": margin, "cases": rows,
            "binds_trawl_speed": count["trawl_speed"], "binds_surge_log": count["surge_log"], "n_cases": len(rows)}


def markdown(result: dict) -> str:
    """The table for the README."""
    lines = ["| scenario | from | drift (deg) | rpm | Q / Q_rated | binds | surge log 3 kn: |V_w| (kn) | rpm | Q / Q_rated | binds |",
             "|---|---|---|---|---|---|---|---|---|---|"]

    def flag(c):
        held = "" if c["holdable"] else (" (cannot hold)" if c["settled"] else " (no balance found)")
        return ("yes" if c["binds"] else "no") + held

    for r in result["cases"]:
        t, s = r["trawl_speed"], r["surge_log"]
        lines.append(f"| {r['scenario']} | {r['direction']} | {t['drift_deg']:.1f} | {t['rpm']:.1f} | {t['torque_ratio']:.3f} | "
                     f"{flag(t)} | {s['water_speed_kn']:.2f} | {s['rpm']:.1f} | {s['torque_ratio']:.3f} | {flag(s)} |")
    lines.append(f"\nbinds (Q / Q_rated > {1 - result['margin']:.2f}) in {result['binds_trawl_speed']} of "
                 f"{result['n_cases']} cases at the trawl speed, {result['binds_surge_log']} of {result['n_cases']} "
                 "at the surge-log speed")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ship.studies.constraint_binds", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS), help="scenario names (configs/scenarios)")
    p.add_argument("--speed-kn", type=float, default=3.0, help="the trawl speed (default 3 kn)")
    p.add_argument("--margin", type=float, default=0.05, help="the controllers' torque margin (default 0.05)")
    p.add_argument("--vessel", default=None, help="vessel replacing the scenarios' (default: theirs)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = p.parse_args(argv)
    return report(lambda: study(args.scenarios, args.speed_kn, args.margin, args.vessel), markdown, args.markdown, args.json)


if __name__ == "__main__":
    sys.exit(main())
