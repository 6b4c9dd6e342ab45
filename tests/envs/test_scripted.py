"""The ground-truth scripted shooter: the task is solvable (DESIGN.md section 6)."""

import gymnasium as gym
import pytest

import issrl
from issrl.envs.scripted import ScriptedShooter


def success_rate(start: str, trials: int) -> float:
    env = gym.make(issrl.SOCCER_ENV_ID)
    controller = ScriptedShooter(env)
    goals = 0
    for seed in range(trials):
        obs, _ = env.reset(seed=seed, options={"start": start})
        while True:
            obs, reward, terminated, truncated, _ = env.step(controller(obs))
            if terminated or truncated:
                break
        goals += reward > 0
    return goals / trials


@pytest.mark.slow
@pytest.mark.parametrize("start", ["easy", "paper"])
def test_scripted_controller_scores_in_90_percent_of_200_trials(start):
    assert success_rate(start, 200) >= 0.9


def test_scripted_controller_refuses_other_environments():
    with pytest.raises(TypeError, match="CartPole"):
        ScriptedShooter(gym.make("CartPole-v1"))
