"""Exceptions raised by feeler.

Every error a user can cause derives from :class:`FeelerError`. Messages name the
parameter or the file, what was expected and what was found, for example
``"window_s must be > 0, got -1.0"`` or
``"runs/grass_03.wav: expected 1 channel, found 2"``.

Readers that accept a file but find something the user should know (a model written by
another scikit-learn version, a map picture PIL had doubts about) warn with
:class:`DataWarning` — never with a library's own warning class.
"""

from __future__ import annotations

__all__ = ["DataError", "DataWarning", "FeelerError", "FitWarning", "ParameterError"]


class FeelerError(Exception):
    """Base class of every error feeler raises on purpose."""


class ParameterError(FeelerError, ValueError):
    """A function or estimator parameter has a value it cannot accept."""


class DataError(FeelerError, ValueError):
    """A file or an array of samples is malformed, inconsistent or empty."""


class DataWarning(UserWarning):
    """A file was read, but something about it deserves the user's attention."""


class FitWarning(UserWarning):
    """A model was fitted, but part of it had to be refitted or left out to be sound
    (see :class:`feeler.models.vote.GuardedVote`)."""
