"""The README's quick start, run as it stands: its python block (under "## Quick start") is executed verbatim in a
fresh interpreter in an empty folder, so the README cannot drift from the code. (The two-minute train-and-evaluate
recipe below it is too long for a test; it is run by hand and its wall time written beside it.)"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def quickstart_block(readme: str) -> str:
    """The first ```python block of the README's "## Quick start" section."""
    section = readme.split("\n## Quick start\n", 1)
    assert len(section) == 2, 'README.md has no "## Quick start" section'
    section = section[1].split("\n## ", 1)[0]
    match = re.search(r"^```python\n(.*?)^```$", section, flags=re.S | re.M)
    assert match, 'README.md "## Quick start" has no ```python block'
    return match.group(1)


def test_the_quick_start_block_is_short_and_near_the_top():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    code = quickstart_block(readme)
    assert len([line for line in code.splitlines() if line.strip()]) <= 10, "the quick start is ten lines of Python"
    assert readme.index("\n## Quick start\n") < readme.index("\n## The benchmark")
    for step in ("gym.make(", ".reset(", ".step(", 'render_mode="rgb_array"', ".render()", ".png"):
        assert step in code, step


def test_the_readme_quick_start_runs_verbatim(tmp_path):
    code = quickstart_block((ROOT / "README.md").read_text(encoding="utf-8"))
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                          env={"MPLBACKEND": "Agg", **os.environ})
    assert done.returncode == 0, f"the README's quick start failed:\n{done.stdout}\n{done.stderr}"
    # it prints the observation's shape, the reward, the cost and the cross-track error
    line = done.stdout.strip().splitlines()[-1]
    shape, reward, cost, cross = re.fullmatch(r"\((\d+),\) (\S+) (\S+) (\S+)", line).groups()
    import gymnasium as gym

    import envs  # noqa: F401

    assert int(shape) == gym.make("trawlgym/TrackKeeping-BF9-v0").observation_space.shape[0]
    assert float(reward) <= 1.0 and float(cost) >= 0.0 and abs(float(cross)) < 157.0  # the corridor's half-width
    png = (tmp_path / "trawler.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000  # a frame, not an empty image
