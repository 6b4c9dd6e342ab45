"""The paper's figures through their real entry points, with tiny budgets."""

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from issrl.cli import main
from issrl.experiments.config import DEFAULT_LEARNER, REAL_ROBOT_LEARNER, ShootConfig
from issrl.experiments.curves import bootstrap_band
from issrl.experiments.figures import figure_4, figure_5, figure_6, figure_8, figure_9, figure_10

TINY = ShootConfig(start="easy", trials=4, checkpoint_every=2, snapshot_trials=(3,))


def png_size(path):
    with Image.open(path) as image:
        assert image.format == "PNG"
        return image.size


def test_bootstrap_band_brackets_the_mean():
    curves = np.random.default_rng(0).normal(size=(8, 30))
    low, high = bootstrap_band(curves)
    mean = curves.mean(axis=0)
    assert np.all(low <= mean) and np.all(mean <= high) and np.all(high - low > 0)


def test_figures_4_5_6_and_10_from_tiny_runs(tmp_path):
    runs, out = tmp_path / "runs", tmp_path / "figures"
    four = figure_4(out, seeds=[0, 1], config=TINY, runs_dir=runs)
    assert four["success_last20"].shape == (4,) and png_size(four["png"])[0] > 500
    six = figure_6(out, seeds=[0], config=TINY, runs_dir=runs)
    assert six["change_trial"] == 3 and (runs / f"SoccerShoot-easy-ballx2at3__{DEFAULT_LEARNER}__seed0").is_dir()
    five = figure_5(out, seed=0, config=TINY, runs_dir=runs, trial=3, resolution=20)
    assert five["trial"] == 3 and png_size(five["png"])[0] > 400
    ten = figure_10(out, seed=0, config=TINY, runs_dir=runs, candidates=2)
    assert png_size(ten["png"])[0] > 400 and ten["gif"].exists()
    # The plane of a grid from the returns, which stores no data, is drawn without them.
    grid = replace(TINY, agent={"states": {"after": 2}})
    grid_five = figure_5(out, seed=0, config=grid, runs_dir=runs, trial=3, resolution=20)
    assert grid_five["trial"] == 3 and png_size(grid_five["png"])[0] > 400


def test_figure_8_shows_the_input_and_the_detected_image(tmp_path):
    eight = figure_8(tmp_path, start_seed=0)
    assert png_size(eight["png"])[0] > 600 and eight["ball"].visible and eight["goal"].visible


def test_figure_9_runs_the_learner_in_the_real_robot_condition(tmp_path):
    nine = figure_9(tmp_path / "figures", seeds=[0, 1], config=TINY, runs_dir=tmp_path / "runs")
    assert nine["trials"] == 4 and png_size(nine["png"])[0] > 400
    assert (tmp_path / "runs" / f"SoccerShootReal-easy__{REAL_ROBOT_LEARNER}__seed1" / "metrics.csv").exists()
    assert [row["seed"] for row in nine["per_seed"]] == [0, 1]
    assert all(row["states"] >= 1 and row["data"] > 0 and row["simulated_minutes"] > 0 for row in nine["per_seed"])


def test_shoot_figure_reproduce_and_play_commands(tmp_path, capsys):
    runs = str(tmp_path / "runs")
    common = ["--trials", "3", "--start", "easy", "--set", "checkpoint_every=1"]
    assert main(["shoot", "--seeds", "0", "--out", runs, *common]) == 0
    assert (tmp_path / "runs" / f"fig4-SoccerShoot-easy__{DEFAULT_LEARNER}.png").exists()  # one plot per task and learner
    assert "seed 0: running trials 1-3" in capsys.readouterr().out  # said in plain text, for pipes
    assert main(["figure", "4", "--seeds", "0", "--runs", runs, "--out", str(tmp_path / "f"), *common]) == 0
    assert "running trials" not in capsys.readouterr().out  # the run was on disk: nothing ran
    assert main(["reproduce", "--seeds", "0", "--runs", runs, "--out", str(tmp_path / "all"), *common]) == 0
    for name in ("fig4.png", "fig5.png", "fig6.png", "fig8.png", "fig9.png", "fig10.png", "fig10.gif"):
        assert (tmp_path / "all" / name).exists(), name
    model = tmp_path / "runs" / f"SoccerShoot-easy__{DEFAULT_LEARNER}__seed0" / "model"
    video = tmp_path / "play.gif"
    assert main(["play", str(model), "--episodes", "1", "--video", str(video)]) == 0
    assert video.exists()
    assert "goal(s) in 1 episode(s)" in capsys.readouterr().out
    # The run folder itself finds its model; bad requests are refused before anything plays.
    assert main(["play", str(model.parent), "--episodes", "1", "--video", str(tmp_path / "run.gif")]) == 0
    assert (tmp_path / "run.gif").exists()
    for argv, message in (
        (["play", str(model), "--episodes", "0"], "--episodes=0 must be at least 1"),
        (["play", str(model), "--video", str(tmp_path / "x.txt")], "use a .gif or .mp4 file"),
        (["play", str(tmp_path)], "holds no saved model"),
    ):
        assert main(argv) == 2
        assert message in capsys.readouterr().err


def test_shoot_runs_the_real_robot_condition_from_its_flag(tmp_path):
    runs = tmp_path / "runs"
    command = ["shoot", "--seeds", "0", "--trials", "2", "--start", "easy", "--condition", "real-robot", "--out", str(runs)]
    assert main(command) == 0
    assert (runs / f"SoccerShootReal-easy__{REAL_ROBOT_LEARNER}__seed0" / "metrics.csv").exists()


def test_a_bad_setting_is_reported_by_the_command(tmp_path, capsys):
    assert main(["shoot", "--trials", "2", "--out", str(tmp_path), "--set", "agent.values.alpha=7"]) == 2
    assert "agent.values.alpha=7" in capsys.readouterr().err


@pytest.mark.slow
def test_training_lifts_success_well_above_the_untrained_learner(tmp_path):
    # The untrained learner is the same learner with alpha = 0: its Q never moves from 0, so it
    # picks its actions at random.
    trained = ShootConfig(start="easy", trials=300, checkpoint_every=300, snapshot_trials=())
    untrained = trained.with_overrides({"trials": 100, "agent.values.alpha": 0.0})
    learned = figure_4(tmp_path / "a", seeds=[0], config=trained, runs_dir=tmp_path / "a")["success_last20"]
    random = figure_4(tmp_path / "b", seeds=[0], config=untrained, runs_dir=tmp_path / "b")["success_last20"]
    untrained_rate = random[19::20].sum() / 100
    trained_rate = learned[219::20].sum() / 100  # trials 200-299
    assert trained_rate >= max(2 * untrained_rate, untrained_rate + 0.25)


def test_fig_10s_camera_views_leave_the_trial_as_it_was_and_are_drawn_numbered(tmp_path):
    import gymnasium as gym

    import issrl
    from issrl.envs.rendering import plot_trajectory
    from issrl.experiments.episodes import record_episode
    from issrl.presets import REAL_ROBOT_ENV_KWARGS

    env = gym.make(issrl.SOCCER_REAL_ENV_ID, start="easy")
    plain = record_episode(env, lambda obs: 0, seed=3)
    seen = record_episode(env, lambda obs: 0, seed=3, record_camera=True)
    assert plain.robot == seen.robot and plain.ball == seen.ball  # the stray pixels' draws are not taken
    assert len(seen.camera) == len(seen.robot) and seen.camera[0].shape[2] == 3
    assert REAL_ROBOT_ENV_KWARGS["stray_pixels"] > 0
    moments = [0, seen.steps // 2, seen.steps]
    bare = plot_trajectory(env.unwrapped, seen.robot, seen.ball, tmp_path / "bare.png", moments=moments)
    views = plot_trajectory(env.unwrapped, seen.robot, seen.ball, tmp_path / "views.png", moments=moments,
                            camera_views=[seen.camera[i] for i in moments])
    assert png_size(views)[1] > png_size(bare)[1] + 100  # a row of views below the field
    with pytest.raises(ValueError, match="2 camera views for 3 moments"):
        plot_trajectory(env.unwrapped, seen.robot, seen.ball, tmp_path / "x.png", moments=moments,
                        camera_views=seen.camera[:2])
