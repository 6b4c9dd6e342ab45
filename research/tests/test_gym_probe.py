"""research.gym_probe: the default learner on a gym task by a given success rule."""

import numpy as np

from research.gym_probe import main, probe


def test_a_probe_counts_terminations_whatever_the_rule(capsys):
    # CartPole's pole falls in each of its first episodes: every one terminates, so 16 of the
    # last 20 are first reached at episode 16 by either rule.
    for rule in ("return>=475", "terminated"):
        to_80, returns = probe("CartPole-v1", rule, [0], 20)
        assert to_80 == [16] and 5 < returns[0] < 100
    main(["CartPole-v1", "--seeds", "1", "--episodes", "20"])
    assert "rule None: episodes to 80 % terminated [16.0]" in capsys.readouterr().out
