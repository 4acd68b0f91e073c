"""Features: pure functions of windows, named feature sets and the `FeatureExtractor`."""

from feeler.features.extractor import FeatureExtractor, as_windows
from feeler.features.paper8 import (
    kurtosis,
    mean,
    moment5,
    skewness,
    threshold_crossings,
    total_variation,
    upper_spectrum,
    variance,
)
from feeler.features.sets import (
    FEATURE_SETS,
    PAPER8_NAMES,
    SPECTRAL_NAMES,
    FeatureSet,
    FitState,
    feature_set,
)
from feeler.features.spectral import (
    band_log_power,
    diff_std,
    quantiles,
    rms,
    spectral_centroid,
    spectral_flatness,
)

__all__ = [
    "FEATURE_SETS",
    "PAPER8_NAMES",
    "SPECTRAL_NAMES",
    "FeatureExtractor",
    "FeatureSet",
    "FitState",
    "as_windows",
    "band_log_power",
    "diff_std",
    "feature_set",
    "kurtosis",
    "mean",
    "moment5",
    "quantiles",
    "rms",
    "skewness",
    "spectral_centroid",
    "spectral_flatness",
    "threshold_crossings",
    "total_variation",
    "upper_spectrum",
    "variance",
]
