"""The MPC's solve-time bench, ``python -m agents.mpc_bench`` (moved from mpc.bench, issue 20: it steers through the
agents interface, so it stands in ``agents``): its command line and the keys of its JSON output."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from agents import mpc_bench

ROOT = Path(__file__).resolve().parent.parent

# The JSON keys the bench printed as mpc.bench (git show bd6cfb4:mpc/bench.py, the dict ``run`` returns): a move keeps them.
KEYS = {"solve_ms_median", "solve_ms_p99", "solve_ms_max", "cpu_ms_median", "cpu_ms_p99", "failures", "qp_failures",
        "timeouts", "errors", "qp_statuses", "samples", "horizon_s", "intervals", "interval_s", "control_interval_s",
        "cold_start_s_median", "build_s", "config", "load_average", "cpu_count"}


@pytest.mark.parametrize("argv", [["--episodes", "0"], ["--steps", "1"]])
def test_the_bench_refuses_too_few_episodes_or_steps(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        mpc_bench.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "python -m agents.mpc_bench" in err and "--episodes must be >= 1 and --steps >= 2" in err


def test_the_bench_command_prints_its_figures_as_one_json_object():
    """One episode of three control intervals: every interval is one sample (the first the cold start)."""
    result = subprocess.run([sys.executable, "-m", "agents.mpc_bench", "--json", "--episodes", "1", "--steps", "3"],
                            capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout)
    assert set(figures) == KEYS
    assert figures["samples"] == 3 and figures["config"] == "mpc" and figures["control_interval_s"] == 1.0
