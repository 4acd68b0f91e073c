"""Tactile SLAM: the Rao-Blackwellised filter against brute-force enumeration on a tiny world."""

import itertools

import numpy as np
import pytest

from feeler.errors import FeelerError, ParameterError
from feeler.localization import MotionNoise
from feeler.localization.likelihood import distance_log_terms, texture_log_lut
from feeler.localization.slam import (
    SlamFilter,
    contact_world,
    map_posterior,
    map_scores,
    slam_update,
    tile_grid,
)
from feeler.sim.tactile import TactileObservation

from .conftest import tiny_world

TILE_M = 0.5


def _random_observation(tables, rng, no_reading=()):
    n_tex = len(tables.textures)
    ll = rng.normal(0.0, 2.0, (tables.layout.n_floor, n_tex))
    for w in no_reading:
        ll[w] = np.nan
    d = np.where(rng.random(tables.layout.n_object) < 0.5,
                 rng.uniform(0.0, tables.layout.whisker_length_m, tables.layout.n_object),
                 np.nan)
    return TactileObservation(ll, d, tables.textures, distance_sigma_m=0.01)


def _tip_tile(layout, pose):
    """Tile index (row 0 at the top of the 2×2 map) under each floor tip, -1 off the map."""
    out = []
    for x, y in layout.floor_points(np.asarray(pose, float)):
        col, row_up = int(np.floor(x / TILE_M)), int(np.floor(y / TILE_M))
        out.append((1 - row_up) * 2 + col if 0 <= col < 2 and 0 <= row_up < 2 else -1)
    return out


def _brute_force(tables, trajectories, observations):
    """Exact posterior over (trajectory, map) by enumerating every map: the trajectory
    marginal (n_hyp,) and the per-tile texture marginals (4, n_tex)."""
    n_tex = len(tables.textures)
    lay, m = tables.layout, tables.model
    sigma = np.sqrt(observations[0].distance_sigma_m**2 + tables.table_sigma_m**2)
    maps = list(itertools.product(range(n_tex), repeat=4))
    logjoint = np.zeros((len(trajectories), len(maps)))
    for h, traj in enumerate(trajectories):
        for pose, obs in zip(traj, observations, strict=True):
            _, d_exp = tables.expected(np.asarray(pose, float)[None])
            _k, iy, ix, _ = tables.index(np.asarray(pose, float)[None])
            contact = distance_log_terms(d_exp[0], obs.distance_m, sigma, lay.whisker_length_m,
                                         m) + tables.log_prior[iy[0], ix[0]]
            lut = texture_log_lut(obs.texture_loglik, m)
            tiles = _tip_tile(lay, pose)
            for a, mp in enumerate(maps):
                tex = contact
                for w, j in enumerate(tiles):
                    tex += lut[w, -1] if j < 0 else lut[w, mp[j]]
                logjoint[h, a] += tex
    joint = np.exp(logjoint - logjoint.max())
    joint /= joint.sum()
    traj_post = joint.sum(axis=1)
    tile_post = np.zeros((4, n_tex))
    for a, mp in enumerate(maps):
        for j in range(4):
            tile_post[j, mp[j]] += joint[:, a].sum()
    return traj_post, tile_post


def test_rao_blackwellised_update_equals_brute_force_posterior(tiny_tables):
    rng = np.random.default_rng(3)
    n_tex = len(tiny_tables.textures)
    # five hypotheses of a three-step trajectory: straddling tiles, near walls, tips off the map
    trajectories = np.array([
        [[0.30, 0.30, 0.0], [0.45, 0.30, 0.3], [0.50, 0.45, 1.2]],
        [[0.25, 0.70, -1.5], [0.40, 0.60, -0.8], [0.55, 0.55, 0.0]],
        [[0.50, 0.50, 0.7], [0.60, 0.40, 2.0], [0.40, 0.20, 3.0]],
        [[0.15, 0.50, 0.0], [0.20, 0.40, 0.0], [0.22, 0.30, -0.4]],
        [[0.75, 0.25, 1.57], [0.80, 0.30, 1.6], [0.85, 0.20, 1.0]],
    ])
    observations = [_random_observation(tiny_tables, rng, no_reading=(1,) if t == 1 else ())
                    for t in range(3)]
    rows, cols = tile_grid(tiny_tables, TILE_M)
    logmaps = np.full((len(trajectories), rows * cols, n_tex), -np.log(n_tex))
    logw = np.zeros(len(trajectories))
    for t, obs in enumerate(observations):
        enc = tiny_tables.encode(obs)
        reading = ~np.isnan(obs.texture_loglik).any(axis=1)
        logw += slam_update(trajectories[:, t], logmaps, enc, reading, tiny_tables, TILE_M,
                            rows, cols)
    w = np.exp(logw - logw.max())
    w /= w.sum()
    traj_post, tile_post = _brute_force(tiny_tables, trajectories, observations)
    assert traj_post.min() > 1e-4  # every hypothesis counts: the comparison is not trivial
    np.testing.assert_allclose(w, traj_post, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(map_posterior(logmaps, w), tile_post, rtol=1e-9, atol=1e-12)
    # each particle's map is still a distribution per tile, and it moved from uniform
    np.testing.assert_allclose(np.exp(logmaps).sum(axis=2), 1.0, atol=1e-12)
    assert np.abs(tile_post - 1.0 / n_tex).max() > 0.05


def test_two_whiskers_over_one_tile_fold_in_sequence(tiny_tables):
    """Two readings of one tile: the predictive terms multiply to p(r1, r2) of the tile."""
    lay = tiny_tables.layout
    pose = np.array([[0.25, 0.25, 0.0]])  # both tips (±0.12 m to the side) over tile (1, 0)
    assert _tip_tile(lay, pose[0]) == [2, 2]
    ll = np.array([[0.0, -1.0], [-2.0, 0.0]])
    obs = TactileObservation(ll, np.full(lay.n_object, np.nan), tiny_tables.textures)
    enc = tiny_tables.encode(obs)
    logmaps = np.full((1, 4, 2), np.log(0.5))
    out = slam_update(pose, logmaps, enc, np.array([True, True]), tiny_tables, TILE_M, 2, 2)
    lut = texture_log_lut(ll, tiny_tables.model)
    contact = tiny_tables.log_likelihood(
        TactileObservation(np.full_like(ll, np.nan), obs.distance_m, obs.textures), pose)
    joint = 0.5 * np.exp(lut[0, :2] + lut[1, :2])
    np.testing.assert_allclose(out - contact, np.log(joint.sum()), rtol=1e-12)
    np.testing.assert_allclose(np.exp(logmaps[0, 2]), joint / joint.sum(), rtol=1e-12)
    np.testing.assert_allclose(np.exp(logmaps[0, [0, 1, 3]]), 0.5)


def _filter(tables, n=50, **kw):
    return SlamFilter(tables, MotionNoise(), n_particles=n, tile_m=TILE_M, **kw)


def _drive(f, tables, seed):
    rng = np.random.default_rng(seed)
    f.reset(seed, pose=np.array([0.3, 0.3, 0.0]), cov=np.diag([0.02, 0.02, 0.05]) ** 2)
    for _ in range(15):
        f.predict(np.array([0.02, 0.0, 0.02]))
        f.update(_random_observation(tables, rng))
    return f.estimate()[0], f.map_estimate()


def test_filter_is_deterministic_under_a_seed_and_keeps_a_distribution(tiny_tables):
    a_mean, a_map = _drive(_filter(tiny_tables), tiny_tables, 5)
    b_mean, b_map = _drive(_filter(tiny_tables), tiny_tables, 5)
    c_mean, _ = _drive(_filter(tiny_tables), tiny_tables, 6)
    np.testing.assert_array_equal(a_mean, b_mean)
    np.testing.assert_array_equal(a_map, b_map)
    assert not np.array_equal(a_mean, c_mean)
    assert a_map.shape == (4, 2)
    np.testing.assert_allclose(a_map.sum(axis=1), 1.0)


def test_filter_learns_the_tiles_it_feels(tiny_tables):
    """Readings that always say rough carpet under the tips: those tiles become rough."""
    f = _filter(tiny_tables, n=20, ess_fraction=1.0)
    f.reset(0, pose=np.array([0.25, 0.25, 0.0]), cov=np.diag([0.01, 0.01, 0.01]) ** 2)
    obs = TactileObservation(np.array([[-3.0, 0.0], [-3.0, 0.0]]), np.full(2, np.nan),
                             tiny_tables.textures)
    for _ in range(5):
        f.predict(np.zeros(3))
        f.update(obs)
    m = f.map_estimate()
    assert m[2, 1] > 0.99  # tile (row 1, col 0): both tips
    np.testing.assert_allclose(m[[0, 1, 3]], 0.5)  # never felt: still uniform
    acc, loss = map_scores(m, np.array([0, 1, 1, 0]))
    assert acc == 0.25 and loss > np.log(2) * 0.7
    acc, _ = map_scores(m, np.array([0, 1, 1, 0]), np.array([False, False, True, False]))
    assert acc == 1.0


def test_known_walls_drops_the_obstacles():
    w = tiny_world()
    assert contact_world(w, "obstacles") is w
    walls = contact_world(w, "walls")
    assert walls.obstacles == () and walls.walls == w.walls
    with pytest.raises(ParameterError, match="known"):
        contact_world(w, "everything")


def test_bad_parameters(tiny_tables):
    with pytest.raises(ParameterError, match="n_particles"):
        _filter(tiny_tables, n=0)
    with pytest.raises(ParameterError, match="tile_m"):
        SlamFilter(tiny_tables, tile_m=0.3)
    with pytest.raises(ParameterError, match="pose is required"):
        _filter(tiny_tables).reset(0)
    with pytest.raises(FeelerError, match="reset"):
        _filter(tiny_tables).map_estimate()
    with pytest.raises(ParameterError, match="mask"):
        map_scores(np.full((4, 2), 0.5), np.zeros(4, int), np.zeros(4, bool))
