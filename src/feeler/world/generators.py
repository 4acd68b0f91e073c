"""Procedural maps by name: :data:`MAP_GENERATORS` holds ``track`` and ``arena``.

Every generator is called with keyword arguments only, takes the ``rng`` it must draw from,
and returns an object with a ``world`` (:class:`~feeler.world.world.World`) and a ``map``
(:class:`~feeler.world.terrain.TerrainMap`) attribute, so a command line can say
``--map track``:

>>> import numpy as np
>>> MAP_GENERATORS.names()
['arena', 'track']
>>> generated = make_map("arena", rng=np.random.default_rng(1), n_obstacles=2)
>>> len(generated.world.obstacles)
2
>>> make_map("maze", rng=np.random.default_rng(1))
Traceback (most recent call last):
...
feeler.errors.ParameterError: unknown map generator 'maze'; valid names: arena, track
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from feeler._registry import Registry
from feeler.world.arena import Arena, make_arena
from feeler.world.terrain import TerrainMap
from feeler.world.track import Track, make_track
from feeler.world.world import World

__all__ = ["MAP_GENERATORS", "GeneratedMap", "MapGenerator", "make_arena", "make_map",
           "make_track"]


class GeneratedMap(Protocol):
    """What a map generator returns: at least a world and its terrain map."""

    @property
    def world(self) -> World: ...

    @property
    def map(self) -> TerrainMap: ...


class MapGenerator(Protocol):
    """``generator(*, rng, **options) -> GeneratedMap``."""

    def __call__(self, *, rng: np.random.Generator, **options: Any) -> GeneratedMap: ...


MAP_GENERATORS: Registry[MapGenerator] = Registry("map generator")
MAP_GENERATORS.add("track", make_track)
MAP_GENERATORS.add("arena", make_arena)


def make_map(name: str, *, rng: np.random.Generator, **options: Any) -> Track | Arena:
    """Run the generator registered as ``name`` with ``rng`` and keyword ``options``."""
    return MAP_GENERATORS.get(name)(rng=rng, **options)
