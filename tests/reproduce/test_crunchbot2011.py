"""The whisker paper's reproduction end to end, on a tiny configuration."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.reproduce import crunchbot2011
from feeler.reproduce.crunchbot2011 import Crunchbot2011Config
from feeler.synth import texture_sequence_recording

TINY = Crunchbot2011Config(
    seconds_per_class=12.0, runs_per_class=2, windows_s=(0.05, 0.5), baseline_windows_s=(0.5,),
    n_splits=2, baseline_splits=1, trace_segments_s=(3.0, 3.0, 3.0), trace_tile_m=None,
    test_repeats=1, localization_quick=True, slam_runs=1, slam_seconds=12.0,
)


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("crunchbot")
    calls = []

    def progress(desc, total):
        calls.append((desc, total))
        return lambda n=1: None

    res = crunchbot2011.run(out, config=TINY, progress=progress)
    return out, res, calls


def test_writes_report_figures_and_results(tiny_report):
    out, _res, calls = tiny_report
    for name in ("report.md", "report.html", "results.json", "trace.png", "distance.png",
                 "window_accuracy.png"):
        assert (out / name).stat().st_size > 0, name
    saved = json.loads((out / "results.json").read_text())
    assert {"paper", "config", "trace", "distance", "window_sweep", "seconds"} <= set(saved)
    assert saved["config"]["n_splits"] == 2
    assert "5.68" in (out / "report.md").read_text()  # the paper's figure beside ours
    assert [d for d, _ in calls][:1] == ["Fig. 4 trace"]


def test_the_report_has_its_slam_section_from_its_own_record(tiny_report):
    out, res, calls = tiny_report
    md = (out / "report.md").read_text()
    assert "Tactile SLAM: the floor map learned by feel" in md and "What limits it" in md
    for name in ("slam_time.png", "slam_map.png"):
        assert (out / name).stat().st_size > 0, name
    n = res["slam"]
    assert n["runs"] == 1 and n["seconds"] == 12.0
    assert f"| map accuracy, free tiles (median over runs) | {n['map_accuracy_median']:.2f} |" in md
    assert ("tactile SLAM", 1) in calls


def test_trace_switches_texture_near_the_true_boundaries(tiny_report):
    _, res, _ = tiny_report
    assert len(res["trace"]["whiskers"]) == 2
    for w in res["trace"]["whiskers"]:
        t = np.asarray(w["times_s"])
        pred = np.asarray(w["predicted"])
        assert np.allclose(np.diff(t), 0.1)  # one decision every 100 ms
        for boundary, new in ((3.0, "vinyl"), (6.0, "rough_carpet")):
            after = t[(t > boundary) & (pred == new)]
            assert after.size and after[0] - boundary <= 0.35, (boundary, new)
        truth = np.asarray(w["truth"])
        inner = np.abs(((t + 1.5) % 3.0) - 1.5) > 0.25  # away from segment ends
        assert np.mean(pred[inner] == truth[inner]) > 0.7
        assert w["classify_us_median"] > 0  # its speed is benchmarks/naive_bayes.py's


def test_distance_table_has_four_whiskers_and_combined(tiny_report):
    _, res, _ = tiny_report
    for model in ("line", "mechanics"):
        se = res["distance"]["models"][model]["std_error_mm"]
        assert set(se) == {"1", "2", "3", "4", "combined", "pooled"}
        assert all(0 < v < 20 for v in se.values())
        assert 0.5 < res["distance"]["models"][model]["tip_shaft_accuracy"] <= 1.0


def test_window_sweep_has_both_streams_and_baselines(tiny_report):
    _, res, _ = tiny_report
    rows = res["window_sweep"]["rows"]
    nb = {(r["stream"], r["window_s"]): r["accuracy_mean"] for r in rows
          if r["model"] == "naive-bayes"}
    assert set(nb) == {(s, w) for s in ("one axis (wx)", "both axes") for w in (0.05, 0.5)}
    assert all(v > 1 / 3 for v in nb.values())  # above chance for 3 textures
    assert {r["model"] for r in rows} == {"naive-bayes", "gaussian-nb paper8", "mlp paper8"}


def test_sequence_recording_has_one_segment_per_piece():
    rec = texture_sequence_recording(("vinyl", "rough_carpet"), (1.0, 0.5),
                                     rng=np.random.default_rng(0), tile_m=0.5)
    assert [s.label for s in rec.segments] == ["vinyl", "rough_carpet"]
    assert rec.n_samples == 3000 and rec.channels == ("wx", "wy")
    assert 1.0 in [round(b, 6) for b in rec.metadata["border_times_s"]]  # piece 2 on a border


@pytest.mark.parametrize(
    ("changes", "match"),
    [({"n_splits": 0}, "n_splits"), ({"runs_per_class": 1}, "runs_per_class"),
     ({"trace_segments_s": (1.0, 1.0)}, "trace_segments_s"),
     ({"test_distances_mm": (150.0,)}, "test_distances_mm"),
     ({"windows_s": (-0.1,)}, "windows_s")],
)
def test_config_refuses_bad_values(changes, match):
    with pytest.raises(ParameterError, match=match):
        Crunchbot2011Config(**changes)


def test_quick_config_is_smaller():
    q = Crunchbot2011Config.quick()
    assert q.seconds_per_class < Crunchbot2011Config().seconds_per_class
    assert Crunchbot2011Config.quick(seed=3).seed == 3


def test_report_has_the_cross_law_tables(tiny_report):
    out, res, _ = tiny_report
    laws = res["distance_laws"]
    assert [r["sweep_rad"] for r in laws] == [0.05, 0.12]
    assert all(r["experiment"] == "distance_laws" for r in laws)
    md = (out / "report.md").read_text()
    assert "Contact distance across whisker laws" in md
    assert "tested on elastica" in md and "What this says about the mechanics model" in md
    cell = laws[0]["cells"]["mechanics"]["cantilever"]["elastica"]
    assert f"{cell['mae_mm']:.2f} [{cell['std_error_mm']['combined']:.2f}]" in md
    saved = json.loads((out / "results.json").read_text())
    assert len(saved["distance_laws"]) == 2


def test_every_row_with_a_paper_figure_or_a_goal_is_compared(tiny_report):
    from feeler.reproduce.targets_whisker import (
        LOCALIZATION_GOALS,
        crunchbot2011_targets,
        localization_targets,
    )

    from .test_shortfalls import assert_every_figure_row_is_a_target

    out, res, _ = tiny_report
    md = (out / "report.md").read_text()
    loc = localization_targets(res["localization"]["table"])
    targets = crunchbot2011_targets(res, crunchbot2011.PAPER) + loc
    assert assert_every_figure_row_is_a_target(md, targets) == 5  # 4 whiskers and combined
    # Lepora et al.'s best window (500 ms) is in the tiny sweep, the good one (100 ms) is not
    assert sum(t.source == "Lepora et al. 2010" for t in targets) == 2
    goals = sum(1 for d in res["localization"]["table"] for g in LOCALIZATION_GOALS
                if d["start"] == g[0] and d["filter"] in g[1])
    assert goals > 0 and len(loc) == goals
    section = md.split("## Where feeler falls short, and why")[1]
    for t in targets:
        assert (f"| {t.what} |" in section) is t.missed, t.what
