"""Reproduce the whisker experiments of CrunchBot (TAROS 2011), first part.

"CrunchBot: a mobile whiskered robot platform" (TAROS 2011), on feeler's synthetic whiskers
(:mod:`feeler.synth.whisker`):

* **Fig. 4** — a real-time texture trace: two floor whiskers driven over rough carpet → vinyl
  → rough carpet, each classified every 100 ms on its latest 200 samples by a stationary naive
  Bayes trained one texture at a time (§2.4).
* **Fig. 5** — peak deflection against contact distance with the least-squares line of every
  whisker, trained on 5 contacts at each point 10 mm apart over the 50 mm nearest the tip (§3.1).
* **The distance table** — standard error per whisker and combined for the paper's line and for
  the beam-mechanics model, on *held-out* contacts over 60 mm, and the tip/shaft accuracy.
* **Across whisker laws** — both models trained on contacts of the small-deflection cantilever
  or of the large-deflection elastica (:mod:`feeler.synth.whisker_elastica`) and tested on
  each (:mod:`feeler.experiments.distance_laws`), at the paper-like sweep and a larger one.
* **Accuracy against window length** (10 ms … 1 s) with one deflection axis and both, split by
  run, beside Lepora et al. (2010): ≈ 80 % with one stream, ≈ 90 % with both; ≈ 100 ms for good
  and 500 ms for the best decisions. Baselines: GaussianNB on the paper-8 features and the
  paper-8 MLP.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from feeler import __version__, viz
from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.experiments.distance import PAPER_STD_ERROR_MM, distance_experiment
from feeler.experiments.distance_laws import CrossLawConfig
from feeler.experiments.distance_laws import run as run_cross_law
from feeler.experiments.whisker_texture import (
    TextureTraceConfig,
    WindowSweepConfig,
    texture_trace,
    window_sweep,
)
from feeler.reproduce.localization import add_localization_section, localization_records
from feeler.reproduce.progress import Progress, no_progress
from feeler.reproduce.report import Report
from feeler.reproduce.shortfalls import add_shortfalls_section
from feeler.reproduce.slam import add_slam_section, slam_record
from feeler.reproduce.targets_whisker import (
    DISTANCE,
    SWEEP,
    crunchbot2011_targets,
    localization_targets,
)
from feeler.synth.whisker import RATE_HZ

__all__ = ["PAPER", "Crunchbot2011Config", "run"]

logger = logging.getLogger(__name__)

#: The paper's figures (CrunchBot §2.4, §3.1) and Lepora et al. (2010) on the same classifier.
PAPER = MappingProxyType({
    "std_error_mm": PAPER_STD_ERROR_MM,
    "range_tested_mm": 60.0,
    "lepora2010": MappingProxyType({
        "one_stream_percent": 80.0,
        "both_streams_percent": 90.0,
        "good_window_s": 0.1,
        "best_window_s": 0.5,
    }),
    "classify_every_s": 0.1,
    "window_samples": 200,
})



@dataclass(frozen=True)
class Crunchbot2011Config:
    """Settings of the reproduction.

    Attributes
    ----------
    seconds_per_class, runs_per_class : float, int
        Training/evaluation texture data per texture (one texture at a time).
    windows_s : tuple of float
        Window lengths of the accuracy sweep, s.
    baseline_windows_s : tuple of float
        Window lengths at which the GaussianNB and MLP baselines are scored.
    n_splits, baseline_splits : int
        Repeated 70/30 splits by run, for naive Bayes and for the baselines.
    n_bins : int
        Histogram bins of the stationary naive Bayes.
    trace_segments_s : tuple of float
        Durations of the rough carpet → vinyl → rough carpet pieces of the Fig. 4 trace, s.
    trace_tile_m : float or None
        Tile size; the whisker catches on the step at every tile border (None: no borders).
    classify_every_s, trace_window_s : float
        The paper's 0.1 s between classifications on the latest 0.1 s (200 samples).
    n_whiskers : int
        Object whiskers in the distance experiment (the paper: 4).
    test_distances_mm : tuple of float
        Held-out contact distances (default 80–140 mm: the 60 mm range tested).
    test_repeats : int
        Held-out contacts per distance and whisker.
    tip_zone_mm : float
        A contact within this distance of the tip is a tip contact.
    cross_law_sweeps_rad : tuple of float
        Whisk sweeps (rad) of the cross-law distance tables (empty: none). 0.05 is about
        CrunchBot's; 0.12 is near the largest before the nearest contacts saturate the sensor.
    seed : int
    localization_runs, localization_seconds, localization_quick : int, float, bool
        Sizes of the localisation section's runs (quick: smoke-sized).
    slam_runs, slam_seconds : int, float
        Runs of the tactile SLAM section and their length, s (>= 10; kept short: the README's
        SLAM numbers come from the published 600 s records).
    """

    seconds_per_class: float = 60.0
    runs_per_class: int = 4
    windows_s: tuple[float, ...] = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
    baseline_windows_s: tuple[float, ...] = (0.1, 0.5, 1.0)
    n_splits: int = 10
    baseline_splits: int = 4
    n_bins: int = 64
    trace_segments_s: tuple[float, ...] = (8.0, 8.0, 8.0)
    trace_tile_m: float | None = 0.5
    classify_every_s: float = 0.1
    trace_window_s: float = 0.1
    n_whiskers: int = 4
    test_distances_mm: tuple[float, ...] = tuple(float(d) for d in range(80, 141, 5))
    test_repeats: int = 3
    tip_zone_mm: float = 20.0
    cross_law_sweeps_rad: tuple[float, ...] = (0.05, 0.12)
    seed: int = 0
    localization_runs: int = 1
    localization_seconds: float = 60.0
    localization_quick: bool = False
    slam_runs: int = 2
    slam_seconds: float = 60.0

    def localization(self):
        """The sizes of the localisation section's runs."""
        from feeler.reproduce.localization import LocalizationReportConfig

        if self.localization_quick:
            return replace(LocalizationReportConfig.quick(), seed=self.seed)
        return LocalizationReportConfig(
            runs=self.localization_runs, seconds=self.localization_seconds, boundary_runs=3,
            candidates=3, candidate_seconds=self.localization_seconds, seed=self.seed)

    def __post_init__(self) -> None:
        for name in ("seconds_per_class", "classify_every_s", "trace_window_s", "tip_zone_mm",
                     "slam_seconds"):
            check_real(name, getattr(self, name), low=0, low_open=True)
        for name in ("runs_per_class", "n_splits", "baseline_splits", "n_bins", "n_whiskers",
                     "test_repeats", "localization_runs", "slam_runs"):
            check_int(name, getattr(self, name), low=1)
        if self.runs_per_class < 2:
            raise ParameterError(
                f"runs_per_class must be >= 2 (runs are split into train and test), "
                f"got {self.runs_per_class}"
            )
        for name in ("windows_s", "baseline_windows_s", "trace_segments_s", "test_distances_mm"):
            v = tuple(getattr(self, name))
            if (name != "baseline_windows_s" and not v) or any(
                not (np.isfinite(x) and x > 0) for x in v
            ):
                raise ParameterError(f"{name} must be positive numbers, got {v!r}")
        for x in self.cross_law_sweeps_rad:
            check_real("cross_law_sweeps_rad", x, low=0, low_open=True, high=0.3)
        if len(self.trace_segments_s) != 3:
            raise ParameterError(
                "trace_segments_s must give 3 durations (rough carpet, vinyl, rough carpet), "
                f"got {self.trace_segments_s!r}"
            )
        if max(self.test_distances_mm) > 140.0:
            raise ParameterError(
                f"test_distances_mm must be <= 140 mm (the whisker outside the follicle), "
                f"got max {max(self.test_distances_mm)}"
            )
        if self.trace_tile_m is not None and not self.trace_tile_m > 0:
            raise ParameterError(f"trace_tile_m must be > 0 or None, got {self.trace_tile_m!r}")

    @classmethod
    def quick(cls, **changes: Any) -> Crunchbot2011Config:
        """A small configuration for a smoke run of a few seconds."""
        return replace(
            cls(
                seconds_per_class=24.0, runs_per_class=3, windows_s=(0.01, 0.1, 0.5),
                baseline_windows_s=(0.1,), n_splits=3, baseline_splits=2,
                trace_segments_s=(4.0, 4.0, 4.0), test_repeats=2, localization_quick=True,
                slam_runs=1, slam_seconds=20.0,
            ),
            **changes,
        )


# -- the Fig. 4 trace ---------------------------------------------------------------------


# -- contact distance ----------------------------------------------------------------------


# -- accuracy against window length --------------------------------------------------------


# -- the run -------------------------------------------------------------------------------


def run(
    out_dir: str | Path,
    *,
    config: Crunchbot2011Config | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Run the experiments; write ``report.md``, ``report.html``, PNG figures, ``results.json``.

    Parameters
    ----------
    out_dir : path
        Report folder (created).
    config : Crunchbot2011Config, optional
    progress : callable, optional
        ``progress(description, total)`` returns a function called with 1 per finished unit.

    Returns
    -------
    dict
        What ``results.json`` holds (without the raw trace signals).
    """
    cfg = config or Crunchbot2011Config()
    progress = progress or no_progress
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    g_trace, _ = np.random.default_rng(cfg.seed).spawn(2)
    trace_cfg = TextureTraceConfig(
        seconds_per_class=cfg.seconds_per_class, n_bins=cfg.n_bins,
        trace_segments_s=tuple(cfg.trace_segments_s), trace_tile_m=cfg.trace_tile_m,
        classify_every_s=cfg.classify_every_s, trace_window_s=cfg.trace_window_s)
    trace = {"classes": None, "whiskers": None}
    trace_rec = texture_trace(trace_cfg, g_trace, seed=cfg.seed, progress=progress)
    trace["classes"], trace["whiskers"] = trace_rec.numbers["classes"], \
        trace_rec.figures["whiskers"]
    tick = progress("contact distance", 1)
    dist = distance_experiment(
        n_whiskers=cfg.n_whiskers, seed=cfg.seed, test_distances_mm=cfg.test_distances_mm,
        test_repeats=cfg.test_repeats, tip_zone_mm=cfg.tip_zone_mm,
    )
    tick(1)
    tick = progress("distance across whisker laws", len(cfg.cross_law_sweeps_rad))
    laws = []
    for sweep in cfg.cross_law_sweeps_rad:
        laws.append(run_cross_law(CrossLawConfig(
            n_whiskers=cfg.n_whiskers, seed=cfg.seed, sweep_rad=float(sweep),
            test_distances_mm=tuple(cfg.test_distances_mm), test_repeats=cfg.test_repeats,
            tip_zone_mm=cfg.tip_zone_mm)).to_dict())
        tick(1)
    sweep_cfg = WindowSweepConfig(
        seconds_per_class=cfg.seconds_per_class, runs_per_class=cfg.runs_per_class,
        windows_s=tuple(cfg.windows_s), baseline_windows_s=tuple(cfg.baseline_windows_s),
        n_splits=cfg.n_splits, baseline_splits=cfg.baseline_splits, n_bins=cfg.n_bins,
        seed=cfg.seed)
    sweep = dict(window_sweep(sweep_cfg, progress=progress).numbers)
    loc_cfg = cfg.localization()
    n_loc = 3 + len(loc_cfg.filters) * len(loc_cfg.starts)
    tick = progress("localisation", n_loc)
    loc = localization_records(loc_cfg, progress=lambda _msg: tick(1))
    tick = progress("tactile SLAM", 1)
    slam = slam_record(cfg.slam_runs, cfg.slam_seconds, cfg.seed)
    tick(1)

    viz.save_figure(viz.texture_trace_figure(trace["whiskers"], trace["classes"], RATE_HZ),
                    out / "trace.png")
    f5 = dist["fig5"]
    viz.save_figure(
        viz.distance_fit_figure(f5["f1_train"], f5["r_train"], f5["whisker_train"],
                                f5["f_grid"], f5["curves"],
                                held_out=(f5["f1_test"], f5["r_test"], f5["whisker_test"])),
        out / "distance.png",
    )
    viz.save_figure(viz.window_accuracy_figure(sweep["rows"], paper=PAPER["lepora2010"]),
                    out / "window_accuracy.png")
    results: dict[str, Any] = {
        "paper": PAPER,
        "config": asdict(cfg),
        "feeler_version": __version__,
        "trace": {
            "classes": trace["classes"],
            "whiskers": [
                {k: v for k, v in w.items() if k != "signal"} for w in trace["whiskers"]
            ],
        },
        "distance": {k: v for k, v in dist.items() if k != "fig5"},
        "distance_laws": laws,
        "window_sweep": sweep,
        "seconds": round(time.perf_counter() - t0, 1),
    }
    results["localization"] = {
        k: ([r.to_dict() for r in v] if isinstance(v, list) else v.to_dict())
        for k, v in loc.items()
    }
    results["slam"] = slam.to_dict()
    rep = _report(out, results, cfg)
    add_localization_section(rep, loc)
    add_slam_section(rep, slam)
    add_shortfalls_section(rep, crunchbot2011_targets(results, PAPER)
                           + localization_targets(results["localization"]["table"]))
    rep.write(results)
    logger.info("crunchbot2011 report in %s (%.1f s)", out, results["seconds"])
    return results


def _report(out: Path, res: dict, cfg: Crunchbot2011Config) -> Report:
    rep = Report("CrunchBot (TAROS 2011) — whisker texture and contact distance", out)
    rep.paragraph(
        f"Data: feeler's synthetic CrunchBot whiskers (`feeler.synth.whisker`, seed {cfg.seed}): "
        "2 kHz, 16 bit, two deflection axes. feeler "
        f"{res['feeler_version']}, {res['seconds']:.0f} s."
    )
    rep.heading("Fig. 4 — real-time texture classification")
    tr = res["trace"]["whiskers"]
    rep.paragraph(
        "Two floor whiskers, each with its own stationary naive Bayes (trained one texture at a "
        f"time on {len(res['trace']['classes'])} textures), driven over rough carpet → vinyl → "
        f"rough carpet at 0.2 m/s, classified every {cfg.classify_every_s:g} s on the latest "
        f"{cfg.trace_window_s:g} s ({int(round(cfg.trace_window_s * RATE_HZ))} samples). "
        + (f"Tiles of {cfg.trace_tile_m:g} m: at every border the whisker catches on the step. "
           if cfg.trace_tile_m else "")
        + "Accuracy on the trace: "
        + ", ".join(f"whisker {i + 1} {100 * w['accuracy']:.1f} %" for i, w in enumerate(tr))
        + "; one classification takes "
        + ", ".join(f"{w['classify_us_median']:.0f} µs" for w in tr)
        + " (median, one window at a time), against 100 ms between classifications."
    )
    rep.figure("trace.png", "Deflection and classified texture of each floor whisker; shading: "
               "the true texture; dotted lines: tile borders.")
    rep.heading(DISTANCE)
    d = res["distance"]
    rep.paragraph(
        f"{d['n_whiskers']} object whiskers (drawn with manufacturing variation). Training: 5 "
        f"contacts at each of {', '.join(f'{x:g}' for x in d['training_distances_mm'])} mm "
        f"({d['n_train']} contacts). Test: {d['n_test']} **new** contacts at "
        f"{min(d['test_distances_mm']):g}–{max(d['test_distances_mm']):g} mm. Error: RMS of "
        "r̂ − r on the test contacts. *combined*: one fit to all whiskers; *pooled*: each "
        "whisker's own fit, pooled."
    )
    keys = [str(k + 1) for k in range(d["n_whiskers"])] + ["combined", "pooled"]
    rows = []
    for k in keys:
        p = PAPER["std_error_mm"].get(k)
        rows.append([
            k if k in ("combined", "pooled") else f"whisker {k}",
            "—" if p is None else f"{p:.2f}",
            *(f"{d['models'][m]['std_error_mm'][k]:.2f}" for m in ("line", "mechanics")),
            *(f"{d['models'][m]['train_std_error_mm'][k]:.2f}"
              if k in d["models"][m]["train_std_error_mm"] else "—"
              for m in ("line", "mechanics")),
        ])
    rows.append(["tip/shaft accuracy", "—",
                 *(f"{100 * d['models'][m]['tip_shaft_accuracy']:.1f} %"
                   for m in ("line", "mechanics")), "", ""])
    rep.table(["", "paper (mm)", "line, test (mm)", "mechanics, test (mm)",
               "line, train s.e.", "mechanics, train s.e."], rows)
    rep.paragraph(
        "**Read this table with care.** The mechanics model fits the same quasi-static "
        "tapered-beam law the synthetic whisker contacts are made from, so its error here is a "
        "lower bound of what it reaches on a real whisker; the line is the paper's model."
    )
    rep.paragraph(f"Tip contact: within {cfg.tip_zone_mm:g} mm of the tip (r ≥ "
                  f"{140 - cfg.tip_zone_mm:g} mm), decided on the estimated distance.")
    rep.figure("distance.png", "Peak deflection against contact distance: filled, training "
               "contacts; open, held-out contacts; each whisker's line (solid) and mechanics fit "
               "(dashed), drawn over its training range only.")
    if res.get("distance_laws"):
        _cross_law_section(rep, res["distance_laws"])
    rep.heading(SWEEP)
    lep = PAPER["lepora2010"]
    rep.paragraph(
        f"Split by run (70/30, {cfg.n_splits} repeats; baselines {cfg.baseline_splits}), "
        f"{cfg.runs_per_class} runs × {cfg.seconds_per_class / cfg.runs_per_class:g} s per "
        f"texture. Lepora et al. (2010): ≈ {lep['one_stream_percent']:.0f} % with one stream, "
        f"≈ {lep['both_streams_percent']:.0f} % with both; ≈ {1000 * lep['good_window_s']:.0f} "
        f"ms good, {1000 * lep['best_window_s']:.0f} ms best."
    )
    rows_by = {}
    for r in res["window_sweep"]["rows"]:
        rows_by.setdefault((r["model"], r["stream"]), {})[r["window_s"]] = r
    wins = sorted({r["window_s"] for r in res["window_sweep"]["rows"]})
    table = []
    for (model, stream), byw in rows_by.items():
        table.append([f"{model}, {stream}", *(
            f"{100 * byw[w]['accuracy_mean']:.1f} ± {100 * byw[w]['accuracy_std']:.1f}"
            if w in byw else "—" for w in wins)])
    rep.table(["model", *(f"{1000 * w:g} ms" for w in wins)], table)
    rep.figure("window_accuracy.png", "Accuracy (%) against window length (ms), split by run; "
               "grey marks: Lepora et al.'s figures.")
    return rep


def _cross_law_section(rep: Report, laws: list[dict]) -> None:
    """The cross-law tables and what they say about the mechanics model."""
    rep.heading("Contact distance across whisker laws")
    first = laws[0]
    names = first["laws"]
    rep.paragraph(
        "The same whiskers, contact positions, sweeps and noise, the contacts made by one of "
        "two laws: the small-deflection tapered **cantilever** (the law the mechanics model "
        "fits, and the table above) or the large-deflection **elastica**, a tapered rod whose "
        "frictionless contact slides outward as it bends and slips off the tip "
        "(`feeler.synth.whisker_elastica`). Each cell: mean |r̂ − r| of each whisker's own fit "
        "(mm), in brackets the RMS of one fit to all whiskers (the *combined* figure above); "
        f"{first['n_test']} test contacts at "
        f"{min(first['test_distances_mm']):g}–{max(first['test_distances_mm']):g} mm. "
        "Command: `feeler whisker distance --cross-law --sweep-rad <sweep>`."
    )
    rows = []
    for rec in laws:
        for model, by_train in rec["cells"].items():
            for a in names:
                rows.append([f"{rec['sweep_rad']:g}", model, a, *(
                    f"{by_train[a][b]['mae_mm']:.2f} [{by_train[a][b]['std_error_mm']['combined']:.2f}]"
                    for b in names)])
    rep.table(["sweep (rad)", "model", "trained on", *(f"tested on {b}" for b in names)], rows)
    rep.paragraph(_cross_law_reading(laws))


def _cross_law_reading(laws: list[dict]) -> str:
    """One paragraph read off the cross-law numbers (every claim checked against them)."""
    d = laws[0]["test_distances_mm"]
    inner = [i for i, x in enumerate(d) if x <= max(d) - 10]

    def inner_mae(rec, model, a, b):
        by = rec["mae_by_distance_mm"][model][a][b]
        return sum(by[i] for i in inner) / len(inner)

    parts, lead = [], True
    for rec in laws:
        c = rec["cells"]["mechanics"]
        by = rec["mae_by_distance_mm"]["mechanics"]
        worst = 100 * (1 - min(rec["peak_ratio_by_distance"][i] for i in inner))
        ce, cc, ee = (inner_mae(rec, "mechanics", a, b) for a, b in (
            ("cantilever", "elastica"), ("cantilever", "cantilever"), ("elastica", "elastica")))
        line_ce, line_ee = (inner_mae(rec, "line", a, "elastica")
                            for a in ("cantilever", "elastica"))
        lead = lead and ce < line_ce and ee < line_ee
        gap = c["cantilever"]["elastica"]["mae_mm"] - c["cantilever"]["cantilever"]["mae_mm"]
        at_tip = (by["cantilever"]["elastica"][-1] - by["cantilever"]["cantilever"][-1]) / len(d)
        where = "most of it" if gap > 0 and at_tip > 0.5 * gap else "some of it"
        parts.append(
            f"At a {rec['sweep_rad']:g} rad sweep the elastica's peak deflection is at most "
            f"{worst:.1f} % below the cantilever's up to {max(d) - 10:g} mm; there the "
            f"mechanics model trained on the cantilever errs by {ce:.2f} mm on elastica "
            f"contacts against {cc:.2f} mm on its own law and {ee:.2f} mm trained and tested "
            f"on the elastica (the line: {line_ce:.2f} and {line_ee:.2f} mm). Over the whole "
            f"range its error goes from {c['cantilever']['cantilever']['mae_mm']:.2f} to "
            f"{c['cantilever']['elastica']['mae_mm']:.2f} mm, {where} at the tip: "
            f"{100 * rec['lost_contacts']['train']:.0f} % of the elastica's training contacts "
            f"(those nearest {max(d):g} mm) slip off the tip before half the cantilever's "
            f"peak, and a near-zero peak reads as a far contact "
            f"({by['cantilever']['elastica'][-1]:.1f} mm off at {max(d):g} mm)."
        )
    verdict = (
        "So the mechanics model's lead over the line is not just a model tested on its own "
        "law: it holds on the elastica where the contact holds."
        if lead else
        "So on the elastica the mechanics model loses its lead over the line somewhere: part "
        "of that lead came from testing it on its own law."
    )
    return (
        "**What this says about the mechanics model.** " + " ".join(parts) + " " + verdict
        + " But both laws are quasi-static beams with the same small-deflection limit, so this "
        "bounds only the geometric nonlinearity and the sliding contact; a real whisker's "
        "curvature, follicle compliance, friction and dynamics are in neither, and a tip "
        "contact that slips off must be detected as lost rather than given a distance."
    )
