"""Unsupervised terrain learning: the windowless method against its competitors (rod paper, §V).

Two experiments:

:func:`run_cell`
    One method on one sequence, repeated over seeds — what ``feeler cluster`` runs and each
    cell of the README's clustering table.
:func:`run_table`
    Every method of :data:`feeler.models.CLUSTERERS` × the two synthetic fast-switching
    sequences, the rod simulator over the paper's three surface pairs and, when one is given,
    a recorded dataset's runs interleaved class by class.

Sequences (each ``(X, z, groups)`` in time order): :func:`feeler.synth.switching_data`,
:func:`rod_switching_data` (one drive of the rod simulator over two surfaces in alternation),
:func:`recording_switching_data` (one labelled drive) and :func:`dataset_switching_data` (runs
of a recorded dataset such as BorealTC, interleaved). Scores: accuracy (a fraction) under the
best label permutation, adjusted Rand index, fit time in seconds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sklearn.decomposition import PCA
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import DataError, ParameterError
from feeler.evaluation import compare_methods, run_tasks
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.features import FeatureExtractor
from feeler.models import CLUSTERERS
from feeler.models.scaling import SignedLogScaler
from feeler.signals import Dataset, Recording, WindowSet, load_dataset, make_windows
from feeler.synth import SYNTHETIC_SEQUENCES, switching_data, synth_rod_sequence

__all__ = [
    "AUTO_PCA_MAX_FEATURES",
    "ROD_PAIRS",
    "SCALINGS",
    "ClusterConfig",
    "ClusteringTableConfig",
    "dataset_switching_data",
    "pca_components",
    "recorded_sequence",
    "recording_switching_data",
    "rod_switching_data",
    "run_cell",
    "run_table",
    "window_pipeline_features",
]

#: The three surface pairs of the paper's Table II.
ROD_PAIRS = (
    ("terrazzo", "tiled_linoleum"),
    ("untiled_linoleum", "tiled_linoleum"),
    ("computer_room", "carpet"),
)


# -- sequences ---------------------------------------------------------------------------------


#: How window features are scaled before PCA: ``log`` compresses each feature by a signed log
#: in units of its median magnitude first (:class:`~feeler.models.scaling.SignedLogScaler`),
#: ``standard`` standardises the raw values.
SCALINGS = ("log", "standard")


#: ``pca="auto"`` keeps every feature up to this many, else the paper's 2 components: a
#: full-covariance Gaussian in ``d`` dimensions has ``d (d + 3) / 2`` parameters (44 at 8, 1224
#: at the 48 features of six IMU channels).
AUTO_PCA_MAX_FEATURES = 8


def pca_components(pca: int | str | None, n_features: int) -> int | None:
    """Principal components to keep: ``None`` (all features) or a count.

    ``pca`` is a count, ``None`` or ``0`` (keep the features), or ``"auto"``: all features
    when there are at most :data:`AUTO_PCA_MAX_FEATURES`, else 2.

    >>> pca_components("auto", 8), pca_components("auto", 48), pca_components(0, 8)
    (None, 2, None)
    """
    if pca == "auto":
        return None if n_features <= AUTO_PCA_MAX_FEATURES else 2
    if pca is None or pca == 0:
        return None
    if isinstance(pca, bool) or not isinstance(pca, int | np.integer) or pca < 0:
        raise ParameterError(f"pca must be 'auto' or an integer >= 0, got {pca!r}")
    if pca > n_features:
        raise ParameterError(f"pca must be <= {n_features} (the features), got {pca}")
    return int(pca)


def window_pipeline_features(w: WindowSet, *, features: str = "paper8",
                             pca: int | str | None = 2, scaling: str = "log"):
    """Features of every window → [signed log] → standardise → PCA (the paper keeps 2).

    ``scaling="log"`` (the default) compresses the heavy tails of the moments first: raw, a
    few windows over joints or impacts set each feature's scale and PCA keeps their directions
    instead of the terrains' (on the rod's computer room / carpet at 0.25 s windows, a
    supervised Gaussian classifier reaches 0.61 on the two components of the raw features).
    ``pca``: as :func:`pca_components`.
    """
    check_choice("scaling", scaling, SCALINGS)
    steps = [FeatureExtractor(features, channels=list(w.channels))]
    if scaling == "log":
        steps.append(SignedLogScaler())
    steps.append(StandardScaler())
    n_feat = len(FeatureExtractor(features, channels=list(w.channels)).fit(w.X[:1])
                 .get_feature_names_out())
    try:
        n_comp = pca_components(pca, n_feat)
    except ParameterError as exc:
        raise ParameterError(f"{exc} ({features} features)") from None
    if n_comp is not None:
        steps.append(PCA(n_comp, random_state=0))
    return make_pipeline(*steps).fit_transform(w.X)


def recording_switching_data(
    rec: Recording,
    *,
    classes: Sequence[str],
    window_s: float,
    features: str = "paper8",
    pca: int | None = 2,
    scaling: str = "log",
):
    """One labelled drive over several surfaces as a sequence of windows.

    Windows of ``window_s`` (a window over a change takes the majority label) → features →
    standardise → PCA. Returns ``X`` (n_windows, pca or n_features), ``z`` (index of each
    window's label in ``classes``) and ``groups`` (the recording's run id).
    """
    classes = list(classes)
    w = make_windows([rec], window_s=window_s, straddle="majority")
    extra = sorted(set(w.y.tolist()) - set(classes))
    if extra:
        raise DataError(f"{rec.source}: labels {extra} are not in classes {classes}")
    X = window_pipeline_features(w, features=features, pca=pca, scaling=scaling)
    z = np.array([classes.index(c) for c in w.y])
    return X, z, w.groups


def dataset_switching_data(
    ds: Dataset | Sequence,
    *,
    classes: Sequence[str],
    window_s: float,
    hop_s: float | None = None,
    features: str = "paper8",
    pca: int | None = 2,
    scaling: str = "log",
):
    """Runs of a recorded dataset (e.g. BorealTC), interleaved into one sequence.

    Windows of the runs of ``classes`` are put in time order within each run, and the runs are
    interleaved class by class (A₁, B₁, A₂, B₂, …, then the leftovers), so the switch points are
    the run boundaries. ``groups`` are the runs: no method compares windows across a boundary.
    """
    classes = list(classes)
    if len(classes) < 2 or len(set(classes)) != len(classes):
        raise ParameterError(f"classes must name >= 2 distinct classes, got {classes}")
    recs = list(ds)
    have = sorted({r.label for r in recs if r.label is not None})
    missing = [c for c in classes if c not in have]
    if missing:
        raise DataError(f"classes {missing} not in the dataset; it has {have}")
    by_class = [[r for r in recs if r.label == c] for c in classes]
    order = []
    for i in range(max(len(b) for b in by_class)):
        order += [b[i] for b in by_class if i < len(b)]
    w = make_windows(order, window_s=window_s, hop_s=hop_s)
    idx = np.lexsort((w.start_s, _first_seen(w.groups)))
    w = w.subset(idx)
    X = window_pipeline_features(w, features=features, pca=pca, scaling=scaling)
    z = np.array([classes.index(c) for c in w.y])
    return X, z, w.groups


def _first_seen(g: np.ndarray) -> np.ndarray:
    """Rank of each group by its first appearance (keeps the run order of the input)."""
    _, first, inv = np.unique(g, return_index=True, return_inverse=True)
    return np.argsort(np.argsort(first))[inv]


def recorded_sequence(
    ds: Dataset | Sequence,
    *,
    classes: Sequence[str],
    window_s: float,
    hop_s: float | None = None,
    straddle: str = "majority",
    features: str = "paper8",
    pca: int | None = 2,
    scaling: str = "log",
):
    """Recordings whose terrain changes inside a run, in order, as a sequence of windows.

    Every recording is cut into windows in time order (``straddle`` decides a window over a
    change: ``drop`` or the ``majority`` label), the recordings follow each other in the
    dataset's order, windows of other classes are left out; features → standardise → PCA as
    :func:`dataset_switching_data`. The truth comes from the recordings' label segments
    (``.labels.csv`` sidecars).
    """
    classes = list(classes)
    recs = list(ds)
    w = make_windows(recs, window_s=window_s, hop_s=hop_s, straddle=straddle)
    keep = np.flatnonzero(np.isin(w.y, classes))
    if keep.size < 2:
        where = getattr(ds, "root", "the recordings")
        raise DataError(f"{where}: {keep.size} window(s) of {window_s:g} s of the classes "
                        f"{classes}")
    w = w.subset(keep)
    X = window_pipeline_features(w, features=features, pca=pca, scaling=scaling)
    z = np.array([classes.index(c) for c in w.y])
    return X, z, w.groups


def _segment_classes(ds: Dataset) -> list[str]:
    """Every label of the dataset's runs and their label segments, sorted."""
    found = set()
    for r in ds:
        found.update(lab for lab in r.labels if lab is not None)
    return sorted(found)


def rod_switching_data(
    *,
    surfaces: tuple[str, str] = ROD_PAIRS[0],
    n_stretches: int = 24,
    mean_stretch_s: float = 4.0,
    window_s: float = 0.5,
    seed: int = 0,
    pca: int | None = 2,
):
    """The rod simulator driven over two surfaces in alternation, as ``(X, z, groups)``.

    One continuous drive (:func:`~feeler.synth.synth_rod_sequence`, 4 kHz, 0.7 m/s) of
    ``n_stretches`` stretches alternating between the two surfaces, each lasting
    ``0.5 + Exp(mean_stretch_s - 0.5)`` seconds; then :func:`recording_switching_data`
    (``window_s`` windows, paper-8 → standardise → PCA). ``z`` is 0 for ``surfaces[0]``.
    """
    check_real("mean_stretch_s", mean_stretch_s, low=0.5, low_open=True)
    rng = np.random.default_rng(seed)
    durs = 0.5 + rng.exponential(mean_stretch_s - 0.5, size=n_stretches)
    first = int(rng.integers(2))
    items = [(surfaces[(first + i) % 2], float(d)) for i, d in enumerate(durs)]
    rec = synth_rod_sequence(items, rng=int(rng.integers(2**31)))
    return recording_switching_data(rec, classes=surfaces, window_s=window_s, pca=pca)


# -- one cell ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ClusterConfig:
    """One clustering method on one sequence (``feeler cluster``).

    Attributes
    ----------
    data : str
        A synthetic sequence (``synthetic-switching``, ``synthetic-textured``) or a dataset
        path (folder, BorealTC, single recording).
    method : str
        A name of :data:`feeler.models.CLUSTERERS`.
    window_s, hop_s : float
        Windows of a recorded dataset, s (``window_s`` required for one).
    straddle : {"majority", "drop"}
        A window over a terrain change inside a recording: the majority label, or dropped.
    k : int, optional
        Clusters (default: the number of classes).
    classes : tuple of str, optional
        Classes whose runs are interleaved (default: all).
    features : str
        Feature set of each window; ``pca`` components kept (0: none; ``auto``: all features
        up to :data:`AUTO_PCA_MAX_FEATURES`, else 2 — see :func:`pca_components`).
    scaling : {"log", "standard"}
        Signed-log compression of the features before standardising, or none
        (:func:`window_pipeline_features`).
    stat_window : int
        Samples per window of the ``window`` method.
    seed, repeats : int
        Seeds ``seed … seed + repeats - 1``: a new synthetic sequence each time; on a dataset,
        new method seeds.
    give_runs : bool
        Tell the method each window's run (``groups``: no pair of windows across a run
        boundary is compared). Off by default: on interleaved runs the boundaries are exactly
        the terrain changes, which the method should find by itself.
    data_format, channels, rate_hz, topics, resample_hz, labels_topic
        How to read a dataset (as :func:`feeler.signals.load_dataset`; ``labels_topic``: a
        ``std_msgs/msg/String`` topic of ROS bags naming the terrain from each message on).
    """

    data: str
    method: str = "windowless"
    window_s: float | None = None
    hop_s: float | None = None
    straddle: str = "majority"
    k: int | None = None
    classes: tuple[str, ...] | None = None
    features: str = "paper8"
    pca: int | str = "auto"
    scaling: str = "log"
    stat_window: int = 10
    seed: int = 0
    repeats: int = 1
    give_runs: bool = False
    data_format: str = "auto"
    channels: tuple[str, ...] | None = None
    rate_hz: float | None = None
    topics: tuple[str, ...] | None = None
    resample_hz: float | None = None
    labels_topic: str | None = None

    def __post_init__(self) -> None:
        CLUSTERERS.get(self.method)  # unknown name: ParameterError listing the valid ones
        check_int("repeats", self.repeats, low=1)
        check_int("seed", self.seed, low=0)
        if self.pca != "auto":
            check_int("pca", self.pca, low=0)
        check_choice("scaling", self.scaling, SCALINGS)
        check_int("stat_window", self.stat_window, low=2)
        if self.k is not None:
            check_int("k", self.k, low=1)
        check_choice("straddle", self.straddle, ("majority", "drop"))
        if self.synthetic:
            return
        if self.window_s is None:
            raise ParameterError(
                f"window_s is required with a dataset (data={self.data!r}; synthetic "
                f"sequences: {', '.join(SYNTHETIC_SEQUENCES)})"
            )
        check_real("window_s", self.window_s, low=0, low_open=True)
        if self.hop_s is not None:
            check_real("hop_s", self.hop_s, low=0, low_open=True)

    @property
    def synthetic(self) -> bool:
        return self.data in SYNTHETIC_SEQUENCES


def _cell_sequence(cfg: ClusterConfig, seed: int, ds: Dataset | None, info: dict):
    if cfg.synthetic:
        X, z, groups = switching_data(seed=seed, preset=cfg.data)
        return X, z, groups, ["state0", "state1"]
    found = _segment_classes(ds)
    classes = list(dict.fromkeys(cfg.classes)) if cfg.classes else found
    unknown = [c for c in classes if c not in found]
    if unknown:
        raise DataError(f"{ds.root}: classes {unknown} are not in the dataset; it has "
                        f"{found or 'no labels'}")
    if len(classes) < 2:
        what = f"only the class {classes[0]!r}" if classes else "no labelled recording"
        raise DataError(
            f"{ds.root}: clustering needs at least two classes to score against (one "
            f"sub-folder per terrain, or label sidecars), found {what}"
        )
    pca = cfg.pca or None
    extra = {"features": cfg.features, "pca": pca, "scaling": cfg.scaling}
    if all(r.label is not None for r in ds):  # one terrain per run: interleave the runs
        X, z, groups = dataset_switching_data(
            ds, classes=classes, window_s=cfg.window_s, hop_s=cfg.hop_s, **extra)
        info["sequence"] = "interleaved runs"
    else:  # terrain changes inside runs (label sidecars): the recordings in order
        X, z, groups = recorded_sequence(
            ds, classes=classes, window_s=cfg.window_s, hop_s=cfg.hop_s,
            straddle=cfg.straddle, **extra)
        info["sequence"] = "recordings in order"
    return X, z, groups, classes


def run_cell(config: ClusterConfig, *, command: str | None = None,
             progress: Any = None) -> ExperimentRecord:
    """Cluster ``config.data`` with ``config.method`` over ``config.repeats`` seeds.

    ``numbers``: ``method``, ``k``, ``n_windows``, ``accuracy`` (a fraction, the mean over
    seeds), ``ari``, ``seconds``, ``data``, ``classes``, ``seed``; with repeats
    ``accuracy_std``, ``ari_std`` and ``per_seed``; for a dataset ``window_s``, ``features``,
    ``pca``, ``scaling``, ``n_features`` (what the methods see), ``n_runs``; for a synthetic
    sequence its settings under ``synthetic``.
    """
    cfg = config
    ds = None if cfg.synthetic else load_dataset(
        cfg.data, format=cfg.data_format, channels=cfg.channels, rate_hz=cfg.rate_hz,
        topics=cfg.topics, resample_hz=cfg.resample_hz, labels_topic=cfg.labels_topic)
    params = {"window": {"window": cfg.stat_window}}
    runs, seq, info = [], None, {}
    for seed in range(cfg.seed, cfg.seed + cfg.repeats):
        if seq is None or cfg.synthetic:  # a recorded dataset is windowed once
            seq = _cell_sequence(cfg, seed, ds, info)
        X, z, groups, classes = seq
        k = len(classes) if cfg.k is None else cfg.k
        (row,) = compare_methods(X, z, methods=[cfg.method], k=k,
                                 groups=groups if cfg.give_runs else None, seed=seed,
                                 params=params)
        runs.append(row)
        if progress is not None:
            progress(1)
    numbers: dict[str, Any] = {
        "method": cfg.method,
        "k": runs[0]["k"],
        "n_windows": runs[0]["n_samples"],
        "accuracy": float(np.mean([r["accuracy"] for r in runs])),
        "ari": float(np.mean([r["ari"] for r in runs])),
        "seconds": float(np.mean([r["seconds"] for r in runs])),
        "data": str(cfg.data),
        "classes": list(classes),
        "seed": cfg.seed,
        "side_information": ["runs"] if cfg.give_runs else [],
    }
    if cfg.synthetic:
        numbers["synthetic"] = dict(SYNTHETIC_SEQUENCES[cfg.data])
    else:
        numbers.update(window_s=cfg.window_s, hop_s=cfg.hop_s, straddle=cfg.straddle,
                       features=cfg.features, pca=cfg.pca or None, scaling=cfg.scaling,
                       n_features=int(np.shape(X)[1]),
                       n_runs=len(set(np.asarray(groups).tolist())), **info)
    if cfg.repeats > 1:
        numbers.update(
            repeats=cfg.repeats,
            accuracy_std=float(np.std([r["accuracy"] for r in runs])),
            ari_std=float(np.std([r["ari"] for r in runs])),
            per_seed=[{"seed": cfg.seed + i, **{key: r[key] for key in
                                                ("accuracy", "ari", "seconds")}}
                      for i, r in enumerate(runs)],
        )
    if cfg.method == "window":
        numbers["stat_window"] = cfg.stat_window
    return ExperimentRecord(
        "clustering", cfg, numbers, provenance(cfg.seed, command=command),
        description=(
            "One clustering method on one time-ordered sequence. accuracy: fraction of windows "
            "correctly grouped under the best label permutation (mean over seeds); ari: "
            "adjusted Rand index; seconds: fit-and-predict wall time; side_information: what "
            "the method was told besides the features ([] or ['runs'])."
        ),
    )


# -- the table -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class ClusteringTableConfig:
    """Every method × every sequence (the giguere2009 report's clustering table).

    ``quick`` uses 500 synthetic samples, the first rod pair with 10 stretches and 2 windowless
    restarts. ``data`` adds a recorded dataset's runs of ``data_classes`` (default all)
    interleaved class by class (``data_window_s`` windows, paper-8 → PCA 2, k = classes).
    """

    seed: int = 0
    quick: bool = False
    data: str | None = None
    data_format: str = "auto"
    data_channels: tuple[str, ...] | None = None
    data_window_s: float = 1.0
    data_classes: tuple[str, ...] | None = None


def _compare(X, z, methods, k, groups, seed, params):
    # one method failing on one sequence (EM collapsing) leaves its cell empty, not the table
    return compare_methods(X, z, methods=methods, k=k, groups=groups, seed=seed, params=params,
                           on_error="record")


def run_table(config: ClusteringTableConfig, *, dataset: Dataset | None = None,
              command: str | None = None, progress: Any = None) -> ExperimentRecord:
    """Rows of :func:`~feeler.evaluation.compare_methods` plus ``data``, in ``numbers["rows"]``.

    ``dataset`` (already loaded) takes the place of ``config.data``.
    """
    cfg = config
    methods = CLUSTERERS.names()
    params = {"windowless": {"n_restarts": 2}} if cfg.quick else {}
    small = {"n_samples": 500} if cfg.quick else {}
    sets = {name: switching_data(seed=cfg.seed, preset=name, **small)
            for name in SYNTHETIC_SEQUENCES}
    for pair in ROD_PAIRS[:1] if cfg.quick else ROD_PAIRS:
        sets["rod-" + ",".join(pair)] = rod_switching_data(
            surfaces=pair, seed=cfg.seed, n_stretches=10 if cfg.quick else 24
        )
    ks = dict.fromkeys(sets, 2)
    if dataset is None and cfg.data is not None:
        dataset = load_dataset(cfg.data, format=cfg.data_format, channels=cfg.data_channels)
    if dataset is not None:
        classes = list(cfg.data_classes or dataset.classes)
        name = "data-" + ",".join(classes)
        sets[name] = dataset_switching_data(dataset, classes=classes,
                                            window_s=cfg.data_window_s)
        ks[name] = len(classes)
    tasks = [(X, z, methods, ks[name], g, cfg.seed, params) for name, (X, z, g) in sets.items()]
    rows = []
    # one task per sequence, in parallel under the joblib backend in force
    for name, result in zip(sets, run_tasks(_compare, tasks, progress=progress), strict=True):
        rows += [{"data": name, **row} for row in result]
    return ExperimentRecord(
        "clustering_table", cfg, {"rows": rows, "methods": methods, "data_sets": list(sets)},
        provenance(cfg.seed, command=command),
        description=(
            "Every clustering method on every time-ordered sequence. accuracy: fraction under "
            "the best label permutation; ari: adjusted Rand index; seconds: fit time."
        ),
    )
