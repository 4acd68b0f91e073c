"""The tactile SLAM section of the CrunchBot (TAROS 2011) report.

:func:`slam_record` runs a short :mod:`feeler.experiments.slam` experiment (the README's numbers
come from the longer published records, ``feeler results --only slam``);
:func:`add_slam_section` renders it: map accuracy and position error against time beside the
known-map particle filter and dead reckoning, the learned map beside the true one, and what
limits it.
"""

from __future__ import annotations

import numpy as np

from feeler.experiments.slam import SlamConfig
from feeler.experiments.slam import run as run_slam
from feeler.reproduce.report import Report
from feeler.viz import save_figure
from feeler.viz.localization import DPI
from feeler.viz.slam import slam_map_figure, slam_time_figure

__all__ = ["add_slam_section", "slam_record"]


def slam_record(runs: int = 2, seconds: float = 60.0, seed: int = 0):
    """A short SLAM experiment (fast observations, walls and obstacles known, 100 particles,
    contact tables of 4 cm × 32 headings as the report's localisation runs)."""
    return run_slam(SlamConfig(runs=runs, seconds=seconds, seed=seed, cell_m=0.04,
                               n_headings=32))


def _per_texture(figs) -> list[list[str]]:
    """Per true texture: crossed free tiles over all runs, and how many the map got right."""
    textures = figs["arena"]["textures"]
    truth, free = np.asarray(figs["true_map"]), np.asarray(figs["free_tiles"], bool)
    learned, crossed = np.asarray(figs["learned_map"]), np.asarray(figs["crossed"], bool)
    rows = []
    for t, name in enumerate(textures):
        mask = crossed & free[None] & (truth == t)[None]
        best = learned.argmax(axis=2)
        right = int((mask & (best == t)).sum())
        called = [int((mask & (best == k)).sum()) for k in range(len(textures))]
        rows.append([name, int(mask.sum()), right,
                     ", ".join(f"{textures[k]} {c}" for k, c in enumerate(called)
                               if k != t and c)])
    return rows


def add_slam_section(report: Report, record) -> Report:
    """Render a :func:`slam_record` into ``report``."""
    out = report.out_dir
    out.mkdir(parents=True, exist_ok=True)
    n, figs, c = record.numbers, record.figures, record.config
    report.heading("Tactile SLAM: the floor map learned by feel")
    report.paragraph(
        "The same robot, arena and exploration, but the tiles' textures are unknown: a "
        "Rao-Blackwellised particle filter (`feeler sim slam`) gives each of its "
        f"{c.particles} particles a texture posterior per 0.5 m tile (uniform prior), folds "
        "the floor whiskers' readings into it at that particle's whisker tips, and weighs the "
        "particle by how well its own map predicts each reading and by the object whiskers' "
        f"contacts with the known walls and obstacles. {record.description}")
    report.table(
        ["", "value"],
        [["map accuracy, free tiles (median over runs)", f"{n['map_accuracy_median']:.2f}"],
         ["map accuracy, crossed free tiles", f"{n['map_accuracy_crossed_median']:.2f}"],
         ["map log loss (nats; uniform 1.10)", f"{n['map_log_loss_median']:.2f}"],
         ["median position error, SLAM (m)", f"{n['median_error_m']:.3f}"],
         ["median position error, known map (m)", f"{n['known_map_median_error_m']:.3f}"],
         ["median position error, dead reckoning (m)", f"{n['odometry_median_error_m']:.3f}"],
         ["runs ending better than dead reckoning",
          f"{100 * n['better_than_odometry_fraction']:.0f} %"],
         ["SLAM step (ms)", f"{n['ms_per_step']:.2f}"]])
    save_figure(slam_time_figure(figs), out / "slam_time.png", dpi=DPI)
    report.figure("slam_time.png", "Left: share of the free tiles whose most probable texture "
                  "is right, against time. Right: position error of SLAM, of the particle "
                  "filter on the known map and of dead reckoning on the same runs.")
    save_figure(slam_map_figure(figs), out / "slam_map.png", dpi=DPI)
    report.figure("slam_map.png", "The true map and the map learned in run 1 (paler: less "
                  "sure; hatched: never crossed by a floor whisker; red cross: wrong).")
    report.heading("What limits it", 3)
    crossed = n["crossed_tiles"]
    report.paragraph(
        f"Tiles never felt: the floor whiskers crossed {min(crossed)}–{max(crossed)} of the "
        f"{n['free_tiles']} free tiles per run in {c.seconds:g} s; the others stay uniform and "
        "count as wrong, so the map accuracy over all free tiles is bounded by the exploration "
        "(the published 600 s runs cross most of them). Texture confusion: the classifier's "
        "accuracy on the chain's test windows is "
        + ", ".join(f"{100 * float(a):.0f} %" for a in
                    np.ravel(figs["chain"]["texture_accuracy"]))
        + " per floor whisker; readings over a tile edge (a whisker caught on a tile step) are "
        "wrong in bursts, and a tile read only at its edge can be learned wrong. Crossed free "
        "tiles by true texture over all runs, and what the learned map calls the wrong ones:")
    report.table(["true texture", "crossed tiles", "right", "called instead"],
                 _per_texture(figs))
    return report
