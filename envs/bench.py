"""Throughput of the environments: env-steps per second, weather and gusts on.

    python -m envs.bench --json

``single_steps_per_s``: ``gym.make("trawlgym/TrackKeeping-v0")`` (with gymnasium's default wrappers:
OrderEnforcing and the passive env checker), one ship, stepped with uniform random actions in
[-1.2, 1.2] (so clipping is exercised), reset whenever an episode ends. ``vector_steps_per_s``:
``TrackKeepingVectorEnv`` with N = 1024 ships (NEXT_STEP autoreset), the same kind of actions; one
env-step is one ship advanced one control interval (1 s). ``sb3_steps_per_s``: the SB3 adapter at the same
N (its per-ship info dicts are SB3's interface). Actions are drawn before timing, so the figures are the
environments' own cost. The default config is BF 6-9 with gusty wind (NPD spectrum, 200 harmonics per
ship), waves and current, random directions.

``render_ms_cpu_median`` / ``render_ms_wall_median``: ``render()`` of the haul-turn preset in ``rgb_array`` mode
after each of RENDER_FRAMES steps: the median CPU time of a frame (process time: what drawing costs) and its
median wall time (what a recording waits; it grows with the machine's load), in milliseconds. The README's one
render figure is this, with the load average beside it (no test times the renderer: issue 21).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Callable

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from envs.sb3 import TrackKeepingSB3VecEnv
from envs.vector import TrackKeepingVectorEnv

ENV_ID = "trawlgym/TrackKeeping-v0"


def _timed(step: Callable[[int], None], per_call: int, min_time: float) -> float:
    """Env-steps per second of ``step(k)`` (``per_call`` env-steps each), timed over at least ``min_time`` s."""
    step(0)  # warm-up
    calls, start = 0, time.perf_counter()
    while True:
        for _ in range(50):
            step(calls)
            calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time:
            return calls * per_call / elapsed


NUM_ENVS = 1024  # ships of the vector and SB3 figures (the README's N)
MIN_TIME_S = 3.0  # seconds each figure is timed over
ACTION_SPREAD = 1.2  # random actions in [-1.2, 1.2]: about 1 in 6 components is clipped (and counted)
SEED = 0  # one fixed seed: the same episodes and actions in every run


def workload(shape: tuple[int, ...], seed: int = SEED) -> np.ndarray:
    """Random actions drawn before timing: float32 uniform in [-ACTION_SPREAD, ACTION_SPREAD], of ``shape``
    (bank of actions, then the action space's shape); the benchmark cycles through the bank."""
    return np.random.default_rng(seed).uniform(-ACTION_SPREAD, ACTION_SPREAD, shape).astype(np.float32)


def single_steps_per_s(min_time: float, seed: int = SEED) -> float:
    env = gym.make(ENV_ID)
    env.reset(seed=seed)
    actions = workload((4096, *env.action_space.shape), seed)

    def step(k: int) -> None:
        _, _, terminated, truncated, _ = env.step(actions[k % len(actions)])
        if terminated or truncated:
            env.reset()

    return _timed(step, 1, min_time)


def vector_steps_per_s(n: int, min_time: float, seed: int = SEED) -> float:
    venv = TrackKeepingVectorEnv(n)
    venv.reset(seed=seed)
    actions = workload((16, *venv.action_space.shape), seed)
    return _timed(lambda k: venv.step(actions[k % len(actions)]), n, min_time)


def sb3_steps_per_s(n: int, min_time: float, seed: int = SEED) -> float:
    venv = TrackKeepingSB3VecEnv(n)
    venv.seed(seed)
    venv.reset()
    actions = workload((16, n, *venv.action_space.shape), seed)
    return _timed(lambda k: venv.step(actions[k % len(actions)]), n, min_time)


RENDER_ENV_ID = "trawlgym/TrackKeeping-HaulTurn-v0"
RENDER_FRAMES = 40


def render_ms(frames: int = RENDER_FRAMES, seed: int = SEED) -> tuple[float, float]:
    """Median (CPU, wall) milliseconds of one rgb_array frame, a step between frames (module docstring)."""
    env = gym.make(RENDER_ENV_ID, render_mode="rgb_array")
    env.reset(seed=seed)
    env.render()  # the first frame builds the figure and its cached background
    action = np.array([0.5, 0.0, 0.0, 0.5], np.float32)
    cpu, wall = [], []
    for _ in range(frames):
        env.step(action)
        c0, w0 = time.process_time(), time.perf_counter()
        env.render()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    env.close()
    return 1e3 * float(np.median(cpu)), 1e3 * float(np.median(wall))


def run(n: int = NUM_ENVS, min_time: float = MIN_TIME_S, render_frames: int = RENDER_FRAMES) -> dict:
    render_cpu, render_wall = render_ms(render_frames)
    return {
        "env_id": ENV_ID,
        "single_steps_per_s": single_steps_per_s(min_time),
        "vector_steps_per_s": vector_steps_per_s(n, min_time),
        "sb3_steps_per_s": sb3_steps_per_s(n, min_time),
        "render_ms_cpu_median": render_cpu,
        "render_ms_wall_median": render_wall,
        "num_envs": n,
        "weather": "BF 6-9, gusty wind (npd, 200 harmonics), waves, current, random directions",
        "cpu_count": os.cpu_count(),
    }


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m envs.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--num-envs", type=int, default=NUM_ENVS, help=f"ships of the vector env (default {NUM_ENVS})")
    p.add_argument("--min-time", type=float, default=MIN_TIME_S, help="seconds to time each figure over")
    p.add_argument("--render-frames", type=int, default=RENDER_FRAMES,
                   help=f"frames the render figures are the median of (default {RENDER_FRAMES})")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.num_envs < 1 or args.min_time <= 0:
        print("error: --num-envs must be >= 1 and --min-time > 0", file=sys.stderr)
        return 2
    if args.render_frames < 1:
        print(f"error: --render-frames must be >= 1, got {args.render_frames}", file=sys.stderr)
        return 2
    result = run(args.num_envs, args.min_time, args.render_frames)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            shown = (f"{value:,.0f}" if key.endswith("_per_s") else f"{value:.1f}") if isinstance(value, float) else value
            print(f"{key:22s} {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
