"""Whisker layout and tactile observations."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.body import CRUNCHBOT_LAYOUT, TactileObservation, WhiskerLayout
from feeler.errors import ParameterError


def test_layout_points_rotate_with_the_pose():
    pts = CRUNCHBOT_LAYOUT.floor_points(np.array([1.0, 2.0, np.pi / 2]))
    np.testing.assert_allclose(pts, [[0.8, 2.05], [1.2, 2.05]], atol=1e-12)
    origins, dirs = CRUNCHBOT_LAYOUT.object_rays(np.array([0.0, 0.0, 0.0]))
    np.testing.assert_allclose(np.hypot(*origins.T), 0.17)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=-1), 1.0)
    batch = CRUNCHBOT_LAYOUT.floor_points(np.zeros((5, 3)))
    assert batch.shape == (5, 2, 2)


def test_a_whisker_outside_the_body_is_refused():
    with pytest.raises(ParameterError, match=r"object_base_xy_m\[0\].*outside the body"):
        WhiskerLayout(np.zeros((2, 2)), np.array([[0.3, 0.0]]), np.array([0.0]))
    with pytest.raises(ParameterError, match=r"floor_xy_m\[1\]"):
        WhiskerLayout(np.array([[0.0, 0.1], [0.0, 0.5]]), np.zeros((0, 2)), np.zeros(0))


def test_observation_shapes_are_checked():
    obs = TactileObservation(np.zeros((2, 3)), np.array([np.nan, 0.05]), ("a", "b", "c"))
    assert not obs.distance_m.flags.writeable
    with pytest.raises(ParameterError, match="texture_loglik"):
        TactileObservation(np.zeros((2, 2)), np.zeros(4), ("a", "b", "c"))


def test_the_crunchbot_layout_is_read_only():
    for arr in (CRUNCHBOT_LAYOUT.floor_xy_m, CRUNCHBOT_LAYOUT.object_base_xy_m,
                CRUNCHBOT_LAYOUT.object_angle_rad):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0.0
    assert CRUNCHBOT_LAYOUT.floor_xy_m[0].tolist() == [0.05, 0.20]
