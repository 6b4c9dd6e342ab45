"""`issrl compare`: agents side by side on the same tasks, seeds and trial budgets, in parallel.

Over 400 lines: one seed's job with its checkpoints and result file, and the sweep over jobs on its
two backends, which share the stop request and the result files' checks.

Each (task, agent, seed) is one job: build the task and the learner (`contenders`), train for the
budget, and write `{out}/{task}/{agent}/seed{n}.json` atomically the moment it finishes, with the
run's setup (`contenders.run_setup`: the task's environment, the learner's class and settings). A
rerun finds the finished files and skips them, so a failed or killed worker loses only the seed it
was running; a file whose setup is not what the agent's name builds now is refused, naming what
differs. Jobs run in parallel processes through joblib on this machine, or on a Ray cluster with
`backend="ray"` (one Ray task a job, on a new local Ray instance or the cluster named by
`ray_address` or `RAY_ADDRESS`), so a sweep that outgrows one machine runs unchanged on a cluster;
results come back to this process, which writes any file a remote worker could not.

Ctrl-C or SIGTERM stops a comparison between two trials (`issrl.interrupts`): no new job starts,
each running seed stops after its trial in progress and, if its learner keeps a checkpoint
(`resumable`: the paper's learner, tile coding, fitted Q iteration, the controllers), saves it
beside its result as `seed{n}.checkpoint/`, from which the same command continues it exactly.
DQN keeps none and starts its seed again. The request reaches the workers as a signal of their
own (Ctrl-C in a terminal signals them all) or through a stop file in `out_dir` that this
process writes the moment it is asked to stop.
"""

from __future__ import annotations

import os
import platform
import shutil
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

import issrl
from issrl import interrupts
from issrl.experiments.contenders import CompareTask, build_learner, check_agents, compare_task, run_setup, setting_defaults
from issrl.persistence import read_json, read_npz, write_json, write_npz

__all__ = [
    "BACKENDS", "FORMAT", "SeedResult", "Stopped", "checkpoint_path", "result_path", "run_comparison", "run_seed",
    "running_path",
]

FORMAT = "issrl.compare.SeedResult/1"
"""Tag of a per-seed result file; a file without it is refused."""

CHECKPOINT_FORMAT = "issrl.compare.Checkpoint/1"

BACKENDS = ("joblib", "ray")

SOFTWARE = ("numpy", "scipy", "gymnasium", "pymunk", "scikit-learn", "stable-baselines3", "torch")
"""The libraries whose versions a result records (`software_versions`): those a run's numbers go
through. The same code gave DQN other results on other builds of these libraries
(docs/research-log.md, "`paper` over 10 seeds, beside DQN")."""


def software_versions() -> dict[str, str]:
    """Python's version and that of each installed library of `SOFTWARE`, by name."""
    found = {"python": platform.python_version()}
    for name in SOFTWARE:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return found


def _combined(then: dict[str, str], now: dict[str, str]) -> dict[str, str]:
    """The software of a run resumed under other versions: each version that changed as "then, then now".

    >>> _combined({"numpy": "2.4.5", "python": "3.11.7"}, {"numpy": "2.4.6", "python": "3.11.7"})
    {'numpy': '2.4.5, then 2.4.6', 'python': '3.11.7'}
    """
    names = [*then, *(name for name in now if name not in then)]
    return {name: then.get(name, "not installed") if then.get(name) == now.get(name)
            else f"{then.get(name, 'not installed')}, then {now.get(name, 'not installed')}" for name in names}


@dataclass(frozen=True)
class SeedResult:
    """One agent's run on one task for one seed: per-trial outcomes and what the run cost."""

    task: str
    agent: str
    seed: int
    size: int
    """States (tabular learners, the paper's learner) or parameters (function approximators)."""
    size_unit: str
    env_steps: int
    wall_time_s: float
    success: np.ndarray
    steps: np.ndarray
    returns: np.ndarray
    setup: dict[str, Any] | None = None
    """What produced it (`contenders.run_setup`): the task's environment and the learner's class
    and settings; None in files written before results recorded it."""
    software: dict[str, str] | None = None
    """The versions it ran on (`software_versions`; a seed resumed under others names both); None
    in files written before results recorded them. Unlike `setup`, never a reason to refuse it."""

    @property
    def trials(self) -> int:
        return len(self.success)

    def to_document(self) -> dict[str, Any]:
        return {
            "format": FORMAT, "issrl_version": issrl.__version__, "task": self.task, "agent": self.agent,
            "seed": self.seed, "trials": self.trials, "size": self.size, "size_unit": self.size_unit,
            "env_steps": self.env_steps, "wall_time_s": self.wall_time_s, "success": self.success.astype(int).tolist(),
            "steps": self.steps.tolist(), "returns": self.returns.tolist(), "setup": self.setup,
            "software": self.software,
        }

    @classmethod
    def from_document(cls, document: Any, source: str) -> SeedResult:
        """Parse a result document, naming `source` and the problem when it is malformed."""
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            raise ValueError(f"{source} is not an issrl comparison result (format {FORMAT!r})")
        try:
            result = cls(
                task=str(document["task"]), agent=str(document["agent"]), seed=int(document["seed"]),
                size=int(document["size"]), size_unit=str(document["size_unit"]), env_steps=int(document["env_steps"]),
                wall_time_s=float(document["wall_time_s"]), success=np.array(document["success"], dtype=bool),
                steps=np.array(document["steps"], dtype=np.int64), returns=np.array(document["returns"], dtype=np.float64),
                setup=document.get("setup"), software=_software(document.get("software"), source),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{source} is not a valid comparison result: {exc!r}") from None
        lengths = {len(result.success), len(result.steps), len(result.returns), int(document.get("trials", -1))}
        if len(lengths) != 1:
            raise ValueError(f"{source} is not a valid comparison result: per-trial lists of unequal lengths")
        return result


@dataclass(frozen=True)
class Stopped:
    """A seed an interrupt stopped before its budget: after how many trials, and whether a
    checkpoint holds them (False: its learner keeps none, and the seed starts again)."""

    task: str
    agent: str
    seed: int
    trials: int
    checkpoint: bool


def _software(found: Any, source: str) -> dict[str, str] | None:
    """A document's `software` record, checked: library names to version strings, or None."""
    if found is None:
        return None
    if not isinstance(found, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in found.items()):
        raise ValueError(f"{source} has a malformed software record: {found!r}")
    return dict(found)


def result_path(out_dir: str | Path, task: str, agent: str, seed: int) -> Path:
    """Where the result of one (task, agent, seed) lives."""
    return Path(out_dir) / task / agent / f"seed{seed}.json"


def checkpoint_path(out_dir: str | Path, task: str, agent: str, seed: int) -> Path:
    """The folder of an interrupted seed's checkpoint, beside where its result will be."""
    return result_path(out_dir, task, agent, seed).with_suffix(".checkpoint")


def running_path(out_dir: str | Path, task: str, agent: str, seed: int) -> Path:
    """The mark of a seed whose trials are running, beside where its result will be (removed when
    its worker finishes or stops)."""
    return result_path(out_dir, task, agent, seed).with_suffix(".running")


def read_result(path: str | Path) -> SeedResult:
    return SeedResult.from_document(read_json(path), str(path))


@dataclass
class _Progress:
    """The trials of one seed so far, across interrupted runs of it."""

    success: list[bool]
    steps: list[int]
    returns: list[float]
    size: int = 0
    wall_time_s: float = 0.0
    software: dict[str, str] | None = None
    """What the trials so far ran on (`SeedResult.software`); None in checkpoints from before."""


def _save_checkpoint(folder: Path, learner: Any, progress: _Progress, setup: dict[str, Any]) -> None:
    """The learner's state, then the document naming it (trial counts in both must agree)."""
    arrays, document = learner.learned_state()
    trials = len(progress.success)
    write_npz(folder / "learner.npz", {**arrays, "checkpoint_trials": np.array(trials)})
    write_json(folder / "checkpoint.json", {
        "format": CHECKPOINT_FORMAT, "issrl_version": issrl.__version__, "trials": trials, "learner": document,
        "success": progress.success, "steps": progress.steps, "returns": progress.returns, "size": progress.size,
        "wall_time_s": progress.wall_time_s, "setup": setup, "software": progress.software,
    })


def _load_checkpoint(folder: Path, learner: Any, setup: dict[str, Any], defaults: dict[str, Any]) -> _Progress:
    document = read_json(folder / "checkpoint.json")
    arrays = read_npz(folder / "learner.npz")
    if not isinstance(document, dict) or document.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{folder} is not an issrl comparison checkpoint (format {CHECKPOINT_FORMAT!r})")
    _check_setup(folder, document.get("setup"), setup, defaults)
    trials = int(document["trials"])
    if int(arrays.pop("checkpoint_trials", -1)) != trials or len(document["success"]) != trials:
        raise ValueError(f"{folder} is an inconsistent checkpoint (its files disagree on the trials); remove it")
    learner.restore_learned_state(arrays, document["learner"])
    if learner.trials_done_ != trials:
        raise ValueError(f"{folder} is an inconsistent checkpoint: {learner.trials_done_} trials learned, {trials} logged")
    return _Progress([bool(x) for x in document["success"]], [int(x) for x in document["steps"]],
                     [float(x) for x in document["returns"]], int(document["size"]), float(document["wall_time_s"]),
                     _software(document.get("software"), str(folder)))


def run_seed(
    task_name: str, agent: str, seed: int, trials: int, out_dir: str | Path, stop_file: str | None = None
) -> SeedResult | Stopped:
    """Run one agent on one task for one seed, or read its finished result.

    An existing result with another trial budget, or made with other settings (the agent's name
    now builds another learner: `contenders.run_setup`), is an error (choose another `out_dir`);
    so is a checkpoint made with other settings. A seed interrupted before continues from its
    checkpoint. Asked to stop (a signal, within `issrl.interrupts.deferred_interrupts()`, or the
    file `stop_file` existing), it stops after the trial in progress, saves a checkpoint if its
    learner is `resumable`, and returns `Stopped`.
    """
    path = result_path(out_dir, task_name, agent, seed)
    task = compare_task(task_name)
    env = task.make_env()
    try:
        setup, defaults = run_setup(agent, task, env), setting_defaults(agent, task, env)
        if path.exists():
            result = read_result(path)
            if result.trials != trials:
                raise ValueError(f"{path} holds {result.trials} trials, not {trials}; choose another output folder")
            _check_setup(path, result.setup, setup, defaults)
            return result

        def stopping() -> bool:
            return interrupts.requested() is not None or (stop_file is not None and os.path.exists(stop_file))

        checkpoint = checkpoint_path(out_dir, task_name, agent, seed)
        learner = build_learner(agent, task, env, seed)
        resumable = getattr(learner, "resumable", False)
        running_on = software_versions()
        progress = _Progress([], [], [], software=running_on)
        if resumable and checkpoint.exists():
            progress = _load_checkpoint(checkpoint, learner, setup, defaults)
            progress.software = None if progress.software is None else _combined(progress.software, running_on)
        if len(progress.success) > trials:
            raise ValueError(f"{checkpoint} holds {len(progress.success)} trials, more than {trials}; choose another output folder")
        resumed_at = len(progress.success)
        if resumed_at < trials and not stopping():
            started = time.perf_counter()
            running = running_path(out_dir, task_name, agent, seed)
            write_json(running, {"pid": os.getpid(), "trials done": resumed_at, "trials": trials})
            try:
                log = learner.train(env, trials - resumed_at, callback=lambda trial, row: not stopping())
            finally:
                running.unlink(missing_ok=True)
            progress.wall_time_s += time.perf_counter() - started
            progress.success += [bool(x) for x in log.success]
            progress.steps += [int(x) for x in log.steps]
            progress.returns += [float(x) for x in log.env_return]
            if len(log):
                progress.size = int(log.n_states[-1])
    finally:
        env.close()
    done = len(progress.success)
    if done < trials:
        if resumable and done > resumed_at:
            _save_checkpoint(checkpoint, learner, progress, setup)
        return Stopped(task_name, agent, seed, done, resumable and done > 0)
    result = SeedResult(
        task=task_name, agent=agent, seed=seed, size=progress.size,
        size_unit=getattr(learner, "size_unit", "states"), env_steps=int(sum(progress.steps)),
        wall_time_s=round(progress.wall_time_s, 3), success=np.array(progress.success, dtype=bool),
        steps=np.array(progress.steps, dtype=np.int64), returns=np.array(progress.returns, dtype=np.float64),
        setup=setup, software=progress.software,
    )
    write_json(path, result.to_document())
    shutil.rmtree(checkpoint, ignore_errors=True)
    return result


def _check_setup(source: Path, found: dict[str, Any] | None, wanted: dict[str, Any], defaults: dict[str, Any]) -> None:
    """Refuse a result or checkpoint at `source` that another setup produced, naming what differs.
    A setting `found` does not record and `wanted` has at its default (`defaults`,
    `contenders.setting_defaults`) is an option added since, not a difference."""
    if found is None:
        raise ValueError(f"{source} does not record the settings that produced it (written by an older issrl); "
                         "choose another output folder")
    if found != wanted:
        differ = [(key, then, now) for key, then, now in _differences(found, wanted)
                  if not (then is _ABSENT and _at(defaults, key) == now)]
        if not differ:
            return
        shown = "; ".join(f"{key}: {'not recorded' if then is _ABSENT else repr(then)} then, {now!r} now"
                          for key, then, now in differ[:3])
        more = f" (and {len(differ) - 3} more)" if len(differ) > 3 else ""
        raise ValueError(f"{source} was made with other settings ({shown}{more}); choose another output folder")


_ABSENT = object()
"""A key one document has and the other does not (`_differences`)."""


def _differences(then: Any, now: Any, key: str = "") -> list[tuple[str, Any, Any]]:
    """The dotted keys at which two JSON documents differ, with the two values (`_ABSENT` where a
    document lacks the key)."""
    if isinstance(then, dict) and isinstance(now, dict):
        found = []
        for name in sorted(set(then) | set(now)):
            found += _differences(then.get(name, _ABSENT), now.get(name, _ABSENT), f"{key}.{name}" if key else name)
        return found
    return [] if then == now else [(key, then, now)]


def _at(document: Any, key: str) -> Any:
    """The value at a dotted key of a JSON document, `_ABSENT` if there is none."""
    for name in key.split("."):
        if not isinstance(document, dict) or name not in document:
            return _ABSENT
        document = document[name]
    return document


def _worker_seed(*job: Any) -> SeedResult | Stopped:
    """`run_seed` in a worker process, which stops at a safe point on a signal of its own."""
    with interrupts.deferred_interrupts():
        return run_seed(*job)


def _on_joblib(
    jobs: list[tuple[str, str, int, int]], out_dir: str | Path, n_jobs: int, stop_file: Path
) -> Iterator[SeedResult | Stopped]:
    import joblib

    parallel = joblib.Parallel(n_jobs=n_jobs, return_as="generator_unordered")
    # Jobs are handed out lazily: once the stop file exists, no more start.
    yield from parallel(joblib.delayed(_worker_seed)(*job, str(out_dir), str(stop_file))
                        for job in jobs if not stop_file.exists())


def _on_ray(
    jobs: list[tuple[str, str, int, int]], out_dir: str | Path, n_jobs: int, ray_address: str | None, stop_file: Path
) -> Iterator[SeedResult | Stopped]:
    """Ray tasks of one CPU each, at most `n_jobs` in flight (-1: as many as the cluster takes)."""
    try:
        import ray
    except ImportError:
        raise ImportError('the ray backend needs Ray: pip install "issrl[ray]"') from None
    started_here = not ray.is_initialized()
    if started_here:
        # None: the cluster named by RAY_ADDRESS, or else a new local instance.
        ray.init(address=ray_address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(run_seed)
        limit = len(jobs) if n_jobs < 1 else n_jobs
        waiting, running = list(jobs), []
        while running or (waiting and not stop_file.exists()):
            while waiting and len(running) < limit and not stop_file.exists():
                running.append(remote.remote(*waiting.pop(0), str(out_dir), str(stop_file)))
            # A timeout, so that a stop request is seen while every running seed is busy.
            finished, running = ray.wait(running, num_returns=1, timeout=1.0)
            if finished:
                yield ray.get(finished[0])
    finally:
        if started_here:
            ray.shutdown()


def run_comparison(
    tasks: Sequence[str],
    agents: Sequence[str] | None,
    seeds: Sequence[int],
    out_dir: str | Path,
    trials: int | None = None,
    n_jobs: int = -1,
    backend: str = "joblib",
    ray_address: str | None = None,
    on_result: Callable[[SeedResult], None] | None = None,
    on_jobs: Callable[[int], None] | None = None,
) -> dict[str, list[SeedResult]]:
    """Run (or reuse) every (task, agent, seed) and return the results by task.

    Args:
        tasks: names in `contenders.TASKS`, or registered Gymnasium ids (`contenders.compare_task`).
        agents: agent names, each run on every task that offers it; None: every task's own list.
        seeds: the run seeds, the same for every agent.
        out_dir: folder of the per-seed result files.
        trials: budget of every task; None: each task's default.
        n_jobs: parallel jobs (-1: all cores, or all of the Ray cluster's).
        backend: "joblib" (processes on this machine) or "ray".
        ray_address: the Ray cluster to join (None: RAY_ADDRESS, or a new local instance).
        on_result: called in this process with each result as it arrives (progress bars).
        on_jobs: called once, before any runs, with the number of (task, agent, seed) jobs.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend={backend!r} is not one of {list(BACKENDS)}")
    if trials is not None and (not isinstance(trials, int) or isinstance(trials, bool) or trials < 1):
        raise ValueError(f"trials={trials!r} must be a positive integer")
    if not seeds:
        raise ValueError("seeds must name at least one seed")
    jobs: list[tuple[str, str, int, int]] = []
    for name in tasks:
        task: CompareTask = compare_task(name)
        chosen = task.agents if agents is None else tuple(a for a in agents if a in task.agents)
        if agents is not None and not chosen:
            check_agents(task, tuple(agents))
        if "dqn" in chosen or "ppo" in chosen:
            from issrl.baselines.sb3_trials import require_sb3

            require_sb3()
        budget = task.trials if trials is None else trials
        jobs += [(name, agent, int(seed), budget) for agent in chosen for seed in seeds]
    if on_jobs is not None:
        on_jobs(len(jobs))
    results: dict[str, list[SeedResult]] = {name: [] for name in tasks}
    stopped: list[Stopped] = []
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    stop_file = Path(out_dir) / f".stop-{os.getpid()}"
    stop_file.unlink(missing_ok=True)
    try:
        with interrupts.on_request(lambda _: stop_file.touch()):
            if backend == "joblib":
                arriving = _on_joblib(jobs, out_dir, n_jobs, stop_file)
            else:
                arriving = _on_ray(jobs, out_dir, n_jobs, ray_address, stop_file)
            for result in arriving:
                if isinstance(result, Stopped):
                    stopped.append(result)
                    continue
                path = result_path(out_dir, result.task, result.agent, result.seed)
                if not path.exists():  # a cluster worker wrote it on its own machine
                    write_json(path, result.to_document())
                results[result.task].append(result)
                if on_result is not None:
                    on_result(result)
    finally:
        stop_file.unlink(missing_ok=True)
    finished = sum(len(found) for found in results.values())
    if finished < len(jobs):
        held = [f"{s.task}/{s.agent} seed {s.seed} at trial {s.trials}"
                + (" (checkpoint saved)" if s.checkpoint else f" ({s.agent} keeps no checkpoint: it starts again)")
                for s in stopped if s.trials]
        raise interrupts.ComparisonInterrupted(Path(out_dir), finished, len(jobs), held, interrupts.requested())
    order = {(task, agent, seed): i for i, (task, agent, seed, _) in enumerate(jobs)}
    for name in results:
        results[name].sort(key=lambda r: order[(r.task, r.agent, r.seed)])
    return results
