"""The names and defaults the command line shows, without importing what they describe.

Every command's ``--help`` lists models, feature sets, clustering methods, filters and
protocols, and the sim commands show their experiments' defaults. Those registries and
configs live beside their implementations (scikit-learn, scipy, numba behind them), so
reading them to build a parser would cost seconds at every start. This module holds copies:
``tests/cli/test_names.py`` checks each entry against the real registry, constant or config,
so the two cannot drift apart.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

__all__ = ["DEFAULTS", "NAMES", "PAPER_TABLE2_TRAIN_S", "defaults_of", "names_of"]

#: Registry or constant (``module:attribute``) → the names it holds: a registry's sorted
#: names (:meth:`feeler._registry.Registry.names`), a tuple's items or a mapping's keys, in
#: their own order.
NAMES: dict[str, tuple[str, ...]] = {
    "feeler.models:MODELS": ("feeler", "forest", "minirocket", "mlp", "naive-bayes", "svm"),
    "feeler.models:CLUSTERERS": ("gmm", "hmm", "kmeans", "window", "windowless",
                                 "windowless-hmm", "windowless-knn", "windowless-linear"),
    "feeler.features:FEATURE_SETS": ("multiband", "multiscale", "paper8", "rich", "spectral"),
    "feeler.localization:FILTERS": ("ekf", "foveal", "grid", "multi", "odometry", "particle"),
    "feeler.evaluation:PROTOCOLS": ("paper", "runs"),
    "feeler.evaluation:SMOOTHERS": ("causal",),
    "feeler.experiments.clustering:SCALINGS": ("log", "standard"),
    "feeler.synth:SYNTHETIC_SEQUENCES": ("synthetic-switching", "synthetic-textured"),
    "feeler.experiments.contour:SENSORS": ("playback", "synthetic"),
    "feeler.experiments.transition:METHODS": ("windowless", "windowless-linear",
                                              "windowless-knn", "gmm"),
    "feeler.experiments.transition:RETURN_PATHS": ("retrace", "fresh"),
    "feeler.experiments.switching:SWITCHING_VARIANTS": (
        "windowless", "windowless-hmm", "windowless-hmm:transitions", "windowless-hmm:full",
        "gmm", "hmm", "window"),
    "feeler.experiments.localization:OBSERVATIONS": ("full", "fast"),
    "feeler.experiments.localization:STARTS": ("tracked", "global", "kidnapped"),
    "feeler.localization.slam:KNOWN": ("obstacles", "walls"),
}

#: Config dataclass (``module:Class``) → the defaults of the fields its command's parser
#: shows (the values of ``Class()``).
DEFAULTS: dict[str, dict[str, Any]] = {
    "feeler.control:FollowerConfig": {"turn_rate_radps": 1.2},
    "feeler.experiments.transition:TransitionConfig": {
        "window_s": 1.0, "hop_s": 0.25, "tolerance": 2, "confirm": 1, "speed_mps": 0.15},
    "feeler.experiments.transition:Table2Config": {
        "n_trials": 20, "methods": ("windowless", "windowless-linear", "gmm"), "seed": 0},
    "feeler.experiments.switching:SwitchingBenchmarkConfig": {
        "seeds": (0, 1, 2), "windows_s": (0.25, 0.5), "stay_s": (1.5, 5.0), "n_stays": 24,
        "variants": NAMES["feeler.experiments.switching:SWITCHING_VARIANTS"],
        "recommended": "windowless-hmm", "scaling": "log"},
    "feeler.experiments.localization:LocalizationConfig": {
        "runs": 5, "seconds": 300.0, "start": "tracked", "seed": 0, "observations": "fast",
        "grid_size": 11, "fovea_sigmas": 3.0, "cell_m": 0.02, "n_headings": 64,
        "arena_seed": 0},
    "feeler.experiments.slam:SlamConfig": {
        "runs": 5, "seconds": 600.0, "particles": 100, "seed": 0, "observations": "fast",
        "known": "obstacles", "arena_seed": 0, "cell_m": 0.02, "n_headings": 64},
    "feeler.experiments.table1:Table1SeedsConfig": {
        "seconds_per_class": 160.0, "runs_per_class": 4, "n_splits": 5},
    "feeler.experiments.speed_sweep:SpeedSweepConfig": {
        "speeds_mps": (0.1, 0.2, 0.3, 0.4, 0.5), "n_splits": 3, "seconds_per_class": 40.0,
        "runs_per_class": 4, "test_runs": 1, "window_s": 1.0, "rig": "robot", "seed": 0},
}

#: The pairs of the rod paper's Table II and their training times, s
#: (``feeler.experiments.transition.PAPER_TABLE2``, its ``train_s``).
PAPER_TABLE2_TRAIN_S: dict[tuple[str, str], float] = {
    ("terrazzo", "tiled_linoleum"): 40.0,
    ("untiled_linoleum", "tiled_linoleum"): 30.0,
    ("computer_room", "carpet"): 10.0,
}


def names_of(key: str) -> tuple[str, ...]:
    """The names of one registry or constant, ``"module:attribute"`` (a key of :data:`NAMES`)."""
    return NAMES[key]


def defaults_of(key: str) -> SimpleNamespace:
    """The parser's defaults of one config, ``"module:Class"`` (a key of :data:`DEFAULTS`),
    as attributes (``defaults_of(...).runs``)."""
    return SimpleNamespace(**DEFAULTS[key])
