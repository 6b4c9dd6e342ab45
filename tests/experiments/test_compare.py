"""`issrl compare`: per-seed results on disk, reruns that skip them, the report, joblib and Ray."""

import dataclasses
import importlib.util
import json
import math

import numpy as np
import pytest
from PIL import Image

from issrl.cli import main
from issrl.experiments.compare import SeedResult, read_result, result_path, run_comparison, software_versions
from issrl.experiments.compare_report import (
    Quartiles,
    episodes_to_threshold,
    headline,
    report,
    software_differences,
    summarise,
    trials_to_success,
    write_tables,
)
from issrl.experiments import contenders
from issrl.experiments.config import DEFAULT_LEARNER, REAL_ROBOT_LEARNER
from issrl.experiments.contenders import TASKS, build_learner, run_setup
from issrl.learner import LEARNERS, ISSConfig, named_learner
from issrl.presets import task_facts
from issrl.persistence import write_json


def _result(agent, seed, success, task="soccer-easy", returns=None):
    success = np.asarray(success, dtype=bool)
    returns = success.astype(float) if returns is None else np.asarray(returns, dtype=float)
    return SeedResult(task, agent, seed, 10, "states", 5 * len(success), 1.0, success, np.full(len(success), 5), returns)


def test_trials_to_a_success_rate_by_hand():
    success = np.array([0] * 10 + [1] * 30)
    assert trials_to_success(success, 0.5) == 20.0  # 10 successes in the last 20 after trial 20
    assert trials_to_success(success, 0.8) == 26.0  # 16 after trial 26
    assert trials_to_success(np.zeros(50), 0.5) == math.inf


def test_episodes_to_the_reward_threshold_need_a_full_window():
    returns = np.array([-200.0, -90.0, -90.0, -90.0])
    assert episodes_to_threshold(returns, -100.0, window=3) == 4.0  # (-90 * 3) at episodes 2-4
    assert episodes_to_threshold(returns, -100.0, window=5) == math.inf


def test_quartiles_report_not_reached_honestly():
    quartiles = Quartiles.of([100, 200, math.inf, math.inf])
    assert quartiles.median == 200 and quartiles.q75 == math.inf and quartiles.reached == 2
    assert quartiles.text() == "200 [100, not reached] (2/4)"
    assert Quartiles.of([math.inf, math.inf]).text() == "not reached (0/2)"


def test_summary_ratio_and_ceiling_by_hand():
    task = TASKS["soccer-easy"]
    fast = [1] * 40
    slow = [0] * 20 + [1] * 20
    results = [_result("iss-faithful", s, fast) for s in (0, 1)] + [_result("grid319", s, slow) for s in (0, 1)]
    results += [_result("scripted", s, [1] * 40) for s in (0, 1)]
    results += [_result("reactive", s, [0, 1] * 20) for s in (0, 1)]
    rows = {row.agent: row for row in summarise(task, results)}
    assert rows["iss-faithful"].to_80.median == 16 and rows["grid319"].to_80.median == 36
    assert rows["grid319"].end_success == pytest.approx(0.5) and rows["grid319"].of_scripted == pytest.approx(0.5)
    # One value over seeds: its median, and an interval of the mean that holds it alone.
    assert rows["grid319"].end_success_median == pytest.approx(0.5)
    assert rows["grid319"].end_success_interval == pytest.approx((0.5, 0.5))
    assert rows["grid319"].of_reactive == pytest.approx(1.0) and rows["iss-faithful"].of_reactive == pytest.approx(2.0)
    top = headline(list(rows.values()))
    # The reactive controller learns nothing: it is a ceiling, not the best baseline.
    assert top["best_baseline"] == "grid319" and top["ratio_to_80"] == pytest.approx(16 / 36)
    assert top["of_scripted"] == pytest.approx(1.0) and top["of_reactive"] == pytest.approx(2.0)
    # With the default learner among the rows, the headline is the default's, not the best row's.
    results += [_result(DEFAULT_LEARNER, s, slow) for s in (0, 1)]
    top = headline(summarise(task, results))
    assert top["learner"] == DEFAULT_LEARNER and top["ratio_to_80"] == pytest.approx(1.0)


def test_on_a_gym_task_the_headline_is_the_defaults_not_the_best_named_learner():
    task = TASKS["MountainCar-v0"]
    fast, slow = [0] * 16 + [1] * 24, [0] * 20 + [1] * 20
    results = [_result("iss-faithful", s, fast, task=task.name) for s in (0, 1)]
    results += [_result("iss", s, slow, task=task.name) for s in (0, 1)]
    results += [_result("tilecoding", s, slow, task=task.name) for s in (0, 1)]
    top = headline(summarise(task, results))
    assert task.default_learner == "iss"
    assert top["learner"] == "iss" and top["ratio_to_80"] == pytest.approx(1.0)


def test_a_named_learner_is_the_same_configuration_on_every_task_with_the_task_s_facts():
    for name in LEARNERS:
        configs = set()
        for task in TASKS.values():
            env = task.make_env()
            agent = build_learner(name, task, env, seed=0)
            env.close()
            configs.add(agent.config)
            assert agent.task == task.facts
        assert configs == {named_learner(name)}, name
    assert build_learner("iss", TASKS["MountainCar-v0"], TASKS["MountainCar-v0"].make_env(), 0).config == ISSConfig()
    assert TASKS["soccer-real-paper"].facts == task_facts("real-robot") and TASKS["soccer-easy"].facts == task_facts()
    assert TASKS["soccer-real-paper"].default_learner == REAL_ROBOT_LEARNER


def test_the_tabular_baselines_are_the_learner_s_loop_over_a_fixed_grid():
    task = TASKS["soccer-easy"]
    env = task.make_env()
    agent = build_learner("grid319", task, env, seed=0)
    env.close()
    config = agent.config
    assert type(config.states.partition).__name__ == "Grid319" and not agent.resumable
    assert (config.values.rewards.gamma, config.values.rewards.failure, config.actions.epsilon) == (0.95, -1.0, 0.1)


def test_the_end_success_interval_is_a_bootstrap_of_the_seeds_mean_by_hand():
    # Two seeds ending at 0 and at 1 (of the last 200): mean 0.5; resampled means are 0, 0.5 or 1,
    # a quarter of draws each at the ends, so the 95 % interval spans [0, 1]; median 0.5.
    task = TASKS["soccer-easy"]
    results = [_result("grid319", 0, [0] * 200), _result("grid319", 1, [1] * 200)]
    row = summarise(task, results)[0]
    assert row.end_success == 0.5 and row.end_success_median == 0.5 and row.end_success_interval == (0.0, 1.0)


def test_result_files_round_trip_and_corrupt_ones_are_named(tmp_path):
    result = _result("grid319", 3, [0, 1, 1])
    path = tmp_path / "r.json"
    write_json(path, result.to_document())
    again = read_result(path)
    assert again.agent == "grid319" and again.success.tolist() == [False, True, True]
    document = result.to_document()
    document["steps"] = [1]
    write_json(path, document)
    with pytest.raises(ValueError, match="unequal lengths"):
        read_result(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="r.json"):
        read_result(path)


def test_tiny_sweep_through_joblib_writes_results_table_and_figure(tmp_path):
    results = run_comparison(["soccer-easy"], ["grid319", "scripted"], [0, 1], tmp_path, trials=3, n_jobs=2)
    ran = [(r.agent, r.seed) for r in results["soccer-easy"]]
    assert ran == [("grid319", 0), ("grid319", 1), ("scripted", 0), ("scripted", 1)]
    files = [result_path(tmp_path, "soccer-easy", a, s) for a in ("grid319", "scripted") for s in (0, 1)]
    assert all(f.exists() for f in files)
    report(results, tmp_path)
    table = (tmp_path / "soccer-easy" / "table.md").read_text()
    assert "| grid319 |" in table and "| scripted |" in table and "2 seeds x 3 trials" in table
    assert "success, last 3: mean" in table  # a run shorter than the task's end window: all its trials
    assert (tmp_path / "soccer-easy" / "table.csv").read_text().startswith("task,agent,seeds,trials,to50_median")
    with Image.open(tmp_path / "soccer-easy" / "curves.png") as png:
        assert png.format == "PNG"

    # A rerun after a lost seed runs only that seed; the finished ones are read, not rerun.
    stamps = {f: f.stat().st_mtime_ns for f in files}
    files[1].unlink()
    counted = []
    again = run_comparison(["soccer-easy"], ["grid319", "scripted"], [0, 1], tmp_path, trials=3, n_jobs=1,
                           on_jobs=counted.append)
    assert counted == [4]  # told before any run: the progress bar's total
    assert files[1].exists()
    assert all(f.stat().st_mtime_ns == stamps[f] for f in files if f != files[1])
    assert [r.success.tolist() for r in again["soccer-easy"]] == [r.success.tolist() for r in results["soccer-easy"]]


def test_a_result_records_the_library_versions_it_ran_on_and_a_table_names_those_that_differ(tmp_path):
    result = run_comparison(["soccer-easy"], ["scripted"], [0], tmp_path, trials=2, n_jobs=1)["soccer-easy"][0]
    assert result.software == software_versions() and {"python", "numpy", "gymnasium", "pymunk"} <= set(result.software)
    assert read_result(result_path(tmp_path, "soccer-easy", "scripted", 0)).software == result.software
    software = {"python": "3.11", "torch": "2.13.0"}
    same = [dataclasses.replace(_result("dqn", s, [0, 1]), software=software) for s in (0, 1)]
    assert software_differences(same) == []
    other = dataclasses.replace(_result("dqn", 2, [1, 1]), software={"python": "3.11", "torch": "2.12.0"})
    older = _result("grid319", 0, [1, 0])  # a file from before results recorded versions
    assert software_differences([*same, other, older]) == [
        "No library versions recorded (results written before issrl recorded them): grid319 0.",
        "torch differs between these results: 2.12.0 (dqn 2); 2.13.0 (dqn 0 1).",
    ]
    task = TASKS["soccer-easy"]
    write_tables(task, summarise(task, [*same, other]), tmp_path, software_differences([*same, other]))
    assert (tmp_path / "soccer-easy" / "table.md").read_text().endswith(
        "\ntorch differs between these results: 2.12.0 (dqn 2); 2.13.0 (dqn 0 1).\n")
    document = {**same[0].to_document(), "software": {"torch": 2}}
    write_json(tmp_path / "bad.json", document)
    with pytest.raises(ValueError, match="malformed software record"):
        read_result(tmp_path / "bad.json")


def test_fitted_q_runs_through_joblib_with_its_refits_counted(tmp_path):
    # Ten MountainCar episodes: one refit (every 10 trials), so the trees exist and are counted.
    results = run_comparison(["MountainCar-v0"], ["fqi"], [0, 1], tmp_path, trials=10, n_jobs=2)
    runs = results["MountainCar-v0"]
    assert [r.seed for r in runs] == [0, 1] and all(r.size > 0 and r.size_unit == "parameters" for r in runs)


def test_another_budget_in_the_same_folder_is_refused(tmp_path):
    run_comparison(["MountainCar-v0"], ["tilecoding"], [0], tmp_path, trials=2, n_jobs=1)
    with pytest.raises(ValueError, match="holds 2 trials, not 3"):
        run_comparison(["MountainCar-v0"], ["tilecoding"], [0], tmp_path, trials=3, n_jobs=1)


def test_every_run_s_setup_is_json_data_that_names_the_learner_s_settings():
    for task in TASKS.values():
        env = task.make_env()
        for agent in task.agents:
            if agent == "dqn" and importlib.util.find_spec("stable_baselines3") is None:
                continue
            setup = run_setup(agent, task, env)
            assert json.loads(json.dumps(setup, allow_nan=False)) == setup, (task.name, agent)
            assert setup["task"]["env_id"] == task.env_id and setup["agent"] == agent
        env.close()
    env = TASKS["MountainCar-v0"].make_env()
    assert run_setup("iss", TASKS["MountainCar-v0"], env)["learner"]["config"]["states"]["split_by"] == [
        "motion", "reward", "value", "tie"]
    tiles = run_setup("tilecoding", TASKS["MountainCar-v0"], env)["learner"]
    assert (tiles["class"], tiles["gamma"], tiles["step_size"], tiles["coder"]["tilings"]) == ("SarsaLambdaAgent", 1.0, 0.5, 8)


def test_a_result_made_with_other_settings_is_refused_by_name(tmp_path, monkeypatch):
    # The same agent name, new defaults: the old result is not read as the new learner's.
    run_comparison(["MountainCar-v0"], ["iss"], [0], tmp_path, trials=1, n_jobs=1)
    changed = named_learner("iss", {"values": {"alpha": 0.5, "rewards": {"gamma": 0.8}}})
    monkeypatch.setattr(contenders, "named_learner", lambda name: changed)
    with pytest.raises(ValueError, match=r"seed0.json was made with other settings \(learner.config.values.alpha: 0.25 "
                                         r"then, 0.5 now; learner.config.values.rewards.gamma: 0.99 then, 0.8 now\)"):
        run_comparison(["MountainCar-v0"], ["iss"], [0], tmp_path, trials=1, n_jobs=1)
    # A file from before results recorded their settings cannot be checked, so it is not used.
    path = result_path(tmp_path, "MountainCar-v0", "iss", 0)
    document = json.loads(path.read_text())
    del document["setup"]
    write_json(path, document)
    with pytest.raises(ValueError, match="does not record the settings"):
        run_comparison(["MountainCar-v0"], ["iss"], [0], tmp_path, trials=1, n_jobs=1)


@pytest.mark.parametrize(("agent", "option", "not_default", "message"), [
    ("iss-persist-time", ("config", "states", "min_goal_share_gap"), ("states", "min_goal_share_gap", 0.5),
     "learner.config.states.min_goal_share_gap: not recorded then, 0.5 now"),
    ("tilecoding", ("epsilon",), ("failure_reward",), "learner.failure_reward: not recorded then, -1.0 now"),
])
def test_a_result_from_before_an_option_existed_is_read_while_the_option_keeps_its_default(tmp_path, monkeypatch,
                                                                                          agent, option, not_default,
                                                                                          message):
    # A file that lacks a setting (written before the option was added) is the learner of now if
    # the setting is at its default, which keeps the earlier behaviour; not if it is set otherwise.
    first = run_comparison(["soccer-easy"], [agent], [0], tmp_path, trials=1, n_jobs=1)["soccer-easy"][0]
    path = result_path(tmp_path, "soccer-easy", agent, 0)
    document = json.loads(path.read_text())

    def drop(key: tuple[str, ...]) -> None:
        settings = document["setup"]["learner"]
        for name in key[:-1]:
            settings = settings[name]
        del settings[key[-1]]
        write_json(path, document)

    drop(option)
    again = run_comparison(["soccer-easy"], [agent], [0], tmp_path, trials=1, n_jobs=1)["soccer-easy"][0]
    assert again.success.tolist() == first.success.tolist()
    if agent in LEARNERS:  # the same option, now set away from its default
        changed = named_learner(agent, {not_default[0]: {not_default[1]: not_default[2]}})
        monkeypatch.setattr(contenders, "named_learner", lambda name: changed)
    else:  # the soccer task sets tile coding's failure reward (-1) away from its constructor's (0)
        drop(not_default)
    with pytest.raises(ValueError, match=message):
        run_comparison(["soccer-easy"], [agent], [0], tmp_path, trials=1, n_jobs=1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"tasks": ["soccer-moon"]}, "task 'soccer-moon' cannot be made"), ({"agents": ["grid319"], "tasks": ["Acrobot-v1"]}, "do not run"),
     ({"backend": "mpi"}, "backend='mpi'"), ({"seeds": []}, "at least one seed"), ({"trials": 0}, "trials=0")],
)
def test_bad_requests_are_refused_by_name(tmp_path, kwargs, message):
    settings = {"tasks": ["soccer-easy"], "agents": None, "seeds": [0], "out_dir": tmp_path, "trials": 2, **kwargs}
    with pytest.raises(ValueError, match=message):
        run_comparison(**settings)


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason='the Ray extra is not installed: pip install "issrl[ray]"')
def test_tiny_sweep_on_a_local_ray_instance(tmp_path):
    results = run_comparison(
        ["MountainCar-v0"], ["iss", "tilecoding", "fqi"], [0, 1], tmp_path, trials=2, n_jobs=2, backend="ray"
    )
    assert len(results["MountainCar-v0"]) == 6
    report(results, tmp_path)
    assert (tmp_path / "MountainCar-v0" / "table.md").exists()
    # The same seeds through joblib give the same runs: the backend changes where, not what.
    local = run_comparison(["MountainCar-v0"], ["iss", "tilecoding", "fqi"], [0, 1], tmp_path / "joblib", trials=2, n_jobs=2)
    assert [r.steps.tolist() for r in local["MountainCar-v0"]] == [r.steps.tolist() for r in results["MountainCar-v0"]]


def test_cli_compare_prints_and_writes_the_table(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "--tasks", "soccer-easy", "--agents", "iss-faithful", "scripted", "--seeds", "0", "--trials", "2",
            "--jobs", "1", "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "iss-faithful" in printed and "scripted" in printed
    assert (out / "soccer-easy" / "table.md").exists() and (out / "soccer-easy" / "curves.png").exists()


def test_a_table_of_learners_only_says_it_has_no_baseline(tmp_path):
    # The ablation's tables hold the learner's configurations and a ceiling, no baseline.
    task = TASKS["soccer-easy"]
    results = [_result("iss", s, [1] * 40) for s in (0, 1)] + [_result("reactive", s, [1] * 40) for s in (0, 1)]
    markdown, _ = write_tables(task, summarise(task, results), tmp_path)
    text = markdown.read_text(encoding="utf-8")
    assert "Learner (iss): no baseline in this table" in text and "best baseline's (None)" not in text
