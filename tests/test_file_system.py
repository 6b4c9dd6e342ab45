"""A file system that refuses is one line and leaves nothing behind: a file where a folder should be,
a path that cannot be made, a folder the command may not write, a disk that fills up mid-run or
mid-video; a damaged checkpoint is passed over for the one before it, or named for removal.

Refusals the machine's user cannot stage (a folder root may not write, a full disk) are made by a
writer that fails as the operating system does (`OSError` with the errno and the path)."""

from __future__ import annotations

import builtins
import csv
import errno
import os

import pytest

from issrl.cli import main
from issrl.experiments.config import ShootConfig
from issrl.experiments.runner import run_shoot

SHOOT = ["shoot", "--start", "easy", "--trials", "4"]


def _left_behind(folder) -> list[str]:
    """Temporary and partial files anywhere below `folder`."""
    return sorted(str(p) for p in folder.rglob("*") if p.name.endswith((".tmp", ".partial.gif", ".partial.mp4")))


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_a_file_where_the_folder_should_be_is_one_line(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main([*SHOOT, "--out", str(afile)]) == 1
    err = _one_line(capsys)
    assert str(afile) in err and "Not a directory" in err and "not a folder" in err
    assert main(["compare", "--tasks", "soccer-easy", "--agents", "reactive", "--seeds", "0", "--trials", "1",
                 "--jobs", "1", "--out", str(afile)]) == 1
    assert str(afile) in _one_line(capsys)


def test_a_path_that_cannot_be_made_is_one_line(capsys):
    assert main([*SHOOT, "--out", "/proc/issrl-forbidden/runs"]) == 1
    err = _one_line(capsys)
    assert "/proc/issrl-forbidden" in err and "choose another path" in err


def test_a_folder_the_command_may_not_write_is_one_line_and_no_run_folder_is_left(tmp_path, capsys, monkeypatch):
    opened = os.open

    def refuse(path, *args, **kwargs):
        if str(path).startswith(str(tmp_path)) and str(path).endswith(".tmp"):
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return opened(path, *args, **kwargs)

    monkeypatch.setattr("issrl.persistence.os.open", refuse)
    assert main([*SHOOT, "--out", str(tmp_path / "runs")]) == 1
    err = _one_line(capsys)
    assert "Permission denied" in err and "choose a folder you may write to" in err
    assert not list((tmp_path / "runs").glob("SoccerShoot-*")) and not _left_behind(tmp_path)


def test_a_disk_that_fills_mid_run_is_one_line_and_the_run_resumes_from_its_last_checkpoint(tmp_path, capsys,
                                                                                         monkeypatch):
    out = tmp_path / "runs"
    writes = []
    opened = os.open

    def fill_up(path, *args, **kwargs):
        # The config, then trial 1's checkpoint (the agent's two files, its metrics, the pointer) go
        # in; the disk is full at trial 2's checkpoint.
        if "checkpoints/trial-000002" in str(path) and str(path).endswith(".tmp"):
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        writes.append(str(path))
        return opened(path, *args, **kwargs)

    monkeypatch.setattr("issrl.persistence.os.open", fill_up)
    assert main([*SHOOT, "--set", "checkpoint_every=1", "--out", str(out)]) == 1
    err = _one_line(capsys)
    assert "No space left on device" in err and "the disk is full" in err
    run_dir = next(out.glob("SoccerShoot-*"))
    assert [p.name for p in (run_dir / "checkpoints").iterdir() if p.is_dir()] == ["trial-000001"]
    assert not _left_behind(tmp_path)
    monkeypatch.setattr("issrl.persistence.os.open", opened)
    assert main([*SHOOT, "--set", "checkpoint_every=1", "--out", str(out), "--resume"]) == 0
    assert "resuming" in capsys.readouterr().out
    straight = run_shoot(ShootConfig(start="easy", trials=4, checkpoint_every=1), 0, tmp_path / "straight")
    assert _rows(run_dir / "metrics.csv") == _rows(straight.run_dir / "metrics.csv")


def _rows(path):
    with open(path, newline="") as handle:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(handle)]


@pytest.fixture()
def model(tmp_path):
    """A run of two `easy` trials, its folder."""
    return run_shoot(ShootConfig(start="easy", trials=2, snapshot_trials=()), 0, tmp_path / "runs").run_dir


def test_a_disk_that_fills_mid_video_is_one_line_and_leaves_no_file(model, tmp_path, capsys, monkeypatch):
    video = tmp_path / "videos" / "play.gif"

    class Filling:
        """A file that takes 20,000 bytes and then refuses, as a full disk does."""

        def __init__(self, handle):
            self.handle, self.written = handle, 0

        def write(self, data):
            self.written += len(data)
            if self.written > 20_000:
                raise OSError(errno.ENOSPC, "No space left on device", str(video))
            return self.handle.write(data)

        def close(self):
            self.handle.close()

    real_open = builtins.open
    monkeypatch.setattr("issrl.envs.rendering.open", lambda *args, **kwargs: Filling(real_open(*args, **kwargs)),
                        raising=False)
    assert main(["play", str(model), "--episodes", "1", "--video", str(video)]) == 1
    assert "No space left on device" in _one_line(capsys)
    assert list(video.parent.iterdir()) == []


def test_a_video_that_cannot_be_opened_is_named_as_asked_not_by_its_partial_file(model, capsys):
    assert main(["play", str(model), "--episodes", "1", "--video", "/proc/issrl-play.gif"]) == 1
    err = _one_line(capsys)
    assert "/proc/issrl-play.gif:" in err and "partial" not in err


def test_play_plays_the_run_s_starts_and_says_so(model, capsys):
    assert main(["play", str(model), "--episodes", "1", "--video", str(model.parent / "p.gif")]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "on `easy` starts in the simulation condition (from" in out and "config.toml" in out
    bare = model.parent / "bare"
    (model / "model").rename(bare)
    assert main(["play", str(bare), "--episodes", "1", "--video", str(model.parent / "q.gif")]) == 0
    assert "no config.toml beside the model: assumed" in " ".join(capsys.readouterr().out.split())


def test_play_without_a_display_says_to_write_a_video(model, capsys, monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    assert main(["play", str(model)]) == 2
    assert "--video" in _one_line(capsys)


def _interrupted_run(tmp_path):
    """A run of 6 `easy` trials stopped after 5, its checkpoints after trials 2 and 4."""

    class Stop(Exception):
        pass

    def stop_after_5(row):
        if row["trial"] == 4:
            raise Stop

    config = ShootConfig(start="easy", trials=6, checkpoint_every=2, snapshot_trials=())
    with pytest.raises(Stop):
        run_shoot(config, 0, tmp_path / "runs", on_trial=stop_after_5)
    return config, tmp_path / "runs" / config.run_name(0)


def test_a_damaged_checkpoint_is_passed_over_for_the_one_before(tmp_path):
    config, run_dir = _interrupted_run(tmp_path)
    metrics = run_dir / "checkpoints" / "trial-000004" / "metrics.csv"
    metrics.write_text(metrics.read_text()[:-30])  # cut off mid-row
    said = []
    resumed = run_shoot(config, 0, tmp_path / "runs", resume=True, on_start=lambda *args: said.append(args))
    assert said[0][1] == 2 and "passed over a damaged checkpoint" in said[0][2] and "trial-000004" in said[0][2]
    straight = run_shoot(config, 0, tmp_path / "straight")
    assert _rows(resumed.run_dir / "metrics.csv") == _rows(straight.run_dir / "metrics.csv")


def test_a_run_with_no_whole_checkpoint_names_the_folder_to_remove(tmp_path, capsys):
    config, run_dir = _interrupted_run(tmp_path)
    for folder in (run_dir / "checkpoints").glob("trial-*"):
        (folder / "agent.npz").write_bytes(b"zip?")
    argv = ["shoot", "--start", "easy", "--trials", "6", "--set", "checkpoint_every=2", "--set", "snapshot_trials=[]",
            "--out", str(tmp_path / "runs"), "--resume"]
    assert main(argv) == 2
    err = _one_line(capsys)
    assert f"remove {run_dir}" in err and "no whole checkpoint" in err
