"""The switching benchmark: every pair of the rod's surfaces, learnt without labels.

For each pair of the ten surfaces of Giguère & Dudek (ICRA 2009) and each seed, the rod
simulator drives one continuous recording that alternates between the two surfaces, each stay
drawn uniformly from ``stay_s`` (1.5–5 s: fast switching); the drive is cut into windows of
every length in ``windows_s`` and turned into features (paper-8 → signed log → standardise →
PCA as configured; :func:`~feeler.experiments.clustering.window_pipeline_features`). Every
method clusters each window sequence into two groups, scored by accuracy under the best label
permutation; a supervised Gaussian classifier (QDA) on the same windows, trained and tested
by 5 contiguous folds of the sequence, is the pair's ceiling.

Methods are *variants*: a registered clusterer name and its keywords under a label
(``windowless-hmm:full`` is :class:`~feeler.models.WindowlessHMM` with ``refine="full"``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from sklearn.discriminant_analysis import QuadraticDiscriminantAnalysis
from sklearn.model_selection import KFold, cross_val_score

from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.evaluation import best_permutation_accuracy, compare_methods, run_tasks
from feeler.experiments.clustering import SCALINGS, recording_switching_data
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.models import CLUSTERERS, fit_predict_sequence, make_clusterer
from feeler.synth import GIGUERE2009_SURFACES, synth_rod_sequence

__all__ = [
    "SWITCHING_VARIANTS",
    "SwitchingBenchmarkConfig",
    "run_switching_benchmark",
    "summarise",
    "supervised_ceiling",
    "switching_pair_sequence",
]

#: The benchmark's methods: label → (registered clusterer, keywords). The windowless ones
#: come from one :class:`~feeler.models.WindowlessHMM` fit per sequence (``refine="select"``
#: fits both refinements): ``windowless`` is its ``windowless_labels_`` — exactly
#: ``WindowlessClustering`` with the same seed — and ``windowless-hmm:transitions`` /
#: ``:full`` its two candidates.
SWITCHING_VARIANTS: Mapping[str, tuple[str, Mapping[str, Any]]] = MappingProxyType({
    "windowless": ("windowless", {}),
    "windowless-hmm": ("windowless-hmm", {}),
    "windowless-hmm:transitions": ("windowless-hmm", {"refine": "transitions"}),
    "windowless-hmm:full": ("windowless-hmm", {"refine": "full"}),
    "gmm": ("gmm", {}),
    "hmm": ("hmm", {}),
    "window": ("window", {}),
})
_SHARED = ("windowless", "windowless-hmm", "windowless-hmm:transitions", "windowless-hmm:full")


@dataclass(frozen=True)
class SwitchingBenchmarkConfig:
    """What the switching benchmark runs.

    Attributes
    ----------
    surfaces : tuple of str
        Rod surfaces; every unordered pair is a case (the ten: 45 pairs).
    windows_s : tuple of float
        Window lengths, s.
    seeds : tuple of int
        One drive per pair and seed; the methods' seed too.
    stay_s : (float, float)
        Each stay on a surface is uniform in this range, s.
    n_stays : int
        Stays per drive (alternating surfaces; the first drawn at random).
    variants : tuple of str
        Labels of :data:`SWITCHING_VARIANTS`.
    recommended : str
        The variant the goals are checked for.
    scaling : {"log", "standard"}
    pca : int or None
        Principal components kept (None: all features).
    extra : mapping
        Keywords added to a variant's, by label (settings tried on development seeds).
    """

    surfaces: tuple[str, ...] = GIGUERE2009_SURFACES
    windows_s: tuple[float, ...] = (0.25, 0.5)
    seeds: tuple[int, ...] = (0, 1, 2)
    stay_s: tuple[float, float] = (1.5, 5.0)
    n_stays: int = 24
    variants: tuple[str, ...] = tuple(SWITCHING_VARIANTS)
    recommended: str = "windowless-hmm"
    scaling: str = "log"
    pca: int | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.surfaces) < 2 or len(set(self.surfaces)) != len(self.surfaces):
            raise ParameterError(f"surfaces must name >= 2 distinct surfaces, got "
                                 f"{list(self.surfaces)}")
        if not self.windows_s or not self.seeds:
            raise ParameterError("windows_s and seeds must not be empty")
        for w in self.windows_s:
            check_real("windows_s", w, low=0, low_open=True)
        for s in self.seeds:
            check_int("seeds", s, low=0)
        if len(self.stay_s) != 2:
            raise ParameterError(f"stay_s must be (low, high) in s, got {self.stay_s}")
        lo, hi = (check_real("stay_s", v, low=0, low_open=True) for v in self.stay_s)
        if hi < lo:
            raise ParameterError(f"stay_s must be (low, high) with low <= high, got "
                                 f"{self.stay_s}")
        check_int("n_stays", self.n_stays, low=2)
        unknown = [v for v in self.variants if v not in SWITCHING_VARIANTS]
        if unknown or not self.variants:
            raise ParameterError(f"variants {unknown or '()'}: choose from "
                                 f"{', '.join(SWITCHING_VARIANTS)}")
        if self.recommended not in self.variants:
            raise ParameterError(f"recommended={self.recommended!r} is not among the variants "
                                 f"{list(self.variants)}")
        if self.scaling not in SCALINGS:
            raise ParameterError(f"scaling must be one of {SCALINGS}, got {self.scaling!r}")
        if self.pca is not None:
            check_int("pca", self.pca, low=1)
        for name in {m for m, _ in SWITCHING_VARIANTS.values()}:
            CLUSTERERS.get(name)

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(itertools.combinations(self.surfaces, 2))


def switching_pair_sequence(pair: tuple[str, str], *, seed, stay_s=(1.5, 5.0), n_stays=24):
    """One drive of the rod over ``pair`` in alternation, stays uniform in ``stay_s`` (s).

    ``seed`` (an int or a :class:`numpy.random.SeedSequence`) draws the stays, the first
    surface and the simulator's noise. Returns the :class:`~feeler.signals.Recording` (4 kHz,
    0.7 m/s, hand-held rod; one label segment per stay).
    """
    rng = np.random.default_rng(seed)
    durs = rng.uniform(stay_s[0], stay_s[1], size=int(n_stays))
    first = int(rng.integers(2))
    items = [(pair[(first + i) % 2], float(d)) for i, d in enumerate(durs)]
    return synth_rod_sequence(items, rng=int(rng.integers(2**31)))


def supervised_ceiling(X: np.ndarray, z: np.ndarray, *, folds: int = 5) -> float:
    """Accuracy of a QDA on ``X`` → ``z`` over ``folds`` contiguous folds of the sequence.

    Contiguous folds (no shuffling) keep neighbouring windows, which are alike, on one side.
    """
    qda = QuadraticDiscriminantAnalysis(reg_param=1e-3)
    return float(cross_val_score(qda, X, z, cv=KFold(folds)).mean())


def _pair_task(pair, seed, cfg: SwitchingBenchmarkConfig, pair_index: int):
    """Every window length and variant on one drive: a list of rows."""
    rec = switching_pair_sequence(pair, seed=np.random.SeedSequence([seed, pair_index]),
                                  stay_s=cfg.stay_s, n_stays=cfg.n_stays)
    rows = []
    for window_s in cfg.windows_s:
        X, z, _ = recording_switching_data(rec, classes=pair, window_s=window_s, pca=cfg.pca,
                                           scaling=cfg.scaling)
        row: dict[str, Any] = {"pair": list(pair), "seed": int(seed), "window_s": window_s,
                               "n_windows": int(len(z)),
                               "n_switches": int(np.count_nonzero(z[1:] != z[:-1])),
                               "ceiling": supervised_ceiling(X, z), "accuracy": {}}
        row["accuracy"].update(_windowless_family(X, z, seed, cfg))
        for label in cfg.variants:
            if label in _SHARED:
                continue
            method, params = SWITCHING_VARIANTS[label]
            (r,) = compare_methods(X, z, methods=[method], k=2, seed=int(seed),
                                   params={method: {**params, **cfg.extra.get(label, {})}},
                                   on_error="record")
            row["accuracy"][label] = r["accuracy"]
        rows.append(row)
    return rows


def _windowless_family(X, z, seed, cfg: SwitchingBenchmarkConfig) -> dict[str, float]:
    """Accuracy of the windowless variants asked for, from one ``WindowlessHMM`` fit."""
    asked = [v for v in cfg.variants if v in _SHARED]
    if not asked:
        return {}
    est = make_clusterer("windowless-hmm", 2, random_state=int(seed), refine="select",
                         **cfg.extra.get("windowless-hmm", {}))
    labels = {"windowless-hmm": fit_predict_sequence(est, X)}
    labels["windowless"] = est.windowless_labels_
    for kind, lab in est.candidate_labels_.items():
        labels[f"windowless-hmm:{kind}"] = lab
    return {v: (best_permutation_accuracy(z, labels[v]) if v in labels else None)
            for v in asked}


def _mean(values):
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def summarise(rows: Sequence[Mapping[str, Any]], variants: Sequence[str],
              recommended: str) -> dict[str, Any]:
    """Per pair (mean over seeds and windows) accuracies and the goals of the benchmark.

    ``pairs``: one entry per pair with ``ceiling`` and ``accuracy`` per variant. ``goals``: the
    fraction of pairs where ``recommended`` beats both EM-GMM and the HMM (strictly), where
    ``windowless-hmm`` ≥ ``windowless``, and the pairs whose ceiling is ≥ 0.9 and where the
    recommended variant is below 0.6.
    """
    by_pair: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        by_pair.setdefault(tuple(r["pair"]), []).append(r)
    pairs = []
    for pair, rs in by_pair.items():
        pairs.append({"pair": list(pair), "ceiling": _mean(r["ceiling"] for r in rs),
                      "accuracy": {v: _mean(r["accuracy"][v] for r in rs) for v in variants}})
    n = len(pairs)

    def frac(pred) -> float | None:
        return sum(bool(pred(p)) for p in pairs) / n if n else None

    def acc(p, v):
        a = p["accuracy"].get(v)
        return -np.inf if a is None else a

    goals: dict[str, Any] = {}
    if {"gmm", "hmm"} <= set(variants):
        goals["recommended_beats_gmm_and_hmm"] = frac(
            lambda p: acc(p, recommended) > max(acc(p, "gmm"), acc(p, "hmm")))
    if {"windowless", "windowless-hmm"} <= set(variants):
        goals["hmm_refinement_keeps_windowless"] = frac(
            lambda p: acc(p, "windowless-hmm") >= acc(p, "windowless"))
    goals["below_0.6_with_ceiling_0.9"] = [
        p["pair"] for p in pairs if p["ceiling"] >= 0.9 and acc(p, recommended) < 0.6]
    means = {v: _mean(p["accuracy"][v] for p in pairs) for v in variants}
    by_window = {}
    for w in sorted({r["window_s"] for r in rows}):
        ws = [r for r in rows if r["window_s"] == w]
        by_window[f"{w:g}"] = {"ceiling": _mean(r["ceiling"] for r in ws),
                               **{v: _mean(r["accuracy"][v] for r in ws) for v in variants}}
    return {"pairs": pairs, "mean_accuracy": means, "mean_ceiling": _mean(
        p["ceiling"] for p in pairs), "by_window": by_window, "goals": goals}


def run_switching_benchmark(config: SwitchingBenchmarkConfig, *, command: str | None = None,
                            progress: Any = None) -> ExperimentRecord:
    """Every pair × seed (one task each, in parallel under the joblib backend in force).

    ``numbers``: ``rows`` (pair, seed, window_s, n_windows, n_switches, ceiling, accuracy per
    variant), then :func:`summarise` (``pairs``, ``mean_accuracy``, ``mean_ceiling``,
    ``by_window``, ``goals``), ``variants``, ``recommended``.
    """
    cfg = config
    index = {p: i for i, p in enumerate(cfg.pairs)}
    tasks = [(p, s, cfg, index[p]) for p in cfg.pairs for s in cfg.seeds]
    rows = [r for result in run_tasks(_pair_task, tasks, progress=progress) for r in result]
    numbers = {"rows": rows, **summarise(rows, cfg.variants, cfg.recommended),
               "variants": list(cfg.variants), "recommended": cfg.recommended}
    return ExperimentRecord(
        "switching_benchmark", cfg, numbers, provenance(cfg.seeds[0], command=command),
        description=(
            "Unsupervised terrain learning on fast switching: every pair of the rod's surfaces, "
            "one drive per seed with stays uniform in stay_s, cut into windows of each length. "
            "accuracy: fraction of windows grouped right under the best label permutation; "
            "ceiling: a supervised QDA on the same windows (5 contiguous folds). pairs: means "
            "over seeds and window lengths."
        ),
    )
