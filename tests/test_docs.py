"""The documentation site (mkdocs.yml, docs/): it builds with ``mkdocs build --strict``, so a broken link, anchor,
image or snippet, or a nav entry without its page, fails; the README's own links resolve; the figures' command
(``python -m agents.plots RESULTS --out DIR``) redraws a results folder's summary plots."""
from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
HAVE_MKDOCS = all(importlib.util.find_spec(m) is not None for m in ("mkdocs", "material", "pymdownx"))
needs_mkdocs = pytest.mark.skipif(not HAVE_MKDOCS, reason="mkdocs / mkdocs-material not installed (the `docs` extra: "
                                                          "pip install -e '.[docs]'; .ci/setup installs it)")
# the files the site reads: its config, its pages and the READMEs its pages include (pymdownx.snippets)
SITE_FILES = ("mkdocs.yml", "README.md", "envs/README.md", "policies/README.md")


def _build(root: Path, site: Path) -> subprocess.CompletedProcess:
    """``mkdocs build --strict`` of the project at ``root`` into ``site`` (snippet paths are from the cwd, the root)."""
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(root / "mkdocs.yml"),
                           "-d", str(site)], cwd=root, env=env, capture_output=True, text=True, timeout=300)


class _Loader(yaml.SafeLoader):
    """mkdocs.yml may hold tags (!ENV, !!python/name) a safe loader refuses: read them as plain values."""


_Loader.add_multi_constructor("", lambda loader, suffix, node: None)


def _nav_pages(nav) -> list[str]:
    out = []
    for entry in nav:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        out += _nav_pages(value) if isinstance(value, list) else [value]
    return out


@needs_mkdocs
def test_the_site_builds_strict_with_every_page_and_the_readme_parts(tmp_path):
    done = _build(ROOT, tmp_path / "site")
    assert done.returncode == 0, f"mkdocs build --strict failed:\n{done.stdout}\n{done.stderr}"
    pages = _nav_pages(yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=_Loader)["nav"])
    assert "index.md" in pages and "ARCHITECTURE.md" in pages and len(pages) >= 10
    for page in pages:
        html = tmp_path / "site" / ("index.html" if page == "index.md" else Path(page).with_suffix("") / "index.html")
        assert html.is_file(), f"{page} in the nav but no {html}"
    # the home page includes the README's quick start, the benchmark page its headline table (the snippets resolve)
    home = (tmp_path / "site" / "index.html").read_text()
    assert "trawlgym/TrackKeeping-BF9-v0" in home and "trawler.png" in home
    bench = (tmp_path / "site" / "benchmark" / "index.html").read_text()
    assert "turn_starboard (7,9)" in bench and "--8&lt;--" not in bench


@needs_mkdocs
def test_a_broken_link_anchor_or_missing_page_fails_the_build(tmp_path):
    """The same site with three faults planted in a copy: each is reported and the strict build fails."""
    root = tmp_path / "project"
    shutil.copytree(ROOT / "docs", root / "docs")
    for name in SITE_FILES:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, root / name)
    with open(root / "docs" / "benchmark.md", "a", encoding="utf-8") as fh:
        fh.write("\n[a page nobody wrote](no_such_page.md) and [an anchor nobody set](validation.md#no-such-anchor)\n")
    (root / "docs" / "generalisation.md").unlink()  # in the nav, gone
    done = _build(root, tmp_path / "site")
    out = done.stdout + done.stderr
    assert done.returncode != 0, out
    assert "no_such_page.md" in out and "no-such-anchor" in out and "generalisation.md" in out, out


def test_the_readme_links_and_images_resolve():
    """Every relative link and image of README.md names a file of the project (the pages, the figures, the READMEs)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)\s]+)\)", readme)
    assert any(t.startswith("docs/") for t in targets)
    missing = [t for t in targets if "://" not in t and not (ROOT / t.split("#", 1)[0]).exists()]
    assert not missing, f"README.md links to missing files: {missing}"


def _summary(path: Path, reference: bool) -> None:
    """A two-controller, two-BF summary.json as agents.results writes it (a null interval bound included); with
    ``reference``, two conditions, one the reference."""
    from agents.results import TABLE_METRICS

    rows = []
    for k, controller in enumerate(("autopilot", "mpc")):
        for bf in ("7", "9"):
            for condition in (("reference", "heavy_gear") if reference else (None,)):
                row = {"controller": controller, "beaufort": bf, "episodes": 2, "cases": 2}
                if condition is not None:
                    row.update(condition=condition, reference="reference")
                for m in set(TABLE_METRICS) | {"rms_cross_track_m", "time_over_rated_s"}:
                    value = 1.0 + k + int(bf) / 10
                    row.update({m: value, f"{m}_ci_low": value * 0.9, f"{m}_ci_high": None if m == "success" else value * 1.1})
                    if reference:
                        row[f"{m}_ref"] = value / 2
                rows.append(row)
    path.mkdir(parents=True, exist_ok=True)
    (path / "summary.json").write_text(json.dumps({"rows": rows}))


def test_the_figures_command_redraws_a_results_folders_summary_plots(tmp_path, capsys):
    """A composite suite with a reference condition (the generalisation suite's kind): all three summary plots."""
    from agents import plots

    _summary(tmp_path / "gen", reference=True)
    assert plots.main([str(tmp_path / "gen"), "--out", str(tmp_path / "fig"), "--prefix", "generalisation_"]) == 0
    made = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert made == ["generalisation_degradation.png", "generalisation_metrics_by_bf.png", "generalisation_tradeoff.png"]
    assert sorted(Path(line).name for line in capsys.readouterr().out.split()) == made
    for name in made:
        assert (tmp_path / "fig" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_figures_command_refuses_a_folder_without_a_summary(tmp_path, capsys):
    from agents import plots

    assert plots.main([str(tmp_path), "--out", str(tmp_path / "fig")]) == 2
    assert "summary.json" in capsys.readouterr().err
    (tmp_path / "summary.json").write_text("{}")
    assert plots.main([str(tmp_path), "--out", str(tmp_path / "fig")]) == 2
    assert "not a benchmark summary" in capsys.readouterr().err
    assert not (tmp_path / "fig").exists() or not any((tmp_path / "fig").iterdir())
