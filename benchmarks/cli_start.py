"""How fast the command answers: `issrl --version` and `issrl --help` against Python doing nothing.

Usage: python benchmarks/cli_start.py [--repeats 7]

Each command runs in a fresh process (`python -m issrl.cli ...`); printed: its median wall time and
peak resident memory over the repeats, and the time over that of `python -c pass` measured in the
same run (the interpreter's own start, which no program can shorten), so the ratio holds on a
loaded machine better than either time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time


def _run(args: list[str]) -> tuple[float, int]:
    """(wall seconds, peak resident bytes) of one process."""
    started = time.perf_counter()
    process = subprocess.Popen(args, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - started
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(args)} failed")
    return elapsed, usage.ru_maxrss * 1024  # Linux reports kilobytes


def measure(args: list[str], repeats: int) -> tuple[float, float]:
    """Median wall seconds and median peak resident MB over `repeats` runs."""
    runs = [_run(args) for _ in range(repeats)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs) / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    python, _ = measure([sys.executable, "-c", "pass"], args.repeats)
    print(f"python -c pass: {python:.3f} s")
    for command in (["--version"], ["--help"]):
        wall, memory = measure([sys.executable, "-m", "issrl.cli", *command], args.repeats)
        print(f"issrl {command[0]}: {wall:.3f} s, {memory:.0f} MB peak, {wall / python:.2f} of python -c pass")


if __name__ == "__main__":
    main()
