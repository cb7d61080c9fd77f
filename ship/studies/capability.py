"""Course-keeping capability: the least azimuth thrust that holds the heading, and capability polars.

"Holding the course" (targets.md): heading within 10 deg of the initial heading throughout a 180 s run,
starting at 3 kn straight ahead with the environment switched on at t = 0. Two control modes:

* ``fixed`` (paper 004's runs): rudder, thruster angle and thrust held constant from t = 0. The thruster
  pushes the bow towards the weather side (against the drift); the rudder is put over against the way
  the ship yaws with no control at all (found by a first, uncontrolled run of the same batch);
* ``rudder_pd``: the thruster as in ``fixed``; the rudder driven by a heading keeper (PD on heading error
  and yaw rate, full rudder at 10 deg);
* ``pd`` (default): the heading keeper drives both the rudder and the thruster, whose thrust is limited
  to the value under test (full thrust at 5 deg, on whichever side counters the error). A fixed 35 deg
  rudder at 88 rpm turns this ship by itself (its rudder sits in a slipstream at slip 0.87), so the
  study asks whether the actuators, used as a helmsman would, can hold the heading.

The search over thrust is batched: every case and every candidate thrust is one ship of one batch,
stepped together (no Python loop over ships); a coarse grid is refined around the first held value.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import units
from ..cli import fail
from ..beaufort import sea_state
from ..config import ConfigError, VesselConfig
from ..model import ENV_IDX, IDX, ShipModel, load_model
from ..scenario import (
    ScenarioConfig,
    model_for,
    options_for,
    parse_scenario,
    resolve_weather,
)
from ..simulator import Simulator

HOLD_TOLERANCE_DEG = 10.0
CONTROL_MODES = ("pd", "rudder_pd", "fixed")
SEARCH_SPAN = 1.5  # the thrust search spans [0, 1.5 x the limit], so a required thrust above the limit is still found


@dataclass(frozen=True)
class Controls:
    rudder_deg: float = 35.0  # magnitude; side chosen against the environment
    thruster_deg: float = 90.0  # magnitude; 90 = thrust to starboard when countering weather from starboard
    rpm: float | None = None  # default: the vessel's approach rpm
    mode: str = "pd"

    def __post_init__(self) -> None:
        if self.mode not in CONTROL_MODES:
            raise ValueError(f"control mode must be one of {CONTROL_MODES}, got {self.mode!r}")
        for name in ("rudder_deg", "thruster_deg"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be a finite number")


def _side(env: np.ndarray, heading: float) -> np.ndarray:
    """+1 where the weather comes from the starboard side (relative direction in [0, 180) deg), else -1."""
    rel = np.where(env[:, ENV_IDX["wind_speed"]] > 0, env[:, ENV_IDX["wind_from"]],
                   np.where(env[:, ENV_IDX["wave_hs"]] > 0, env[:, ENV_IDX["wave_from"]],
                            np.arctan2(-env[:, ENV_IDX["current_east"]], -env[:, ENV_IDX["current_north"]])))
    return np.where(np.sin(rel - heading) >= -1e-12, 1.0, -1.0)


def simulate(model: ShipModel, sim: Simulator, env: np.ndarray, thrust_limit: np.ndarray, controls: Controls,
             duration: float = 180.0, heading: float = 0.0, record: bool = False, gusts=None) -> dict:
    """Run N ships (one row of ``env`` and one thrust limit each, N) for ``duration`` s; batched.

    ``gusts``: an optional ship.gusts.GustGenerator over the N ships, giving the wind speed each control
    interval (its mean is the scenario's). Returns per-ship arrays: held, max_heading_dev_deg, sway_m
    (lateral offset from the initial track at the end, + to starboard), speed_kn and
    final_heading_dev_deg at the end; with ``record`` the time histories (t, states (N, T, len(STATE))).
    """
    n_ships = env.shape[0]
    thrust_limit = np.broadcast_to(np.asarray(thrust_limit, dtype=float), (n_ships,))
    rpm = controls.rpm if controls.rpm is not None else model.cfg.approach.rpm
    if rpm is None:
        raise ValueError("controls.rpm is needed: the vessel has no approach rpm")
    n = units.rpm_to_rps(rpm)
    speed = units.knots_to_ms(model.cfg.approach.speed_kn)
    state = model.initial_state(speed, n, psi=heading, n_ships=n_ships, env=env)
    side = _side(env, heading)
    azimuth = np.radians(controls.thruster_deg) * side
    cmd = np.zeros((n_ships, 4))
    cmd[:, 1] = n
    if controls.mode in ("fixed", "rudder_pd"):
        cmd[:, 2], cmd[:, 3] = azimuth, thrust_limit
        state[:, IDX["azimuth"]], state[:, IDX["thrust"]] = azimuth, thrust_limit
    if controls.mode == "fixed":
        if controls.rudder_deg != 0:
            free = simulate(model, sim, env, np.zeros(n_ships), Controls(0.0, 0.0, controls.rpm, "fixed"), duration, heading,
                            gusts=gusts)
            yaw = np.where(free["final_heading_dev_deg"] >= 0, 1.0, -1.0)
        else:
            yaw = np.ones(n_ships)
        cmd[:, 0] = -yaw * np.radians(controls.rudder_deg)
        state[:, IDX["delta"]] = cmd[:, 0]
    dt = sim.control_interval_s
    steps = int(round(duration / dt))
    max_dev = np.zeros(n_ships)
    frames = [state.copy()] if record else None
    env = env.copy()
    for k in range(steps):
        if controls.mode == "pd":
            cmd = _pd_commands(state, heading, thrust_limit, controls, n)
        elif controls.mode == "rudder_pd":
            cmd[:, 0] = _pd_commands(state, heading, thrust_limit, controls, n)[:, 0]
        if gusts is not None:
            env[:, ENV_IDX["wind_speed"]] = gusts.speed(k * dt)
        state = sim.control_step(state, cmd, env)
        dev = np.degrees(np.abs(np.angle(np.exp(1j * (state[:, IDX["psi"]] - heading)))))
        max_dev = np.maximum(max_dev, dev)
        if record:
            frames.append(state.copy())
    dx, dy = state[:, IDX["x"]], state[:, IDX["y"]]
    sway = -dx * math.sin(heading) + dy * math.cos(heading)  # over ground: includes the drift with a current
    out = {
        "held": max_dev <= HOLD_TOLERANCE_DEG,
        "max_heading_dev_deg": max_dev,
        "sway_m": sway,
        "speed_kn": np.hypot(state[:, IDX["u"]], state[:, IDX["v"]]) / units.KNOT_M_S,
        "final_heading_dev_deg": np.degrees(np.angle(np.exp(1j * (state[:, IDX["psi"]] - heading)))),
    }
    if record:
        out["t"] = np.arange(steps + 1) * dt
        out["states"] = np.stack(frames, axis=1)  # (N, T, len(STATE))
    return out


def _pd_commands(state: np.ndarray, heading: float, limit: np.ndarray, controls: Controls, n: float):
    """Heading keeper: full rudder at 10 deg error, full (limited) thrust at 5 deg; 20 s derivative time."""
    err = np.angle(np.exp(1j * (state[:, IDX["psi"]] - heading)))
    lead = err + 20.0 * state[:, IDX["r"]]
    rudder = -np.clip(lead / math.radians(10.0), -1, 1) * math.radians(controls.rudder_deg)
    demand = -np.clip(lead / math.radians(5.0), -1, 1) * limit
    azimuth = np.where(demand >= 0, 1.0, -1.0) * math.radians(controls.thruster_deg)
    return np.column_stack([rudder, np.full_like(err, n), azimuth, np.abs(demand)])


def min_holding_thrust(model: ShipModel, envs: np.ndarray, controls: Controls, max_thrust: float,
                       duration: float = 180.0, coarse: int = 24, fine: int = 12, sim: Simulator | None = None) -> dict:
    """Least thrust (N) that holds the heading for each environment row of ``envs`` (C cases), by batched search.

    The coarse grid spans [0, SEARCH_SPAN max_thrust] in ``coarse`` steps; the fine grid splits the step below
    the first held value in ``fine``. A case not held at the top of the grid has no holding thrust (inf).
    Returns arrays over cases: min_thrust (N), held_within_limit (bool), and the held flags of the grid.
    """
    sim = sim or Simulator(model)
    cases = envs.shape[0]
    grid = np.linspace(0.0, SEARCH_SPAN * max_thrust, coarse + 1)
    res = simulate(model, sim, np.repeat(envs, grid.size, axis=0), np.tile(grid, cases), controls, duration)
    held = res["held"].reshape(cases, grid.size)
    first = np.where(held.any(axis=1), held.argmax(axis=1), -1)
    lo = np.where(first > 0, grid[np.maximum(first - 1, 0)], 0.0)
    hi = np.where(first >= 0, grid[np.maximum(first, 0)], np.inf)
    refine = first > 0
    best = np.where(first == 0, 0.0, hi)
    if refine.any():
        idx = np.nonzero(refine)[0]
        steps = np.linspace(0.0, 1.0, fine + 1)[1:-1]
        cand = lo[idx, None] + steps[None, :] * (hi[idx] - lo[idx])[:, None]
        res2 = simulate(model, sim, np.repeat(envs[idx], steps.size, axis=0), cand.ravel(), controls, duration)
        h2 = res2["held"].reshape(idx.size, steps.size)
        found = h2.any(axis=1)
        best[idx] = np.where(found, cand[np.arange(idx.size), h2.argmax(axis=1)], hi[idx])
    return {"min_thrust": best, "held_within_limit": best <= max_thrust * (1 + 1e-9), "grid": grid, "grid_held": held}


def _scenario_for(vessel, bf: int, loads: list[str], direction_deg: float, heading_deg: float = 0.0,
                  paper: bool = True) -> ScenarioConfig:
    """A scenario with the named loads from ``direction_deg`` at Beaufort ``bf`` (paper treatment if ``paper``)."""
    unknown = set(loads) - {"wind", "waves", "current"}
    if unknown:
        raise ValueError(f"--loads accepts wind, waves, current; got {sorted(unknown)}")
    data = {"name": f"capability_bf{bf}", "vessel": str(vessel), "beaufort": bf, "heading_deg": heading_deg,
            "wind": {"enabled": "wind" in loads, "from_deg": direction_deg},
            "waves": {"enabled": "waves" in loads, "from_deg": direction_deg},
            "current": {"enabled": "current" in loads, "from_deg": direction_deg,
                        "treatment": "load" if paper else "relative_velocity"}}
    if paper:  # paper 004's treatment: its constant pull, and the thruster's power from outside the model
        data["trawl"] = {"model": "constant_pull"}
        data["thruster_supply"] = "outside"
    return parse_scenario(data, "capability arguments")


def study(vessel, beauforts: list[int], loads: list[str], directions_deg: list[float], controls: Controls,
          max_thrust_kN: float | None = None, wind_model: str = "dnv", paper: bool = True, duration: float = 180.0) -> dict:
    """Minimum holding thrust for every (BF, direction); the largest BF held per direction.

    ``vessel``: a name, a YAML path or a VesselConfig (e.g. a variant for a sensitivity study).
    """
    label = vessel.name if isinstance(vessel, VesselConfig) else str(vessel)
    for bf in beauforts:
        sea_state(bf)
    base = _scenario_for(label, beauforts[0], loads, directions_deg[0], paper=paper)
    base = base.model_copy(update={"wind": base.wind.model_copy(update={"model": wind_model})})
    model = model_for(base, vessel)
    if model.thruster is None:
        raise ValueError(f"vessel {vessel} has no azimuth thruster")
    limit = model.max_thrust if max_thrust_kN is None else max_thrust_kN * 1e3
    if limit <= 0:
        raise ValueError(f"--max-thrust-kN must be positive, got {max_thrust_kN}")
    # the search looks up to SEARCH_SPAN x the limit, beyond the installed unit if need be
    model = load_model(model.cfg, dataclasses.replace(options_for(base), thrust_command_limit=SEARCH_SPAN * limit))
    envs, keys = [], []
    for d in directions_deg:
        for bf in beauforts:
            sc = _scenario_for(label, bf, loads, d, paper=paper)
            envs.append(resolve_weather(sc, model).environment(1)[0])
            keys.append((d, bf))
    res = min_holding_thrust(model, np.array(envs), controls, limit, duration, sim=Simulator(model))
    cases = [{"direction_deg": d, "bf": bf, "min_holding_thrust_kN": float(t / 1e3) if math.isfinite(t) else None,
              "held": bool(h)} for (d, bf), t, h in zip(keys, res["min_thrust"], res["held_within_limit"])]
    by_dir = {d: largest_bf_held([c for c in cases if c["direction_deg"] == d]) for d in directions_deg}
    values = list(by_dir.values())
    return {"vessel": label, "loads": loads, "controls": controls.__dict__, "max_thrust_kN": limit / 1e3,
            "wind_model": wind_model, "treatment": "paper" if paper else "default", "cases": cases,
            "max_bf_held_by_direction": by_dir,
            "max_bf_held": None if None in values else min(values)}


def largest_bf_held(cases: list[dict]) -> int | None:
    """The largest BF up to which every listed BF is held (None if the lowest is not held)."""
    best = None
    for case in sorted(cases, key=lambda c: c["bf"]):
        if not case["held"]:
            break
        best = case["bf"]
    return best


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m ship.studies.capability", description="Course-keeping capability of the trawler.")
    p.add_argument("--vessel", default="trawler")
    p.add_argument("--bf", type=int, nargs="+", default=[6, 7, 8, 9], help="Beaufort numbers (table: 6-9)")
    p.add_argument("--loads", default="wind,waves,current", help="comma list of wind, waves, current")
    p.add_argument("--direction", default="90", help="environment direction, deg, coming from (earth; ship heads 0), or 'all'")
    p.add_argument("--rudder", type=float, default=35.0, help="rudder angle magnitude, deg")
    p.add_argument("--thruster-angle", type=float, default=60.0, help="thruster angle magnitude, deg")
    p.add_argument("--max-thrust-kN", type=float, default=None, help="thrust limit (default: the vessel's effective maximum)")
    p.add_argument("--rpm", type=float, default=None)
    p.add_argument("--control", choices=CONTROL_MODES, default="pd",
                   help="pd: heading keeper on rudder and thruster (default); rudder_pd: fixed thruster; fixed: the paper's fixed settings")
    p.add_argument("--model", choices=("dnv", "isherwood", "blendermann"), default="dnv", help="wind coefficient model")
    p.add_argument("--treatment", choices=("paper", "default"), default="paper",
                   help="paper: current as a load and pull along -x (paper 004); default: relative-velocity current, towed-gear trawl")
    p.add_argument("--step-deg", type=float, default=15.0, help="direction step of --direction all")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", type=Path, default=None)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.direction == "all":
            if not 0 < args.step_deg <= 90:
                raise ValueError("--step-deg must be in (0, 90]")
            directions = list(np.arange(0.0, 360.0, args.step_deg))
        else:
            try:
                directions = [float(args.direction)]
            except ValueError:
                raise ValueError(f"--direction must be a number of degrees or 'all', got {args.direction!r}") from None
            if not math.isfinite(directions[0]):
                raise ValueError(f"--direction must be a finite number of degrees, got {args.direction!r}")
        mode = args.control or "pd"
        controls = Controls(args.rudder, args.thruster_angle, args.rpm, mode)
        result = study(args.vessel, args.bf, [s.strip() for s in args.loads.split(",") if s.strip()], directions,
                       controls, args.max_thrust_kN, args.model, args.treatment == "paper")
        if args.plot is not None:
            from .capability_plots import plot_polar, plot_required_thrust

            if args.direction == "all":
                plot_polar(result, args.plot)
            else:
                plot_required_thrust(result, args.plot)
    except (ConfigError, ValueError) as exc:
        return fail(exc)
    if args.json:
        print(json.dumps(result, indent=2, default=float))
    else:
        for c in result["cases"]:
            print(f"dir {c['direction_deg']:6.1f}  BF {c['bf']}  min thrust {c['min_holding_thrust_kN']} kN  held {c['held']}")
        print(f"max BF held: {result['max_bf_held']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
