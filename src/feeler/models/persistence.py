"""Saving and loading trained models with skops — safe loading, no pickle.

A model file holds the fitted pipeline and what is needed to use it on a new recording:
window length, rate, channels, classes and the feature set.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import skops.io as sio
from sklearn.base import BaseEstimator

from feeler.errors import DataError, DataWarning

__all__ = ["TrainedModel", "load_model", "save_model"]

# Types a feeler model file may hold beyond the scikit-learn and numpy types skops trusts.
_TRUSTED_PREFIXES = ("feeler.",)
# scikit-learn types skops does not trust by default but that hold only arrays of numbers:
# the trees of HistGradientBoosting (the feeler model's classifier), and the dict with
# attribute access in which a VotingClassifier (the feeler model's vote) names its members.
_TRUSTED_TYPES = (
    "sklearn.ensemble._hist_gradient_boosting.predictor.TreePredictor",
    "sklearn.utils._bunch.Bunch",
)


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

    Beyond what skops trusts by default, only feeler's own types, HistGradientBoosting's
    tree predictors and scikit-learn's Bunch (a dict) are trusted;
    a file holding anything else is refused with the list of offending types.

    Raises
    ------
    DataError
        If the file is missing, not a skops archive, damaged, holds untrusted types, or is
        not a feeler model (missing or ill-typed fields, classes that differ from the
        estimator's).

    Warns
    -----
    DataWarning
        Once for each warning scikit-learn or skops gives while loading (for example a
        model written by another scikit-learn version).
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: no such model file")
    try:
        untrusted = sio.get_untrusted_types(file=p)
    except Exception as exc:  # the reader boundary: zipfile, zlib and json raise many types
        raise DataError(
            f"{p}: not a readable skops model file ({type(exc).__name__}: {exc})"
        ) from None
    refused = [
        t for t in untrusted if not t.startswith(_TRUSTED_PREFIXES) and t not in _TRUSTED_TYPES
    ]
    if refused:
        raise DataError(f"{p}: model file holds untrusted types, refusing to load: {refused}")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            payload = sio.load(p, trusted=untrusted)
    except (ImportError, AttributeError) as exc:
        raise DataError(
            f"{p}: model file names a type this feeler does not have ({exc})"
        ) from None
    except Exception as exc:  # the reader boundary: a damaged member can fail in many ways
        raise DataError(
            f"{p}: not a readable skops model file ({type(exc).__name__}: {exc})"
        ) from exc
    model = _from_payload(payload, p)
    for w in caught:
        warnings.warn(f"{p}: {w.message}", DataWarning, stacklevel=2)
    return model


def _real(payload: dict, key: str, p: Path) -> float:
    v = payload.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < float("inf"):
        raise DataError(f"{p}: model file's {key} must be a number > 0, found {v!r}")
    return float(v)


def _names(payload: dict, key: str, p: Path) -> tuple[str, ...]:
    v = payload.get(key)
    if not isinstance(v, list) or not v or not all(isinstance(c, str) and c for c in v):
        raise DataError(f"{p}: model file's {key} must be a list of names, found {v!r}")
    if len(set(v)) != len(v):
        raise DataError(f"{p}: model file's {key} repeat a name: {v}")
    return tuple(v)


def _fitted_arrays(obj: Any, name: str, depth: int = 0) -> Iterator[tuple[str, np.ndarray]]:
    """The float arrays among an estimator's fitted attributes (``name_``), pipelines included."""
    if depth > 6:
        return
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            yield name, obj
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            yield from _fitted_arrays(v, f"{name}[{i}]", depth + 1)
    elif isinstance(obj, BaseEstimator):
        for k, v in vars(obj).items():
            if (k.endswith("_") and not k.startswith("_")) or k == "steps":
                yield from _fitted_arrays(v, f"{name}.{k}", depth + 1)


def _from_payload(payload: Any, p: Path) -> TrainedModel:
    """Check what :func:`skops.io.load` gave back and make it a :class:`TrainedModel`."""
    if not isinstance(payload, dict) or payload.get("format") != "feeler-model/1":
        raise DataError(f"{p}: not a feeler model file (expected format feeler-model/1)")
    est = payload.get("estimator")
    if not isinstance(est, BaseEstimator) or not callable(getattr(est, "predict", None)):
        raise DataError(
            f"{p}: model file's estimator must be a scikit-learn estimator, found "
            f"{type(est).__name__}"
        )
    classes = _names(payload, "classes", p)
    fitted = getattr(est, "classes_", None)
    if fitted is not None and tuple(str(c) for c in fitted) != classes:
        raise DataError(
            f"{p}: model file lists classes {list(classes)}, its estimator predicts "
            f"{[str(c) for c in fitted]}"
        )
    bad = next((name for name, a in _fitted_arrays(est, "estimator") if not np.isfinite(a).all()), None)
    if bad is not None:
        raise DataError(f"{p}: model file's {bad} holds values that are not finite")
    info = payload.get("info")
    if not isinstance(info, dict):
        raise DataError(f"{p}: model file's info must be a mapping, found {type(info).__name__}")
    return TrainedModel(
        estimator=est,
        window_s=_real(payload, "window_s", p),
        rate_hz=_real(payload, "rate_hz", p),
        channels=_names(payload, "channels", p),
        classes=classes,
        info=dict(info),
    )
