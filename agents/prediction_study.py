"""How far the MPC's prediction drifts from the plant, on the straight haul and round a turn (issue 18 item 4).

    python -m agents.prediction_study [--json] [--suites day/haul,day/turn_starboard] [--controller autopilot]
                                      [--episode 0] [--horizons 1,60] [--every 20] [--trawl-models taut,quasi_static_gear]

A controller (default the autopilot; ``mpc`` sails the MPC's own manoeuvres) sails one episode of each suite (the
benchmark's suites: the same seeds and weather) while the plant's state, its commands and its environment row are
logged every control interval. From a start every
``every`` s after the suite's settling time, the MPC's prediction (mpc.prediction with the shipped config's
``prediction`` section; ``--trawl-models`` predicts the same logged episodes with each trawl model named) is
rolled out from the plant's state under the logged commands
(Prediction.inputs_for_commands, as the MPC's observer feeds its own commands back), one control interval at a
time, and compared with the plant ``horizon`` s later. No observer and no biases: what is left is the model's own
error. The rows split the starts by what the ship did over the window: ``turning`` when the heading changed by more
than ``turn_deg`` (default 10 deg), else ``straight``; ``diverged`` counts the windows whose prediction left the
finite numbers (they are left out of the figures). Errors: the gear's position (m, the towed gear's x, y), the
ship's position (m), heading (deg), surge and sway (m/s) and rpm; medians and maxima over the starts. Only the
plant's knowledge is used (the same model the plant runs, the environment row it sees), so the figures are the
prediction's configuration error: smoothing, the trawl model, the RK4 step, the held environment over the window.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Optional, Sequence

import numpy as np

from ship.layout import COMMANDS, IDX

ERRORS = ("gear_position_m", "ship_position_m", "heading_deg", "u_m_s", "v_m_s", "rpm")


def log_episode(suite_name: str, episode_index: int = 0, controller_name: str = "autopilot") -> dict[str, Any]:
    """Episode ``episode_index`` of suite ``suite_name`` sailed by controller ``controller_name``: per control interval
    the plant state before the step (T+1, len(STATE)), the commands applied (T, 4), the environment row
    (T, len(ENVIRONMENT)), the control interval (s), the settling time (s) and the plant model."""
    import agents
    from agents.base import ControllerContext, instrument_info, reset_instruments
    from agents.suite import load_suite
    from envs.vector import TrackKeepingVectorEnv

    suite = load_suite(suite_name)
    episode = suite.episodes[episode_index]
    venv = TrackKeepingVectorEnv(1, config=suite.env_config)
    controller = agents.make(controller_name, ControllerContext.from_env(venv))
    obs, _ = venv.reset(seed=[episode.seed], options={"weather": [episode.weather]})
    controller.reset(1, [episode.seed])
    core, info = venv.core, reset_instruments(venv)
    states, commands, envs = [core.state[0].copy()], [], []
    for _ in range(core.max_episode_steps):
        actions = controller.act(obs, info)
        envs.append(core.weather.env[0].copy())
        cmd, _ = core.actions.commands(core.actions.check(actions), core.state)
        commands.append(cmd[0].copy())
        obs, _, terminated, truncated, step_info = venv.step(actions)
        info = instrument_info(step_info)
        if terminated[0] or truncated[0]:  # the final step's state is the reset's: keep the steps before it
            break
        states.append(core.state[0].copy())
    commands, envs = commands[:len(states) - 1], envs[:len(states) - 1]
    return {"states": np.array(states), "commands": np.array(commands), "env": np.array(envs), "dt": core.dt,
            "settle_s": suite.config.settle_s, "model": core.model, "case": episode.case}


def window_errors(pred, step_function, log: dict, start: int, steps: int) -> dict[str, float]:
    """The prediction rolled ``steps`` control intervals from the plant's state at ``start`` under the logged commands
    and environment, against the plant's state then: the ERRORS (absolute) and the heading change (deg) over the
    window."""
    states, commands, envs, dt = log["states"], log["commands"], log["env"], log["dt"]
    x = pred.from_plant(states[start])
    for k in range(start, start + steps):
        # each interval's inputs from the plant's actuators then: the command's ramp as the plant ramps it
        u = pred.inputs_for_commands(states[k], dict(zip(COMMANDS, commands[k])), dt)
        x = np.asarray(step_function(x, u, pred.parameters(envs[k]))).ravel()
    truth = states[start + steps]
    ix = pred.ix
    return {"gear_position_m": math.hypot(x[ix["gear_x"]] - truth[IDX["gear_x"]],
                                          x[ix["gear_y"]] - truth[IDX["gear_y"]]),
            "ship_position_m": math.hypot(x[ix["x"]] - truth[IDX["x"]], x[ix["y"]] - truth[IDX["y"]]),
            "heading_deg": abs(math.degrees(math.remainder(x[ix["psi"]] - truth[IDX["psi"]], 2 * math.pi))),
            "u_m_s": abs(x[ix["u"]] - truth[IDX["u"]]), "v_m_s": abs(x[ix["v"]] - truth[IDX["v"]]),
            "rpm": 60.0 * abs(x[ix["n"]] - truth[IDX["n"]]),
            "turn_deg": abs(math.degrees(math.remainder(truth[IDX["psi"]] - states[start][IDX["psi"]], 2 * math.pi)))}


def study(suites: Sequence[str], horizons: Sequence[int], every_s: float = 20.0, turn_deg: float = 10.0,
          config: str = "mpc", controller: str = "autopilot", episode: int = 0,
          trawl_models: Sequence[Optional[str]] = (None,)) -> list[dict[str, Any]]:
    """Rows (suite, trawl model, horizon s, kind straight/turning, starts, median and max of each error) of the module
    docstring; each of ``trawl_models`` (None: the config's) predicts the same logged episodes."""
    from mpc.config import load_mpc_config
    from mpc.prediction import Prediction

    shipped = load_mpc_config(config).prediction
    rows = []
    for name in suites:
        log = log_episode(name, episode, controller)
        for trawl_model in trawl_models:
            spec = shipped if trawl_model is None else shipped.model_copy(update={"trawl_model": trawl_model})
            rows += _rows(name, log, Prediction(log["model"], spec), spec, horizons, every_s, turn_deg, controller)
    return rows


def _rows(name: str, log: dict, pred, spec, horizons: Sequence[int], every_s: float, turn_deg: float,
          controller: str) -> list[dict[str, Any]]:
    """The rows of one suite's logged episode for one prediction (``study``)."""
    rows = []
    steps_per_interval = max(1, math.ceil(log["dt"] / spec.rk4_step_s - 1e-9))
    f = pred.interval_function(log["dt"], steps_per_interval)
    first = int(math.ceil(log["settle_s"] / log["dt"]))
    for horizon in horizons:
        steps = int(round(horizon / log["dt"]))
        starts = range(first, len(log["states"]) - steps, max(1, int(round(every_s / log["dt"]))))
        windows = [window_errors(pred, f, log, s, steps) for s in starts]
        for kind in ("straight", "turning"):
            chosen = [w for w in windows if (w["turn_deg"] > turn_deg) == (kind == "turning")]
            if not chosen:
                continue
            finite = [w for w in chosen if all(math.isfinite(w[k]) for k in ERRORS)]
            row = {"suite": name, "case": log["case"], "controller": controller,
                   "trawl_model": pred.model.cfg.trawl.model if spec.trawl_model is None else spec.trawl_model,
                   "horizon_s": horizon, "kind": kind,
                   "starts": len(chosen), "diverged": len(chosen) - len(finite)}
            for key in ERRORS:
                values = np.array([w[key] for w in finite]) if finite else np.full(1, math.nan)
                row[f"{key}_median"], row[f"{key}_max"] = float(np.median(values)), float(values.max())
            rows.append(row)
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| suite | case | controller | trawl model | horizon (s) | kind | starts | diverged | gear position (m) | "
             "ship position (m) | heading (deg) | u (m/s) | v (m/s) | rpm |", "|---" * 14 + "|"]
    for r in rows:
        cells = " | ".join(f"{r[f'{k}_median']:.3g} / {r[f'{k}_max']:.3g}" for k in ERRORS)
        lines.append(f"| {r['suite']} | {r['case']} | `{r['controller']}` | `{r['trawl_model']}` | {r['horizon_s']} | {r['kind']} | "
                     f"{r['starts']} | {r['diverged']} | {cells} |")
    return "Median / max of the prediction's error against the plant.\n\n" + "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.prediction_study", description=__doc__.split("\n\n")[0])
    p.add_argument("--suites", default="day/haul,day/turn_starboard", help="comma-separated suite names")
    p.add_argument("--controller", default="autopilot", help="the controller that sails the episodes (configs/agents)")
    p.add_argument("--episode", type=int, default=0, help="which episode of each suite (its index)")
    p.add_argument("--horizons", default="1,60", help="comma-separated prediction horizons, s")
    p.add_argument("--every", type=float, default=20.0, help="s between window starts")
    p.add_argument("--turn-deg", type=float, default=10.0, help="a window is 'turning' above this heading change, deg")
    p.add_argument("--trawl-models", default="",
                   help="comma-separated trawl models (ship.trawl.TRAWLS) to predict the same episodes with; default: the config's")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = p.parse_args(argv)
    try:
        horizons = [int(h) for h in args.horizons.split(",") if h]
    except ValueError:
        p.error(f"--horizons: expected comma-separated whole seconds, got {args.horizons!r}")
    if not horizons or min(horizons) < 1 or args.every <= 0:
        p.error("--horizons and --every must be positive")
    from ship.trawl import TRAWLS

    trawl_models = [m for m in args.trawl_models.split(",") if m] or [None]
    unknown = [m for m in trawl_models if m is not None and m not in TRAWLS.names()]
    if unknown:
        p.error(f"--trawl-models: unknown {unknown}, expected names of {sorted(TRAWLS.names())}")
    rows = study([s for s in args.suites.split(",") if s], horizons, args.every, args.turn_deg,
                 controller=args.controller, episode=args.episode, trawl_models=trawl_models)
    print(json.dumps(rows, indent=2) if args.json else markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
