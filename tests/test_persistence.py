"""Atomic files: plain data, and readable by whoever could read any new file here."""

import os
import stat

import numpy as np
import pytest

from issrl.persistence import atomic_write_bytes, read_json, read_npz, write_json, write_npz


@pytest.mark.parametrize("mask", [0o022, 0o077])
def test_written_files_get_the_mode_of_any_new_file(tmp_path, mask):
    previous = os.umask(mask)
    try:
        atomic_write_bytes(tmp_path / "a.bin", b"x")
        write_json(tmp_path / "b.json", {"k": 1})
        write_npz(tmp_path / "c.npz", {"x": np.arange(3)})
    finally:
        os.umask(previous)
    for name in ("a.bin", "b.json", "c.npz"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~mask, name
    assert read_json(tmp_path / "b.json") == {"k": 1} and read_npz(tmp_path / "c.npz")["x"].tolist() == [0, 1, 2]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin", "b.json", "c.npz"]  # no temporary left
