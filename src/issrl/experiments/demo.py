"""A demonstration of the task: the scripted shooter's trial drawn top-down and animated."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym

import issrl
from issrl.envs.rendering import plot_trajectory, save_animation
from issrl.envs.scripted import ScriptedShooter
from issrl.experiments.episodes import record_episode

__all__ = ["DemoResult", "run_scripted_demo"]


@dataclass(frozen=True)
class DemoResult:
    """What the demonstration wrote and how the trial ended."""

    trajectory_png: Path
    animation: Path | None
    steps: int
    end_reason: str | None


def run_scripted_demo(out_dir: str | Path, start: str = "paper", seed: int = 0, animate: bool = True) -> DemoResult:
    """Run one trial of the ground-truth controller and save its top-down picture (and a GIF).

    Args:
        out_dir: folder for `scripted_{start}_seed{seed}.png` and `.gif`.
        start: start preset.
        seed: the trial's seed.
        animate: also write the animation (one frame per control step).
    """
    out = Path(out_dir)
    env = gym.make(issrl.SOCCER_ENV_ID, render_mode="rgb_array" if animate else None)
    episode = record_episode(env, ScriptedShooter(env), seed, options={"start": start}, record_frames=animate)
    end = episode.end_reason or "time limit"
    steps = episode.steps
    name = f"scripted_{start}_seed{seed}"
    moments = list(range(0, steps + 1, max(1, steps // 6)))
    title = f"Scripted shooter, start '{start}', seed {seed}: {end} after {steps} steps ({steps / 30:.1f} s)"
    png = plot_trajectory(env.unwrapped, episode.robot, episode.ball, out / f"{name}.png", title=title, moments=moments)
    gif = save_animation(episode.frames, out / f"{name}.gif", fps=30) if animate else None
    env.close()
    return DemoResult(png, gif, steps, episode.end_reason)
