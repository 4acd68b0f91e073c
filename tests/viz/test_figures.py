"""Figures draw what they are given (checked on the artists, not on pixels)."""

from __future__ import annotations

import numpy as np

from feeler.viz import (
    confusion_figure,
    pca_sweep_figure,
    phase_randomization_figure,
    save_figure,
    signal_panel_figure,
)


def test_confusion_figure_writes_each_cell_and_label(tmp_path):
    pct = np.array([[90.0, 10.0], [0.0, 100.0]])
    fig = confusion_figure([("1 s", ["grass", "wood"], pct)])
    ax = fig.axes[0]
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == ["10.0", "100", "90.0"]  # zero cells stay empty
    assert [t.get_text() for t in ax.get_yticklabels()] == ["grass", "wood"]
    path = save_figure(fig, tmp_path / "c.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_pca_figure_plots_train_and_test_per_protocol():
    sweep = {
        "n_components": [1, 2, 3],
        "train_mean": [0.5, 0.7, 0.9],
        "train_std": [0, 0, 0],
        "test_mean": [0.4, 0.6, 0.8],
        "test_std": [0.01, 0.01, 0.01],
    }
    fig = pca_sweep_figure({"paper": sweep, "by run": sweep})
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == [
        "training (paper)",
        "testing (paper)",
        "training (by run)",
        "testing (by run)",
    ]
    line = fig.axes[0].lines[0]
    np.testing.assert_allclose(line.get_ydata(), [50, 70, 90])


def test_signal_panel_one_row_per_surface():
    traces = {"grass": np.zeros(100), "paving": np.ones(100)}
    fig = signal_panel_figure(traces, 4000.0)
    assert len(fig.axes) == 2
    np.testing.assert_allclose(fig.axes[0].lines[0].get_xdata()[-1], 99 / 4000.0)


def test_phase_figure_reports_given_statistics():
    x = np.sin(np.linspace(0, 20, 400))
    fig = phase_randomization_figure(x, -x, 400.0, stats={"kurtosis": (1.25, -0.5)})
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "kurtosis = 1.25" in texts and "kurtosis = -0.50" in texts
    assert len(fig.axes) == 6
