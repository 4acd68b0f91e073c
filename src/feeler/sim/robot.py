"""A robot body with named sensor mounts: now :mod:`feeler.body.mounts`.

``Robot`` is :class:`feeler.body.MountLayout` under its former name; the names stay
importable from here and from :mod:`feeler.sim`.
"""

from feeler.body.mounts import DEFAULT_MOUNTS, SensorMount
from feeler.body.mounts import MountLayout as Robot

__all__ = ["DEFAULT_MOUNTS", "Robot", "SensorMount"]
