"""Checks of the soccer task's arguments: a bad value is a ValueError that names it."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["check_fraction", "check_nonnegative", "check_number", "check_positive"]


def check_number(name: str, value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a number") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}={value!r} must be finite")
    return number


def check_positive(name: str, value: Any) -> float:
    number = check_number(name, value)
    if number <= 0.0:
        raise ValueError(f"{name}={value!r} must be positive")
    return number


def check_nonnegative(name: str, value: Any) -> float:
    number = check_number(name, value)
    if number < 0.0:
        raise ValueError(f"{name}={value!r} must be non-negative")
    return number


def check_fraction(name: str, value: Any) -> float:
    number = check_number(name, value)
    if not 0.0 <= number <= 1.0:
        raise ValueError(f"{name}={value!r} must lie in [0, 1]")
    return number
