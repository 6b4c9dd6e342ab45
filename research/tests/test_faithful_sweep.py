"""research.faithful_sweep: a coordinate sweep of iss-faithful's thresholds."""

from issrl.experiments.config import ShootConfig
from research.faithful_sweep import main, sweep, table


def test_each_stage_varies_one_setting_about_the_best_so_far(tmp_path):
    bases = [ShootConfig(learner="iss-faithful", start=start, trials=4, snapshot_trials=()) for start in ("easy", "paper")]
    grids = {"variance_threshold": (0.2, 5.0), "eps": (0.1, 0.2)}
    best, points = sweep(bases, [0, 1], tmp_path, jobs=1, window=4, grids=grids)
    first_stage = {p.settings: p.mean for p in points[:2]}
    kept = max(first_stage, key=first_stage.get)  # the earlier on a tie, as max keeps the first
    assert best["variance_threshold"] == dict(kept)["variance_threshold"]
    # The second stage measures one new point: the base of the first stage is not run again.
    assert len(points) == 3 and dict(points[2].settings) == {**dict(kept), "eps": 0.2}
    for p in points:
        assert len(p.success) == len(p.states) == 2 and all(len(task) == 2 for task in p.success)
        assert 0.0 <= p.mean <= 1.0
    # Run folders are reused: the same sweep again gives the very same points.
    assert sweep(bases, [0, 1], tmp_path, jobs=1, window=4, grids=grids) == (best, points)
    lines = table(points, ["easy", "paper"], [0, 1]).splitlines()
    assert lines[0].startswith("| variance_threshold | eps | `easy`: success, seeds 0, 1 (%); states |")
    assert len(lines) == 5


def test_the_command_prints_the_table_and_the_best(tmp_path, capsys):
    main(["--starts", "easy", "--seeds", "0", "--trials", "2", "--jobs", "1", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert out.count("\n| ") == 6 and "best: variance_threshold=" in out
