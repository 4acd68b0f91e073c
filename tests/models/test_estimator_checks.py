"""scikit-learn's conformance suite over every estimator feeler ships.

Add each new estimator (or a configuration that exercises a different code path) to
``ESTIMATORS``; nothing else needs to change.
"""

from sklearn.linear_model import LogisticRegression
from sklearn.tree import DecisionTreeClassifier
from sklearn.utils.estimator_checks import parametrize_with_checks

from feeler.features import FeatureExtractor
from feeler.models import (
    GaussianHMMClustering,
    RadialDistanceRegressor,
    StationaryNaiveBayes,
    WindowClustering,
    WindowlessClustering,
    WindowlessHMM,
    WindowlessKNN,
    WindowlessLinear,
)
from feeler.models.selection import TopFeatures
from feeler.models.vote import GuardedVote

ESTIMATORS = [
    FeatureExtractor(),
    FeatureExtractor("rich", n_thresholds=5, threshold_percentiles=(5.0, 95.0)),
    StationaryNaiveBayes(),
    StationaryNaiveBayes(n_bins=8, alpha=0.5, use_differences=True),
    RadialDistanceRegressor(),
    WindowlessClustering(n_restarts=2, max_iter=50),
    WindowlessLinear(n_restarts=2, max_iter=50),
    WindowlessKNN(n_restarts=2, max_iter=50),
    # seeded: a check that does not set random_state would otherwise draw the EM starts from
    # numpy's global generator, whose state depends on the tests run before
    GaussianHMMClustering(n_init=2, n_iter=20, random_state=0),
    WindowlessHMM(n_restarts=2, n_iter=20, random_state=0),
    WindowClustering(window=4, n_init=2),
    TopFeatures(k=2),
    GuardedVote([("lr", LogisticRegression()), ("tree", DecisionTreeClassifier(random_state=0))],
                safer={"lr": {"C": 0.1}}),
]


#: Sequence models decode each sample with its neighbours (Viterbi, or one label per window of
#: samples), so a subset or a reordering of a sequence is a different sequence.
_CONTEXT = {
    "check_methods_subset_invariance": "decodes each sample with its neighbours",
    "check_methods_sample_order_invariance": "decodes each sample with its neighbours",
}


def _expected_failures(estimator):
    if isinstance(estimator, WindowClustering):
        return {**_CONTEXT, "check_clustering": "one label per window of consecutive samples: "
                "shuffled blobs have no stays to find"}
    if isinstance(estimator, GaussianHMMClustering | WindowlessHMM):
        return _CONTEXT
    return {}


@parametrize_with_checks(ESTIMATORS, expected_failed_checks=_expected_failures)
def test_sklearn_compatible(estimator, check):
    check(estimator)
