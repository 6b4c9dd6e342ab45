"""The ground-truth scripted shooter: the task is solvable (docs/design.md)."""

import gymnasium as gym
import pytest

from issrl.envs.scripted import ScriptedShooter
from issrl.experiments.calibration import success_rate


@pytest.mark.slow
@pytest.mark.parametrize("start", ["easy", "paper"])
def test_scripted_controller_scores_in_90_percent_of_200_trials(start):
    assert success_rate("scripted", start, trials=200).success_rate >= 0.9


def test_scripted_controller_refuses_other_environments():
    with pytest.raises(TypeError, match="CartPole"):
        ScriptedShooter(gym.make("CartPole-v1"))
