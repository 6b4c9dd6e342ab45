"""An interrupted comparison keeps its running seeds: checkpoints that continue exactly.

In process, a real SIGINT is sent at the start of a chosen trial (from the environment's reset),
so the seed stops after that trial; in a subprocess, the command line is signalled as a user's
Ctrl-C or a `kill` would.
"""

import os
import signal
import subprocess
import sys
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest

from issrl import interrupts
from issrl.experiments import contenders
from issrl.experiments import compare
from issrl.experiments.compare import SeedResult, Stopped, checkpoint_path, result_path, run_seed, running_path
from issrl.learner import named_learner
from tests.waiting import wait_for


class _SignalAtReset(gym.Wrapper):
    """Sends this process SIGINT as trial `at` (0-based) starts."""

    def __init__(self, env: gym.Env, at: int) -> None:
        super().__init__(env)
        self.at, self.resets = at, 0

    def reset(self, **kwargs):
        if self.resets == self.at:
            os.kill(os.getpid(), signal.SIGINT)
        self.resets += 1
        return self.env.reset(**kwargs)


@dataclass(frozen=True)
class _Signalled(contenders.CompareTask):
    at: int = 0

    def make_env(self) -> gym.Env:
        return _SignalAtReset(super().make_env(), self.at)


def _same(a: SeedResult, b: SeedResult) -> None:
    assert (a.trials, a.size, a.env_steps) == (b.trials, b.size, b.env_steps)
    np.testing.assert_array_equal(a.success, b.success)
    np.testing.assert_array_equal(a.steps, b.steps)
    np.testing.assert_array_equal(a.returns, b.returns)


def _interrupted(monkeypatch, out, agent, trials, at):
    task = contenders.TASKS["soccer-easy"]
    with monkeypatch.context() as patch:
        patch.setitem(contenders.TASKS, "soccer-easy", _Signalled(**{**task.__dict__, "at": at}))
        with interrupts.deferred_interrupts():
            return run_seed("soccer-easy", agent, 0, trials, out)


# fqi: stopped between its refits (every 10 trials), so the restored forest is the one refitted on.
@pytest.mark.parametrize("agent, trials, at", [("iss", 30, 11), ("tilecoding", 20, 6), ("fqi", 25, 13),
                                                ("reactive", 6, 2)])
def test_a_seed_stopped_by_a_signal_continues_from_its_checkpoint_as_if_never_stopped(tmp_path, monkeypatch, agent,
                                                                                    trials, at):
    straight = run_seed("soccer-easy", agent, 0, trials, tmp_path / "straight")
    out = tmp_path / "stopped"
    stopped = _interrupted(monkeypatch, out, agent, trials, at)
    assert stopped == Stopped("soccer-easy", agent, 0, at + 1, checkpoint=True)
    assert checkpoint_path(out, "soccer-easy", agent, 0).is_dir() and not result_path(out, "soccer-easy", agent, 0).exists()
    resumed = run_seed("soccer-easy", agent, 0, trials, out)
    _same(resumed, straight)
    assert not checkpoint_path(out, "soccer-easy", agent, 0).exists()  # done with: removed


def test_a_learner_without_a_checkpoint_says_so_and_starts_its_seed_again(tmp_path, monkeypatch):
    straight = run_seed("soccer-easy", "grid319", 0, 8, tmp_path / "straight")
    out = tmp_path / "stopped"
    assert _interrupted(monkeypatch, out, "grid319", 8, 3) == Stopped("soccer-easy", "grid319", 0, 4, checkpoint=False)
    assert not checkpoint_path(out, "soccer-easy", "grid319", 0).exists()
    _same(run_seed("soccer-easy", "grid319", 0, 8, out), straight)


def test_a_stop_file_stops_a_seed_before_its_first_trial(tmp_path):
    stop = tmp_path / "stop"
    stop.touch()
    assert run_seed("soccer-easy", "iss", 0, 5, tmp_path / "out", stop_file=str(stop)) == Stopped(
        "soccer-easy", "iss", 0, 0, checkpoint=False)
    assert not (tmp_path / "out" / "soccer-easy" / "iss").exists()


def test_a_checkpoint_whose_files_disagree_is_refused_by_name(tmp_path, monkeypatch):
    out = tmp_path / "out"
    _interrupted(monkeypatch, out, "reactive", 6, 1)
    folder = checkpoint_path(out, "soccer-easy", "reactive", 0)
    _interrupted(monkeypatch, tmp_path / "other", "reactive", 6, 3)
    other = checkpoint_path(tmp_path / "other", "soccer-easy", "reactive", 0)
    (folder / "learner.npz").write_bytes((other / "learner.npz").read_bytes())  # as a write cut half-way would
    with pytest.raises(ValueError, match="inconsistent checkpoint"):
        run_seed("soccer-easy", "reactive", 0, 6, out)


def test_a_seed_resumed_under_other_library_versions_records_both_and_runs_on(tmp_path, monkeypatch):
    out = tmp_path / "out"
    _interrupted(monkeypatch, out, "reactive", 6, 2)
    now = compare.software_versions()
    monkeypatch.setattr(compare, "software_versions", lambda: {**now, "numpy": "0.0.1"})
    resumed = run_seed("soccer-easy", "reactive", 0, 6, out)
    assert resumed.software == {**now, "numpy": f"{now['numpy']}, then 0.0.1"}
    assert compare.read_result(result_path(out, "soccer-easy", "reactive", 0)).software == resumed.software


def test_a_checkpoint_made_with_other_settings_is_refused_by_name(tmp_path, monkeypatch):
    # The iss learner stopped after trial 4; its settings then change under the same name.
    out = tmp_path / "out"
    _interrupted(monkeypatch, out, "iss", 10, 3)
    changed = named_learner("iss", {"values": {"alpha": 0.5}})
    monkeypatch.setattr(contenders, "named_learner", lambda name: changed)
    with pytest.raises(ValueError, match=r"seed0.checkpoint was made with other settings \(learner.config.values.alpha: "
                                         r"0.25 then, 0.5 now\)"):
        run_seed("soccer-easy", "iss", 0, 10, out)


@pytest.mark.slow
def test_the_command_line_stops_its_workers_with_checkpoints_and_the_same_command_finishes(tmp_path):
    out = tmp_path / "cmp"
    command = [sys.executable, "-m", "issrl.cli", "compare", "--tasks", "soccer-easy", "--agents", "iss-faithful", "tilecoding",
               "--seeds", "0", "--trials", "300", "--jobs", "2", "--out", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Both workers are running their seed's trials (each marks it), far fewer than 300 done.
    running = [running_path(out, "soccer-easy", agent, 0) for agent in ("iss-faithful", "tilecoding")]
    wait_for(lambda: all(path.exists() for path in running), "both workers to start their trials")
    process.send_signal(signal.SIGTERM)  # to this process alone: the workers hear of it by the stop file
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"issrl: interrupted: 0 of 2 seeds finished in {out} (SIGTERM); stopped: ")
    assert err.count("(checkpoint saved)") == 2 and "run the same command to continue" in err
    assert not list(out.glob(".stop-*"))
    for agent in ("iss-faithful", "tilecoding"):
        assert checkpoint_path(out, "soccer-easy", agent, 0).is_dir()
    assert not any(path.exists() for path in running)  # a stopped worker leaves no mark behind
    again = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    said = " ".join(again.stdout.split())  # rich wraps lines at the terminal's width
    assert ("continuing interrupted seeds from their checkpoints: soccer-easy/iss-faithful/seed0.checkpoint, "
            "soccer-easy/tilecoding/seed0.checkpoint") in said
    for agent in ("iss-faithful", "tilecoding"):
        assert result_path(out, "soccer-easy", agent, 0).exists()
        assert not checkpoint_path(out, "soccer-easy", agent, 0).exists()
