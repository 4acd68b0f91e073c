"""The progress protocol every reproduction takes: ``progress(description, total) -> tick``.

The library never draws bars; the CLI passes a function that opens one (tqdm) per step and
returns its ``update``. ``tick(n)`` is called as ``n`` units of the step finish.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["Progress", "no_progress"]

#: ``progress(description, total)`` returns a function called with the units just finished.
Progress = Callable[[str, int], Callable[[int], None]]


def no_progress(desc: str, total: int) -> Callable[[int], None]:
    """A :data:`Progress` that reports nothing."""
    return lambda n=1: None
