"""The rows of the rod report (Giguère & Dudek, ICRA 2009) that carry the paper's figures.

Each function reads the reproduction's results (what ``results.json`` holds, the same data the
report's tables print) and returns :class:`~feeler.reproduce.shortfalls.Target` s; the report
lists those that miss. Table headings here are the report's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from feeler.reproduce.contour import CONTOUR, sensor_rows
from feeler.reproduce.shortfalls import Target

__all__ = ["PCA", "PER_CLASS", "TABLE1", "TABLE2", "giguere2009_targets"]

TABLE1 = "Table I — success rate (%)"
PER_CLASS = "Fig. 4 and 5 — confusion matrices"
TABLE2 = "Table II — unsupervised learning, then detecting the transition"
PCA = "Fig. 6 — PCA"

_PHYSICAL = (
    "the synthetic surfaces are made from physical parameters (plausible magnitudes, not "
    "measurements; feeler.synth.physical), with no pull towards the paper's confusions"
)
_EASIER = (
    "the synthetic surfaces are more separable than the paper's real ones: the joints and "
    "finishes that tell the indoor floors apart at the robot's 0.15 m/s (Table II) also tell "
    "them apart at the hand-held rod's speed, and the real confusions (wood and untiled "
    "linoleum, carpet and dirt) are not modelled; " + _PHYSICAL
)


def _table2_why(row: Mapping[str, Any]) -> str:
    """The cause of a Table II row's failures: its surfaces' known likeness, and the outcome."""
    outcome = (f"{row['early_false']} early false detections (the learned classes split one "
               f"surface) and {row['missed']} missed changes (both surfaces in one class)")
    if any("linoleum" in s for s in row["pair"]):
        return ("at 0.15 m/s a window of this pair is not always separable: the linoleums "
                "differ only by their finish and by joints every 0.3 m, which half the 1 s "
                "windows do not cross; " + outcome)
    return "the unsupervised classes did not separate this pair in every trial: " + outcome


def _confused_with(cell: Mapping[str, Any], name: str) -> str:
    """Where the windows of class ``name`` went instead, read off the confusion matrix."""
    classes = list(cell.get("sorted_classes", ()))
    conf = cell.get("sorted_confusion_percent")
    if name not in classes or conf is None:
        return ""
    i = classes.index(name)
    off = [(float(conf[i][j]), c) for j, c in enumerate(classes) if j != i]
    if not off:
        return ""
    pct, other = max(off)
    return f"its windows are most often taken for {other} ({pct:.0f} %); "


def _table1(res: Mapping[str, Any], paper: Mapping[str, Any], windows: list[str]) -> list[Target]:
    out = []
    for w_key in windows:
        p = paper["table1"].get(w_key)
        d = res.get("table1", {}).get(f"{float(w_key):g}s/paper")
        if p is None or d is None:
            continue
        w = f"{float(w_key):g} s"
        sub = d.get("subsets", {}).get("outdoor")
        for label, want, got, why, better in (
            ("all surfaces", p["all"], d, _EASIER, "closer"),
            ("outdoor only (trained on all)", p["outdoor"], sub,
             "outdoor windows classified as an indoor surface count as errors (see the "
             "confusion matrices for which); " + _PHYSICAL, "higher"),
        ):
            if got is None:
                continue
            m, sd = 100 * got["accuracy_mean"], 100 * got.get("accuracy_std", 0.0)
            if better == "closer" and m < float(want):
                why = ("the synthetic surfaces at this window length are less separable than "
                       "the real ones; " + _PHYSICAL)
            out.append(Target(
                TABLE1, (w, label), f"Table I, {w} windows, {label.split(' (')[0]} (paper "
                "protocol)", float(want), m, better, f"{float(want):.2f} %",
                f"{m:.1f} ± {sd:.1f} %", why, spread=sd, floor=1.0))
    return out


def _per_class(res: Mapping[str, Any], paper: Mapping[str, Any], first_s: float
               ) -> list[Target]:
    if first_s != 1.0:  # the paper's per-class figures are for 1 s windows
        return []
    d = res.get("table1", {}).get("1s/paper")
    if d is None:
        return []
    out = []
    for c in d.get("sorted_classes", ()):
        want = paper["per_class_1s"].get(c)
        if want is None or c not in d.get("per_class_percent", {}):
            continue
        got = float(d["per_class_percent"][c])
        out.append(Target(
            PER_CLASS, (c,), f"Fig. 4, {c.replace('_', ' ')}, 1 s windows (paper protocol)",
            float(want), got, "higher", f"{float(want):.1f} %", f"{got:.1f} %",
            _confused_with(d, c) + _PHYSICAL, floor=1.0))
    return out


def _table2(res: Mapping[str, Any]) -> list[Target]:
    out = []
    for r in res.get("table2", []):
        if r["method"] != "windowless":  # the paper's figures are for its own method
            continue
        want, got = 100 * r["paper_success_rate"], 100 * r["success_rate"]
        out.append(Target(
            TABLE2, (" / ".join(r["pair"]), f"{r['train_s']:g} s", r["method"]),
            f"Table II, {' / '.join(r['pair'])}, {r['train_s']:g} s, {r['method']}",
            want, got, "higher", f"{want:.0f} %",
            f"{got:.0f} % ({r['early_false']} early false, {r['missed']} missed of "
            f"{r['n_trials']})", _table2_why(r), floor=1.0))
    return out


def _contour(c: Mapping[str, Any], paper: Mapping[str, Any]) -> list[Target]:
    res, setup, cfg = c["result"], c["setup"], c["config"]
    on_track_why = ("the synthetic track's paving and grass and the simulated robot are not "
                    "the paper's; which paper sensor ran inside is assumed")
    out = []
    for label, side, key in sensor_rows(setup):
        got = 100 * res[f"{side}_on_track"]
        name = label.split(" (%)")[0]
        out.append(Target(
            CONTOUR, (label,), f"contour following, {name}", float(paper[key]), got,
            "higher", f"{paper[key]:.1f} %", f"{got:.1f} %", on_track_why, floor=1.0))
    out.append(Target(
        CONTOUR, ("loops completed",), "contour following, loops completed", 1000.0,
        float(res["loops"]), "higher", "more than 1000", f"{res['loops']}",
        f"this report drives {cfg['loops']} loops to keep its run short; "
        "`feeler sim contour --loops 1000` checks the paper's claim"))
    out.append(Target(
        CONTOUR, ("lost",), "contour following, lost the track", 0.0,
        1.0 if res["lost"] else 0.0, "lower", "no", "yes" if res["lost"] else "no",
        f"lost: {res.get('lost_reason')}"))
    out.append(Target(
        CONTOUR, ("exits at the sharp 90° turn per loop",),
        "contour following, exits at the sharp 90° turn per loop", 2.0,
        float(res["corner_exits_per_loop"]), "lower", "usually two",
        f"{res['corner_exits_per_loop']:.1f}",
        "the controller's turn-back and the simulated sensors' lag decide how often the "
        "turn is left and re-entered", floor=0.5))
    return out


def _pca(res: Mapping[str, Any]) -> list[Target]:
    runs = res.get("pca", {}).get("runs")
    if not (runs and runs.get("test_mean")):
        return []
    dims, test = runs["n_components"], runs["test_mean"]
    best = dims[max(range(len(test)), key=test.__getitem__)]
    return [Target(
        PCA, ("by run",), "Fig. 6, test accuracy against PCA dimensions (by run)", 6.0,
        float(best), "higher", "no significant gain beyond 6 dimensions",
        f"peak at {best} dimension(s)",
        "on runs the classifier never saw, extra dimensions fit run-specific detail "
        "(over-fitting); under the paper's protocol, whose test windows come from the "
        "training runs, the curve keeps rising as the paper's does")]


def giguere2009_targets(res: Mapping[str, Any], paper: Mapping[str, Any], *,
                        windows_s: tuple[float, ...] | None = None) -> list[Target]:
    """Every row of the rod report that carries the paper's figure, as a target.

    Table I (each window, all surfaces and outdoor, the paper-protocol column: the paper's
    protocol), the per-class table of Fig. 4 (1 s), Table II (the windowless rows: the paper's
    figures are for its method), the contour-following table and Fig. 6.
    """
    windows = ([f"{w:.1f}" for w in windows_s] if windows_s is not None
               else list(paper["table1"]))
    first = float(windows[0]) if windows else float("nan")
    out = _table1(res, paper, windows) + _per_class(res, paper, first) + _table2(res)
    if "contour" in res:
        out += _contour(res["contour"], res["contour"].get("paper", {}))
    return out + _pca(res)
