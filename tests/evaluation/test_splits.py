"""The two protocols' splitters: no run on both sides, class balance, determinism."""

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.model_selection import ShuffleSplit

from feeler.errors import DataError, ParameterError
from feeler.evaluation import PROTOCOLS, RunSplit, make_splitter

# a layout: per class, the number of windows of each of its runs
layouts = st.lists(st.lists(st.integers(1, 5), min_size=1, max_size=6), min_size=1, max_size=4)


def _windows(layout, seed):
    y, groups = [], []
    for c, runs in enumerate(layout):
        for r, n in enumerate(runs):
            y += [f"class{c}"] * n
            groups += [f"class{c}/run{r}"] * n
    order = np.random.default_rng(seed).permutation(len(y))  # windows in any order
    return np.array(y)[order], np.array(groups)[order]


@settings(max_examples=80, deadline=None)
@given(layout=layouts, seed=st.integers(0, 1000), test_size=st.sampled_from([0.2, 0.3, 0.5]))
def test_run_split_properties(layout, seed, test_size):
    y, groups = _windows(layout, seed)
    splitter = RunSplit(3, test_size=test_size, random_state=seed)
    if all(len(runs) < 2 for runs in layout):
        with pytest.raises(DataError, match="needs at least two runs of some class"):
            list(splitter.split(None, y, groups))
        return
    splits = list(splitter.split(None, y, groups))
    assert len(splits) == 3
    for train, test in splits:
        assert len(np.intersect1d(train, test)) == 0
        assert sorted(np.concatenate([train, test]).tolist()) == list(range(len(y)))
        train_runs, test_runs = set(groups[train]), set(groups[test])
        assert not train_runs & test_runs  # no run on both sides
        for c, runs in enumerate(layout):
            name = f"class{c}"
            n_test = sum(1 for g in test_runs if g.startswith(name + "/"))
            if len(runs) < 2:
                assert n_test == 0  # a single-run class is only trained on
            else:
                expected = int(np.clip(round(test_size * len(runs)), 1, len(runs) - 1))
                assert n_test == expected
                assert name in set(y[train])


def test_run_split_is_deterministic_per_random_state():
    y, groups = _windows([[3] * 10, [2] * 10], seed=0)

    def splits(rs):
        return [test.tolist() for _, test in RunSplit(5, random_state=rs).split(None, y, groups)]

    assert splits(4) == splits(4)
    assert splits(4) != splits(5)
    # repeats differ from one another
    assert len({tuple(t) for t in splits(4)}) > 1


def test_run_class_is_the_majority_of_its_windows():
    y = np.array(["a", "a", "a", "b", "a", "a", "b", "b", "b"])
    groups = np.array(["r1", "r1", "r1", "r1", "r2", "r2", "r3", "r3", "r3"])
    for train, test in RunSplit(5, test_size=0.5, random_state=0).split(None, y, groups):
        # r1 counts as class a: with r2 there are two a runs, one tested; b (r3 only) is trained
        assert set(groups[test]) in ({"r1"}, {"r2"})
        assert "r3" in set(groups[train])


def test_run_split_arguments():
    y, groups = _windows([[2, 2], [2, 2]], seed=0)
    with pytest.raises(ParameterError, match="needs groups"):
        list(RunSplit(2).split(None, y, None))
    with pytest.raises(DataError, match="y has 8 entries but groups has 3"):
        list(RunSplit(2).split(None, y, groups[:3]))
    with pytest.raises(ParameterError, match="n_splits must be a positive integer, got 0"):
        RunSplit(0)
    with pytest.raises(ParameterError, match=r"test_size must be in \(0, 1\), got 1.0"):
        RunSplit(2, test_size=1.0)
    assert RunSplit(7).get_n_splits() == 7


def test_make_splitter():
    assert PROTOCOLS == ("paper", "runs")
    paper = make_splitter("paper", n_splits=4, test_size=0.25, random_state=1)
    assert isinstance(paper, ShuffleSplit)
    assert paper.get_n_splits() == 4 and paper.test_size == 0.25
    y = np.array(["a"] * 20 + ["b"] * 20)
    groups = np.repeat([f"r{i}" for i in range(8)], 5)
    _, test = next(paper.split(np.zeros((40, 1)), y))
    assert len(test) == 10  # windows split at random: runs end up on both sides
    runs = make_splitter("runs", n_splits=3, random_state=1)
    assert isinstance(runs, RunSplit) and runs.n_splits == 3
    _, test = next(runs.split(None, y, groups))
    assert Counter(y[test]) == {"a": 5, "b": 5}  # one of each class's four runs
    with pytest.raises(ParameterError, match="protocol must be one of paper, runs, got 'kfold'"):
        make_splitter("kfold")
    with pytest.raises(ParameterError, match="n_splits must be a positive integer"):
        make_splitter("paper", n_splits=2.5)
