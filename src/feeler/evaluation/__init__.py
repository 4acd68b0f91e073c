"""Evaluation: the paper's and the honest protocols, repeated splits, PCA sweeps, Dask scale-out."""

from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    cluster_sequence,
    compare_methods,
    dataset_switching_data,
    recording_switching_data,
    switching_data,
)
from feeler.evaluation.evaluate import EvaluationResult, PCASweep, evaluate, pca_sweep, seeded
from feeler.evaluation.parallel import compute_backend, run_tasks
from feeler.evaluation.splits import PROTOCOLS, RunSplit, make_splitter

__all__ = [
    "CLUSTERING_METHODS",
    "PROTOCOLS",
    "EvaluationResult",
    "PCASweep",
    "RunSplit",
    "cluster_sequence",
    "compare_methods",
    "compute_backend",
    "dataset_switching_data",
    "evaluate",
    "make_splitter",
    "pca_sweep",
    "recording_switching_data",
    "run_tasks",
    "seeded",
    "switching_data",
]
