"""Learned models: scikit-learn pipelines over windows, a registry of them, safe persistence."""

from feeler.models.classifiers import MODELS, make_model, paper_mlp, register_model
from feeler.models.clusterers import (
    CLUSTERERS,
    POINTWISE_CLUSTERERS,
    fit_predict_sequence,
    make_clusterer,
)
from feeler.models.family import feeler_model
from feeler.models.fastpath import CompiledPipeline, compile_proba
from feeler.models.naive_bayes import StationaryNaiveBayes, histogram_log_table, naive_bayes
from feeler.models.peers import PEER_EXTRA, minirocket, peer_available
from feeler.models.persistence import TrainedModel, load_model, save_model
from feeler.models.radial import RadialDistanceRegressor, peak_deflection, tip_or_shaft
from feeler.models.sequence_clustering import (
    GaussianHMMClustering,
    WindowClustering,
    WindowlessHMM,
)
from feeler.models.smoothing import CausalSmoother
from feeler.models.windowless import WindowlessClustering, windowless_objective
from feeler.models.windowless_knn import WindowlessKNN
from feeler.models.windowless_linear import WindowlessLinear

__all__ = [
    "CLUSTERERS",
    "MODELS",
    "PEER_EXTRA",
    "POINTWISE_CLUSTERERS",
    "CausalSmoother",
    "CompiledPipeline",
    "GaussianHMMClustering",
    "RadialDistanceRegressor",
    "StationaryNaiveBayes",
    "TrainedModel",
    "WindowClustering",
    "WindowlessClustering",
    "WindowlessHMM",
    "WindowlessKNN",
    "WindowlessLinear",
    "compile_proba",
    "feeler_model",
    "fit_predict_sequence",
    "histogram_log_table",
    "load_model",
    "make_clusterer",
    "make_model",
    "minirocket",
    "naive_bayes",
    "paper_mlp",
    "peak_deflection",
    "peer_available",
    "register_model",
    "save_model",
    "tip_or_shaft",
    "windowless_objective",
]
