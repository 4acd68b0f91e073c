"""One rule for every row with a target: a miss is listed, a hit is not, direction respected."""

from __future__ import annotations

import re

import pytest

from feeler.errors import ParameterError
from feeler.reproduce.crunchbot2011 import PAPER as CB
from feeler.reproduce.giguere2009 import PAPER as GD
from feeler.reproduce.report import Report
from feeler.reproduce.shortfalls import Target, add_shortfalls_section, shortfalls
from feeler.reproduce.targets_rod import TABLE1, TABLE2, giguere2009_targets
from feeler.reproduce.targets_whisker import crunchbot2011_targets, localization_targets


def _target(measured, target, better, spread=0.0, floor=0.0, strict=False):
    return Target("t", ("r",), f"{better} {measured} vs {target}", target, measured, better,
                  f"{target}", f"{measured}", "cause", spread=spread, floor=floor,
                  strict=strict)


@pytest.mark.parametrize(("measured", "target", "better", "spread", "floor", "strict", "miss"), [
    (85.0, 90.0, "higher", 2.0, 1.0, False, True),    # 5 points below, spread 2: a miss
    (89.0, 90.0, "higher", 2.0, 1.0, False, False),   # within the spread: a hit
    (99.0, 90.0, "higher", 0.0, 1.0, False, False),   # better than the paper: a hit
    (6.0, 5.0, "lower", 0.0, 0.1, False, True),       # an error 1 mm above: a miss
    (4.0, 5.0, "lower", 0.0, 0.1, False, False),      # an error below: a hit
    (97.0, 90.0, "closer", 1.5, 1.0, False, True),    # far above a figure to match: a miss
    (91.0, 90.0, "closer", 1.5, 1.0, False, False),
    (0.2, 0.2, "lower", 0.0, 0.0, True, True),        # must beat dead reckoning: a tie misses
    (0.2, 0.2, "lower", 0.0, 0.0, False, False),      # a goal met exactly is met
    (0.8, 0.8, "higher", 0.0, 0.0, False, False),
    (float("nan"), 0.8, "higher", 0.0, 0.0, False, False),
])
def test_the_rule(measured, target, better, spread, floor, strict, miss):
    t = _target(measured, target, better, spread, floor, strict)
    assert t.missed is miss
    assert [s.what for s in shortfalls([t])] == ([t.what] if miss else [])


def test_the_margin_is_the_larger_of_spread_and_floor():
    assert _target(80.0, 90.0, "higher", spread=3.0, floor=1.0).margin == 3.0
    assert _target(80.0, 90.0, "higher", spread=0.0, floor=1.0).margin == 1.0
    with pytest.raises(ParameterError, match="better"):
        _target(1.0, 2.0, "bigger")


def _t1(all_, outdoor, std=0.01):
    return {"accuracy_mean": all_, "accuracy_std": std,
            "subsets": {"outdoor": {"accuracy_mean": outdoor, "accuracy_std": std}}}


def _missed(targets):
    return [s.what for s in shortfalls(targets)]


def test_table1_rows_below_above_and_within_the_paper():
    res = {"table1": {"1s/paper": _t1(0.90, 0.947), "4s/paper": _t1(0.95, 0.9999)}}
    ts = giguere2009_targets(res, GD)
    assert [t.row for t in ts if t.table == TABLE1] == [
        ("1 s", "all surfaces"), ("1 s", "outdoor only (trained on all)"),
        ("4 s", "all surfaces"), ("4 s", "outdoor only (trained on all)")]
    assert _missed(ts) == ["Table I, 1 s windows, outdoor only (paper protocol)"]
    # far above the paper over all surfaces is a miss of the reproduction too
    res = {"table1": {"1s/paper": _t1(0.97, 0.99)}}
    rows = shortfalls(giguere2009_targets(res, GD))
    assert [r.what for r in rows] == ["Table I, 1 s windows, all surfaces (paper protocol)"]
    assert "more separable" in rows[0].why and rows[0].feeler == "97.0 ± 1.0 %"
    # a wide recorded spread covers the gap
    res = {"table1": {"1s/paper": _t1(0.97, 0.99, std=0.08)}}
    assert _missed(giguere2009_targets(res, GD)) == []


def test_per_class_rows_name_the_class_the_windows_go_to():
    classes = ["grass", "computer_room"]
    cell = {**_t1(0.9, 0.99), "sorted_classes": classes,
            "per_class_percent": {"grass": 100.0, "computer_room": 78.6},
            "sorted_confusion_percent": [[100, 0], [21.4, 78.6]]}
    rows = shortfalls(giguere2009_targets({"table1": {"1s/paper": cell}}, GD))
    assert [r.what for r in rows] == ["Fig. 4, computer room, 1 s windows (paper protocol)"]
    assert rows[0].paper == "93.6 %" and "taken for grass (21 %)" in rows[0].why


def test_table2_compares_only_the_rows_the_paper_has_a_figure_for():
    row = {"pair": ["a", "b"], "train_s": 10.0, "success_rate": 0.7,
           "paper_success_rate": 1.0, "early_false": 6, "missed": 0, "n_trials": 20}
    res = {"table2": [{**row, "method": m} for m in ("windowless", "windowless-linear", "gmm")]}
    ts = [t for t in giguere2009_targets(res, GD) if t.table == TABLE2]
    assert [t.row[2] for t in ts] == ["windowless"]
    assert _missed(ts) == ["Table II, a / b, 10 s, windowless"]


def test_pca_peak_before_six_dimensions_is_a_miss():
    runs = {"n_components": [1, 2, 3, 4, 5, 6, 7, 8],
            "test_mean": [0.5, 0.6, 0.7, 0.65, 0.6, 0.6, 0.6, 0.6]}
    assert _missed(giguere2009_targets({"pca": {"runs": runs}}, GD)) == [
        "Fig. 6, test accuracy against PCA dimensions (by run)"]
    runs["test_mean"] = [0.5, 0.6, 0.7, 0.7, 0.7, 0.75, 0.8, 0.8]
    assert _missed(giguere2009_targets({"pca": {"runs": runs}}, GD)) == []


def test_distance_rows_of_both_models_and_every_whisker():
    se = {"1": 5.0, "2": 3.5, "3": 1.0, "4": 4.0, "combined": 6.77}
    res = {"distance": {"n_whiskers": 4, "models": {
        "line": {"std_error_mm": se},
        "mechanics": {"std_error_mm": {k: 1.0 for k in se}}}}}
    ts = crunchbot2011_targets(res, CB)
    assert len(ts) == 10  # 4 whiskers + combined, two models
    assert _missed(ts) == ["contact distance, line model, whisker 2, standard error",
                           "contact distance, line model, combined, standard error"]


def test_texture_rows_at_lepora_s_windows_within_their_spread():
    def row(stream, w, acc, sd):
        return {"model": "naive-bayes", "stream": stream, "window_s": w,
                "accuracy_mean": acc, "accuracy_std": sd}

    rows = [row("one axis (wx)", 0.1, 0.705, 0.02), row("both axes", 0.1, 0.794, 0.02),
            row("one axis (wx)", 0.5, 0.79, 0.02), row("both axes", 0.5, 0.80, 0.15),
            {**row("one axis (wx)", 0.1, 0.2, 0.0), "model": "gaussian-nb"}]
    missed = _missed(crunchbot2011_targets({"window_sweep": {"rows": rows}}, CB))
    assert missed == ["texture, stationary naive Bayes, one axis (wx), 100 ms (by run)",
                      "texture, stationary naive Bayes, both axes, 100 ms (by run)"]


def _loc(f, start, median, dr, converged, final=(0.3,), odo=(0.2,)):
    return {"filter": f, "start": start, "median_error_m": median, "converged_fraction": converged,
            "odometry_median_error_m": dr, "final_error_m": list(final),
            "odometry_final_error_m": list(odo), "runs": len(final), "seconds": 60.0}


def test_localisation_goals_and_dead_reckoning():
    recs = [_loc("foveal", "tracked", 0.126, 0.2, 0.0),
            _loc("particle", "tracked", 0.05, 0.2, 1.0),
            _loc("grid", "global", 0.05, 0.2, 1.0),
            _loc("odometry", "tracked", 0.2, 0.2, 0.0)]
    missed = _missed(localization_targets(recs))
    assert missed == ["localisation, foveal, tracked: median error ≤ 0.10 m",
                      "localisation, foveal, tracked: runs converged ≥ 80 %"]


def test_an_ekf_that_equals_dead_reckoning_says_it_never_updated():
    d = _loc("ekf", "tracked", 0.2, 0.2, 0.0, final=(0.2308, 0.128), odo=(0.2308, 0.128))
    rows = shortfalls(localization_targets([d]))
    assert rows[0].what == "localisation, ekf, tracked: median error below dead reckoning"
    assert "never updated" in rows[0].why and "0.2308 / 0.1280 m for both" in rows[0].why
    d = _loc("ekf", "tracked", 0.3, 0.2, 0.0, final=(0.3,), odo=(0.2,))
    assert "never updated" not in shortfalls(localization_targets([d]))[0].why


def test_the_section_states_the_rule_and_lists_the_misses(tmp_path):
    rep = Report("t", tmp_path)
    add_shortfalls_section(rep, [_target(85.0, 90.0, "higher", floor=1.0),
                                 _target(95.0, 90.0, "higher", floor=1.0)])
    md = rep.to_markdown()
    assert "All 2 rows" in md and "1 miss" in md and "| higher 85.0 vs 90.0 |" in md
    assert "higher 95.0" not in md
    rep = Report("t", tmp_path)
    add_shortfalls_section(rep, [_target(95.0, 90.0, "higher")])
    assert "None misses." in rep.to_markdown()


# ------------------------------------------------------------- the real reports' tables


def figure_rows(markdown: str) -> list[tuple[str, tuple[str, ...]]]:
    """``(heading, cells)`` of every table row with a figure in a ``paper…`` column."""
    out, heading, headers = [], "", None
    for line in markdown.splitlines():
        if line.startswith("#"):
            heading, headers = line.lstrip("#").strip(), None
        elif line.startswith("|") and not re.match(r"^\|(-+\|)+$", line):
            cells = tuple(c.strip() for c in line.strip("|").split("|"))
            if headers is None:
                headers = cells
                continue
            cols = [i for i, h in enumerate(headers) if re.match(r"paper\b", h.lower())]
            if any(cells[i] not in ("", "—") for i in cols):
                out.append((heading, cells))
        else:
            headers = None if not line.startswith("|") else headers
    return out


def assert_every_figure_row_is_a_target(markdown: str, targets: list[Target]) -> int:
    rows = figure_rows(markdown)
    keys = {(t.table, t.row) for t in targets}
    missing = [(h, c) for h, c in rows
               if not any((h, c[: len(r)]) in keys for _t, r in keys if _t == h)]
    assert rows and not missing, f"rows with a paper figure that no target compares: {missing}"
    return len(rows)


def test_the_table_reader_finds_paper_columns():
    md = ("## T\n\n| a | paper | feeler |\n|---|---|---|\n| x | 90 | 80 |\n| y | — | 70 |\n\n"
          "## U\n\n| a | feeler, paper protocol |\n|---|---|\n| z | 1 |\n")
    assert figure_rows(md) == [("T", ("x", "90", "80"))]
