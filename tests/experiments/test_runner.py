"""Runs on disk: folders, metrics, checkpoints, resume, corrupt files."""

import csv

import pytest

from issrl.experiments.config import DEFAULT_LEARNER, REAL_ROBOT_LEARNER, ShootConfig, load_config, save_config
from issrl.experiments.curves import success_last
from issrl.experiments.runner import read_metrics, run_shoot

TINY = ShootConfig(start="easy", trials=6, checkpoint_every=2, snapshot_trials=(4,))


class Interrupt(Exception):
    pass


def stop_after(trials: int):
    def on_trial(row):
        if row["trial"] + 1 == trials:
            raise Interrupt

    return on_trial


def without_wall_time(path):
    with open(path, newline="") as handle:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(handle)]


def test_success_last_counts_a_sliding_window_of_20():
    assert success_last([1] * 25).tolist() == list(range(1, 21)) + [20] * 5
    assert success_last([0, 1, 0, 1], window=2).tolist() == [0, 1, 1, 1]


def test_a_run_writes_everything_its_folder_promises(tmp_path):
    result = run_shoot(TINY, seed=0, out_dir=tmp_path)
    run = tmp_path / f"SoccerShoot-easy__{DEFAULT_LEARNER}__seed0"
    assert result.run_dir == run
    for name in ("config.toml", "metrics.csv", "curves.png", "model/agent.json", "model/agent.npz",
                 "model-trial4/agent.json", "checkpoints/latest.json"):
        assert (run / name).exists(), name
    rows = read_metrics(run / "metrics.csv")
    assert [r["trial"] for r in rows] == list(range(6))
    assert set(rows[0]) == {"trial", "success", "steps", "return", "states", "data", "wall_time_s"}
    assert load_config(run / "config.toml") == load_config(run / "config.toml")
    assert load_config(run / "config.toml").to_document() == TINY.to_document()


def test_resumed_run_equals_a_straight_run(tmp_path):
    run_shoot(TINY, seed=3, out_dir=tmp_path / "straight")
    with pytest.raises(Interrupt):
        run_shoot(TINY, seed=3, out_dir=tmp_path / "resumed", on_trial=stop_after(5))
    with pytest.raises(FileExistsError, match="resume"):
        run_shoot(TINY, seed=3, out_dir=tmp_path / "resumed")
    run_shoot(TINY, seed=3, out_dir=tmp_path / "resumed", resume=True)
    name = TINY.run_name(3)
    straight = without_wall_time(tmp_path / "straight" / name / "metrics.csv")
    resumed = without_wall_time(tmp_path / "resumed" / name / "metrics.csv")
    assert len(straight) == 6 and resumed == straight


def test_a_finished_run_is_reused_not_rerun(tmp_path):
    first = run_shoot(TINY, seed=1, out_dir=tmp_path)
    stamps = {p: p.stat().st_mtime_ns for p in first.run_dir.rglob("*") if p.is_file()}
    again = run_shoot(TINY, seed=1, out_dir=tmp_path, on_trial=stop_after(1))
    assert again.metrics == first.metrics
    # Nor written again, with resume either (the figures resume their runs).
    run_shoot(TINY, seed=1, out_dir=tmp_path, resume=True)
    assert {p: p.stat().st_mtime_ns for p in first.run_dir.rglob("*") if p.is_file()} == stamps


def test_another_configuration_in_the_same_folder_is_refused(tmp_path):
    changed = TINY.with_overrides({"env.sensor_noise_std": 0.01})
    run_shoot(changed, seed=0, out_dir=tmp_path)
    # A folder whose config says otherwise than its name (moved or renamed by hand) is refused.
    (tmp_path / changed.run_name(0)).rename(tmp_path / TINY.run_name(0))
    with pytest.raises(ValueError, match=r"another configuration \(env.sensor_noise_std: 0.01 -> None\)"):
        run_shoot(TINY, seed=0, out_dir=tmp_path)
    # A changed setting of the learner or the environment is another run folder (its name says what changed).
    assert TINY.with_overrides({"agent.values.alpha": 0.5}).run_name(0) != TINY.run_name(0) != changed.run_name(0)


@pytest.mark.parametrize(
    ("overrides", "seed", "message"),
    [({"env.nonexistent": 1}, 0, r"unknown environment setting\(s\) \['env.nonexistent'\]"),
     ({"env.sensor_noise_std": -1}, 0, "env.sensor_noise_std=-1"),
     ({"env.ball_radius_m": -1}, 0, "env.ball_radius_m=-1"),
     ({"agent.values.rewards.gamma": "abc"}, 0, "agent.values.rewards.gamma='abc'"),
     ({"agent.states.sides": [0]}, 0, r"unknown setting\(s\) \['agent.states.sides'\]; known: \['agent.states.after', 'agent.states.strategy'\]"),
     ({}, -1, "seed=-1")],
)
def test_a_bad_setting_is_named_and_leaves_no_folder_behind(tmp_path, overrides, seed, message):
    with pytest.raises(ValueError, match=message):
        run_shoot(TINY.with_overrides(overrides), seed=seed, out_dir=tmp_path)
    assert list(tmp_path.iterdir()) == []
    # The next correct run in that folder is not tripped by anything left behind.
    assert len(run_shoot(TINY, seed=0, out_dir=tmp_path).metrics) == TINY.trials


@pytest.mark.parametrize(
    "damage",
    [
        lambda run: (run / "checkpoints" / "latest.json").write_text("{oops"),
        lambda run: sorted(run.glob("checkpoints/trial-*/agent.npz"))[-1].write_bytes(b"zip?"),
    ],
)
def test_a_damaged_checkpoint_is_passed_over_and_the_run_ends_as_a_straight_one(tmp_path, damage):
    with pytest.raises(Interrupt):
        run_shoot(TINY, seed=0, out_dir=tmp_path, on_trial=stop_after(5))
    damage(tmp_path / TINY.run_name(0))
    said = []
    run_shoot(TINY, seed=0, out_dir=tmp_path, resume=True, on_start=lambda *args: said.append(args[2]))
    assert "passed over a damaged checkpoint" in said[0]
    run_shoot(TINY, seed=0, out_dir=tmp_path / "straight")
    name = TINY.run_name(0)
    assert without_wall_time(tmp_path / name / "metrics.csv") == without_wall_time(tmp_path / "straight" / name / "metrics.csv")


def snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda run: (run / "config.toml").write_text("trials = [unclosed"), "not valid TOML"),
        (lambda run: (run / "config.toml").write_text("trials = 6\ncolour = 'red'"), "colour"),
    ],
)
def test_a_corrupt_config_is_a_clear_error_and_touches_nothing(tmp_path, damage, message):
    with pytest.raises(Interrupt):
        run_shoot(TINY, seed=0, out_dir=tmp_path, on_trial=stop_after(3))
    run = tmp_path / TINY.run_name(0)
    damage(run)
    before = snapshot(run)
    with pytest.raises(ValueError, match=message):
        run_shoot(TINY, seed=0, out_dir=tmp_path, resume=True)
    assert snapshot(run) == before


def test_config_overrides_and_toml_round_trip(tmp_path):
    config = ShootConfig().with_overrides({"trials": 10, "agent.values.alpha": 0.5, "env.sensor_noise_std": 0.01,
                                           "agent.values.rewards.step_cost": 0.02})
    learner = config.agent_config()
    assert config.trials == 10 and learner.values.alpha == 0.5 and config.env_kwargs()["sensor_noise_std"] == 0.01
    assert learner.values.rewards.step_cost == 0.02 and learner.values.rewards.gamma == 0.995
    save_config(config, tmp_path / "c.toml")
    assert load_config(tmp_path / "c.toml").to_document() == config.to_document()
    with pytest.raises(ValueError, match="tirals"):
        ShootConfig().with_overrides({"tirals": 3})
    with pytest.raises(ValueError, match="learning_rate"):
        ShootConfig(agent={"learning_rate": 1.0})
    with pytest.raises(ValueError, match="agent.values.alpha=2"):
        ShootConfig(agent={"values": {"alpha": 2}})


def test_the_learner_and_its_changed_settings_name_the_run_and_rerun_it(tmp_path):
    config = ShootConfig(learner="iss-faithful").with_overrides({"agent.actions.mode": "primitive"})
    assert config.run_name(0).endswith("__iss-faithful+actions.mode=primitive__seed0")
    save_config(config, tmp_path / "c.toml")
    again = load_config(tmp_path / "c.toml")
    assert again.agent_config().actions.mode == "primitive" and again.run_name(0) == config.run_name(0)
    with pytest.raises(ValueError, match="action_mode"):
        ShootConfig().with_overrides({"action_mode": "primitive"})
    named = ShootConfig(learner="iss-persist-time")
    assert named.agent_name == "iss-persist-time" and named.agent_config().states.split_by == ("reward",)
    # Setting what the learner already sets changes nothing, and the name says so.
    assert ShootConfig(learner="iss-persist-time", agent={"states": {"split_by": ["reward"]}}).agent_name == "iss-persist-time"
    with pytest.raises(ValueError, match="learner='iss-x' is not one of"):
        ShootConfig(learner="iss-x")


def test_the_faithful_learner_is_section_4_as_written():
    config = ShootConfig(learner="iss-faithful").agent_config()
    assert config.actions.mode == "paper" and config.states.split_by == ("prediction", "reward")
    rewards = config.values.rewards
    assert rewards.scheme == "paper" and (rewards.goal, rewards.action, rewards.failure) == (1.0, -0.1, None)
    assert config.actions.epsilon == 0.1 and not config.values.replay_backward


def test_the_default_learner_is_the_condition_s_and_a_config_file_names_the_one_that_ran(tmp_path):
    # The simulation's default builds its grid after trial 300; the real-robot condition's 72 trials
    # take the learner that segments within them, whichever way the condition is set.
    assert ShootConfig().named_learner == DEFAULT_LEARNER == "iss-action-cuts"
    real = ShootConfig().with_overrides({"condition": "real-robot"})
    assert real.named_learner == REAL_ROBOT_LEARNER == "iss-persist-time" and real.learner is None
    assert ShootConfig(condition="real-robot", learner="iss-faithful").named_learner == "iss-faithful"
    save_config(ShootConfig(start="easy"), tmp_path / "config.toml")
    assert load_config(tmp_path / "config.toml").learner == DEFAULT_LEARNER  # the file alone reruns it


def test_each_trial_resets_with_its_start_and_ball():
    config = ShootConfig(start="wide", ball_change_trial=12)
    assert config.reset_options(11) == {"start": "wide"}
    assert config.reset_options(12) == {"start": "wide", "ball_radius": 0.16}
    assert config.task == "SoccerShoot-wide-ballx2at12"


def test_a_run_folder_names_every_setting_that_changes_the_run():
    """Settings of the environment, of the ball's change and a table turned off are in the name, so
    a default run and a changed one never meet in one folder."""
    default = ShootConfig()
    assert default.run_name(0) == f"SoccerShoot-paper__{DEFAULT_LEARNER}__seed0"
    assert ShootConfig(env={"sensor_noise_std": 0.01}).task == "SoccerShoot-paper+sensor_noise_std=0.01"
    assert ShootConfig(ball_change_trial=5, ball_change_radius_m=0.2).task == "SoccerShoot-paper-ball0.2at5"
    off = ShootConfig(learner="iss-action-cuts", agent={"actions": {"persist": None}})
    assert off.agent_name == "iss-action-cuts+actions.persist=false"
    assert ShootConfig(learner="iss-action-cuts", agent={"actions": {"persist": {"margin": 3}}}).agent_name \
        == "iss-action-cuts+actions.persist.margin=3"


def test_the_real_robot_condition_learns_from_camera_images(tmp_path):
    config = TINY.with_overrides({"condition": "real-robot", "trials": 3})
    assert config.env_id == "issrl/SoccerShootReal-v0" and config.env_kwargs()["observation_mode"] == "image"
    assert config.task_facts.dt_s == 0.03, "the learner's time step follows the 30 ms sampling"
    result = run_shoot(config, seed=0, out_dir=tmp_path)
    assert result.run_dir.name == f"SoccerShootReal-easy__{REAL_ROBOT_LEARNER}__seed0"
    assert len(result.metrics) == 3 and result.agent.n_data > 0
    assert load_config(result.run_dir / "config.toml").condition == "real-robot"
    with pytest.raises(ValueError, match="'lab'"):
        ShootConfig(condition="lab")


def test_the_real_robot_condition_windows_every_learner_s_gradients():
    # The window is the condition's, a fact of its noisy 30 ms samples, not a learner's setting.
    for learner in ("iss-persist-time", "iss-faithful"):
        assert ShootConfig(condition="real-robot", learner=learner).task_facts.gradient_window == 20
        assert ShootConfig(learner=learner).task_facts.gradient_window == 1
    assert ShootConfig(env={"control_dt_s": 0.05}).task_facts.dt_s == 0.05


@pytest.mark.slow
def test_a_seeded_real_robot_run_of_72_trials_stays_under_the_papers_bounds_and_scores(tmp_path):
    # Section 7's experiment on `easy` starts, seed 1 (the default learner scores 20 of the last 20
    # on each of seeds 0-19, README). The paper's robot had 18 states and 151 data; the issue's
    # bounds are 30 states and 500 data (seeds 0-19 kept 2-4 states and 342-451 data).
    rows = run_shoot(ShootConfig(condition="real-robot", start="easy", trials=72), seed=1, out_dir=tmp_path).metrics
    assert rows[-1]["states"] <= 30 and rows[-1]["data"] <= 500
    assert sum(row["success"] for row in rows[-20:]) >= 16  # at least 80 % of the last 20
