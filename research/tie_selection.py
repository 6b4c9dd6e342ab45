"""Which features CartPole's first tie keeps: backward elimination, forward selection, best subset.

Backward elimination (research-log F56) against forward selection (`features_that_differ`, the
learner's since F58) and the best subset of the same size, each fitted on the record at CartPole's
first split and played alone (docs/research-log.md F58, on the records of greedy choice; since F61
the record is the one exploration makes up, on which the three mostly agree).

Each seed's learner (`ISSConfig()`) trains until its first split (`research.first_tie`); on that
record the two primitives' lines are fitted to the Manly-transformed returns (`manly_lambda`) on
three choices of features:

- "backward": dropping the least significant slope difference until every kept one differs at
  `value_split_p` (the product's choice from F56 to F58);
- "forward": `fit_tie` as the product does, from no feature adding the one with which the lines
  leave the least residual while its slope difference is significant at that level;
- "subset": of the subsets of the backward choice's size whose every slope difference is
  significant, the one leaving the least residual.

Each rule, "push left where primitive 0's fitted return is the larger", is played over reset seeds
1000-1019 (`research.first_tie.play`).

    python -m research.tie_selection --seeds 100 101 102 --jobs 2
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from scipy import stats

from issrl.learner.segmented import SegmentationConfig
from issrl.segmentation.tie import fit_lines, fit_tie, manly_lambda, manly_transform
from research.first_tie import Side, first_record, play, rows_over_seeds


def _slope_p(sides: tuple[Side, Side], features: list[int]) -> tuple[np.ndarray, float, np.ndarray]:
    """The lines' difference on `features`, their residual and each slope difference's t-test p
    (0 where the fit leaves no degrees of freedom or no residual, where the elimination stopped)."""
    difference, rss, variance = fit_lines(sides, features)
    dof = sum(len(y) for _, y, _ in sides) - 2 * (len(features) + 1)
    if dof <= 0 or rss <= 0.0:
        return difference, rss, np.zeros(len(features))
    t = difference[:-1] / np.sqrt(np.maximum(rss / dof * variance[:-1], np.finfo(float).tiny))
    return difference, rss, 2.0 * stats.t.sf(np.abs(t), dof)


def backward(sides: tuple[Side, Side], level: float) -> tuple[list[int], np.ndarray]:
    """Backward elimination (the product's choice at 725d339): drop the feature whose slope
    difference is the least significant and refit, until every kept one has p <= `level`."""
    features = list(range(sides[0][0].shape[1]))
    while True:
        difference, _, p = _slope_p(sides, features)
        if not features or np.all(p <= level):
            return features, difference
        features.pop(int(np.argmax(p)))


def subset(sides: tuple[Side, Side], level: float, size: int) -> tuple[list[int], np.ndarray] | None:
    """The least-residual subset of `size` features whose every slope difference is significant."""
    dim = sides[0][0].shape[1]
    best = None
    for features in itertools.combinations(range(dim), size):
        difference, rss, p = _slope_p(sides, list(features))
        if np.all(p <= level) and (best is None or rss < best[0]):
            best = (rss, list(features), difference)
    return None if best is None else (best[1], best[2])


def measure(seed: int, episodes: int) -> dict[str, object]:
    """One seed's row: each choice's features and its rule's mean return."""
    found = first_record(seed, episodes)
    if found is None:
        return {"seed": seed, "episodes": None}
    sides, weights, taken = found
    level = SegmentationConfig().value_split_p
    lam = manly_lambda(*sides)
    centre = float(np.concatenate([sides[0][1], sides[1][1]]).mean())
    moved = tuple((x, manly_transform(y, lam, centre), v) for x, y, v in sides)
    row: dict[str, object] = {"seed": seed, "episodes": taken}
    dim = sides[0][0].shape[1]

    def rule(features: list[int], difference: np.ndarray) -> tuple[list[int], np.ndarray, float]:
        """A choice's features with its direction (zero off them) and offset."""
        direction = np.zeros(dim)
        direction[features] = difference[:-1]
        return features, direction, float(difference[-1])

    tie = fit_tie(*sides, level)
    chosen = {"backward": rule(*backward(moved, level)),
              "forward": None if tie is None
              else ([int(i) for i in np.flatnonzero(tie.direction)], tie.direction, tie.offset)}
    size = len(chosen["backward"][0])
    found = subset(moved, level, size) if size else None
    chosen["subset"] = None if found is None else rule(*found)
    for name, choice in chosen.items():
        if choice is None or not choice[0]:
            row[name], row[name + "_features"] = None, []
            continue
        features, direction, offset = choice
        row[name], row[name + "_features"] = play(direction, offset, weights), features
    return row


def main(argv: Sequence[str] | None = None) -> None:
    rows = rows_over_seeds(measure, __doc__.splitlines()[0], argv)
    names = ("backward", "forward", "subset")
    print("seed  episodes  " + "  ".join(f"{n:>8s}" for n in names) + "  features (backward / forward / subset)")
    for row in rows:
        if row["episodes"] is None:
            print(f"{row['seed']:4d}  none")
            continue
        cells = "  ".join(f"{row[n]:8.1f}" if row[n] is not None else "    none" for n in names)
        print(f"{row['seed']:4d}  {row['episodes']:8d}  {cells}  "
              + " / ".join(str(row[n + "_features"]) for n in names))
    split = [row for row in rows if row["episodes"] is not None]
    if not split:
        return
    base = np.array([r["backward"] if r["backward"] is not None else 9.4 for r in split])
    for name in names:
        # A choice that keeps no feature makes no split: its seed plays the one-state learner's
        # stand-in, the pole falling at once, counted as the fewest steps any rule here held.
        values = np.array([r[name] if r[name] is not None else 9.4 for r in split])
        line = f"{name:9s} mean {values.mean():6.1f} over {len(split)} seeds, held 499+ on {(values >= 499).sum()}"
        if name != "backward":
            diff = values - base
            up, down = int((diff > 0.5).sum()), int((diff < -0.5).sum())
            p = stats.wilcoxon(values, base, alternative="greater").pvalue if up + down else 1.0
            line += f"; against backward {up} up, {down} down, one-sided Wilcoxon p {p:.3f}"
        print(line)


if __name__ == "__main__":
    main()
