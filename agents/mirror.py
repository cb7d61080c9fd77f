"""Mirror pairs of a benchmark run: each seed's episode against its mirror image, per controller and sea state.

A suite direction with ``mirror_of`` (agents.suite) has the weather of another mirrored about a straight track and
starts mirrored, so the ship's task is the mirror image of the other's, seed by seed. The ship is symmetric to
within its propeller (the trim's crab differs by about 0.1 deg between sides), so a controller that scores
differently on the two sides has learnt one side better (issue 19: within 15 % in RMS and in over-rated time).

Per controller x condition x scenario x pair: the mean of each metric of MIRROR_METRICS over the pair's seeds on
either side and their ratio, larger over smaller (1 when both are 0, inf when only one is), and whether it is within
TOLERANCE. Files (agents.results.write, only for a suite with mirror pairs): mirror.csv, mirror.json and a section
of table.md.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from .runner import ControllerRun
from .suite import Suite

MIRROR_METRICS = {"rms_cross_track_m": 1, "time_over_rated_s": 1}  # metric -> decimals in the table
TOLERANCE = 0.15


def mirror_pairs(suite: Suite) -> dict[tuple, str]:
    """{(condition, mirrored direction): the direction it mirrors} over the suite's plain parts."""
    pairs = {}
    for part in suite.parts or (suite,):
        condition = part.episodes[0].condition
        if part.config.directions != "random":
            pairs.update({(condition, name): d.mirror_of for name, d in part.config.directions.items()
                          if d.mirror_of is not None})
    return pairs


def ratio(a: float, b: float) -> float:
    """The larger of two non-negative figures over the smaller: 1 if both are 0, inf if only one is."""
    high, low = max(a, b), min(a, b)
    if high == 0.0:
        return 1.0
    return math.inf if low == 0.0 else high / low


def mirror_rows(runs: Sequence[ControllerRun], suite: Suite) -> list[dict[str, Any]]:
    """One row per controller x condition x scenario x mirror pair (module docstring); [] without pairs."""
    pairs = mirror_pairs(suite)
    rows = []
    for run in runs:
        by_key = {(r.episode.condition, r.episode.scenario, r.episode.direction, r.episode.seed): r for r in run.episodes}
        # each mirrored (condition, scenario, direction), in suite order, with one of its episodes
        sides = {k[:3]: by_key[k].episode for k in by_key if (k[0], k[2]) in pairs}
        for (condition, scenario, direction), e in sides.items():
            mirror_of = pairs[(condition, direction)]
            seeds = sorted(k[3] for k in by_key if k[:3] == (condition, scenario, direction)
                           and (condition, scenario, mirror_of, k[3]) in by_key)
            if not seeds:
                continue
            row: dict[str, Any] = {"controller": run.name}
            if e.condition is not None:
                row["condition"] = e.condition
            row.update({"scenario": e.scenario, "beaufort": e.beaufort, "direction": mirror_of, "mirror": e.direction,
                        "seeds": len(seeds)})
            within = True
            for name in MIRROR_METRICS:
                a = float(np.mean([by_key[(e.condition, e.scenario, mirror_of, s)].metrics[name] for s in seeds]))
                b = float(np.mean([by_key[(e.condition, e.scenario, e.direction, s)].metrics[name] for s in seeds]))
                row[name], row[f"{name}_mirror"], row[f"{name}_ratio"] = a, b, ratio(a, b)
                within = within and row[f"{name}_ratio"] <= 1.0 + TOLERANCE
            row["within_tolerance"] = within
            rows.append(row)
    return rows


def mirror_table(rows: Sequence[dict[str, Any]]) -> str:
    """The mirror pairs as a markdown table: each metric as ``side / mirror (ratio)``."""
    head = ["controller", "BF", "pair"] + [f"{name} (ratio)" for name in MIRROR_METRICS] + [f"within {TOLERANCE:.0%}"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        pair = f"{row['direction']} / {row['mirror']}"
        if "condition" in row:
            pair = f"{row['condition']}: {pair}"
        cells = [row["controller"], str(row["beaufort"]), pair]
        for name, digits in MIRROR_METRICS.items():
            cells.append(f"{row[name]:.{digits}f} / {row[f'{name}_mirror']:.{digits}f} ({row[f'{name}_ratio']:.2f})")
        cells.append("yes" if row["within_tolerance"] else "no")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
