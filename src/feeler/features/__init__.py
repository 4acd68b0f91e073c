"""Features: pure functions of windows, named feature sets and the `FeatureExtractor`."""

from feeler.features.extractor import FeatureExtractor, as_windows
from feeler.features.multiband import (
    MULTIBAND_NAMES,
    MultibandFeatures,
    derive_channels,
    log_band_powers,
    robust_time_stats,
    spectral_shape,
)
from feeler.features.multiscale import (
    MULTISCALE_NAMES,
    multiscale,
    multiscale_reference,
    welch_power,
)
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
    "MULTIBAND_NAMES",
    "MULTISCALE_NAMES",
    "PAPER8_NAMES",
    "SPECTRAL_NAMES",
    "FeatureExtractor",
    "FeatureSet",
    "FitState",
    "MultibandFeatures",
    "as_windows",
    "band_log_power",
    "derive_channels",
    "diff_std",
    "feature_set",
    "kurtosis",
    "log_band_powers",
    "mean",
    "moment5",
    "multiscale",
    "multiscale_reference",
    "quantiles",
    "rms",
    "robust_time_stats",
    "skewness",
    "spectral_centroid",
    "spectral_flatness",
    "spectral_shape",
    "threshold_crossings",
    "total_variation",
    "upper_spectrum",
    "variance",
    "welch_power",
]
