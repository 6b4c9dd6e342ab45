"""Ctrl-C and SIGTERM stop a run between trials with a checkpoint: a real signal to a real process."""

import csv
import signal
import subprocess
import sys

import pytest

from issrl.experiments.config import DEFAULT_LEARNER, ShootConfig
from issrl.experiments.runner import run_shoot


def _rows(path):
    with open(path, newline="") as handle:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(handle)]


def _interrupted_run(tmp_path, signal_number):
    out = tmp_path / "runs"
    command = [sys.executable, "-m", "issrl.cli", "shoot", "--start", "easy", "--trials", "5000", "--out", str(out),
               "--set", "checkpoint_every=1000"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    run_dir = out / f"SoccerShoot-easy__{DEFAULT_LEARNER}__seed0"
    # The run says so once its first trial is done: some trials, far fewer than the first checkpoint's 1,000.
    assert process.stdout.readline().startswith("seed 0: running trials 1-5000")
    process.send_signal(signal_number)
    _, err = process.communicate(timeout=60)
    return process.returncode, err, run_dir


@pytest.mark.slow
def test_sigint_stops_after_the_trial_in_progress_with_a_checkpoint_and_exit_130(tmp_path):
    code, err, run_dir = _interrupted_run(tmp_path, signal.SIGINT)
    assert code == 130
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"issrl: interrupted: {run_dir} stopped after trial ") and "--resume" in err
    trials = int(err.split("stopped after trial ")[1].split(" ")[0])
    assert 0 < trials < 1000
    checkpoint = run_dir / "checkpoints" / f"trial-{trials:06d}"
    saved = _rows(checkpoint / "metrics.csv")
    # The checkpoint holds exactly the trials a straight run of that length makes.
    straight = run_shoot(ShootConfig(start="easy", trials=trials), seed=0, out_dir=tmp_path / "straight")
    assert saved == _rows(straight.run_dir / "metrics.csv")


@pytest.mark.slow
def test_sigterm_stops_the_same_way(tmp_path):
    code, err, run_dir = _interrupted_run(tmp_path, signal.SIGTERM)
    assert code == 130 and "(SIGTERM)" in err
    assert (run_dir / "checkpoints" / "latest.json").exists()


def test_outside_the_main_thread_signals_are_left_alone():
    import threading

    from issrl.interrupts import deferred_interrupts, requested

    seen = []

    def body():
        with deferred_interrupts():
            seen.append(signal.getsignal(signal.SIGINT))

    worker = threading.Thread(target=body)
    worker.start()
    worker.join()
    assert seen == [signal.getsignal(signal.SIGINT)] and requested() is None
