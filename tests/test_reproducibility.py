"""Results that hold under any load and a pinned environment (issue 21).

* The benchmark is a function of the seeds, the configs and the package versions: the same small suite run
  twice with the MPC (the one controller with a wall-clock path: its solve-time safety net), once with both
  cores kept busy by two other processes, gives the same metrics and counters, every one but the timings.
* The main job's numerics are portable: evaluate.py caps the SIMD dispatch of numpy, OpenBLAS, torch and MKL
  (agents.numerics), because their AVX-512 kernels round differently and the closed loop grows the difference.
* CI installs exactly the versions the README's figures were made with (``.ci/constraints.txt``), while the
  project itself declares open ranges for its users.
"""
from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from agents.numerics import PORTABLE_SIMD

ROOT = Path(__file__).resolve().parent.parent
CONSTRAINTS = ROOT / ".ci" / "constraints.txt"


def _requirement_name(requirement: str) -> str:
    """The normalised distribution name of a PEP 508 requirement string (PEP 503: lower case, runs of -_. -> -)."""
    name = re.match(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)", requirement).group(1)
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins() -> dict[str, str]:
    pins = {}
    for line in CONSTRAINTS.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, sep, version = line.partition("==")
            assert sep == "==" and version, f"{CONSTRAINTS}: '{line}' is not an exact pin (name==version)"
            pins[_requirement_name(name)] = version
    return pins


def test_constraints_pin_every_declared_requirement_exactly_and_pyproject_stays_open():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = list(project["dependencies"]) + [r for extra in project["optional-dependencies"].values() for r in extra]
    pins = _pins()
    missing = sorted({_requirement_name(r) for r in declared} - set(pins))
    assert not missing, f"{CONSTRAINTS} lacks pins for {missing}"
    assert pins["torch"] == "2.13.0"  # the CPU build on this machine's disk (a plain torch pulls a CUDA build)
    exact = [r for r in declared if "==" in r]
    assert not exact, f"pyproject.toml pins {exact}: keep the users' ranges open, pin in .ci/constraints.txt"


def test_ci_setup_installs_through_the_constraints():
    setup = (ROOT / ".ci" / "setup").read_text()
    assert "-c .ci/constraints.txt" in setup


def _metrics_without_timings(runs) -> list[dict]:
    """Every episode's metrics but the wall-clock ones (agents.results.TIMING_METRICS: decision times), and the
    controller's counters (all of them: counts, the solve timeouts among them)."""
    from agents.results import TIMING_METRICS

    out = []
    for run in runs:
        out.append(dict(run.diagnostics))
        for r in run.episodes:
            out.append({k: v for k, v in r.metrics.items() if k not in TIMING_METRICS})
    return out


@pytest.fixture
def cpu_hogs():
    """Two busy processes (one per core of the 2-core machine) for the duration of the test."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    yield procs
    for p in procs:
        p.kill()
        p.wait()


SMALL_SUITE = {"name": "determinism", "description": "BF 8 beam, one seed, 60 s", "env": "trackkeeping",
               "scenarios": ["bf8"], "directions": {"beam": {"wind_deg": 90, "waves_deg": 90, "current_deg": 90}},
               "seeds": [1], "duration_s": 60, "settle_s": 30, "max_batch": 64}


def test_benchmark_metrics_do_not_depend_on_the_machines_load(cpu_hogs, tmp_path):
    """A BF 8 beam episode with the torque-constrained MPC, once with the two CPU hogs running (started by the
    fixture: load 3 and more on the 2 cores) and once after they were stopped: identical metrics and counters
    (timeouts included) in every episode. The one-ship timing probe is off: it measures time, nothing else."""
    import yaml

    from agents.runner import run_controller
    from agents.suite import load_suite

    (tmp_path / "determinism.yaml").write_text(yaml.safe_dump(SMALL_SUITE))
    suite = load_suite(tmp_path / "determinism.yaml")
    assert all(p.poll() is None for p in cpu_hogs)
    loaded = [run_controller("mpc", suite, one_ship_calls=0)]
    assert all(p.poll() is None for p in cpu_hogs)  # the hogs ran for the whole loaded run
    for p in cpu_hogs:
        p.kill()
        p.wait()
    quiet = [run_controller("mpc", suite, one_ship_calls=0)]
    a, b = _metrics_without_timings(loaded), _metrics_without_timings(quiet)
    assert len(a) == 1 + len(suite.episodes) == 2
    assert a == b
    assert loaded[0].diagnostics["timeouts"] == 0 and loaded[0].diagnostics["samples"] == 60


# ------------------------------------------------------------------------------------------- portable numerics
def exp_digest() -> dict:
    """numpy's exp of a fixed sample (its SIMD kernel's last bits) and the SIMD state it ran under."""
    import hashlib

    import numpy as np

    from agents.numerics import state

    x = np.random.default_rng(0).uniform(-10, 10, 4096)
    return {"exp": hashlib.sha1(np.exp(x).tobytes()).hexdigest(), "state": state()}


def blas_digest() -> dict:
    """torch's float32 matmul (MKL's code path) and the SIMD state, scipy loaded (its OpenBLAS copy reports too)."""
    import hashlib

    import scipy.linalg  # noqa: F401
    import torch

    from agents.numerics import state

    g = torch.Generator().manual_seed(0)
    a, b = torch.randn(64, 128, generator=g), torch.randn(128, 64, generator=g)
    return {"mkl": hashlib.sha1((a @ b).numpy().tobytes()).hexdigest(), "state": state()}


def _in_subprocess(env_updates: dict, digest=exp_digest) -> dict:
    """``digest()`` in a fresh interpreter with the caps removed from this environment and ``env_updates`` set."""
    import json
    import os

    env = {k: v for k, v in os.environ.items() if k not in PORTABLE_SIMD}
    env.update(env_updates)
    script = f"import json; from tests.test_reproducibility import {digest.__name__} as d; print(json.dumps(d()))"
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, env=env)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def _native(digest=exp_digest) -> dict:
    """_in_subprocess({}, digest) computed in this process when none of the caps is set here (the libraries read
    their dispatch settings when loaded, from this environment, as a fresh interpreter with the caps removed would):
    one interpreter start (5-10 s) less. With a cap set in this environment, a fresh interpreter without them."""
    import os

    if any(name in os.environ for name in PORTABLE_SIMD):
        return _in_subprocess({}, digest)
    return digest()


def test_evaluate_py_sets_exactly_the_portable_simd_caps_before_importing_anything_numeric():
    """evaluate.py's literal caps are agents.numerics.PORTABLE_SIMD, and they are set before its first import of the
    project (numpy and torch read them when imported)."""
    import ast

    tree = ast.parse((ROOT / "evaluate.py").read_text())
    caps = [node for node in ast.walk(tree) if isinstance(node, ast.Dict)]
    assert len(caps) == 1 and ast.literal_eval(caps[0]) == PORTABLE_SIMD
    first_project_import = min(n.lineno for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module.startswith("agents"))
    assert caps[0].lineno < first_project_import


def _cpu_has_avx512() -> bool:
    try:
        return " avx512f " in f" {Path('/proc/cpuinfo').read_text()} ".replace("\n", " ")
    except OSError:
        return False


@pytest.mark.skipif(not _cpu_has_avx512(), reason="needs a CPU with AVX-512 (elsewhere numpy runs the AVX2 kernels anyway)")
def test_the_caps_switch_numpy_to_its_avx2_kernels_whose_last_bits_differ():
    """Why the caps exist: on an AVX-512 machine numpy's exp runs another kernel than on an AVX2 one, and the two
    differ in the last bits of some results (so closed-loop episodes diverge); under the caps numpy reports its AVX-512
    dispatch off and computes what an AVX2 machine computes."""
    native, capped = _native(), _in_subprocess(PORTABLE_SIMD)
    assert capped["state"]["portable"] and not capped["state"]["numpy_avx512_dispatch"]
    assert not native["state"]["portable"] and native["state"]["numpy_avx512_dispatch"]
    assert native["exp"] != capped["exp"]


def test_the_caps_pin_openblas_to_its_avx2_kernels_and_mkl_to_a_branch_of_its_own():
    """OpenBLAS (numpy's and scipy's BLAS) picks kernels by CPU model and MKL (torch's BLAS) honours an ISA branch on
    Intel CPUs only: under the caps both copies of OpenBLAS report the Haswell (AVX2 + FMA) kernels, and torch's
    float32 matmul runs another MKL code path than its default dispatch (the bits differ), so MKL reads the cap."""
    native = _native(blas_digest)
    capped = _in_subprocess(PORTABLE_SIMD, blas_digest)
    assert capped["state"]["openblas_cores"] == {"numpy": "Haswell", "scipy": "Haswell"}
    assert capped["state"]["portable"] and not native["state"]["portable"]
    assert native["mkl"] != capped["mkl"]


def test_the_readme_test_command_is_what_ci_runs():
    """The README's second command (set up, then the tests) is .ci/run's last line, and .ci/run sets up first."""
    run = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if line and not line.startswith("#")]
    assert run[-2] == "bash .ci/setup"
    readme = (ROOT / "README.md").read_text()
    assert f"    bash .ci/setup && {run[-1]}\n" in readme
