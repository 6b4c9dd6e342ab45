"""The paper's figures, one function each (docs/design.md), made from runs on disk.

Each `figure_N` runs what is missing (through `run_shoot`, which reuses finished runs), averages
over seeds, saves a PNG under `out_dir` and returns the numbers it plotted.

- Fig. 4: successes in the last 20 trials, and the number of states, against trials.
- Fig. 5: the state space after 1,110 trials on (ball size, goal size), ball and goal centred
  and the goal frontal.
- Fig. 6: Fig. 4 when the ball's diameter doubles at trial 500.
- Fig. 10: one learned shooting trial drawn top-down with numbered moments, and its animation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import gymnasium as gym  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from issrl.learner import ISSAgent  # noqa: E402
from issrl.envs.rendering import plot_trajectory, save_animation  # noqa: E402
from issrl.experiments.config import ShootConfig  # noqa: E402
from issrl.experiments.episodes import record_episode  # noqa: E402
from issrl.experiments.curves import plot_curves, success_last  # noqa: E402
from issrl.experiments.runner import run_shoot  # noqa: E402
from issrl.presets import REAL_ROBOT_TRIALS  # noqa: E402

__all__ = ["figure_4", "figure_5", "figure_6", "figure_8", "figure_9", "figure_9_config", "figure_10"]

OnTrial = Callable[[int, dict[str, Any]], None]
"""Called with the seed and each new metrics row of a run (the progress bars)."""

OnStart = Callable[[Path, int, str], None]
"""`run_shoot`'s `on_start`: a run's folder, its trials done and a note (resumed, reused, damaged)."""


def _runs(config: ShootConfig, seeds: Sequence[int], runs_dir: Path, on_trial: OnTrial | None,
          on_start: OnStart | None) -> list[list[dict[str, Any]]]:
    results = []
    for seed in seeds:
        callback = None if on_trial is None else (lambda row, s=seed: on_trial(s, row))
        results.append(run_shoot(config, seed, runs_dir, resume=True, on_trial=callback, on_start=on_start).metrics)
    return results


def _curves_figure(
    config: ShootConfig, seeds: Sequence[int], out_dir: Path, runs_dir: Path, name: str, on_trial: OnTrial | None,
    on_start: OnStart | None, file_name: str | None = None,
) -> dict[str, Any]:
    metrics = _runs(config, seeds, runs_dir, on_trial, on_start)
    success = np.array([success_last(np.array([r["success"] for r in rows])) for rows in metrics])
    states = np.array([[r["states"] for r in rows] for rows in metrics])
    title = f"{name}: start '{config.start}', {config.agent_name}, seeds {list(seeds)}"
    file_name = file_name or f"{name.lower().replace('. ', '')}.png"
    png = plot_curves(success, states, out_dir / file_name, title, config.ball_change_trial)
    return {"png": png, "success_last20": success.mean(axis=0), "states": states.mean(axis=0), "seeds": list(seeds)}


def figure_4(
    out_dir: str | Path, seeds: Sequence[int] = (0,), config: ShootConfig | None = None,
    runs_dir: str | Path = "runs", on_trial: OnTrial | None = None, on_start: OnStart | None = None,
    file_name: str = "fig4.png",
) -> dict[str, Any]:
    """Fig. 4: success rate (successes in the last 20 trials) and number of states against trials,
    drawn into `out_dir / file_name`."""
    config = config or ShootConfig()
    return _curves_figure(config, seeds, Path(out_dir), Path(runs_dir), "Fig. 4", on_trial, on_start, file_name)


def figure_6(
    out_dir: str | Path, seeds: Sequence[int] = (0,), config: ShootConfig | None = None,
    runs_dir: str | Path = "runs", on_trial: OnTrial | None = None, change_trial: int = 500,
    on_start: OnStart | None = None,
) -> dict[str, Any]:
    """Fig. 6: Fig. 4 when the ball's diameter doubles at `change_trial` (the paper: 500)."""
    base = config or ShootConfig()
    config = replace(base, ball_change_trial=min(change_trial, base.trials - 1))
    result = _curves_figure(config, seeds, Path(out_dir), Path(runs_dir), "Fig. 6", on_trial, on_start)
    result["change_trial"] = config.ball_change_trial
    return result


def _model_at(config: ShootConfig, seed: int, runs_dir: Path, trial: int, on_trial: OnTrial | None,
              on_start: OnStart | None) -> tuple[ISSAgent, int]:
    result = run_shoot(config, seed, runs_dir, resume=True, on_trial=None if on_trial is None else lambda r: on_trial(seed, r),
                       on_start=on_start)
    snapshot = result.run_dir / f"model-trial{trial}"
    if (snapshot / "agent.json").exists():
        return ISSAgent.load(snapshot), trial
    return result.agent, len(result.metrics)


def figure_5(
    out_dir: str | Path, seed: int = 0, config: ShootConfig | None = None, runs_dir: str | Path = "runs",
    on_trial: OnTrial | None = None, trial: int = 1110, resolution: int = 160, name: str = "Fig. 5",
    on_start: OnStart | None = None,
) -> dict[str, Any]:
    """Fig. 5: the states on the (ball size, goal size) plane, ball and goal centred, goal frontal.

    The map colours each point of the plane by the state it is classified into; black lines are
    the state boundaries; dots are the stored data near that slice (both objects seen within
    0.25 of the image centre, goal orientation within 0.02 rad), coloured by their own state.
    """
    config = config or ShootConfig()
    agent, at_trial = _model_at(config, seed, Path(runs_dir), trial, on_trial, on_start)
    ball_sizes = np.linspace(0.0, 0.45, resolution)
    goal_sizes = np.linspace(0.0, 1.0, resolution)
    labels = np.array([[agent.classify(np.array([0.0, b, 0.0, g, 0.0])) for b in ball_sizes] for g in goal_sizes])
    seen = np.unique(labels)
    palette = plt.get_cmap("tab20", max(20, len(seen)))
    colour_of = {state: i % palette.N for i, state in enumerate(seen)}
    image = np.vectorize(colour_of.get)(labels)
    fig, ax = plt.subplots(figsize=(7, 6))
    extent = (ball_sizes[0], ball_sizes[-1], goal_sizes[0], goal_sizes[-1])
    ax.imshow(image, origin="lower", extent=extent, aspect="auto", cmap=palette, vmin=0, vmax=palette.N - 1, alpha=0.75)
    edges = (np.diff(labels, axis=0, prepend=labels[:1]) != 0) | (np.diff(labels, axis=1, prepend=labels[:, :1]) != 0)
    ax.imshow(np.ma.masked_where(~edges, edges), origin="lower", extent=extent, aspect="auto", cmap="gray_r", vmin=0, vmax=1)
    s, data_labels = agent.states_.data()  # none where the state space stores no data
    if len(s):
        near = (np.abs(s[:, 0]) < 0.25) & (np.abs(s[:, 2]) < 0.25) & (np.abs(s[:, 4]) < 0.02)
        colours = [palette(colour_of.get(int(k), 0)) for k in data_labels[near]]
        ax.scatter(s[near, 1], s[near, 3], s=9, c=colours, edgecolors="k", linewidths=0.3)
    ax.set_xlabel("ball size (sqrt of image area fraction)")
    ax.set_ylabel("goal size (sqrt of image area fraction)")
    ax.set_title(
        f"{name}: state space after {at_trial} trials ({agent.n_states} states, {agent.n_data} data)\n"
        f"ball and goal centred, goal frontal; {len(seen)} states meet this plane; seed {seed}"
    )
    out = Path(out_dir) / f"{name.lower().replace('. ', '')}.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return {"png": out, "trial": at_trial, "states": agent.n_states, "data": agent.n_data, "states_on_plane": len(seen)}


def figure_8(out_dir: str | Path, start_seed: int = 0, condition: str = "real-robot") -> dict[str, Any]:
    """Fig. 8: an input image of the robot's camera and its detected image (ball white, goal grey),
    at a `paper` start in the given condition (real-robot: with its stray-pixel noise)."""
    env = gym.make(ShootConfig(condition=condition).env_id)
    env.reset(seed=start_seed)
    image = env.unwrapped.observed_image()
    detection = env.unwrapped.detector.detect(image)
    env.close()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].imshow(image)
    axes[0].set_title("input image")
    axes[1].imshow(detection.detected_image())
    axes[1].set_title("detected image (ball white, goal grey)")
    ball, goal = detection.ball, detection.goal
    fig.suptitle(
        f"Fig. 8 ({condition}, start seed {start_seed}): ball x {ball.x:+.2f} size {ball.size:.2f}; "
        f"goal x {goal.x:+.2f} size {goal.size:.2f} orientation {goal.orientation:+.3f} rad"
    )
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    out = Path(out_dir) / "fig8.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return {"png": out, "ball": ball, "goal": goal}


def figure_9_config(base: ShootConfig) -> ShootConfig:
    """The experiment of Fig. 9: `base` in the real-robot condition, at most 72 trials, no snapshots."""
    return replace(base, condition="real-robot", trials=min(base.trials, REAL_ROBOT_TRIALS), snapshot_trials=())


def figure_9(
    out_dir: str | Path, seeds: Sequence[int] = (0,), config: ShootConfig | None = None,
    runs_dir: str | Path = "runs", on_trial: OnTrial | None = None, on_start: OnStart | None = None,
) -> dict[str, Any]:
    """Fig. 9: the learner in the real-robot condition for 72 trials; the state space after them
    (as Fig. 5, first seed), and per seed the states, data, successes in the last 20 trials and
    the simulated time the trials took (the paper: 18 states, 151 data, under an hour)."""
    config = figure_9_config(config or ShootConfig())
    metrics = _runs(config, seeds, Path(runs_dir), on_trial, on_start)
    dt_s = config.env_kwargs()["control_dt_s"]
    per_seed = [
        {
            "seed": seed,
            "states": rows[-1]["states"],
            "data": rows[-1]["data"],
            "success_last20": sum(r["success"] for r in rows[-20:]),
            "simulated_minutes": sum(r["steps"] for r in rows) * dt_s / 60.0,
        }
        for seed, rows in zip(seeds, metrics)
    ]
    plane = figure_5(out_dir, seeds[0], config, runs_dir, None, trial=config.trials, name="Fig. 9")
    medians = {key: float(np.median([row[key] for row in per_seed])) for key in per_seed[0] if key != "seed"}
    return {"png": plane["png"], "per_seed": per_seed, "median": medians, "trials": config.trials}


def figure_10(
    out_dir: str | Path, seed: int = 0, config: ShootConfig | None = None, runs_dir: str | Path = "runs",
    on_trial: OnTrial | None = None, candidates: int = 40, animate: bool = True, on_start: OnStart | None = None,
) -> dict[str, Any]:
    """Fig. 10: one shooting trial of the learned policy, top-down, with numbered moments and,
    below, what the robot's camera saw at each (the paper shows its real robot's shot as a
    numbered sequence; `config.condition = "real-robot"` gives section 7's).

    Among `candidates` seeded starts it shows the first goal that needed a recovery (the robot
    backed up at least once: a failed attempt), else the first goal, else the first trial.
    Numbered moments are the start, every switch between driving forward and backward, and the end.
    """
    config = config or ShootConfig()
    agent, at_trial = _model_at(config, seed, Path(runs_dir), config.trials, on_trial, on_start)
    env = gym.make(config.env_id, render_mode="rgb_array" if animate else None, **config.env_kwargs())
    chosen = None
    for start_seed in range(candidates):
        episode = _greedy_episode(agent, env, start_seed, record_frames=False)
        rank = (episode["goal"], episode["goal"] and len(episode["moments"]) > 2)
        if chosen is None or rank > chosen[0]:
            chosen = (rank, start_seed)
        if all(rank):
            break
    assert chosen is not None
    episode = _greedy_episode(agent, env, chosen[1], record_frames=animate, record_camera=True)
    outcome = "goal" if episode["goal"] else (episode["end"] or "time limit")
    title = (
        f"Fig. 10: learned policy after {at_trial} trials, start seed {chosen[1]}: {outcome} after "
        f"{len(episode['robot']) - 1} steps"
    )
    out = Path(out_dir)
    views = [episode["camera"][i] for i in episode["moments"]]
    png = plot_trajectory(env.unwrapped, episode["robot"], episode["ball"], out / "fig10.png", title, episode["moments"],
                          views)
    gif = save_animation(episode["frames"], out / "fig10.gif", fps=30) if animate else None
    env.close()
    return {"png": png, "gif": gif, "goal": episode["goal"], "start_seed": chosen[1], "moments": episode["moments"]}


def _greedy_episode(
    agent: ISSAgent, env: gym.Env, start_seed: int, record_frames: bool, record_camera: bool = False
) -> dict[str, Any]:
    agent.reset_policy()
    episode = record_episode(env, agent.act, 10_000 + start_seed, record_frames=record_frames,
                             record_camera=record_camera)
    signs = np.sign(np.array(episode.speeds))
    moving = np.flatnonzero(signs != 0)
    switches = [int(i) for a, i in zip(moving, moving[1:]) if signs[a] != signs[i]]
    moments = [0, *switches[:6], episode.steps]
    return {"robot": episode.robot, "ball": episode.ball, "frames": episode.frames, "goal": episode.goal,
            "end": episode.end_reason, "moments": moments, "camera": episode.camera}
