"""Calibration measurements of the soccer task."""

import pytest

from issrl.experiments.calibration import calibrate, success_rate


def test_scripted_beats_random_on_easy_starts():
    scripted = success_rate("scripted", "easy", trials=10)
    random = success_rate("random", "easy", trials=10)
    assert scripted.success_rate >= 0.8 > random.success_rate
    assert scripted.trials == 10 and scripted.median_steps < 450


def test_always_forward_holds_one_primitive():
    from issrl.envs.car import Primitive
    from issrl.experiments.calibration import POLICIES

    act = POLICIES["forward"](None, "paper", 0)
    assert {act(obs) for obs in ([0.0] * 5, [2.0] * 5)} == {int(Primitive.FORWARD)}


def test_calibration_is_reproducible():
    assert calibrate(["paper"], ["random"], trials=3, seed=5) == calibrate(["paper"], ["random"], trials=3, seed=5)


@pytest.mark.parametrize("policy, trials, message", [("psychic", 1, "'psychic'"), ("random", 0, "trials=0")])
def test_bad_requests_name_the_value(policy, trials, message):
    with pytest.raises(ValueError, match=message):
        success_rate(policy, "easy", trials)


def test_the_reactive_ceiling_is_the_best_feature_only_policy():
    from issrl.experiments.calibration import CalibrationRow, reactive_ceiling

    rows = [CalibrationRow("scripted", "paper", 10, 9, 200.0), CalibrationRow("forward", "paper", 10, 1, 90.0),
            CalibrationRow("reactive", "paper", 10, 7, 150.0), CalibrationRow("clone", "paper", 10, 3, 300.0),
            CalibrationRow("random", "easy", 10, 1, 450.0)]
    best = reactive_ceiling(rows)
    # The scripted shooter sees the ground truth: never the reactive ceiling, however well it does.
    assert best["paper"].policy == "reactive" and best["easy"].policy == "random"
