"""The switching benchmark: its drives, its summary and goals, ``feeler sim switching``."""

from __future__ import annotations

import itertools
import json
import warnings

import numpy as np
import pytest

from feeler.cli import main
from feeler.errors import ParameterError
from feeler.experiments.switching import (
    SwitchingBenchmarkConfig,
    run_switching_benchmark,
    summarise,
    supervised_ceiling,
    switching_pair_sequence,
)


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def test_drive_alternates_with_stays_in_range():
    rec = switching_pair_sequence(("carpet", "wood"), seed=5, stay_s=(1.5, 5.0), n_stays=6)
    segs = rec.segments
    assert len(segs) == 6
    labels = [s.label for s in segs]
    assert all(a != b for a, b in itertools.pairwise(labels))
    assert set(labels) == {"carpet", "wood"}
    assert all(1.5 - 1e-3 <= s.end_s - s.start_s <= 5.0 + 1e-3 for s in segs)
    again = switching_pair_sequence(("carpet", "wood"), seed=5, stay_s=(1.5, 5.0), n_stays=6)
    np.testing.assert_array_equal(rec.samples, again.samples)  # same seed, same drive


def test_supervised_ceiling_separable_and_not():
    rng = np.random.default_rng(0)
    z = np.repeat([0, 1] * 10, 15)
    X = rng.standard_normal((len(z), 2)) + 6.0 * z[:, None]
    assert supervised_ceiling(X, z) > 0.98
    assert supervised_ceiling(rng.standard_normal((len(z), 2)), z) < 0.75


def test_summary_goals_by_hand():
    def row(pair, ceiling, **acc):
        return {"pair": list(pair), "seed": 0, "window_s": 0.25, "ceiling": ceiling,
                "accuracy": acc}

    variants = ["windowless", "windowless-hmm", "gmm", "hmm"]
    rows = [
        row("ab", 0.95, windowless=0.9, **{"windowless-hmm": 0.95}, gmm=0.6, hmm=0.7),
        row("ac", 0.95, windowless=0.8, **{"windowless-hmm": 0.55}, gmm=0.6, hmm=0.9),
        row("bc", 0.70, windowless=0.6, **{"windowless-hmm": 0.6}, gmm=0.5, hmm=None),
    ]
    s = summarise(rows, variants, "windowless-hmm")
    g = s["goals"]
    assert g["recommended_beats_gmm_and_hmm"] == pytest.approx(2 / 3)  # a failed hmm loses
    assert g["hmm_refinement_keeps_windowless"] == pytest.approx(2 / 3)
    assert g["below_0.6_with_ceiling_0.9"] == [["a", "c"]]
    assert s["mean_accuracy"]["hmm"] == pytest.approx(0.8)  # the failure is left out
    assert s["by_window"]["0.25"]["ceiling"] == pytest.approx((0.95 + 0.95 + 0.7) / 3)


def test_config_refuses_bad_settings():
    with pytest.raises(ParameterError, match="stay_s"):
        SwitchingBenchmarkConfig(stay_s=(5.0, 1.5))
    with pytest.raises(ParameterError, match="variants"):
        SwitchingBenchmarkConfig(variants=("windowless", "nope"))
    with pytest.raises(ParameterError, match="recommended"):
        SwitchingBenchmarkConfig(variants=("gmm",), recommended="windowless-hmm")
    with pytest.raises(ParameterError, match="surfaces"):
        SwitchingBenchmarkConfig(surfaces=("carpet",))


def test_one_pair_record_and_shared_windowless_fit():
    cfg = SwitchingBenchmarkConfig(surfaces=("grass", "paving"), seeds=(100,),
                                   windows_s=(0.5,), n_stays=6)
    rec = run_switching_benchmark(cfg)
    (r,) = rec.numbers["rows"]
    assert r["pair"] == ["grass", "paving"] and r["n_switches"] == 5
    assert set(r["accuracy"]) == set(cfg.variants)
    assert all(0.5 <= a <= 1.0 for a in r["accuracy"].values())
    # the select refinement keeps one of its two candidates
    assert r["accuracy"]["windowless-hmm"] in (r["accuracy"]["windowless-hmm:transitions"],
                                              r["accuracy"]["windowless-hmm:full"])
    assert r["accuracy"]["windowless"] > 0.9 and r["ceiling"] > 0.9  # an easy pair
    d = rec.to_dict()
    assert d["experiment"] == "switching_benchmark" and d["config"]["seeds"] == [100]
    assert set(d["goals"]) == {"recommended_beats_gmm_and_hmm",
                               "hmm_refinement_keeps_windowless", "below_0.6_with_ceiling_0.9"}


def test_cli_writes_the_record_and_prints_the_goals(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main(["sim", "switching", "--surfaces", "grass,paving", "--seeds", "101",
                 "--windows-s", "0.5", "--stays", "4", "--methods", "windowless,gmm,hmm",
                 "--recommended", "windowless", "--jobs", "1", "--no-progress",
                 "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["variants"] == ["windowless", "gmm", "hmm"] and d["config"]["pca"] is None
    assert d["provenance"]["command"].startswith("feeler sim switching")
    text = capsys.readouterr().out
    assert "1 pairs × 1 seeds × 1 windows" in text
    assert "recommended_beats_gmm_and_hmm" in text
    assert main(["sim", "switching", "--stay-s", "5,1", "--no-progress"]) == 2
    assert "stay_s" in capsys.readouterr().err
