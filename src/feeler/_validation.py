"""Parameter checks shared by every stage: one place that says what a valid value is.

Each check returns the value converted to its plain Python type, or raises
:class:`~feeler.errors.ParameterError` naming the parameter, what was expected and what was
found. ``bool`` is never accepted as a number.

>>> check_int("n_splits", 5, low=1)
5
>>> check_int("n_splits", 0, low=1)
Traceback (most recent call last):
...
feeler.errors.ParameterError: n_splits must be an integer >= 1, got 0
>>> check_real("window_s", 0.5, low=0, low_open=True)
0.5
>>> check_choice("method", "gmm", ("gmm", "windowless"))
'gmm'
"""

from __future__ import annotations

import math
import numbers
import sys
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from feeler.errors import ParameterError

if TYPE_CHECKING:
    import numpy as np

# numpy is imported where a check needs it: every command's parser imports this module.

__all__ = ["check_bool", "check_choice", "check_int", "check_odd", "check_real", "check_rng"]


def check_int(
    name: str, value: Any, *, low: int | None = None, high: int | None = None
) -> int:
    """An integer (numpy integers too, not bool) with ``low <= value <= high``."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if ok:
        v = int(value)
        ok = (low is None or v >= low) and (high is None or v <= high)
    if not ok:
        bounds = []
        if low is not None:
            bounds.append(f">= {low}")
        if high is not None:
            bounds.append(f"<= {high}")
        what = "an integer" + (" " + " and ".join(bounds) if bounds else "")
        raise ParameterError(f"{name} must be {what}, got {value!r}")
    return v


def check_real(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """A finite real number (not bool) within the bounds (closed unless ``*_open``)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if ok:
        v = float(value)
        ok = math.isfinite(v)
        if ok and low is not None:
            ok = v > low if low_open else v >= low
        if ok and high is not None:
            ok = v < high if high_open else v <= high
    if not ok:
        bounds = []
        if low is not None:
            bounds.append(f"{'>' if low_open else '>='} {low:g}")
        if high is not None:
            bounds.append(f"{'<' if high_open else '<='} {high:g}")
        what = "a finite number" + (" " + " and ".join(bounds) if bounds else "")
        raise ParameterError(f"{name} must be {what}, got {value!r}")
    return v


def check_odd(name: str, value: Any, *, low: int = 1) -> int:
    """An odd integer ``>= low`` (grid sizes with a centre cell)."""
    v = check_int(name, value, low=low)
    if v % 2 == 0:
        raise ParameterError(f"{name} must be an odd integer >= {low}, got {value!r}")
    return v


def check_bool(name: str, value: Any) -> bool:
    """``True`` or ``False`` (NumPy booleans too), not a truthy stand-in."""
    if not isinstance(value, bool) and not _is_numpy_bool(value):
        raise ParameterError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _is_numpy_bool(value: Any) -> bool:
    """A NumPy boolean (only possible once numpy is imported, so it is not imported here)."""
    np = sys.modules.get("numpy")
    return np is not None and isinstance(value, np.bool_)


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """One of ``choices``; the error lists them."""
    options = list(choices)
    if value not in options:
        raise ParameterError(f"unknown {name} {value!r}; valid: {', '.join(map(str, options))}")
    return value


def check_rng(name: str, value: Any) -> np.random.Generator:
    """A :class:`numpy.random.Generator` as is, or a new one from a SeedSequence or an int >= 0.

    >>> import numpy as np
    >>> g = np.random.default_rng(3)
    >>> check_rng("rng", g) is g
    True
    >>> int(check_rng("rng", 7).integers(1000)) == int(np.random.default_rng(7).integers(1000))
    True
    >>> check_rng("rng", -1)
    Traceback (most recent call last):
    ...
    feeler.errors.ParameterError: rng must be a numpy.random.Generator, a SeedSequence or an int >= 0, got -1
    """
    import numpy as np

    if isinstance(value, np.random.Generator):
        return value
    if isinstance(value, np.random.SeedSequence):
        return np.random.default_rng(value)
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= 0:
        return np.random.default_rng(int(value))
    raise ParameterError(
        f"{name} must be a numpy.random.Generator, a SeedSequence or an int >= 0, got {value!r}"
    )
