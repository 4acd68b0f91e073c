"""Tactile SLAM experiment: same seeds, same numbers; the scored tiles; bad input."""

import math

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.experiments.slam import CONTRACT_KEYS, SlamConfig, run, scored_tiles
from feeler.localization import LikelihoodTables
from feeler.localization.slam import contact_world
from feeler.world import make_arena

SMALL = dict(runs=2, seconds=20.0, particles=30, cell_m=0.05, n_headings=16)


@pytest.fixture(scope="module")
def small_record():
    return run(SlamConfig(**SMALL))


def test_a_small_run_has_every_contract_number_and_is_reproducible(small_record):
    n = small_record.numbers
    for k in CONTRACT_KEYS:
        assert k in n, k
    assert len(n["map_accuracy"]) == 2 and len(n["final_error_m"]) == 2
    assert all(0.0 <= a <= 1.0 for a in n["map_accuracy"])
    # a tile counts only when its texture is strictly the most probable: the crossed tiles
    # are a subset of the free ones, and never-felt tiles are wrong
    for acc, cr, k in zip(n["map_accuracy"], n["map_accuracy_crossed"], n["crossed_tiles"],
                          strict=True):
        assert 0 < k <= n["free_tiles"]
        assert acc <= k / n["free_tiles"] + 1e-12
        assert math.isfinite(cr)
    assert n["map_accuracy_over_time"]["times_s"] == [10.0, 20.0]
    again = run(SlamConfig(**SMALL))
    assert again.numbers["map_accuracy"] == n["map_accuracy"]
    assert again.numbers["final_error_m"] == n["final_error_m"]
    learned = small_record.figures["learned_map"]
    assert learned.shape == (2, 25, 3)
    np.testing.assert_allclose(learned.sum(axis=2), 1.0)


def test_the_arena_scores_its_obstacle_free_tiles():
    arena = make_arena(rng=np.random.default_rng(0))
    tables = LikelihoodTables.from_arena(arena, cell_m=0.05, n_headings=8)
    truth, free = scored_tiles(arena, tables)
    assert free.sum() == 25 - len(arena.obstacle_tiles)
    for r, c in arena.obstacle_tiles:
        assert not free[r * 5 + c]
    legend = arena.world.terrain.legend
    assert [legend[t] for t in truth[:5]] == list(arena.tiles[0])


def test_a_world_with_no_free_tile_is_refused():
    arena = make_arena(rng=np.random.default_rng(0), size_m=1.0, tile_m=0.5, n_obstacles=4,
                       textures=("smooth_carpet", "rough_carpet"))
    with pytest.raises(ParameterError, match="world: no free"):
        LikelihoodTables.from_arena(arena, cell_m=0.05, n_headings=8)
    walls_only = LikelihoodTables.from_world(contact_world(arena.world, "walls"), cell_m=0.05,
                                             n_headings=8)
    with pytest.raises(ParameterError, match="world: no free tile"):
        scored_tiles(arena, walls_only)


@pytest.mark.parametrize(("kw", "match"), [
    ({"known": "floor"}, "known"), ({"particles": 0}, "particles"),
    ({"seconds": 5.0}, "seconds"), ({"observations": "slow"}, "observations"),
])
def test_bad_configs(kw, match):
    with pytest.raises(ParameterError, match=match):
        SlamConfig(**kw)
