"""scikit-learn's conformance suite over every estimator feeler ships.

Add each new estimator (or a configuration that exercises a different code path) to
``ESTIMATORS``; nothing else needs to change.
"""

from sklearn.utils.estimator_checks import parametrize_with_checks

from feeler.features import FeatureExtractor
from feeler.models import (
    RadialDistanceRegressor,
    StationaryNaiveBayes,
    WindowlessClustering,
    WindowlessKNN,
    WindowlessLinear,
)

ESTIMATORS = [
    FeatureExtractor(),
    FeatureExtractor("rich", n_thresholds=5, threshold_percentiles=(5.0, 95.0)),
    StationaryNaiveBayes(),
    StationaryNaiveBayes(n_bins=8, alpha=0.5, use_differences=True),
    RadialDistanceRegressor(),
    WindowlessClustering(n_restarts=2, max_iter=50),
    WindowlessLinear(n_restarts=2, max_iter=50),
    WindowlessKNN(n_restarts=2, max_iter=50),
]


@parametrize_with_checks(ESTIMATORS)
def test_sklearn_compatible(estimator, check):
    check(estimator)
