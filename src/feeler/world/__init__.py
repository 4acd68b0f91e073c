"""Worlds: terrain rasters, obstacles and walls; map files; the paper's track and arena.

The ground is a :class:`TerrainMap` (terrain ids in image order, ROS ``map_server`` origin);
solids are :class:`Obstacle` polygons and :class:`Wall` segments; a :class:`World` holds all
three and answers vectorised queries (terrain under points, ray casts, point in obstacle).
Maps are saved and loaded as YAML + PNG (:func:`save_map`, :func:`load_map`) and drawn by the
generators in :data:`MAP_GENERATORS` (:func:`make_track`, :func:`make_arena`).
"""

from feeler.world.arena import Arena, make_arena
from feeler.world.generators import MAP_GENERATORS, GeneratedMap, MapGenerator, make_map
from feeler.world.mapfile import load_map, save_map
from feeler.world.shapes import Obstacle, Wall
from feeler.world.terrain import DEFAULT_COLOURS, OUTSIDE, OUTSIDE_NAME, TerrainMap
from feeler.world.track import Track, make_track
from feeler.world.world import World

__all__ = [
    "DEFAULT_COLOURS",
    "MAP_GENERATORS",
    "OUTSIDE",
    "OUTSIDE_NAME",
    "Arena",
    "GeneratedMap",
    "MapGenerator",
    "Obstacle",
    "TerrainMap",
    "Track",
    "Wall",
    "World",
    "load_map",
    "make_arena",
    "make_map",
    "make_track",
    "save_map",
]
