"""Figures of the rod paper (Giguère & Dudek, ICRA 2009): confusion, PCA, signals, phases."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no screen is assumed anywhere feeler draws
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure


def save_figure(fig: Figure, path: str | os.PathLike, *, dpi: int = 110) -> Path:
    """Save ``fig`` as PNG and close it."""
    p = Path(path)
    fig.savefig(p, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return p


def confusion_figure(
    panels: Sequence[tuple[str, Sequence[str], np.ndarray]], *, ncols: int = 2
) -> Figure:
    """Confusion matrices in percent, one panel per ``(title, classes, percent)``.

    Rows are true classes and columns predictions, as ordered in ``classes`` (sorted by
    success in the paper's Fig. 4 and 5); each cell prints its percentage.
    """
    n = len(panels)
    ncols = min(ncols, n)
    nrows = int(np.ceil(n / ncols))
    k = max(len(c) for _, c, _ in panels)
    size = 0.55 * k + 2.5
    fig, axes = plt.subplots(nrows, ncols, figsize=(size * ncols, size * nrows), squeeze=False)
    for ax, (title, classes, pct) in zip(axes.flat, panels, strict=False):
        ax.imshow(np.nan_to_num(pct), vmin=0, vmax=100, cmap="Blues")
        for i in range(len(classes)):
            for j in range(len(classes)):
                v = pct[i, j]
                if np.isfinite(v) and v >= 0.05:
                    ax.text(
                        j,
                        i,
                        f"{v:.1f}" if v < 99.95 else "100",
                        ha="center",
                        va="center",
                        fontsize=7,
                        color="white" if v > 60 else "black",
                    )
        ax.set_xticks(range(len(classes)), classes, rotation=60, ha="right", fontsize=8)
        ax.set_yticks(range(len(classes)), classes, fontsize=8)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.set_title(title, fontsize=10)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.tight_layout()
    return fig


def pca_sweep_figure(sweeps: Mapping[str, dict]) -> Figure:
    """Training and testing accuracy against principal dimensions kept (the paper's Fig. 6).

    ``sweeps`` maps a protocol label to a :meth:`feeler.evaluation.PCASweep.to_dict` result.
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    styles = ["-", "--", ":", "-."]
    for (label, s), ls in zip(sweeps.items(), styles, strict=False):
        d = np.asarray(s["n_components"])
        for key, marker, name in (("train", "o", "training"), ("test", "s", "testing")):
            m = 100 * np.asarray(s[f"{key}_mean"])
            e = 100 * np.asarray(s[f"{key}_std"])
            ax.errorbar(
                d, m, yerr=e, ls=ls, marker=marker, ms=4, capsize=2, label=f"{name} ({label})"
            )
    ax.set_xlabel("principal dimensions kept")
    ax.set_ylabel("classification rate (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def signal_panel_figure(traces: Mapping[str, np.ndarray], rate_hz: float) -> Figure:
    """Raw signal excerpts, one row per surface (the paper's Fig. 2)."""
    n = len(traces)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 1.35 * n + 0.6), sharex=True, squeeze=False)
    lim = max(float(np.max(np.abs(x))) for x in traces.values()) * 1.05
    for ax, (name, x) in zip(axes[:, 0], traces.items(), strict=True):
        t = np.arange(len(x)) / rate_hz
        ax.plot(t, x, lw=0.6, color="k")
        ax.set_ylim(-lim, lim)
        ax.set_ylabel(name, rotation=0, ha="right", va="center", fontsize=9)
        ax.tick_params(labelsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def phase_randomization_figure(
    x: np.ndarray, x_random: np.ndarray, rate_hz: float, *, stats: Mapping[str, tuple] | None = None
) -> Figure:
    """A signal and its phase-randomised twin: signals, amplitude spectra, histograms (Fig. 3).

    ``stats`` optionally maps a statistic name to ``(original, randomised)`` for the legend.
    """
    fig, axes = plt.subplots(3, 2, figsize=(8.0, 6.5))
    t = np.arange(len(x)) / rate_hz
    f = np.fft.rfftfreq(len(x), 1 / rate_hz)
    bins = np.linspace(min(x.min(), x_random.min()), max(x.max(), x_random.max()), 60)
    for col, (sig, title) in enumerate(((x, "recorded"), (x_random, "phase randomised"))):
        axes[0, col].plot(t, sig, lw=0.6, color="k")
        axes[0, col].set_title(title, fontsize=10)
        axes[0, col].set_xlabel("time (s)")
        axes[1, col].semilogy(f, np.abs(np.fft.rfft(sig)) / len(sig) + 1e-12, lw=0.6)
        axes[1, col].set_xlabel("frequency (Hz)")
        axes[1, col].set_ylabel("|A(f)|")
        axes[2, col].hist(sig, bins=bins, color="grey", log=True)
        axes[2, col].set_xlabel("acceleration (full scale)")
        axes[2, col].set_ylabel("count")
        if stats:
            text = "\n".join(f"{k} = {v[col]:.2f}" for k, v in stats.items())
            axes[2, col].text(
                0.98, 0.95, text, transform=axes[2, col].transAxes, ha="right", va="top", fontsize=8
            )
    for ax in axes.flat:
        ax.tick_params(labelsize=8)
    fig.tight_layout()
    return fig
