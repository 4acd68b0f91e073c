"""The real-data comparison: models × feature sets × data sets, whole runs held out.

Every (model, features) pair is evaluated on every data set with the same split seeds
(:func:`feeler.evaluation.evaluate`, protocol ``runs``), so the rows of one data set differ
only in the model. Per-window accuracy, and fit and predict time, are reported per row; with
``smooth`` the causally smoothed accuracy and switch latency are reported beside it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.evaluation import evaluate
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.models import make_model
from feeler.signals import load_dataset, make_windows

__all__ = ["DataSpec", "RealDataConfig", "run"]


@dataclass(frozen=True)
class DataSpec:
    """One data set of the comparison: a folder, its channels and the window length."""

    name: str
    path: str
    window_s: float
    channels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.path:
            raise ParameterError(f"a data set needs a name and a path, got {self!r}")
        check_real("window_s", self.window_s, low=0, low_open=True)


@dataclass(frozen=True)
class RealDataConfig:
    """Configuration of the comparison.

    Attributes
    ----------
    data : tuple of DataSpec
    models : tuple of (model, features) pairs
        Registered model names and feature sets (ignored by models on raw samples).
    n_splits, test_size, seed
        The run splits, the same for every model.
    smooth : {None, 'causal'}
        Also report causally smoothed accuracy and switch latency (models with
        ``predict_proba``).
    """

    data: tuple[DataSpec, ...]
    models: tuple[tuple[str, str], ...] = (("feeler", "multiband"), ("minirocket", "-"))
    n_splits: int = 5
    test_size: float = 0.3
    seed: int = 1
    smooth: str | None = None
    skip: tuple[tuple[str, str], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if not self.data or not self.models:
            raise ParameterError("the comparison needs at least one data set and one model")
        check_int("n_splits", self.n_splits, low=1)
        check_real("test_size", self.test_size, low=0, high=1, low_open=True, high_open=True)


def run(
    cfg: RealDataConfig,
    *,
    command: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> ExperimentRecord:
    """Evaluate every model on every data set; one row per (data set, model, features).

    ``progress(label)`` is called before each row. ``skip`` pairs of (data set, model) are left
    out (for example a peer too slow on long windows).
    """
    rows = []
    for spec in cfg.data:
        ds = load_dataset(spec.path, channels=None if spec.channels is None else list(spec.channels))
        w = make_windows(ds, window_s=spec.window_s)
        for model, features in cfg.models:
            if (spec.name, model) in cfg.skip:
                continue
            if progress is not None:
                progress(f"{spec.name}: {model}/{features}")
            est = make_model(
                model, features="paper8" if features == "-" else features, channels=w.channels
            )
            res = evaluate(
                w, est, protocol="runs", n_splits=cfg.n_splits, test_size=cfg.test_size,
                seed=cfg.seed, smooth=cfg.smooth,
            )
            d = res.to_dict()
            row = {
                "data": spec.name,
                "model": model,
                "features": features,
                "accuracy_mean": d["accuracy_mean"],
                "accuracy_std": d["accuracy_std"],
                "accuracies": d["accuracies"],
                "accuracy_worst": d["accuracy_worst"],
                "train_accuracies": d["train_accuracies"],
                "train_accuracy_min": d["train_accuracy_min"],
                "members_refit": d["members_refit"],
                "members_dropped": d["members_dropped"],
                "fit_seconds_mean": d["fit_seconds_mean"],
                "predict_us_per_window": d["predict_us_per_window"],
                "n_windows": d["n_windows"],
                "n_runs": d["n_runs"],
                "rate_hz": w.rate_hz,
                "window_s": spec.window_s,
                "channels": list(w.channels),
            }
            if "smoothing" in d:
                row["smoothing"] = d["smoothing"]
            rows.append(row)
    return ExperimentRecord(
        "realdata", cfg, {"rows": rows}, provenance(cfg.seed, command=command),
        description=(
            "Models x feature sets x data sets, whole runs held out (protocol runs), the same "
            "split seeds for every model. accuracy: per-window test accuracy (fraction), mean "
            "and std over the splits, accuracy_worst the lowest split, train_accuracy_min the "
            "lowest accuracy of a split's model on its own training windows, members_refit / "
            "members_dropped the guarded vote's refits over the splits; fit_seconds_mean: one "
            "fit on one core; "
            "predict_us_per_window: prediction time per test window; smoothing (when asked): "
            "causally smoothed accuracy and switch latency, apart from the per-window figures."
        ),
    )
