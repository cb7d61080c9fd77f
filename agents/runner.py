"""The benchmark runner: named controllers over a suite's episodes, many ships stepped at once.

For each controller, the suite's episodes (agents.suite: scenario x direction x seed, the same for every
controller) are run in batches of up to ``max_batch`` ships in one ``TrackKeepingVectorEnv`` (a composite suite:
batches within each part, each in an env of that part's config, parts in order; ``Suite.batches``): every ship is
reset with its seed and its fixed weather (``reset(options={"weather": [...]})``), the controller gets
``reset(n, seeds)`` and then, every step, the observation and the instrument info (agents.base), and the
batch steps until every episode in it has ended (ships whose episode ended are reset by the env's autoreset
and ignored from then on). The runner records each episode's trajectory from the step info and the env's
state (ground truth: the evaluation may see what the controller may not) and computes the metrics of
agents.metrics.

Nothing silent (DESIGN principle 6): an exception inside ``act``, or actions of the wrong shape or not finite,
is counted per controller with its first messages; that step applies the previous actions (zeros at the
start) and the evaluation goes on. A controller's own counters (``diagnostics()``) are collected per batch.

Decision times, two figures per controller (neither enters any other metric, nor the determinism of a run):
* per ship in a batch (``ControllerRun.decision_s``, each episode's per-step array; the per-episode metrics
  ``decision_ms_median``/``_p99``): the controller's own per-ship time if it keeps ``last_decision_s`` (the MPC:
  each ship's solve; a learned policy: the batched forward pass / N), else the wall time of the batched ``act``
  call / N. A batched forward pass divided by the batch size is far below what one ship costs alone.
* one ship per call (``ControllerRun.one_ship_decision_s``, ``probe_one_ship``): after the batches, the controller is
  built afresh on a ``TrackKeepingVectorEnv(1)`` of the suite's first work unit's config and steps one ship
  through the suite's first episode; the wall time of each of up to ``ONE_SHIP_CALLS`` ``act`` calls, the same
  definition for every controller. The probe has its own env and controller: it changes nothing the batches
  recorded (act calls, errors, diagnostics and wall_s are the batches' alone).
"""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence

import numpy as np

from envs.vector import TrackKeepingVectorEnv
from ship.model import IDX

from .base import ControllerContext, instrument_info, reset_instruments
from .metrics import SERIES, Trajectory, episode_metrics
from .registry import LoadedSpec, load_spec, make
from .suite import Episode, Suite

MAX_MESSAGES = 5
ONE_SHIP_CALLS = 200  # act calls of the one-ship probe (fewer if the episode ends first); 200 keeps the first
# call (an MPC's cold start) at 0.5 %, below the p99's 1 %


@dataclass
class EpisodeResult:
    episode: Episode
    metrics: dict[str, float]
    trajectory: Trajectory
    north_m: np.ndarray  # position of midships over the steps (m), for the trajectory plots
    east_m: np.ndarray
    along_m: np.ndarray  # along-track position on the track (m)


@dataclass
class ControllerRun:
    """One controller over a suite: per-episode results, error counts and messages, diagnostics, timings."""

    name: str
    description: str
    episodes: list[EpisodeResult] = field(default_factory=list)
    act_errors: int = 0  # act calls that raised or returned bad actions (each affects every ship of its batch)
    act_calls: int = 0
    messages: list[str] = field(default_factory=list)
    diagnostics: dict[str, float] = field(default_factory=dict)
    decision_s: list[np.ndarray] = field(default_factory=list)  # per episode, per step: s per ship in a batch
    wall_s: float = 0.0  # the batches (not the one-ship probe)
    one_ship_decision_s: np.ndarray = field(default_factory=lambda: np.zeros(0))  # the probe's act calls (s); empty: no probe
    one_ship_error: Optional[str] = None  # the exception that ended the probe early, if any

    def note(self, message: str) -> None:
        self.act_errors += 1
        if len(self.messages) < MAX_MESSAGES and message not in self.messages:
            self.messages.append(message)


def _checked(actions: Any, n: int, dim: int) -> np.ndarray:
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != (n, dim):
        raise ValueError(f"act returned shape {a.shape}, expected ({n}, {dim})")
    if not np.isfinite(a).all():
        raise ValueError(f"act returned non-finite actions ({int(np.count_nonzero(~np.isfinite(a)))} components)")
    return a


class _Recorder:
    """Per-step arrays of a batch, kept for the ships whose episode is still running."""

    FIELDS = SERIES + ("north_m", "east_m", "along_m")  # the Trajectory's series and the ship's position
    FROM_STEP_INFO = ("time_s", "cross_track_m", "gear_cross_track_m", "ship_cross_track_m", "speed_through_water_m_s",
                      "trawl_speed_m_s", "shaft_torque_ratio", "engine_load_ratio", "overload_integral_s",
                      "thruster_power_ratio", "thruster_power_kw", "cost")  # the FIELDS the step info gives as they are

    def __init__(self, n: int) -> None:
        self.rows: dict[str, list[np.ndarray]] = {f: [] for f in self.FIELDS}
        self.alive: list[np.ndarray] = []

    def add(self, alive: np.ndarray, values: dict[str, np.ndarray]) -> None:
        self.alive.append(alive.copy())
        for f in self.FIELDS:
            self.rows[f].append(np.asarray(values[f], dtype=np.float64).copy())

    def ship(self, i: int) -> dict[str, np.ndarray]:
        mask = np.array([a[i] for a in self.alive], dtype=bool)
        return {f: np.array([r[i] for r in self.rows[f]])[mask] for f in self.FIELDS}


class EpisodeProgress:
    """Episodes done, in fractions, reported as the ships step (so a progress bar moves with the work, not per
    batch): a ship counts 1/max_steps of an episode each step it runs and the rest of its 1 when its episode ends.
    ``report(k)`` gets the fractions done since the last report, at least ``every`` of an episode at a time."""

    def __init__(self, n: int, max_steps: int, report: Callable[[float], None], every: float = 0.25) -> None:
        self.credit = np.zeros(n)
        self.share = 1.0 / max(int(max_steps), 1)
        self.report, self.every, self.pending = report, every, 0.0

    def step(self, running: np.ndarray, ended: np.ndarray) -> None:
        """One step of the ships ``running`` (before the step), of which ``ended`` finished their episode in it."""
        add = np.where(running, np.minimum(self.share, 1.0 - self.credit), 0.0)
        add[ended] = 1.0 - self.credit[ended]
        self.credit += add
        self.pending += float(add.sum())
        if self.pending >= self.every or ended.any():
            self.report(self.pending)
            self.pending = 0.0


def episode_bar(total: int, enabled: bool = True):
    """The benchmark's progress bar (tqdm) over ``total`` episodes, updated in fractions of an episode."""
    from tqdm.auto import tqdm

    class EpisodeBar(tqdm):
        def update(self, n: float = 1) -> None:  # the fractions' float sum may pass the total by a rounding
            super().update(min(n, self.total - self.n))

    return EpisodeBar(total=total, desc="episodes", disable=not enabled, leave=False,
                      bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total} [{elapsed}<{remaining}{postfix}]")


def _run_batch(loaded: LoadedSpec, suite: Suite, batch: Sequence[Episode], run: ControllerRun,
               on_progress: Callable[[float], None]) -> None:
    """Run ``batch`` with the controller into ``run``; ``on_progress(k)``: k more episodes done (fractions:
    EpisodeProgress)."""
    n = len(batch)
    venv = TrackKeepingVectorEnv(n, config=suite.env_config)
    ctx = ControllerContext.from_env(venv)
    controller = make(loaded, ctx)
    seeds = [e.seed for e in batch]
    obs, reset_info = venv.reset(seed=seeds, options={"weather": [e.weather for e in batch],
                                                      "mirror_start": [e.mirror_start for e in batch]})
    settled = np.asarray(reset_info.get("settled", np.ones(n, dtype=bool)), dtype=bool)
    controller.reset(n, seeds)
    core = venv.core
    info = reset_instruments(venv)
    rudder0 = core.state[:, IDX["delta"]].copy()
    previous = np.zeros((n, ctx.act_dim))
    alive = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    exited = np.zeros(n, dtype=bool)
    clipped = np.zeros(n, dtype=np.int64)
    rec = _Recorder(n)
    limit = core.max_episode_steps + 2
    progress = EpisodeProgress(n, core.max_episode_steps, on_progress)
    for _ in range(limit):
        t0 = time.perf_counter()
        try:
            actions = _checked(controller.act(obs, info), n, ctx.act_dim)
        except Exception as exc:  # counted and reported, never silent (DESIGN principle 6)
            where = traceback.extract_tb(exc.__traceback__)[-1]
            run.note(f"{type(exc).__name__}: {exc} ({where.filename}:{where.lineno})")
            actions = previous
        elapsed = time.perf_counter() - t0
        run.act_calls += 1
        per_ship = controller.last_decision_s
        decision = (np.asarray(per_ship, dtype=np.float64) if per_ship is not None and np.shape(per_ship) == (n,)
                    else np.full(n, elapsed / n))
        previous = actions
        obs, reward, terminated, truncated, step_info = venv.step(actions)
        state = core.state
        frame = ctx.track.frame(core.segment, state[:, IDX["x"]], state[:, IDX["y"]])
        gear_n, gear_e = state[:, IDX["gear_x"]], state[:, IDX["gear_y"]]
        rec.add(alive, {
            **{key: step_info[key] for key in rec.FROM_STEP_INFO}, "reward": reward, "decision_s": decision,
            "rudder_rad": state[:, IDX["delta"]], "north_m": state[:, IDX["x"]], "east_m": state[:, IDX["y"]],
            "along_m": frame["along"], "gear_north_m": gear_n, "gear_east_m": gear_e,
            "gear_along_m": ctx.track.frame(core.gear_segment, gear_n, gear_e)["along"]})  # the gear on its own leg
        ended = alive & (terminated | truncated)
        progress.step(alive, ended)
        if ended.any():
            success[ended] = np.asarray(step_info["is_success"])[ended]
            exited[ended] = np.asarray(step_info["corridor_exit"])[ended]
            clipped[ended] = np.asarray(step_info["clipped_actions_total"])[ended]
            alive &= ~ended
            controller.end_episodes(~alive)
        if not alive.any():
            break
        info = instrument_info(step_info)
    else:
        raise RuntimeError(f"{loaded.name}: {int(alive.sum())} episodes did not end within {limit} steps")
    for key, value in controller.diagnostics().items():
        run.diagnostics[key] = run.diagnostics.get(key, 0.0) + float(value)
    model = ctx.model
    rated = model.thruster.rated_power if model.thruster is not None else 0.0
    for i, episode in enumerate(batch):
        r = rec.ship(i)
        tr = Trajectory(**{f: r[f] for f in SERIES}, rudder0_rad=float(rudder0[i]), success=bool(success[i]),
                        corridor_exit=bool(exited[i]), clipped_actions=int(clipped[i]), settled_start=bool(settled[i]))
        metrics = episode_metrics(tr, ctx.speed, suite.config.settle_s, ctx.dt, rated, suite.config.steady_s)
        run.episodes.append(EpisodeResult(episode, metrics, tr, r["north_m"], r["east_m"], r["along_m"]))
        run.decision_s.append(r["decision_s"])


def probe_one_ship(loaded: LoadedSpec, suite: Suite, calls: int = ONE_SHIP_CALLS) -> tuple[np.ndarray, Optional[str]]:
    """Decision time with one ship per call: the wall time (s) of each of up to ``calls`` ``act`` calls of the
    controller built afresh on a ``TrackKeepingVectorEnv(1)`` of the suite's first work unit's env config, the ship
    stepping the suite's first episode (its seed and weather; fewer calls if that episode ends first). Returns the
    times and the message of an exception that ended the probe (None if none); a call that raised is not timed."""
    part, batch = suite.batches()[0]
    episode = batch[0]
    venv = TrackKeepingVectorEnv(1, config=part.env_config)
    ctx = ControllerContext.from_env(venv)
    controller = make(loaded, ctx)
    obs, _ = venv.reset(seed=[episode.seed], options={"weather": [episode.weather], "mirror_start": [episode.mirror_start]})
    controller.reset(1, [episode.seed])
    info = reset_instruments(venv)
    times: list[float] = []
    error = None
    for _ in range(calls):
        t0 = time.perf_counter()
        try:
            actions = controller.act(obs, info)
            elapsed = time.perf_counter() - t0
            actions = _checked(actions, 1, ctx.act_dim)
        except Exception as exc:  # reported with the probe's figures, never silent
            where = traceback.extract_tb(exc.__traceback__)[-1]
            error = f"{type(exc).__name__}: {exc} ({where.filename}:{where.lineno})"
            break
        times.append(elapsed)
        obs, _, terminated, truncated, step_info = venv.step(actions)
        if terminated[0] or truncated[0]:
            break
        info = instrument_info(step_info)
    venv.close()
    return np.array(times, dtype=np.float64), error


def run_controller(name: str, suite: Suite, on_progress: Callable[[float], None] = lambda k: None,
                   one_ship_calls: int = ONE_SHIP_CALLS) -> ControllerRun:
    """Run the controller ``name`` (configs/agents name, YAML path or policy folder) over every episode of
    ``suite`` (``on_progress(k)``: k more episodes done, in fractions as the ships step), then time it with one
    ship per call (``probe_one_ship``; ``one_ship_calls=0``: no probe)."""
    loaded = load_spec(name)
    run = ControllerRun(loaded.name, loaded.spec.description)
    t0 = time.perf_counter()
    for part, batch in suite.batches():
        _run_batch(loaded, part, batch, run, on_progress)
    run.wall_s = time.perf_counter() - t0
    if one_ship_calls > 0:
        run.one_ship_decision_s, run.one_ship_error = probe_one_ship(loaded, suite, one_ship_calls)
    return run


def check_controllers(names: Sequence[str], suite: Suite) -> list[LoadedSpec]:
    """Load every controller's spec and build it once on each distinct environment of the suite (a composite
    suite's parts may differ in vessel and track), before anything runs, so a bad name, a bad params key or a
    missing dependency fails at once with its file and key (not after minutes)."""
    configs = {}
    for part in suite.parts or (suite,):
        configs.setdefault(part.env_config.model_dump_json(), part.env_config)
    contexts = [ControllerContext.from_env(TrackKeepingVectorEnv(1, config=c)) for c in configs.values()]
    specs = []
    for name in names:
        loaded = load_spec(name)
        for ctx in contexts:
            make(loaded, ctx)
        specs.append(loaded)
    return specs


def run_benchmark(names: Sequence[str], suite: Suite, progress: bool = True,
                  one_ship_calls: int = ONE_SHIP_CALLS) -> list[ControllerRun]:
    """Run every named controller over the suite (checked first), with a progress bar over episodes that moves
    as the ships step; each then timed with one ship per call (``run_controller``)."""
    check_controllers(names, suite)
    runs = []
    with episode_bar(len(names) * len(suite.episodes), progress) as bar:
        for name in names:
            bar.set_postfix_str(name)
            runs.append(run_controller(name, suite, bar.update, one_ship_calls))
    return runs
