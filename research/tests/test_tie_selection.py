"""research.tie_selection: the first tie's features by backward elimination, forward selection and
the best subset."""

import numpy as np

from research.tie_selection import backward, main, measure, subset


def _together(seed: int = 1993):
    """Two primitives' lines on x, with v = x + noise beside it (tests/segmentation/test_tie.py)."""
    rng = np.random.default_rng(seed)
    sides = []
    for sign, level in ((1.0, 0.0), (-1.0, 2.0)):
        x = rng.uniform(0.0, 2.0, 20)
        v = x + 0.2 * rng.standard_normal(20)
        sides.append((np.column_stack([x, v]), level + sign * x + 0.3 * rng.standard_normal(20), np.ones(20)))
    return tuple(sides)


def test_of_two_features_that_move_together_the_elimination_kept_the_one_the_returns_do_not_follow():
    features, difference = backward(_together(), 0.01)
    assert features == [1] and difference[0] > 0
    assert subset(_together(), 0.01, 1)[0] == [0], "of the single features, x leaves the less residual"


def test_a_seed_that_has_not_split_reports_none(capsys):
    # seed 0's first split comes at its 49th episode: after 10 its one state is whole.
    assert measure(0, 10) == {"seed": 0, "episodes": None}
    main(["--seeds", "0", "--episodes", "10"])
    out = capsys.readouterr().out
    assert "   0  none" in out and "mean" not in out


def test_on_seed_106_the_elimination_keeps_the_carts_position_and_forward_selection_the_pole():
    row = measure(106, 100)
    assert row["episodes"] == 43
    assert row["backward_features"] == [0, 2, 3] and sorted(row["forward_features"]) == [2, 3]
    assert row["forward"] == 500.0 and row["backward"] < 300.0
