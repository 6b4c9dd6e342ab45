"""Swap experiments: the learner's loop over each state space, with splits counted by policy."""

import pytest

from research.diagnosis import SWAPS, main, swap_run, swap_table

# Policy A splits, in the primitive mode that the fixed partitions take.
POLICY_A = {"actions": {"mode": "primitive"}}


def test_each_swap_runs_and_counts_what_split():
    results = [swap_run(swap, seed=0, trials=6, freeze_after=4, window=3, greedy_trials=2, learner="iss-faithful",
                        settings=POLICY_A) for swap in SWAPS]
    by_swap = {r.swap: r for r in results}
    learned, grid, frozen, only_b, reactive, positions = (by_swap[s] for s in SWAPS)
    assert learned.splits_a > 0 and learned.states == 1 + learned.splits_a + learned.splits_b
    assert grid.splits_a == grid.splits_b == 0 and grid.states > 1  # states visited of the 319
    assert frozen.splits_a == frozen.splits_b == 0  # the frozen partition never splits
    assert only_b.splits_a == 0  # policy A is off
    assert reactive.splits_a == reactive.splits_b == 0 and 1 <= reactive.states <= 7  # one per primitive chosen
    assert positions.splits_a == positions.splits_b == 0 and 1 <= positions.states <= 20  # visited of the 20
    assert all(0.0 <= r.success <= 1.0 and sum(r.greedy.end_reasons.values()) == 2 for r in results)
    rows = swap_table(results)
    assert [row["swap"] for row in rows] == list(SWAPS)


def test_unknown_swaps_starts_and_learners_are_named():
    with pytest.raises(ValueError, match="'magic'"):
        swap_run("magic", seed=0, trials=1)
    with pytest.raises(ValueError, match="'far'"):
        swap_run("learned", seed=0, trials=1, start="far")
    with pytest.raises(ValueError, match="'iss-magic'"):
        swap_run("learned", seed=0, trials=1, learner="iss-magic")


def test_a_swap_runs_the_named_learner_on_the_named_starts():
    # The real-robot default on paper starts has policy A off: only rewards split its states.
    result = swap_run("learned", seed=0, trials=4, window=2, greedy_trials=1, start="paper")
    assert result.splits_a == 0 and result.states == 1 + result.splits_b


def test_the_reactive_states_are_what_the_reactive_shooter_would_do():
    import gymnasium as gym

    import issrl
    from issrl.envs.reactive import FeatureController
    from research.diagnosis import swap_agent

    env = gym.make(issrl.SOCCER_ENV_ID, start="paper")
    agent = swap_agent("reactive", env, seed=0, start="paper", learner="iss")
    agent.train(env, 0)
    obs, _ = env.reset(seed=3)
    controller = FeatureController()
    for _ in range(40):
        assert agent.classify(obs) == controller(obs)
        obs, *_ = env.step(controller(obs))
    env.close()


def test_a_greedy_trace_counts_state_changes_by_hand():
    from issrl.baselines import UniformGrid
    from issrl.learner import ActionsConfig, FixedGridConfig, ISSAgent, ISSConfig
    from research.diagnosis import greedy_trace
    from tests.tasks import Corridor

    # Corridor from x = 0.25 by +-0.5 a step, bins of width 1 on [0, 4], goal at x >= 3. With Q
    # preferring action 0 (right) by 1.0 everywhere, the greedy policy crosses bins 0 -> 1 -> 2 -> 3:
    # three state changes, none back into the state just left, and scores every trial.
    env = Corridor(n_actions=2)
    config = ISSConfig(states=FixedGridConfig(UniformGrid(low=(0.0,), high=(4.0,), bins=4)),
                       actions=ActionsConfig(mode="primitive", epsilon=0.0))
    agent = ISSAgent(env.observation_space, env.action_space, config=config)
    agent.train(env, 0)
    agent.values_.q[:, 0] = 1.0
    trace = greedy_trace(agent, env, trials=2)
    assert trace.success == 1.0 and trace.state_changes == 3 and trace.revisits == 0
    assert trace.q_margin == 1.0 and trace.end_reasons == {"goal": 2}


def test_the_table_gives_how_the_greedy_trials_ended_over_all_seeds_by_hand():
    from research.diagnosis import GreedyTrace, SwapResult

    def run(seed, ends):
        return SwapResult("reactive", seed, 10, 0.5, 5, 0, 0, GreedyTrace(0.5, 3.0, 1.0, 0.1, ends))

    # 3 + 1 goals, 1 out of play, 0 + 3 time limits over 8 greedy trials of two seeds.
    rows = swap_table([run(0, {"goal": 3, "out_of_play": 1}), run(1, {"goal": 1, "time limit": 3})])
    assert rows[0]["ends"] == {"goal": 0.5, "time limit": 0.375, "out_of_play": 0.125}


def test_a_run_reports_the_cuts_its_returns_support_within_its_cells():
    result = swap_run("positions", seed=0, trials=6, window=3, greedy_trials=1, start="paper",
                      learner="iss-persist-time", cut_support="fit", cut_cells=4)
    assert all(cut.cells <= 4 and cut.improvement > 0 for cut in result.cuts)
    with pytest.raises(ValueError, match="scheme='env'"):
        swap_run("positions", seed=0, trials=1, start="paper", learner="iss", cut_support="gain")
    with pytest.raises(ValueError, match="'best'"):
        swap_run("positions", seed=0, trials=1, start="paper", learner="iss-persist-time", cut_support="best")


@pytest.mark.slow
def test_the_positions_runs_own_returns_support_the_positions_cuts():
    # The values over PositionGrid act differently in its 20 states, so the primitive that their
    # returns rate best changes across its five cuts: the gain rating finds those five and no more
    # within 20 cells (about a minute).
    from research.partitions import PositionGrid

    result = swap_run("positions", seed=0, trials=1500, greedy_trials=1, start="paper", learner="iss-persist-time",
                      cut_support="gain", cut_cells=20)
    edges = {0: PositionGrid.BALL_EDGES, 1: (PositionGrid.NEAR_SIZE,), 2: PositionGrid.GOAL_EDGES}
    assert len(result.cuts) == 5
    for cut in result.cuts:
        assert min(abs(cut.threshold - edge) for edge in edges[cut.feature]) < 0.1
    assert sorted(cut.feature for cut in result.cuts) == [0, 0, 1, 2, 2]


def test_the_command_prints_the_swap_table(capsys):
    assert main(["--seeds", "0", "--trials", "3", "--swaps", "grid319", "--greedy-trials", "1", "--jobs", "1",
                 "--set", "agent.values.alpha=0.5"]) == 0
    out = capsys.readouterr().out
    assert "grid319" in out and "values.alpha=0.5" in out


def test_the_command_refuses_a_setting_outside_the_learner_in_one_line(capsys):
    with pytest.raises(SystemExit):
        main(["--set", "env.start=easy"])
    assert "agent.PART.NAME=VALUE" in capsys.readouterr().err


def test_policy_b_only_splits_by_rewards_alone_and_refuses_a_grid_learner():
    import gymnasium as gym

    import issrl
    from research.diagnosis import swap_agent

    env = gym.make(issrl.SOCCER_ENV_ID, start="easy")
    only_b = swap_agent("policy B only", env, seed=0, learner="iss")
    assert only_b.config.states.split_by == ("reward",) and only_b.config.states.variance_threshold == 1e9
    with pytest.raises(ValueError, match="'return-grid'"):
        swap_agent("policy B only", env, seed=0, learner="iss-action-cuts")
    # Over a fixed partition the paper's target-state actions have no local models: primitives.
    assert swap_agent("grid319", env, seed=0, learner="iss-faithful").config.actions.mode == "primitive"
    env.close()
