"""Shared fixtures: vessel models and simulators are built once per test session."""
from __future__ import annotations

import copy
import os
import tempfile

import pytest
import yaml

# Compiled step functions go to a per-run cache unless the user set one.
os.environ.setdefault("TRAWLGYM_CACHE", os.path.join(tempfile.gettempdir(), "trawlgym-test-cache"))

from ship.config import parse_vessel, resolve_vessel_path  # noqa: E402
from ship.model import ShipModel, load_model  # noqa: E402
from ship.simulator import Simulator  # noqa: E402


def cached_scope(default: str):
    """Fixture scope ``default`` ("session", "module"), except while mutmut maps tests to the functions they call
    (``python -m tests.mutation``; MUTANT_UNDER_TEST=stats): then every test builds its own models, so a constructor
    is seen as called by each test that uses what it built, and its mutants are run against those tests."""

    def scope(fixture_name: str, config) -> str:
        return "function" if os.environ.get("MUTANT_UNDER_TEST") == "stats" else default

    return scope


@pytest.fixture(autouse=True)
def _env_plants_per_test_while_mapping():
    """While mutmut maps tests to functions (as ``cached_scope``), each test builds its env plants afresh: the step
    kernel traces envs.observations/rewards/signals/track once per plant, and with envs.core.plant_for's per-process
    cache only the first test of the session would be seen calling them."""
    import sys

    core = sys.modules.get("envs.core")
    clear = getattr(getattr(core, "plant_for", None), "cache_clear", None)
    if clear is not None and os.environ.get("MUTANT_UNDER_TEST") == "stats":
        clear()
    yield


@pytest.fixture(scope=cached_scope("session"))
def trawler() -> ShipModel:
    return load_model("trawler")


@pytest.fixture(scope=cached_scope("session"))
def kvlcc2_l7() -> ShipModel:
    return load_model("kvlcc2_l7")


@pytest.fixture(scope=cached_scope("session"))
def kvlcc2() -> ShipModel:
    return load_model("kvlcc2")


@pytest.fixture(scope=cached_scope("session"))
def twin_screw() -> ShipModel:
    return load_model("twin_screw_a")


@pytest.fixture(scope=cached_scope("session"))
def trawler_sim(trawler) -> Simulator:
    return Simulator(trawler)


@pytest.fixture(scope=cached_scope("session"))
def l7_sim(kvlcc2_l7) -> Simulator:
    return Simulator(kvlcc2_l7)


def vessel_dict(name: str) -> dict:
    """The raw YAML mapping of a shipped vessel (a fresh copy to modify)."""
    with open(resolve_vessel_path(name), encoding="utf-8") as fh:
        return copy.deepcopy(yaml.safe_load(fh))


def model_from(data: dict) -> ShipModel:
    return ShipModel(parse_vessel(data))


_SB3_MADE: list[tuple[str, str]] = []  # (test, folder): SB3 default log folders this process made in the temp dir


@pytest.fixture(scope="session", autouse=True)
def _no_sb3_folders_in_the_temp_dir():
    """Tests give SB3 a folder of their own (tmp_path) or a null logger (``Logger(None, [])``): SB3's default logger
    folder, ``<tempdir>/SB3-<date>`` (made by every ``learn()`` without a logger of its own), must not appear.

    The temp dir's ``SB3-*`` folders are compared before and after the session; a new one that this process made
    (``os.makedirs`` is watched for them, with the test that was running, ``PYTEST_CURRENT_TEST``) fails the session
    at its end, naming the test. New ones that this process did not make (another job on the shared machine, or a
    test's subprocess) are only warned about: they cannot be told apart."""
    import glob
    import warnings

    temp = os.path.abspath(tempfile.gettempdir())
    pattern = os.path.join(temp, "SB3-*")
    before = set(glob.glob(pattern))
    real = os.makedirs

    def watched(name, *args, **kwargs):
        path = os.path.abspath(os.fspath(name))
        if os.path.dirname(path) == temp and os.path.basename(path).startswith("SB3-"):
            _SB3_MADE.append((os.environ.get("PYTEST_CURRENT_TEST", "?"), path))
        return real(name, *args, **kwargs)

    os.makedirs = watched
    try:
        yield
    finally:
        os.makedirs = real
    new = set(glob.glob(pattern)) - before
    mine = [(test, path) for test, path in _SB3_MADE if path in new]
    others = new - {path for _, path in mine}
    if others:
        warnings.warn(f"{len(others)} SB3-* folder(s) appeared in {temp} during the session, not made by this process "
                      f"(another job, or a test's subprocess): {sorted(others)[:3]}")
    if mine:
        pytest.fail("SB3 made its default log folder in the temp dir (give the model a logger: tmp_path or "
                    "Logger(None, [])): " + "; ".join(f"{test} -> {path}" for test, path in mine), pytrace=False)
