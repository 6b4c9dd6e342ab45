"""Image features against geometric ones (the agreement measurement)."""

import pytest

from research.agreement import FEATURE_RANGES, feature_agreement, main


def test_agreement_compares_every_feature_and_the_errors_are_small():
    rows, summary = feature_agreement(placements=40, seed=3)
    assert {row.feature for row in rows} == set(FEATURE_RANGES)
    for row in rows:
        assert row.compared > 5 and 0.0 <= row.median_error <= row.p95_error
        if row.feature != "goal orientation":
            assert row.p95_share_of_range < 0.05
    assert summary["ball seen alike"] > 0.9 and summary["goal seen alike"] > 0.9


def test_agreement_is_reproducible_and_refuses_no_placements():
    assert feature_agreement(placements=5, seed=1) == feature_agreement(placements=5, seed=1)
    with pytest.raises(ValueError, match="placements=0"):
        feature_agreement(placements=0)


def test_the_command_prints_the_table(capsys):
    assert main(["--placements", "3"]) == 0
    out = capsys.readouterr().out
    assert "ball x" in out and "seen alike" in out
