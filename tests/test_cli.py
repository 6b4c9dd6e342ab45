"""The `issrl` command, through its real entry point, with tiny budgets."""

import subprocess
import sys

import pytest
from PIL import Image

from issrl.cli import main


def test_demo_writes_the_trajectory_picture_and_animation(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--start", "easy", "--seed", "1"]) == 0
    with Image.open(tmp_path / "scripted_easy_seed1.png") as png:
        assert png.format == "PNG" and png.width > 400
    with Image.open(tmp_path / "scripted_easy_seed1.gif") as gif:
        assert gif.n_frames > 10


def test_calibrate_prints_a_row_per_preset_and_the_reactive_ceiling(capsys):
    argv = ["calibrate", "--trials", "2", "--start", "easy", "paper", "--policy", "scripted", "forward", "reactive"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "| easy " in out.replace("│", "|") and "| paper " in out.replace("│", "|")
    assert "ceiling" in out and "(reactive)" in out and "reactive ceiling" in " ".join(out.split())


def test_calibrate_measures_a_start_range_of_its_own(capsys):
    argv = ["calibrate", "--trials", "2", "--policy", "forward", "--off-line", "10", "40", "--heading", "20"]
    assert main(argv) == 0
    assert "range: 10-40 deg off the line, 0.35-1 m, heading +-20 deg" in capsys.readouterr().out
    assert main(["calibrate", "--trials", "2", "--policy", "forward", "--off-line", "40", "10"]) == 2
    assert "off_line_deg=(40.0, 10.0)" in capsys.readouterr().err
    assert main(["calibrate", "--trials", "2", "--policy", "clone", "--clone-trials", "0"]) == 2
    assert "--clone-trials=0" in capsys.readouterr().err


def test_bad_trials_are_refused_with_the_value(capsys):
    assert main(["calibrate", "--trials", "0"]) == 2
    assert "--trials=0" in capsys.readouterr().err


def test_console_script_help_runs():
    done = subprocess.run([sys.executable, "-m", "issrl.cli", "demo", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "--start" in done.stdout


def test_a_negative_seed_is_refused_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "runs"
    with pytest.raises(SystemExit) as exit_info:
        main(["shoot", "--trials", "2", "--seeds", "0", "-1", "--out", str(out)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--seeds: -1 is not a non-negative integer" in err and err.count("\n") == 1  # no usage block
    assert not out.exists()


@pytest.mark.parametrize("argv", [["shoot", "--learner", "nope"], ["compare", "--agents", "nope"], ["nope"], []])
def test_a_bad_choice_or_a_missing_command_is_one_line_naming_it(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and err.count("\n") == 1 and err.startswith("issrl")
    assert ("nope" in err) or ("required" in err)


def test_a_bad_env_setting_is_one_line_and_leaves_no_folder(tmp_path, capsys):
    out = tmp_path / "runs"
    assert main(["shoot", "--trials", "2", "--set", "env.nonexistent=1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("issrl: error: unknown environment setting(s) ['env.nonexistent']") and err.count("\n") == 1
    assert not out.exists()


def test_version_is_printed(capsys):
    import issrl

    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0 and capsys.readouterr().out.strip() == f"issrl {issrl.__version__}"


def test_the_time_left_follows_the_recent_pace_from_the_fifth_trial():
    from issrl.experiments.pace import Pace

    pace = Pace()
    for _ in range(4):
        pace.update(1.0)
    assert pace.time_left(10) is None  # four trials: too few to say
    pace.update(1.0)
    assert pace.time_left(10) == 10.0
    pace.update(4.0)  # span max(5, 6 // 5) = 5 trials: weight 2 / 6 on the new trial
    assert abs(pace.time_left(10) - 10 * (1.0 + 3.0 / 3)) < 1e-12


def test_the_progress_bar_says_estimating_until_it_knows_the_pace():
    from rich.progress import Progress

    from issrl.cli.progress import TimeLeft

    progress = Progress()
    bar = progress.add_task("seed 0", total=100, left=None)
    assert TimeLeft().render(progress.tasks[0]).plain == "estimating"
    progress.update(bar, left=79.4)
    assert TimeLeft().render(progress.tasks[0]).plain == "~0:01:19 left"


def test_compare_refuses_no_jobs_in_one_line_and_makes_no_folder(tmp_path, capsys):
    out = tmp_path / "cmp"
    with pytest.raises(SystemExit) as stop:
        main(["compare", "--jobs", "0", "--tasks", "CartPole-v1", "--out", str(out)])
    assert stop.value.code == 2 and not out.exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--jobs" in err[0] and "-1 for every core" in err[0]
