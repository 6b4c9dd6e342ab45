"""The racing coordinate search over a fixed state space's policies (`issrl.baselines.policy_search`)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st

from research.policy_search import RacingSearch


class TwoRooms(gym.Env):
    """Two rooms, the observation the room's number; a trial starts in either with even odds.

    In room 0, action 1 walks into room 1 and every other action stays. In room 1, action 2 scores
    (reward 1) and every other action fails (reward 0); both end the trial. Truncated after 5 steps.
    The best policy is (1, 2); with (0, 0) nothing scores.
    """

    def __init__(self) -> None:
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(3)
        self._room, self._steps = 0, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._room, self._steps = int(self.np_random.integers(2)), 0
        return np.array([self._room], dtype=np.float32), {}

    def step(self, action):
        self._steps += 1
        if self._room == 1:
            return np.array([1.0], dtype=np.float32), float(action == 2), True, False, {}
        if action == 1:
            self._room = 1
        return np.array([self._room], dtype=np.float32), 0.0, False, self._steps >= 5, {}


def _room(observation: np.ndarray) -> int:
    return int(observation[0])


def test_the_race_finds_the_best_policy_of_two_rooms_in_three_rounds():
    # By hand: from (0, 0), racing room 0 finds nothing (walking on meets action 0 in room 1, a
    # failure); racing room 1 finds action 2 (it scores every start in room 1, about half of 20);
    # racing room 0 again then finds action 1 (every start scores). Whichever room is seen first,
    # three rounds of 20 x (3 + 2) trials reach (1, 2), and the 20 trials kept after them all score.
    search = RacingSearch(_room, n_states=2, n_actions=3, batch=20, search_trials=1 + 3 * 100, seed=0)
    assert search.round_trials() == 100
    outcomes = search.train(TwoRooms(), trials=1 + 3 * 100 + 20)
    assert search.policy_.tolist() == [1, 2]
    assert search.rounds_ == 3
    assert len(outcomes) == 321 and outcomes[-20:].all()


def test_the_same_seed_gives_the_same_search():
    runs = [RacingSearch(_room, n_states=2, n_actions=3, batch=3, search_trials=200, seed=7) for _ in range(2)]
    results = [run.train(TwoRooms(), trials=250) for run in runs]
    np.testing.assert_array_equal(results[0], results[1])
    assert runs[0].policy_.tolist() == runs[1].policy_.tolist()


class OneStep(gym.Env):
    """One state; the last action scores, every other fails; every trial is one step."""

    def __init__(self, n_actions: int) -> None:
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(n_actions)
        self.n_actions = n_actions

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(1, dtype=np.float32), float(action == self.n_actions - 1), True, False, {}


@settings(max_examples=25, deadline=None)
@given(n_actions=st.integers(1, 9), batch=st.integers(1, 4), rounds=st.integers(1, 3))
def test_a_round_takes_the_trials_it_says_and_the_search_keeps_to_its_budget(n_actions, batch, rounds):
    cost = RacingSearch(lambda s: 0, n_states=1, n_actions=n_actions, batch=batch).round_trials()
    # One trial first (nothing is seen yet), then rounds that fit the budget, then the kept policy.
    search = RacingSearch(lambda s: 0, n_states=1, n_actions=n_actions, batch=batch,
                          search_trials=1 + rounds * cost + cost - 1, seed=1)
    outcomes = search.train(OneStep(n_actions), trials=1 + rounds * cost + 3)
    assert search.rounds_ == rounds  # the next round would pass the budget by one trial: it does not start
    assert len(outcomes) == 1 + rounds * cost + 3
    assert search.policy_.tolist() == [n_actions - 1]  # the one action that scores wins its race
    assert outcomes[-3:].all()


@pytest.mark.parametrize(("field", "value"), [("batch", 0), ("n_actions", 0), ("n_states", 0), ("search_trials", -1)])
def test_bad_settings_raise_naming_the_setting(field, value):
    settings_ = {"n_states": 2, "n_actions": 3, "batch": 5, "search_trials": 10, field: value}
    with pytest.raises(ValueError, match=field):
        RacingSearch(_room, **settings_)


def test_the_search_over_the_reactive_states_runs():
    from research.reactive_search import search

    last, greedy, policy = search(0, "easy", trials=70, search_trials=65, batch=5)
    assert 0.0 <= last <= 1.0 and 0.0 <= greedy <= 1.0 and len(policy) == 7
