"""Benchmark plots (PNG, matplotlib Agg) from the runs and the summary of agents.results.

    trajectories.png       per case (rows: scenario, columns: direction): the trawl gear's cross-track against its
                           along-track position (solid) and the ship's against its own (dashed) of every controller
                           (one colour each; every seed): the net trails the ship by about a warp length
    cross_track_time.png   per case: the gear's (solid) and the ship's (dashed) cross-track error against time
    torque_time.png        per case: the engine load ratio L = (Q_prop + Q_PTO) / Q_rated (solid; the overload
                           signal's) and the propeller's Q_prop / Q_rated (dashed) against time (the rating: dotted)
    metrics_by_bf.png      per metric of the table (agents.results.TABLE_METRICS: the task's cross-track, the
                           trawl-speed error, ...): the mean by Beaufort number, one bar per controller, with the
                           95 % stratified bootstrap interval
    tradeoff.png           the task's RMS cross-track error (the gear's by default) against the time over the
                           engine's rating, one point per controller and BF (the price of respecting the engine),
                           with both intervals as error bars

A composite suite (agents.suite: one part per condition) gets the same files, keyed by condition: the case grids
have a row per condition x scenario (x axes shared within a row only: the haul turn's track is 4.3 km, the straight
line 0.8 km), the bars a group per condition x BF, and the trade-off plot a panel per BF with one marker per
condition. With a reference condition it also gets

    degradation.png        per BF, each condition's mean RMS cross-track error over the same controller's in the
                           reference condition (log scale; 1 = no degradation), one bar per controller

The summary plots (metrics_by_bf, tradeoff, degradation) are redrawn from a results folder's summary.json, without
rerunning its episodes (the README's figures in docs/figures are made so):

    python -m agents.plots results/main --out docs/figures --prefix benchmark_
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .metrics import METRIC_LABELS
from .results import TABLE_METRICS
from .runner import ControllerRun, EpisodeResult

Series = Callable[[EpisodeResult], tuple[np.ndarray, np.ndarray]]
SOLID, DASHED = {"ls": "-", "lw": 0.9, "alpha": 0.85}, {"ls": "--", "lw": 0.6, "alpha": 0.6}  # the traces' styles


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _row_key(r: EpisodeResult) -> str:
    """The case grid's row: the scenario, in a composite suite ``<condition>/<scenario>``."""
    e = r.episode
    return e.scenario if e.condition is None else f"{e.condition}/{e.scenario}"


def _case_grid(runs: Sequence[ControllerRun], series: Sequence[tuple[Series, dict]], xlabel: str, ylabel: str,
               path: Path, reference: float | None = None, note: str | None = None) -> None:
    """One subplot per case (scenario rows, direction columns), one colour per controller, every seed; each of
    ``series`` a trace (x, y) of every episode in its line style (matplotlib keywords); ``note`` (the styles'
    meaning) in the first subplot's title."""
    plt = _pyplot()
    episodes = runs[0].episodes
    scenarios = list(dict.fromkeys(_row_key(r) for r in episodes))
    directions = list(dict.fromkeys(r.episode.direction for r in episodes))
    composite = episodes[0].episode.condition is not None
    fig, axes = plt.subplots(len(scenarios), len(directions), figsize=(3.6 * len(directions), 2.6 * len(scenarios)),
                             squeeze=False, sharex="row" if composite else True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, run in enumerate(runs):
        for j, r in enumerate(run.episodes):
            ax = axes[scenarios.index(_row_key(r)), directions.index(r.episode.direction)]
            first = all(q.episode.case != r.episode.case for q in run.episodes[:j])
            for m, (trace, style) in enumerate(series):
                x, y = trace(r)
                ax.plot(x, y, color=colours[k % len(colours)], **style, label=run.name if first and m == 0 else None)
    for i, scenario in enumerate(scenarios):
        for j, direction in enumerate(directions):
            ax = axes[i, j]
            if reference is not None:
                ax.axhline(reference, color="k", ls=":", lw=0.8)
            ax.set_title(f"{scenario} / {direction}" + (f"\n{note}" if note and i == j == 0 else ""), fontsize=9)
            ax.grid(alpha=0.3)
            if i == len(scenarios) - 1 or composite:
                ax.set_xlabel(xlabel)
            if j == 0:
                ax.set_ylabel(ylabel)
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _group(row: dict) -> tuple:
    """A summary row's group on the bars' x axis: its BF, in a composite suite (condition, BF)."""
    return (row["condition"], row["beaufort"]) if "condition" in row else (row["beaufort"],)


def _group_label(group: tuple) -> str:
    return f"BF {group[0]}" if len(group) == 1 else f"{group[0]}\nBF {group[1]}"


def metric_bars(summary: Sequence[dict], path: Path, metrics: Sequence[str] = TABLE_METRICS) -> None:
    """Grouped bars of each metric's mean by BF (a composite suite: by condition x BF; one bar per controller)
    with the interval as error bars."""
    plt = _pyplot()
    controllers = list(dict.fromkeys(row["controller"] for row in summary))
    groups = list(dict.fromkeys(_group(row) for row in summary))
    composite = len(groups[0]) == 2
    cols = 2 if composite else 4
    rows = int(np.ceil(len(metrics) / cols))
    width_in = max(4.2, 1.1 * len(groups)) if composite else 4.2  # room for a condition's name under each group
    fig, axes = plt.subplots(rows, cols, figsize=(width_in * cols, 3.0 * rows), squeeze=False)
    width = 0.8 / max(len(controllers), 1)
    for ax, name in zip(axes.flat, metrics):
        for k, controller in enumerate(controllers):
            mine = {_group(row): row for row in summary if row["controller"] == controller}
            x = np.arange(len(groups)) + (k - (len(controllers) - 1) / 2) * width
            mean = np.array([mine[b][name] if b in mine else np.nan for b in groups], dtype=float)
            low = np.array([mine[b][f"{name}_ci_low"] if b in mine else np.nan for b in groups], dtype=float)
            high = np.array([mine[b][f"{name}_ci_high"] if b in mine else np.nan for b in groups], dtype=float)
            err = np.vstack([np.nan_to_num(mean - low), np.nan_to_num(high - mean)])
            ax.bar(x, mean, width, yerr=np.clip(err, 0, None), capsize=2, label=controller)
        ax.set_xticks(np.arange(len(groups)), [_group_label(g) for g in groups], fontsize=7 if composite else None)
        ax.set_title(METRIC_LABELS[name], fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    for ax in list(axes.flat)[len(metrics):]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


MARKERS = "osD^vP*Xph<>"


def _bfs_in_order(summary: Sequence[dict]) -> list[str]:
    """The summary's BF labels ('6', '10', '-'), numerically ordered (shorter labels first, then by text)."""
    return sorted(dict.fromkeys(row["beaufort"] for row in summary), key=lambda b: (len(b), b))


def _tradeoff_panel(ax, summary: Sequence[dict], controllers: list[str], key: str, markers: dict, x: str, y: str) -> None:
    """The points of ``summary`` on one axis: colour by controller, marker by ``row[key]``, intervals as error bars."""
    plt = _pyplot()
    colours = plt.cm.tab10(np.linspace(0.0, 1.0, 10))
    for k, controller in enumerate(controllers):
        for row in (r for r in summary if r["controller"] == controller):
            xerr = [[max(row[x] - row[f"{x}_ci_low"], 0.0)], [max(row[f"{x}_ci_high"] - row[x], 0.0)]]
            yerr = [[max(row[y] - row[f"{y}_ci_low"], 0.0)], [max(row[f"{y}_ci_high"] - row[y], 0.0)]]
            ax.errorbar(row[x], row[y], xerr=xerr, yerr=yerr, fmt=markers[row[key]], color=colours[k % 10],
                        capsize=2, ms=6)
    for k, controller in enumerate(controllers):
        ax.plot([], [], "s", color=colours[k % 10], label=controller)
    for value, marker in markers.items():
        ax.plot([], [], marker, color="0.4", label=f"BF {value}" if key == "beaufort" else value)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)


def tradeoff(summary: Sequence[dict], path: Path, x: str = "time_over_rated_s", y: str = "rms_cross_track_m") -> None:
    """Mean ``y`` against mean ``x`` per controller (one colour) and BF (one marker), intervals as error bars; a
    composite suite: one panel per BF, one marker per condition."""
    plt = _pyplot()
    controllers = list(dict.fromkeys(row["controller"] for row in summary))
    bfs = list(dict.fromkeys(row["beaufort"] for row in summary))
    if "condition" in summary[0]:
        conditions = list(dict.fromkeys(row["condition"] for row in summary))
        markers = dict(zip(conditions, MARKERS))
        bfs = _bfs_in_order(summary)
        fig, axes = plt.subplots(1, len(bfs), figsize=(7.5 * len(bfs), 5.0), squeeze=False)
        for ax, bf in zip(axes[0], bfs):
            _tradeoff_panel(ax, [r for r in summary if r["beaufort"] == bf], controllers, "condition", markers, x, y)
            ax.set_title(f"BF {bf}: accuracy against engine overload, one point per controller and condition", fontsize=9)
    else:
        markers = dict(zip(bfs, MARKERS[:8]))
        fig, ax = plt.subplots(figsize=(7.5, 5.0))
        axes = np.array([[ax]])
        _tradeoff_panel(ax, summary, controllers, "beaufort", markers, x, y)
        ax.set_title("accuracy against engine overload, one point per controller and BF", fontsize=9)
    for ax in axes[0]:
        ax.set_xlabel(METRIC_LABELS.get(x, x) + " (symlog)")
        ax.set_ylabel(METRIC_LABELS.get(y, y))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def degradation(summary: Sequence[dict], path: Path, metric: str = "rms_cross_track_m") -> None:
    """A composite suite with a reference: per BF, each condition's mean ``metric`` over the same controller's in
    the reference condition (log scale, 1 = no change), one bar per controller; conditions without that BF absent."""
    plt = _pyplot()
    reference = summary[0]["reference"]
    controllers = list(dict.fromkeys(row["controller"] for row in summary))
    conditions = [c for c in dict.fromkeys(row["condition"] for row in summary) if c != reference]
    bfs = _bfs_in_order(summary)
    label = METRIC_LABELS[metric]
    fig, axes = plt.subplots(1, len(bfs), figsize=(max(6.0, 1.1 * len(conditions)) * len(bfs), 4.2), squeeze=False)
    width = 0.8 / max(len(controllers), 1)
    for ax, bf in zip(axes[0], bfs):
        for k, controller in enumerate(controllers):
            mine = {r["condition"]: r for r in summary if r["controller"] == controller and r["beaufort"] == bf}
            value = np.array([mine[c][metric] if c in mine else np.nan for c in conditions], dtype=float)
            ref = np.array([mine[c][f"{metric}_ref"] if c in mine else np.nan for c in conditions], dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = value / ref
            ax.bar(np.arange(len(conditions)) + (k - (len(controllers) - 1) / 2) * width, ratio, width, label=controller)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_xticks(np.arange(len(conditions)), conditions, fontsize=8, rotation=20)
        ax.set_ylabel(f"{label} / {reference}'s")
        ax.set_title(f"BF {bf}: degradation against the '{reference}' condition (same controller)", fontsize=9)
        ax.grid(alpha=0.3, axis="y", which="both")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_all(out: Path, runs: Sequence[ControllerRun], summary: Sequence[dict]) -> list[Path]:
    """Every plot of the module docstring into ``out``; returns the paths."""
    paths = [out / "trajectories.png", out / "cross_track_time.png", out / "torque_time.png", out / "metrics_by_bf.png",
             out / "tradeoff.png"]
    gear_ship = "solid: gear, dashed: ship"
    _case_grid(runs, [(lambda r: (r.trajectory.gear_along_m, r.trajectory.gear_cross_track_m), SOLID),
                      (lambda r: (r.along_m, r.trajectory.ship_cross_track_m), DASHED)],
               "along track (m)", "cross track (m)", paths[0], reference=0.0, note=gear_ship)
    _case_grid(runs, [(lambda r: (r.trajectory.time_s, r.trajectory.gear_cross_track_m), SOLID),
                      (lambda r: (r.trajectory.time_s, r.trajectory.ship_cross_track_m), DASHED)],
               "time (s)", "cross track (m)", paths[1], reference=0.0, note=gear_ship)
    _case_grid(runs, [(lambda r: (r.trajectory.time_s, r.trajectory.engine_load_ratio), SOLID),
                      (lambda r: (r.trajectory.time_s, r.trajectory.shaft_torque_ratio), DASHED)],
               "time (s)", "load / rating", paths[2], reference=1.0,
               note="solid: engine load L, dashed: propeller Q/Q_rated")
    metric_bars(summary, paths[3])
    tradeoff(summary, paths[4])
    if "reference" in summary[0]:
        paths.append(out / "degradation.png")
        degradation(summary, paths[-1])
    return paths


def summary_rows(results: Path) -> list[dict]:
    """The summary rows of a results folder, from the summary.json agents.results wrote (its nulls back to NaN)."""
    data = json.loads((Path(results) / "summary.json").read_text(encoding="utf-8"))
    return [{k: (math.nan if v is None else v) for k, v in row.items()} for row in data["rows"]]


def redraw(results: Path, out: Path, prefix: str = "") -> list[Path]:
    """The summary plots of ``results`` (metrics_by_bf, tradeoff and, with a reference condition, degradation) drawn
    into ``out`` as ``<prefix><name>.png``; returns the paths."""
    summary = summary_rows(results)
    if not summary:
        raise ValueError(f"{Path(results) / 'summary.json'}: no rows")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{prefix}metrics_by_bf.png", out / f"{prefix}tradeoff.png"]
    metric_bars(summary, paths[0])
    tradeoff(summary, paths[1])
    if "reference" in summary[0]:
        paths.append(out / f"{prefix}degradation.png")
        degradation(summary, paths[-1])
    return paths


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.plots",
                                description="Redraw a results folder's summary plots from its summary.json.")
    p.add_argument("results", help="a folder evaluate.py --out wrote (it reads summary.json)")
    p.add_argument("--out", required=True, help="folder for the PNGs (created)")
    p.add_argument("--prefix", default="", help="file name prefix, e.g. benchmark_ (default: none)")
    args = p.parse_args(argv)
    try:
        paths = redraw(Path(args.results), Path(args.out), args.prefix)
    except FileNotFoundError as exc:
        print(f"error: {exc.filename}: no such file (give a folder evaluate.py --out wrote)", file=sys.stderr)
        return 2
    except (ValueError, KeyError, TypeError) as exc:  # json.JSONDecodeError is a ValueError
        print(f"error: {Path(args.results) / 'summary.json'}: not a benchmark summary ({exc!r})", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
