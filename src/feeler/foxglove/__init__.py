"""feeler's runs in Foxglove: the arena, the robot's true and believed pose, its whiskers and
contacts, the filter's belief, class probabilities and events, on Foxglove's well-known
schemas (``foxglove.SceneUpdate``, ``FrameTransforms``, ``PoseInFrame``, ``PointCloud``,
``Grid``, ``Log``), recorded to MCAP or served over the Foxglove WebSocket protocol.

An output stage, like :mod:`feeler.viz`: only the command line imports it. The layout
``docs/foxglove/feeler.json`` opens the panels for these topics.
"""

from feeler.foxglove.publish import (
    publish_belief,
    publish_event,
    publish_gaussians,
    publish_poses,
    publish_probabilities,
    publish_scene,
    publish_whiskers,
    softmax,
)
from feeler.foxglove.sink import TOPICS, RecorderSink, ServerSink, Tee

__all__ = [
    "TOPICS",
    "RecorderSink",
    "ServerSink",
    "Tee",
    "publish_belief",
    "publish_event",
    "publish_gaussians",
    "publish_poses",
    "publish_probabilities",
    "publish_scene",
    "publish_whiskers",
    "softmax",
]
