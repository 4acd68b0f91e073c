"""Matplotlib figures. Imported only by :mod:`feeler.cli` and :mod:`feeler.reproduce`.

Every function takes results (arrays, result objects) and returns a
:class:`matplotlib.figure.Figure`; nothing here computes what it draws.
"""

from feeler.viz.figures import (
    confusion_figure,
    pca_sweep_figure,
    phase_randomization_figure,
    save_figure,
    signal_panel_figure,
)
from feeler.viz.trajectory import trajectory_figure
from feeler.viz.whisker import (
    distance_fit_figure,
    texture_trace_figure,
    window_accuracy_figure,
)

__all__ = [
    "confusion_figure",
    "distance_fit_figure",
    "pca_sweep_figure",
    "phase_randomization_figure",
    "save_figure",
    "signal_panel_figure",
    "texture_trace_figure",
    "trajectory_figure",
    "window_accuracy_figure",
]
