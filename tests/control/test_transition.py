"""The learn-then-detect transition experiment (rod paper, Table II)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from feeler.control.transition import (
    PAPER_TABLE2,
    TransitionConfig,
    classify_outcome,
    detect_transition,
    run_transition_trials,
)
from feeler.errors import ParameterError
from feeler.models.windowless import best_permutation_accuracy

# -- decision rule on scripted classification sequences ------------------------------------


def test_trigger_is_first_change_after_ten_consistent():
    labels = [1] * 12 + [0] * 5
    assert detect_transition(labels) == 12


def test_change_before_ten_consistent_only_restarts_the_count():
    # 9 ones then a flip: not a trigger; the zeros then establish the surface, the ones trigger.
    labels = [1] * 9 + [0] * 10 + [1]
    assert detect_transition(labels) == 19
    assert detect_transition([1] * 9 + [0] * 9) is None


def test_exactly_ten_then_change_triggers_but_nine_does_not():
    assert detect_transition([0] * 10 + [1]) == 10
    assert detect_transition([0] * 9 + [1]) is None
    assert detect_transition([0] * 4 + [1], min_consistent=4) == 4


def test_confirm_ignores_short_flips_and_stops_on_the_confirming_window():
    labels = [0] * 12 + [1] + [0] * 3 + [1] * 3
    assert detect_transition(labels) == 12
    assert detect_transition(labels, confirm=2) == 17
    assert detect_transition(labels, confirm=3) == 18
    assert detect_transition(labels, confirm=4) is None


def test_outcomes_success_early_missed():
    # crossing window 17, last acceptable 22
    assert classify_outcome(17, 17, 22) == "success"
    assert classify_outcome(22, 17, 22) == "success"
    assert classify_outcome(16, 17, 22) == "early_false"
    assert classify_outcome(23, 17, 22) == "missed"
    assert classify_outcome(None, 17, 22) == "missed"


def test_scripted_sequences_through_the_whole_rule():
    crossing, last = 20, 25
    just_past = [0] * 21 + [1] * 5
    early = [0] * 12 + [1] * 14
    never = [0] * 26
    assert classify_outcome(detect_transition(just_past), crossing, last) == "success"
    assert classify_outcome(detect_transition(early), crossing, last) == "early_false"
    assert classify_outcome(detect_transition(never), crossing, last) == "missed"


# -- configuration -------------------------------------------------------------------------


def test_unknown_surface_lists_valid_names():
    with pytest.raises(ParameterError, match=r"valid: .*carpet.*terrazzo") as e:
        TransitionConfig(pair=("carpet", "moon_dust"))
    assert "moon_dust" in str(e.value)


@pytest.mark.parametrize("pair", [("carpet",), ("carpet", "carpet"), "carpet", ("a", "b", "c")])
def test_bad_pair(pair):
    with pytest.raises(ParameterError):
        TransitionConfig(pair=pair)


def test_config_validation_and_frozen():
    cfg = TransitionConfig(pair="terrazzo, tiled_linoleum", train_s=40)
    assert cfg.pair == ("terrazzo", "tiled_linoleum") and cfg.speed_mps == 0.15
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.train_s = 3.0  # type: ignore[misc]
    with pytest.raises(ParameterError, match="method"):
        TransitionConfig(method="kmeans")
    with pytest.raises(ParameterError, match="min_consistent"):
        TransitionConfig(train_s=4.0)  # 2 s of B: too few windows for ten classifications
    with pytest.raises(ParameterError, match="n_trials"):
        TransitionConfig(n_trials=0)


def test_paper_table():
    rates = {pair: v["success_rate"] for pair, v in PAPER_TABLE2.items()}
    assert rates == {
        ("terrazzo", "tiled_linoleum"): 0.5,
        ("untiled_linoleum", "tiled_linoleum"): 0.75,
        ("computer_room", "carpet"): 1.0,
    }
    assert [v["train_s"] for v in PAPER_TABLE2.values()] == [40.0, 30.0, 10.0]


# -- trials ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def easy():
    cfg = TransitionConfig(pair=("computer_room", "carpet"), train_s=10, n_trials=2, seed=3)
    return cfg, run_transition_trials(cfg)


def test_counts_are_consistent(easy):
    _cfg, res = easy
    assert res["n_trials"] == 2 and len(res["trials"]) == 2
    assert res["successes"] + res["early_false"] + res["missed"] == 2
    assert res["failures"] == res["early_false"] + res["missed"]
    assert res["success_rate"] == res["successes"] / 2
    for t in res["trials"]:
        # 5 s of B at 0.25 s hops: the first window touching A starts at 4.25 s.
        assert t["crossing"] == 17 and t["crossing_s"] == 5.0 and t["last_ok"] == 20 + 2
        assert t["outcome"] == classify_outcome(t["trigger"], t["crossing"], t["last_ok"])


def test_easy_pair_is_learned_without_labels(easy):
    cfg, res = easy
    hop = cfg.hop_s
    for t in res["trials"]:
        lab = np.array(t["train_labels"])
        truth = (np.arange(lab.size) * hop + cfg.window_s / 2 > cfg.train_s / 2).astype(int)
        assert best_permutation_accuracy(truth, lab) > 0.85


def test_determinism_and_fresh_signal(easy):
    cfg, res = easy
    again = run_transition_trials(cfg)
    assert [t["labels"] for t in again["trials"]] == [t["labels"] for t in res["trials"]]
    assert [t["trigger"] for t in again["trials"]] == [t["trigger"] for t in res["trials"]]
    # each trial gets its own seed from the root generator, and another root seed changes them
    assert res["trials"][0]["seed"] != res["trials"][1]["seed"]
    other = run_transition_trials(dataclasses.replace(cfg, seed=4))
    assert [t["seed"] for t in other["trials"]] != [t["seed"] for t in res["trials"]]


def test_gmm_method_runs_and_progress_ticks():
    ticks = []
    cfg = TransitionConfig(pair=("computer_room", "carpet"), train_s=10, n_trials=2,
                           method="gmm", seed=1)
    res = run_transition_trials(cfg, progress=ticks.append)
    assert ticks == [1, 1]
    assert res["method"] == "gmm" and res["config"]["method"] == "gmm"


@pytest.mark.parametrize("method", ["windowless-linear", "windowless-knn"])
def test_variants_of_the_objective_learn_the_separable_pair(method):
    cfg = TransitionConfig(pair=("computer_room", "carpet"), train_s=10, n_trials=1,
                           method=method, seed=1)
    (trial,) = run_transition_trials(cfg)["trials"]
    train = np.asarray(trial["train_labels"])
    half = len(train) // 2
    # The two surfaces of the training drive get different labels (100 % separable per window).
    assert np.bincount(train[:half - 3]).argmax() != np.bincount(train[half + 3:]).argmax()
