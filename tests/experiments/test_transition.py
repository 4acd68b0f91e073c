"""The learn-then-detect transition experiment (rod paper, Table II)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from feeler.control.transition import classify_outcome
from feeler.errors import ParameterError
from feeler.evaluation import best_permutation_accuracy
from feeler.experiments.transition import (
    PAPER_TABLE2,
    TransitionConfig,
    run_transition_trials,
)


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
        # The return retraces 5 s of B at the robot's speed (2 % wander): the tip is back on A
        # near 5 s, and the first window touching A (0.25 s hops, 1 s windows) is the one
        # ending just after that.
        assert abs(t["crossing_s"] - 5.0) < 0.15
        assert t["crossing"] * 0.25 + 1.0 > t["crossing_s"] >= (t["crossing"] - 1) * 0.25 + 1.0
        assert t["outcome"] == classify_outcome(t["trigger"], t["crossing"], t["last_ok"])


def test_fresh_return_crosses_by_the_clock():
    cfg = TransitionConfig(pair=("computer_room", "carpet"), train_s=10, n_trials=1, seed=3,
                           return_path="fresh")
    (t,) = run_transition_trials(cfg)["trials"]
    # 5 s of B at 0.25 s hops: the first window touching A starts at 4.25 s.
    assert t["crossing"] == 17 and t["crossing_s"] == 5.0 and t["last_ok"] == 20 + 2


def test_return_path_and_refit_are_checked():
    with pytest.raises(ParameterError, match=r"return_path .beside.; valid: retrace, fresh"):
        TransitionConfig(return_path="beside")
    with pytest.raises(ParameterError, match="refit must be True or False"):
        TransitionConfig(refit="yes")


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
                           method=method, seed=1, rod_model="calibrated", rig="hand")
    (trial,) = run_transition_trials(cfg)["trials"]
    train = np.asarray(trial["train_labels"])
    half = len(train) // 2
    # The two surfaces of the training drive get different labels (100 % separable per window).
    assert np.bincount(train[:half - 3]).argmax() != np.bincount(train[half + 3:]).argmax()
