"""The windowless method against its competitors on every data set (rod paper, §V).

One table: all clustering methods of :data:`feeler.evaluation.CLUSTERING_METHODS` × the
two fast-switching synthetic sequences (Gaussian states; one textured terrain), the rod
simulator over the paper's three surface pairs and, when one is given, a recorded dataset's
runs interleaved class by class.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from feeler.errors import ParameterError
from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    SYNTHETIC_SETS,
    compare_methods,
    dataset_switching_data,
    recording_switching_data,
    switching_data,
)
from feeler.signals import Dataset
from feeler.synth import synth_rod_sequence

__all__ = ["ROD_PAIRS", "clustering_table", "rod_switching_data"]

#: The three surface pairs of the paper's Table II.
ROD_PAIRS = (
    ("terrazzo", "tiled_linoleum"),
    ("untiled_linoleum", "tiled_linoleum"),
    ("computer_room", "carpet"),
)


def rod_switching_data(
    *,
    surfaces: tuple[str, str] = ROD_PAIRS[0],
    n_stretches: int = 24,
    mean_stretch_s: float = 4.0,
    window_s: float = 0.5,
    seed: int = 0,
    pca: int | None = 2,
):
    """(b) The rod simulator driven over two surfaces in alternation, as ``(X, z, groups)``.

    One continuous drive (:func:`~feeler.synth.synth_rod_sequence`, 4 kHz, 0.7 m/s) of
    ``n_stretches`` stretches alternating between the two surfaces, each lasting
    ``0.5 + Exp(mean_stretch_s - 0.5)`` seconds; then
    :func:`~feeler.evaluation.clustering.recording_switching_data` (``window_s`` windows,
    paper-8 → standardise → PCA). ``z`` is 0 for ``surfaces[0]``, 1 for ``surfaces[1]``.
    """
    if not mean_stretch_s > 0.5:
        raise ParameterError(f"mean_stretch_s must be > 0.5, got {mean_stretch_s!r}")
    rng = np.random.default_rng(seed)
    durs = 0.5 + rng.exponential(mean_stretch_s - 0.5, size=n_stretches)
    first = int(rng.integers(2))
    items = [(surfaces[(first + i) % 2], float(d)) for i, d in enumerate(durs)]
    rec = synth_rod_sequence(items, rng=int(rng.integers(2**31)))
    return recording_switching_data(rec, classes=surfaces, window_s=window_s, pca=pca)


def clustering_table(
    *,
    seed: int = 0,
    quick: bool = False,
    dataset: Dataset | None = None,
    dataset_window_s: float = 1.0,
    dataset_classes: Sequence[str] | None = None,
) -> list[dict[str, Any]]:
    """All methods × the synthetic switching sets, the rod sets (and a recorded dataset).

    Settings: ``SWITCHING`` (2000 samples, mean stay 20, separation 2, noise (1, 2.5)) and
    ``TEXTURED`` (the same switching, unit noise, one terrain textured with a shift of 8); the rod
    simulator over each pair of :data:`ROD_PAIRS` (24 stretches of 0.5 + Exp(3.5) s, 0.5 s
    windows, paper-8 → standardise → PCA 2). ``dataset`` (any :class:`~feeler.signals.Dataset`)
    adds its runs of ``dataset_classes`` (default all) interleaved class by class
    (``dataset_window_s`` windows, paper-8 → PCA 2, groups = runs, k = number of classes),
    for example ``load_dataset("…/borealtc")``. ``quick`` uses
    500 synthetic samples, the first rod pair with 10 stretches and 2 windowless restarts. Rows
    are :func:`~feeler.evaluation.compare_methods` dicts plus ``data``.
    """
    methods = CLUSTERING_METHODS.names()
    params = {"windowless": {"n_restarts": 2}} if quick else {}
    small = {"n_samples": 500} if quick else {}
    sets = {
        name: switching_data(seed=seed, preset=name, **small) for name in SYNTHETIC_SETS
    }
    for pair in ROD_PAIRS[:1] if quick else ROD_PAIRS:
        sets["rod-" + ",".join(pair)] = rod_switching_data(
            surfaces=pair, seed=seed, n_stretches=10 if quick else 24
        )
    ks = dict.fromkeys(sets, 2)
    if dataset is not None:
        classes = list(dataset_classes or dataset.classes)
        name = "data-" + ",".join(classes)
        sets[name] = dataset_switching_data(dataset, classes=classes, window_s=dataset_window_s)
        ks[name] = len(classes)
    rows = []
    for name, (X, z, g) in sets.items():
        for row in compare_methods(X, z, methods=methods, k=ks[name], groups=g, seed=seed,
                                   params=params):
            rows.append({"data": name, **row})
    return rows
