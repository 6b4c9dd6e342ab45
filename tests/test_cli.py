"""The `issrl` command, through its real entry point, with tiny budgets."""

import subprocess
import sys

from PIL import Image

from issrl.cli import main


def test_demo_writes_the_trajectory_picture_and_animation(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--start", "easy", "--seed", "1"]) == 0
    with Image.open(tmp_path / "scripted_easy_seed1.png") as png:
        assert png.format == "PNG" and png.width > 400
    with Image.open(tmp_path / "scripted_easy_seed1.gif") as gif:
        assert gif.n_frames > 10


def test_calibrate_prints_a_row_per_preset_and_policy(capsys):
    assert main(["calibrate", "--trials", "2", "--start", "easy", "paper"]) == 0
    out = capsys.readouterr().out
    assert out.count("scripted") == 2 and out.count("random") == 2 and out.count("forward") == 2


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
