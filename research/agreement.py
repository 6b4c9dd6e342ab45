"""How well the image pipeline reproduces the geometric features (section 5, Fig. 8).

Over random placements of robot and ball (the `anywhere` start), each object that the geometry
sees is compared with what colour detection and pixel moments find in the rendered camera image:
per feature the median and 95th percentile of the absolute error, in feature units and as a share
of the feature's visible range, how often the two agree on whether the object is seen at all,
and how often the goal's orientation has the same sign where it is clearly not frontal.

Run: `python -m research.agreement --placements 1000` (docs/environment.md, "Camera images").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import issrl
from issrl.envs.features import FEATURE_NAMES

__all__ = ["FeatureAgreement", "feature_agreement", "FEATURE_RANGES"]

FEATURE_RANGES = dict(zip(FEATURE_NAMES, (2.0, 1.0, 2.0, 1.0, math.pi / 2.0), strict=True))
"""Visible range of each feature: positions [-1, 1], sizes [0, 1], orientation (-pi/4, pi/4]."""

CLEARLY_TURNED_RAD = 0.02
"""Orientation sign is compared where the geometric orientation exceeds this (a few pixels' tilt)."""


@dataclass(frozen=True)
class FeatureAgreement:
    """Errors of one feature over the placements where both pipelines see its object."""

    feature: str
    compared: int
    median_error: float
    p95_error: float

    @property
    def p95_share_of_range(self) -> float:
        return self.p95_error / FEATURE_RANGES[self.feature]


def feature_agreement(
    placements: int = 1000, seed: int = 0, on_placement: Callable[[], None] | None = None
) -> tuple[list[FeatureAgreement], dict[str, float]]:
    """Compare image and geometric features over `placements` seeded `anywhere` placements in
    which the geometry sees at least one object.

    Returns:
        the per-feature errors, and summary shares: "ball seen alike", "goal seen alike" (both
        pipelines agree on visibility), "orientation sign" (same sign where the geometric
        orientation exceeds CLEARLY_TURNED_RAD) and "orientation compared" (how many such).
    """
    if placements < 1:
        raise ValueError(f"placements={placements!r} must be at least 1")
    env = gym.make(issrl.SOCCER_ENV_ID, start="anywhere").unwrapped
    errors: dict[str, list[float]] = {name: [] for name in FEATURE_RANGES}
    seen_alike = {"ball": [], "goal": []}
    signs: list[bool] = []
    trial = seed
    while len(seen_alike["ball"]) < placements:
        env.reset(seed=trial)
        trial += 1
        geometric = env.views()
        if not (geometric[0].visible or geometric[1].visible):
            continue
        found = env.detector.detect(env.camera_image(noise=False))
        for name, truth, image in (("ball", geometric[0], found.ball), ("goal", geometric[1], found.goal)):
            seen_alike[name].append(truth.visible == image.visible)
            if truth.visible and image.visible:
                errors[f"{name} x"].append(abs(truth.x - image.x))
                errors[f"{name} size"].append(abs(truth.size - image.size))
        if geometric[1].visible and found.goal.visible:
            errors["goal orientation"].append(abs(geometric[1].orientation - found.goal.orientation))
            if abs(geometric[1].orientation) > CLEARLY_TURNED_RAD:
                signs.append(math.copysign(1.0, geometric[1].orientation) == math.copysign(1.0, found.goal.orientation))
        if on_placement is not None:
            on_placement()
    env.close()
    rows = [
        FeatureAgreement(name, len(values), float(np.median(values)), float(np.percentile(values, 95)))
        for name, values in errors.items()
        if values
    ]
    summary = {
        "ball seen alike": float(np.mean(seen_alike["ball"])),
        "goal seen alike": float(np.mean(seen_alike["goal"])),
        "orientation sign": float(np.mean(signs)) if signs else float("nan"),
        "orientation compared": float(len(signs)),
    }
    return rows, summary


def main(argv: list[str] | None = None) -> int:
    """`python -m research.agreement`: the per-feature table and the summary shares."""
    import argparse

    from rich.console import Console
    from rich.table import Table

    parser = argparse.ArgumentParser(prog="python -m research.agreement", description=__doc__.splitlines()[0])
    parser.add_argument("--placements", type=int, default=1000, help="random placements to compare (default: 1000)")
    parser.add_argument("--seed", type=int, default=0, help="first placement seed (default: 0)")
    args = parser.parse_args(argv)
    if args.placements < 1 or args.seed < 0:
        parser.error(f"--placements {args.placements} must be positive and --seed {args.seed} non-negative")
    rows, summary = feature_agreement(args.placements, args.seed)
    table = Table(title=f"Image features against geometric ones, {args.placements} placements (seed {args.seed} on)")
    for column in ("feature", "compared", "median error", "95th percentile", "95th pct / range"):
        table.add_column(column)
    for row in rows:
        table.add_row(row.feature, str(row.compared), f"{row.median_error:.4f}", f"{row.p95_error:.4f}",
                      f"{100 * row.p95_share_of_range:.2f} %")
    console = Console()
    console.print(table)
    console.print(
        f"seen alike: ball {100 * summary['ball seen alike']:.1f} %, goal {100 * summary['goal seen alike']:.1f} %; "
        f"goal orientation sign agrees in {100 * summary['orientation sign']:.1f} % of "
        f"{summary['orientation compared']:.0f} placements with |orientation| > 0.02 rad"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
