"""Solve time of the MPC on this machine: one sample = observer update + one real-time iteration + commands.

    python -m agents.mpc_bench --json [--config mpc] [--episodes 4] [--steps 300]

It steers through the agents interface (agents.mpc_controller on the vector env), so it lives in ``agents``, the
layer above ``mpc`` and ``envs`` (docs/ARCHITECTURE.md).

The MPC steers ``episodes`` trawlers (one at a time, each its own ShipMpc) in the track-keeping environment,
BF 6-9 in turn with wind, waves and current from the starboard beam (gusty wind: the hardest case for the
observer), for ``steps`` control intervals of 1 s each. Every sample after the episode's first is timed
(``ShipMpc.last_sample_s``: the observer, the references, the shift, the SQP step with HPIPM, the commands);
the first sample of an episode is the cold start (IPOPT) and is reported apart. JSON keys: solve_ms_median,
solve_ms_p99, solve_ms_max (wall clock), cpu_ms_median, cpu_ms_p99 (the calling thread's CPU time: what the sample costs
when other processes compete for the cores; with ``solver.shooting_threads: 2`` the worker thread's share is left out), failures (QP failures + timeouts + caught errors, i.e. fallbacks), samples,
horizon_s, intervals, interval_s, control_interval_s, cold_start_s_median, build_s, load_average (the
machine's 1-minute load at the start and at the end: other processes share the cores), cpu_steal_fraction (the share of
the CPUs' time a hypervisor gave other guests meanwhile, /proc/stat; null off Linux).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np


def cpu_times() -> tuple[float, float] | None:
    """(steal, total) jiffies of all CPUs since boot from /proc/stat, None where there is none (not Linux)."""
    try:
        with open("/proc/stat") as f:
            fields = [float(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return (fields[7] if len(fields) > 7 else 0.0), sum(fields[:8])


def steal_fraction(start: tuple[float, float] | None, end: tuple[float, float] | None) -> float | None:
    """The share of the CPUs' time the hypervisor gave to other guests between two ``cpu_times`` (a virtual machine's
    noisy neighbours: the load average does not show it, yet every figure of the bench slows with it)."""
    if start is None or end is None or end[1] <= start[1]:
        return None
    return (end[0] - start[0]) / (end[1] - start[1])


def run(config: str = "mpc", episodes: int = 4, steps: int = 300, seed: int = 0) -> dict:
    """Run the benchmark; returns the JSON-ready figures (see the module docstring)."""
    from envs.vector import TrackKeepingVectorEnv

    from .base import ControllerContext, instrument_info, reset_instruments
    from .mpc_controller import MPCController

    load_start, cpu_start = os.getloadavg()[0], cpu_times()
    scenarios = ["bf6", "bf7", "bf8", "bf9"]
    times, cpu, cold, failures, samples = [], [], [], 0, 0
    causes = {"qp_failures": 0, "timeouts": 0, "errors": 0}
    statuses: dict = {}
    build_s = None
    for k in range(episodes):
        scenario = scenarios[k % len(scenarios)]
        env = TrackKeepingVectorEnv(1, config="trackkeeping", time_limit_s=float(steps) + 1.0)
        obs, _ = env.reset(seed=seed + k, options={"weather": {"scenario": scenario, "wind_from_deg": 90.0,
                                                               "wave_from_deg": 90.0, "current_from_deg": 90.0}})
        ctx = ControllerContext.from_env(env)
        started = time.perf_counter()
        ctl = MPCController(ctx, {"config": config}, "<agents.mpc_bench>")
        if build_s is None:
            build_s = time.perf_counter() - started
        ctl.reset(1)
        info = reset_instruments(env)
        ship = ctl.ships[0]
        for step in range(steps):
            actions = ctl.act(obs, info)
            if step == 0:
                cold.append(ship.last_sample_s)
            else:
                times.append(ship.last_sample_s)
                cpu.append(ship.last_sample_cpu_s)
            obs, _, terminated, truncated, step_info = env.step(actions)
            info = instrument_info(step_info)
            if terminated[0] or truncated[0]:
                break
        d = ship.diagnostics()
        failures += int(d["fallbacks"])
        samples += int(d["samples"])
        causes["qp_failures"] += int(d["failures"])
        causes["timeouts"] += int(d["timeouts"])
        causes["errors"] += int(d["errors"])
        for status, count in ship.planner.counters.statuses.items():
            statuses[status] = statuses.get(status, 0) + count
    ms, cpu_ms = 1e3 * np.asarray(times), 1e3 * np.asarray(cpu)
    cfg = ctl.config
    return {
        "solve_ms_median": float(np.median(ms)),
        "solve_ms_p99": float(np.percentile(ms, 99)),
        "solve_ms_max": float(ms.max()),
        "cpu_ms_median": float(np.median(cpu_ms)),
        "cpu_ms_p99": float(np.percentile(cpu_ms, 99)),
        "failures": failures,
        **causes,
        "qp_statuses": statuses,
        "samples": samples,
        "horizon_s": cfg.horizon_s,
        "intervals": cfg.intervals,
        "interval_s": cfg.interval_s,
        "interval_lengths_s": [round(t, 6) for t in cfg.interval_lengths],
        "control_interval_s": ctx.dt,
        "cold_start_s_median": float(np.median(cold)),
        "build_s": build_s,
        "config": cfg.name,
        "load_average": [load_start, os.getloadavg()[0]],
        "cpu_steal_fraction": steal_fraction(cpu_start, cpu_times()),
        "cpu_count": os.cpu_count(),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.mpc_bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default="mpc", help="MPC config name (configs/mpc/) or YAML path")
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--steps", type=int, default=300, help="control intervals per episode")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.steps < 2:
        parser.error("--episodes must be >= 1 and --steps >= 2")
    figures = run(args.config, args.episodes, args.steps, args.seed)
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:22s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
