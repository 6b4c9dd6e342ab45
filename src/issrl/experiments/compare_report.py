"""The comparison's table and figure, from the per-seed results of `issrl.experiments.compare`.

Per agent and task: trials to reach 50 % and 80 % success (successes in the last 20 trials, the
paper's Fig. 4 measure, reaching 10 and 16), as the median and interquartile range over seeds,
with "not reached" counted as worse than any trial count; success over the task's last
`end_window` trials, as the mean over seeds with a 95 % bootstrap interval of that mean and the
median, also as a fraction of the scripted ceiling (ground truth) and of the reactive ceiling
(`reactive`, the five features alone) where the task has them; states or
parameters; environment steps used; wall time. Tasks with a registry reward threshold add the
episodes until the mean return over `threshold_window` episodes first reaches it.

Quantiles are taken without interpolation (the inverted empirical CDF), so each is a value some
seed had, and "not reached" is reported as such instead of being averaged with a number.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from issrl.experiments.compare import SeedResult  # noqa: E402
from issrl.experiments.contenders import CompareTask, compare_task  # noqa: E402
from issrl.experiments.config import DEFAULT_LEARNER  # noqa: E402
from issrl.experiments.curves import bootstrap_band, success_last, trailing_sum  # noqa: E402
from issrl.persistence import atomic_write_bytes  # noqa: E402
from issrl.trials import describe_success_rule  # noqa: E402

__all__ = [
    "AgentSummary", "Quartiles", "episodes_to_threshold", "headline", "plot_comparison", "software_differences",
    "summarise",
    "report", "trials_to_success", "write_tables",
]

SUCCESS_WINDOW = 20
"""Trials over which the success rate is counted (the paper's Fig. 4)."""

NOT_LEARNERS = ("scripted", "reactive")
"""Agents that do not learn: the ceilings, not baselines to beat."""


def trials_to_success(success: np.ndarray, rate: float, window: int = SUCCESS_WINDOW) -> float:
    """Trials until the successes in the last `window` trials first reach rate x window (inf: never).

    >>> trials_to_success(np.array([0, 1, 1, 0, 1, 1]), 0.5, window=4)
    3.0
    """
    counts = success_last(np.asarray(success, dtype=bool), window)
    reached = np.flatnonzero(counts >= math.ceil(rate * window - 1e-9))
    return float(reached[0] + 1) if len(reached) else math.inf


def episodes_to_threshold(returns: np.ndarray, threshold: float, window: int) -> float:
    """Episodes until the mean return over the last `window` episodes first reaches `threshold`.

    The first `window - 1` episodes have no full window and never count (inf: never reached).

    >>> episodes_to_threshold(np.array([-200.0, -100.0, -90.0, -80.0]), -100.0, window=2)
    3.0
    """
    returns = np.asarray(returns, dtype=np.float64)
    if len(returns) < window:
        return math.inf
    means = np.convolve(returns, np.ones(window) / window, mode="valid")
    reached = np.flatnonzero(means >= threshold)
    return float(reached[0] + window) if len(reached) else math.inf


@dataclass(frozen=True)
class Quartiles:
    """Median and interquartile range over seeds, and how many seeds reached a level at all."""

    median: float
    q25: float
    q75: float
    reached: int
    seeds: int

    @classmethod
    def of(cls, values: Sequence[float]) -> Quartiles:
        array = np.asarray(values, dtype=np.float64)
        q25, median, q75 = (float(np.quantile(array, q, method="inverted_cdf")) for q in (0.25, 0.5, 0.75))
        return cls(median, q25, q75, int(np.isfinite(array).sum()), len(array))

    def text(self) -> str:
        """"396 [212, not reached] (6/10)": median [IQR] (seeds that reached it / seeds); "not
        reached (0/10)" when no seed did."""
        def show(value: float) -> str:
            return "not reached" if math.isinf(value) else f"{value:.0f}"

        if self.reached == 0:
            return f"not reached (0/{self.seeds})"
        return f"{show(self.median)} [{show(self.q25)}, {show(self.q75)}] ({self.reached}/{self.seeds})"


@dataclass(frozen=True)
class AgentSummary:
    """One row of a task's table."""

    task: str
    agent: str
    seeds: int
    trials: int
    to_50: Quartiles
    to_80: Quartiles
    end_success: float
    """Mean over seeds of the success rate over the task's last `end_window` trials."""
    end_success_iqr: tuple[float, float]
    end_success_median: float
    end_success_interval: tuple[float, float]
    """95 % bootstrap interval of the mean end success over seeds (`curves.bootstrap_band`)."""
    of_scripted: float | None
    """end_success / the scripted agent's end_success (None: no such ceiling on this task)."""
    of_reactive: float | None
    """end_success / the reactive agent's end_success (None: no such ceiling on this task)."""
    to_threshold: Quartiles | None
    end_return: float
    size: float
    size_unit: str
    env_steps: float
    wall_time_s: float


def summarise(task: CompareTask, results: Sequence[SeedResult]) -> list[AgentSummary]:
    """One summary per agent of a task's results, in the task's agent order."""
    by_agent: dict[str, list[SeedResult]] = {}
    for result in results:
        by_agent.setdefault(result.agent, []).append(result)
    ends = {agent: [r.success[-task.end_window:].mean() for r in runs] for agent, runs in by_agent.items()}
    ceilings = {name: float(np.mean(ends[name])) if name in ends else None for name in NOT_LEARNERS}
    rows = []
    for agent in sorted(by_agent, key=lambda a: task.agents.index(a) if a in task.agents else len(task.agents)):
        runs = by_agent[agent]
        end = float(np.mean(ends[agent]))
        threshold = None
        if task.reward_threshold is not None:
            threshold = Quartiles.of(
                [episodes_to_threshold(r.returns, task.reward_threshold, task.threshold_window) for r in runs]
            )
        rows.append(AgentSummary(
            task=task.name, agent=agent, seeds=len(runs), trials=runs[0].trials,
            to_50=Quartiles.of([trials_to_success(r.success, 0.5) for r in runs]),
            to_80=Quartiles.of([trials_to_success(r.success, 0.8) for r in runs]),
            end_success=end,
            end_success_iqr=(float(np.quantile(ends[agent], 0.25)), float(np.quantile(ends[agent], 0.75))),
            end_success_median=float(np.median(ends[agent])),
            end_success_interval=tuple(float(x) for x in bootstrap_band(np.array(ends[agent]))),  # type: ignore[arg-type]
            of_scripted=end / ceilings["scripted"] if ceilings["scripted"] else None,
            of_reactive=end / ceilings["reactive"] if ceilings["reactive"] else None,
            to_threshold=threshold,
            end_return=float(np.mean([r.returns[-task.end_window:].mean() for r in runs])),
            size=float(np.median([r.size for r in runs])), size_unit=runs[0].size_unit,
            env_steps=float(np.median([r.env_steps for r in runs])),
            wall_time_s=float(np.median([r.wall_time_s for r in runs])),
        ))
    return rows


def headline(rows: Sequence[AgentSummary]) -> dict[str, float | str | None]:
    """A table's headline on one task: the learner's median trials to 80 % over the best baseline's
    (0 when the learner reaches 80 % and no baseline does), and its end success over each ceiling.

    The learner is the task's default configuration (`CompareTask.default_learner`: `DEFAULT_LEARNER`
    on the soccer task, `iss` on the gymnasium tasks) where it ran (not the best of the ablation's
    rows, which would pick a winner after the fact), else the best of the iss* rows; a baseline
    is any other learning agent.
    """
    learners = [r for r in rows if r.agent.startswith("iss")]
    baselines = [r for r in rows if not r.agent.startswith("iss") and r.agent not in NOT_LEARNERS]
    if not learners:
        return {"learner": None, "best_baseline": None, "ratio_to_80": None, "of_scripted": None, "of_reactive": None}
    task = compare_task(rows[0].task) if rows else None
    default_name = task.default_learner if task is not None else DEFAULT_LEARNER
    default = [r for r in learners if r.agent == default_name]
    learner = default[0] if default else min(learners, key=lambda r: (r.to_80.median, -r.end_success))
    best = min(baselines, key=lambda r: (r.to_80.median, -r.end_success)) if baselines else None
    ratio = None
    if best is not None and math.isfinite(learner.to_80.median):
        ratio = learner.to_80.median / best.to_80.median if math.isfinite(best.to_80.median) else 0.0
    return {
        "learner": learner.agent, "best_baseline": None if best is None else best.agent,
        "ratio_to_80": ratio, "of_scripted": learner.of_scripted, "of_reactive": learner.of_reactive,
    }


_CSV_COLUMNS = (
    "task", "agent", "seeds", "trials", "to50_median", "to50_q25", "to50_q75", "to50_reached", "to80_median",
    "to80_q25", "to80_q75", "to80_reached", "end_success", "end_success_q25", "end_success_q75", "end_success_median", "end_success_low",
    "end_success_high", "of_scripted", "of_reactive",
    "to_threshold_median", "to_threshold_q25", "to_threshold_q75", "to_threshold_reached", "end_return", "size",
    "size_unit", "env_steps", "wall_time_s",
)


def _csv_row(row: AgentSummary) -> dict[str, object]:
    values: dict[str, object] = {
        "task": row.task, "agent": row.agent, "seeds": row.seeds, "trials": row.trials,
        "end_success": round(row.end_success, 4), "end_success_q25": round(row.end_success_iqr[0], 4),
        "end_success_q75": round(row.end_success_iqr[1], 4), "end_success_median": round(row.end_success_median, 4),
        "end_success_low": round(row.end_success_interval[0], 4), "end_success_high": round(row.end_success_interval[1], 4),
        "of_scripted": "" if row.of_scripted is None else round(row.of_scripted, 4),
        "of_reactive": "" if row.of_reactive is None else round(row.of_reactive, 4), "end_return": round(row.end_return, 3),
        "size": row.size, "size_unit": row.size_unit, "env_steps": row.env_steps, "wall_time_s": round(row.wall_time_s, 2),
    }
    for prefix, quartiles in (("to50", row.to_50), ("to80", row.to_80), ("to_threshold", row.to_threshold)):
        for name in ("median", "q25", "q75", "reached"):
            values[f"{prefix}_{name}"] = "" if quartiles is None else getattr(quartiles, name)
    return values


def _markdown(task: CompareTask, rows: Sequence[AgentSummary]) -> str:
    window = min(task.end_window, rows[0].trials) if rows else task.end_window  # a short run's are all its trials
    end_label = f"success, last {window}: mean [95 % interval]"
    header = ["agent", "trials to 50 %", "trials to 80 %", end_label, "median"]
    ceilings = [name for name in NOT_LEARNERS if any(getattr(r, f"of_{name}") is not None for r in rows)]
    header += [f"of {name}" for name in ceilings]
    if task.reward_threshold is not None:
        header += [f"episodes to {task.reward_threshold:g} (mean of {task.threshold_window})", f"return, last {window}"]
    header += ["states / parameters", "env steps", "wall time"]
    lines = [
        f"### {task.name}: {rows[0].seeds} seed{'s' * (rows[0].seeds != 1)} x {rows[0].trials} trials" if rows
        else f"### {task.name}",
        "",
        f"A trial's success: {describe_success_rule(task.success_when)}. "
        "Trials to a success rate: median [interquartile range] (seeds that reached it / seeds), success counted over "
        f"the last {SUCCESS_WINDOW} trials; end success: mean over seeds [95 % bootstrap interval of the mean], "
        "and median over seeds.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for row in rows:
        low, high = row.end_success_interval
        cells = [row.agent, row.to_50.text(), row.to_80.text(),
                 f"{100 * row.end_success:.1f} % [{100 * low:.1f}, {100 * high:.1f}]", f"{100 * row.end_success_median:.1f} %"]
        for name in ceilings:
            share = getattr(row, f"of_{name}")
            cells.append("" if share is None else f"{share:.2f}")
        if task.reward_threshold is not None:
            cells += [row.to_threshold.text() if row.to_threshold else "", f"{row.end_return:.1f}"]
        unit = row.size_unit.removesuffix("s") if f"{row.size:,.0f}" == "1" else row.size_unit
        size = "nothing learned" if row.agent in NOT_LEARNERS else f"{row.size:,.0f} {unit}"
        cells += [size, f"{row.env_steps:,.0f}", f"{row.wall_time_s:.0f} s"]
        lines.append("| " + " | ".join(cells) + " |")
    top = headline(rows)
    if top["learner"] is not None:
        ratio = top["ratio_to_80"]
        if top["best_baseline"] is None:
            lines += ["", f"Learner ({top['learner']}): no baseline in this table to compare its trials to 80 % with."]
        else:
            ratio_text = ("it does not reach 80 %" if ratio is None else "no baseline reaches 80 %" if ratio == 0.0
                          else f"{ratio:.2f} of the best baseline's ({top['best_baseline']})")
            lines += ["", f"Learner ({top['learner']}), median trials to 80 %: {ratio_text}."]
        shares = [f"{top[f'of_{name}']:.2f} of the {name} ceiling" for name in ceilings if top[f"of_{name}"] is not None]
        if shares:
            lines.append(f"Its end success: {', '.join(shares)}.")
    return "\n".join(lines) + "\n"


def software_differences(results: Sequence[SeedResult]) -> list[str]:
    """One line per library whose version differs between `results` (`SeedResult.software`), each
    version with the agents and seeds that ran on it, and one for results that record none: a
    table whose rows ran on different builds may differ for that reason alone."""

    def runs(chosen: Sequence[SeedResult]) -> str:
        seeds: dict[str, list[int]] = {}
        for result in chosen:
            seeds.setdefault(result.agent, []).append(result.seed)
        return ", ".join(f"{agent} {' '.join(str(n) for n in sorted(found))}" for agent, found in seeds.items())

    recorded = [r for r in results if r.software is not None]
    lines = []
    if len(recorded) < len(results):
        lines.append(f"No library versions recorded (results written before issrl recorded them): "
                     f"{runs([r for r in results if r.software is None])}.")
    names = sorted({name for r in recorded for name in r.software or {}})
    for name in names:
        versions = sorted({(r.software or {}).get(name, "not installed") for r in recorded})
        if len(versions) > 1:
            parts = [f"{v} ({runs([r for r in recorded if (r.software or {}).get(name, 'not installed') == v])})"
                     for v in versions]
            lines.append(f"{name} differs between these results: {'; '.join(parts)}.")
    return lines


def write_tables(task: CompareTask, rows: Sequence[AgentSummary], out_dir: str | Path,
                 notes: Sequence[str] = ()) -> tuple[Path, Path]:
    """Write `{out_dir}/{task}/table.md` (with `notes` as lines after the table) and `table.csv`;
    returns their paths."""
    folder = Path(out_dir) / task.name
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=_CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(_csv_row(r) for r in rows)
    atomic_write_bytes(folder / "table.csv", buffer.getvalue().encode("utf-8"))
    text = _markdown(task, rows) + ("\n" + "\n".join(notes) + "\n" if notes else "")
    atomic_write_bytes(folder / "table.md", text.encode("utf-8"))
    return folder / "table.md", folder / "table.csv"


CURVE_WINDOW = 100
"""Trials over which the figure's success rate and return are averaged: the table's 20-trial
window makes curves too noisy to tell agents apart."""


def plot_comparison(task: CompareTask, results: Sequence[SeedResult], out_dir: str | Path) -> Path:
    """Success-rate curves (success over the last 100 trials, in %) with 95 % bootstrap bands over
    seeds, one line per agent; tasks with a reward threshold get a second panel of returns."""
    by_agent: dict[str, list[SeedResult]] = {}
    for result in results:
        by_agent.setdefault(result.agent, []).append(result)
    panels = 2 if task.reward_threshold is not None else 1
    fig, axes = plt.subplots(panels, 1, figsize=(9, 3.6 * panels), sharex=True, squeeze=False)
    colours = plt.get_cmap("tab10")
    for index, (agent, runs) in enumerate(by_agent.items()):
        length = min(r.trials for r in runs)
        # Early trials average over the trials so far.
        seen = np.minimum(np.arange(1, length + 1), CURVE_WINDOW)
        curves = [np.array([100.0 * success_last(r.success[:length], CURVE_WINDOW) / seen for r in runs])]
        if panels == 2:
            curves.append(np.array([trailing_sum(r.returns[:length], CURVE_WINDOW) / seen for r in runs]))
        for ax, curve in zip(axes[:, 0], curves):
            trials = np.arange(1, length + 1)
            colour = colours(index % 10)
            ax.plot(trials, curve.mean(axis=0), color=colour, lw=1.4, label=f"{agent} ({len(runs)} seeds)")
            if len(runs) > 1:
                low, high = bootstrap_band(curve)
                ax.fill_between(trials, low, high, color=colour, alpha=0.18)
    axes[0, 0].set_ylabel(f"success in last {CURVE_WINDOW} trials (%)")
    axes[0, 0].set_ylim(0, 100)
    for level in (50, 80):
        axes[0, 0].axhline(level, color="grey", lw=0.6, ls=":")
    if panels == 2:
        axes[1, 0].set_ylabel(f"return, mean of last {CURVE_WINDOW}")
        axes[1, 0].axhline(task.reward_threshold, color="k", lw=0.8, ls="--", label="registry threshold")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    axes[-1, 0].set_xlabel("trials")
    axes[0, 0].set_title(f"{task.name}: mean over seeds, 95 % bootstrap band")
    path = Path(out_dir) / task.name / "curves.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path


def report(results: dict[str, list[SeedResult]], out_dir: str | Path) -> dict[str, list[AgentSummary]]:
    """Tables and figure of every task in `results`; returns the summaries by task."""
    summaries = {}
    for name, task_results in results.items():
        if not task_results:
            continue
        task = compare_task(name)
        summaries[name] = summarise(task, task_results)
        write_tables(task, summaries[name], out_dir, software_differences(task_results))
        plot_comparison(task, task_results, out_dir)
    return summaries
