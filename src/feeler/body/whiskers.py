"""The whiskered robot's body plan and what it feels: shared by simulation, localisation, runtime.

CrunchBot (TAROS 2011) carries six whiskers on an iRobot Create base: two **floor whiskers**
brushing the ground (texture) and four **object whiskers** at the front (radial contact
distance). The paper gives the whisker length (160 mm, 140 mm free) but not the layout; feeler's
default, :data:`CRUNCHBOT_LAYOUT`, puts the floor whiskers' tips at the outer sides of the
0.17 m-radius base, slightly ahead of the axle, and the object whiskers on the front rim at
±20° and ±55°, each pointing radially outward.

Body frame: ``x`` forward, ``y`` to the left, angles counter-clockwise from ``x``, metres and
radians. Poses are 1-D ``[x_m, y_m, theta_rad]``.

>>> CRUNCHBOT_LAYOUT.n_floor, CRUNCHBOT_LAYOUT.n_object
(2, 4)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from feeler._validation import check_real
from feeler.errors import ParameterError

__all__ = ["CRUNCHBOT_LAYOUT", "TactileObservation", "WhiskerLayout"]


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class WhiskerLayout:
    """Where the whiskers sit on the body.

    Attributes
    ----------
    floor_xy_m : array, shape (n_floor, 2)
        Ground contact point of each floor whisker's tip, body frame.
    object_base_xy_m : array, shape (n_object, 2)
        Base (follicle) of each object whisker, body frame.
    object_angle_rad : array, shape (n_object,)
        Direction each object whisker points, body frame.
    whisker_length_m : float
        Free length of an object whisker (the paper: 0.14 m); contacts farther are not felt.
    body_radius_m : float
        Radius of the round base (iRobot Create: 0.17 m); every base point must lie within
        ``body_radius_m + whisker_length_m`` of the centre.
    """

    floor_xy_m: np.ndarray
    object_base_xy_m: np.ndarray
    object_angle_rad: np.ndarray
    whisker_length_m: float = 0.14
    body_radius_m: float = 0.17

    def __post_init__(self) -> None:
        check_real("whisker_length_m", self.whisker_length_m, low=0, low_open=True)
        check_real("body_radius_m", self.body_radius_m, low=0, low_open=True)
        floor = np.asarray(self.floor_xy_m, dtype=float)
        base = np.asarray(self.object_base_xy_m, dtype=float)
        ang = np.asarray(self.object_angle_rad, dtype=float)
        if floor.ndim != 2 or floor.shape[1] != 2:
            raise ParameterError(f"floor_xy_m must have shape (n_floor, 2), got {floor.shape}")
        if base.ndim != 2 or base.shape[1] != 2:
            raise ParameterError(
                f"object_base_xy_m must have shape (n_object, 2), got {base.shape}"
            )
        if ang.shape != (len(base),):
            raise ParameterError(
                f"object_angle_rad must have shape ({len(base)},), got {ang.shape}"
            )
        if not (np.isfinite(floor).all() and np.isfinite(base).all() and np.isfinite(ang).all()):
            raise ParameterError("whisker layout coordinates must be finite")
        reach = self.body_radius_m + self.whisker_length_m
        for name, pts in (("floor_xy_m", floor), ("object_base_xy_m", base)):
            r = np.hypot(pts[:, 0], pts[:, 1]) if len(pts) else np.zeros(0)
            if (r > reach + 1e-9).any():
                i = int(np.argmax(r))
                raise ParameterError(
                    f"{name}[{i}] is {r[i]:.3f} m from the body centre; a whisker must sit "
                    f"within body_radius_m + whisker_length_m = {reach:.3f} m"
                )
        if len(base):
            r = np.hypot(base[:, 0], base[:, 1])
            if (r > self.body_radius_m + 1e-9).any():
                i = int(np.argmax(r))
                raise ParameterError(
                    f"object_base_xy_m[{i}] is {r[i]:.3f} m from the centre, outside the body "
                    f"(body_radius_m = {self.body_radius_m:g})"
                )
        object.__setattr__(self, "floor_xy_m", _ro(floor))
        object.__setattr__(self, "object_base_xy_m", _ro(base))
        object.__setattr__(self, "object_angle_rad", _ro(ang))

    @property
    def n_floor(self) -> int:
        return len(self.floor_xy_m)

    @property
    def n_object(self) -> int:
        return len(self.object_base_xy_m)

    def floor_points(self, pose: np.ndarray) -> np.ndarray:
        """World positions of the floor-whisker tips, shape ``(..., n_floor, 2)``.

        ``pose`` has shape ``(3,)`` or ``(n, 3)``.
        """
        return _to_world(np.asarray(pose, dtype=float), self.floor_xy_m)

    def object_rays(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World origins ``(..., n_object, 2)`` and unit directions of the object whiskers."""
        p = np.asarray(pose, dtype=float)
        origins = _to_world(p, self.object_base_xy_m)
        ang = p[..., 2, None] + self.object_angle_rad
        return origins, np.stack([np.cos(ang), np.sin(ang)], axis=-1)


def _to_world(pose: np.ndarray, pts: np.ndarray) -> np.ndarray:
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    x = pose[..., 0, None] + c[..., None] * pts[:, 0] - s[..., None] * pts[:, 1]
    y = pose[..., 1, None] + s[..., None] * pts[:, 0] + c[..., None] * pts[:, 1]
    return np.stack([x, y], axis=-1)


def _crunchbot() -> WhiskerLayout:
    r = 0.17
    obj = np.deg2rad([55.0, 20.0, -20.0, -55.0])
    return WhiskerLayout(
        floor_xy_m=np.array([[0.05, 0.20], [0.05, -0.20]]),
        object_base_xy_m=np.stack([r * np.cos(obj), r * np.sin(obj)], axis=1),
        object_angle_rad=obj,
    )


#: The default body plan (see the module text): floor whiskers left then right, object
#: whiskers from left to right.
CRUNCHBOT_LAYOUT = _crunchbot()


@dataclass(frozen=True, eq=False)
class TactileObservation:
    """What the whiskers report at one inference step: s = (τ1, τ2, r1..r4) of the paper.

    Attributes
    ----------
    texture_loglik : array, shape (n_floor, n_textures)
        Log-likelihood of each texture class under each floor whisker, as the naive Bayes
        classifier outputs it (up to a constant per row); a row of NaN when texture
        classification is off (during a body whisk).
    distance_m : array, shape (n_object,)
        Estimated radial contact distance along each object whisker from its base, m;
        NaN where the whisker touches nothing.
    textures : tuple of str
        The texture class names, in the columns' order.
    distance_sigma_m : float
        Standard deviation of the distance estimator's error (its empirical noise), m.
    time_s : float
        Time the observation covers (its latest sample), s.
    """

    texture_loglik: np.ndarray
    distance_m: np.ndarray
    textures: tuple[str, ...]
    distance_sigma_m: float = 0.005
    time_s: float = 0.0
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        ll = np.asarray(self.texture_loglik, dtype=float)
        d = np.asarray(self.distance_m, dtype=float)
        if ll.ndim != 2 or ll.shape[1] != len(self.textures):
            raise ParameterError(
                f"texture_loglik must have shape (n_floor, {len(self.textures)}), got {ll.shape}"
            )
        if d.ndim != 1:
            raise ParameterError(f"distance_m must be 1-D, got shape {d.shape}")
        check_real("distance_sigma_m", self.distance_sigma_m, low=0, low_open=True)
        object.__setattr__(self, "texture_loglik", _ro(ll))
        object.__setattr__(self, "distance_m", _ro(d))
        object.__setattr__(self, "textures", tuple(self.textures))
