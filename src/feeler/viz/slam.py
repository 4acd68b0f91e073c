"""Figures of the tactile SLAM experiment (:mod:`feeler.experiments.slam`).

Each function takes a record's ``figures`` and returns a matplotlib Figure.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from feeler.viz.localization import TEXTURE_COLOURS, draw_arena

__all__ = ["slam_map_figure", "slam_time_figure"]


def slam_time_figure(figs: Mapping[str, Any], title: str = "") -> Figure:
    """Map accuracy (free tiles) and position error against time: every run thin, the
    median thick; the known-map particle filter and dead reckoning beside SLAM."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    tm, acc = np.asarray(figs["map_times_s"]), np.asarray(figs["map_accuracy"])
    for row in acc:
        a1.plot(tm, row, color="tab:green", lw=0.6, alpha=0.35)
    a1.plot(tm, np.median(acc, axis=0), color="tab:green", lw=2, label="median over runs")
    a1.set_ylim(0, 1.02)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("map accuracy (free tiles)")
    a1.legend(fontsize=8, loc="lower right")
    t = np.asarray(figs["times_s"])
    for key, colour, label in (("error_m", "tab:blue", "SLAM (map learned)"),
                               ("known_map_error_m", "k", "particle filter, known map"),
                               ("odometry_error_m", "tab:red", "dead reckoning")):
        e = np.asarray(figs[key])
        a2.plot(t, np.median(e, axis=0), color=colour, lw=1.5, label=label)
        a2.fill_between(t, np.percentile(e, 25, axis=0), np.percentile(e, 75, axis=0),
                        color=colour, alpha=0.15, lw=0)
    a2.set_yscale("log")
    a2.set_xlabel("time (s)")
    a2.set_ylabel("position error (m): median, quartiles")
    a2.legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def slam_map_figure(figs: Mapping[str, Any], run: int = 0) -> Figure:
    """The true map beside one run's learned map: each tile in its most probable texture,
    paler the less sure; hatched: free tiles the floor whiskers never crossed; a cross: wrong."""
    arena = figs["arena"]
    n, s = len(arena["tiles"]), float(arena["tile_m"])
    textures = arena["textures"]
    probs = np.asarray(figs["learned_map"])[run]
    crossed = np.asarray(figs["crossed"])[run]
    truth, free = np.asarray(figs["true_map"]), np.asarray(figs["free_tiles"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.4, 4.4))
    draw_arena(a1, arena)
    a1.set_title("true map")
    draw_arena(a2, arena)
    for j in range(n * n):
        r, c = divmod(j, n)
        x, y = c * s, (n - 1 - r) * s
        if not free[j]:
            continue
        best = int(np.argmax(probs[j]))
        sure = float(probs[j, best])
        a2.add_patch(Rectangle((x, y), s, s, color="white", lw=0))
        a2.add_patch(Rectangle((x, y), s, s, color=TEXTURE_COLOURS.get(textures[best], "#ddd"),
                               alpha=max(0.15, (sure - 1 / len(textures))
                                         / (1 - 1 / len(textures))), lw=0))
        if not crossed[j]:
            a2.add_patch(Rectangle((x, y), s, s, fill=False, hatch="//", ec="0.5", lw=0))
        if best != truth[j] or sure <= 1 / len(textures) + 1e-9:
            a2.plot([x + 0.1 * s, x + 0.9 * s], [y + 0.1 * s, y + 0.9 * s], "r-", lw=1)
            a2.plot([x + 0.1 * s, x + 0.9 * s], [y + 0.9 * s, y + 0.1 * s], "r-", lw=1)
    a2.set_title(f"learned map, run {run + 1}")
    for tex in textures:
        a1.plot([], [], "s", color=TEXTURE_COLOURS.get(tex, "#dddddd"), label=tex, ms=9)
    a1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=8)
    fig.tight_layout()
    return fig
