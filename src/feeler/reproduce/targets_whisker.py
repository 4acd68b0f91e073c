"""The rows of the whisker report (CrunchBot, TAROS 2011) that carry a paper's, peer's or goal.

:func:`crunchbot2011_targets`: the distance table against the paper's standard errors, and
the stationary naive Bayes of the window sweep against Lepora et al. (2010).
:func:`localization_targets`: the filters × starts table against feeler's localisation goals
and dead reckoning. Both read the same results the report's tables print.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from feeler.reproduce.shortfalls import Target

__all__ = ["DISTANCE", "LOCALIZATION", "LOCALIZATION_GOALS", "SWEEP", "crunchbot2011_targets",
           "localization_targets"]

DISTANCE = "Contact distance (Fig. 5 and the standard errors)"
SWEEP = "Accuracy against window length"
LOCALIZATION = "Filters × starts"

_DISTANCE_WHY = {
    "line": ("one straight line per whisker cannot follow the curved deflection–distance law "
             "of a tapered whisker over 60 mm; the paper's whiskers and fit range differ from "
             "the synthetic ones"),
    "mechanics": ("fits the tapered-beam law the synthetic whiskers are made from, so what it "
                  "misses is the synthetic noise; the cross-law table tests it on the "
                  "independent elastica law, but a real whisker's curvature, follicle and "
                  "friction are in neither law: on a real whisker expect more"),
}


def _distance(res: Mapping[str, Any], paper: Mapping[str, Any]) -> list[Target]:
    d = res.get("distance", {})
    models = d.get("models", {})
    out = []
    keys = [str(k + 1) for k in range(d.get("n_whiskers", 0))] + ["combined"]
    for k in keys:
        want = paper["std_error_mm"].get(k)
        if want is None:
            continue
        row = "combined" if k == "combined" else f"whisker {k}"
        for model in ("line", "mechanics"):
            m = models.get(model)
            if m is None or k not in m["std_error_mm"]:
                continue
            got = float(m["std_error_mm"][k])
            why = _DISTANCE_WHY[model]
            if k != "combined":
                why += ("; feeler's whisker " + k + " is a synthetic whisker drawn with "
                        "manufacturing variation, not the paper's whisker " + k)
            out.append(Target(
                DISTANCE, (row,), f"contact distance, {model} model, {row}, standard error",
                float(want), got, "lower", f"{want:.2f} mm", f"{got:.2f} mm", why,
                floor=0.1))
    return out


def _sweep(res: Mapping[str, Any], paper: Mapping[str, Any]) -> list[Target]:
    lep = paper["lepora2010"]
    rows = res.get("window_sweep", {}).get("rows", [])
    out = []
    for stream, target in (("one axis (wx)", lep["one_stream_percent"]),
                           ("both axes", lep["both_streams_percent"])):
        for w in (lep["good_window_s"], lep["best_window_s"]):
            r = next((r for r in rows if r["model"] == "naive-bayes" and r["stream"] == stream
                      and abs(r["window_s"] - w) < 1e-9), None)
            if r is None:
                continue
            m, sd = 100 * r["accuracy_mean"], 100 * r["accuracy_std"]
            out.append(Target(
                SWEEP, (f"naive-bayes, {stream}", f"{1000 * w:g} ms"),
                f"texture, stationary naive Bayes, {stream}, {1000 * w:g} ms (by run)",
                float(target), m, "higher", f"≈ {target:.0f} % (Lepora et al. 2010, our "
                "reading)", f"{m:.1f} ± {sd:.1f} %",
                "split by run (Lepora et al.'s figures need not hold out whole runs); the "
                "stationary model sees only each texture's histogram of deflections, and the "
                "synthetic textures' histograms overlap", spread=sd, floor=1.0,
                source="Lepora et al. 2010"))
    return out


def crunchbot2011_targets(res: Mapping[str, Any], paper: Mapping[str, Any]) -> list[Target]:
    """Every distance-table row with a paper figure (both models) and the naive Bayes rows
    of the window sweep at Lepora et al.'s good (100 ms) and best (500 ms) windows."""
    return _distance(res, paper) + _sweep(res, paper)


#: feeler's localisation goals: (start, filters, metric, better, target, strict, text).
#: ``"dead reckoning"`` as target: the row's own dead-reckoning median (to beat).
LOCALIZATION_GOALS = (
    ("tracked", ("foveal", "multi", "particle", "grid", "ekf"), "median_error_m", "lower",
     "dead reckoning", True, "below dead reckoning"),
    ("tracked", ("foveal", "multi", "particle", "grid", "ekf"), "median_error_m", "lower",
     0.10, False, "≤ 0.10 m (goal)"),
    ("tracked", ("foveal", "multi", "particle", "grid", "ekf"), "converged_fraction", "higher",
     0.8, False, "≥ 80 % (goal)"),
    ("global", ("grid", "particle"), "converged_fraction", "higher", 0.8, False,
     "≥ 80 % (goal)"),
    ("kidnapped", ("particle",), "converged_fraction", "higher", 0.7, False, "≥ 70 % (goal)"),
)

_UNOBSERVED = ("floor texture is only 3 classes over 0.5 m tiles: between borders and contacts "
               "the position is unobserved")


def _ekf_why(d: Mapping[str, Any]) -> str:
    """What the record shows about the EKF's updates."""
    final, odo = d["final_error_m"], d["odometry_final_error_m"]
    rule = ("its Gaussian likelihood uses a whisker contact only where the belief's mean also "
            "expects one within the whisker's reach (a contact the mean does not predict cannot "
            "be linearised) and ignores the texture, whose likelihood is not Gaussian")
    if list(final) == list(odo):
        both = " / ".join(f"{x:.4f}" for x in final)
        return (rule + f"; started 0.2 m from the truth, its mean expected none of the contacts "
                f"of these runs, so it never updated: its final errors are dead reckoning's "
                f"exactly ({both} m for both). Over longer runs a contact eventually falls where "
                "the mean expects one and it corrects (the README's 300 s runs)")
    return rule + "; too few contacts matched at the mean to correct the drift in these runs"


def _localization_why(filt: str, start: str, d: Mapping[str, Any]) -> str:
    if filt == "ekf":
        return _ekf_why(d)
    if start == "global":
        return ("a short run does not meet enough distinct tiles and walls to rule out the "
                "arena's symmetric poses")
    if start == "kidnapped":
        return ("random particles are injected only when the fit collapses; a 1 m jump onto a "
                "like tile keeps the fit plausible")
    if filt == "foveal":
        return ("one Gaussian refitted at the mode of an 11³ fovea: where the likelihood is "
                "multimodal (tile borders, corners) it can lock onto a wrong mode and not "
                "recover (see “Where one Gaussian is not enough”); " + _UNOBSERVED)
    return _UNOBSERVED


def localization_targets(records: Iterable[Mapping[str, Any]]) -> list[Target]:
    """The filters × starts table's cells that :data:`LOCALIZATION_GOALS` names.

    ``records`` are ``feeler sim localize`` numbers (one per filter × start), the data the
    table prints: median error, runs converged, dead reckoning's median.
    """
    out = []
    for d in records:
        f, start = d["filter"], d["start"]
        where = f"{d['runs']} run(s) of {d['seconds']:g} s"
        for g_start, filters, key, better, target, strict, text in LOCALIZATION_GOALS:
            if start != g_start or f not in filters:
                continue
            got = float(d[key])
            label = text.replace(" (goal)", "")
            if target == "dead reckoning":
                target = float(d["odometry_median_error_m"])
                text = f"below dead reckoning ({target:.3f} m)"
            pct = key == "converged_fraction"
            name = "runs converged" if pct else "median error"
            out.append(Target(
                LOCALIZATION, (f,),
                f"localisation, {f}, {start}: {name} {label}",
                float(target), got, better, text,
                (f"{100 * got:.0f} %" if pct else f"{got:.3f} m") + f" ({where})",
                _localization_why(f, start, d), strict=strict, source="goal"))
    return out
