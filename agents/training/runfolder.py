"""A run folder's life-cycle: taking a new one, checkpoints, where a resume starts, and what config.yaml says ran.

    RUN/checkpoints/latest/   model.zip, vecnormalize.pkl, best/ (the best model so far), replay_buffer.pkl
                              (SAC/TD3 with checkpoint.replay_buffer) and state.json, replaced at each checkpoint

state.json: ``timesteps`` (env-steps made), ``wall_s`` (training time so far, s), ``best_timesteps`` and
``best_validation``, ``rows`` (the data rows of curves.csv, eval.csv and monitor.csv at the checkpoint),
``replay_buffer`` (whether one was saved) and ``segments`` (one per train.py invocation: command, start and end
timesteps, wall_s, git revision). A checkpoint is written into ``latest.tmp`` and renamed into place, so a kill
leaves the previous one whole (``latest.old`` if it came between the two renames).

A new run's folder must be missing or empty (``check_new_run_folder``); ``--overwrite`` replaces a run folder
(one with config.yaml and command.txt), never another folder. A resume (``find_resume_point``) starts from the
checkpoint, or from a finished run written before checkpoints existed (model.zip, vecnormalize.pkl and
summary.json at the top, its CSVs taken as they are); ``restore_files`` cuts the CSVs back to the checkpoint's
rows (a killed run wrote past its last checkpoint) and puts the checkpoint's best/ back.
"""
from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

import yaml

from ship.configbase import ConfigError

MODEL_FILE, NORMALIZER_FILE = "model.zip", "vecnormalize.pkl"
POLICY_FILES = (MODEL_FILE, NORMALIZER_FILE)
CHECKPOINTS, STATE_FILE, REPLAY_FILE, BEST = "checkpoints", "state.json", "replay_buffer.pkl", "best"
HEADER_LINES = {"curves.csv": 1, "eval.csv": 1, "monitor.csv": 2}  # lines before the data rows
RUN_MARKERS = ("config.yaml", "command.txt")
EXPORTED_MARKER = "selected.txt"  # agents.training.export writes it into a policy folder
RESUME_OVERRIDES = ("timesteps", "wall_limit_s")  # the config keys a resume may change: the total, this invocation's limit
STATUS = {"running": "in progress (the count of the last checkpoint)", "finished": "finished",
          "wall_limit": "stopped by the wall limit (wall_limit_s)", "callback": "stopped by a callback"}


def is_run_folder(folder: Path) -> bool:
    """Whether ``folder`` was written by train.py (it holds config.yaml and command.txt)."""
    return all((folder / name).is_file() for name in RUN_MARKERS)


def check_new_run_folder(out: Path, overwrite: bool = False) -> None:
    """ConfigError unless ``out`` can take a new run: missing or empty, or (``overwrite``) a run folder."""
    out = Path(out)
    if not out.exists():
        return
    if not out.is_dir():
        raise ConfigError(f"argument --out: {out} is a file, not a run folder")
    content = sorted(p.name for p in out.iterdir())
    if not content:
        return
    if not overwrite:
        shown = ", ".join(content[:6]) + (", ..." if len(content) > 6 else "")
        raise ConfigError(f"argument --out: run folder {out} exists and is not empty ({shown}): continue it with "
                          f"--resume {out}, choose a new --out, or replace it with --overwrite")
    if not is_run_folder(out):
        raise ConfigError(f"argument --overwrite: {out} is not a train.py run folder (no {' and '.join(RUN_MARKERS)}); "
                          "refusing to delete it")


def clear_run_folder(out: Path) -> None:
    """Delete a run folder that ``check_new_run_folder(out, overwrite=True)`` accepted."""
    if Path(out).is_dir() and is_run_folder(Path(out)):
        shutil.rmtree(out)


def write_checkpoint(run: Path, save: Callable[[Path], None], state: dict[str, Any]) -> Path:
    """``save(folder)`` then state.json into a fresh folder, renamed to RUN/checkpoints/latest; returns it."""
    root = Path(run) / CHECKPOINTS
    tmp, latest, old = root / "latest.tmp", root / "latest", root / "latest.old"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    save(tmp)
    (tmp / STATE_FILE).write_text(json.dumps(state, indent=1, default=float) + "\n")
    shutil.rmtree(old, ignore_errors=True)
    if latest.exists():
        latest.rename(old)
    tmp.rename(latest)
    shutil.rmtree(old, ignore_errors=True)
    return latest


def copy_best(run: Path, folder: Path) -> None:
    """The run's best/ (if any) into a checkpoint folder."""
    best = Path(run) / BEST
    if best.is_dir():
        shutil.copytree(best, Path(folder) / BEST)


@dataclass(frozen=True)
class ResumePoint:
    """Where a resume starts: ``folder`` holds the model and normaliser (and replay buffer), ``state`` the rest."""

    run: Path
    folder: Path
    state: dict[str, Any]
    from_checkpoint: bool

    @property
    def timesteps(self) -> int:
        return int(self.state["timesteps"])

    @property
    def replay_buffer(self) -> Optional[Path]:
        path = self.folder / REPLAY_FILE
        return path if path.is_file() else None


def find_resume_point(run: Path) -> ResumePoint:
    """The point run folder ``run`` resumes from; ConfigError naming the folder and what it lacks otherwise."""
    run = Path(run)
    if not run.is_dir():
        raise ConfigError(f"argument --resume: {run} is not a folder (a train.py run folder is expected)")
    if not (run / "config.yaml").is_file():
        raise ConfigError(f"argument --resume: {run} is not a train.py run folder: it has no config.yaml")
    if (run / EXPORTED_MARKER).is_file():
        raise ConfigError(f"argument --resume: {run} is a policy folder (agents.training.export; {EXPORTED_MARKER} "
                          "names the run it came from): resume that run folder instead")
    for name in ("latest", "latest.old"):
        folder = run / CHECKPOINTS / name
        if (folder / STATE_FILE).is_file():
            missing = [str(folder / f) for f in POLICY_FILES if not (folder / f).is_file()]
            if missing:
                raise ConfigError(f"argument --resume: checkpoint {folder} lacks {missing}")
            return ResumePoint(run, folder, json.loads((folder / STATE_FILE).read_text()), True)
    missing = [f for f in (*POLICY_FILES, "summary.json") if not (run / f).is_file()]
    if missing:
        raise ConfigError(f"argument --resume: run folder {run} cannot be resumed: it has no checkpoint "
                          f"({CHECKPOINTS}/latest/{STATE_FILE}) and no final model (missing {missing}); it stopped "
                          "before its first checkpoint (config key checkpoint.every_steps): train it anew with --out")
    return ResumePoint(run, run, legacy_state(json.loads((run / "summary.json").read_text())), False)


def legacy_state(summary: dict[str, Any]) -> dict[str, Any]:
    """The resume state of a finished run folder without checkpoints, from its summary.json."""
    return {"timesteps": int(summary["timesteps"]), "wall_s": float(summary.get("wall_s", 0.0)),
            "best_timesteps": int(summary.get("best_timesteps") or 0), "best_validation": summary.get("best_validation"),
            "rows": None, "replay_buffer": False, "segments": list(summary.get("segments", []))}


def changed_keys(point: ResumePoint, data: dict[str, Any]) -> list[str]:
    """The top-level keys in which the config mapping ``data`` (resolved) differs from the run's config.yaml,
    besides RESUME_OVERRIDES (the saved config resolved again, so that keys added since take their defaults)."""
    from .config import parse_train_config

    path = point.run / "config.yaml"
    saved = parse_train_config(yaml.safe_load(path.read_text()), str(path)).model_dump(mode="json")
    return sorted(k for k in set(saved) | set(data) if k not in RESUME_OVERRIDES and saved.get(k) != data.get(k))


def remaining_steps(point: ResumePoint, timesteps: int) -> int:
    """Env-steps left to the requested total ``timesteps``; ConfigError if the run has made them already."""
    left = int(timesteps) - point.timesteps
    if left <= 0:
        raise ConfigError(f"argument --resume: run folder {point.run} has made {point.timesteps:,} env-steps and its "
                          f"timesteps is {int(timesteps):,}: give a larger total, e.g. --timesteps {2 * point.timesteps}")
    return left


def truncate_rows(path: Path, keep: int, header_lines: int) -> None:
    """Keep the first ``header_lines`` lines and ``keep`` data rows of a CSV file (nothing if it is missing)."""
    if not Path(path).is_file():
        return
    lines = Path(path).read_text().splitlines(keepends=True)
    Path(path).write_text("".join(lines[:header_lines + int(keep)]))


def restore_files(point: ResumePoint) -> None:
    """The run folder as it was at the checkpoint: the CSVs cut to its rows, its best/ put back."""
    for name, keep in (point.state.get("rows") or {}).items():
        truncate_rows(point.run / name, keep, HEADER_LINES[name])
    if point.from_checkpoint:
        shutil.rmtree(point.run / BEST, ignore_errors=True)
        if (point.folder / BEST).is_dir():
            shutil.copytree(point.folder / BEST, point.run / BEST)


def write_config(out: Path, data: dict[str, Any], done: int, status: str) -> None:
    """config.yaml: the resolved config ``data`` under a header saying the timesteps requested and run, and why."""
    header = (f"# The resolved training config of this run (every key, defaults filled in).\n"
              f"# timesteps below ({int(data['timesteps']):,}) is the total requested; the run has made {done:,} "
              f"env-steps: {STATUS[status]}.\n"
              f"# summary.json has both (timesteps, timesteps_requested); train.py --resume {out} continues it.\n")
    (Path(out) / "config.yaml").write_text(header + yaml.safe_dump(data, sort_keys=False))
