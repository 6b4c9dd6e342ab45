"""research.first_tie: the first tie's rule played alone, fitted plain and by Manly's transform."""

import numpy as np
import pytest

from research.first_tie import main, measure, tie_line


def test_the_plain_line_of_two_crossing_primitives_by_hand():
    # primitive 0's returns x, primitive 1's 2 - x: 0's less 1's is 2x - 2.
    x = np.linspace(0.0, 2.0, 5)[:, None]
    ones = np.ones(5)
    direction, offset = tie_line(((x, x[:, 0], ones), (x, 2.0 - x[:, 0], ones)), lambda y: y)
    assert direction == pytest.approx([2.0]) and offset == pytest.approx(-2.0)


def test_a_seed_that_has_not_split_reports_none(capsys):
    # seed 0's first split comes at its 65th episode: after 10 its one state is whole.
    assert measure(0, 10) == {"seed": 0, "episodes": None}
    main(["--seeds", "0", "--episodes", "10"])
    assert "   0  none" in capsys.readouterr().out
