"""Benchmark results: aggregates per controller and Beaufort number, the files in --out DIR, the printed table.

Per controller and BF (the table's rows), every metric of agents.metrics as the mean over the episodes with a
95 % stratified bootstrap interval over the cases (agents.stats), the per-episode decision times aside. Decision
times (ms) on two footings (agents.runner), wall-clock figures that no comparison of runs uses:

    decision_ms_one_ship_median / _p99            one ship per act call: the controller's one-ship probe (the
                                                  suite's first episode, agents.runner.probe_one_ship), per
                                                  controller (the same on each of its rows); NaN without a probe
    decision_one_ship_calls                       the probe's timed act calls
    decision_ms_batched_per_ship_median / _p99    per ship in the benchmark's batches, over every decision of the
                                                  row's episodes (not a mean of per-episode figures)

A composite suite (agents.suite: one part per condition) is summarised per controller x condition x BF instead,
and, if it names a reference condition, every row also carries ``<metric>_ref``: the same controller's mean in the
reference condition at the same BF (NaN where the reference has no such BF). The table then shows the
degradation at a glance: a row's cell reads ``ref -> value [ci_low, ci_high]`` (the reference rows just
``value [ci_low, ci_high]``). Rows are ordered controller, then condition (suite order), then BF, so each
controller's block reads down from the reference.

Files (``write``): episodes.csv / episodes.json (one row per controller x episode: case, scenario, BF,
direction, seed and every metric; a composite adds the condition), summary.csv / summary.json (one row per
controller x BF, or controller x condition x BF: n, and for every metric mean, ci_low, ci_high), controllers.json (per controller: act errors and their first messages,
diagnostics such as failed solves, wall time, the decision times above (batched: over the whole suite) and the
probe's error if one ended it; and the controllers left out with the reason), run.json (suite, resolved env config, command, machine),
table.md (the printed table: TABLE_METRICS, the task's (gear's) and the ship's RMS cross-track, the trawl-speed error,
success, the engine's overload as time, integral, peak and p99 load, thruster energy, return, settled start; the
steady and max cross-track, the log-speed error and the propeller's peak torque are in the CSV/JSON files) and
mirror.csv / mirror.json and a section of table.md for a suite with mirror pairs (agents.mirror), and
trajectories.npz (every episode's time series, keyed ``<controller>/<episode index>/<field>``: the Trajectory's
series, agents.metrics.SERIES, and the ship's north_m, east_m, along_m).
"""
from __future__ import annotations

import csv
import json
import math
import os
import platform
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from .metrics import METRIC_LABELS, METRIC_NAMES, SERIES
from .mirror import TOLERANCE, mirror_rows, mirror_table
from .runner import ControllerRun
from .stats import stratified_bootstrap
from .suite import Suite

CONFIDENCE = 0.95
REPS = 2000
TIMING_METRICS = ("decision_ms_median", "decision_ms_p99")  # per-episode wall-clock metrics: not bootstrapped
SUMMARY_METRICS = tuple(m for m in METRIC_NAMES if m not in TIMING_METRICS)
TIMING_COLUMNS = ("decision_ms_one_ship_median", "decision_ms_one_ship_p99", "decision_one_ship_calls",
                  "decision_ms_batched_per_ship_median", "decision_ms_batched_per_ship_p99")
TABLE_DIGITS = {  # the printed table's metrics (in order) and their decimals; every metric is in the CSV/JSON files
    "rms_cross_track_m": 1, "rms_ship_cross_track_m": 1, "rms_speed_error_m_s": 2, "success": 2, "time_over_rated_s": 1,
    "overload_integral_s": 3, "peak_engine_load_ratio": 3, "p99_engine_load_ratio": 3, "thruster_energy_MJ": 1,
    "return": 0, "settled_start": 2}
TABLE_METRICS = tuple(TABLE_DIGITS)


def bf_label(beaufort: Optional[int]) -> str:
    return "-" if beaufort is None else str(beaufort)


def _groups(run: ControllerRun) -> list[tuple[Optional[str], Optional[int]]]:
    """(condition, BF) of the summary rows: conditions in suite order (None in a plain suite), BFs ascending."""
    conditions = list(dict.fromkeys(r.episode.condition for r in run.episodes))
    out = []
    for condition in conditions:
        bfs = {r.episode.beaufort for r in run.episodes if r.episode.condition == condition}
        out.extend((condition, bf) for bf in sorted(bfs, key=lambda b: -1 if b is None else b))
    return out


def summarise(runs: Sequence[ControllerRun], reference: Optional[str] = None) -> list[dict[str, Any]]:
    """One row per controller x BF (a composite suite: controller x condition x BF): n episodes, every metric's
    mean and CI, the decision times (TIMING_COLUMNS); with a ``reference`` condition, each metric's reference mean too."""
    rows = []
    for run in runs:
        one_ship = one_ship_times(run)
        for condition, bf in _groups(run):
            chosen = [r for r in run.episodes if r.episode.beaufort == bf and r.episode.condition == condition]
            cases = list(dict.fromkeys(r.episode.case for r in chosen))
            row: dict[str, Any] = {"controller": run.name}
            if condition is not None:
                row["condition"] = condition
            row.update({"beaufort": bf_label(bf), "episodes": len(chosen), "cases": len(cases)})
            for name in SUMMARY_METRICS:
                strata = [np.array([r.metrics[name] for r in chosen if r.episode.case == c]) for c in cases]
                point, low, high = stratified_bootstrap(strata, reps=REPS, confidence=CONFIDENCE)
                row[name], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = point, low, high
            row.update(one_ship)
            row.update(_median_p99(np.concatenate([r.trajectory.decision_s for r in chosen]), "decision_ms_batched_per_ship"))
            rows.append(row)
    if reference is not None:
        _add_reference(rows, reference)
    return rows


def _median_p99(seconds: np.ndarray, prefix: str) -> dict[str, float]:
    """{prefix_median, prefix_p99} in ms of decision times in s (NaN if there are none)."""
    ms = 1e3 * np.asarray(seconds, dtype=np.float64)
    if not ms.size:
        return {f"{prefix}_median": math.nan, f"{prefix}_p99": math.nan}
    return {f"{prefix}_median": float(np.median(ms)), f"{prefix}_p99": float(np.percentile(ms, 99))}


def one_ship_times(run: ControllerRun) -> dict[str, float]:
    """The one-ship probe's median and p99 (ms) and its number of timed calls."""
    return {**_median_p99(run.one_ship_decision_s, "decision_ms_one_ship"),
            "decision_one_ship_calls": int(np.size(run.one_ship_decision_s))}


def _add_reference(rows: list[dict[str, Any]], reference: str) -> None:
    """Give every row ``reference`` (the condition) and ``<metric>_ref``: the mean of the same controller in the
    reference condition at the same BF (NaN if the reference has no such BF)."""
    if not any(row.get("condition") == reference for row in rows):
        raise ValueError(f"reference condition '{reference}' has no summary rows")
    means = {(row["controller"], row["beaufort"]): row for row in rows if row.get("condition") == reference}
    for row in rows:
        ref = means.get((row["controller"], row["beaufort"]))
        row["reference"] = reference
        for name in SUMMARY_METRICS:
            row[f"{name}_ref"] = ref[name] if ref is not None else math.nan


def controller_report(run: ControllerRun) -> dict[str, Any]:
    batched = np.concatenate(run.decision_s) if run.decision_s else np.zeros(0)
    return {"description": run.description, "episodes": len(run.episodes), "act_calls": run.act_calls,
            "act_errors": run.act_errors, "error_messages": list(run.messages), "diagnostics": dict(run.diagnostics),
            "wall_s": run.wall_s, **one_ship_times(run), "one_ship_error": run.one_ship_error,
            **_median_p99(batched, "decision_ms_batched_per_ship")}


def episode_rows(runs: Sequence[ControllerRun]) -> list[dict[str, Any]]:
    rows = []
    for run in runs:
        for r in run.episodes:
            e = r.episode
            row = {"controller": run.name, "episode": e.index}
            if e.condition is not None:
                row["condition"] = e.condition
            row.update({"case": e.case, "scenario": e.scenario, "beaufort": bf_label(e.beaufort), "direction": e.direction,
                        "seed": e.seed})
            row.update(r.metrics)
            rows.append(row)
    return rows


def _fmt(value: float, digits: int) -> str:
    return "nan" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def _cell(row: dict, name: str, digits: int) -> str:
    point, low, high = row[name], row.get(f"{name}_ci_low"), row.get(f"{name}_ci_high")
    if low is None or math.isnan(low):
        text = _fmt(point, digits)
    else:
        text = f"{_fmt(point, digits)} [{_fmt(low, digits)}, {_fmt(high, digits)}]"
    ref = row.get(f"{name}_ref")
    if ref is None or math.isnan(ref) or row.get("condition") == row.get("reference"):
        return text  # a plain suite, no reference at this BF, or the reference condition itself
    return f"{_fmt(ref, digits)} -> {text}"


def markdown_table(summary: Sequence[dict], reports: dict[str, dict]) -> str:
    """The comparison table: one row per controller x BF (a composite suite: x condition), means with 95 %
    stratified bootstrap intervals; with a reference condition, each other row's cells are ``ref -> value [CI]``
    with a caption line above saying so."""
    composite = any("condition" in row for row in summary)
    head = (["controller"] + (["condition"] if composite else []) + ["BF", "n"] + [METRIC_LABELS[m] for m in TABLE_METRICS]
            + ["decision ms, one ship a call (median / p99)", "decision ms per ship in a batch (median / p99)", "act errors"])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in summary:
        cells = [row["controller"]] + ([row["condition"]] if composite else []) + [row["beaufort"], str(row["episodes"])]
        cells += [_cell(row, m, TABLE_DIGITS[m]) for m in TABLE_METRICS]
        for key in ("decision_ms_one_ship", "decision_ms_batched_per_ship"):
            cells.append(f"{_fmt(row[f'{key}_median'], 3)} / {_fmt(row[f'{key}_p99'], 3)}")
        cells.append(str(reports[row["controller"]]["act_errors"]))
        lines.append("| " + " | ".join(cells) + " |")
    references = {row["reference"] for row in summary if "reference" in row}
    if references:
        (reference,) = references
        lines.insert(0, f"Each condition against the reference condition '{reference}': cells read "
                        f"`reference -> this condition [95 % CI]` (the same controller's mean at the same BF, the same "
                        f"directions and seeds); the '{reference}' rows give the reference itself.\n")
    return "\n".join(lines)


def _write_csv(path: Path, rows: Sequence[dict]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else [])
        writer.writeheader()
        writer.writerows(rows)


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        return _json_safe(value.item())
    return value


def _write_json(path: Path, data: Any) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(_json_safe(data), fh, indent=2)
        fh.write("\n")


def machine() -> dict[str, Any]:
    """The machine and the SIMD kernels the numerics ran on (agents.numerics: ``portable`` when evaluate.py's caps
    were in force, so the table is the same on any x86-64 machine with AVX2)."""
    from .numerics import state

    return {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
            "cpu": cpu_model(), "cpus": os.cpu_count(), "python": sys.version.split()[0], "numerics": state()}


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, str | None]:
    """The CPU's vendor and model name as Linux reports them (None each where it does not): MKL dispatches by the
    vendor, OpenBLAS by the model, so a table's run.json says which machine made it."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        text = ""
    fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
    fields = {key.strip(): value.strip() for key, value in fields.items()}
    return {"vendor": fields.get("vendor_id"), "model": fields.get("model name")}


def _env_configs(suite: Suite) -> dict[str, Any]:
    """run.json's record of what ran: the env config, or per condition of a composite its suite and env config."""
    if not suite.composite:
        return {"env_config": suite.env_config.model_dump(mode="json")}
    return {"parts": {c: {"suite_file": p.source, "suite": p.config.model_dump(mode="json"),
                          "env_config": p.env_config.model_dump(mode="json")} for c, p in zip(suite.conditions, suite.parts)}}


def write(out: Path, suite: Suite, runs: Sequence[ControllerRun], skipped: dict[str, str], command: str) -> dict[str, Any]:
    """Write the result files (module docstring) into ``out``; returns {summary, reports, table}."""
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(runs, suite.reference)
    reports = {run.name: controller_report(run) for run in runs}
    table = markdown_table(summary, reports)
    _write_csv(out / "episodes.csv", episode_rows(runs))
    _write_json(out / "episodes.json", episode_rows(runs))
    _write_csv(out / "summary.csv", summary)
    _write_json(out / "summary.json", {"confidence": CONFIDENCE, "bootstrap_reps": REPS,
                                       "interval": "stratified bootstrap over cases (agents.stats), percentile",
                                       "rows": summary})
    _write_json(out / "controllers.json", {"controllers": reports, "skipped": skipped})
    _write_json(out / "run.json", {"suite": suite.config.model_dump(mode="json"), "suite_file": suite.source,
                                   **_env_configs(suite), "command": command,
                                   "machine": machine(), "episodes_per_controller": len(suite.episodes)})
    mirrors = mirror_rows(runs, suite)
    if mirrors:
        _write_csv(out / "mirror.csv", mirrors)
        _write_json(out / "mirror.json", {"tolerance": TOLERANCE, "rows": mirrors})
        table += "\n\nMirror pairs (agents.mirror: each seed's episode and its mirror image; ratio larger / smaller):\n\n"
        table += mirror_table(mirrors)
    (out / "table.md").write_text(table + "\n", encoding="utf-8")
    series = {}
    for run in runs:
        for r in run.episodes:
            key = f"{run.name}/{r.episode.index}"
            for name in SERIES:
                series[f"{key}/{name}"] = getattr(r.trajectory, name)
            series[f"{key}/north_m"], series[f"{key}/east_m"], series[f"{key}/along_m"] = r.north_m, r.east_m, r.along_m
    np.savez_compressed(out / "trajectories.npz", **series)
    return {"summary": summary, "reports": reports, "table": table}
