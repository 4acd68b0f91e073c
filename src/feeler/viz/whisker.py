"""Figures of the whisker paper (CrunchBot, TAROS 2011): texture trace, distance fit, windows."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

__all__ = ["distance_fit_figure", "texture_trace_figure", "window_accuracy_figure"]

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def texture_trace_figure(
    whiskers: Sequence[Mapping[str, Any]], classes: Sequence[str], rate_hz: float
) -> Figure:
    """A real-time classification trace like CrunchBot's Fig. 4, two rows per whisker.

    Parameters
    ----------
    whiskers : sequence of mapping
        Per floor whisker: ``signal`` (2, n) deflections, ``times_s`` (m,) classification
        times, ``predicted`` (m,) labels, ``segments`` ``[(start_s, end_s, label), ...]`` true
        textures and optionally ``border_times_s``.
    classes : sequence of str
        Class order of the label axis.
    rate_hz : float
        Sampling rate of ``signal``.
    """
    classes = list(classes)
    colour = {c: _COLOURS[i % len(_COLOURS)] for i, c in enumerate(classes)}
    n = len(whiskers)
    fig, axes = plt.subplots(2 * n, 1, figsize=(10, 2.6 * n + 0.6), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for k, w in enumerate(whiskers):
        a_sig, a_cls = axes[2 * k], axes[2 * k + 1]
        sig = np.asarray(w["signal"])
        t = np.arange(sig.shape[1]) / rate_hz
        for ax in (a_sig, a_cls):
            for s0, s1, lab in w["segments"]:
                ax.axvspan(s0, s1, color=colour.get(lab, "grey"), alpha=0.15, lw=0)
            for b in w.get("border_times_s", ()):
                ax.axvline(b, color="k", ls=":", lw=0.7)
        a_sig.plot(t, sig[0], lw=0.4, color="k", label="wx")
        if sig.shape[0] > 1:
            a_sig.plot(t, sig[1], lw=0.4, color="tab:grey", label="wy")
        a_sig.set_ylabel("deflection\n(full scale)", fontsize=8)
        a_sig.set_title(f"floor whisker {k + 1}", fontsize=9)
        a_sig.legend(loc="upper right", fontsize=7)
        idx = np.array([classes.index(p) for p in w["predicted"]])
        a_cls.scatter(w["times_s"], idx, s=6, c=[colour[classes[i]] for i in idx])
        a_cls.set_yticks(range(len(classes)), classes, fontsize=8)
        a_cls.set_ylim(-0.5, len(classes) - 0.5)
        a_cls.set_ylabel("classified", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def distance_fit_figure(
    f1: np.ndarray,
    r_mm: np.ndarray,
    whisker_id: np.ndarray,
    f_grid: np.ndarray,
    curves: Mapping[str, Sequence[np.ndarray]],
) -> Figure:
    """Peak deflection against contact distance with each whisker's fits (CrunchBot Fig. 5).

    Parameters
    ----------
    f1 : ndarray, shape (n,)
        Peak deflection magnitudes of the contacts, full scale.
    r_mm : ndarray, shape (n,)
        Their true distances from the follicle, mm.
    whisker_id : ndarray of int, shape (n,)
    f_grid : ndarray, shape (m,)
        Peak deflections at which the fitted curves are given.
    curves : mapping
        Model name (``line`` solid, others dashed) → one array ``(m,)`` of fitted distances
        per whisker.
    """
    f1, r_mm, wid = np.asarray(f1), np.asarray(r_mm), np.asarray(whisker_id)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for k in np.unique(wid):
        c = _COLOURS[int(k) % len(_COLOURS)]
        m = wid == k
        ax.scatter(r_mm[m], f1[m], s=10, color=c, alpha=0.7, label=f"whisker {int(k) + 1}")
        for name, per_whisker in curves.items():
            ax.plot(np.asarray(per_whisker[int(k)]), f_grid, color=c,
                    ls="-" if name == "line" else "--", lw=1)
    lo, hi = r_mm.min() - 15, r_mm.max() + 10
    ax.set_xlim(lo, hi)
    ax.set_xlabel("contact distance from the follicle r (mm)")
    ax.set_ylabel("peak deflection f1 (full scale)")
    ax.set_title("solid: r = a1 f1 + a0; dashed: mechanics (log r in log f1)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def window_accuracy_figure(
    rows: Sequence[Mapping[str, Any]], *, paper: Mapping[str, float] | None = None
) -> Figure:
    """Accuracy (%) against window length, one line per ``(model, stream)``.

    Parameters
    ----------
    rows : sequence of mapping
        Each with ``model``, ``stream``, ``window_s``, ``accuracy_mean``, ``accuracy_std``.
    paper : mapping, optional
        Lepora et al.'s ``one_stream_percent``, ``both_streams_percent``, ``good_window_s``,
        ``best_window_s``, drawn as grey guides.
    """
    lines: dict[tuple[str, str], list] = {}
    for r in rows:
        lines.setdefault((r["model"], r["stream"]), []).append(r)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, ((model, stream), rs) in enumerate(lines.items()):
        rs = sorted(rs, key=lambda r: r["window_s"])
        w = np.array([r["window_s"] for r in rs])
        m = 100 * np.array([r["accuracy_mean"] for r in rs])
        s = 100 * np.array([r["accuracy_std"] for r in rs])
        ax.errorbar(w, m, yerr=s, marker="o", ms=4, capsize=2, color=_COLOURS[i % 6],
                    ls="-" if model == "naive-bayes" else ":", label=f"{model}, {stream}")
    if paper:
        for key, text in (("one_stream_percent", "Lepora: one stream"),
                          ("both_streams_percent", "Lepora: both")):
            if key in paper:
                ax.axhline(paper[key], color="grey", ls="--", lw=0.8)
                ax.text(0.011, paper[key] + 0.8, text, fontsize=7, color="grey")
        for key in ("good_window_s", "best_window_s"):
            if key in paper:
                ax.axvline(paper[key], color="grey", ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("window length (s)")
    ax.set_ylabel("accuracy (%), split by run")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig
