"""Does the environment's return rank controllers the way a skipper would? (issue 9 item 4)

    python -m agents.reward_ordering                     # the default suite's hauls, the four scripted controllers
    python -m agents.reward_ordering --suite smoke --json

Runs the scripted controllers (configs/agents: ``zero``, ``autopilot_sloppy``, ``autopilot_rudder_only``,
``autopilot``) over a benchmark suite (agents.suite; the same episodes for every controller) with the
benchmark runner, and compares the return of each episode with its errors (agents.metrics, after the
suite's settling time): the RMS cross-track error of the task (the gear's) and the RMS error of the trawl speed (the
gear's speed through the water), the reward's own definitions (issue 17). The default suite is the default
benchmark's straight hauls (configs/benchmarks/day/haul.yaml: one env config, as this check needs).

A skipper's order: a controller that is both closer to the line and closer to the trawling speed is the
better one, and leaving the corridor is the worst: the errors are taken over the whole time the episode was
given (its time limit, after the settling time), the time after a corridor exit counted at the corridor edge
(|e| = w) and at a standstill (speed error V_trawl), the largest errors the reward charges. (Over the sailed
steps only, a ship that leaves the corridor early would look better than one that holds on longer.) The
table gives per controller the means over the episodes, and the check counts, over every episode and every
pair of controllers where one is clearly better in BOTH errors (more than 5 % lower: it "dominates"; closer
than that two failing episodes tie), how often the dominating one also has the higher return (``agreement``;
1.0 = the return never contradicts the errors); the strict count (any difference) is printed too. Prints a Markdown table
(envs/README.md carries it) or JSON; exit code 1 if a controller with both mean errors lower has the lower
mean return.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from typing import Any, Optional, Sequence

import numpy as np

from envs.vector import TrackKeepingVectorEnv

from .runner import ControllerRun, EpisodeResult, run_controller
from .suite import Suite, load_suite

CONTROLLERS = ("zero", "autopilot_sloppy", "autopilot_rudder_only", "autopilot")
KNOT = 1852.0 / 3600.0


def time_limits(suite: Suite) -> np.ndarray:
    """Each episode's time limit (s), from the environment reset with the episode's seed and weather."""
    venv = TrackKeepingVectorEnv(len(suite.episodes), config=suite.env_config)
    _, info = venv.reset(seed=[e.seed for e in suite.episodes], options={"weather": [e.weather for e in suite.episodes]})
    return np.asarray(info["time_limit_s"], dtype=float)


def errors(result: EpisodeResult, limit_s: float, settle_s: float, speed: float, corridor: float) -> dict[str, float]:
    """RMS cross-track (m, the task's) and trawl-speed (m/s) errors after ``settle_s`` over the episode's time limit,
    the steps after a corridor exit counted at |e| = corridor and a standstill (module docstring)."""
    tr = result.trajectory
    window = tr.time_s >= settle_s
    e2, du2 = np.square(tr.cross_track_m[window]), np.square(tr.trawl_speed_m_s[window] - speed)
    missing = 0
    if result.metrics["corridor_exit"] > 0:
        last = float(tr.time_s[-1]) if tr.time_s.size else 0.0
        missing = max(0, int(round(limit_s - max(last, settle_s))))
    count = e2.size + missing
    if count == 0:
        return {"rms_cross_track_m": float("nan"), "rms_speed_error_m_s": float("nan")}
    return {"rms_cross_track_m": float(np.sqrt((e2.sum() + missing * corridor ** 2) / count)),
            "rms_speed_error_m_s": float(np.sqrt((du2.sum() + missing * speed ** 2) / count))}


def episode_rows(run: ControllerRun, limits: np.ndarray, suite: Suite, speed: float, corridor: float) -> list[dict]:
    """Per episode: the errors (``errors``), the return, success, corridor exit and cost."""
    rows = []
    for result, limit in zip(run.episodes, limits):
        row = errors(result, float(limit), suite.config.settle_s, speed, corridor)
        row.update({k: result.metrics[k] for k in ("return", "success", "corridor_exit", "cost")})
        row["case"], row["seed"], row["index"] = result.episode.case, result.episode.seed, result.episode.index
        rows.append(row)
    return rows


def summary(rows: list[dict]) -> dict[str, float]:
    """Means over the episodes of one controller."""
    keys = ("rms_cross_track_m", "rms_speed_error_m_s", "return", "success", "corridor_exit", "cost")
    return {"episodes": len(rows), **{k: float(np.mean([r[k] for r in rows])) for k in keys}}


MARGIN = 0.05  # "clearly better": both errors at least 5 % lower (closer than that, two failures tie)


def _dominates(a: dict, b: dict, margin: float = 0.0) -> bool:
    """Both of a's errors lower than b's by more than the fraction ``margin``."""
    keys = ("rms_cross_track_m", "rms_speed_error_m_s")
    return all(a[k] < (1.0 - margin) * b[k] for k in keys)


def pairwise(per_controller: dict[str, list[dict]], margin: float = MARGIN) -> dict[str, Any]:
    """Over episodes and controller pairs where one has both errors lower (by more than ``margin``): how often it also
    has the higher return."""
    dominated = agree = 0
    contradictions = []
    for a, b in itertools.combinations(per_controller, 2):
        for ra, rb in zip(per_controller[a], per_controller[b]):
            assert ra["index"] == rb["index"], "the runs must cover the same episodes in the same order"
            if _dominates(ra, rb, margin):
                better, worse, mb_, mw = a, b, ra, rb
            elif _dominates(rb, ra, margin):
                better, worse, mb_, mw = b, a, rb, ra
            else:
                continue
            dominated += 1
            if mb_["return"] > mw["return"]:
                agree += 1
            elif len(contradictions) < 10:
                contradictions.append(f"{ra['case']} seed {ra['seed']}: {better} "
                                      f"({mb_['rms_cross_track_m']:.1f} m, {mb_['rms_speed_error_m_s']:.3f} m/s, return "
                                      f"{mb_['return']:.1f}) vs {worse} ({mw['rms_cross_track_m']:.1f} m, "
                                      f"{mw['rms_speed_error_m_s']:.3f} m/s, return {mw['return']:.1f})")
    return {"margin": margin, "dominated_pairs": dominated, "agreeing": agree,
            "agreement": agree / dominated if dominated else float("nan"), "contradictions": contradictions}


def mean_order_ok(rows: dict[str, dict[str, float]], margin: float = MARGIN) -> list[str]:
    """Pairs of controllers whose mean errors are both lower for one (by more than the fraction ``margin``, as in
    ``pairwise``: from a settled start two autopilots can differ by 0.3 % in an error, which no reward need rank),
    but whose mean return is not higher for it."""
    bad = []
    for a, b in itertools.permutations(rows, 2):
        ra, rb = rows[a], rows[b]
        if _dominates(ra, rb, margin) and not ra["return"] > rb["return"]:
            bad.append(f"{a} has both mean errors more than {margin:.0%} below {b}'s but mean return {ra['return']:.1f} "
                       f"<= {rb['return']:.1f}")
    return bad


def markdown(rows: dict[str, dict[str, float]], pairs: dict[str, Any], strict: dict[str, Any], suite: str, episodes: int,
             wall_s: float) -> str:
    lines = [f"Suite `{suite}`: {episodes} episodes per controller; errors after the settling time, means over episodes.",
             "",
             "| controller | RMS cross-track (m) | RMS speed error through the water (kn) | mean return | success | "
             "corridor exits | time over rated (s) |",
             "|---|---|---|---|---|---|---|"]
    for name, r in sorted(rows.items(), key=lambda kv: kv[1]["return"]):
        lines.append(f"| `{name}` | {r['rms_cross_track_m']:.1f} | {r['rms_speed_error_m_s'] / KNOT:.3f} | {r['return']:.1f} | "
                     f"{r['success']:.2f} | {r['corridor_exit']:.2f} | {r['cost']:.1f} |")
    lines.append("")
    for label, p in (("lower", strict), (f"more than {pairs['margin']:.0%} lower", pairs)):
        lines.append(f"Episode pairs where one controller has both errors {label}: {p['dominated_pairs']}; its return is "
                     f"also higher in {p['agreeing']} ({p['agreement']:.1%}).")
    lines[-1] += f" Run time {wall_s:.0f} s."
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.reward_ordering", description=__doc__.split("\n\n")[0])
    p.add_argument("--suite", default="day/haul", help="benchmark suite name (configs/benchmarks) or YAML path")
    p.add_argument("--controllers", default=",".join(CONTROLLERS), help="comma-separated controller names")
    p.add_argument("--json", action="store_true", help="print JSON instead of the Markdown table")
    args = p.parse_args(argv)
    suite = load_suite(args.suite)
    if suite.composite:  # the ordering compares returns of one reward on one env; a composite has several envs
        p.error(f"--suite: '{args.suite}' is a composite suite ({', '.join(suite.conditions)}): name one of its parts")
    names = [n.strip() for n in args.controllers.split(",") if n.strip()]
    t0 = time.perf_counter()
    runs = [run_controller(name, suite, one_ship_calls=0) for name in names]
    limits = time_limits(suite)
    probe = TrackKeepingVectorEnv(1, config=suite.env_config).core
    per_controller = {run.name: episode_rows(run, limits, suite, probe.speed, probe.corridor) for run in runs}
    wall = time.perf_counter() - t0
    rows = {name: summary(r) for name, r in per_controller.items()}
    pairs, strict = pairwise(per_controller), pairwise(per_controller, 0.0)
    bad = mean_order_ok(rows)
    if args.json:
        print(json.dumps({"suite": suite.config.name, "controllers": rows, "pairs": pairs, "pairs_strict": strict,
                          "mean_order_violations": bad, "wall_s": wall}, indent=2))
    else:
        print(markdown(rows, pairs, strict, suite.config.name, len(suite.episodes), wall))
        for line in bad + pairs["contradictions"]:
            print(f"  ! {line}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
