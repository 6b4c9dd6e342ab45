"""`ISSAgent.predict`: Stable-Baselines3's policy convention, so its `evaluate_policy` runs on the agent."""

import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv

from issrl.learner import ISSAgent
from tests.learner.test_agent import trained
from tests.tasks import PointRobot2D


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> str:
    """The default learner trained for 40 trials on the point task, saved."""
    env = PointRobot2D()
    agent = ISSAgent(env.observation_space, env.action_space, seed=0)
    agent.train(env, 40)
    return str(agent.save(tmp_path_factory.mktemp("predict") / "model"))


def _episodes_by_act(agent: ISSAgent, seed: int, n: int) -> list[tuple[float, int]]:
    """(return, length) of `n` episodes of `act`, the first reset with `seed`, the next ones
    continuing the environment's generator (as a vectorised environment resets)."""
    env, found = PointRobot2D(), []
    obs, _ = env.reset(seed=seed)
    for _ in range(n):
        agent.reset_policy()
        total, length, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(agent.act(obs))
            total, length, done = total + reward, length + 1, terminated or truncated
        found.append((total, length))
        obs, _ = env.reset()
    return found


def test_evaluate_policy_plays_the_episodes_act_plays(saved):
    vec = DummyVecEnv([PointRobot2D])
    vec.seed(7)
    returns, lengths = evaluate_policy(ISSAgent.load(saved), vec, n_eval_episodes=6, warn=False,
                                       return_episode_rewards=True)
    expected = _episodes_by_act(ISSAgent.load(saved), seed=7, n=6)
    assert list(zip(returns, lengths)) == expected
    assert [r for r, _ in expected] == [1.0] * 6  # the trained agent reaches the goal from each start


def test_one_observation_gives_a_0d_action_and_the_actions_in_progress():
    agent, env = trained(trials=5)
    obs, _ = env.reset(seed=3)
    action, state = agent.predict(obs)
    assert action.shape == () and env.action_space.contains(int(action))
    assert len(state) == 1 and state[0].steps == 1
    _, state = agent.predict(obs, state=state)
    assert state[0].steps in (1, 2)  # the same action went on, or the state changed and a new one began


def test_an_episode_start_forgets_only_its_own_environment_s_action():
    agent, env = trained(trials=5)
    obs = np.stack([env.reset(seed=k)[0] for k in (1, 2)])
    _, state = agent.predict(obs)
    going_on = state[0]
    _, state = agent.predict(obs, state=state, episode_start=np.array([False, True]))
    assert state[0] is going_on and state[0].steps == 2
    assert state[1].steps == 1


@pytest.mark.parametrize("observation", [np.zeros(3), np.zeros((2, 3)), np.zeros((2, 2, 2))])
def test_an_observation_of_another_shape_is_refused_by_its_shape(observation):
    agent, _ = trained(trials=1)
    with pytest.raises(ValueError, match=r"observation has shape"):
        agent.predict(observation)


def test_a_state_for_another_number_of_environments_is_refused():
    agent, _ = trained(trials=1)
    _, state = agent.predict(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="state has 2 entries"):
        agent.predict(np.zeros((3, 2)), state=state)
