"""`issrl compare` on any registered Gymnasium id with a 1-D Box observation and Discrete actions,
its success the registry's reward threshold (a report, "return>=X"), with no code for the task
(issue 43)."""

import gymnasium as gym
import numpy as np
import pytest

from issrl.cli import main
from issrl.experiments.compare import run_comparison
from issrl.experiments.compare_report import report
from issrl.experiments.contenders import TASKS, build_learner, compare_task, run_setup
from issrl.trials import check_success_rule, is_success, return_rule

POINT_ID = "issrl-test/UnboundedPoint-v0"
if POINT_ID not in gym.registry:
    gym.register(POINT_ID, entry_point="tests.tasks:UnboundedPoint", reward_threshold=0.5)


# ---------------------------------------------------------------- the rule of success
@pytest.mark.parametrize(("terminated", "truncated", "reward", "episode_return", "rule", "success"), [
    (True, False, 1.0, 1.0, "terminated", True),
    (False, True, 1.0, 1.0, "terminated", False),
    (True, False, -1.0, -5.0, "positive_reward", False),
    (True, False, 1.0, -5.0, "positive_reward", True),
    (False, True, 1.0, 475.0, "return>=475", True),
    (True, False, 1.0, 474.0, "return>=475", False),  # CartPole's pole fell one step short
    (False, False, 1.0, 500.0, "return>=475", False),  # the trial goes on
    (True, False, -1.0, -90.5, "return>=-100", True),
])
def test_success_rules_by_hand(terminated, truncated, reward, episode_return, rule, success):
    assert is_success(terminated, truncated, reward, episode_return, rule) is success


@pytest.mark.parametrize("rule", ["return>=", "return>=abc", "return>=inf", "goal", 475, None])
def test_a_bad_success_rule_is_named(rule):
    with pytest.raises(ValueError, match="success_when="):
        check_success_rule(rule)


def test_a_registry_threshold_makes_a_return_rule():
    assert return_rule(475.0) == "return>=475" and return_rule(-110) == "return>=-110"


# ---------------------------------------------------------------- the tasks
def test_cartpole_is_a_documented_task_whose_success_is_the_registry_s_return():
    task = TASKS["CartPole-v1"]
    assert task.success_when == "return>=475" and task.facts.success_when == "return>=475"
    assert (task.reward_threshold, task.threshold_window, task.trials) == (195.0, 20, 500)
    # The goal tasks keep their goal.
    assert TASKS["MountainCar-v0"].success_when == TASKS["Acrobot-v1"].success_when == "terminated"


def test_a_registered_id_is_a_task_with_the_registry_s_threshold():
    task = compare_task(POINT_ID)
    assert (task.name, task.success_when, task.reward_threshold, task.default_learner) == (
        POINT_ID, "return>=0.5", 0.5, "iss")
    assert "iss" in task.agents and "tilecoding" in task.agents and "reactive" not in task.agents


@pytest.mark.parametrize(("name", "says"), [
    ("Pendulum-v1", "Pendulum-v1.*Discrete"),
    ("NoSuchTask-v0", "task 'NoSuchTask-v0' cannot be made.*doesn't exist"),
])
def test_a_task_the_method_cannot_take_is_named(name, says):
    with pytest.raises(ValueError, match=says):
        compare_task(name)


def test_the_command_line_refuses_such_a_task_in_one_line(tmp_path, capsys):
    assert main(["compare", "--tasks", "Pendulum-v1", "--seeds", "0", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Pendulum-v1" in err[0] and "Discrete" in err[0]


def test_tile_coding_on_a_space_without_bounds_tiles_the_range_random_actions_cover():
    task = TASKS["CartPole-v1"]
    env = task.make_env()
    coder = run_setup("tilecoding", task, env)["learner"]["coder"]
    again = run_setup("tilecoding", task, env)["learner"]["coder"]
    env.close()
    low, high = np.array(coder["low"]), np.array(coder["high"])
    assert np.all(np.isfinite(low)) and np.all(high > low) and coder == again
    assert low[2] < -0.2 and high[2] > 0.2  # the pole's angle, beyond where an episode ends


def test_every_agent_runs_on_a_registered_id_and_reports_by_its_rule(tmp_path):
    agents = ["iss", "iss-action-cuts", "tilecoding", "fqi"]
    results = run_comparison([POINT_ID], agents, [0], tmp_path, trials=6, n_jobs=1)[POINT_ID]
    assert sorted(r.agent for r in results) == sorted(agents)
    for result in results:
        # The point task pays 1 at its goal: success is a return of 0.5 or more.
        assert result.success.tolist() == (result.returns >= 0.5).tolist(), result.agent
    report({POINT_ID: results}, tmp_path)
    assert "A trial's success: a return of at least 0.5, however the trial ended." in (
        tmp_path / POINT_ID / "table.md").read_text()


def test_the_learner_on_cartpole_reports_no_success_where_the_pole_falls():
    task = TASKS["CartPole-v1"]
    env = task.make_env()
    agent = build_learner("iss", task, env, seed=0)
    log = agent.train(env, 5)
    env.close()
    assert max(log.env_return) < 475 and not any(log.success)
