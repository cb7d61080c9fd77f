"""The benchmark command line (evaluate.py is a thin wrapper): named controllers over a suite, results into a folder.

    python evaluate.py --controllers autopilot,mpc,mpc_unconstrained --suite configs/benchmarks/default.yaml --out DIR
    python evaluate.py --out DIR                       # the main comparison (agents.registry.MAIN_COMPARISON)
    python evaluate.py --suite generalisation --out DIR   # issue 11's held-out conditions against the reference

Prints the comparison table (agents.results) and writes the JSON, CSV and plots (agents.plots) into --out.
A composite suite (agents.suite: ``parts``, one plain suite per condition; configs/benchmarks/generalisation.yaml
joins the six held-out conditions of configs/benchmarks/generalisation/ and their reference) runs every part in
one command and prints one table of controller x condition x BF rows whose cells read
``reference -> this condition [95 % CI]``: how each controller degrades.
Bad input (an unknown controller or suite, a suite file with unknown keys, a controller's bad params) exits with
code 2 and a message naming the argument, file and key. The validation suite of the model is
``python -m ship.studies.validation``.
"""
from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from pathlib import Path
from typing import Optional, Sequence

from ship.configbase import ConfigError, did_you_mean

from .registry import available_controllers, default_controllers, is_policy_folder
from .suite import load_suite


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="evaluate.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--controllers", help="comma-separated names from configs/agents/, YAML paths (a controller of your "
                                         "own: 'controller: module:Class') or policy/run folders; default: the main "
                                         "comparison: autopilot, mpc, mpc_unconstrained and the shipped policies")
    p.add_argument("--suite", default="default", help="suite name in configs/benchmarks/ (default, generalisation, generalisation/haul_turn, ...) or a YAML path "
                        "(default: default)")
    p.add_argument("--out", required=True, type=Path, help="folder for the results (created)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="run the episodes in this process or as Ray tasks (agents.ray_backend; same metrics)")
    p.add_argument("--address", help="with --backend ray: the Ray cluster to join (default: start a local one)")
    p.add_argument("--jobs", type=int, default=None,
                   help="with --backend local: worker processes for the episodes (default: the machine's cores, "
                        f"{os.cpu_count()} here; 1: in this process). Same metrics; decision times share the machine")
    return p.parse_args(argv)


def controller_names(arg: Optional[str]) -> tuple[list[str], dict[str, str]]:
    """The controllers to run and {name: reason} of those left out; unknown names raise ConfigError."""
    if arg is None:
        return default_controllers()
    names = [n.strip() for n in arg.split(",") if n.strip()]
    if not names:
        raise ConfigError("--controllers: no controller named")
    known = available_controllers()
    for name in names:
        if name not in known and not name.endswith((".yaml", ".yml")) and not is_policy_folder(name):
            raise ConfigError(f"--controllers: unknown controller '{name}', {did_you_mean(name, known)}expected names from {known}, .yaml paths "
                              "or policy folders (a train.py run or policies/<name>, with model.zip)")
    if len(set(names)) != len(names):
        raise ConfigError(f"--controllers: a controller is named twice in {names}")
    return names, {}


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    from .plots import write_all
    from .results import write
    from .runner import run_benchmark

    try:
        if args.jobs is not None and args.jobs < 1:
            raise ConfigError(f"--jobs: expected a positive number of worker processes, got {args.jobs}")
        names, skipped = controller_names(args.controllers)
        suite = load_suite(args.suite)
        t0 = time.perf_counter()
        if args.backend == "ray":
            from .ray_backend import run_benchmark_ray

            runs = run_benchmark_ray(names, suite, args.address, progress=not args.quiet)
        elif (args.jobs or os.cpu_count() or 1) > 1:
            from .process_backend import run_benchmark_processes

            runs = run_benchmark_processes(names, suite, args.jobs or os.cpu_count(), progress=not args.quiet)
        else:
            runs = run_benchmark(names, suite, progress=not args.quiet)
    except (ConfigError, ImportError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    command = "python evaluate.py " + " ".join(shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
    result = write(args.out, suite, runs, skipped, command)
    if not args.no_plots:
        write_all(args.out, runs, result["summary"])
    parts = f" ({len(suite.parts)} conditions: {', '.join(suite.conditions)})" if suite.composite else ""
    print(f"suite {suite.config.name}{parts}: {len(suite.episodes)} episodes x {len(runs)} controllers in {wall:.1f} s")
    print(result["table"])
    for name, reason in skipped.items():
        print(f"left out {name}: {reason}")
    for name, report in result["reports"].items():
        if report["act_errors"]:
            print(f"WARNING {name}: {report['act_errors']} of {report['act_calls']} act calls failed "
                  f"(previous actions applied): {report['error_messages']}")
        if report["diagnostics"]:
            print(f"{name} diagnostics: {report['diagnostics']}")
    print(f"results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
