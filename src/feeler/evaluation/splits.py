"""The two evaluation protocols, as scikit-learn splitters.

``paper``
    A random 70/30 split of *windows*, repeated (Giguère & Dudek, ICRA 2009). Windows of one
    run fall on both sides, so neighbouring, correlated windows are tested against each other:
    optimistic.
``runs``
    A 70/30 split of *runs*, class by class (each class keeps about 30 % of its runs for
    testing), repeated. No run is on both sides. feeler's honest default.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Iterator

import numpy as np
from sklearn.model_selection import ShuffleSplit

from feeler.errors import DataError, ParameterError

__all__ = ["PROTOCOLS", "RunSplit", "make_splitter"]

logger = logging.getLogger(__name__)

PROTOCOLS = ("paper", "runs")


class RunSplit:
    """Repeated, class-balanced 70/30 splits of runs.

    Each run is assigned to the class most of its windows carry. For every class with at least
    two runs, ``round(test_size * n_runs)`` of its runs (at least one, at most all but one) go to
    the test side; a class with a single run is kept for training only (and logged), since it
    cannot be tested on a run it was not trained on.

    Parameters
    ----------
    n_splits : int
    test_size : float in (0, 1)
    random_state : int, optional
    """

    def __init__(
        self, n_splits: int = 25, *, test_size: float = 0.3, random_state: int | None = None
    ):
        _check_split_args(n_splits, test_size)
        self.n_splits = n_splits
        self.test_size = test_size
        self.random_state = random_state

    def get_n_splits(self, X=None, y=None, groups=None) -> int:
        return self.n_splits

    def split(self, X, y, groups) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(train_index, test_index)`` pairs; ``groups`` are the run ids."""
        if groups is None:
            raise ParameterError("the 'runs' protocol needs groups (the run id of every window)")
        y = np.asarray(y)
        groups = np.asarray(groups)
        if len(y) != len(groups):
            raise DataError(f"y has {len(y)} entries but groups has {len(groups)}")
        runs = np.unique(groups)
        run_class = {r: Counter(y[groups == r].tolist()).most_common(1)[0][0] for r in runs}
        by_class: dict[str, list] = {}
        for r in runs:
            by_class.setdefault(run_class[r], []).append(r)
        single = sorted(c for c, rs in by_class.items() if len(rs) < 2)
        if single:
            logger.warning("classes with a single run are used for training only: %s", single)
        if len(single) == len(by_class):
            raise DataError(
                "the 'runs' protocol needs at least two runs of some class; every class has one "
                "(use --protocol paper, or record more runs)"
            )
        rng = np.random.default_rng(self.random_state)
        for _ in range(self.n_splits):
            test_runs = []
            for c in sorted(by_class):
                rs = by_class[c]
                if len(rs) < 2:
                    continue
                k = int(np.clip(round(self.test_size * len(rs)), 1, len(rs) - 1))
                test_runs.extend(rng.permutation(rs)[:k].tolist())
            is_test = np.isin(groups, test_runs)
            yield np.flatnonzero(~is_test), np.flatnonzero(is_test)


def _check_split_args(n_splits: int, test_size: float) -> None:
    if int(n_splits) != n_splits or n_splits < 1:
        raise ParameterError(f"n_splits must be a positive integer, got {n_splits}")
    if not 0 < test_size < 1:
        raise ParameterError(f"test_size must be in (0, 1), got {test_size}")


def make_splitter(protocol: str, *, n_splits: int = 25, test_size: float = 0.3, random_state=None):
    """The splitter of a protocol name: ``'paper'`` (windows) or ``'runs'``."""
    _check_split_args(n_splits, test_size)
    if protocol == "paper":
        return ShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=random_state)
    if protocol == "runs":
        return RunSplit(n_splits, test_size=test_size, random_state=random_state)
    raise ParameterError(f"protocol must be one of {', '.join(PROTOCOLS)}, got {protocol!r}")
