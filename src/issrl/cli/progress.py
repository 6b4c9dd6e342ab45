"""The progress bars of the commands that run trials: one bar per run, with its time left."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn
from rich.text import Text

from issrl.experiments.pace import Pace

__all__ = ["TimeLeft", "TrialProgress"]


class TimeLeft(ProgressColumn):
    """The time left of a run at its recent pace (`issrl.experiments.pace`), once it is known."""

    def render(self, task: Any) -> Text:
        seconds = task.fields.get("left")
        if seconds is None:
            return Text("estimating", style="progress.remaining")
        seconds = int(seconds)
        return Text(f"~{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d} left", style="progress.remaining")


class TrialProgress:
    """A rich progress bar per run: trial, successes in the last 20, states, data, time left."""

    def __init__(self, console: Console) -> None:
        columns = (
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[info]}"),
            TimeLeft(),
        )
        self.progress = Progress(*columns, console=console)
        self.tasks: dict[tuple[str, int], Any] = {}
        self.recent: dict[tuple[str, int], list[bool]] = {}
        self.paces: dict[tuple[str, int], Pace] = {}

    def __enter__(self) -> TrialProgress:
        return self  # the bars appear with the first trial, so a command that fails first prints only its error

    def __exit__(self, *exc: object) -> None:
        if self.tasks:
            self.progress.stop()

    def callback(self, total: int, label: str = "") -> Any:
        """A per-trial callback drawing one bar per seed (and per `label`, e.g. a condition)."""

        def on_trial(seed: int, row: dict[str, Any]) -> None:
            key = (label, seed)
            if key not in self.tasks:
                # One plain line as well: a piped or logged run shows no bar, yet says what it runs.
                self.progress.console.print(f"{label}seed {seed}: running trials {row['trial'] + 1}-{total}")
                if not self.tasks:
                    self.progress.start()
                self.tasks[key] = self.progress.add_task(f"{label}seed {seed}", total=total, info="", left=None)
                self.recent[key] = []
                self.paces[key] = Pace()
            recent = self.recent[key]
            recent.append(bool(row["success"]))
            del recent[:-20]
            self.paces[key].update(row["wall_time_s"])
            info = f"last 20: {sum(recent):2d} | states {row['states']} | data {row['data']}"
            left = self.paces[key].time_left(total - row["trial"] - 1)
            self.progress.update(self.tasks[key], completed=row["trial"] + 1, info=info, left=left)

        return on_trial
