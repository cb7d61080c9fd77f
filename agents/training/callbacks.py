"""Training callbacks: the curves (TensorBoard + CSV) and validation on fixed seeds keeping the best model.

CurveLogger, every ``every_steps`` env-steps (PPO: once per rollout), from the training ships' finished
episodes (agents.training.wrappers.EpisodeMonitor): mean return, cost (s over rated torque), RMS cross-track
after the settling window, success, length, the multiplier lambda (PPO-Lagrangian) and the shield's
projection rate, into SB3's logger (TensorBoard under ``episode/``, ``constraint/``, ``shield/``) and one
row of ``curves.csv``.

ValidationCallback: every ``every_steps`` and at the end, the deterministic policy on the validation seeds
(agents.training.evaluation); ``eval/*`` to the logger, a row of ``eval.csv``, and the model with its
normaliser saved to ``best/`` whenever it beats the best so far (evaluation.better). On a training mixture each
environment is validated on its share of the seeds; the row and the choice of the best are over all of them, and
each environment's own means go to ``eval_by_env/<name>/*`` (and the result's ``by_env``).

The curves on a mixture add each environment's means to TensorBoard under ``episode_by_env/<name>/*``.

Checkpointer: every ``every_steps`` env-steps, a save of the run's state (agents.training.runfolder).

A resumed run (train.py --resume) hands each a ``Carry``: the CSV files are appended to, ``time_s`` goes on from
the training time before, the best validation so far stays the bar, and the periodic ones fire at the next
multiple of their period after the step count the run resumed at.
"""
from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from envs.config import EnvConfig
from ship.configbase import ConfigError

from .episodes import FIELDS, summarise
from ..residual import ResidualSpec
from .evaluation import better, validate_parts
from .wrappers import EpisodeMonitor, ShieldVecEnv

CURVE_COLUMNS = ("timesteps", "time_s", "steps_per_s", "episodes", *FIELDS, "lambda", "shield_rate")
EVAL_COLUMNS = ("timesteps", "time_s", "episodes", *FIELDS, "best")


@dataclass(frozen=True)
class Carry:
    """What a run carries into its callbacks: ``append`` to the CSV files (a resumed run), the training time
    before, s (``time_s`` goes on from it), and the best validation result so far and its step count."""

    append: bool = False
    elapsed_s: float = 0.0
    best: Optional[dict[str, float]] = None
    best_timesteps: int = 0


FRESH = Carry()


class CsvRows:
    """Append rows with fixed columns to a CSV file: a new file gets the header; with ``append`` an existing one
    (whose header must be ``columns``) is continued. ``count`` is the number of data rows in the file."""

    def __init__(self, path: Path, columns: tuple[str, ...], append: bool = False) -> None:
        self.path, self.columns = Path(path), columns
        self.count = 0
        if append and self.path.is_file():
            with open(self.path, newline="") as fh:
                rows = list(csv.reader(fh))
            if not rows or tuple(rows[0]) != columns:
                raise ConfigError(f"{self.path}: expected the columns {list(columns)} to append to, found "
                                  f"{rows[0] if rows else 'an empty file'}")
            self.count = len(rows) - 1
            return
        with open(self.path, "w", newline="") as fh:
            csv.writer(fh).writerow(columns)

    def write(self, row: dict[str, Any]) -> None:
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh).writerow([_fmt(row.get(c, "")) for c in self.columns])
        self.count += 1


def _fmt(v: Any) -> Any:
    return f"{v:.6g}" if isinstance(v, float) else v


class Periodic(BaseCallback):
    """Calls ``fire()`` whenever another ``every_steps`` env-steps have been made."""

    def __init__(self, every_steps: int) -> None:
        super().__init__()
        self.every = int(every_steps)
        self._next = self.every

    def _on_training_start(self) -> None:
        """The next firing: the first multiple of the period past the step count training starts at."""
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._next += self.every
            self.fire()
        return True

    def fire(self) -> None:
        raise NotImplementedError


class WallLimit(BaseCallback):
    """Stops training once it has run ``limit_s`` seconds (None: never); ``stopped`` says whether it did."""

    def __init__(self, limit_s: Optional[float]) -> None:
        super().__init__()
        self.limit_s, self.stopped = limit_s, False
        self._t0 = time.perf_counter()

    def _on_training_start(self) -> None:
        self._t0 = time.perf_counter()

    def _on_step(self) -> bool:
        if self.limit_s is not None and time.perf_counter() - self._t0 >= self.limit_s:
            self.stopped = True
            return False
        return True


class CurveLogger(Periodic):
    """Training curves from the monitor's finished episodes (module docstring)."""

    def __init__(self, monitor: EpisodeMonitor, path: Path, every_steps: int, shield: Optional[ShieldVecEnv] = None,
                 carry: Carry = FRESH) -> None:
        super().__init__(every_steps)
        self.monitor, self.rows = monitor, CsvRows(path, CURVE_COLUMNS, carry.append)
        self.shield, self.elapsed_s = shield, carry.elapsed_s
        self._t0 = self._t_last = time.perf_counter()
        self._steps_last = 0
        self.last: dict[str, float] = {}

    def _on_training_start(self) -> None:
        super()._on_training_start()
        self._t0 = self._t_last = time.perf_counter()
        self._steps_last = self.num_timesteps

    def fire(self) -> None:
        self.flush()

    def flush(self) -> None:
        """Write one row from the episodes finished since the last one (nothing if no step was made since)."""
        if self.num_timesteps == self._steps_last and self.last:
            return
        now = time.perf_counter()
        row: dict[str, Any] = {"timesteps": self.num_timesteps, "time_s": self.elapsed_s + now - self._t0,
                               "steps_per_s": (self.num_timesteps - self._steps_last) / max(now - self._t_last, 1e-9)}
        self._t_last, self._steps_last = now, self.num_timesteps
        episodes = self.monitor.drain()
        stats = summarise(episodes)
        row.update(stats)
        self._by_env(episodes)
        multiplier = getattr(self.model, "multiplier", None)
        if multiplier is not None:
            row["lambda"] = multiplier.value
        if self.shield is not None and self.shield.steps:
            row["shield_rate"] = self.shield.projections / self.shield.steps
            self.shield.projections = self.shield.steps = 0
        for key in (*FIELDS, "episodes"):
            if key in stats:
                self.logger.record(f"episode/{key}", stats[key])
        if "lambda" in row:
            self.logger.record("constraint/lambda_now", row["lambda"])
        if "shield_rate" in row:
            self.logger.record("shield/projection_rate", row["shield_rate"])
        self.logger.record("time/env_steps_per_s", row["steps_per_s"])
        self.rows.write(row)
        self.last = row

    def _by_env(self, episodes: list[dict[str, np.ndarray]]) -> None:
        """On a mixture, each environment's means of ``episodes`` to TensorBoard (``episode_by_env/<name>/*``); not to
        the console, whose table cuts keys at 36 characters (two entries' keys would clash, and SB3 refuses that)."""
        names = list(dict.fromkeys(self.monitor.ship_env))
        if len(names) < 2:
            return
        for name in names:
            own = [{k: e[k][e["env_config"] == name] for k in FIELDS} for e in episodes]
            stats = summarise(own)
            for key in (*FIELDS, "episodes"):
                if key in stats:
                    self.logger.record(f"episode_by_env/{name}/{key}", stats[key], exclude="stdout")


class ValidationCallback(Periodic):
    """Validation on fixed seeds; the best model and normaliser saved under ``best_dir`` (module docstring).
    ``parts``: (name, env config, seeds) of each environment validated (one, or a mixture's entries)."""

    def __init__(self, parts: Sequence[tuple[str, EnvConfig, list[int]]], every_steps: int, path: Path, best_dir: Path,
                 normalizer: Any, shield_margin: Optional[float], cost_limit: Optional[float], settle_s: float,
                 save: Callable[[Path], None], carry: Carry = FRESH, residual: Optional[ResidualSpec] = None) -> None:
        super().__init__(every_steps)
        self.residual = residual
        self.parts = [(name, config, list(seeds)) for name, config, seeds in parts]
        self.rows, self.best_dir = CsvRows(path, EVAL_COLUMNS, carry.append), Path(best_dir)
        self.normalizer, self.shield_margin, self.cost_limit, self.settle_s = normalizer, shield_margin, cost_limit, settle_s
        self.save, self.elapsed_s = save, carry.elapsed_s
        self._t0 = time.perf_counter()
        self.best: Optional[dict[str, float]] = carry.best
        self.best_timesteps = carry.best_timesteps
        self.history: list[dict[str, float]] = []

    def _on_training_start(self) -> None:
        super()._on_training_start()
        self._t0 = time.perf_counter()

    def fire(self) -> None:
        self.evaluate()

    def _on_training_end(self) -> None:
        if not self.history or self.history[-1]["timesteps"] != self.num_timesteps:
            self.evaluate()

    def evaluate(self) -> dict[str, float]:
        norm = self.normalizer.normalize_obs if self.normalizer is not None else None
        result = validate_parts(self._predict, self.parts, norm, self.shield_margin, self.settle_s, self.residual)
        result["timesteps"] = float(self.num_timesteps)
        is_best = better(result, self.best, self.cost_limit)
        if is_best:
            self.best, self.best_timesteps = result, self.num_timesteps
            self.best_dir.mkdir(parents=True, exist_ok=True)
            self.save(self.best_dir)
        for key in FIELDS:
            self.logger.record(f"eval/{key}", result[key])
        for name, stats in result.get("by_env", {}).items():
            for key in FIELDS:
                self.logger.record(f"eval_by_env/{name}/{key}", stats[key], exclude="stdout")  # as in _by_env
        self.rows.write({**result, "timesteps": self.num_timesteps, "time_s": self.elapsed_s + time.perf_counter() - self._t0,
                         "best": int(is_best)})
        self.history.append(result)
        return result

    def _predict(self, obs: np.ndarray) -> np.ndarray:
        return self.model.predict(obs, deterministic=True)[0]


class Checkpointer(Periodic):
    """Calls ``save()`` (a checkpoint of the run, agents.training.runfolder) every ``every_steps`` env-steps."""

    def __init__(self, every_steps: int, save: Callable[[], None]) -> None:
        super().__init__(every_steps)
        self.save = save

    def fire(self) -> None:
        self.save()
