"""The MPC's solve-time bench, ``python -m agents.mpc_bench`` (moved from mpc.bench, issue 20: it steers through the
agents interface, so it stands in ``agents``): its command line and the keys of its JSON output."""
from __future__ import annotations

import json
import sys

import pytest

from agents import mpc_bench

# The JSON keys the bench printed as mpc.bench (git show bd6cfb4:mpc/bench.py, the dict ``run`` returns): a move keeps them.
KEYS = {"solve_ms_median", "solve_ms_p99", "solve_ms_max", "cpu_ms_median", "cpu_ms_p99", "failures", "qp_failures",
        "timeouts", "errors", "qp_statuses", "samples", "horizon_s", "intervals", "interval_s", "control_interval_s",
        "cold_start_s_median", "build_s", "config", "load_average", "cpu_count"} | {"interval_lengths_s", "cpu_steal_fraction"}


def test_the_steal_fraction_is_the_steal_jiffies_over_all_of_them():
    """/proc/stat's cpu line: user nice system idle iowait irq softirq steal (jiffies); the share of steal between two
    readings, by hand: 30 of 400."""
    assert mpc_bench.steal_fraction((100.0, 1000.0), (130.0, 1400.0)) == pytest.approx(30.0 / 400.0)
    assert mpc_bench.steal_fraction(None, (1.0, 2.0)) is None and mpc_bench.steal_fraction((1.0, 2.0), (1.0, 2.0)) is None


@pytest.mark.parametrize("argv", [["--episodes", "0"], ["--steps", "1"]])
def test_the_bench_refuses_too_few_episodes_or_steps(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        mpc_bench.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "python -m agents.mpc_bench" in err and "--episodes must be >= 1 and --steps >= 2" in err


def test_the_bench_command_prints_its_figures_as_one_json_object(capsys):
    """One episode of three control intervals: every interval is one sample (the first the cold start). The command's
    main in this process (``python -m agents.mpc_bench`` is ``sys.exit(main())``, run as __main__ below): a fresh
    interpreter cost 10-40 s more (the imports, the MPC's build that this process may already hold) for the same code."""
    assert mpc_bench.main(["--json", "--episodes", "1", "--steps", "3"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert set(figures) == KEYS
    assert figures["samples"] == 3 and figures["config"] == "mpc" and figures["control_interval_s"] == 1.0


@pytest.mark.filterwarnings("ignore:'agents.mpc_bench' found in sys.modules:RuntimeWarning")
def test_the_module_runs_main_as_a_command(monkeypatch, capsys):
    """``python -m agents.mpc_bench`` (runpy, as __main__) exits with main's code and message."""
    import runpy

    monkeypatch.setattr(sys, "argv", ["mpc_bench", "--episodes", "0"])
    with pytest.raises(SystemExit) as exc:
        runpy.run_module("agents.mpc_bench", run_name="__main__", alter_sys=True)
    assert exc.value.code == 2
    assert "--episodes must be >= 1" in capsys.readouterr().err
