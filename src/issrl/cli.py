"""The `issrl` command."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from issrl.envs.soccer import START_PRESETS
from issrl.experiments.calibration import POLICIES, calibrate
from issrl.experiments.demo import run_scripted_demo

__all__ = ["main"]


def _demo(args: argparse.Namespace, console: Console) -> int:
    for start in args.start:
        result = run_scripted_demo(args.out, start=start, seed=args.seed, animate=not args.no_animation)
        console.print(f"[bold]{start}[/]: {result.end_reason or 'time limit'} after {result.steps} steps")
        console.print(f"  wrote {result.trajectory_png}" + (f" and {result.animation}" if result.animation else ""))
    return 0


def _calibrate(args: argparse.Namespace, console: Console) -> int:
    total = len(args.start) * len(args.policy) * args.trials
    columns = (TextColumn("calibrating"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as progress:
        task = progress.add_task("trials", total=total)
        rows = calibrate(args.start, args.policy, args.trials, args.seed, on_trial=lambda: progress.advance(task))
    table = Table(title=f"Success over {args.trials} seeded trials (seeds {args.seed}..{args.seed + args.trials - 1})")
    for column in ("start", "policy", "success", "median steps"):
        table.add_column(column)
    for row in rows:
        table.add_row(row.start, row.policy, f"{100 * row.success_rate:.1f} %", f"{row.median_steps:.0f}")
    console.print(table)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="issrl", description="Incremental state space segmentation RL (IROS 1996).")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the scripted shooter and save top-down pictures and animations")
    demo.add_argument("--out", default="runs/demo", help="output folder (default: runs/demo)")
    demo.add_argument("--start", nargs="+", choices=START_PRESETS, default=["paper"], help="start preset(s)")
    demo.add_argument("--seed", type=int, default=0, help="trial seed (default: 0)")
    demo.add_argument("--no-animation", action="store_true", help="skip the GIF")
    demo.set_defaults(handler=_demo)

    cal = sub.add_parser("calibrate", help="success of the scripted and the random policy per start preset")
    cal.add_argument("--trials", type=int, default=500, help="seeded trials per preset and policy (default: 500)")
    cal.add_argument("--start", nargs="+", choices=START_PRESETS, default=list(START_PRESETS), help="start presets")
    cal.add_argument("--policy", nargs="+", choices=sorted(POLICIES), default=["scripted", "random"])
    cal.add_argument("--seed", type=int, default=0, help="first trial seed (default: 0)")
    cal.set_defaults(handler=_calibrate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `issrl` console script."""
    args = build_parser().parse_args(argv)
    if getattr(args, "trials", 1) < 1:
        print(f"issrl: error: --trials={args.trials} must be at least 1", file=sys.stderr)
        return 2
    return args.handler(args, Console())


if __name__ == "__main__":
    sys.exit(main())
