"""The distance experiment across whisker laws: the 2 × 2 per model and its record."""

from __future__ import annotations

import json

import pytest

from feeler.errors import ParameterError
from feeler.experiments.distance import distance_experiment
from feeler.experiments.distance_laws import CrossLawConfig, run

SMALL = CrossLawConfig(n_whiskers=2, seed=1, test_distances_mm=(90.0, 115.0, 140.0),
                       test_repeats=2)


@pytest.fixture(scope="module")
def record():
    return run(SMALL, command="feeler whisker distance --cross-law")


def test_record_has_the_2x2_cells_per_model(record):
    n = record.numbers
    assert record.experiment == "distance_laws"
    assert set(n["cells"]) == {"line", "mechanics"}
    for model in ("line", "mechanics"):
        assert set(n["cells"][model]) == {"cantilever", "elastica"}
        for a in ("cantilever", "elastica"):
            assert set(n["cells"][model][a]) == {"cantilever", "elastica"}
            for b in ("cantilever", "elastica"):
                cell = n["cells"][model][a][b]
                assert 0 < cell["mae_mm"] < 40 and 0 <= cell["tip_shaft_accuracy"] <= 1
                assert set(cell["std_error_mm"]) == {"1", "2", "combined", "pooled"}
                assert len(n["mae_by_distance_mm"][model][a][b]) == 3
    d = record.to_dict()
    assert d["provenance"]["command"] == "feeler whisker distance --cross-law"
    assert d["provenance"]["seed"] == 1 and d["config"]["sweep_rad"] == 0.05
    json.dumps(d)  # JSON-ready


def test_the_diagonal_is_the_distance_experiment(record):
    # trained and tested on the cantilever: the numbers of the ordinary distance experiment
    ref = distance_experiment(n_whiskers=2, seed=1, test_distances_mm=SMALL.test_distances_mm,
                              test_repeats=2)
    for model in ("line", "mechanics"):
        got = record.numbers["cells"][model]["cantilever"]["cantilever"]["std_error_mm"]
        assert got == ref["models"][model]["std_error_mm"]


def test_laws_agree_away_from_the_tip_and_differ_at_it(record):
    n = record.numbers
    ratio = n["peak_ratio_by_distance"]
    assert 0.99 < ratio[0] < 1.0  # 90 mm: the elastica a little softer
    assert ratio[-1] < ratio[0]
    assert n["lost_contacts"]["train"] > 0  # contacts drawn at the tip slip off
    mech = n["mae_by_distance_mm"]["mechanics"]["cantilever"]
    assert mech["elastica"][-1] > mech["cantilever"][-1]  # a lost contact reads as far


def test_bad_configs_are_errors():
    with pytest.raises(ParameterError, match="sweep_rad"):
        CrossLawConfig(sweep_rad=0.0)
    with pytest.raises(ParameterError, match="test_distances_mm"):
        CrossLawConfig(test_distances_mm=(150.0,))
