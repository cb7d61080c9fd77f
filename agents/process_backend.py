"""The benchmark on local worker processes (``evaluate.py --jobs N``): the work units of agents.ray_backend (one
controller x one batch of episodes) run in a pool of ``N`` spawned processes, so the main job uses both cores of a
2-core machine.

Every unit runs exactly what the local runner runs for that batch (agents.runner ``_run_batch``: its own vector env,
the controller built afresh, the same seeds and weather), so every metric is the in-process runner's; only the
wall-clock figures (decision times, wall_s) differ, since two workers share the machine. Processes are spawned, never
forked: the compiled step functions use OpenMP, which is not fork-safe. Each worker runs torch on one thread.
"""
from __future__ import annotations

import multiprocessing
import queue
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Sequence

from .ray_backend import merge, run_batch
from .runner import ControllerRun, check_controllers, episode_bar, probe_one_ship
from .suite import Suite


def _worker_init() -> None:
    """One torch thread per worker (the workers already fill the cores; torch's own threads would fight them)."""
    try:
        import torch
    except ImportError:
        return
    torch.set_num_threads(1)


def _drain(done_queue: Any) -> float:
    """The sum of the episode fractions waiting in ``done_queue`` (emptied)."""
    total = 0.0
    while True:
        try:
            total += done_queue.get_nowait()
        except queue.Empty:
            return total


def run_benchmark_processes(names: Sequence[str], suite: Suite, jobs: int, progress: bool = True) -> list[ControllerRun]:
    """agents.runner.run_benchmark on ``jobs`` worker processes: every (controller, batch) a task, results merged per
    controller in suite order; then each controller's one-ship timing probe in this process, as the local runner
    does it."""
    if jobs < 1:
        raise ValueError(f"--jobs: expected a positive number of worker processes, got {jobs}")
    specs = check_controllers(names, suite)
    units = suite.batches()
    results: dict[tuple[int, int], ControllerRun] = {}
    context = multiprocessing.get_context("spawn")
    with context.Manager() as manager, \
            ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_init) as pool, \
            episode_bar(len(names) * len(suite.episodes), progress) as bar:
        done_queue = manager.Queue()  # the workers' episode fractions as their ships step
        futures = {pool.submit(run_batch, spec, part, batch, done_queue): (i, j)
                   for i, spec in enumerate(specs) for j, (part, batch) in enumerate(units)}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            bar.update(_drain(done_queue))
            for future in finished:
                run = future.result()
                results[futures[future]] = run
                bar.set_postfix_str(run.name)
        bar.update(_drain(done_queue))
    runs = [merge([results[(i, j)] for j in range(len(units))]) for i in range(len(specs))]
    for spec, run in zip(specs, runs):
        run.one_ship_decision_s, run.one_ship_error = probe_one_ship(spec, suite)
    return runs


__all__ = ["run_benchmark_processes"]
