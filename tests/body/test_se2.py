"""SE(2): one composition for arrays and floats, its inverse, and the old names re-exported."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from feeler.body import (
    between,
    between_motion,
    compose,
    compose_jacobians,
    compose_motion,
    wrap_angle,
)

finite = st.floats(-50.0, 50.0, allow_nan=False)
poses = st.tuples(finite, finite, st.floats(-20.0, 20.0))


def test_composition_rotates_the_increment_into_the_world():
    p = compose(np.array([1.0, 2.0, math.pi / 2]), np.array([0.5, 0.25, math.pi]))
    np.testing.assert_allclose(p, [0.75, 2.5, -math.pi / 2], atol=1e-12)


@given(poses, poses)
def test_floats_and_arrays_compose_alike(a, b):
    arr = compose(np.array(a), np.array(b), wrap=False)
    flt = compose_motion(a, b)
    np.testing.assert_allclose(arr, flt, rtol=1e-12, atol=1e-9)
    wrapped = compose_motion(a, b, wrap=True)
    assert -math.pi <= wrapped[2] < math.pi
    assert math.isclose(wrapped[2], wrap_angle(a[2] + b[2]), abs_tol=1e-12)


@given(poses, poses)
def test_between_undoes_compose(a, b):
    a, b = np.array(a), np.array(b)
    back = compose(a, between(a, b))
    np.testing.assert_allclose(back[:2], b[:2], atol=1e-9)
    assert abs(wrap_angle(back[2] - b[2])) < 1e-9
    np.testing.assert_allclose(between_motion(tuple(a), tuple(b)), between(a, b),
                               rtol=1e-12, atol=1e-9)


def test_compose_broadcasts_one_increment_over_many_poses():
    many = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, math.pi / 2], [0.0, 0.0, math.pi]])
    out = compose(many, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(out[:, :2], [[1.0, 0.0], [1.0, 2.0], [-1.0, 0.0]], atol=1e-12)
    assert out.shape == (3, 3)


def test_headings_are_wrapped_only_when_asked():
    a, b = (0.0, 0.0, 3.0), (0.0, 0.0, 3.0)
    assert compose_motion(a, b)[2] == 6.0
    assert compose(np.array(a), np.array(b), wrap=False)[2] == 6.0
    assert math.isclose(compose(np.array(a), np.array(b))[2], 6.0 - 2 * math.pi)


@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_lands_in_the_half_open_interval(theta):
    w = wrap_angle(theta)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(theta), abs_tol=1e-9)
    assert wrap_angle(np.array([theta]))[0] == w


def test_jacobians_match_finite_differences():
    pose, delta = np.array([0.3, -0.2, 0.7]), np.array([0.4, 0.1, -0.3])
    J, G = compose_jacobians(pose, delta)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        np.testing.assert_allclose((compose(pose + e, delta) - compose(pose - e, delta)) / (2 * h),
                                   J[:, k], atol=1e-8)
        np.testing.assert_allclose((compose(pose, delta + e) - compose(pose, delta - e)) / (2 * h),
                                   G[:, k], atol=1e-8)


def test_the_old_homes_re_export_the_same_objects():
    import feeler.body as body
    from feeler.localization import motion
    from feeler.robots import base
    from feeler.runtime import odometry
    from feeler.sim import kinematics, robot, tactile

    assert motion.compose is body.compose and motion.between is body.between
    assert motion.compose_jacobians is body.compose_jacobians
    assert base.compose_motion is body.compose_motion
    assert base.wheel_speeds is body.wheel_speeds
    assert kinematics.wrap_angle is odometry.wrap_angle is body.wrap_angle
    assert kinematics.diff_drive_step_scalar is body.diff_drive_step_scalar
    assert tactile.CRUNCHBOT_LAYOUT is body.CRUNCHBOT_LAYOUT
    assert tactile.TactileObservation is body.TactileObservation
    assert robot.Robot is body.MountLayout and robot.SensorMount is body.SensorMount


def test_the_integrator_composes_with_the_one_formula():
    a, b = np.array([1.0, 0.5, 0.3]), np.array([0.2, -0.1, 2.0])
    from feeler.runtime.odometry import compose as hub_compose

    assert hub_compose(a, b).tolist() == list(compose_motion(a, b))
