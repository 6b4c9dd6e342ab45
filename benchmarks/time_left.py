"""How far the progress bar's time-left estimate is from the truth, replayed from finished runs.

Usage: python benchmarks/time_left.py RUN/metrics.csv [RUN/metrics.csv ...]

Each run's per-trial wall times (`metrics.csv` of `issrl shoot`) are replayed: after every trial
k (from `issrl.experiments.pace.MIN_TRIALS` on), the estimate of the time left is set against the
time the remaining trials really took, for the progress bar's estimate (`Pace`, the recent pace)
and for the mean pace of every trial so far. Printed: per run, the median relative error of each
with 0-5 %, 5-10 %, 10-20 %, 20-50 % and 50-90 % of the trials done, and the median of those over
the runs. Wall times are the trials' own (learning and environment); what a trial costs beside
(the bar, checkpoints) is left out.
"""

from __future__ import annotations

import argparse
import csv
import statistics

from issrl.experiments.pace import MIN_TRIALS, Pace

BANDS = ((0.0, 0.05), (0.05, 0.10), (0.10, 0.20), (0.20, 0.50), (0.50, 0.90))


def errors_by_band(seconds: list[float], estimator: str = "pace") -> list[float]:
    """The median relative error of the time left in each band of `BANDS` ("pace": `Pace`;
    "mean": the mean of the trials so far)."""
    n = len(seconds)
    pace, elapsed, errors = Pace(), 0.0, []
    for k, s in enumerate(seconds[:-1], start=1):
        pace.update(s)
        elapsed += s
        actual = sum(seconds[k:])
        guess = pace.time_left(n - k) if estimator == "pace" else (elapsed / k * (n - k) if k >= MIN_TRIALS else None)
        errors.append(None if guess is None or actual <= 0 else abs(guess - actual) / actual)
    medians = []
    for low, high in BANDS:
        band = [e for k, e in enumerate(errors, start=1) if e is not None and low * n <= k < max(high * n, MIN_TRIALS + 1)]
        medians.append(statistics.median(band) if band else float("nan"))
    return medians


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("metrics", nargs="+", help="metrics.csv files of finished runs")
    args = parser.parse_args()
    bands = "   ".join(f"{int(100 * lo):2d}-{int(100 * hi):2d} %" for lo, hi in BANDS)
    print(f"{'run':40s} {'estimate':8s} trials total s   {bands}")
    found: dict[str, list[list[float]]] = {"pace": [], "mean": []}
    for path in args.metrics:
        with open(path, newline="") as handle:
            seconds = [float(row["wall_time_s"]) for row in csv.DictReader(handle)]
        name = path.rsplit("/", 2)[-2] if "/" in path else path
        for estimator in found:
            errors = errors_by_band(seconds, estimator)
            found[estimator].append(errors)
            shown = "   ".join(f"{100 * e:6.1f} %" for e in errors)
            print(f"{name[:40]:40s} {estimator:8s} {len(seconds):6d} {sum(seconds):7.1f}   {shown}")
    for estimator, rows in found.items():
        medians = [statistics.median(row[i] for row in rows) for i in range(len(BANDS))]
        print(f"{'median over ' + str(len(rows)) + ' runs':40s} {estimator:8s} {'':14s}   "
              + "   ".join(f"{100 * m:6.1f} %" for m in medians))


if __name__ == "__main__":
    main()
