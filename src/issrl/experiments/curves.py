"""Success curves: successes in the last trials, bootstrap bands over seeds, and their plots.

Shared by the run folders (`runner`: each run's curves.png), the paper's figures (`figures`) and
the comparison's report (`compare_report`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["bootstrap_band", "plot_curves", "plot_run_curves", "success_last", "trailing_sum"]


def trailing_sum(values: np.ndarray, window: int) -> np.ndarray:
    """Sum of the last `window` values after each value (of all so far, before `window`)."""
    cumulative = np.cumsum(values)
    shifted = np.concatenate([np.zeros(window, dtype=cumulative.dtype), cumulative[:-window]])[: len(cumulative)]
    return cumulative - shifted


def success_last(successes: np.ndarray, window: int = 20) -> np.ndarray:
    """Successes in the last `window` trials after each trial (the paper's Fig. 4 success rate)."""
    return trailing_sum(np.asarray(successes, dtype=np.int64), window)


def bootstrap_band(curves: np.ndarray, seed: int = 0, draws: int = 1000, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise bootstrap interval of the mean over seeds (rows) of a set of curves."""
    curves = np.asarray(curves, dtype=np.float64)
    rng = np.random.default_rng(seed)
    picks = rng.integers(len(curves), size=(draws, len(curves)))
    means = curves[picks].mean(axis=1)
    tail = (1.0 - level) / 2.0
    return np.quantile(means, tail, axis=0), np.quantile(means, 1.0 - tail, axis=0)


def plot_run_curves(rows: Sequence[dict[str, Any]], path: str | Path, title: str) -> Path:
    """Success in the last 20 trials and number of states of one run (its folder's curves.png)."""
    success = success_last(np.array([r["success"] for r in rows]))
    states = np.array([r["states"] for r in rows])
    return plot_curves(success[None, :], states[None, :], path, title, change_trial=None)


def plot_curves(
    success: np.ndarray, states: np.ndarray, path: str | Path, title: str, change_trial: int | None
) -> Path:
    """Successes in the last 20 trials (top) and states (bottom) against trials: the mean over
    seeds (rows), with a 95 % bootstrap band for several seeds (the paper's Figs. 4 and 6)."""
    trials = np.arange(1, success.shape[1] + 1)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    panels = ((top, success, "successes in last 20 trials", "tab:blue"), (bottom, states, "number of states", "tab:green"))
    for ax, curves, label, color in panels:
        mean = curves.mean(axis=0)
        ax.plot(trials, mean, color=color, lw=1.5, label=f"mean of {len(curves)} seed(s)")
        if len(curves) > 1:
            low, high = bootstrap_band(curves)
            ax.fill_between(trials, low, high, color=color, alpha=0.25, label="95 % bootstrap interval")
        if change_trial is not None:
            ax.axvline(change_trial, color="k", ls="--", lw=1, label="ball diameter doubled")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    top.set_ylim(0, 20)
    bottom.set_xlabel("trials")
    top.set_title(title)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return out
