"""Checks of the learner's settings: each raises a ValueError that names the setting and its value.

The settings are plain data from files and command lines, so a string where a number belongs is
refused, not converted (the environment's arguments, `issrl.envs.validation`, convert)."""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "check_choice", "check_count", "check_finite", "check_flag", "check_non_negative", "check_positive", "check_range",
    "is_count", "is_number",
]


def is_number(value: Any) -> bool:
    """An int or a float, not a bool."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def is_count(value: Any) -> bool:
    """An int, not a bool."""
    return isinstance(value, int) and not isinstance(value, bool)


def check_finite(name: str, value: Any, alternative: str = "") -> None:
    if not (is_number(value) and math.isfinite(value)):
        raise ValueError(f"{name}={value!r} must be finite{alternative}")


def check_positive(name: str, value: Any, alternative: str = "") -> None:
    if not (is_number(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be a positive finite number{alternative}")


def check_non_negative(name: str, value: Any, alternative: str = "") -> None:
    if not (is_number(value) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}={value!r} must be a non-negative finite number{alternative}")


def check_count(name: str, value: Any, least: int = 1, alternative: str = "") -> None:
    if not is_count(value) or value < least:
        kind = "positive" if least == 1 else "non-negative" if least == 0 else f">= {least}"
        raise ValueError(f"{name}={value!r} must be a {kind} integer{alternative}")


def check_flag(name: str, value: Any) -> None:
    if not isinstance(value, bool):
        raise ValueError(f"{name}={value!r} must be true or false")


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {list(choices)}")


def check_range(name: str, value: Any, low: float, high: float, open_ends: bool = False) -> None:
    if not is_number(value):
        raise ValueError(f"{name}={value!r} is not a number")
    number = float(value)
    inside = low < number < high if open_ends else low <= number <= high
    if not (math.isfinite(number) and inside):
        bounds = f"({low}, {high})" if open_ends else f"[{low}, {high}]"
        raise ValueError(f"{name}={value!r} must lie in {bounds}")
