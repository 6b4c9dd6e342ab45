"""Shortest forward paths of a car with a minimum turning radius (Dubins, 1957).

Used by the scripted controller to reach a pose behind the ball. A Dubins path is three segments,
each a left turn (L), a straight (S) or a right turn (R) at the minimum radius; the shortest path
between two poses is one of LSL, RSR, LSR, RSL, RLR, LRL. The closed-form segment lengths follow
Shkel and Lumelsky (2001); every candidate is integrated back to its end pose and kept only if it
arrives, so a numerical slip in a formula can cost a candidate but never yield a wrong path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["DubinsPath", "dubins_paths"]

_TWO_PI = 2.0 * math.pi


def _mod(angle: float) -> float:
    return angle % _TWO_PI


@dataclass(frozen=True)
class DubinsPath:
    """A three-segment path: `kinds` such as "LSR", and segment lengths in metres."""

    kinds: str
    lengths: tuple[float, float, float]

    @property
    def length(self) -> float:
        return sum(self.lengths)

    def sample(
        self, x: float, y: float, heading: float, radius: float, spacing: float
    ) -> list[tuple[float, float, float]]:
        """Poses along the path every `spacing` metres (the last pose is the end pose)."""
        poses: list[tuple[float, float, float]] = []
        for kind, seg in zip(self.kinds, self.lengths):
            n = max(1, math.ceil(seg / spacing))
            step = seg / n
            for _ in range(n):
                x, y, heading = _advance(x, y, heading, kind, step, radius)
                poses.append((x, y, heading))
        return poses


def _advance(x: float, y: float, heading: float, kind: str, length: float, radius: float) -> tuple[float, float, float]:
    if kind == "S":
        return x + length * math.cos(heading), y + length * math.sin(heading), heading
    turn = length / radius if kind == "L" else -length / radius
    sign = 1.0 if kind == "L" else -1.0
    cx, cy = x - sign * radius * math.sin(heading), y + sign * radius * math.cos(heading)
    heading += turn
    return cx + sign * radius * math.sin(heading), cy - sign * radius * math.cos(heading), heading


def _candidates(alpha: float, beta: float, d: float) -> list[tuple[str, float, float, float]]:
    """Normalised (unit radius) segment lengths of the six path families, where they exist."""
    sa, sb, ca, cb = math.sin(alpha), math.sin(beta), math.cos(alpha), math.cos(beta)
    cab = math.cos(alpha - beta)
    out: list[tuple[str, float, float, float]] = []
    p_sq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
    if p_sq >= 0.0:
        tmp = math.atan2(cb - ca, d + sa - sb)
        out.append(("LSL", _mod(-alpha + tmp), math.sqrt(p_sq), _mod(beta - tmp)))
    p_sq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
    if p_sq >= 0.0:
        tmp = math.atan2(ca - cb, d - sa + sb)
        out.append(("RSR", _mod(alpha - tmp), math.sqrt(p_sq), _mod(-beta + tmp)))
    p_sq = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
    if p_sq >= 0.0:
        p = math.sqrt(p_sq)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out.append(("LSR", _mod(-alpha + tmp), p, _mod(-beta + tmp)))
    p_sq = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb)
    if p_sq >= 0.0:
        p = math.sqrt(p_sq)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out.append(("RSL", _mod(alpha - tmp), p, _mod(beta - tmp)))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod(_TWO_PI - math.acos(tmp))
        t = _mod(alpha - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        out.append(("RLR", t, p, _mod(alpha - beta - t + p)))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod(_TWO_PI - math.acos(tmp))
        t = _mod(-alpha - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        out.append(("LRL", t, p, _mod(beta - alpha - t + p)))
    return out


def dubins_paths(
    start: tuple[float, float, float], goal: tuple[float, float, float], radius: float
) -> list[DubinsPath]:
    """All valid Dubins paths from one pose (x, y, heading) to another, shortest first.

    >>> path = dubins_paths((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), 0.5)[0]
    >>> path.kinds[1], round(path.length, 6)
    ('S', 2.0)
    """
    x0, y0, h0 = start
    x1, y1, h1 = goal
    dx, dy = x1 - x0, y1 - y0
    phi = math.atan2(dy, dx)
    d = math.hypot(dx, dy) / radius
    alpha, beta = _mod(h0 - phi), _mod(h1 - phi)
    paths = []
    for kinds, t, p, q in _candidates(alpha, beta, d):
        path = DubinsPath(kinds, (t * radius, p * radius, q * radius))
        x, y, h = x0, y0, h0
        for kind, seg in zip(path.kinds, path.lengths):
            x, y, h = _advance(x, y, h, kind, seg, radius)
        heading_gap = abs((h - h1 + math.pi) % _TWO_PI - math.pi)
        if math.hypot(x - x1, y - y1) < 1e-6 * max(1.0, radius) + 1e-9 and heading_gap < 1e-6:
            paths.append(path)
    paths.sort(key=lambda p: p.length)
    return paths
