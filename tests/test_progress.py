"""The benchmark's progress moves as the ships step, not per batch (issue 20 defect 6): agents.runner.EpisodeProgress
and the runner's reports."""
from __future__ import annotations

import numpy as np
import pytest

from agents.runner import EpisodeProgress, run_controller
from agents.suite import load_suite


def test_every_ship_counts_one_episode_whether_it_runs_to_the_limit_or_ends_early():
    reports: list[float] = []
    progress = EpisodeProgress(3, max_steps=10, report=reports.append, every=0.0)
    alive = np.ones(3, dtype=bool)
    for step in range(10):
        ended = alive & np.array([step == 2, False, step == 9])  # ship 0 exits at step 3; ship 1 runs past the limit
        progress.step(alive, ended)
        alive &= ~ended
    assert progress.credit == pytest.approx([1.0, 1.0, 1.0])  # ship 1: 10 steps of 1/10
    assert sum(reports) == pytest.approx(3.0)
    assert reports[0] == pytest.approx(0.3)  # the first step: 1/10 of an episode for each of 3 ships


def test_a_ship_that_runs_past_max_steps_is_not_counted_twice():
    progress = EpisodeProgress(1, max_steps=4, report=lambda k: None)
    for _ in range(6):  # the runner allows max_steps + 2
        progress.step(np.ones(1, dtype=bool), np.zeros(1, dtype=bool))
    assert progress.credit[0] == pytest.approx(1.0)


def test_the_runner_reports_fractions_during_a_batch_and_the_episodes_in_total():
    suite = load_suite("smoke")  # one batch of 4 ships, 90 s episodes
    reports: list[float] = []
    run_controller("zero", suite, reports.append, one_ship_calls=0)
    assert len(suite.batches()) == 1
    assert len(reports) > 10  # many reports within the one batch (every 1/4 episode of work)
    assert all(0 < r < 4 for r in reports[:-1])
    assert sum(reports) == pytest.approx(len(suite.episodes))
