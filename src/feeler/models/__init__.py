"""Learned models: scikit-learn pipelines over windows, a registry of them, safe persistence."""

from feeler.models.classifiers import MODELS, make_model, paper_mlp, register_model
from feeler.models.naive_bayes import StationaryNaiveBayes, histogram_log_table, naive_bayes
from feeler.models.persistence import TrainedModel, load_model, save_model
from feeler.models.radial import RadialDistanceRegressor, peak_deflection, tip_or_shaft

__all__ = [
    "MODELS",
    "RadialDistanceRegressor",
    "StationaryNaiveBayes",
    "TrainedModel",
    "histogram_log_table",
    "load_model",
    "make_model",
    "naive_bayes",
    "paper_mlp",
    "peak_deflection",
    "register_model",
    "save_model",
    "tip_or_shaft",
]
