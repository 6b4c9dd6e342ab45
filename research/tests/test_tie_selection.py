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
    # seed 0's first split comes at its 65th episode: after 10 its one state is whole.
    assert measure(0, 10) == {"seed": 0, "episodes": None}
    main(["--seeds", "0", "--episodes", "10"])
    out = capsys.readouterr().out
    assert "   0  none" in out and "mean" not in out


def test_on_seed_115_the_three_choices_keep_different_features_and_each_holds_the_pole():
    # Under the product since F61 the first split's record is the one exploration made up; on it
    # the three choices differ on seed 115 of 100-139, and every choice holds the pole on 39 of 40.
    row = measure(115, 100)
    assert row["episodes"] == 65
    assert row["backward_features"] == [0, 2, 3] and row["forward_features"] == [0, 1, 2, 3]
    assert row["subset_features"] == [1, 2, 3]
    assert row["backward"] == row["forward"] == row["subset"] == 500.0
