"""Saving and loading trained models with skops — safe loading, no pickle.

A model file holds the fitted pipeline and what is needed to use it on a new recording:
window length, rate, channels, classes and the feature set.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import skops.io as sio
from sklearn.base import BaseEstimator

from feeler.errors import DataError

__all__ = ["TrainedModel", "load_model", "save_model"]

# Types a feeler model file may hold beyond the scikit-learn and numpy types skops trusts.
_TRUSTED_PREFIXES = ("feeler.",)


@dataclass(frozen=True)
class TrainedModel:
    """A fitted estimator with the windowing it expects.

    Attributes
    ----------
    estimator : sklearn estimator
        Fitted; takes windows ``(n_windows, n_channels, n_samples)``.
    window_s, rate_hz : float
    channels : tuple of str
    classes : tuple of str
    info : dict
        Free JSON-ready information (feature set, training data, feeler version).
    """

    estimator: BaseEstimator
    window_s: float
    rate_hz: float
    channels: tuple[str, ...]
    classes: tuple[str, ...]
    info: dict[str, Any] = field(default_factory=dict)


def save_model(path: str | os.PathLike, model: TrainedModel) -> Path:
    """Write ``model`` to a ``.skops`` file."""
    p = Path(path)
    payload = {
        "format": "feeler-model/1",
        "estimator": model.estimator,
        "window_s": float(model.window_s),
        "rate_hz": float(model.rate_hz),
        "channels": list(model.channels),
        "classes": [str(c) for c in model.classes],
        "info": dict(model.info),
    }
    sio.dump(payload, p)
    return p


def load_model(path: str | os.PathLike) -> TrainedModel:
    """Load a model file written by :func:`save_model`.

    Beyond what skops trusts by default, only feeler's own types are trusted;
    a file holding anything else is refused with the list of offending types.
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: no such model file")
    try:
        untrusted = sio.get_untrusted_types(file=p)
    except Exception as exc:  # skops raises several types for a corrupt archive
        raise DataError(f"{p}: not a readable skops model file ({exc})") from None
    refused = [t for t in untrusted if not t.startswith(_TRUSTED_PREFIXES)]
    if refused:
        raise DataError(f"{p}: model file holds untrusted types, refusing to load: {refused}")
    payload = sio.load(p, trusted=untrusted)
    if not isinstance(payload, dict) or payload.get("format") != "feeler-model/1":
        raise DataError(f"{p}: not a feeler model file (expected format feeler-model/1)")
    return TrainedModel(
        estimator=payload["estimator"],
        window_s=float(payload["window_s"]),
        rate_hz=float(payload["rate_hz"]),
        channels=tuple(payload["channels"]),
        classes=tuple(payload["classes"]),
        info=dict(payload["info"]),
    )
