"""The subcommands of `issrl`: each one's arguments and the handler that prints what an
experiment function returns (`issrl.cli` parses and turns errors into lines).

Over 400 lines: seven subcommands, each its arguments and a short handler; the experiments
themselves live in `issrl.experiments` and the progress bars in `issrl.cli.progress`.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from issrl.cli.progress import TimeLeft, TrialProgress
from issrl.envs.starts import MANOEUVRE_STARTS, START_PRESETS, ManoeuvreStart
from issrl.experiments.calibration import CLONE_TRIALS, POLICIES, calibrate, reactive_ceiling
from issrl.experiments.config import DEFAULT_LEARNER, REAL_ROBOT_LEARNER, ShootConfig, load_config, parse_settings
from issrl.experiments.demo import run_scripted_demo
from issrl.learner import LEARNERS
from issrl.presets import CONDITIONS

__all__ = ["add_arguments"]


def _demo(args: argparse.Namespace, console: Console) -> int:
    for start in args.start:
        result = run_scripted_demo(args.out, start=start, seed=args.seed, animate=not args.no_animation)
        console.print(f"[bold]{start}[/]: {result.end_reason or 'time limit'} after {result.steps} steps")
        console.print(f"  wrote {result.trajectory_png}" + (f" and {result.animation}" if result.animation else ""))
    return 0


def _calibrate(args: argparse.Namespace, console: Console) -> int:
    if args.clone_trials < 1:
        raise ValueError(f"--clone-trials={args.clone_trials} must be at least 1")
    starts: list[str | ManoeuvreStart] = list(args.start)
    if args.off_line is not None or args.distance is not None or args.heading is not None:
        default = MANOEUVRE_STARTS["paper"]
        starts = [ManoeuvreStart(
            off_line_deg=tuple(args.off_line or default.off_line_deg),
            robot_distance_m=tuple(args.distance or default.robot_distance_m),
            heading_deg=default.heading_deg if args.heading is None else args.heading,
        )]
    total = len(starts) * len(args.policy) * args.trials
    columns = (TextColumn("calibrating"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as progress:
        task = progress.add_task("trials", total=total)
        rows = calibrate(starts, args.policy, args.trials, args.seed, on_trial=lambda: progress.advance(task),
                         clone_trials=args.clone_trials)
    ceiling = reactive_ceiling(rows)
    table = Table(
        title=f"Success over {args.trials} seeded trials (seeds {args.seed}..{args.seed + args.trials - 1})",
        caption="ceiling: the best policy that sees only the five features (the reactive ceiling, a lower bound)"
        if ceiling else None,
    )
    table.add_column("start")
    for policy in args.policy:
        table.add_column(f"{policy} ({args.clone_trials} expert trials)" if policy == "clone" else policy)
    if ceiling:
        table.add_column("ceiling")
    if "scripted" in args.policy:
        table.add_column("scripted steps (median)")
    for start in map(str, starts):
        by_policy = {row.policy: row for row in rows if row.start == start}
        cells = [start if start in START_PRESETS else "range"] + [f"{100 * by_policy[p].success_rate:.1f} %" for p in args.policy]
        if ceiling:
            best = ceiling[start]
            cells.append(f"{100 * best.success_rate:.1f} % ({best.policy})")
        if "scripted" in args.policy:
            cells.append(f"{by_policy['scripted'].median_steps:.0f}")
        table.add_row(*cells)
    console.print(table)
    for start in starts:
        if isinstance(start, ManoeuvreStart):
            console.print(f"range: {start}")
    return 0


def _jobs(text: str) -> int:
    """An argparse type: a number of parallel runs, positive or -1 (every core)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value == 0 or value < -1:
        raise argparse.ArgumentTypeError(f"{value} runs nothing: give a positive count, or -1 for every core")
    return value


def _seed(text: str) -> int:
    """An argparse type: a seed is a non-negative integer (checked before any run starts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} is not a non-negative integer")
    return value


def _shoot_config(args: argparse.Namespace) -> ShootConfig:
    config = load_config(args.config) if args.config else ShootConfig()
    overrides = parse_settings(args.set)
    for name in ("start", "trials", "condition"):
        if getattr(args, name, None) is not None:
            overrides[name] = getattr(args, name)
    if getattr(args, "learner", None) is not None:
        overrides["learner"] = args.learner
    return config.with_overrides(overrides)


def _shoot(args: argparse.Namespace, console: Console) -> int:
    from issrl.experiments.figures import figure_4
    from issrl.experiments.runner import run_shoot

    config = _shoot_config(args)
    with TrialProgress(console) as progress:
        on_trial = progress.callback(config.trials)
        for seed in args.seeds:
            run_shoot(config, seed, args.out, resume=args.resume, on_trial=lambda row, s=seed: on_trial(s, row),
                      on_start=lambda run_dir, done, note: _said_starting(console, run_dir, done, note))
        # One plot per task and learner, so that a run of other settings leaves this one's in place.
        result = figure_4(args.out, args.seeds, config, runs_dir=args.out, file_name=f"fig4-{config.task}__{config.agent_name}.png")
    _summarise(config, args.seeds, Path(args.out), console)
    console.print(f"wrote {result['png']} and the run folders under {args.out}/")
    return 0


def _said_starting(console: Console, run_dir: Path, done: int, note: str, reuse_too: bool = True) -> None:
    """The line a run found on disk starts with, finished (with `reuse_too`) or resumed (a new
    one needs none)."""
    from issrl.experiments.runner import REUSED

    if note == REUSED:
        if reuse_too:
            console.print(f"{run_dir} ({done} trials) is {note}")
    elif done:
        console.print(f"resuming {run_dir} after trial {done}" + (f"; {note}" if note else ""))


def _summarise(config: ShootConfig, seeds: Sequence[int], runs_dir: Path, console: Console) -> None:
    from issrl.experiments.curves import success_last
    from issrl.experiments.runner import read_metrics

    from issrl.experiments.contenders import TASKS
    from issrl.presets import END_WINDOW

    window = min(END_WINDOW[config.condition], config.trials)
    caption = "data: what the state space stores (a grid from the returns stores none)"
    task = f"soccer-{'real-' if config.condition == 'real-robot' else ''}{config.start}"
    if len(seeds) == 1 and task in TASKS:
        caption += f"; one seed is no result: `issrl compare --tasks {task}` runs ten beside the baselines"
    table = Table(title=f"{config.task}, {config.agent_name}: {config.trials} trials", caption=caption)
    for column in ("seed", "trials to 80 % (last 20)", f"success, last {window}", "states", "data", "wall time"):
        table.add_column(column)
    summary = []
    for seed in seeds:
        rows = read_metrics(runs_dir / config.run_name(seed) / "metrics.csv")
        success = np.array([r["success"] for r in rows])
        reached = np.flatnonzero(success_last(success) >= 16)
        summary.append((
            float(reached[0] + 1) if len(reached) else np.inf,
            100 * success[-window:].mean(),
            rows[-1]["states"],
            rows[-1]["data"],
            sum(r["wall_time_s"] for r in rows),
        ))
    for seed, (first, end, states, data, wall) in zip(seeds, summary):
        reached = "not reached" if np.isinf(first) else f"{first:.0f}"
        table.add_row(str(seed), reached, f"{end:.1f} %", str(states), str(data), f"{wall:.0f} s")
    if len(seeds) > 1:
        # "Not reached" counts as worse than any trial count, so the median is honest about it.
        median = np.median(np.array(summary), axis=0)
        reached = "not reached" if np.isinf(median[0]) else f"{median[0]:.0f}"
        table.add_row("median", reached, f"{median[1]:.1f} %", f"{median[2]:.0f}", f"{median[3]:.0f}", f"{median[4]:.0f} s")
    console.print(table)


def _figure(args: argparse.Namespace, console: Console) -> int:
    from issrl.experiments import figures

    config = _shoot_config(args)
    with TrialProgress(console) as progress:
        on_trial = progress.callback(config.trials)
        for number in args.numbers:
            # The figures after the first read the runs it made: only a resume is worth a line.
            common = {"config": config, "runs_dir": args.runs, "on_trial": on_trial,
                      "on_start": lambda run_dir, done, note: _said_starting(progress.progress.console, run_dir, done,
                                                                             note, reuse_too=False)}
            if number == "9":
                common["on_trial"] = progress.callback(figures.figure_9_config(config).trials, label="real robot, ")
            if number == "4":
                result = figures.figure_4(args.out, args.seeds, **common)
            elif number == "6":
                result = figures.figure_6(args.out, args.seeds, **common)
            elif number == "5":
                result = figures.figure_5(args.out, args.seeds[0], **common)
            elif number == "8":
                result = figures.figure_8(args.out, args.seeds[0])
            elif number == "9":
                result = figures.figure_9(args.out, args.seeds, **common)
                _print_figure_9(result, progress.progress.console)
            else:
                result = figures.figure_10(args.out, args.seeds[0], **common)
            progress.progress.console.print(f"Fig. {number}: wrote {result['png']}")
    return 0


def _print_figure_9(result: dict[str, Any], console: Console) -> None:
    table = Table(title=f"Fig. 9: real-robot condition after {result['trials']} trials (paper: 18 states, 151 data)")
    for column in ("seed", "states", "data", "successes in last 20", "simulated time"):
        table.add_column(column)
    for row in result["per_seed"]:
        table.add_row(str(row["seed"]), str(row["states"]), str(row["data"]), str(row["success_last20"]),
                      f"{row['simulated_minutes']:.1f} min")
    median = result["median"]
    table.add_row("median", f"{median['states']:.0f}", f"{median['data']:.0f}", f"{median['success_last20']:.0f}",
                  f"{median['simulated_minutes']:.1f} min")
    console.print(table)


def _compare(args: argparse.Namespace, console: Console) -> int:
    from issrl.experiments.compare import run_comparison
    from issrl.experiments.compare_report import report
    from issrl.experiments.contenders import compare_task

    for name in args.tasks:  # a task that is not one is refused before any bar is drawn
        compare_task(name)
    resuming = sorted(str(path.relative_to(args.out)) for task in args.tasks
                      for path in Path(args.out).glob(f"{task}/*/seed*.checkpoint"))
    if resuming:
        console.print(f"continuing interrupted seeds from their checkpoints: {', '.join(resuming)}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeLeft())
    started = time.monotonic()
    with Progress(*columns, console=console) as progress:
        bar = progress.add_task("agent x seed runs", total=None, left=None)

        def finished(result: Any) -> None:
            progress.advance(bar)
            task = progress.tasks[0]
            # Seeds finish in waves of parallel jobs, so the time left is the mean pace of the
            # seeds so far times those left: an estimate, shown once a seed has finished.
            if task.total is not None and task.completed:
                spent = time.monotonic() - started
                progress.update(bar, left=spent / task.completed * (task.total - task.completed))
            window = min(compare_task(result.task).end_window, len(result.success))
            progress.console.print(
                f"{result.task} {result.agent} seed {result.seed}: success over the last {window} trials "
                f"{100 * result.success[-window:].mean():.1f} %, {result.wall_time_s:.0f} s"
            )

        results = run_comparison(
            args.tasks, args.agents, args.seeds, args.out, trials=args.trials, n_jobs=args.jobs,
            backend=args.backend, ray_address=args.ray_address, on_result=finished,
            on_jobs=lambda total: progress.update(bar, total=total),
        )
    for name in report(results, args.out):
        table_md = Path(args.out) / name / "table.md"
        console.print(table_md.read_text(encoding="utf-8"), markup=False)
        console.print(f"wrote {table_md}, table.csv and curves.png beside it")
    return 0


def _play(args: argparse.Namespace, console: Console) -> int:
    import os

    import gymnasium as gym

    from issrl.envs.rendering import ANIMATION_SUFFIXES, AnimationWriter
    from issrl.learner import ISSAgent

    if args.episodes < 1:
        raise ValueError(f"--episodes={args.episodes} must be at least 1")
    if args.video and Path(args.video).suffix.lower() not in ANIMATION_SUFFIXES:
        raise ValueError(f"--video {args.video}: use a {' or '.join(ANIMATION_SUFFIXES)} file")
    if not args.video and sys.platform.startswith("linux") and not any(
            os.environ.get(name) for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")):
        raise ValueError("no display to open a window on: write the episodes to a file with --video FILE.gif")
    model = Path(args.model)
    if not (model / "agent.json").exists() and (model / "model" / "agent.json").exists():
        model = model / "model"  # a run folder: its final model
    if not (model / "agent.json").exists():
        raise FileNotFoundError(f"{args.model} holds no saved model (agent.json), nor does {Path(args.model) / 'model'}")
    agent = ISSAgent.load(model)
    config, said = _run_config_of(model)
    overrides = {name: getattr(args, name) for name in ("start", "condition") if getattr(args, name) is not None}
    config = config.with_overrides(overrides)
    console.print(f"playing {model} on `{config.start}` starts in the {config.condition} condition ({said}"
                  + (f"; {', '.join(f'--{k} {v}' for k, v in overrides.items())} given" if overrides else "") + ")")
    env = gym.make(config.env_id, render_mode="rgb_array" if args.video else "human", **config.env_kwargs())
    # Frames go to the file as they are drawn: memory stays flat however many episodes play.
    writer = AnimationWriter(args.video, fps=30) if args.video else None
    goals = 0
    try:
        with writer if writer is not None else nullcontext():
            for episode in range(args.episodes):
                obs, _ = env.reset(seed=args.seed + episode)
                agent.reset_policy()
                if writer is not None:
                    writer.append(env.render())
                while True:
                    obs, reward, terminated, truncated, _ = env.step(agent.act(obs))
                    if writer is not None:
                        writer.append(env.render())
                    if terminated or truncated:
                        break
                goals += int(float(reward) > 0)
    finally:
        env.close()
    console.print(f"{goals} goal(s) in {args.episodes} episode(s)")
    if writer is not None:
        console.print(f"wrote {writer.path}")
    return 0


def _run_config_of(model: Path) -> tuple[ShootConfig, str]:
    """The experiment a saved model came from: the `config.toml` of its run folder (beside the
    model, or above a snapshot or checkpoint), and how it was found; with none, the defaults."""
    for folder in (model, *list(model.parents)[:3]):
        if (folder / "config.toml").exists():
            return load_config(folder / "config.toml"), f"from {folder / 'config.toml'}"
    return ShootConfig(), "no config.toml beside the model: assumed"

def _add_experiment_arguments(parser: argparse.ArgumentParser, seeds_default: Sequence[int]) -> None:
    shown = ", ".join(map(str, seeds_default))
    parser.add_argument("--seeds", nargs="+", type=_seed, default=list(seeds_default), help=f"learner seeds (default: {shown})")
    parser.add_argument("--trials", type=int, help="trials per run (default: 1500)")
    parser.add_argument("--start", choices=START_PRESETS, help="start preset (default: paper)")
    parser.add_argument("--learner", choices=list(LEARNERS),
                        help="named learner: iss-faithful the paper as written, iss the default on any Gymnasium "
                             f"task (default: {DEFAULT_LEARNER}; {REAL_ROBOT_LEARNER} in the real-robot condition)")
    parser.add_argument("--condition", choices=CONDITIONS,
                        help="simulation (section 6) or real-robot (section 7: image features, noise, delay, 30 ms)")
    parser.add_argument("--config", help="TOML file of ShootConfig settings")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a setting of the learner, the run or the environment, e.g. --set agent.values.alpha=0.1 "
                             "--set agent.actions.epsilon=0.05 --set trials=300 --set env.sensor_noise_std=0.01 (docs/learner.md)")


def _demo_arguments(demo: argparse.ArgumentParser) -> None:
    demo.add_argument("--out", default="runs/demo", help="output folder (default: runs/demo)")
    demo.add_argument("--start", nargs="+", choices=START_PRESETS, default=["paper"], help="start preset(s) (default: paper)")
    demo.add_argument("--seed", type=_seed, default=0, help="trial seed (default: 0)")
    demo.add_argument("--no-animation", action="store_true", help="skip the GIF")
    demo.set_defaults(handler=_demo)


def _calibrate_arguments(cal: argparse.ArgumentParser) -> None:
    cal.add_argument("--trials", type=int, default=500, help="seeded trials per preset and policy (default: 500)")
    cal.add_argument("--start", nargs="+", choices=START_PRESETS, default=list(START_PRESETS), help="start presets (default: all)")
    cal.add_argument("--policy", nargs="+", choices=list(POLICIES), default=list(POLICIES),
                     help="policies to measure (default: all)")
    cal.add_argument("--off-line", dest="off_line", nargs=2, type=float, metavar=("LOW", "HIGH"),
                     help="measure a start range instead of the presets: degrees off the ball-goal line (default: paper's)")
    cal.add_argument("--distance", nargs=2, type=float, metavar=("NEAR", "FAR"),
                     help="that range's robot-ball distance, metres (default: paper's)")
    cal.add_argument("--heading", type=float, metavar="DEG",
                     help="that range's largest heading error from the direction to the ball (default: paper's)")
    cal.add_argument("--clone-trials", dest="clone_trials", type=int, default=CLONE_TRIALS,
                     help=f"expert trials the clone learns from (default: {CLONE_TRIALS})")
    cal.add_argument("--seed", type=_seed, default=0, help="first trial seed (default: 0)")
    cal.set_defaults(handler=_calibrate)


def _shoot_arguments(shoot: argparse.ArgumentParser) -> None:
    _add_experiment_arguments(shoot, [0])
    shoot.add_argument("--out", default="runs", help="folder of the run folders (default: runs)")
    shoot.add_argument("--resume", action="store_true", help="continue interrupted runs from their checkpoints")
    shoot.set_defaults(handler=_shoot)


def _figure_arguments(figure: argparse.ArgumentParser) -> None:
    figure.add_argument("numbers", nargs="+", choices=["4", "5", "6", "8", "9", "10"], help="figure number(s)")
    _add_experiment_arguments(figure, [0, 1, 2, 3, 4])
    figure.add_argument("--runs", default="runs", help="folder of the run folders (default: runs)")
    figure.add_argument("--out", default="runs/figures", help="folder for the figures (default: runs/figures)")
    figure.set_defaults(handler=_figure)


def _reproduce_arguments(reproduce: argparse.ArgumentParser) -> None:
    _add_experiment_arguments(reproduce, [0, 1, 2, 3, 4])
    reproduce.add_argument("--runs", default="runs", help="folder of the run folders (default: runs)")
    reproduce.add_argument("--out", default="runs/figures", help="folder for the figures (default: runs/figures)")
    reproduce.set_defaults(handler=_figure, numbers=["4", "5", "6", "8", "9", "10"])


def _compare_arguments(compare: argparse.ArgumentParser) -> None:
    from issrl.experiments.compare import BACKENDS
    from issrl.experiments.contenders import AGENTS, TASKS

    compare.add_argument("--tasks", nargs="+", default=list(TASKS), metavar="TASK",
                         help=f"tasks: {', '.join(TASKS)} (default: all), or any registered Gymnasium id with a "
                              "1-D Box observation and Discrete actions, success by its reward threshold")
    compare.add_argument("--agents", nargs="+", choices=AGENTS, metavar="AGENT",
                         help="agents, each run on the tasks that offer it (default: every agent of each task): "
                              f"the named learners {', '.join(LEARNERS)} ({DEFAULT_LEARNER} the default on the "
                              f"soccer tasks, {REAL_ROBOT_LEARNER} on the real-robot ones, iss on the gymnasium ones, "
                              "iss-faithful the paper as written), grid319, uniform, tilecoding, fqi, dqn, ppo the "
                              "baselines, reactive and scripted the ceilings. Choices: " + ", ".join(AGENTS))
    compare.add_argument("--seeds", nargs="+", type=_seed, default=list(range(10)), help="run seeds (default: 0..9)")
    compare.add_argument("--trials", type=int, help="trial budget of every task (default: 1500 soccer, 72 real-robot, 500 gymnasium)")
    compare.add_argument("--jobs", type=_jobs, default=-1, help="parallel runs (default: -1, every core)")
    compare.add_argument("--backend", choices=BACKENDS, default="joblib",
                         help='joblib (this machine) or ray (pip install "issrl[ray]")')
    compare.add_argument("--ray-address", dest="ray_address", help="Ray cluster to join (default: RAY_ADDRESS or a local one)")
    compare.add_argument("--out", default="runs/compare", help="folder of results and tables (default: runs/compare)")
    compare.set_defaults(handler=_compare)


def _play_arguments(play: argparse.ArgumentParser) -> None:
    play.add_argument("model", help="a saved model folder, or a run folder (its model/), e.g. runs/<run>/model")
    play.add_argument("--episodes", type=int, default=3, help="episodes to play (default: 3)")
    play.add_argument("--seed", type=_seed, default=0, help="seed of the first episode's start (default: 0)")
    play.add_argument("--start", choices=START_PRESETS, help="start preset (default: the run's, from its config.toml)")
    play.add_argument("--condition", choices=CONDITIONS, help="simulation or real-robot (default: the run's)")
    play.add_argument("--video", help="write a .gif or .mp4 instead of opening a window")
    play.set_defaults(handler=_play)


_ARGUMENTS = {
    "demo": _demo_arguments, "calibrate": _calibrate_arguments, "shoot": _shoot_arguments, "figure": _figure_arguments,
    "reproduce": _reproduce_arguments, "compare": _compare_arguments, "play": _play_arguments,
}


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    """Give `command`'s parser its arguments and its handler."""
    _ARGUMENTS[command](parser)
