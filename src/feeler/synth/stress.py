"""A classifier stress set: many resonance classes of very uneven size.

Real tactile data sets are often many short recordings of uneven length: a few classes with
hundreds of windows, several with one or two. That is where a boosted-tree ensemble without a
penalty on its leaf values diverges (see :mod:`feeler.models.vote`), so feeler's model is
checked on it across class and channel counts and window lengths
(``benchmarks/family_candidates.py``, ``tests/models/test_family.py``).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from feeler._validation import check_int, check_real, check_rng

__all__ = ["resonance_classes"]


def resonance_classes(
    *,
    n_classes: int = 20,
    n_windows: int = 600,
    n_samples: int = 400,
    n_channels: int = 1,
    concentration: float = 0.3,
    rng: np.random.Generator | int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Windows of ``n_classes`` resonances with class sizes drawn from a Dirichlet.

    Class ``c`` is white noise through a two-pole resonator (pole radius 0.97) at the
    normalised frequency ``0.02 + 0.45 c / n_classes`` cycles per sample (channel ``k`` of a
    window at that frequency times ``1 + 0.05 k``), with gain ``1 + 0.1 c``. The class sizes
    are a multinomial draw of ``n_windows`` with Dirichlet(``concentration``) proportions,
    each at least one window: with the default 0.3 a few classes hold most windows.

    Returns
    -------
    X : ndarray, shape (n, n_channels, n_samples)
        ``n`` is ``n_windows`` plus one window for every class the draw left empty.
    y : ndarray of str, shape (n,)
        ``"t00"``, ``"t01"``, ...

    Examples
    --------
    >>> X, y = resonance_classes(n_classes=5, n_windows=50, n_samples=64, rng=1)
    >>> X.shape[1:], len(np.unique(y))
    ((1, 64), 5)
    """
    k = check_int("n_classes", n_classes, low=2)
    n = check_int("n_windows", n_windows, low=k)
    t = check_int("n_samples", n_samples, low=2)
    m = check_int("n_channels", n_channels, low=1)
    a = check_real("concentration", concentration, low=0, low_open=True)
    gen = check_rng("rng", rng)
    counts = np.maximum(gen.multinomial(n, gen.dirichlet(np.full(k, a))), 1)
    X, y = [], []
    for c, count in enumerate(counts):
        chans = []
        for ch in range(m):
            f = (0.02 + 0.45 * c / k) * (1 + 0.05 * ch)
            poles = [1.0, -2 * 0.97 * np.cos(2 * np.pi * min(f, 0.49)), 0.97**2]
            e = gen.normal(size=(count, t + 100))
            chans.append(lfilter([1.0], poles, e, axis=-1)[:, 100:] * (1 + 0.1 * c))
        X.append(np.stack(chans, axis=1))
        y += [f"t{c:02d}"] * int(count)
    return np.concatenate(X), np.array(y)
