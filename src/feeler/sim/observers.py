"""What CrunchBot reports at each inference step: from whisker contacts to a TactileObservation.

Two observation chains over the same :class:`~feeler.sim.whiskerbot.WhiskerBot` state:

* :class:`FullObserver` — **the chain the robot runs.** Each floor whisker's deflection over
  the last ``window_s`` is synthesised by :mod:`feeler.synth.whisker` for the texture actually
  under its tip in each physics sub-step (a continuing brushing stream per texture, plus the
  strong deflection of a catch on a tile step), quantised to 16 bits and passed to that
  whisker's trained stationary naive Bayes classifier, whose log-likelihoods are the texture
  row. Each object whisker in contact gets the deflection time course of a body-whisk contact
  at the ray-cast distance (:func:`feeler.synth.whisker.whisker_contact`), and its trained
  radial-distance regressor turns the peak deflection into the distance.
* :class:`FastObserver` — **ground truth + calibrated noise**, for large sweeps. A floor
  whisker's row is drawn at random from a bank of log-likelihood vectors the same classifier
  gave on held-out windows of the true texture (a bank of windows caught on a tile step while
  a catch lasts), so the confusion *and* the size of the log-likelihoods are the classifier's;
  a distance is the true one plus Gaussian noise of the regressor's measured error.

The trained estimators are passed in (any object with ``predict_log_likelihood`` and
``classes_``, or ``predict`` for distances); training and calibration live in
:mod:`feeler.experiments.tactile_chain`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from feeler.body import TactileObservation
from feeler.errors import ParameterError
from feeler.sim.whiskerbot import FloorTrace, WhiskerBot
from feeler.synth.sensor import quantize
from feeler.synth.whisker import RATE_HZ, whisker_brush_signal, whisker_contact
from feeler.synth.whisker_presets import WhiskerParameters

__all__ = ["ChainCalibration", "FastObserver", "FullObserver", "Observer"]

_STREAM_S = 2.0
_MIN_SPEED_MPS = 0.01


class _TextureModel(Protocol):
    classes_: np.ndarray

    def predict_log_likelihood(self, X: np.ndarray) -> np.ndarray: ...


class _DistanceModel(Protocol):
    def predict(self, X: np.ndarray) -> np.ndarray: ...


class Observer(Protocol):
    """Turns the robot's state after a step into the observation of that step."""

    textures: tuple[str, ...]

    def observe(self, bot: WhiskerBot, trace: FloorTrace, *, classify: bool,
                time_s: float) -> TactileObservation: ...


@dataclass(frozen=True, eq=False)
class ChainCalibration:
    """What the fast chain needs to imitate the full one, measured on held-out data.

    Attributes
    ----------
    textures : tuple of str
        Column order of the texture rows (the arena's legend).
    banks : tuple of mapping
        Per floor whisker: ``banks[k][(texture, caught)]`` is an array ``(n, n_textures)`` of
        the classifier's log-likelihood rows on held-out windows of ``texture``, free
        (``caught=False``) or during a catch on a tile step.
    distance_sd_m : ndarray, shape (n_object,)
        RMS error of each object whisker's distance regressor on held-out contacts, m.
    distance_sigma_m : float
        The combined RMS error, reported to the filters as the radial noise.
    """

    textures: tuple[str, ...]
    banks: tuple[Mapping[tuple[str, bool], np.ndarray], ...]
    distance_sd_m: np.ndarray
    distance_sigma_m: float


class FullObserver:
    """The robot's own chain: synthesised whisker signals → trained estimators.

    Parameters
    ----------
    texture_models : sequence of fitted classifiers, one per floor whisker
        Each with ``predict_log_likelihood(windows (n, 2, n_samples))`` and ``classes_``.
    distance_models : sequence of fitted regressors, one per object whisker
        Each with ``predict(contacts (n, 2, n_samples))`` in mm.
    floor_whiskers, object_whiskers : sequence of WhiskerParameters
        The physical whiskers (the ones the models were trained on).
    textures : sequence of str
        Column order of the texture rows.
    distance_sigma_m : float
        Radial noise reported with every observation.
    rng : numpy.random.Generator
    window_s : float, default=0.1
        Classification window (the paper: the latest 100 ms, 200 samples).
    """

    def __init__(self, texture_models: Sequence[_TextureModel],
                 distance_models: Sequence[_DistanceModel], *,
                 floor_whiskers: Sequence[WhiskerParameters],
                 object_whiskers: Sequence[WhiskerParameters], textures: Sequence[str],
                 distance_sigma_m: float, rng: np.random.Generator,
                 window_s: float = 0.1) -> None:
        if len(texture_models) != len(floor_whiskers):
            raise ParameterError(f"texture_models ({len(texture_models)}) and floor_whiskers "
                                 f"({len(floor_whiskers)}) must be one per floor whisker")
        if len(distance_models) != len(object_whiskers):
            raise ParameterError(f"distance_models ({len(distance_models)}) and "
                                 f"object_whiskers ({len(object_whiskers)}) must match")
        self.textures = tuple(textures)
        self.texture_models = list(texture_models)
        self.distance_models = list(distance_models)
        self.floor_whiskers = list(floor_whiskers)
        self.object_whiskers = list(object_whiskers)
        self.distance_sigma_m = float(distance_sigma_m)
        self.n_window = int(round(window_s * RATE_HZ))
        self._rng = rng
        self._cols = [np.array([list(m.classes_).index(t) for t in self.textures])
                      for m in self.texture_models]
        self._streams: list[dict[str, list]] = [{} for _ in floor_whiskers]

    def _read(self, k: int, texture: str, speed: float, n: int) -> np.ndarray:
        """``n`` samples of whisker ``k`` brushing ``texture``: a stream kept per texture, drawn
        anew at another speed (10 % bins) or when used up."""
        speed = max(speed, _MIN_SPEED_MPS)
        key = round(float(np.log(speed) / np.log(1.1)))
        st = self._streams[k].get(texture)
        if st is None or st[0] != key or st[2] + n > st[1].shape[1]:
            m = max(int(_STREAM_S * RATE_HZ), n)
            x, _ = whisker_brush_signal(texture, m, rng=self._rng, speed_mps=1.1 ** key,
                                        whisker=self.floor_whiskers[k])
            st = [key, x, 0]
            self._streams[k][texture] = st
        out = st[1][:, st[2]: st[2] + n]
        st[2] += n
        return out

    def floor_windows(self, trace: FloorTrace) -> np.ndarray:
        """The floor whiskers' last window, shape ``(n_floor, 2, n_window)``, full scales."""
        n_f, n_sub = trace.texture.shape
        edges = np.linspace(0, self.n_window, n_sub + 1).round().astype(int)
        out = np.empty((n_f, 2, self.n_window))
        legend = self.textures
        for k in range(n_f):
            for j in range(n_sub):
                n = edges[j + 1] - edges[j]
                tid = trace.texture[k, j]
                tex = legend[tid] if tid >= 0 else legend[0]
                seg = self._read(k, tex, trace.speed_mps[k, j], n)
                gain = self.floor_whiskers[k].gain
                out[k, :, edges[j]: edges[j + 1]] = seg + gain * trace.catch[k, j][:, None]
        return quantize(out, 16)

    def observe(self, bot: WhiskerBot, trace: FloorTrace, *, classify: bool,
                time_s: float) -> TactileObservation:
        """The observation after a step; texture rows NaN unless ``classify``."""
        windows = self.floor_windows(trace)  # the streams advance whether classified or not
        ll = np.full((bot.layout.n_floor, len(self.textures)), np.nan)
        if classify:
            for k, m in enumerate(self.texture_models):
                ll[k] = m.predict_log_likelihood(windows[k: k + 1])[0][self._cols[k]]
        d = bot.object_distances()
        est = np.full(d.shape, np.nan)
        for i in np.flatnonzero(np.isfinite(d)):
            r_mm = float(np.clip(1000.0 * d[i], 1.0, self.object_whiskers[i].outside_mm))
            x = whisker_contact(r_mm, rng=self._rng, whisker=self.object_whiskers[i])
            est[i] = max(float(self.distance_models[i].predict(x[None])[0]) / 1000.0, 0.0)
        return TactileObservation(ll, est, self.textures, distance_sigma_m=self.distance_sigma_m,
                                  time_s=time_s)


class FastObserver:
    """Ground truth + calibrated noise (see the module text).

    Parameters
    ----------
    calibration : ChainCalibration
    rng : numpy.random.Generator
    """

    def __init__(self, calibration: ChainCalibration, *, rng: np.random.Generator) -> None:
        self.calibration = calibration
        self.textures = calibration.textures
        self._rng = rng

    def observe(self, bot: WhiskerBot, trace: FloorTrace, *, classify: bool,
                time_s: float) -> TactileObservation:
        cal, g = self.calibration, self._rng
        n_f = bot.layout.n_floor
        ll = np.full((n_f, len(self.textures)), np.nan)
        if classify:
            for k in range(n_f):
                tid = trace.texture[k, -1]
                tex = self.textures[tid] if tid >= 0 else self.textures[0]
                bank = cal.banks[k][(tex, bool(np.any(trace.catch[k, -1] != 0)))]
                ll[k] = bank[g.integers(len(bank))]
        d = bot.object_distances()
        hit = np.isfinite(d)
        est = np.full(d.shape, np.nan)
        est[hit] = np.maximum(d[hit] + cal.distance_sd_m[hit] * g.standard_normal(hit.sum()), 0)
        return TactileObservation(ll, est, self.textures, distance_sigma_m=cal.distance_sigma_m,
                                  time_s=time_s)
