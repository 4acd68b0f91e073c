"""The compiled foveal step against its NumPy specification (same numbers, to rounding)."""

import math

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.localization import MotionNoise
from feeler.localization import _fovea_kernels as fk
from feeler.localization.foveal import (
    FovealFilter,
    fit_mode,
    fovea_posterior,
    inflate,
    quantisation_cov,
)
from feeler.localization.likelihood import ObservationModel, texture_log_lut
from feeler.localization.motion import propagate_gaussian
from feeler.localization.tables import LikelihoodTables
from feeler.sim.tactile import TactileObservation

from .conftest import TINY_LAYOUT, observation_at, tiny_world


def _random_cov(rng, scale):
    A = rng.normal(size=(3, 3)) * scale
    return A @ A.T + np.diag(scale**2) * 0.1


def test_propagate_is_propagate_gaussian():
    rng = np.random.default_rng(0)
    noise = MotionNoise(trans_per_m=0.03, lateral_per_m=0.02, rot_per_rad=0.04,
                        drift_rad_per_m=0.05, min_trans_m=1e-3, min_rot_rad=3e-3)
    vec = np.array([noise.trans_per_m, noise.lateral_per_m, noise.rot_per_rad,
                    noise.drift_rad_per_m, noise.min_trans_m, noise.min_rot_rad])
    for _ in range(50):
        mean = np.array([rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(-4, 4)])
        cov = _random_cov(rng, np.array([0.05, 0.05, 0.1]))
        delta = rng.normal(0, [0.02, 0.01, 0.1])
        ref_m, ref_P = propagate_gaussian(mean, cov, delta, noise)
        m, P = np.empty(3), np.empty((3, 3))
        fk.propagate(mean, cov, delta, noise=vec, mu_out=m, P_out=P)
        np.testing.assert_allclose(m, ref_m, rtol=1e-13, atol=1e-15)
        assert -math.pi <= m[2] < math.pi
        np.testing.assert_allclose(P, ref_P, rtol=1e-12, atol=1e-18)
        np.testing.assert_array_equal(P, P.T)


def _step_reference(f, mean, cov, enc):
    """FovealFilter's update by the public NumPy functions."""
    lp, poses = fovea_posterior(mean, cov, f.tables, enc, f.fovea)
    extra = quantisation_cov(f.fovea, mean, cov, f.extra_cov)
    mode, c, log_mass = fit_mode(lp, poses, extra)
    if f.covariance == "fovea":
        c = inflate(c, f.fovea.fovea_cov)
    return lp, poses, mode, c, log_mass


def _run_pass(f, mean, cov, enc):
    t, fov, n = f.tables, f.fovea, f.fovea.n_cells
    lp = np.empty((n, n, n))
    imax = fk.fovea_pass(mean, cov, fov.n_sigma or 0.0, fov._half, f._grid, f._fixed,
                         t.origin_xy_m[0], t.origin_xy_m[1], t.cell_m, t.code, t.contact,
                         t.distance_m, t.log_prior, enc.code_lut, enc.wpar, enc.gpar, lp,
                         f._expo, f._geo)
    return lp, imax


@pytest.mark.parametrize("kwargs", [
    {},
    {"n_sigma": 3.0},
    {"n_cells": 7, "n_sigma": 2.0, "covariance": "fovea"},
    {"n_cells": 5, "extra_cov": np.diag([1e-4, 2e-4, 1e-3])},
])
def test_fovea_pass_and_fit_are_the_numpy_step(kwargs, tiny_tables):
    t = tiny_tables
    rng = np.random.default_rng(1)
    f = FovealFilter(t, MotionNoise(), **kwargs)
    for _ in range(12):
        mean = np.array([rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8), rng.uniform(-4, 4)])
        cov = _random_cov(rng, np.array([0.03, 0.03, 0.15]))
        truth = mean + rng.normal(0, [0.02, 0.02, 0.05])
        enc = t.encode(observation_at(t, truth, rng))
        lp_ref, poses, mode_ref, cov_ref, mass_ref = _step_reference(f, mean, cov, enc)
        lp, imax = _run_pass(f, mean, cov, enc)
        np.testing.assert_array_equal(np.isneginf(lp), np.isneginf(lp_ref))
        ok = np.isfinite(lp_ref)
        np.testing.assert_allclose(lp[ok], lp_ref[ok], rtol=1e-12, atol=1e-12)
        assert imax == int(np.argmax(lp_ref))
        # the geometry: world positions per (u, v), headings per φ
        n = f.fovea.n_cells
        geo = f._geo
        np.testing.assert_allclose(geo[0], poses[::n, 0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(geo[1], poses[::n, 1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(geo[4, :n], poses[:n, 2], rtol=0, atol=1e-15)
        np.exp(f._expo, out=f._expo)
        mode, c = np.empty(3), np.empty((3, 3))
        log_mass = fk.fovea_fit(f._expo, geo, imax, cov, f._extra, f._floor_L, mode, c)
        np.testing.assert_allclose(mode, mode_ref, rtol=0, atol=1e-15)
        np.testing.assert_allclose(c, cov_ref, rtol=1e-9, atol=1e-15 * np.abs(cov_ref).max())
        np.testing.assert_array_equal(c, c.T)
        assert lp.flat[imax] + log_mass == pytest.approx(mass_ref, rel=1e-12, abs=1e-12)


def test_filter_step_is_the_numpy_step(tiny_tables):
    t = tiny_tables
    rng = np.random.default_rng(2)
    for kwargs in ({}, {"n_sigma": 3.0, "covariance": "fovea"}):
        f = FovealFilter(t, MotionNoise(), **kwargs)
        mean, cov = np.array([0.4, 0.5, 0.3]), np.diag([0.03, 0.03, 0.1]) ** 2
        f.reset(0, pose=mean, cov=cov)
        for _ in range(10):
            delta = rng.normal([0.02, 0.0, 0.0], [0.005, 0.002, 0.05])
            obs = observation_at(t, mean + rng.normal(0, [0.01, 0.01, 0.03]), rng)
            mean, cov = propagate_gaussian(mean, cov, delta, f.motion)
            f.predict(delta)
            lp_ref, _, mode_ref, cov_ref, _ = _step_reference(f, mean, cov, t.encode(obs))
            f.update(obs)
            got_m, got_c = f.estimate()
            np.testing.assert_allclose(f.last_logpost_[np.isfinite(lp_ref)],
                                       lp_ref[np.isfinite(lp_ref)], rtol=1e-9)
            np.testing.assert_allclose(got_m, mode_ref, rtol=0, atol=1e-12)
            np.testing.assert_allclose(got_c, cov_ref, rtol=1e-9,
                                       atol=1e-14 * np.abs(cov_ref).max())
            mean, cov = mode_ref, cov_ref


def test_a_fovea_off_the_map_keeps_the_prior(tiny_tables):
    f = FovealFilter(tiny_tables, MotionNoise(), n_cells=3, width_m=0.02, half_angle_rad=0.1)
    start, cov = np.array([-0.5, -0.5, 0.0]), np.diag([0.01, 0.01, 0.02]) ** 2
    f.reset(0, pose=start, cov=cov)
    f.update(observation_at(tiny_tables, [0.5, 0.5, 0.0]))
    assert np.isneginf(f.last_logpost_).all()
    m, c = f.estimate()
    np.testing.assert_array_equal(m, start)
    np.testing.assert_array_equal(c, cov)


def _encode_reference(t, obs):
    """The encoding in NumPy, as the kernels' module text defines it."""
    m, length = t.model, t.layout.whisker_length_m
    lut = texture_log_lut(obs.texture_loglik, m)
    code_lut = lut[np.arange(t.layout.n_floor), t.code_digits].sum(axis=1)
    sigma = math.sqrt(obs.distance_sigma_m**2 + t.table_sigma_m**2)
    d = obs.distance_m
    has = ~np.isnan(d)
    wpar = np.column_stack([has, np.where(has, d, 0.0), np.full(d.size, math.log(m.p_miss)),
                            np.where(has, math.log(m.p_false / length), math.log1p(-m.p_false))])
    gpar = np.array([math.log1p(-m.p_miss),
                     (1 - m.p_outlier) / (sigma * math.sqrt(2 * math.pi)),
                     m.p_outlier / length, 0.5 / sigma**2, wpar[:, 3].sum()])
    return lut, code_lut, wpar, gpar, sigma


@pytest.mark.parametrize("confusion", [None, np.array([[0.8, 0.2], [0.25, 0.75]])])
def test_encode_is_the_numpy_encoding(confusion):
    model = ObservationModel(confusion=confusion, min_prob=0.02)
    t = LikelihoodTables.from_world(tiny_world(), TINY_LAYOUT, cell_m=0.1, n_headings=8,
                                    model=model)
    rng = np.random.default_rng(3)
    textures = t.textures
    cases = [
        TactileObservation(rng.normal(0, 3, (2, 2)), np.array([0.05, np.nan]), textures),
        TactileObservation(np.array([[np.nan, np.nan], [-1.0, -2.0]]), np.full(2, np.nan),
                           textures, distance_sigma_m=0.01),
        TactileObservation(np.array([[-40.0, 0.0], [0.0, -40.0]]), np.array([0.1, 0.02]),
                           textures),
        # the same in the other column order
        TactileObservation(np.array([[0.0, -40.0], [-40.0, 0.0]]), np.array([0.1, 0.02]),
                           textures[::-1]),
    ]
    for obs in cases:
        enc = t.encode(obs)
        ll = obs.texture_loglik if obs.textures == textures else obs.texture_loglik[:, ::-1]
        ref = _encode_reference(t, TactileObservation(ll, obs.distance_m, textures,
                                                      obs.distance_sigma_m))
        for got, want in zip((enc.lut, enc.code_lut, enc.wpar, enc.gpar), ref[:4], strict=True):
            np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-15)
        assert enc.sigma_m == ref[4]


def test_encode_refuses_a_confusion_of_another_size():
    model = ObservationModel(confusion=np.eye(3) * 0.7 + 0.1)
    t = LikelihoodTables.from_world(tiny_world(), TINY_LAYOUT, cell_m=0.1, n_headings=8,
                                    model=model)
    obs = TactileObservation(np.zeros((2, 2)), np.full(2, np.nan), t.textures)
    with pytest.raises(ParameterError, match="confusion is 3×3 but the observation has 2"):
        t.encode(obs)
