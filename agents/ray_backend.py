"""Ray as the engine for scaling out: the benchmark's work units (one controller x one batch of episodes) as Ray
tasks (``evaluate.py --backend ray``), and training seeds as tasks (agents.training.ray_backend).

``init(address)`` starts a local cluster by default (``ray.init()``: as many CPUs as the machine has) or joins
the cluster at ``address``. A benchmark task runs exactly what the local runner runs for that batch
(agents.runner, ``Suite.batches``: its own vector env of its part's config in a composite suite, the controller
built afresh, the same seeds and weather), so every metric is
the local backend's; only wall-clock figures (decision times, wall_s) differ. The driver merges the batches of
each controller in suite order, as the local runner does. Ray is an optional extra (``pip install .[ray]``);
without it ``--backend ray`` fails with an ImportError saying so.
"""
from __future__ import annotations

import os
import time
from typing import Any, Optional, Sequence

from .numerics import PORTABLE_SIMD
from .runner import ControllerRun, _run_batch, check_controllers, episode_bar, probe_one_ship
from .suite import Episode, Suite
from .registry import LoadedSpec


def require_ray():
    """The ray module, or an ImportError saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise ImportError("--backend ray needs Ray: pip install 'trawlgym[ray]'") from exc
    return ray


def init(address: Optional[str] = None):
    """ray.init on ``address`` (None: a local cluster), once per process; returns the module. The workers get this
    process's SIMD settings (agents.numerics.PORTABLE_SIMD, as evaluate.py sets them), so a cluster's episodes run
    on the same kernels as local ones."""
    ray = require_ray()
    if not ray.is_initialized():
        env_vars = {name: os.environ[name] for name in PORTABLE_SIMD if name in os.environ}
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False,
                 runtime_env={"env_vars": env_vars} if env_vars else None)
    return ray


def run_batch(loaded: LoadedSpec, suite: Suite, batch: Sequence[Episode], progress: Optional[Any] = None) -> ControllerRun:
    """One controller over one batch of episodes, as the local runner runs it (a Ray task's or a worker's body);
    ``progress``: a queue that gets the fractions of episodes done as the ships step (agents.process_backend)."""
    run = ControllerRun(loaded.name, loaded.spec.description)
    t0 = time.perf_counter()
    _run_batch(loaded, suite, list(batch), run, progress.put if progress is not None else (lambda k: None))
    run.wall_s = time.perf_counter() - t0
    return run


def merge(parts: Sequence[ControllerRun]) -> ControllerRun:
    """The batches of one controller joined in order (episodes, counters, messages, diagnostics, timings)."""
    out = ControllerRun(parts[0].name, parts[0].description)
    for part in parts:
        out.episodes.extend(part.episodes)
        out.decision_s.extend(part.decision_s)
        out.act_errors += part.act_errors
        out.act_calls += part.act_calls
        out.messages.extend(m for m in part.messages if m not in out.messages)
        for key, value in part.diagnostics.items():
            out.diagnostics[key] = out.diagnostics.get(key, 0.0) + value
        out.wall_s += part.wall_s
    return out


def run_benchmark_ray(names: Sequence[str], suite: Suite, address: Optional[str] = None,
                      progress: bool = True) -> list[ControllerRun]:
    """agents.runner.run_benchmark on Ray: every (controller, batch) a task, results merged per controller."""
    specs = check_controllers(names, suite)
    ray = init(address)
    task = ray.remote(num_cpus=1)(run_batch)
    units = suite.batches()  # the local runner's work units, in its order (a composite: batches within each part)
    part_refs = {}
    for part, _ in units:
        if id(part) not in part_refs:
            part_refs[id(part)] = ray.put(part)
    batches = [(part_refs[id(part)], batch) for part, batch in units]
    refs = {(i, j): task.remote(spec, part_ref, batch) for i, spec in enumerate(specs)
            for j, (part_ref, batch) in enumerate(batches)}
    pending = list(refs.values())  # the bar moves per finished task here (a task does not report as it steps)
    with episode_bar(len(names) * len(suite.episodes), progress) as bar:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            bar.update(sum(len(r.episodes) for r in ray.get(done)))
    runs = [merge([ray.get(refs[(i, j)]) for j in range(len(batches))]) for i in range(len(specs))]
    for spec, run in zip(specs, runs):  # the one-ship timing probe in the driver, as the local runner does it
        run.one_ship_decision_s, run.one_ship_error = probe_one_ship(spec, suite)
    return runs
