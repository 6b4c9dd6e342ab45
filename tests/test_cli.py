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


def test_agreement_prints_the_error_of_each_feature(capsys):
    assert main(["agreement", "--placements", "20"]) == 0
    out = capsys.readouterr().out
    for feature in ("ball x", "ball size", "goal x", "goal size", "orientation"):
        assert feature in out
    assert "seen alike" in out


def test_bad_trials_are_refused_with_the_value(capsys):
    assert main(["calibrate", "--trials", "0"]) == 2
    assert "--trials=0" in capsys.readouterr().err


def test_console_script_help_runs():
    done = subprocess.run([sys.executable, "-m", "issrl.cli", "demo", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "--start" in done.stdout


def test_diagnose_prints_one_row_per_state_space(capsys):
    argv = ["diagnose", "--seeds", "0", "--trials", "4", "--freeze-after", "2", "--window", "2", "--jobs", "1",
            "--greedy-trials", "1"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    for swap in ("learned", "grid319", "frozen", "policy", "reactive"):
        assert swap in out
    with pytest.raises(SystemExit) as exit_info:
        main(["diagnose", "--seeds", "-1", "--trials", "2"])
    assert exit_info.value.code == 2


def test_diagnose_runs_the_chosen_swaps_with_the_learners_settings(capsys):
    argv = ["diagnose", "--seeds", "0", "--trials", "3", "--window", "2", "--jobs", "1", "--greedy-trials", "1",
            "--start", "paper", "--learner", "iss", "--swaps", "reactive", "--set", "agent.alpha=0.1"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "reactive" in out and "grid319" not in out and "paper starts, iss alpha=0.1" in out
    for bad, message in ((["--set", "env.sensor_noise_std=0.1"], "only the learner's settings"),
                         (["--set", "agent.alpha=7"], "alpha")):
        assert main(["diagnose", "--seeds", "0", "--trials", "1", "--jobs", "1", "--swaps", "reactive", *bad]) == 2
        assert message in capsys.readouterr().err


def test_diagnose_reports_the_cuts_each_runs_returns_support(capsys):
    run = ["diagnose", "--seeds", "0", "--trials", "4", "--window", "2", "--jobs", "1", "--greedy-trials", "1",
           "--start", "paper", "--swaps", "positions"]
    assert main([*run, "--learner", "iss-persist-time", "--cut-support", "fit", "--cut-cells", "3"]) == 0
    out = capsys.readouterr().out
    assert "returns support (fit, up to 3 cells)" in out and "positions seed 0:" in out
    assert main([*run, "--learner", "iss-persist-time", "--cut-support", "fit", "--cut-cells", "0"]) == 2
    assert "--cut-cells=0" in capsys.readouterr().err
    assert main([*run, "--learner", "iss", "--cut-support", "gain"]) == 2
    assert "discount='per_step'" in capsys.readouterr().err


def test_a_negative_seed_is_refused_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "runs"
    with pytest.raises(SystemExit) as exit_info:
        main(["shoot", "--trials", "2", "--seeds", "0", "-1", "--out", str(out)])
    assert exit_info.value.code == 2
    assert "--seeds: -1 is not a non-negative integer" in capsys.readouterr().err
    assert not out.exists()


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

    from issrl.cli import _TimeLeft

    progress = Progress()
    bar = progress.add_task("seed 0", total=100, left=None)
    assert _TimeLeft().render(progress.tasks[0]).plain == "estimating"
    progress.update(bar, left=79.4)
    assert _TimeLeft().render(progress.tasks[0]).plain == "~0:01:19 left"
