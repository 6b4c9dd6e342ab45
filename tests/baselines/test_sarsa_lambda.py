"""Linear Sarsa(lambda) over tile-coded features: updates by hand, determinism, learning MountainCar."""

import gymnasium as gym
import numpy as np
import pytest

from issrl.baselines import SarsaLambdaAgent, TileCoder
from tests.tasks import Corridor


def _corridor_agent(env, **kwargs):
    # One tile per 0.5 m on [0, 4], one tiling: the corridor's positions 0.25, 0.75, ... never share a feature.
    coder = TileCoder(low=[0.0], high=[4.0], tiles=8, tilings=1)
    settings = {"epsilon": 0.0, "success_when": "terminated", "step_size": 0.5, "gamma": 0.9, "lam": 0.8, **kwargs}
    return SarsaLambdaAgent(coder, env.action_space, seed=0, **settings)


def test_a_one_step_goal_moves_its_weight_by_alpha():
    env = Corridor(start=2.75)  # one step to x = 3.25, the goal
    agent = _corridor_agent(env)
    agent.train(env, 1)
    # delta = 1 - 0; w += alpha delta, alpha = step_size / tilings = 0.5.
    assert agent.values(agent.coder.active([2.75]))[0] == pytest.approx(0.5)


def test_traces_carry_the_goal_back_by_gamma_lambda_per_step():
    env = Corridor(start=2.25)  # 2.25 -> 2.75 (reward 0) -> 3.25 (goal)
    agent = _corridor_agent(env)
    agent.train(env, 1)
    # Step 1: delta = 0 + 0.9 * 0 - 0 = 0. Step 2: delta = 1, the first feature's trace is 0.9 * 0.8.
    assert agent.values(agent.coder.active([2.75]))[0] == pytest.approx(0.5)
    assert agent.values(agent.coder.active([2.25]))[0] == pytest.approx(0.5 * 0.72)


def test_same_seed_same_weights():
    weights = []
    for _ in range(2):
        env = gym.make("MountainCar-v0")
        sp = env.observation_space
        agent = SarsaLambdaAgent(TileCoder(sp.low, sp.high, 4, 4), env.action_space, seed=5, epsilon=0.2)
        agent.train(env, 3)
        weights.append(agent.weights_.copy())
    np.testing.assert_array_equal(*weights)


@pytest.mark.slow
def test_learns_mountain_car_within_150_episodes():
    # Sutton & Barto's setting (8 tilings of 8 x 8, alpha 0.5 / 8, lambda 0.9, greedy): random
    # play never reaches the goal in 200 steps; here the episodes shorten well below the limit.
    env = gym.make("MountainCar-v0")
    sp = env.observation_space
    agent = SarsaLambdaAgent(TileCoder(sp.low, sp.high, 8, 8), env.action_space, seed=0, gamma=1.0, epsilon=0.0,
                             success_when="terminated")
    log = agent.train(env, 150)
    returns = np.array(log.env_return)
    assert np.mean(log.success[-50:]) == 1.0
    assert returns[-50:].mean() > -140 > returns[:20].mean()


def test_bad_settings_are_refused():
    env = Corridor()
    coder = TileCoder(low=[0.0], high=[4.0])
    with pytest.raises(ValueError, match="lam=2"):
        SarsaLambdaAgent(coder, env.action_space, lam=2)
    with pytest.raises(ValueError, match="step_size=0"):
        SarsaLambdaAgent(coder, env.action_space, step_size=0)
    with pytest.raises(TypeError, match="Discrete"):
        SarsaLambdaAgent(coder, gym.spaces.Box(0, 1, (1,)))
