"""``feeler``: feeler's own terrain classifier for unseen runs, any sensor and rate.

Derived channels (IMU magnitudes, wheel speed and load) → the ``multiband`` features of every
channel (log-spaced log band powers, spectral shape, robust time statistics) and, for windows
of 256 samples or more (kHz contact vibration), the ``multiscale`` ones (a frame-averaged
Welch spectrum in 24 bands, its cepstrum, its fluctuation over frames) and the ``dilated``
ones (:mod:`feeler.features.dilated`: MiniRocket's proportion of positive values of 8
dilations x 8 random kernels x 3 bias quantiles fitted on the training windows, 192 per
channel) → the guarded soft vote
(mean of the class probabilities, :class:`~feeler.models.vote.GuardedVote`) of two
classifiers with different biases:

- ``trees``: a small gradient-boosted tree ensemble (scikit-learn's
  :class:`HistGradientBoostingClassifier`: 30 rounds of 15-leaf trees on 63-bin histograms,
  shrinkage 0.3, L2 penalty 0.1 on the leaf values) on the 80 features with the largest
  ANOVA F, each split choosing among a random 30 % of them;
- ``linear``: logistic regression (``C = 0.3``) on the 224 largest, standardised, in float32.

A member whose fit is no better than a constant on its own training windows is refitted with
:data:`SAFER` settings or left out of the vote, with a :class:`~feeler.errors.FitWarning`.

Chosen by the mean per-window accuracy, whole runs held out, over six data sets: BorealTC
(IMU; IMU + wheel service; 1.7 s windows), the synthetic rod (4 kHz, 1 s and 4 s), the
synthetic whisker set (2 kHz, 0.5 s) and the 20-class stress set (the rod's ten surfaces at
two drag speeds); 5 splits each of split seeds 11 and 12, which the reported comparison
(``benchmarks/accuracy.py``, split seed 101) never uses (``benchmarks/family_candidates.py``,
results in ``benchmarks/results/family_candidates.md``; the rows before the dilated block in
its version of commit 568d4bc). Mean % over the six sets, seed 11 / seed 12:

- the previous model (no L2 penalty, multiband features only): 86.5 / 89.3;
- with the L2 penalty 0.1 on the trees' leaves: 86.3 / 89.2 (1.0: 86.5 / 88.9) — no change
  beyond the split noise on these sets, but the previous trees diverge on many uneven classes:
  on the stability table's 50 classes of 1 to 100+ windows they diverged for all four model
  seeds and the previous vote (its diverged trees refitted with the same settings, then left
  out) fitted its own training windows at 74 % at worst, on 20 classes at 92 %; with the
  penalty no member diverged and every configuration (2 to 50 classes, 1 to 16 channels, 170
  to 4000 samples) fits at 100 %;
- with the multiscale block: 88.5 / 90.6 — +3 to +4 points on the synthetic rod
  at 1 s and on the 20-class set, +2 on the whisker set (100 %), BorealTC unchanged (its
  170-sample windows are below the block's 256);
- the multiscale block with L2 1.0: 88.3 / 90.5; with the trees on the best 160 features and
  the logistic regression on the best 448: 88.5 / 90.7, at 1.3 to 1.5 times the cost on
  BorealTC.
- with the dilated kernel block for windows of 256 samples or more (``dilated="auto"``, not
  the default): 88.9 / 91.3
  against 88.5 / 90.6 without it. The synthetic rod at 1 s 96.0 / 96.6 (without: 94.4 /
  95.7; aeon's MiniRocket on the same splits 94.6 / 95.9), at 4 s 97.5 / 97.0 (97.5 / 96.0;
  MiniRocket 95.0 / 95.5), the 20-class set 88.8 / 89.2 (87.6 / 85.4; MiniRocket 85.1 on seed
  11); but the whisker set 99.3 / 98.3 (100 / 100; MiniRocket 99.0 / 99.0). On BorealTC's
  170-sample windows the block costs 7 to 9 points (IMU 66.6 / 75.4 against 73.8 / 81.4),
  hence its 256-sample threshold. Fewer kernels (8 x 4 x 3) or the first difference as a
  second input gained less on the rod (explored on the rod alone, not in the record). The
  block stays off by default: it makes the whisker set trail MiniRocket (and its worst split,
  95 against 98), it takes fit + predict from 1/9.9 to 1/3.9 of MiniRocket's on the whisker
  set and from 1/10 to 1/6.7 on the 20-class set (the cost goal is a tenth), and it has not
  been through the reported 25-split comparison. ``dilated="auto"`` turns it on.

Earlier selections (split seeds 1 and 2, on four sets; the same ``benchmarks/accuracy.py``
now refuses those seeds too) chose the rest of the model: the trees choosing among 30 % of
the features per split (+2 % on the rod and the whisker set), the soft vote with the
logistic regression (+0.5 to +1), 30 rounds at shrinkage 0.3 on the 80 features of largest
ANOVA F and the logistic regression on the 224 largest in float32 (the same accuracy as the
vote on all features, about 3.5 times less classifier time on BorealTC IMU + wheel). Lost
there: logistic regression alone (-4 to -5 % on BorealTC), ridge, extra trees, balanced class
weights, deeper or shallower trees, channel correlations, band coherence, 24 bands of one
periodogram, 840 MiniRocket kernels (84.2 to 84.9 against 84.5 for the trees alone); not
adopted: the gravity direction (a BorealTC-only cue of the robot's attitude) and features
minus the run's running mean (a smoother in disguise, needing run ids at prediction).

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
from feeler.features.dilated import DilatedKernelFeatures
from feeler.features.multiscale import MIN_SAMPLES
from feeler.features.stack import FeatureStack
from feeler.models.classifiers import register_model
from feeler.models.selection import TopFeatures
from feeler.models.vote import GuardedVote

__all__ = ["DILATED", "L2_REGULARIZATION", "SAFER", "feeler_model"]

#: The dilated kernel block's settings (:class:`~feeler.features.dilated.DilatedKernelFeatures`):
#: per channel, 8 dilations x 8 of the 84 kernels x 3 bias quantiles, on the signal alone.
DILATED = {"n_dilations": 8, "n_kernels": 8, "quantiles": (0.25, 0.5, 0.75), "diff": False}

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
    dilated: bool | str = False,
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
        Seeds the trees' choice of features per split and the dilated block's kernels and
        fitting windows. With an int, two fits on the same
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
    dilated : {False, "auto", True}, default=False
        The dilated kernel block (:class:`~feeler.features.dilated.DilatedKernelFeatures`
        with :data:`DILATED` settings, its kernels and bias quantiles drawn and fitted on the
        training windows under ``random_state``): ``"auto"`` adds it for windows of 256
        samples or more, ``True`` always, ``False`` never. Off by default (its cost and the
        whisker set, above). The live worker scores either through its compiled path
        (:func:`feeler.runtime.compile_window_scorer`).

    Returns
    -------
    Pipeline
        ``features`` (:class:`~feeler.features.MultibandFeatures`, or with the dilated block
        a :class:`~feeler.features.stack.FeatureStack` of it and the block) → ``clf``, a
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
    if dilated not in ("auto", True, False):
        raise ParameterError(f"dilated must be 'auto', True or False, got {dilated!r}")
    feats = MultibandFeatures(channels=None if channels is None else list(channels),
                              multiscale=multiscale)
    if dilated is not False:
        feats = FeatureStack(feats, DilatedKernelFeatures(**DILATED, random_state=random_state),
                             min_samples=MIN_SAMPLES if dilated == "auto" else 0)
    return Pipeline([("features", feats), ("clf", clf)])
