"""“Where feeler falls short, and why”: the report rows whose figure misses the paper's.

Each function reads a reproduction's results (what ``results.json`` holds) and returns
:class:`Shortfall` rows — the figure, the paper's value, feeler's, and the measured or known
cause. :func:`add_shortfalls_section` writes them as a table and says plainly when nothing
falls short. A row is listed when feeler's figure is more than ``tolerance`` below the paper's
(or, for errors, above it).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from feeler.reproduce.report import Report

__all__ = [
    "Shortfall",
    "add_shortfalls_section",
    "crunchbot2011_shortfalls",
    "giguere2009_shortfalls",
    "localization_shortfalls",
]


@dataclass(frozen=True)
class Shortfall:
    """One figure that misses the paper's."""

    what: str
    paper: str
    feeler: str
    why: str


_PHYSICAL = (
    "the synthetic surfaces are made from physical parameters (plausible magnitudes, not "
    "measurements; feeler.synth.physical), with no pull towards the paper's confusions"
)


def _table2_why(row: Mapping[str, Any]) -> str:
    """The cause of a Table II row's failures: its surfaces' known likeness, and the outcome."""
    outcome = ("an early false detection means the learned classes split one surface; a missed "
               "change, that they put both surfaces in one class")
    if any("linoleum" in s for s in row["pair"]):
        return ("at 0.15 m/s a window of this pair is not always separable: the linoleums "
                "differ only by their finish and by joints every 0.3 m, which half the 1 s "
                "windows do not cross; " + outcome)
    return "the unsupervised classes did not separate this pair in every trial: " + outcome


def giguere2009_shortfalls(res: Mapping[str, Any], paper: Mapping[str, Any], *,
                           tolerance_pct: float = 1.0,
                           band_pct: float = 3.0) -> list[Shortfall]:
    """Rows of Table I, Table II and Fig. 6 that miss the rod paper.

    A Table I row is listed when it falls more than ``tolerance_pct`` below the paper, or (all
    surfaces) lies more than ``band_pct`` above it: the synthetic data are then easier than the
    paper's, which is a miss of the reproduction too.
    """
    out: list[Shortfall] = []
    t1 = res.get("table1", {})
    for w_key, p in paper.get("table1", {}).items():
        d = t1.get(f"{float(w_key):g}s/paper")
        if d is None:
            continue
        for subset, label in (("all", "all surfaces"), ("outdoor", "outdoor only")):
            want = float(p[subset])
            got = 100 * (d["accuracy_mean"] if subset == "all"
                         else d["subsets"].get("outdoor", {}).get("accuracy_mean", float("nan")))
            if got != got:
                continue
            if got < want - tolerance_pct:
                why = ("outdoor windows classified as an indoor surface count as errors (see the "
                       "confusion matrices for which); " + _PHYSICAL
                       if subset == "outdoor" else
                       "the synthetic surfaces at this window length are less separable than "
                       "the real ones; " + _PHYSICAL)
            elif subset == "all" and got > want + band_pct:
                why = ("the synthetic surfaces are more separable than the paper's real ones: "
                       "the joints and finishes that tell the indoor floors apart at the robot's "
                       "0.15 m/s (Table II) also tell them apart at the hand-held rod's speed, "
                       "and the real confusions (wood and untiled linoleum, carpet and dirt) "
                       "are not modelled; " + _PHYSICAL)
            else:
                continue
            out.append(Shortfall(f"Table I, {float(w_key):g} s windows, {label} (paper "
                                 "protocol)", f"{want:.2f} %", f"{got:.1f} %", why))
    for row in res.get("table2", []):
        want, got = 100 * row["paper_success_rate"], 100 * row["success_rate"]
        if got < want - tolerance_pct:
            out.append(Shortfall(
                f"Table II, {' / '.join(row['pair'])}, {row['train_s']:g} s, {row['method']}",
                f"{want:.0f} %", f"{got:.0f} % ({row['early_false']} early false, "
                f"{row['missed']} missed of {row['n_trials']})",
                _table2_why(row),
            ))
    runs = res.get("pca", {}).get("runs")
    if runs and runs.get("test_mean"):
        dims, test = runs["n_components"], runs["test_mean"]
        best = dims[max(range(len(test)), key=test.__getitem__)]
        if best < 6:
            out.append(Shortfall(
                "Fig. 6, test accuracy against PCA dimensions (by run)",
                "no significant gain beyond 6 dimensions",
                f"peak at {best} dimension(s)",
                "on runs the classifier never saw, extra dimensions fit run-specific detail "
                "(over-fitting); under the paper's protocol, whose test windows come from the "
                "training runs, the curve keeps rising as the paper's does",
            ))
    return out


def crunchbot2011_shortfalls(res: Mapping[str, Any], paper: Mapping[str, Any], *,
                             tolerance_mm: float = 0.1,
                             tolerance_pct: float = 1.0) -> list[Shortfall]:
    """The distance table and the window sweep against CrunchBot and Lepora et al."""
    out: list[Shortfall] = []
    dist = res.get("distance", {}).get("models", {})
    want = paper["std_error_mm"]["combined"]
    for model, why in (
        ("line", "one straight line per whisker cannot follow the curved deflection–distance law "
         "of a tapered whisker over 60 mm; the paper's whiskers and fit range differ from the "
         "synthetic ones"),
        ("mechanics", "fits the tapered-beam law the synthetic whiskers are made from, so what "
         "it misses is the synthetic noise; the cross-law table tests it on the independent "
         "elastica law, but a real whisker's curvature, follicle and friction are in neither "
         "law: on a real whisker expect more"),
    ):
        d = dist.get(model)
        if d is not None and d["std_error_mm"]["combined"] > want + tolerance_mm:
            out.append(Shortfall(f"contact distance, {model} model, combined standard error",
                                 f"{want:.2f} mm", f"{d['std_error_mm']['combined']:.2f} mm",
                                 why))
    lep = paper["lepora2010"]
    rows = res.get("window_sweep", {}).get("rows", [])
    for stream, target in (("one axis (wx)", lep["one_stream_percent"]),
                           ("both axes", lep["both_streams_percent"])):
        nb = [r for r in rows if r["model"] == "naive-bayes" and r["stream"] == stream]
        if not nb:
            continue
        best = max(nb, key=lambda r: r["accuracy_mean"])
        got = 100 * best["accuracy_mean"]
        if got < target - tolerance_pct:
            out.append(Shortfall(
                f"texture, stationary naive Bayes, {stream}, best window "
                f"({1000 * best['window_s']:g} ms, by run)",
                f"≈ {target:.0f} % (Lepora et al. 2010, our reading)", f"{got:.1f} %",
                "split by run (the paper's figures mix windows of one recording across train "
                "and test); the synthetic textures' amplitude histograms overlap more than the "
                "real carpets' — the stationary model sees only those histograms",
            ))
    return out


def localization_shortfalls(records: Iterable[Mapping[str, Any]]) -> list[Shortfall]:
    """The localisation goals of the CrunchBot reproduction that the runs miss.

    ``records`` are ``feeler sim localize`` JSON documents (one per filter × start).
    """
    import statistics

    out: list[Shortfall] = []
    for d in records:
        f, start = d["filter"], d["start"]
        if f == "odometry":
            continue
        final = statistics.median(d["final_error_m"])
        odo = statistics.median(d["odometry_final_error_m"])
        where = f"{d['runs']} run(s) of {d['seconds']:g} s"
        if start == "tracked" and final >= odo:
            out.append(Shortfall(
                f"localisation, {f}, tracked: final error below dead reckoning's",
                "below dead reckoning", f"{final:.3f} m vs {odo:.3f} m ({where})",
                "the single Gaussian loses the true mode where the likelihood is multimodal "
                "(tile borders, corners)" if f == "foveal" else
                "the filter's belief left the true pose on this stream; see the error figures",
            ))
        if start == "tracked" and f in ("particle", "multi") and d["median_error_m"] > 0.10:
            out.append(Shortfall(f"localisation, {f}, tracked: median error", "≤ 0.10 m (goal)",
                                 f"{d['median_error_m']:.3f} m ({where})",
                                 "floor texture is only 3 classes over 0.5 m tiles: between "
                                 "borders and contacts the position is unobserved"))
        if start == "global" and f in ("grid", "particle") and d["converged_fraction"] < 0.8:
            out.append(Shortfall(f"localisation, {f}, global start: runs converged",
                                 "≥ 80 % (goal)", f"{100 * d['converged_fraction']:.0f} % "
                                 f"({where})",
                                 "a short run does not meet enough distinct tiles and walls to "
                                 "rule out the arena's symmetric poses"))
        if start == "kidnapped" and f == "particle" and d["converged_fraction"] < 0.7:
            out.append(Shortfall("localisation, particle, kidnapped: runs recovered",
                                 "≥ 70 % (goal)", f"{100 * d['converged_fraction']:.0f} % "
                                 f"({where})",
                                 "random particles are injected only when the fit collapses; "
                                 "a 1 m jump onto a like tile keeps the fit plausible"))
    return out


def add_shortfalls_section(report: Report, rows: Iterable[Shortfall]) -> None:
    """The section "Where feeler falls short, and why" (a table, or a sentence saying none)."""
    rows = list(rows)
    report.heading("Where feeler falls short, and why")
    if not rows:
        report.paragraph("Every figure of this report is within tolerance of the paper's.")
        return
    report.paragraph(
        "Every row below misses the paper's figure; the cause is the measured or known one. "
        "Numbers come from this report's own runs (see `results.json`)."
    )
    report.table(["figure", "paper", "feeler", "why"],
                 [[r.what, r.paper, r.feeler, r.why] for r in rows])
