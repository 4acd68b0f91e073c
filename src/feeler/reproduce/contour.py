"""The contour-following section of the giguere2009 report and its trajectory figure.

The experiment itself is :mod:`feeler.experiments.contour`; :func:`run_contour_experiment`
runs it and draws ``trajectory.png``, :func:`add_contour_section` adds its section to a report.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from feeler import __version__
from feeler.experiments.contour import PAPER_CONTOUR, ContourExperimentConfig
from feeler.experiments.contour import run as run_contour_record
from feeler.reproduce.progress import Progress, no_progress
from feeler.reproduce.report import Report
from feeler.signals import Recording
from feeler.viz import save_figure
from feeler.viz.trajectory import trajectory_figure

__all__ = ["CONTOUR", "add_contour_section", "inner_outer", "run_contour_experiment", "sensor_rows"]

#: The section's heading.
CONTOUR = "§V and Fig. 8 — contour following"


def run_contour_experiment(
    out_dir: str | Path,
    *,
    config: ContourExperimentConfig | None = None,
    progress: Progress | None = None,
    recordings: Sequence[Recording] | None = None,
) -> dict[str, Any]:
    """Run the contour-following experiment; write ``trajectory.png`` into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Folder for the figure (created).
    config : ContourExperimentConfig, optional
    progress : callable, optional
        ``progress(description, total)`` returns a function called with the number of laps
        just completed (as in :func:`feeler.reproduce.giguere2009.run`).
    recordings : sequence of Recording, optional
        Real recordings instead of the synthetic data (see :func:`build_setup`).

    Returns
    -------
    dict
        ``config``, ``setup`` (data and classifier), ``result``
        (:meth:`~feeler.control.ContourResult.to_dict`), ``paper`` (:data:`PAPER_CONTOUR`),
        ``figure`` (file name) and ``seconds``.
    """
    cfg = config or ContourExperimentConfig()
    progress = progress or no_progress
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tick = progress("contour following (loops)", cfg.loops)
    rec = run_contour_record(cfg, recordings=recordings, progress=tick)
    save_figure(trajectory_figure(rec.figures["track"], rec.figures["result"],
                                  loops=cfg.figure_loops), out / "trajectory.png")
    return {
        "config": asdict(cfg),
        "setup": rec.numbers["setup"],
        "result": rec.numbers["result"],
        "paper": dict(PAPER_CONTOUR),
        "figure": "trajectory.png",
        "seconds": rec.numbers["seconds"],
        "feeler_version": __version__,
        "provenance": rec.provenance.to_dict(),
    }


def inner_outer(setup: dict[str, Any]) -> tuple[str, str]:
    """Which of feeler's sensors runs on the inside of most curves, and which outside."""
    ccw = setup.get("track_direction", "counter-clockwise") == "counter-clockwise"
    return ("left", "right") if ccw else ("right", "left")


def sensor_rows(setup: dict[str, Any]) -> list[tuple[str, str, str]]:
    """The table's on-track rows: ``(label, feeler's sensor, key of PAPER_CONTOUR)``."""
    inner, outer = inner_outer(setup)
    return [
        (f"inner sensor on the track (%) — feeler's {inner}, the paper's right (assumed)",
         inner, "right_on_track_percent"),
        (f"outer sensor on the track (%) — feeler's {outer}, the paper's left (assumed)",
         outer, "left_on_track_percent"),
    ]


def add_contour_section(report: Report, results: dict[str, Any]) -> None:
    """Add the contour-following section (table beside the paper's, Fig. 8) to ``report``."""
    res, setup, cfg = results["result"], results["setup"], results["config"]
    report.heading(CONTOUR)
    report.paragraph(
        f"A robot with two rod sensors at (0.6, ±0.6) m follows a {setup['track_length_m']:.0f} m "
        "loop of paving on grass blind, by feel: forward at 1 m/s; when a sensor is classified "
        "off the paving it halves its speed and turns away until that sensor is back on, drives "
        "straight briefly, then turns back for half the time. Classifier: the paper's (8 "
        f"features → MLP 20-20) on {cfg['window_s']:g} s windows, a decision every "
        f"{cfg['decision_s']:g} s, trained on {len(setup['train_runs'])} runs of "
        f"{len(setup['classes'])} surfaces ({setup['data']}). Sensor: {setup['sensor']} — runs "
        "the classifier never saw. Where the paper is silent (both sensors off at once, the "
        "lag of a 1 s window) the controller's choices are documented in "
        "`feeler.control.contour`."
    )
    inner, outer = inner_outer(setup)
    report.paragraph(
        f"The track is driven {setup.get('track_direction', 'counter-clockwise')}, so the "
        f"{inner} sensor runs on the inside of most curves and the {outer} one meets the outer "
        "edge. The paper does not say which way its track ran; its right sensor stayed on the "
        "track more, so we assume it was the inner one and pair the rows inner with inner."
    )
    lost = "yes — " + str(res["lost_reason"]) if res["lost"] else "no"
    report.table(
        ["", "paper", "feeler"],
        [
            *([label, PAPER_CONTOUR[key], 100 * res[f"{side}_on_track"]]
              for label, side, key in sensor_rows(setup)),
            ["loops completed", PAPER_CONTOUR["loops"], res["loops"]],
            ["lost", "no", lost],
            ["exits (turns) per loop", "—", f"{res['exits_per_loop']:.1f}"],
            ["distance driven the wrong way, after turning round (%)", "—",
             100 * res["backward_m"] / max(res["distance_m"], 1e-9)],
            ["exits at the sharp 90° turn per loop", "usually two",
             f"{res['corner_exits_per_loop']:.1f}"],
            ["simulated time", "—", f"{res['sim_seconds'] / 3600:.1f} h"],
            ["speed of the simulation", "—", f"{res['realtime_factor']:.0f}× real time"],
        ],
    )
    acc = setup.get("held_out_accuracy_track_terrains")
    if acc is not None:
        report.paragraph(f"Held-out accuracy of the classifier on 1 s windows of the track's "
                         f"terrains (test runs): {100 * acc:.1f} %.")
    report.figure(
        results["figure"],
        f"{cfg['figure_loops']} consecutive loops (line) over the track (grey: paving, green: "
        "grass); the start is marked, the inset magnifies the sharp 90° turn.",
    )
