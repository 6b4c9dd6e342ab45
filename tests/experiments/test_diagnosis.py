"""Swap experiments: the learner's loop over each state space, with splits counted by policy."""

import pytest

from issrl.experiments.diagnosis import SWAPS, swap_run, swap_table


def test_each_swap_runs_and_counts_what_split():
    results = [swap_run(swap, seed=0, trials=6, freeze_after=4, window=3) for swap in SWAPS]
    by_swap = {r.swap: r for r in results}
    learned, grid, frozen, only_b = (by_swap[s] for s in SWAPS)
    assert learned.splits_a > 0 and learned.states == 1 + learned.splits_a + learned.splits_b
    assert grid.splits_a == grid.splits_b == 0 and grid.states > 1  # states visited of the 319
    assert frozen.splits_a == frozen.splits_b == 0  # the frozen partition never splits
    assert only_b.splits_a == 0  # policy A is off
    assert all(0.0 <= r.success <= 1.0 for r in results)
    rows = swap_table(results)
    assert [row["swap"] for row in rows] == list(SWAPS)


def test_unknown_swaps_are_named():
    with pytest.raises(ValueError, match="'magic'"):
        swap_run("magic", seed=0, trials=1)
