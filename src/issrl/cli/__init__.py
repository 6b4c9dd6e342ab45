"""The `issrl` command: the subcommands' names and summaries, and the one place errors become lines.

Only what `issrl --help` and `issrl --version` need is imported here (argparse and the version):
the subcommand that runs builds its own arguments and imports its libraries
(`issrl.cli.commands`), so the command answers at once and a Ctrl-C at any moment, imports
included, is one line and exit status 130. Every failure a user can cause or meet (a bad setting,
a missing or corrupt file, a folder that cannot be written, a full disk) is one line naming it.
"""

from __future__ import annotations

import argparse
import errno
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from typing import Any

from issrl import __version__

__all__ = ["COMMANDS", "build_parser", "main"]

COMMANDS = {
    "demo": "run the scripted shooter and save top-down pictures and animations",
    "calibrate": "success per start preset of the scripted shooter and of the feature-only policies (the reactive ceiling)",
    "shoot": "the paper's shooting simulation (section 6): learn, save runs, plot Fig. 4",
    "figure": "make the paper's figures from runs on disk (running what is missing)",
    "reproduce": "all of the paper's figures: 4, 5, 6, 8, 9 and 10",
    "compare": "the learner against the baselines on the same seeds: table and figure",
    "play": "run a saved learner in the task, in a window or to a video",
}
"""Each subcommand's one-line summary: its entry in `issrl --help` and its own help's description."""

_STOPS_SAFELY = ("shoot", "figure", "reproduce", "compare")
"""The commands that run trials: they stop between two trials, with a checkpoint (`issrl.interrupts`)."""

_ADVICE = {
    errno.EACCES: "choose a folder you may write to",
    errno.EPERM: "choose a folder you may write to",
    errno.EROFS: "the file system is read-only: choose another folder",
    errno.ENOSPC: "the disk is full: free some space or choose a folder on another disk",
    errno.EDQUOT: "the disk quota is used up: free some space or choose another folder",
    errno.ENOTDIR: "a part of that path is a file, not a folder: choose another path",
    errno.EISDIR: "that is a folder, not a file: name a file",
    errno.EEXIST: "a file is where a folder should be: choose another path",
    errno.ENOENT: "a folder on that path does not exist and cannot be made: choose another path",
}


class _OneLineParser(argparse.ArgumentParser):
    """A parser whose errors are one line naming the bad argument and where the help is, not the
    usage block (argparse's own habit)."""

    def error(self, message: str) -> Any:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The `issrl` parser; `command`'s own arguments are added (importing what they name)."""
    parser = _OneLineParser(prog="issrl", description="Incremental state space segmentation RL (IROS 1996).")
    parser.add_argument("--version", action="version", version=f"issrl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, summary in COMMANDS.items():
        subparser = sub.add_parser(name, help=summary, description=summary)
        if name == command:
            from issrl.cli.commands import add_arguments

            add_arguments(name, subparser)
    return parser


def file_system_error(exc: OSError) -> str:
    """One line for a failure of the file system: the path, what went wrong, what to do.

    >>> file_system_error(PermissionError(errno.EACCES, "Permission denied", "/srv/runs"))
    '/srv/runs: Permission denied (choose a folder you may write to)'
    """
    path = exc.filename if exc.filename is not None else "a file"
    advice = _ADVICE.get(exc.errno or 0, "check the path and try again")
    return f"{path}: {exc.strerror or exc} ({advice})"


def _leave_at_once(signal_number: int, frame: Any) -> None:
    """SIGINT while the command starts (its arguments, its libraries' imports): nothing has begun,
    so the process leaves at once with one line. A KeyboardInterrupt raised there could land in a
    callback of the import machinery, where Python prints it, ignores it and goes on."""
    os.write(sys.stderr.fileno(), b"issrl: interrupted\n")
    os._exit(128 + signal.SIGINT)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `issrl` console script."""
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except KeyboardInterrupt:  # before the command's own handling is in place
        print("issrl: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT


def _main(argv: list[str]) -> int:
    installed = (threading.current_thread() is threading.main_thread()
                 and signal.getsignal(signal.SIGINT) not in (signal.SIG_IGN, None))
    previous = signal.signal(signal.SIGINT, _leave_at_once) if installed else None
    command = next((a for a in argv if not a.startswith("-")), None)

    def started() -> None:
        """The command's libraries are in: Ctrl-C acts as the command means it to from here on."""
        if installed:
            signal.signal(signal.SIGINT, previous)

    try:
        args = build_parser(command if command in COMMANDS else None).parse_args(argv)
        return _run(args, started)
    except KeyboardInterrupt:
        kept = ""
        if command == "compare":
            kept = "; finished seeds are kept, the same command runs the rest"
        print(f"issrl: interrupted{kept}", file=sys.stderr)
        return 128 + signal.SIGINT
    finally:
        started()


def _run(args: Any, started: Callable[[], None]) -> int:
    from rich.console import Console

    from issrl.interrupts import ComparisonInterrupted, Interrupted, deferred_interrupts

    started()

    trials = getattr(args, "trials", None)
    if trials is not None and trials < 1:
        print(f"issrl: error: --trials={trials} must be at least 1", file=sys.stderr)
        return 2
    try:
        if args.command in _STOPS_SAFELY:
            with deferred_interrupts():
                return int(args.handler(args, Console()))
        return int(args.handler(args, Console()))
    except (ValueError, ImportError) as exc:
        print(f"issrl: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno is None:  # ours (a missing input file, an unfinished run): the message names it
            print(f"issrl: error: {exc}", file=sys.stderr)
            return 2
        print(f"issrl: error: {file_system_error(exc)}", file=sys.stderr)
        return 1
    except Interrupted as stop:
        again = "the same command with --resume" if args.command == "shoot" else "the same command"
        print(f"issrl: interrupted: {stop}; run {again} to continue after trial {stop.trials}", file=sys.stderr)
        return 130
    except ComparisonInterrupted as stop:
        print(f"issrl: interrupted: {stop}; run the same command to continue", file=sys.stderr)
        return 130
