"""Exceptions raised by feeler.

Every error a user can cause derives from :class:`FeelerError`. Messages name the
parameter or the file, what was expected and what was found, for example
``"window_s must be > 0, got -1.0"`` or
``"runs/grass_03.wav: expected 1 channel, found 2"``.
"""

from __future__ import annotations

__all__ = ["DataError", "FeelerError", "ParameterError"]


class FeelerError(Exception):
    """Base class of every error feeler raises on purpose."""


class ParameterError(FeelerError, ValueError):
    """A function or estimator parameter has a value it cannot accept."""


class DataError(FeelerError, ValueError):
    """A file or an array of samples is malformed, inconsistent or empty."""
