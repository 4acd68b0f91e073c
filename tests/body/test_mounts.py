"""Sensor mounts in the robot frame and their world positions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feeler.body import DEFAULT_MOUNTS, SensorMount
from feeler.body import MountLayout as Robot
from feeler.errors import ParameterError


def test_default_mounts_are_the_papers():
    assert [(m.name, m.x_m, m.y_m) for m in DEFAULT_MOUNTS] == [
        ("left", 0.6, 0.6), ("right", 0.6, -0.6)]


def test_mount_positions_rotate_with_the_heading():
    robot = Robot()
    np.testing.assert_allclose(robot.mount_positions(np.array([1.0, 1.0, 0.0])),
                               [[1.6, 1.6], [1.6, 0.4]])
    np.testing.assert_allclose(robot.mount_positions(np.array([0.0, 0.0, math.pi])),
                               [[-0.6, -0.6], [-0.6, 0.6]], atol=1e-12)
    many = robot.mount_positions(np.array([[1.0, 1.0, 0.0], [0.0, 0.0, math.pi]]))
    assert many.shape == (2, 2, 2)
    np.testing.assert_allclose(many[1], [[-0.6, -0.6], [-0.6, 0.6]], atol=1e-12)


def test_mount_lookup_and_validation():
    robot = Robot((SensorMount("tip", 1.0, 0.0),))
    assert robot.mount("tip").x_m == 1.0
    with pytest.raises(ParameterError, match="unknown mount 'left'; this robot has: tip"):
        robot.mount("left")
    with pytest.raises(ParameterError, match="unique"):
        Robot((SensorMount("a", 0, 0), SensorMount("a", 1, 0)))
    with pytest.raises(ParameterError, match="at least one"):
        Robot(())
    with pytest.raises(ParameterError, match="x_m of mount 'a' must be a finite number"):
        SensorMount("a", float("inf"), 0.0)
