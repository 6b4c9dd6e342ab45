"""Memory of `issrl play --video`: resident memory against the number of episodes recorded.

Usage: python benchmarks/play_memory.py [--episodes 1 5] [--suffix .gif]

Trains a small model (`issrl shoot --trials 3 --start easy`, in a temporary folder), then records
`issrl play MODEL --episodes N --video clip.gif` in a fresh process for each N and reads that
process's peak resident memory (its own rusage, from `os.wait4`). Frames are written as they are
drawn, so the peak should not grow with N; before they were (about 1.3 GB more per episode).
Printed: per N, frames written, file size and peak memory, and each peak over the first one's.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image


def _issrl(*args: str) -> tuple[int, int]:
    """Run `issrl ARGS` in a new process: (exit status, peak resident memory in bytes)."""
    process = subprocess.Popen([sys.executable, "-m", "issrl.cli", *args], stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    return process.returncode, usage.ru_maxrss * 1024  # Linux reports kilobytes


def peak_memory(model: Path, episodes: int, out: Path) -> tuple[int, int, int]:
    """(frames, file bytes, peak resident bytes) of one recording of `episodes` episodes."""
    code, peak = _issrl("play", str(model), "--episodes", str(episodes), "--start", "easy", "--video", str(out))
    if code != 0:
        raise RuntimeError(f"issrl play exited with {code}")
    frames = Image.open(out).n_frames if out.suffix == ".gif" else 0
    return frames, out.stat().st_size, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", nargs="+", type=int, default=[1, 5])
    parser.add_argument("--suffix", choices=[".gif", ".mp4"], default=".gif")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        runs = Path(folder) / "runs"
        code, _ = _issrl("shoot", "--trials", "3", "--start", "easy", "--out", str(runs))
        if code != 0:
            raise RuntimeError(f"issrl shoot exited with {code}")
        model = next(runs.glob("SoccerShoot-easy__*__seed0")) / "model"
        first = None
        for episodes in args.episodes:
            frames, size, peak = peak_memory(model, episodes, Path(folder) / f"clip{episodes}{args.suffix}")
            first = first or peak
            print(f"{episodes} episode(s): {frames:,} frames, {size / 1e6:.1f} MB file, peak memory {peak / 1e6:.0f} MB "
                  f"({peak / first:.2f} of the first)")


if __name__ == "__main__":
    main()
