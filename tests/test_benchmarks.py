"""The benchmark scripts still run against the current code (tiny sizes; nothing is timed here)."""

import importlib.util
import sys
from pathlib import Path

import gymnasium as gym

import issrl

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_learner_step_benchmark_runs():
    bench = load("learner_step")
    assert bench.time_steps(bench.filled_agent(1_000), steps=20, seed=0) > 0.0
    assert bench.mountain_car_step_us(steps=20, seed=0) > 0.0


def test_env_speed_benchmark_runs_every_observation_mode():
    bench = load("env_speed")
    for mode in ("geometric", "image", "pixels"):
        env = gym.make(issrl.SOCCER_ENV_ID, observation_mode=mode).unwrapped
        assert bench.steps_per_second(env, steps=20, seed=0) > 0.0


def test_run_split_benchmark_runs():
    bench = load("run_split")
    env_s, learner_s, steps = bench.split("iss", "easy", trials=2, seed=0)
    assert env_s > 0.0 and learner_s > 0.0 and steps > 0


def test_play_memory_benchmark_measures_a_child_process():
    code, peak = load("play_memory")._issrl("--version")
    assert code == 0 and peak > 0


def test_soak_benchmark_runs(tmp_path):
    bench = load("soak")
    rows = bench.soak("iss", "easy", trials=4, every=2)
    assert [r["trials"] for r in rows] == [2, 4] and all(r["resident_mb"] > 0 for r in rows)
    bench.plot(rows, tmp_path / "soak.png", "tiny")
    assert (tmp_path / "soak.png").exists()


def test_time_left_benchmark_by_hand():
    bench = load("time_left")
    assert bench.errors_by_band([2.0] * 40, "pace")[1:] == [0.0] * 4  # a steady pace: exact
    # Ten trials of 1 s, then ten of 3 s, by the mean pace: after 5 trials (the first band) 1 x 15
    # = 15 s are guessed and 5 + 30 = 35 s are left.
    assert abs(bench.errors_by_band([1.0] * 10 + [3.0] * 10, "mean")[0] - 20 / 35) < 1e-12


def test_cli_start_benchmark_measures_a_child_process():
    wall, memory = load("cli_start").measure([sys.executable, "-m", "issrl.cli", "--version"], repeats=1)
    assert wall > 0.0 and memory > 0.0
