"""Mutation score of the test suite (issues 12 item 7, 21): ``python -m tests.mutation --target force|trawl|envs|mpc|agents``.

``python -m tests.mutation --planted`` plants the bugs of issue 12's table one at a time and runs the test
named to catch each (about ten seconds a bug; the list is ``PLANTED``).

Not part of the test run or CI: it takes tens of minutes. It runs mutmut (``pip install -e '.[mutation]'``)
on a snapshot of the working tree, so the tree itself is never touched:

1. copies ship/, envs/, mpc/, agents/, configs/, policies/, tests/, pyproject.toml, README.md, docs/, evaluate.py
   and train.py (``COPIED``) into ``--workdir`` (default
   ``$TMPDIR/trawlgym-mutation/<target>``), and writes there a ``[tool.mutmut]`` section naming the
   target's modules (``only_mutate``) and its test subset (``pytest_add_cli_args_test_selection``);
2. runs ``mutmut run`` in the snapshot; mutmut maps every test to the functions it calls and, for each
   mutant, runs only the selected tests that reach the mutated function, stopping at the first failure;
3. reads the verdicts, subtracts the mutants listed as equivalent in ``tests/mutation_equivalents.md``
   (each with its one-line reason) and prints the score per module; ``report.json`` and
   ``survivors.txt`` (the diff of every survivor) are written into the work folder.

Targets:

* ``force``: the force modules of ship/ (hull, propeller, bseries, propulsors, rudder, thruster, wind, waves,
  current_load, plant, overload) against the physics value tests that pin them (numpy backend);
* ``trawl``: ship/trawl.py, the last force module, against the trawl tests (they simulate, so it runs apart);
* ``envs``: envs/ against the environment tests (tests/test_env*.py), without two modules: ``envs/render.py``
  draws the frames (colours, line widths, label text, layout), so most of its mutants change a picture that no value
  test can pin without restating the drawing code; what the picture must show (the ship and gear where they are, the
  weather arrows' directions, the overload colour) is tested in tests/test_env_render.py, outside the score.
  ``envs/bench.py`` is the throughput script: its mutants change what is timed and how it is printed, not the
  environment. Their own tests (tests/test_env_render.py, the bench tests) are left out of the selection with them,
  but for test_env_render.py's one test of envs/overlays.py's input checks (0.1 s; the rest of the file draws frames,
  20 s), and so are the repeats of two preset-parametrised episode tests on presets that exercise nothing the kept
  ones do not (``TARGETS["envs"]``); the tests that render through the environments stay (the envs' render plumbing).
  envs/overlays.py's own value tests are tests/test_env_overlays.py.
* ``mpc``: mpc/ against the MPC tests (tests/test_mpc*.py). The prediction and the shooting problem are generated
  C: a mutant that changes it is compiled afresh, at -O0 (``mutant_cflags``; 4 s, not about a minute at -O3, with the
  same IEEE arithmetic), while the unmutated code is compiled once, at the project's -O3, into the shared cache.
* ``agents``: agents/ and agents/training/ against the controller, benchmark, statistics, suite, learned-policy,
  shield, Lagrangian and training tests, plus the three tests elsewhere that drive agents code (the MPC behind the
  agents interface, the reward ordering, the autopilot's bumpless start). Left out: the plotting modules
  (agents/plots.py, agents/training/plots.py: as render.py, a picture), the throughput scripts
  (agents/training/bench.py, training; agents/mpc_bench.py, the MPC's solve time: as envs/bench.py, their mutants
  change what is timed and printed, not the controller) and the Ray backends (agents/ray_backend.py,
  agents/training/ray_backend.py: their tests start a local Ray cluster of several processes per test, more than a
  mutant's one core, and compare Ray's results with the local backend's, which the selection pins).

``--recheck BASE --workdir DIR NAME ...`` re-runs the named mutants (after tests were added) in a fresh DIR and
prints the score of BASE's run with their new verdicts.

``--stop-after MIN`` interrupts the cheapest-first run after MIN wall minutes (SIGINT: mutmut stops cleanly and keeps
every verdict; Ctrl-C does the same). ``--sample N --workdir DIR`` completes an interrupted run in DIR (kept as it is):
mutmut judges mutants cheapest
first (by the summed time of the tests that reach them), so the judged ones are a complete stratum; a uniform random
sample of N of the rest (``--seed``) is run, and the report adds the estimate for all mutants with its 95 % interval
(run it again with another seed to enlarge the sample). On the shared 2-core machine the envs target's full run
would take about two hours with one child (a survivor runs every test that reaches it); ``--sample`` is how its score
was taken (README). ``--recheck`` keeps the sample: its report is the re-checked sampled score. The mpc and agents
targets are larger still (mpc: 4,514 mutants, and a surviving one runs the closed-loop tests, about 2.5 min): their
scores are a stratum judged in a fixed wall time (``--stop-after``) completed by a ``--sample`` (issue 21: mpc
``--stop-after 28`` then ``--sample 60 --seed 0``; agents ``--stop-after 18`` then ``--sample 30 --seed 0``); a
larger sample (``--sample N --seed 1``) narrows their intervals.

Time limit per mutant (``TIMEOUT_*``): (mutmut's estimate + 5 s) x 3 wall seconds; a mutant still running then is
looping or has lost a bound, and counts as caught.

Compiled step functions are cached by a hash of their generated C source, so a mutant in force code that
the simulator traces is compiled afresh (about 2 s); the cache of the unmutated code lives in the work
folder and is shared by all mutants. ``--no-compile`` makes the simulator fall back to the CasADi virtual
machine instead (no compiler on PATH), which suits mutants in rarely traced code.

Mutant names (``ship.wind.xǁDnvWindǁforces__mutmut_3``) are numbered per function in source order: after
the source changes, re-check the names in the equivalents list (the runner warns about unknown ones).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from fnmatch import fnmatch
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EQUIVALENTS = Path(__file__).resolve().parent / "mutation_equivalents.md"
SAMPLE_FILE = "sample.json"  # --sample: the draw (seed, number of mutants left, names)
# what the snapshot holds: the packages, their configs, the shipped policies (configs/agents/ppo*.yaml point there),
# the two CLI scripts the benchmark and training tests run (evaluate.py, train.py), README.md and docs/ (env tests read
# docs/environment.md's tables)
COPIED = ("ship", "envs", "mpc", "agents", "configs", "policies", "tests", "pyproject.toml", "README.md", "docs",
          "evaluate.py", "train.py")
SOURCE_PATHS = ("ship", "envs", "mpc", "agents")  # mutmut's source_paths; the rest of COPIED but tests/ is also_copy

FORCE_MODULES = ("hull", "propeller", "bseries", "propulsors", "rudder", "thruster", "wind", "waves",
                 "current_load", "plant", "overload")
TARGETS = {
    "force": {
        "modules": [f"ship/{m}.py" for m in FORCE_MODULES],
        # The value tests of the force models, on the numpy backend (a mutant traced into a compiled step would
        # be compiled afresh for every vessel variant a test builds, ~2 s each). The manoeuvre suites (turning
        # circles, KVLCC2 against the reference, the paper runs) are left out: they take minutes per mutant,
        # and every force term they could catch is pinned here by value.
        "tests": ["tests/test_load_formulas.py", "tests/test_force_values.py", "tests/test_rudder.py",
                  "tests/test_propeller.py", "tests/test_loads.py", "tests/test_hull.py", "tests/test_config.py",
                  "tests/test_dynamics.py::test_casadi_symbols_match_numpy",
                  "tests/test_dynamics.py::test_port_starboard_mirror_symmetry"],
    },
    # The trawl is a force module too, with its own tests, which simulate (about 35 s): a target of its own, so
    # the other modules' mutants do not wait for them.
    "trawl": {
        "modules": ["ship/trawl.py"],
        "tests": ["tests/test_trawl_values.py", "tests/test_trawl.py", "tests/test_force_values.py",
                  "tests/test_dynamics.py::test_casadi_symbols_match_numpy",
                  "tests/test_dynamics.py::test_port_starboard_mirror_symmetry"],
    },
    # envs/ without render.py and bench.py (see the module docstring), against the environment tests minus
    # test_env_render.py (render.py's drawing; its overlay input-check test stays, by node id: it tests
    # envs/overlays.py, in 0.1 s) and the bench tests (``deselect``). The whole-episode tests run on the
    # presets that differ in what they exercise (tests/presets.py). The tests that render through the environments
    # stay: they pin the envs' render plumbing (render modes, one frame per ship, closing).
    "envs": {
        "modules": ["envs/*.py"],
        "exclude": ["envs/render.py", "envs/bench.py"],
        "tests": ["tests/test_env_values.py", "tests/test_env_task.py", "tests/test_env_defects.py",
                  "tests/test_env_tools.py", "tests/test_envs.py", "tests/test_env_contracts.py",
                  "tests/test_track_turns.py", "tests/test_env_vessel.py", "tests/test_safe_rl.py",
                  # envs/overlays.py by value (no matplotlib), and test_env_render.py's overlay input checks
                  "tests/test_env_overlays.py",
                  "tests/test_env_render.py::test_overlays_refuse_bad_paths_with_the_argument_named",
                  # the plan overlays (envs/overlays.py) and symbolic_model(): their tests drive a controller through the env
                  "tests/test_enjoy.py", "tests/test_single_ship.py"],
        "deselect": [
            "tests/test_env_tools.py::test_display_available_reads_the_environment",  # render.py alone
            "tests/test_env_tools.py::test_timed_counts_every_call_and_divides_by_the_time_it_took",
            "tests/test_env_tools.py::test_workload_is_seeded_float32_in_the_spread",
            "tests/test_env_tools.py::test_bench_figures_step_n_ships_with_the_workload",
            "tests/test_env_tools.py::test_bench_command_line",
        ],
    },
    # mpc/ (its solve-time script is agents/mpc_bench.py, left out of the agents target), against the MPC tests
    # (tests/test_mpc*.py: config, prediction, observer, the solver's penalty, failure handling and the closed loop
    # through the agents interface). None of them only times: the solve-budget test pins
    # what happens to an over-budget solve with a faked clock. The prediction and shooting functions are generated C
    # (about 870 kB): a mutant that changes them is compiled afresh, at -O0 (``mutant_cflags``: 4 s instead of about a
    # minute at -O3, the same IEEE arithmetic: no -ffast-math, no FMA on the baseline x86-64 target), the unmutated
    # code once at -O3 into the work folder's cache.
    "mpc": {
        "modules": ["mpc/*.py"],
        "tests": ["tests/test_mpc*.py"],
        "mutant_cflags": {"-O3": "-O0"},
    },
    # agents/ and agents/training/ without four kinds of module: agents/plots.py and agents/training/plots.py draw
    # figures (colours, labels, layout; their mutants change a picture no value test pins without restating the drawing
    # code); agents/training/bench.py and agents/mpc_bench.py are the training-throughput and MPC solve-time scripts (their
    # mutants change what is timed and printed);
    # agents/ray_backend.py and agents/training/ray_backend.py hand the same runs to Ray tasks: their only tests
    # (tests/test_ray_backend.py, outside the selection) start a local Ray cluster of several worker processes per test,
    # more than the one core a mutant gets, and compare Ray's metrics with the local backend's, which the selection
    # pins. The tests: the controllers, the benchmark runner and its statistics, the suites (the mirror pairs among
    # them), the learned-policy (the mirror-symmetric one among them), shield and Lagrangian tests and the training CLI, plus the three tests elsewhere that drive agents code: the MPC
    # through the agents interface (agents/mpc_controller.py), the reward-ordering run (agents/reward_ordering.py) and
    # the autopilot's bumpless engagement on a settled ship. tests/test_reproducibility.py is not among them: it keeps
    # both cores busy on purpose (the benchmark under load).
    "agents": {
        "modules": ["agents/*.py", "agents/training/*.py"],
        "exclude": ["agents/plots.py", "agents/training/plots.py", "agents/training/bench.py", "agents/mpc_bench.py",
                    "agents/ray_backend.py", "agents/training/ray_backend.py"],
        "tests": ["tests/test_agents.py", "tests/test_benchmark.py", "tests/test_stats*.py",
                  "tests/test_generalisation_suite.py", "tests/test_rl_*.py", "tests/test_train*.py",
                  "tests/test_plugins.py", "tests/test_single_ship.py", "tests/test_progress.py",
                  "tests/test_gear_path.py", "tests/test_shield_model.py", "tests/test_enjoy.py",
                  "tests/test_mirror.py", "tests/test_symmetric_policy.py",
                  "tests/test_mpc.py::test_the_mpc_controller_steers_a_batch_in_the_env",
                  "tests/test_env_task.py::test_reward_orders_the_scripted_controllers_on_the_default_suite",
                  "tests/test_trim.py::test_the_autopilot_engages_bumplessly_on_a_settled_ship"],
        # The four tests on test_rl_shield.py's module-scoped ``shield`` fixture cannot run while mutmut maps the tests:
        # it asks for conftest's ``trawler``, which is function-scoped then (conftest.cached_scope), a ScopeMismatch.
        # (With ``scope=cached_scope("module")`` on that fixture they could join the selection.)
        "deselect": [f"tests/test_rl_shield.py::{t}" for t in (
            "test_the_torque_meter_is_inverted_for_the_inflow", "test_the_feasible_rate_is_the_largest_within_the_margin",
            "test_the_projection_never_commands_more_than_the_feasible_rpm_and_reports_it",
            "test_the_feasible_rate_at_rest_or_astern_inflow")],
    },
}
# The planted bugs of issue 12's table (``--planted``): (name, file, text, replacement, the test that must catch it).
PLANTED = [
    ("wind: DNV surge coefficient 0.7 -> 0.84", "ship/wind.py", "X = -0.7 * q * self.a_f", "X = -0.84 * q * self.a_f",
     "tests/test_load_formulas.py::test_dnv_wind_formula"),
    ("wind: Isherwood side force x 1.2", "ship/wind.py", "Y = -side * q * self.a_l * cy",
     "Y = -side * q * self.a_l * cy * 1.2", "tests/test_load_formulas.py::test_isherwood_wind_forces_formula"),
    ("twin screw: sign of the shafts' thrust yaw moment", "ship/propulsors.py", "N + p.x * Yi - y * Xi",
     "N + p.x * Yi + y * Xi", "tests/test_force_values.py::test_twin_screw_yaw_moment_of_unequal_shaft_thrusts"),
    ("propeller inflow: sign of x_P r (cross-flow hull)", "ship/model.py", "return xp.atan2(-(v + x * r), u)",
     "return xp.atan2(-(v - x * r), u)", "tests/test_force_values.py::test_propeller_inflow_angle_crossflow_hull"),
    ("propeller inflow: sign of x_P r (MMG hull)", "ship/model.py", "beta_p = beta - prop.x * r / U",
     "beta_p = beta + prop.x * r / U", "tests/test_force_values.py::test_propeller_inflow_angle_mmg_hull"),
    ("propeller inflow: sign of x_P r in the lateral inflow", "ship/model.py", "vr + prop.x * r", "vr - prop.x * r",
     "tests/test_force_values.py::test_side_force_sees_the_lateral_inflow_v_plus_xP_r_and_acts_at_x_P"),
    # the environment's (ENV): issue 12's first five rows
    ("reward: the cross-track term's sign flipped", "envs/rewards.py", '"cross_track": -xp.fmin(',
     '"cross_track": xp.fmin(', "tests/test_env_values.py::test_reward_terms_on_a_hand_made_step"),
    ("reward: progress doubled", "envs/rewards.py", 'xp.fmin(q["progress"] / ', 'xp.fmin(2.0 * q["progress"] / ',
     "tests/test_env_values.py::test_reward_terms_on_a_hand_made_step"),
    ("observation: sog_cross_track sign flipped", "envs/observations.py", '"sog_cross_track": u * sin + v * cos,',
     '"sog_cross_track": -(u * sin + v * cos),', "tests/test_env_values.py::test_observation_columns_on_a_hand_made_state"),
    ("action: thruster azimuth atan2(fx, fy) for atan2(fy, fx)", "envs/actions.py", "np.arctan2(fy, fx)",
     "np.arctan2(fx, fy)", "tests/test_env_values.py::test_action_map_rudder_rpm_and_thruster_vector"),
    ("action: rudder command sign flipped", "envs/actions.py", 'cmd[:, CMD["delta_cmd"]] = a[:, 0] * self.rudder_max',
     'cmd[:, CMD["delta_cmd"]] = -a[:, 0] * self.rudder_max',
     "tests/test_env_values.py::test_action_map_rudder_rpm_and_thruster_vector"),
    ("action: rudder command sign flipped (closed loop)", "envs/actions.py",
     'cmd[:, CMD["delta_cmd"]] = a[:, 0] * self.rudder_max', 'cmd[:, CMD["delta_cmd"]] = -a[:, 0] * self.rudder_max',
     "tests/test_env_values.py::test_positive_rudder_action_turns_the_bow_to_starboard"),
]
# The time limit of a mutant's test run: mutmut kills it after (estimate + constant) x multiplier wall seconds, or twice
# that in CPU seconds (the estimate: the summed durations of its tests when mutmut mapped them, under the same load).
# A mutant that runs that long is looping or has lost a bound (an episode that never ends): it counts as caught. Waiting
# for a core stretches the wall time: x 3 + 5 s leaves a test room for a machine loaded three times over.
TIMEOUT_CONSTANT_S = 5.0
TIMEOUT_MULTIPLIER = 3.0
# mutmut exit codes, as mutmut.stats.status_by_exit_code has them, grouped for the score
CAUGHT = {"killed", "timeout", "segfault", "caught by type check"}
MISSED = {"survived", "no tests"}


def _expand(patterns: list[str], base: Path) -> list[str]:
    """Glob patterns (or pytest node ids ``file::test``) relative to ``base``, in order, without duplicates;
    a pattern whose file does not exist is dropped."""
    out: list[str] = []
    for pattern in patterns:
        pattern, sep, node = pattern.partition("::")
        for path in sorted(base.glob(pattern)) if any(c in pattern for c in "*?[") else [base / pattern]:
            rel = path.relative_to(base).as_posix() + sep + node
            if path.exists() and rel not in out and not rel.endswith("__init__.py"):
                out.append(rel)
    return out


def read_equivalents(path: Path = EQUIVALENTS) -> dict[str, str]:
    """Mutant name -> reason, from the table rows ``| `name` | reason |`` under the "## ... target" headings of the
    equivalents list (rows under other headings, such as the survivors kept with a reason, are not equivalents)."""
    if not path.exists():
        return {}
    out: dict[str, str] = {}
    heading = ""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            heading = line
        row = re.match(r"^\|\s*`([^`]+)`\s*\|\s*(.*?)\s*\|\s*$", line)
        if row and "target" in heading:
            out[row.group(1)] = row.group(2)
    return out


def _toml_list(values: list[str]) -> str:
    return "[" + ", ".join(json.dumps(v) for v in values) + "]"


def prepare(workdir: Path, modules: list[str], tests: list[str], deselect: list[str] = ()) -> None:
    """Copy the tree into ``workdir`` and write the mutmut section of its pyproject.toml (``deselect``: pytest node
    id prefixes left out of the test selection)."""
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", ".pytest_cache")
    for name in COPIED:
        src = ROOT / name
        if not src.exists():
            continue
        if src.is_dir():
            shutil.copytree(src, workdir / name, ignore=ignore)
        else:
            shutil.copy2(src, workdir / name)
    # ``-m "slow or not slow"`` selects every test; any -m turns off tests/conftest.py's check that each SLOW_TESTS id of
    # a collected file was collected, which a selection of single tests (``file::test``, --deselect) would fail
    section = f"""

[tool.mutmut]
source_paths = {_toml_list([n for n in SOURCE_PATHS if (workdir / n).exists()])}
only_mutate = {_toml_list(modules)}
also_copy = {_toml_list([n for n in COPIED if n not in SOURCE_PATHS + ("tests", "pyproject.toml") and (workdir / n).exists()])}
pytest_add_cli_args = ["-p", "no:cacheprovider", "-p", "no:randomly", "-m", "slow or not slow"]
pytest_add_cli_args_test_selection = {_toml_list(tests + [a for d in deselect for a in ("--deselect", d)])}
process_isolation = "forkserver"
use_git_change_detection = false
timeout_constant = {TIMEOUT_CONSTANT_S}
timeout_multiplier = {TIMEOUT_MULTIPLIER}
"""
    with open(workdir / "pyproject.toml", "a", encoding="utf-8") as fh:
        fh.write(section)
    # agents.training.run records the checkout's git revision (tests/test_train_cli.py asserts one): the snapshot is a
    # repository of its own, one commit of what was copied (the real checkout's .git is never touched)
    git = shutil.which("git")
    if git is not None:
        env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
        for cmd in (["init", "-q"], ["add", "-A"],
                    ["-c", "user.name=tests.mutation", "-c", "user.email=mutation@localhost", "commit", "-q", "-m", "snapshot"]):
            subprocess.run([git, *cmd], cwd=workdir, env=env, check=True, capture_output=True)
        (workdir / ".git" / "info" / "exclude").write_text("*\n", encoding="utf-8")  # mutmut's files stay untracked


def _mutant_compiler(workdir: Path, flags: dict[str, str]) -> str | None:
    """A compiler wrapper in ``workdir`` that swaps the flags in ``flags`` (``{"-O3": "-O0"}``) while a mutant is under
    test (``MUTANT_UNDER_TEST`` names one) and passes them unchanged otherwise (the clean run, mutmut's mapping of the
    tests): the unmutated code is compiled as the project compiles it, once, into the shared cache, and a mutant's own
    generated C is compiled cheaply. The cache names hash the C source and the project's flags, not the compiler."""
    real = shutil.which(os.environ.get("CC", "gcc"))
    if real is None:
        return None
    swaps = "".join(f'    [ "$a" = {json.dumps(a)} ] && a={json.dumps(b)}\n' for a, b in flags.items())
    wrapper = workdir / "cc-mutant"
    wrapper.write_text(f"""#!/bin/sh
# tests/mutation.py: {real} with {flags} for a mutant's own generated C (MUTANT_UNDER_TEST names a mutant)
case "$MUTANT_UNDER_TEST" in
  *__mutmut_*)
    for a do
    shift
{swaps}    set -- "$@" "$a"
    done ;;
esac
exec {json.dumps(real)} "$@"
""", encoding="utf-8")
    wrapper.chmod(0o755)
    return str(wrapper)


def _run_mutmut(workdir: Path, max_children: int, no_compile: bool, mutants: list[str], log_name: str,
                mutant_cflags: dict[str, str] | None = None, stop_after_s: float | None = None) -> int:
    """``mutmut run`` in the snapshot ``workdir`` (all its mutants, or the ones named); mutmut's exit code."""
    env = dict(os.environ, TRAWLGYM_CACHE=str(workdir / "cache"), OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    if no_compile:
        env["CC"] = str(workdir / "no-such-compiler")
    elif mutant_cflags:
        cc = _mutant_compiler(workdir, mutant_cflags)
        if cc is not None:
            env["CC"] = cc
    cmd = [_mutmut(), "run", "--max-children", str(max_children), *mutants]
    with open(workdir / log_name, "w", encoding="utf-8") as log:
        # SIGINT is mutmut's stop (it finishes the bookkeeping, every verdict so far kept); a shell starts background
        # jobs with SIGINT ignored, so the child gets the default back
        proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=log, stderr=subprocess.STDOUT,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        try:
            code = proc.wait(timeout=None if stop_after_s is None else stop_after_s)
        except subprocess.TimeoutExpired:
            print(f"--stop-after: interrupting mutmut after {stop_after_s / 60:.0f} min", flush=True)
            proc.send_signal(signal.SIGINT)
            code = proc.wait()
        except KeyboardInterrupt:  # Ctrl-C: mutmut got it too
            code = proc.wait()
    if code != 0:
        print(f"mutmut exited with {code}: see {workdir / log_name}", file=sys.stderr)
    return code


def stratified(results: dict[str, str], equivalents: dict[str, str], sample: dict) -> dict:
    """The score of a run that was interrupted and completed by a uniform random sample (``--sample``): the mutants
    judged before the sample (a complete stratum: mutmut runs them cheapest first) counted as they are, the sampled
    ones standing for all ``population`` mutants left (weight population / sample size). The 95 % interval comes from
    Wilson's interval of the sample's caught share (with the finite-population correction)."""
    drawn = set(sample["names"])
    first = {n: st for n, st in results.items() if n not in drawn and st != "not checked"}
    rest = {n: st for n, st in results.items() if n in drawn}
    a, b = score(first, equivalents)["TOTAL"], score(rest, equivalents)["TOTAL"]
    w = sample["population"] / max(len(drawn), 1)
    caught = a.get("caught", 0) + w * b.get("caught", 0)
    survived = a.get("survived", 0) + w * b.get("survived", 0)
    judged_b = b.get("caught", 0) + b.get("survived", 0)
    p_lo, p_hi = _wilson(b.get("caught", 0), judged_b, 1.0 - len(drawn) / max(sample["population"], 1))
    judged_a = a.get("caught", 0) + a.get("survived", 0)

    def total(p: float) -> float:  # the total score if the sample's caught share were p (it is linear in p)
        return (a.get("caught", 0) + w * p * judged_b) / (judged_a + w * judged_b)
    return {"judged_first": a, "sample": b, "sample_size": len(drawn), "population_left": sample["population"],
            "seed": sample["seed"], "weight": round(w, 4),
            "estimate": {"mutants": len(first) + sample["population"], "caught": round(caught, 1),
                         "survived": round(survived, 1),
                         "equivalent": round(a.get("equivalent", 0) + w * b.get("equivalent", 0), 1),
                         "score": round(caught / (caught + survived), 4) if caught + survived else None,
                         "score_95": [round(total(p_lo), 4), round(total(p_hi), 4)] if judged_b else None}}


def _wilson(k: int, n: int, fpc: float, z: float = 1.96) -> tuple[float, float]:
    """Wilson's 95 % interval of a proportion k / n drawn without replacement (finite-population correction ``fpc`` =
    1 - n / N, as an effective sample size n / fpc); it stays inside [0, 1] and has a width at k = n."""
    if n == 0:
        return 0.0, 1.0
    n_eff = n / max(fpc, 1e-12)
    p = k / n
    centre = (p + z * z / (2 * n_eff)) / (1 + z * z / n_eff)
    half = z * math.sqrt(p * (1 - p) / n_eff + z * z / (4 * n_eff * n_eff)) / (1 + z * z / n_eff)
    return max(0.0, centre - half), min(1.0, centre + half)


def print_estimate(est: dict) -> None:
    a, b, e = est["judged_first"], est["sample"], est["estimate"]
    print(f"\nsampled completion: {a.get('mutants', 0)} mutants judged first (caught {a.get('caught', 0)}, survived "
          f"{a.get('survived', 0)}, equivalent {a.get('equivalent', 0)}); a sample of {est['sample_size']} of the "
          f"{est['population_left']} left (seed {est['seed']}: caught {b.get('caught', 0)}, survived {b.get('survived', 0)}, "
          f"equivalent {b.get('equivalent', 0)})")
    if e["score"] is not None:
        print(f"estimated for all {e['mutants']}: caught {e['caught']}, survived {e['survived']}, equivalent "
              f"{e['equivalent']}: score {100 * e['score']:.1f} % (95 % {100 * e['score_95'][0]:.1f}-"
              f"{100 * e['score_95'][1]:.1f} %)")


def _mutmut() -> str:
    exe = Path(sys.executable).with_name("mutmut")
    if not exe.exists():
        raise SystemExit("mutmut is not installed in this environment: pip install -e '.[mutation]'")
    return str(exe)


def verdicts(workdir: Path) -> dict[str, str]:
    """Mutant name -> status (mutmut's words) from the .meta files of a finished run."""
    from mutmut.stats import status_by_exit_code

    out: dict[str, str] = {}
    for meta in sorted((workdir / "mutants").rglob("*.py.meta")):
        data = json.loads(meta.read_text(encoding="utf-8"))
        for name, code in data.get("exit_code_by_key", {}).items():
            out[name] = status_by_exit_code[code]
    return out


def module_of(mutant: str) -> str:
    """'ship.wind.xǁDnvWindǁforces__mutmut_3' -> 'ship.wind'; 'ship.waves.x__period_function__mutmut_1' -> 'ship.waves'."""
    return mutant.split(".x", 1)[0] if ".x" in mutant else mutant.rsplit(".", 1)[0]


def score(results: dict[str, str], equivalents: dict[str, str]) -> dict:
    """Per-module and total counts; score = caught / (mutants - equivalent - not checked)."""
    rows: dict[str, Counter] = {}
    for name, status in results.items():
        c = rows.setdefault(module_of(name), Counter())
        c["mutants"] += 1
        if name in equivalents:
            c["equivalent"] += 1
            if status in CAUGHT:  # listed as equivalent but a test kills it: the list is stale
                c["equivalent_but_killed"] += 1
        elif status in CAUGHT:
            c["caught"] += 1
        elif status in MISSED:
            c["survived"] += 1
        else:
            c[status.replace(" ", "_")] += 1
    total = Counter()
    for c in rows.values():
        total.update(c)
    out = {}
    for key, c in sorted(rows.items()) + [("TOTAL", total)]:
        judged = c["caught"] + c["survived"]
        out[key] = dict(c) | {"score": round(c["caught"] / judged, 4) if judged else None}
    return out


def print_table(summary: dict) -> None:
    cols = ("mutants", "caught", "survived", "equivalent", "suspicious", "score")
    print(f"{'module':28s}" + "".join(f"{c:>12s}" for c in cols))
    for key, c in summary.items():
        vals = [str(c.get(k, 0)) for k in cols[:-1]] + [f"{100 * c['score']:.1f} %" if c["score"] is not None else "-"]
        print(f"{key:28s}" + "".join(f"{v:>12s}" for v in vals))


_DIFFS = """
import sys
from mutmut.mutation.diff_apply import find_mutant, get_diff_for_mutant
status = dict(a.split("=", 1) for a in sys.argv[2:])
with open(sys.argv[1], "w", encoding="utf-8") as fh:
    for name, st in status.items():
        try:
            diff = get_diff_for_mutant(name, path=find_mutant(name).path)
        except Exception as exc:  # a base run's mutant this snapshot does not hold (the source changed)
            diff = f"(no diff: {exc!r})"
        fh.write(f"=== {name} ({st})\\n{diff}\\n\\n")
"""


def write_survivors(workdir: Path, results: dict[str, str], equivalents: dict[str, str]) -> list[str]:
    """The diff of every surviving, non-equivalent mutant into survivors.txt (one mutmut process); their names."""
    names = sorted(n for n, s in results.items() if s in MISSED and n not in equivalents)
    subprocess.run([sys.executable, "-c", _DIFFS, str(workdir / "survivors.txt"), *(f"{n}={results[n]}" for n in names)],
                   cwd=workdir, check=True)
    return names


def run_planted(workdir: Path, planted: list[tuple[str, str, str, str, str]] = PLANTED) -> int:
    """Plant each listed bug in a fresh copy of the tree and run the test that must catch it; 0 if all are caught."""
    missed = 0
    for name, path, old, new, test in planted:
        prepare(workdir, [], [])
        target = workdir / path
        text = target.read_text(encoding="utf-8")
        if text.count(old) != 1:
            print(f"?? {name}: {path} holds {old!r} {text.count(old)} times (the source moved: update PLANTED)")
            missed += 1
            continue
        target.write_text(text.replace(old, new), encoding="utf-8")
        env = dict(os.environ, TRAWLGYM_CACHE=str(workdir.parent / "planted-cache"))
        code = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", test], cwd=workdir, env=env,
                              capture_output=True, text=True).returncode
        caught = code == 1
        missed += not caught
        print(f"{'caught' if caught else 'MISSED'} (pytest exit {code}): {name}  <- {test}", flush=True)
    return 1 if missed else 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.mutation", description=__doc__.split("\n\n")[0])
    p.add_argument("--target", choices=sorted(TARGETS), required=False,
                   help="force: ship/'s force modules; trawl: ship/trawl.py; envs: envs/ (without render.py, bench.py); "
                        "mpc: mpc/; agents: agents/ and agents/training/ (without the plots, "
                        "the training and MPC benches and the Ray backends); the module docstring says why")
    p.add_argument("--planted", action="store_true",
                   help="instead of mutmut: plant the bugs of issue 12's table one by one and run the test meant to catch each")
    p.add_argument("--workdir", type=Path, default=None, help="snapshot folder (default $TMPDIR/trawlgym-mutation/<target>)")
    p.add_argument("--modules", default=None,
                   help="comma-separated subset of the target's modules by stem (e.g. wind,waves); default all")
    p.add_argument("--tests", default=None, help="comma-separated test files or globs replacing the target's subset")
    p.add_argument("--max-children", type=int, default=2, help="mutants run in parallel (default 2)")
    p.add_argument("--no-compile", action="store_true",
                   help="no C compiler for the simulator: the CasADi virtual machine evaluates the steps")
    p.add_argument("--report-only", action="store_true", help="re-read the verdicts of a finished run in --workdir")
    p.add_argument("--recheck", type=Path, default=None, metavar="BASE",
                   help="the mutants named are re-run in --workdir (a fresh folder) and their verdicts replace those of the "
                        "finished run in BASE; the score printed is the combined one")
    p.add_argument("--sample", type=int, default=None, metavar="N",
                   help="complete an interrupted run in --workdir (kept, not wiped): run a uniform random sample of N of "
                        "its mutants not yet judged and report the score of the judged ones plus the sample's estimate "
                        "for the rest, with its 95 %% interval")
    p.add_argument("--seed", type=int, default=0, help="the --sample draw's seed (default 0)")
    p.add_argument("--stop-after", type=float, default=None, metavar="MIN",
                   help="interrupt the cheapest-first run after MIN wall minutes (mutmut keeps the verdicts so far, a "
                        "complete stratum of the cheapest); then complete it with --sample N")
    p.add_argument("mutants", nargs="*", help="mutant names or globs to (re)run, as mutmut takes them")
    args = p.parse_args(argv)
    if args.planted:
        return run_planted((args.workdir or Path(tempfile.gettempdir()) / "trawlgym-mutation" / "planted").resolve())
    if args.target is None:
        p.error("--target is required (or --planted)")

    target = TARGETS[args.target]
    workdir = (args.workdir or Path(tempfile.gettempdir()) / "trawlgym-mutation" / args.target).resolve()
    excluded = set(_expand(target.get("exclude", []), ROOT))
    modules = [m for m in _expand(target["modules"], ROOT) if m not in excluded]
    if args.modules:
        wanted = [m.strip() for m in args.modules.split(",") if m.strip()]
        unknown = [m for m in wanted if not any(Path(x).stem == m for x in modules)]
        if unknown:
            p.error(f"--modules: {', '.join(unknown)} not among the {args.target} target's modules "
                    f"({', '.join(Path(x).stem for x in modules)})")
        modules = [x for x in modules if Path(x).stem in wanted]
    tests = _expand(args.tests.split(",") if args.tests else target["tests"], ROOT)
    if not tests:
        p.error("no test files match the selection")

    deselect = [] if args.tests else list(target.get("deselect", []))
    base = args.recheck.resolve() if args.recheck else None
    if base is not None and not (base / "mutants").is_dir():
        p.error(f"--recheck: {base} holds no mutmut run")
    if base is not None and base == workdir:
        p.error("--recheck: give the re-check its own --workdir (the run there would be wiped)")
    started = time.time()
    if args.sample is not None and not args.report_only:
        if not (workdir / "mutants").is_dir():
            p.error(f"--sample: {workdir} holds no mutmut run to complete")
        pending = sorted(n for n, st in verdicts(workdir).items() if st == "not checked")
        drawn = random.Random(args.seed).sample(pending, min(args.sample, len(pending)))
        sample = {"seed": [args.seed], "population": len(pending), "names": drawn}
        if (workdir / SAMPLE_FILE).exists():  # a larger sample: the earlier draw plus N of the mutants it left
            earlier = json.loads((workdir / SAMPLE_FILE).read_text(encoding="utf-8"))
            sample = {"seed": list(earlier["seed"]) + [args.seed], "population": earlier["population"],
                      "names": earlier["names"] + drawn}
        (workdir / SAMPLE_FILE).write_text(json.dumps(sample, indent=1, ensure_ascii=False), encoding="utf-8")
        print(f"running {len(drawn)} more mutants for a sample of {len(sample['names'])} of the {sample['population']} "
              f"not judged in the run in {workdir}", flush=True)
        code = _run_mutmut(workdir, args.max_children, args.no_compile, drawn, "mutmut-sample.log",
                           target.get("mutant_cflags"))
        if code != 0:
            return code
        (workdir / "sample_runtime_s.txt").write_text(f"{time.time() - started:.1f}\n", encoding="utf-8")
    elif not args.report_only:
        prepare(workdir, modules, tests, deselect)
        print(f"mutating {len(modules)} module(s) against {len(tests)} test file(s) in {workdir}", flush=True)
        code = _run_mutmut(workdir, args.max_children, args.no_compile, args.mutants, "mutmut.log",
                           target.get("mutant_cflags"), None if args.stop_after is None else 60 * args.stop_after)
        if code != 0:
            return code
        (workdir / "runtime_s.txt").write_text(f"{time.time() - started:.1f}\n", encoding="utf-8")
    results = verdicts(workdir)
    if not results:
        print(f"no mutmut results in {workdir}", file=sys.stderr)
        return 1
    if base is not None:  # the re-checked mutants' new verdicts over the base run's
        def named(n: str) -> bool:
            return not args.mutants or any(fnmatch(n, g) for g in args.mutants)

        rechecked = {n: s for n, s in results.items() if named(n)}  # a glob replaces all the base's mutants it names
        base_results = verdicts(base)
        results = {n: s for n, s in base_results.items() if not named(n)} | rechecked
        print(f"{len(rechecked)} re-checked mutant(s) merged over the {len(results)} of {base}")
    equivalents = read_equivalents()
    run_modules = {module_of(n) for n in results}
    stale = sorted(n for n in set(equivalents) - set(results) if module_of(n) in run_modules)
    summary = score(results, equivalents)
    survivors = write_survivors(workdir, results, equivalents)
    runtime_file = workdir / "runtime_s.txt"
    elapsed = float(runtime_file.read_text()) if runtime_file.exists() else time.time() - started
    report = {"target": args.target, "modules": modules, "tests": tests, "deselected": deselect,
              "recheck_of": str(base) if base else None, "runtime_s": round(elapsed, 1),
              "summary": summary, "survivors": survivors, "unknown_equivalents": stale}
    (workdir / "report.json").write_text(json.dumps(report, indent=2, ensure_ascii=False), encoding="utf-8")
    print_table(summary)
    sample_file = (base or workdir) / SAMPLE_FILE
    if sample_file.exists():
        sample = json.loads(sample_file.read_text(encoding="utf-8"))
        if base is not None:  # the base's unjudged mutants out of the sample that the re-check replaced leave the rest
            drawn = set(sample["names"])
            replaced = [n for n, st in base_results.items() if named(n) and st == "not checked" and n not in drawn]
            unjudged = [n for n, st in rechecked.items() if st == "not checked" and n not in drawn]
            sample["population"] += len(unjudged) - len(replaced)
        report["sampled"] = estimate = stratified(results, equivalents, sample)
        (workdir / "report.json").write_text(json.dumps(report, indent=2, ensure_ascii=False), encoding="utf-8")
        print_estimate(estimate)
    print(f"\n{len(survivors)} non-equivalent survivor(s): {workdir / 'survivors.txt'}")
    if stale:
        print(f"{len(stale)} name(s) in {EQUIVALENTS.name} are not mutants of this run (renumbered?): {stale[:5]}")
    print(f"runtime {elapsed / 60:.1f} min; report {workdir / 'report.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
