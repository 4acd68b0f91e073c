"""Tactile localisation of the whiskered robot (TAROS 2011): tables, motion model, filters.

Build the likelihood tables once per arena, then drive any filter from :data:`FILTERS`::

    tables = LikelihoodTables.from_arena(arena, CRUNCHBOT_LAYOUT, cell_m=0.02, n_headings=64)
    f = make_filter("particle", tables, MotionNoise(), n_particles=1000)
    f.reset(seed=0)                   # global start; reset(seed, pose=p, cov=P) for tracked
    f.predict(odometry_increment)     # [dx_m, dy_m, dtheta_rad] in the previous robot frame
    f.update(tactile_observation)
    mean, cov = f.estimate()

Modules: :mod:`.motion` (SE(2) odometry and its noise), :mod:`.likelihood` (the observation
model), :mod:`.tables` (dense expected-observation tables), :mod:`.base` (the interface and the
registry), and one module per filter — :mod:`.foveal` (the paper's), :mod:`.grid`,
:mod:`.particle`, :mod:`.multi`, :mod:`.ekf`, :mod:`.odometry`; :mod:`.slam` learns the
texture map while it localises (:class:`SlamFilter`, outside :data:`FILTERS`: it needs no map).
"""

from feeler.localization.base import DEFAULT_START_COV, FILTERS, LocalizationFilter, make_filter
from feeler.localization.ekf import EKFFilter, expected_distances
from feeler.localization.foveal import Fovea, FovealFilter, fit_mode, fovea_posterior
from feeler.localization.grid import GridFilter
from feeler.localization.likelihood import (
    ObservationModel,
    distance_log_terms,
    texture_log_lut,
    texture_log_terms,
)
from feeler.localization.motion import (
    MotionNoise,
    between,
    compose,
    compose_jacobians,
    propagate_gaussian,
    sample_increments,
)
from feeler.localization.multi import MultiFovealFilter
from feeler.localization.odometry import OdometryFilter
from feeler.localization.particle import ParticleFilter, effective_sample_size, systematic_resample
from feeler.localization.slam import SlamFilter, contact_world
from feeler.localization.tables import EncodedObservation, LikelihoodTables

__all__ = [
    "DEFAULT_START_COV",
    "FILTERS",
    "EKFFilter",
    "EncodedObservation",
    "Fovea",
    "FovealFilter",
    "GridFilter",
    "LikelihoodTables",
    "LocalizationFilter",
    "MotionNoise",
    "MultiFovealFilter",
    "ObservationModel",
    "OdometryFilter",
    "ParticleFilter",
    "SlamFilter",
    "between",
    "compose",
    "compose_jacobians",
    "contact_world",
    "distance_log_terms",
    "effective_sample_size",
    "expected_distances",
    "fit_mode",
    "fovea_posterior",
    "make_filter",
    "propagate_gaussian",
    "sample_increments",
    "systematic_resample",
    "texture_log_lut",
    "texture_log_terms",
]
