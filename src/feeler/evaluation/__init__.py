"""Evaluation: the paper's and the honest protocols, repeated splits, PCA sweeps, Dask scale-out."""

from feeler.evaluation.evaluate import EvaluationResult, PCASweep, evaluate, pca_sweep, seeded
from feeler.evaluation.parallel import compute_backend, run_tasks
from feeler.evaluation.splits import PROTOCOLS, RunSplit, make_splitter

__all__ = [
    "PROTOCOLS",
    "EvaluationResult",
    "PCASweep",
    "RunSplit",
    "compute_backend",
    "evaluate",
    "make_splitter",
    "pca_sweep",
    "run_tasks",
    "seeded",
]
