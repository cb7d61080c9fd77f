"""Head weather: the propeller rate and shaft torque needed to hold the trawling speed through the water.

    python -m ship.studies.head_weather --json [--scenarios bf6 bf7 bf8 bf9] [--speed-kn 3] [--vessel trawler]

Issue 9 item 5: does keeping 3 kn through the water against a head sea and wind at BF 7-9 tempt a controller
above the shaft's rating (paper 004 Fig 12: 100 rpm gives Q above rated)? For each scenario (default: bf6-bf9,
the weather the default presets trackkeeping and trackkeeping_bf6..bf9 sample) its mean wind, waves and current
(Beaufort-table values) all come from dead ahead, and the straight-ahead equilibrium

    X_hull + X_propeller(n) + X_rudder + X_wind + X_wave_drift - T_trawl = 0

at ``speed`` through the water (rudder amidships, no thruster, the trawl's steady pull at that speed; the head
current lowers the speed over ground and so the apparent wind) is solved for the propeller rate n. Reported per
case: rpm, Q / Q_rated, the torque limiter's Q_max(n) / Q_rated, whether the plant can hold the speed
(n <= n_max and Q <= Q_max(n)) and whether it must overload to (Q > Q_rated), and the loads (kN). Gusts (NPD,
zero mean) are left out: a gust adds to the torque around this mean. The same case without the current is
reported as ``no_current``.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from scipy.optimize import brentq

from .. import units
from ..cli import report
from ..layout import ENVIRONMENT, STATE
from ..model import ShipModel
from ..scenario import load_scenario, model_for, resolve_weather
from ..xp import numpy_ops as xp

DEFAULT_SCENARIOS = ("bf6", "bf7", "bf8", "bf9")
LOADS = ("hull", "propeller", "rudder", "wind", "wave_drift")


def _head_environment(model: ShipModel, scenario_name: str, current: bool) -> tuple[np.ndarray, float]:
    """The scenario's mean environment (1, len(ENVIRONMENT)) with everything from dead ahead of a ship heading 0;
    and the current speed (m/s) against the ship."""
    weather = resolve_weather(load_scenario(scenario_name), model)
    env = weather.environment(1)
    env[0, ENVIRONMENT.index("wind_from")] = env[0, ENVIRONMENT.index("wave_from")] = 0.0
    speed = weather.current_speed if current else 0.0
    env[0, ENVIRONMENT.index("current_north")], env[0, ENVIRONMENT.index("current_east")] = -speed, 0.0
    return env, speed


def _surge(model: ShipModel, speed: float, against: float, n: float, env: np.ndarray) -> tuple[float, dict]:
    """Net surge force (N) at ``speed`` through the water with a current ``against`` (m/s) and propeller rate n."""
    s = {name: np.zeros(1) for name in STATE}
    s.update(u=np.array([speed - against]), n=np.array([n]), n_2=np.array([n]), n_ref=np.array([n]))
    e = {name: env[:, i] for i, name in enumerate(ENVIRONMENT)}
    f = model.forces(xp, s, e)
    pull = model.trawl.steady_pull(speed, float(e["pull"][0])) if model.trawl is not None else float(e["pull"][0])
    return float(sum(f[name][0][0] for name in LOADS if name in f)) - pull, {**f, "trawl_pull": pull}


def holding_rate(model: ShipModel, scenario_name: str, speed: float, current: bool = True) -> dict:
    """The propeller rate that holds ``speed`` (m/s) through the water in the scenario's head weather, and its torque."""
    if model.engine is None:
        raise ValueError(f"vessel '{model.cfg.name}' has no engine section: no torque rating to compare with")
    env, against = _head_environment(model, scenario_name, current)
    g = lambda n: _surge(model, speed, against, n, env)[0]  # noqa: E731
    top = 2.0 * model.limits.n_max
    if g(top) < 0:
        raise ValueError(f"{scenario_name}: no propeller rate up to {units.rps_to_rpm(top):.0f} rpm holds "
                         f"{units.ms_to_knots(speed):.2f} kn through the water")
    n = brentq(g, 1e-6, top, xtol=1e-10)
    _, f = _surge(model, speed, against, n, env)
    eng = model.engine
    q = float(f["prop_torque"][0])
    q_max = float(eng.torque_limit(xp, np.array([n]))[0])
    return {
        "rpm": units.rps_to_rpm(n),
        "torque_ratio": q / eng.rated_torque,
        "limiter_ratio": q_max / eng.rated_torque,
        "holdable": bool(n <= model.limits.n_max * (1 + 1e-12) and q <= q_max),
        "overloaded": bool(q > eng.rated_torque),
        "current_against_ms": against,
        "loads_kN": {name: float(f[name][0][0]) / 1e3 for name in LOADS if name in f} | {"trawl": -f["trawl_pull"] / 1e3},
    }


def study(vessel: str | None = None, scenarios=DEFAULT_SCENARIOS, speed_kn: float = 3.0) -> dict:
    """The head-weather table: per scenario, the holding rate and torque with and without the current."""
    if not speed_kn > 0:
        raise ValueError(f"--speed-kn must be positive, got {speed_kn}")
    speed = units.knots_to_ms(speed_kn)
    rows = []
    for name in scenarios:
        sc = load_scenario(name)
        model = model_for(sc, vessel)
        rows.append({"scenario": name, "beaufort": sc.beaufort, "with_current": holding_rate(model, name, speed, True),
                     "no_current": holding_rate(model, name, speed, False)})
    return {"vessel": model.cfg.name, "speed_kn": speed_kn, "rated_torque_kNm": model.engine.rated_torque / 1e3,
            "rpm_max": units.rps_to_rpm(model.limits.n_max), "cases": rows}


def markdown(result: dict) -> str:
    """The table for envs/README.md."""
    lines = ["| scenario | head current (m/s) | wind + wave drift (kN) | rpm | Q / Q_rated | limiter Q_max / Q_rated | "
             "holds the speed | above rated |", "|---|---|---|---|---|---|---|---|"]
    for row in result["cases"]:
        for key in ("with_current", "no_current"):
            c = row[key]
            added = -(c["loads_kN"].get("wind", 0.0) + c["loads_kN"].get("wave_drift", 0.0))
            lines.append(f"| {row['scenario']} | {c['current_against_ms']:.2f} | {added:.0f} | {c['rpm']:.1f} | "
                         f"{c['torque_ratio']:.3f} | {c['limiter_ratio']:.2f} | {'yes' if c['holdable'] else 'no'} | "
                         f"{'yes' if c['overloaded'] else 'no'} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ship.studies.head_weather", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS), help="scenario names (configs/scenarios)")
    p.add_argument("--speed-kn", type=float, default=3.0, help="speed through the water to hold (default 3 kn)")
    p.add_argument("--vessel", default=None, help="vessel replacing the scenarios' (default: theirs)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = p.parse_args(argv)
    return report(lambda: study(args.vessel, args.scenarios, args.speed_kn), markdown, args.markdown, args.json)


if __name__ == "__main__":
    sys.exit(main())
