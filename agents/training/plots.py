"""Training curves of run folders: episode return and cost against env-steps, and the multiplier lambda.

    python -m agents.training.plots --runs ppo=policies/ppo ppo_lagrangian=policies/ppo_lagrangian \
        --out docs/figures/training_curves.png

Three panels sharing the step axis: the training ships' mean episode return (lines; curves.csv) with the
validation episodes' (markers; eval.csv), the mean episode cost (s over rated torque, log scale, with each
run's cost limit dashed where it has one), and lambda for the runs that have a multiplier. ``--x wall`` draws
them against the run's wall time instead (minutes, validations included: the time-to-target axis, on which
two configs of different throughput compare).
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from ship.cli import fail  # noqa: E402
from ship.configbase import ConfigError  # noqa: E402

COST_FLOOR = 1e-2  # s: the log axis draws a zero cost here


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns of a curves/eval CSV as float arrays (empty cells NaN)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows]) for k in rows[0]}


AXES = {"steps": ("timesteps", 1e6, "env-steps (millions)"), "wall": ("time_s", 60.0, "wall time (min)")}


def plot_runs(runs: Mapping[str, Path], out: Path, smooth: int = 5, x: str = "steps") -> Path:
    """The three-panel figure of the runs {label: run folder} written to ``out`` (PNG), against env-steps or, with
    ``x`` "wall", the run's wall time."""
    if x not in AXES:
        raise ConfigError(f"argument --x: expected one of {sorted(AXES)}, got {x!r}")
    column, unit, x_label = AXES[x]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for k, (label, folder) in enumerate(runs.items()):
        color = f"C{k}"
        curves = read_csv(folder / "curves.csv")
        steps = curves[column] / unit
        for ax, key in ((axes[0], "return"), (axes[1], "cost")):
            y = curves[key] if key == "return" else np.maximum(curves[key], COST_FLOOR)  # 0 drawn at the floor
            ok = np.isfinite(y)
            axes_y = np.convolve(y[ok], np.ones(smooth) / smooth, mode="valid") if ok.sum() >= smooth else y[ok]
            ax.plot(steps[ok][len(steps[ok]) - len(axes_y):], axes_y, color=color, label=f"{label} (training)")
        evals = read_csv(folder / "eval.csv") if (folder / "eval.csv").is_file() else {}
        if evals:
            axes[0].plot(evals[column] / unit, evals["return"], "o", color=color, ms=4, label=f"{label} (validation)")
            axes[1].plot(evals[column] / unit, np.maximum(evals["cost"], COST_FLOOR), "o", color=color, ms=4)
        if np.isfinite(curves.get("lambda", np.array([np.nan]))).any():
            axes[2].plot(steps, curves["lambda"], color=color, label=label)
        config = yaml.safe_load((folder / "config.yaml").read_text()) if (folder / "config.yaml").is_file() else {}
        limit = (config.get("constraint") or {}).get("cost_limit")
        if limit is not None:
            axes[1].axhline(max(limit, COST_FLOOR), color=color, ls="--", lw=1, label=f"{label} cost limit {limit:g} s")
    axes[0].set_ylabel("episode return")
    axes[1].set_ylabel(f"episode cost (s over rated torque;\n0 drawn at {COST_FLOOR:g})")
    axes[1].set_yscale("log")
    axes[2].set_ylabel("multiplier lambda")
    axes[2].set_xlabel(x_label)
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle("Training curves (mean over the episodes ended in each rollout; validation: its fixed seeds)")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def parse_runs(items: Sequence[str]) -> dict[str, Path]:
    """``label=folder`` pairs; each folder must hold curves.csv."""
    runs = {}
    for item in items:
        label, sep, folder = item.partition("=")
        if not sep or not label:
            raise ConfigError(f"argument --runs: expected label=folder, got {item!r}")
        if not (Path(folder) / "curves.csv").is_file():
            raise ConfigError(f"argument --runs: {folder} has no curves.csv (a train.py run folder is expected)")
        runs[label] = Path(folder)
    return runs


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.training.plots", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", nargs="+", required=True, metavar="LABEL=FOLDER")
    p.add_argument("--out", type=Path, required=True, help="PNG file")
    p.add_argument("--x", choices=sorted(AXES), default="steps", help="the x axis: env-steps or the run's wall time")
    args = p.parse_args(argv)
    try:
        runs = parse_runs(args.runs)
    except ConfigError as exc:
        return fail(exc)
    print(plot_runs(runs, args.out, x=args.x))
    return 0


if __name__ == "__main__":
    sys.exit(main())
