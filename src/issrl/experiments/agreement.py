"""How well the image pipeline reproduces the geometric features (section 5, Fig. 8).

Over random placements of robot and ball (the `anywhere` start), each object that the geometry
sees is compared with what colour detection and pixel moments find in the rendered camera image:
per feature the median and 95th percentile of the absolute error, in feature units and as a share
of the feature's visible range, how often the two agree on whether the object is seen at all,
and how often the goal's orientation has the same sign where it is clearly not frontal.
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
