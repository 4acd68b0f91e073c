"""Unicycle kinematics: analytic paths and angle wrapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from feeler.body import diff_drive_step, diff_drive_step_scalar, wrap_angle
from feeler.errors import ParameterError


def test_straight_line_moves_along_the_heading():
    pose = np.array([1.0, 2.0, math.radians(30)])
    out = diff_drive_step(pose, 2.0, 0.0, 0.5)
    np.testing.assert_allclose(out, [1.0 + math.cos(math.radians(30)),
                                     2.0 + math.sin(math.radians(30)), math.radians(30)])
    assert pose[0] == 1.0  # the input is not modified


def test_a_full_circle_returns_to_the_start():
    pose = np.array([3.0, -1.0, 0.4])
    n, v, w = 37, 0.8, 2 * math.pi / (37 * 0.1)
    p = pose
    for _ in range(n):
        p = diff_drive_step(p, v, w, 0.1)
    np.testing.assert_allclose(p, pose, atol=1e-12)


def test_a_quarter_turn_ends_on_the_circle():
    # radius v / w = 2 m to the left of the start: centre (0, 2)
    p = np.zeros(3)
    for _ in range(10):
        p = diff_drive_step(p, 1.0, 0.5, math.pi / 10)  # 10 steps of π/20 rad
    np.testing.assert_allclose(p, [2.0, 2.0, math.pi / 2], atol=1e-12)


def test_omega_to_zero_is_continuous():
    pose = np.array([0.0, 0.0, 1.0])
    a = diff_drive_step(pose, 1.3, 0.0, 0.7)
    b = diff_drive_step(pose, 1.3, 1e-9, 0.7)
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert np.all(np.isfinite(diff_drive_step(pose, 1.0, 1e-300, 0.1)))


def test_vectorised_over_poses_and_commands():
    rng = np.random.default_rng(3)
    poses = rng.uniform(-5, 5, size=(20, 3))
    v, w = rng.uniform(-1, 2, 20), rng.uniform(-3, 3, 20)
    w[::5] = 0.0
    batch = diff_drive_step(poses, v, w, 0.05)
    for i in range(20):
        one = diff_drive_step(poses[i], v[i], w[i], 0.05)
        np.testing.assert_allclose(batch[i], one, atol=1e-14)
        np.testing.assert_allclose(
            diff_drive_step_scalar(*poses[i], v[i], w[i], 0.05), one, atol=1e-12
        )


@pytest.mark.parametrize(
    ("pose", "dt"), [(np.zeros(2), 0.1), (np.zeros((2, 4)), 0.1), (np.zeros(3), 0.0),
                     (np.zeros(3), -1.0), (np.zeros(3), float("nan"))]
)
def test_bad_input_is_refused(pose, dt):
    with pytest.raises(ParameterError, match=r"pose|dt_s"):
        diff_drive_step(pose, 1.0, 0.0, dt)


angles = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@given(angles)
def test_wrap_angle_lands_in_range_and_keeps_the_direction(theta):
    w = wrap_angle(theta)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(theta), abs_tol=1e-6)
    assert math.isclose(math.sin(w), math.sin(theta), abs_tol=1e-6)
    assert wrap_angle(w) == w


@given(st.lists(angles, min_size=1, max_size=20))
def test_wrap_angle_arrays_agree_with_scalars(thetas):
    arr = wrap_angle(np.array(thetas))
    assert np.all((arr >= -np.pi) & (arr < np.pi))
    np.testing.assert_allclose(arr, [wrap_angle(t) for t in thetas], atol=1e-9)


def test_wrap_angle_of_pi_is_minus_pi():
    assert wrap_angle(math.pi) == -math.pi
    assert wrap_angle(np.array([math.pi]))[0] == -math.pi
