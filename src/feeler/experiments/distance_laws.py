"""Contact distance across whisker laws: train on one law, test on the other.

feeler's ``mechanics`` distance model fits the power law of the small-deflection tapered
cantilever that also makes the default synthetic contacts, so its error on them says little
about a real whisker. :func:`cross_law_experiment` makes the same whiskers' contacts (same
draws) with two laws — the ``cantilever`` and the large-deflection ``elastica`` with a
sliding, slipping contact (:mod:`feeler.synth.whisker_elastica`) — and scores the line and
the mechanics model in a 2 × 2 per model: trained on each law, tested on each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.experiments.distance import (
    PAPER_STD_ERROR_MM,
    TEST_DISTANCES_MM,
    contact_sets,
    score_model,
)
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.synth.whisker import WHISKER_LAWS

__all__ = ["CrossLawConfig", "cross_law_experiment", "run"]

MODELS = ("line", "mechanics")


@dataclass(frozen=True)
class CrossLawConfig:
    """``feeler whisker distance --cross-law``.

    Attributes
    ----------
    n_whiskers : int
    seed : int
    sweep_rad : float
        Nominal sweep of a whisk past first contact, rad (CrunchBot-like: 0.05).
    test_distances_mm : tuple of float
    test_repeats : int
    tip_zone_mm : float
    """

    n_whiskers: int = 4
    seed: int = 0
    sweep_rad: float = 0.05
    test_distances_mm: tuple[float, ...] = TEST_DISTANCES_MM
    test_repeats: int = 3
    tip_zone_mm: float = 20.0

    def __post_init__(self) -> None:
        check_int("n_whiskers", self.n_whiskers, low=1)
        check_int("seed", self.seed, low=0)
        check_int("test_repeats", self.test_repeats, low=1)
        check_real("sweep_rad", self.sweep_rad, low=0, low_open=True, high=0.3)
        check_real("tip_zone_mm", self.tip_zone_mm, low=0, low_open=True)
        d = tuple(self.test_distances_mm)
        if not d or any(not (np.isfinite(x) and 1.0 <= x <= 140.0) for x in d):
            raise ParameterError(
                f"test_distances_mm must be distances in [1, 140] mm, got {d!r}")


def cross_law_experiment(config: CrossLawConfig) -> dict[str, Any]:
    """Both models trained on each whisker law and tested on each.

    Returns
    -------
    dict
        ``cells[model][train_law][test_law]``: ``mae_mm`` (mean ``|r̂ - r|``, each whisker's
        own fit), ``combined_mae_mm`` (one fit to all whiskers), ``std_error_mm`` (RMS, per
        whisker, ``combined``, ``pooled``, as :func:`~feeler.experiments.distance.
        distance_experiment`), ``tip_shaft_accuracy``; ``mae_by_distance_mm[model][train][test]``
        (one value per test distance); ``peak_ratio_by_distance``: the median ratio of the
        elastica's peak deflection to the cantilever's for the same contact, per test distance;
        ``lost_contacts``: the fraction of elastica contacts (train, test) whose peak stays
        below half the cantilever's (the contact slipped off the tip early in the whisk).
    """
    c = config
    sets = {
        law: contact_sets(n_whiskers=c.n_whiskers, seed=c.seed,
                          test_distances_mm=c.test_distances_mm, test_repeats=c.test_repeats,
                          whisker_law=law, sweep_rad=c.sweep_rad)
        for law in WHISKER_LAWS
    }
    dists = [float(d) for d in c.test_distances_mm]
    cells: dict[str, Any] = {}
    by_dist: dict[str, Any] = {}
    for model in MODELS:
        cells[model], by_dist[model] = {}, {}
        for a in WHISKER_LAWS:
            cells[model][a], by_dist[model][a] = {}, {}
            for b in WHISKER_LAWS:
                s = score_model(model, sets[a], sets[b], n_whiskers=c.n_whiskers,
                                tip_zone_mm=c.tip_zone_mm)
                err = np.abs(s.pop("pred") - sets[b]["r_test"])
                s.pop("curves")
                cells[model][a][b] = s
                by_dist[model][a][b] = [float(err[sets[b]["r_test"] == d].mean())
                                        for d in dists]
    cant, ela = sets["cantilever"], sets["elastica"]
    ratio = ela["f_test"] / cant["f_test"]
    return {
        "cells": cells,
        "mae_by_distance_mm": by_dist,
        "peak_ratio_by_distance": [float(np.median(ratio[cant["r_test"] == d])) for d in dists],
        "lost_contacts": {
            "train": float(np.mean(ela["f_train"] < 0.5 * cant["f_train"])),
            "test": float(np.mean(ela["f_test"] < 0.5 * cant["f_test"])),
        },
        "test_distances_mm": dists,
        "laws": list(WHISKER_LAWS),
        "n_train": int(cant["r_train"].size),
        "n_test": int(cant["r_test"].size),
    }


def run(config: CrossLawConfig, *, command: str | None = None,
        progress: Any = None) -> ExperimentRecord:
    """The cross-law experiment as a record (``experiment="distance_laws"``).

    ``numbers``: everything :func:`cross_law_experiment` returns plus ``n_whiskers``, ``seed``,
    ``sweep_rad`` and ``paper_std_error_mm``.
    """
    res = cross_law_experiment(config)
    numbers = {**res, "n_whiskers": config.n_whiskers, "seed": config.seed,
               "sweep_rad": config.sweep_rad, "paper_std_error_mm": dict(PAPER_STD_ERROR_MM)}
    return ExperimentRecord(
        "distance_laws", config, numbers, provenance(config.seed, command=command),
        description=(
            "Radial contact distance when the contacts follow another whisker law than the "
            "one the model was trained on: cells[model][train_law][test_law] give the mean "
            "absolute error (mm) of each whisker's own fit (mae_mm) and of one fit to all "
            "whiskers (combined_mae_mm), the RMS errors as in the distance experiment, and "
            "the tip/shaft accuracy (a fraction). The same whiskers, positions, sweeps and "
            "noise under both laws."
        ),
    )
