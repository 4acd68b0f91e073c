"""Parameter checks shared by the generators: a number, finite, within a condition."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from feeler.errors import ParameterError


def check_number(name: str, value: Any, ok: Callable[[float], bool], what: str) -> float:
    """``float(value)`` if it is a finite number satisfying ``ok``, else a ParameterError.

    >>> check_number("hurst", 0.7, lambda v: 0 < v <= 1.5, "in (0, 1.5]")
    0.7
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or not ok(v):
        raise ParameterError(f"{name} must be {what}, got {value!r}")
    return v


def positive(name: str, value: Any, *, strict: bool = True) -> float:
    """A number > 0 (``strict``) or >= 0."""
    if strict:
        return check_number(name, value, lambda v: v > 0, "> 0")
    return check_number(name, value, lambda v: v >= 0, ">= 0")
