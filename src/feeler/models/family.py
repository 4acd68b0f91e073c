"""``feeler``: feeler's own terrain classifier for unseen runs, any sensor and rate.

Derived channels (IMU magnitudes, wheel speed and load) → the ``multiband`` features of every
channel (log-spaced log band powers, spectral shape, robust time statistics) → the soft vote
(mean of the class probabilities) of two classifiers with different biases:

- ``trees``: a small gradient-boosted tree ensemble (scikit-learn's
  :class:`HistGradientBoostingClassifier`: 30 rounds of 15-leaf trees on 63-bin histograms,
  shrinkage 0.3) on the 80 features with the largest ANOVA F, each split choosing among a random 30 % of them;
- ``linear``: logistic regression (``C = 0.3``) on the 224 largest, standardised, in float32.

With 28 features per channel, the selection only acts beyond 2 channels (trees) and 8
(logistic regression): on BorealTC's IMU (8 channels with the magnitudes) and IMU + wheel (16),
not on the rod (1) or the whisker (2).

Chosen by the mean per-window accuracy, whole runs held out, over four data sets: BorealTC
(IMU; IMU + wheel service; 1.7 s windows), the synthetic rod (4 kHz, 1 s) and the synthetic
whisker set (2 kHz, 0.5 s); 5 splits of seed 1 select, the 5 splits of seed 2 confirm
(``benchmarks/family_candidates.py``, results in ``benchmarks/results/family_candidates.md``).
Mean % over the four sets, seed 1 / seed 2:

- boosted trees alone (the previous model): 84.5 / 87.0;
- trees choosing among 30 % of the features per split: 85.6 / 87.8, kept (+2 % on the rod and
  the whisker set on both seeds, BorealTC unchanged);
- soft vote with logistic regression: 86.0 / 88.6, kept;
- the vote with 30 rounds (shrinkage 0.3) of trees on the 80 features of largest ANOVA F and
  the logistic regression on the 224 largest, in float32 (this model): 86.1 / 89.1 against
  86.1 / 88.9 for the vote of 40 rounds on all features in the same benchmark version (the
  synthetic rod's data had changed since the line above); with 40 rounds 86.1 / 89.3, trees
  on the best 96 86.1 / 89.2, on the best 112 86.0 / 89.0, 112 with 30 rounds 85.9 / 88.8, 80
  with the logistic regression on the best 168 86.1 / 89.2. Kept for its cost: about 3.5
  times less classifier time on BorealTC IMU + wheel, the goal being fit + predict within a
  tenth of MiniRocket's (``benchmarks/accuracy.py``). The logistic regression on float32
  alone changes no accuracy by more than 0.1 %;
- lost: trees with 20 rounds 83.8 / 86.8; logistic regression alone 82.8 / 86.5 (-4 to -5 %
  on BorealTC); on seed 1 alone ridge 82.9, extra trees 84.0, balanced class weights,
  40 windows per leaf or depth-3 trees 84.5 to 85.4 (within the split noise); extra features
  (channel correlations, band coherence, band powers relative to the total, 24 bands,
  band-power spread over sub-windows, 840 MiniRocket kernels) 84.2 to 84.9, none above the
  trees alone;
- not adopted: the gravity direction (mean acceleration over its norm) 86.5 / 88.9, a
  BorealTC-only gain of the robot's attitude, a mounting and slope cue; features minus the
  run's running mean 89.5 / 92.0, which reads the run's past windows (a smoother in disguise)
  and needs run ids at prediction; features centred on their whole run 64.2 (a run is one
  terrain: centring removes the class).

The spread between splits (4-8 % on BorealTC) exceeds most differences.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.features import MultibandFeatures
from feeler.models.classifiers import register_model
from feeler.models.selection import TopFeatures
from feeler.models.vote import GuardedVote

__all__ = ["L2_REGULARIZATION", "SAFER", "feeler_model"]

#: The trees' L2 penalty on leaf values (see ``l2_regularization``).
L2_REGULARIZATION = 0.1

#: The refit of a member that fitted its training windows no better than a constant: trees
#: with a slower, strongly penalised, all-features boosting; a more regularised, longer
#: logistic regression.
SAFER = {
    "trees": {"boost__learning_rate": 0.1, "boost__l2_regularization": 10.0,
              "boost__max_features": 1.0},
    "linear": {"logistic__C": 0.03, "logistic__max_iter": 1000},
}


def as_float32(X):
    """``X`` as float32: the logistic regression's L-BFGS then moves half the bytes per step."""
    return np.asarray(X, dtype=np.float32)


@register_model("feeler")
def feeler_model(
    *,
    features: str = "multiband",
    channels: Sequence[str] | None = None,
    pca: int | None = None,
    random_state: int | None = None,
    max_iter: int = 30,
    learning_rate: float = 0.3,
    max_features: float = 0.3,
    l2_regularization: float = L2_REGULARIZATION,
    C: float = 0.3,
    tree_features: int = 80,
    linear_features: int = 224,
    multiscale: bool | str = "auto",
) -> Pipeline:
    """feeler's model: multiband features with derived channels → boosted trees.

    Parameters
    ----------
    features : str
        Accepted for the common factory signature; the model always computes ``multiband``
        (with derived channels), so any other name than ``multiband`` or ``paper8`` (the
        command line's default) is refused.
    channels : sequence of str, optional
        Channel names: they decide the derived channels (``wx, wy, wz`` → ``gyro_norm`` ...).
    pca : None
        Refused: trees need no decorrelated inputs.
    random_state : int, optional
        Seeds the trees' choice of features per split. With an int, two fits on the same
        windows give the same model (``feeler evaluate --seed`` derives one per split). With
        ``None`` (scikit-learn's convention) each fit draws from numpy's global random state,
        so fits differ slightly from one call to the next.
    max_iter, learning_rate
        Boosting rounds and shrinkage.
    max_features : float in (0, 1]
        Fraction of the features each tree split chooses among.
    l2_regularization : float >= 0
        L2 penalty on the trees' leaf values. Without it a class of a few windows can make a
        leaf's Newton step explode and the trees diverge (training accuracy at chance, by
        ``random_state`` alone, seen on 20 classes); a small penalty bounds every step.
    C : float
        Inverse L2 penalty of the logistic regression.
    tree_features, linear_features : int
        The trees see the ``tree_features`` features with the largest ANOVA F on the
        training windows, the logistic regression the ``linear_features`` largest (all of
        them when there are fewer); see :class:`~feeler.models.selection.TopFeatures`.
    multiscale : {"auto", True, False}
        The multiscale block of :class:`~feeler.features.MultibandFeatures` (a
        frame-averaged spectrum, its cepstrum, its fluctuation over frames: 44 more features
        per channel); ``"auto"`` adds it for windows of 256 samples or more.

    Returns
    -------
    Pipeline
        ``features`` (:class:`~feeler.features.MultibandFeatures`) → ``clf``, a
        :class:`~feeler.models.vote.GuardedVote` of ``trees`` (``select`` → ``boost``)
        and ``linear`` (``select`` → ``scale`` → ``float32`` → ``logistic``); takes windows
        ``(n_windows, n_channels, n_samples)``. A member that fits its training windows no
        better than a constant is refitted with :data:`SAFER` settings or dropped, with a
        :class:`~feeler.errors.FitWarning` (``members_refit_``, ``members_dropped_``).
    """
    if pca is not None:
        raise ParameterError(f"pca must be None for the feeler model (boosted trees), got {pca!r}")
    if features not in ("multiband", "paper8"):
        raise ParameterError(
            f"the feeler model computes its own 'multiband' features, got features={features!r}; "
            "use --features multiband with another model to try the set alone"
        )
    boost = HistGradientBoostingClassifier(
        max_iter=check_int("max_iter", max_iter, low=1),
        learning_rate=check_real("learning_rate", learning_rate, low=0, low_open=True),
        max_leaf_nodes=15,
        max_bins=63,
        max_features=check_real("max_features", max_features, low=0, high=1, low_open=True),
        l2_regularization=check_real("l2_regularization", l2_regularization, low=0),
        early_stopping=False,
        random_state=random_state,
    )
    trees = Pipeline([("select", TopFeatures(check_int("tree_features", tree_features, low=1))),
                      ("boost", boost)])
    linear = Pipeline([
        ("select", TopFeatures(check_int("linear_features", linear_features, low=1))),
        ("scale", StandardScaler()),
        ("float32", FunctionTransformer(as_float32)),
        ("logistic", LogisticRegression(C=check_real("C", C, low=0, low_open=True),
                                        max_iter=300)),
    ])
    clf = GuardedVote([("trees", trees), ("linear", linear)], safer=SAFER)
    if multiscale not in ("auto", True, False):
        raise ParameterError(f"multiscale must be 'auto', True or False, got {multiscale!r}")
    feats = MultibandFeatures(channels=None if channels is None else list(channels),
                              multiscale=multiscale)
    return Pipeline([("features", feats), ("clf", clf)])
