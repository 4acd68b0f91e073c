"""Table I over seeds of the synthetic rod data: per-seed cells, the gain and its summary."""

from __future__ import annotations

import pytest

from feeler.errors import ParameterError
from feeler.experiments.table1 import PAPER_TABLE1, Table1SeedsConfig, run_table1_seeds

TINY = dict(seconds_per_class=12.0, runs_per_class=3, windows_s=(1.0, 2.0), n_splits=1,
            surfaces=("grass", "paving", "carpet"))


@pytest.fixture(scope="module")
def two_seeds():
    calls = []
    rec = run_table1_seeds(Table1SeedsConfig(seeds=(3, 1), **TINY), progress=calls.append)
    return rec, calls


def test_every_seed_has_every_cell_and_the_summary_follows_from_them(two_seeds):
    rec, calls = two_seeds
    n = rec.numbers
    assert rec.experiment == "table1_seeds" and len(calls) == 2 * 2 * 2  # seeds×windows×protocols
    assert [s["seed"] for s in n["per_seed"]] == [3, 1]
    assert n["windows_s"] == [1.0, 2.0] and n["protocols"] == ["paper", "runs"]
    for s in n["per_seed"]:
        assert set(s["cells"]) == {"1s/paper", "1s/runs", "2s/paper", "2s/runs"}
        for c in s["cells"].values():
            assert 0.0 <= c["accuracy_mean"] <= 1.0
            assert set(c["per_class_percent"]) == {"grass", "paving", "carpet"}
            # grass and paving are outdoor surfaces, carpet is not: the subset is scored
            assert 0.0 <= c["outdoor_accuracy_mean"] <= 1.0
        assert s["cells"]["1s/runs"]["n_windows"] == 3 * 12
        assert s["cells"]["2s/runs"]["n_runs"] == 3 * 3
    for proto, sm in n["summary"].items():
        acc = [[s["cells"][f"{w}/{proto}"]["accuracy_mean"] for s in n["per_seed"]]
               for w in ("1s", "2s")]
        gain = [b - a for a, b in zip(*acc, strict=True)]
        assert sm["gain"] == pytest.approx(gain)
        assert sm["gain_min"] == pytest.approx(min(gain))
        assert sm["gain_mean"] == pytest.approx(sum(gain) / 2)
        assert sm["longer_wins_every_seed"] is (min(gain) > 0)
        assert sm["accuracy_min"]["1s"] == pytest.approx(min(acc[0]))
        assert sm["accuracy_max"]["2s"] == pytest.approx(max(acc[1]))
    assert n["paper_accuracy"] == {"1s": PAPER_TABLE1[1.0], "4s": PAPER_TABLE1[4.0]}
    assert rec.provenance.seed is None
    d = rec.to_dict()
    assert d["config"]["seeds"] == [3, 1] and d["summary"] == n["summary"]


def test_a_seed_gives_the_same_numbers_alone_as_beside_others(two_seeds):
    alone = run_table1_seeds(Table1SeedsConfig(seeds=(1,), **TINY))
    assert alone.numbers["per_seed"][0] == two_seeds[0].numbers["per_seed"][1]


@pytest.mark.parametrize(("changes", "message"), [
    ({"seeds": ()}, "seeds must hold at least one seed"),
    ({"seeds": (0, -1)}, "seeds must be an integer >= 0"),
    ({"seeds": (2, 2)}, "seeds must be distinct"),
    ({"windows_s": (4.0, 1.0)}, "at least two increasing lengths"),
    ({"windows_s": (1.0,)}, "at least two increasing lengths"),
    ({"protocols": ("paper", "random")}, "unknown protocol 'random'"),
    ({"n_splits": 0}, "n_splits must be"),
    ({"seconds_per_class": 12.0, "runs_per_class": 4}, "shorter than the longest window, 4 s"),
    ({"surfaces": ("grass",)}, "at least two surfaces"),
    ({"rod_model": "toy"}, "unknown rod_model 'toy'"),
])
def test_bad_configs_are_refused(changes, message):
    with pytest.raises(ParameterError, match=message):
        Table1SeedsConfig(**changes)


def test_a_config_of_another_experiment_is_refused():
    with pytest.raises(ParameterError, match="config must be a Table1SeedsConfig"):
        run_table1_seeds({"seeds": (0,)})
