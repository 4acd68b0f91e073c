"""The localisation section of the CrunchBot (TAROS 2011) report.

:func:`localization_records` runs the experiments (:mod:`feeler.experiments.localization`,
:mod:`feeler.experiments.localization_scenarios`); :func:`add_localization_section` renders
their records into a :class:`~feeler.reproduce.report.Report`: the arena, the likelihood maps
of single observations, the vinyl → rough carpet crossing, the table filters × starts with dead
reckoning beside them, and the run where the fovea fails. Every number comes from a record;
the seeds are stated.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from feeler._validation import check_int, check_real
from feeler.experiments.localization import STARTS, LocalizationConfig
from feeler.experiments.localization import run as run_localization
from feeler.experiments.localization_scenarios import (
    BoundaryConfig,
    FoveaFailureConfig,
    MapsConfig,
    boundary_crossing,
    fovea_failure,
    likelihood_maps,
)
from feeler.reproduce.report import Report
from feeler.reproduce.targets_whisker import LOCALIZATION
from feeler.viz import save_figure
from feeler.viz.localization import (
    DPI,
    arena_figure,
    boundary_figure,
    error_figure,
    filter_comparison_figure,
    likelihood_map_figure,
)

__all__ = ["LocalizationReportConfig", "add_localization_section", "localization_records"]

FILTER_ORDER = ("foveal", "multi", "particle", "grid", "ekf", "odometry")


@dataclass(frozen=True)
class LocalizationReportConfig:
    """Sizes of the report's localisation runs.

    Attributes
    ----------
    filters : tuple of str
    starts : tuple of str
    runs, seconds : int, float
        Per cell of the table.
    observations : {'full', 'fast'}
    cell_m, n_headings : float, int
        Likelihood tables (the grid filter's cost grows with them).
    boundary_runs, candidates, candidate_seconds : int, int, float
    seed : int
    """

    filters: tuple[str, ...] = FILTER_ORDER
    starts: tuple[str, ...] = STARTS
    runs: int = 3
    seconds: float = 120.0
    observations: str = "fast"
    cell_m: float = 0.04
    n_headings: int = 32
    boundary_runs: int = 5
    candidates: int = 6
    candidate_seconds: float = 120.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_int("runs", self.runs, low=1)
        check_real("seconds", self.seconds, low=20.0)
        check_int("boundary_runs", self.boundary_runs, low=1)
        check_int("candidates", self.candidates, low=1)

    @classmethod
    def quick(cls) -> LocalizationReportConfig:
        """A smoke-sized configuration (about a minute)."""
        return cls(filters=("foveal", "particle", "odometry"), runs=1, seconds=30.0,
                   boundary_runs=2, candidates=2, candidate_seconds=30.0)


def localization_records(config: LocalizationReportConfig | None = None, *,
                         progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run everything the section shows; returns the records by name.

    ``{"maps": record, "boundary": record, "fovea_failure": record,
    "table": [record per filter × start]}``.
    """
    cfg = config or LocalizationReportConfig()
    say = progress or (lambda _msg: None)
    out: dict[str, Any] = {}
    say("likelihood maps")
    out["maps"] = likelihood_maps(MapsConfig(seed=cfg.seed, cell_m=cfg.cell_m,
                                             n_headings=cfg.n_headings))
    say("boundary crossing")
    out["boundary"] = boundary_crossing(BoundaryConfig(runs=cfg.boundary_runs, seed=cfg.seed,
                                                       cell_m=cfg.cell_m,
                                                       n_headings=cfg.n_headings))
    say("fovea failure")
    out["fovea_failure"] = fovea_failure(FoveaFailureConfig(
        candidates=cfg.candidates, seconds=cfg.candidate_seconds, seed=cfg.seed,
        observations=cfg.observations, cell_m=cfg.cell_m, n_headings=cfg.n_headings))
    out["table"] = []
    for start in cfg.starts:
        for f in cfg.filters:
            say(f"{f}, {start}")
            out["table"].append(run_localization(LocalizationConfig(
                filter=f, start=start, runs=cfg.runs, seconds=cfg.seconds, seed=cfg.seed,
                observations=cfg.observations, cell_m=cfg.cell_m, n_headings=cfg.n_headings)))
    return out


def _m(x: float) -> str:
    return f"{x:.3f}"


def add_localization_section(report: Report, records: Mapping[str, Any]) -> Report:
    """Render the localisation records (as :func:`localization_records` returns them)."""
    out = report.out_dir
    out.mkdir(parents=True, exist_ok=True)
    report.heading("Tactile localisation")
    table: Sequence = records.get("table", [])
    first = table[0] if table else None
    if first is not None:
        save_figure(arena_figure(first.figures["arena"]), out / "loc_arena.png", dpi=DPI)
        c = first.config
        report.paragraph(
            f"The robot explores arena {c.arena_seed} (2.5 m, 25 tiles of 0.5 m, 3 obstacles) "
            "with body whisks; odometry and texture classification are off during whisks. "
            f"Whiskers and estimators seed {c.seed}; {c.observations} observations in the "
            f"table; likelihood tables of {100 * c.cell_m:g} cm × {c.n_headings} headings.")
        report.figure("loc_arena.png", "The arena: vinyl, smooth carpet, rough carpet tiles; "
                      "black: obstacles.")
    maps = records.get("maps")
    if maps is not None:
        save_figure(likelihood_map_figure(maps.figures), out / "loc_likelihood_maps.png",
                    dpi=DPI)
        report.heading("Likelihoods of single observations (Fig. 6)", 3)
        rows = [[f"({m['pose'][0]:.2f}, {m['pose'][1]:.2f}, {m['pose'][2]:.2f})",
                 ", ".join(m["textures"]), m["contacts"], m["modes"], f"{m['gaussian_tv']:.2f}"]
                for m in maps.numbers["maps"]]
        report.paragraph(maps.description + f" Seed {maps.config.seed}.")
        report.table(["pose (m, m, rad)", "floor textures", "contacts", "modes",
                      "TV to Gaussian"], rows)
        report.figure("loc_likelihood_maps.png", "Likelihood of one observation over the "
                      "arena (star: the true pose): edges, corners, several modes.")
    bnd = records.get("boundary")
    if bnd is not None:
        save_figure(boundary_figure(bnd.figures), out / "loc_boundary.png", dpi=DPI)
        report.heading("Crossing a vinyl → rough carpet boundary", 3)
        report.paragraph(bnd.description)
        report.table(["filter", "before (m)", "after (m)", "final (m)"], [
            [f, _m(v["along_error_before_m"]), _m(v["along_error_after_m"]),
             _m(v["along_error_final_m"])]
            for f, v in bnd.numbers.items() if isinstance(v, dict)])
        report.figure("loc_boundary.png", "Along-track error of the belief (median, quartiles); "
                      "dotted: the floor whiskers cross the boundary.")
    if table:
        report.heading(LOCALIZATION, 3)
        by = {(r.config.filter, r.config.start): r.numbers for r in table}
        starts = [s for s in STARTS if any(k[1] == s for k in by)]
        filters = [f for f in FILTER_ORDER if any(k[0] == f for k in by)]
        rows = []
        for f in filters:
            row = [f]
            for s in starts:
                n = by.get((f, s))
                row += (["—"] * 3 if n is None else
                        [_m(n["median_error_m"]), f"{100 * n['converged_fraction']:.0f} %",
                         _m(n["odometry_median_error_m"])])
            ms = by[next(k for k in by if k[0] == f)]["ms_per_step"]
            rows.append([*row, f"{ms:.2f}"])
        c = table[0].config
        report.paragraph(
            f"{c.runs} run(s) of {c.seconds:g} s per cell, seed {c.seed}. Median position "
            "error after the first 10 s (median over runs), runs converged (final error < "
            "0.15 m), and dead reckoning from the tracked start belief on the same runs. The "
            "foveal, EKF and odometry filters are local: a global start gives them the uniform "
            "distribution's mean and covariance, which they cannot use.")
        report.table(["filter", *[f"{s}: {h}" for s in starts
                                  for h in ("median (m)", "converged", "dead reckoning (m)")],
                      "ms/step"], rows)
        for s in starts:
            rec = next((r for r in table if r.config.start == s
                        and r.config.filter == "particle"), None)
            if rec is not None:
                name = f"loc_error_particle_{s}.png"
                save_figure(error_figure(rec.figures, f"particle, {s} start"), out / name,
                            dpi=DPI)
                report.figure(name, f"Particle filter, {s} start: position error of every run "
                              "and dead reckoning.")
    ff = records.get("fovea_failure")
    if ff is not None:
        report.heading("Where one Gaussian is not enough", 3)
        n = ff.numbers
        report.paragraph(ff.description + " Converged (final < 0.15 m) over all streams: "
                         + ", ".join(f"{f} {100 * v:.0f} %"
                                     for f, v in n["converged_fraction"].items()) + ".")
        if ff.figures.get("found"):
            save_figure(filter_comparison_figure(ff.figures), out / "loc_fovea_failure.png",
                        dpi=DPI)
            report.figure("loc_fovea_failure.png",
                          f"Stream {n['chosen_candidate']}: the fovea locks onto a wrong mode; "
                          "the other filters keep the right one.")
        else:
            report.paragraph("No stream among the candidates had the fovea lost and another "
                             "filter converged.")
    return report
