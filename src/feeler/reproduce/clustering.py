"""The windowless method against its competitors on every data set (rod paper, §V).

One table: all clustering methods of :data:`feeler.evaluation.CLUSTERING_METHODS` × the
fast-switching synthetic sequence, the rod simulator over the paper's three surface pairs and,
when a path is given, BorealTC runs of two classes interleaved.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from feeler.errors import ParameterError
from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    compare_methods,
    dataset_switching_data,
    recording_switching_data,
    switching_data,
)
from feeler.signals import load_dataset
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
    borealtc: str | None = None,
    borealtc_classes: Sequence[str] = ("ICE", "SNOW"),
    borealtc_window_s: float = 0.5,
) -> list[dict[str, Any]]:
    """All methods × the synthetic switching set, the rod sets (and BorealTC if a path is given).

    Settings: ``SWITCHING`` (2000 samples, mean stay 20, separation 2, noise (1, 2.5)); the rod
    simulator over each pair of :data:`ROD_PAIRS` (24 stretches of 0.5 + Exp(3.5) s, 0.5 s
    windows, paper-8 → standardise → PCA 2); BorealTC runs of ``borealtc_classes`` interleaved
    (``borealtc_window_s`` windows, paper-8 → PCA 2, groups = runs). ``quick`` uses 500
    synthetic samples, the first rod pair with 10 stretches and 2 windowless restarts. Rows are
    :func:`~feeler.evaluation.compare_methods` dicts plus ``data``.
    """
    methods = CLUSTERING_METHODS.names()
    params = {"windowless": {"n_restarts": 2}} if quick else {}
    sets = {
        "synthetic-switching": switching_data(seed=seed, **({"n_samples": 500} if quick else {}))
    }
    for pair in ROD_PAIRS[:1] if quick else ROD_PAIRS:
        sets["rod-" + ",".join(pair)] = rod_switching_data(
            surfaces=pair, seed=seed, n_stretches=10 if quick else 24
        )
    if borealtc is not None:
        sets["borealtc-" + ",".join(borealtc_classes)] = dataset_switching_data(
            load_dataset(borealtc), classes=borealtc_classes, window_s=borealtc_window_s
        )
    rows = []
    for name, (X, z, g) in sets.items():
        for row in compare_methods(X, z, methods=methods, k=2, groups=g, seed=seed, params=params):
            rows.append({"data": name, **row})
    return rows
