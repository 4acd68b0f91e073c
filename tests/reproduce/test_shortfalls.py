"""The shortfalls section lists exactly the rows that miss the paper."""

from __future__ import annotations

from feeler.reproduce.crunchbot2011 import PAPER as CB
from feeler.reproduce.giguere2009 import PAPER as GD
from feeler.reproduce.report import Report
from feeler.reproduce.shortfalls import (
    add_shortfalls_section,
    crunchbot2011_shortfalls,
    giguere2009_shortfalls,
    localization_shortfalls,
)


def _t1(all_, outdoor):
    return {"accuracy_mean": all_, "subsets": {"outdoor": {"accuracy_mean": outdoor}}}


def test_table1_rows_below_the_paper_are_listed_and_the_others_not():
    res = {"table1": {"1s/paper": _t1(0.90, 0.947), "4s/paper": _t1(0.95, 0.9999)}}
    rows = giguere2009_shortfalls(res, GD)
    assert [r.what for r in rows] == ["Table I, 1 s windows, outdoor only (paper protocol)"]
    assert rows[0].paper == "98.85 %" and rows[0].feeler == "94.7 %"


def test_table1_rows_far_above_the_paper_are_listed_too():
    res = {"table1": {"1s/paper": _t1(0.952, 0.99), "4s/paper": _t1(0.96, 0.9999)}}
    rows = giguere2009_shortfalls(res, GD)
    assert [r.what for r in rows] == ["Table I, 1 s windows, all surfaces (paper protocol)"]
    assert rows[0].feeler == "95.2 %" and "more separable" in rows[0].why


def test_table2_and_pca_rows():
    res = {"table2": [{"pair": ["a", "b"], "train_s": 10.0, "method": "windowless",
                       "success_rate": 0.7, "paper_success_rate": 1.0, "early_false": 6,
                       "missed": 0, "n_trials": 20}],
           "pca": {"runs": {"n_components": [1, 2, 3, 4, 5, 6, 7, 8],
                            "test_mean": [0.5, 0.6, 0.7, 0.65, 0.6, 0.6, 0.6, 0.6]}}}
    whats = [r.what for r in giguere2009_shortfalls(res, GD)]
    assert whats[0].startswith("Table II, a / b") and whats[1].startswith("Fig. 6")


def test_distance_and_localisation_rows():
    res = {"distance": {"models": {"line": {"std_error_mm": {"combined": 6.77}},
                                   "mechanics": {"std_error_mm": {"combined": 4.9}}}}}
    rows = crunchbot2011_shortfalls(res, CB)
    assert [r.what for r in rows] == ["contact distance, line model, combined standard error"]
    loc = [{"filter": "foveal", "start": "tracked", "final_error_m": [0.3, 0.5],
            "odometry_final_error_m": [0.2, 0.2], "runs": 2, "seconds": 300,
            "median_error_m": 0.2, "converged_fraction": 0.5},
           {"filter": "grid", "start": "global", "final_error_m": [0.01], "runs": 1,
            "odometry_final_error_m": [0.2], "seconds": 300, "median_error_m": 0.05,
            "converged_fraction": 1.0}]
    assert [r.what for r in localization_shortfalls(loc)] == [
        "localisation, foveal, tracked: final error below dead reckoning's"]


def test_the_section_says_so_when_nothing_falls_short(tmp_path):
    rep = Report("t", tmp_path)
    add_shortfalls_section(rep, [])
    assert "within tolerance" in rep.to_markdown()
