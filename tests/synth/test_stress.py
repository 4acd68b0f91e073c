"""The many-class stress set: uneven class sizes, one resonance per class."""

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.synth import resonance_classes


def test_uneven_classes_each_with_its_own_resonance():
    X, y = resonance_classes(n_classes=20, n_windows=600, n_samples=512, n_channels=2, rng=3)
    labels, counts = np.unique(y, return_counts=True)
    assert len(labels) == 20 and counts.min() >= 1 and len(y) >= 600
    assert counts.max() > 10 * np.median(counts) or counts.min() <= 2  # very uneven
    P = np.abs(np.fft.rfft(X, axis=-1)) ** 2
    peak = np.array([P[y == c, 0].mean(axis=0).argmax() for c in labels])
    assert np.all(np.diff(peak) >= 0) and peak[-1] > peak[0]  # frequency rises with the class
    # the second channel resonates 5 % higher
    second = np.array([P[y == c, 1].mean(axis=0).argmax() for c in labels])
    assert np.all(second >= peak)
    again = resonance_classes(n_classes=20, n_windows=600, n_samples=512, n_channels=2, rng=3)
    np.testing.assert_array_equal(again[0], X)


def test_refusals():
    with pytest.raises(ParameterError, match="n_classes"):
        resonance_classes(n_classes=1)
    with pytest.raises(ParameterError, match="n_windows"):
        resonance_classes(n_classes=5, n_windows=3)
