"""Learned models: scikit-learn pipelines over windows, a registry of them, safe persistence."""

from feeler.models.classifiers import MODELS, make_model, paper_mlp, register_model
from feeler.models.naive_bayes import StationaryNaiveBayes, histogram_log_table, naive_bayes
from feeler.models.persistence import TrainedModel, load_model, save_model
from feeler.models.radial import RadialDistanceRegressor, peak_deflection, tip_or_shaft
from feeler.models.windowless import (
    WindowlessClustering,
    best_permutation_accuracy,
    switching_sequence,
    windowless_objective,
)
from feeler.models.windowless_knn import WindowlessKNN
from feeler.models.windowless_linear import WindowlessLinear

__all__ = [
    "MODELS",
    "RadialDistanceRegressor",
    "StationaryNaiveBayes",
    "TrainedModel",
    "WindowlessClustering",
    "WindowlessKNN",
    "WindowlessLinear",
    "best_permutation_accuracy",
    "histogram_log_table",
    "load_model",
    "make_model",
    "naive_bayes",
    "paper_mlp",
    "peak_deflection",
    "register_model",
    "save_model",
    "switching_sequence",
    "tip_or_shaft",
    "windowless_objective",
]
