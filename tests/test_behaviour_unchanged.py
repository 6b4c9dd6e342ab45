"""Restructuring leaves behaviour unchanged: short seeded runs replay their recorded fingerprints.

The fingerprints (`tests/data/behaviour.json`, made by `python -m tests.behaviour`) were recorded
before the learner was split into its parts (issue 12); every later change that is not meant to
alter what an agent does must keep them.
"""

import json

import pytest

from tests.behaviour import COMPARE_RUNS, GOLDEN, compare_fingerprint, shoot_fingerprint

RECORDED = json.loads(GOLDEN.read_text(encoding="utf-8"))


@pytest.mark.parametrize(("task", "agent", "seed", "trials"), COMPARE_RUNS)
def test_a_comparison_run_replays_its_recorded_trials(task, agent, seed, trials):
    assert compare_fingerprint(task, agent, seed, trials) == RECORDED[f"{task}/{agent}/seed{seed}/{trials}"]


def test_a_shoot_run_with_the_ball_change_replays(tmp_path):
    assert shoot_fingerprint(tmp_path) == RECORDED["shoot"]
