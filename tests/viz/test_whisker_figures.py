"""The whisker figures draw what they are given (checked on the artists)."""

from __future__ import annotations

import numpy as np

from feeler.viz import distance_fit_figure, texture_trace_figure, window_accuracy_figure


def test_texture_trace_figure_has_two_rows_per_whisker_and_every_decision():
    w = {"signal": np.zeros((2, 400)), "times_s": [0.1, 0.2], "predicted": ["vinyl", "rough"],
         "segments": [(0.0, 0.1, "rough"), (0.1, 0.2, "vinyl")], "border_times_s": [0.1]}
    fig = texture_trace_figure([w, w], ["rough", "vinyl"], 2000.0)
    assert len(fig.axes) == 4
    pts = fig.axes[1].collections[-1].get_offsets()
    assert np.allclose(pts, [[0.1, 1], [0.2, 0]])  # vinyl is class 1, rough class 0
    assert [t.get_text() for t in fig.axes[1].get_yticklabels()] == ["rough", "vinyl"]


def test_distance_fit_figure_draws_one_curve_per_whisker_and_model():
    f1 = np.array([0.1, 0.2, 0.15, 0.25])
    fig = distance_fit_figure(f1, np.array([130.0, 90.0, 130.0, 90.0]), np.array([0, 0, 1, 1]),
                              np.linspace(0.1, 0.3, 5),
                              {"line": [np.ones(5), np.ones(5)], "mechanics": [np.ones(5)] * 2})
    ax = fig.axes[0]
    assert len(ax.lines) == 4
    assert len(ax.collections) == 2
    assert sorted({ln.get_linestyle() for ln in ax.lines}) == ["-", "--"]


def test_window_accuracy_figure_one_line_per_model_and_stream():
    rows = [{"model": m, "stream": s, "window_s": w, "accuracy_mean": 0.8, "accuracy_std": 0.01}
            for m, s in (("naive-bayes", "one"), ("naive-bayes", "both"), ("mlp", "both"))
            for w in (0.1, 1.0)]
    fig = window_accuracy_figure(rows, paper={"one_stream_percent": 80.0})
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["naive-bayes, one", "naive-bayes, both", "mlp, both"]
    assert fig.axes[0].get_xscale() == "log"
