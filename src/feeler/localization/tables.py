"""Likelihood tables: what each whisker should feel at every cell and heading of the arena.

TAROS 2011 precomputes the likelihoods offline "for each grid square of the arena". feeler keeps
the *expected* observation in dense arrays over a grid of cells ``(x, y)`` and heading bins, and
evaluates an observation's log-likelihood against them (the maths in
:mod:`feeler.localization.likelihood`, compiled loops in :mod:`feeler.localization._kernels`):

- ``texture[k, iy, ix, w]`` (int8): the terrain id under floor whisker ``w``'s tip, ``-1`` off
  the map;
- ``distance_m[k, iy, ix, w]`` (float32): the distance from object whisker ``w``'s base to the
  first wall or obstacle edge along the whisker, NaN beyond ``whisker_length_m`` (no contact);
- ``free[iy, ix]`` (bool): the robot's body disc (``layout.body_radius_m``) overlaps no wall
  or obstacle and lies on the map;
- ``log_prior[iy, ix]`` (float64): 0 on free cells, ``log model.overlap_prob`` where the body
  overlaps a solid but its centre is clear and on the map, -inf where the centre is inside an
  obstacle or off the map. It is added to every log-likelihood.

Grid: cell ``(iy, ix)`` has its centre at ``x = x0 + (ix + ½) cell_m``,
``y = y0 + (iy + ½) cell_m`` (``y`` grows with ``iy``: plot with ``origin="lower"``); heading bin
``k`` is centred on ``θ_k = -π + 2πk / n_headings``. A pose off the grid looks up its nearest
entry (the cell holding it, the nearest heading bin); the quantisation is absorbed by widening the
distance σ with ``σ_table² = 2·cell_m²/12 + ((r_base + L)·Δθ)²/12`` (a uniform quantisation
error in x, y and heading, the contact moving at most 1 m per m and ``r_base + L`` m per rad)
unless :attr:`ObservationModel.table_sigma_m` is given.

>>> import numpy as np
>>> from feeler.world.arena import make_arena
>>> arena = make_arena(rng=np.random.default_rng(0))
>>> tables = LikelihoodTables.from_arena(arena, cell_m=0.1, n_headings=8)
>>> tables.shape, tables.texture.shape, tables.distance_m.shape
((8, 25, 25), (8, 25, 25, 2), (8, 25, 25, 4))
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass

import numpy as np

from feeler._validation import check_int, check_real
from feeler.body import CRUNCHBOT_LAYOUT, TactileObservation, WhiskerLayout
from feeler.errors import ParameterError
from feeler.localization import _kernels
from feeler.localization.likelihood import ObservationModel
from feeler.world.world import World

__all__ = ["EncodedObservation", "LikelihoodTables"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class EncodedObservation:
    """An observation turned into the arrays the compiled loops read (see ``_kernels``).

    ``lut`` is the texture term per whisker and texture (:func:`texture_log_lut`),
    ``code_lut`` the same summed per packed code.
    """

    lut: np.ndarray
    code_lut: np.ndarray
    wpar: np.ndarray
    gpar: np.ndarray
    sigma_m: float


@dataclass(frozen=True, eq=False)
class LikelihoodTables:
    """Dense expected-observation tables over cells and heading bins (see the module text).

    Build with :meth:`from_arena` or :meth:`from_world`; the constructor only stores arrays.

    Attributes
    ----------
    texture : ndarray of int8, shape (n_headings, n_y, n_x, n_floor)
    distance_m : ndarray of float32, shape (n_headings, n_y, n_x, n_object)
    free : ndarray of bool, shape (n_y, n_x)
    log_prior : ndarray of float, shape (n_y, n_x)
    origin_xy_m : tuple of float
        Lower-left corner ``(x0, y0)`` of the grid, m.
    cell_m : float
        Side of a cell, m.
    layout : WhiskerLayout
    textures : tuple of str
        Terrain names; ``texture`` holds indices into it.
    model : ObservationModel
    world : World or None
        The world the tables were built from (the EKF ray-casts in it).
    """

    texture: np.ndarray
    distance_m: np.ndarray
    free: np.ndarray
    log_prior: np.ndarray
    origin_xy_m: tuple[float, float]
    cell_m: float
    layout: WhiskerLayout
    textures: tuple[str, ...]
    model: ObservationModel
    world: World | None = None

    def __post_init__(self) -> None:
        n_tex = len(self.textures)
        t = np.where(self.texture < 0, n_tex, self.texture).astype(np.int64)
        base = (n_tex + 1) ** np.arange(t.shape[-1])
        if (n_tex + 1) ** t.shape[-1] > 2**31:
            raise ParameterError(
                f"layout: {t.shape[-1]} floor whiskers over {n_tex} textures are too many to pack"
            )
        code = (t * base).sum(axis=-1).astype(np.int32)
        n_obj = self.distance_m.shape[-1]
        if n_obj > 32:
            raise ParameterError(f"layout: at most 32 object whiskers, got {n_obj}")
        bits = (1 << np.arange(n_obj)).astype(np.uint32)
        contact = (np.isfinite(self.distance_m) * bits).sum(axis=-1)
        contact = contact.astype(np.uint8 if n_obj <= 8 else np.uint32)
        digits = (np.arange((n_tex + 1) ** t.shape[-1])[:, None] // base) % (n_tex + 1)
        for name, a in (("code", code), ("contact", contact), ("code_digits", digits)):
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_arena(
        cls,
        arena,
        layout: WhiskerLayout = CRUNCHBOT_LAYOUT,
        *,
        cell_m: float = 0.02,
        n_headings: int = 64,
        model: ObservationModel | None = None,
    ) -> LikelihoodTables:
        """Tables for a :class:`~feeler.world.arena.Arena` (its ``world``); see :meth:`from_world`."""
        world = getattr(arena, "world", None)
        if not isinstance(world, World):
            raise ParameterError(f"arena must be an Arena, got {type(arena).__name__}")
        return cls.from_world(world, layout, cell_m=cell_m, n_headings=n_headings, model=model)

    @classmethod
    def from_world(
        cls,
        world: World,
        layout: WhiskerLayout = CRUNCHBOT_LAYOUT,
        *,
        cell_m: float = 0.02,
        n_headings: int = 64,
        model: ObservationModel | None = None,
    ) -> LikelihoodTables:
        """Precompute the tables over the world's terrain map.

        Parameters
        ----------
        world : World
            Terrain, walls and obstacles; the grid covers the terrain map.
        layout : WhiskerLayout
            Where the whiskers sit (default :data:`~feeler.body.CRUNCHBOT_LAYOUT`).
        cell_m : float
            Side of a grid cell, m (> 0).
        n_headings : int
            Number of heading bins (>= 4).
        model : ObservationModel, optional
            The likelihood's parameters (default :class:`ObservationModel()`).

        Raises
        ------
        ParameterError
            For bad parameters, or when the body fits nowhere (no free cell).
        """
        if not isinstance(world, World):
            raise ParameterError(f"world must be a World, got {type(world).__name__}")
        if not isinstance(layout, WhiskerLayout):
            raise ParameterError(f"layout must be a WhiskerLayout, got {type(layout).__name__}")
        cell_m = check_real("cell_m", cell_m, low=0, low_open=True)
        n_headings = check_int("n_headings", n_headings, low=4)
        model = ObservationModel() if model is None else model
        if not isinstance(model, ObservationModel):
            raise ParameterError(f"model must be an ObservationModel, got {type(model).__name__}")
        xmin, xmax, ymin, ymax = world.terrain.extent
        n_x = int(math.floor((xmax - xmin) / cell_m + 1e-9))
        n_y = int(math.floor((ymax - ymin) / cell_m + 1e-9))
        if n_x < 1 or n_y < 1:
            raise ParameterError(
                f"cell_m must be at most the map's size ({xmax - xmin:g} × {ymax - ymin:g} m), "
                f"got {cell_m}"
            )
        xs = xmin + (np.arange(n_x) + 0.5) * cell_m
        ys = ymin + (np.arange(n_y) + 0.5) * cell_m
        cx, cy = np.meshgrid(xs, ys)  # (n_y, n_x)
        centres = np.column_stack([cx.ravel(), cy.ravel()])
        r = layout.body_radius_m
        clearance = np.asarray(world.distance_to_solid(centres))
        on_map = (
            (centres[:, 0] - r >= xmin - 1e-9) & (centres[:, 0] + r <= xmax + 1e-9)
            & (centres[:, 1] - r >= ymin - 1e-9) & (centres[:, 1] + r <= ymax + 1e-9)
        )
        free = (clearance >= r) & ~np.asarray(world.point_in_obstacle(centres)) & on_map
        if not free.any():
            raise ParameterError(
                f"world: no free cell — a body of radius {r:g} m fits nowhere on the "
                f"{xmax - xmin:g} × {ymax - ymin:g} m map (cell_m={cell_m:g})"
            )
        headings = -np.pi + 2.0 * np.pi * np.arange(n_headings) / n_headings
        poses = np.empty((n_headings, n_y * n_x, 3))
        poses[..., 0] = centres[:, 0]
        poses[..., 1] = centres[:, 1]
        poses[..., 2] = headings[:, None]
        tips = layout.floor_points(poses.reshape(-1, 3)).reshape(-1, 2)
        texture = np.asarray(world.terrain_at(tips)).astype(np.int8)
        texture = texture.reshape(n_headings, n_y, n_x, layout.n_floor)
        distance = np.full((n_headings, n_y * n_x, layout.n_object), np.nan, dtype=np.float32)
        reach = float(np.hypot(*layout.object_base_xy_m.T).max(initial=0.0)) + (
            layout.whisker_length_m
        )
        inside = ~np.asarray(world.point_in_obstacle(centres)) & (clearance > 0)
        near = np.flatnonzero(inside & (clearance <= reach + 1e-9))
        if layout.n_object and near.size:
            sub = poses[:, near].reshape(-1, 3)
            origins, _ = layout.object_rays(sub)
            angles = sub[:, 2, None] + layout.object_angle_rad
            d = world.ray_cast(
                origins.reshape(-1, 2), angles.ravel(), max_range_m=layout.whisker_length_m
            )
            d = np.where(np.isfinite(d), d, np.nan).astype(np.float32)
            distance[:, near] = d.reshape(n_headings, near.size, layout.n_object)
        logger.debug("likelihood tables %d × %d × %d, %d free cells, %d rays", n_headings, n_y,
                     n_x, int(free.sum()), near.size * n_headings * layout.n_object)
        for a in (texture, distance):
            a.setflags(write=False)
        free2 = free.reshape(n_y, n_x)
        free2.setflags(write=False)
        valid = (
            (centres[:, 0] >= xmin) & (centres[:, 0] <= xmax) & (centres[:, 1] >= ymin)
            & (centres[:, 1] <= ymax) & (clearance > 0) & ~np.asarray(
                world.point_in_obstacle(centres))
        )
        log_prior = np.where(free, 0.0, np.where(valid, math.log(model.overlap_prob), -np.inf))
        log_prior = log_prior.reshape(n_y, n_x)
        log_prior.setflags(write=False)
        return cls(
            texture=texture,
            distance_m=distance.reshape(n_headings, n_y, n_x, layout.n_object),
            free=free2,
            log_prior=log_prior,
            origin_xy_m=(float(xmin), float(ymin)),
            cell_m=float(cell_m),
            layout=layout,
            textures=tuple(world.terrain.legend),
            model=model,
            world=world,
        )

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_headings, n_y, n_x)``."""
        return self.texture.shape[:3]  # type: ignore[return-value]

    @property
    def n_headings(self) -> int:
        return self.texture.shape[0]

    @property
    def heading_bin_rad(self) -> float:
        return 2.0 * math.pi / self.n_headings

    @property
    def headings_rad(self) -> np.ndarray:
        """Centres of the heading bins, shape (n_headings,), rad."""
        return -np.pi + self.heading_bin_rad * np.arange(self.n_headings)

    @property
    def xs_m(self) -> np.ndarray:
        """Cell centres along x, shape (n_x,), m."""
        return self.origin_xy_m[0] + (np.arange(self.shape[2]) + 0.5) * self.cell_m

    @property
    def ys_m(self) -> np.ndarray:
        """Cell centres along y, shape (n_y,), m."""
        return self.origin_xy_m[1] + (np.arange(self.shape[1]) + 0.5) * self.cell_m

    @property
    def table_sigma_m(self) -> float:
        """Standard deviation added to the distance σ for the quantisation, m."""
        if self.model.table_sigma_m is not None:
            return float(self.model.table_sigma_m)
        lay = self.layout
        r_base = float(np.hypot(*lay.object_base_xy_m.T).max(initial=0.0))
        rot = (r_base + lay.whisker_length_m) * self.heading_bin_rad
        return math.sqrt((2.0 * self.cell_m**2 + rot**2) / 12.0)

    def index(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Nearest table entry of each pose: ``(k, iy, ix, inside)``, each shape (n,).

        ``inside`` is False off the grid (``iy``, ``ix`` are then clipped).
        """
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        fx = np.floor((p[:, 0] - self.origin_xy_m[0]) / self.cell_m)
        fy = np.floor((p[:, 1] - self.origin_xy_m[1]) / self.cell_m)
        n_k, n_y, n_x = self.shape
        inside = (fx >= 0) & (fx < n_x) & (fy >= 0) & (fy < n_y)
        ix = np.clip(fx, 0, n_x - 1).astype(np.int64)
        iy = np.clip(fy, 0, n_y - 1).astype(np.int64)
        k = np.floor((p[:, 2] + np.pi) / self.heading_bin_rad + 0.5).astype(np.int64) % n_k
        return k, iy, ix, inside

    def is_free(self, poses: np.ndarray) -> np.ndarray:
        """Whether each pose (n, 3) lies in a free cell, shape (n,)."""
        _, iy, ix, inside = self.index(poses)
        return inside & self.free[iy, ix]

    def expected(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest-entry expected textures ``(n, n_floor)`` and distances ``(n, n_object)``."""
        k, iy, ix, _ = self.index(poses)
        return self.texture[k, iy, ix], self.distance_m[k, iy, ix].astype(float)

    def sample_free(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` poses uniform over free space (free cell, position within it, heading), (n, 3)."""
        n = check_int("n", n, low=0)
        cells = np.flatnonzero(self.free.ravel())
        pick = cells[rng.integers(0, cells.size, n)]
        iy, ix = np.divmod(pick, self.shape[2])
        u = rng.random((n, 3))
        out = np.empty((n, 3))
        out[:, 0] = self.origin_xy_m[0] + (ix + u[:, 0]) * self.cell_m
        out[:, 1] = self.origin_xy_m[1] + (iy + u[:, 1]) * self.cell_m
        out[:, 2] = -np.pi + 2.0 * np.pi * u[:, 2]
        return out

    # ------------------------------------------------------------------ likelihood
    @functools.cached_property
    def _encoding(self) -> tuple[np.ndarray, float, np.ndarray]:
        """What :meth:`encode` needs of the model: ``consts`` (see
        :func:`~feeler.localization._kernels.encode_observation`), :attr:`table_sigma_m` and
        the confusion matrix ((0, 0) for none)."""
        m, length = self.model, self.layout.whisker_length_m
        consts = np.array([math.log(m.p_miss), math.log(m.p_false / length),
                           math.log1p(-m.p_false), math.log1p(-m.p_miss), 1.0 - m.p_outlier,
                           m.p_outlier / length])
        conf = np.empty((0, 0)) if m.confusion is None else np.ascontiguousarray(
            m.confusion, dtype=float)
        return consts, self.table_sigma_m, conf

    def encode(self, observation: TactileObservation) -> EncodedObservation:
        """Check an observation against the tables and encode it for the compiled loops."""
        if not isinstance(observation, TactileObservation):
            raise ParameterError(
                f"observation must be a TactileObservation, got {type(observation).__name__}"
            )
        lay, m = self.layout, self.model
        ll = observation.texture_loglik
        if ll.shape[0] != lay.n_floor or observation.distance_m.shape[0] != lay.n_object:
            raise ParameterError(
                f"observation has {ll.shape[0]} floor and {observation.distance_m.shape[0]} "
                f"object whiskers; the layout has {lay.n_floor} and {lay.n_object}"
            )
        if observation.textures != self.textures:
            missing = [t for t in self.textures if t not in observation.textures]
            if missing or len(observation.textures) != len(self.textures):
                raise ParameterError(
                    f"observation textures {observation.textures} do not match the map's "
                    f"{self.textures}"
                )
            ll = ll[:, [observation.textures.index(t) for t in self.textures]]
        consts, table_sigma, confusion = self._encoding
        sigma = math.sqrt(observation.distance_sigma_m**2 + table_sigma**2)
        n_tex = ll.shape[1]
        lut = np.empty((lay.n_floor, n_tex + 1))
        code_lut = np.empty(self.code_digits.shape[0])
        wpar = np.empty((lay.n_object, 4))
        gpar = np.empty(5)
        if _kernels.encode_observation(ll, observation.distance_m, confusion, m.min_prob,
                                       self.code_digits, consts, sigma, lut, code_lut, wpar,
                                       gpar) < 0:
            raise ParameterError(  # the message of texture_log_lut, the specification
                f"confusion is {confusion.shape[0]}×{confusion.shape[0]} but the observation "
                f"has {n_tex} textures"
            )
        return EncodedObservation(lut, code_lut, wpar, gpar, sigma)

    def log_likelihood_bound(self, observation: TactileObservation | EncodedObservation) -> float:
        """An upper bound of :meth:`log_likelihood` over all poses for this observation.

        Every texture at its best, every reported contact matched exactly, every other whisker
        at its best case; ``log_prior <= 0``.
        """
        enc = observation if isinstance(observation, EncodedObservation) else self.encode(
            observation
        )
        match = enc.gpar[0] + math.log(enc.gpar[1] + enc.gpar[2])
        per = np.maximum(np.where(enc.wpar[:, 0] > 0.5, match, enc.wpar[:, 2]), enc.wpar[:, 3])
        return float(enc.code_lut.max() + per.sum())

    def log_likelihood(self, observation: TactileObservation, poses: np.ndarray) -> np.ndarray:
        """Log-likelihood (plus ``log_prior``) of ``observation`` at each pose, shape (n,).

        Parameters
        ----------
        observation : TactileObservation
        poses : ndarray, shape (n, 3)
            Any poses (off-grid: the nearest entry is used).
        """
        enc = observation if isinstance(observation, EncodedObservation) else self.encode(
            observation
        )
        p = np.ascontiguousarray(poses, dtype=float).reshape(-1, 3)
        out = np.empty(p.shape[0])
        _kernels.loglik_poses(p, self.origin_xy_m[0], self.origin_xy_m[1], self.cell_m,
                              self.code, self.contact, self.distance_m, self.log_prior, enc.code_lut,
                              enc.wpar, enc.gpar, out)
        return out

    def log_likelihood_grid(
        self, observation: TactileObservation, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Log-likelihood (plus ``log_prior``) over the table, float32 (n_headings, n_y, n_x)."""
        enc = observation if isinstance(observation, EncodedObservation) else self.encode(
            observation
        )
        if out is None:
            out = np.empty(self.shape, dtype=np.float32)
        _kernels.loglik_table(self.code, self.contact, self.distance_m, self.log_prior,
                              enc.code_lut, enc.wpar, enc.gpar, out)
        return out
