"""Synthetic rod-sensor recordings and datasets like those of Giguère & Dudek (ICRA 2009).

Every run has its own seed, derived from the dataset seed, the surface name and the run
number (``SeedSequence(seed, spawn_key=(crc32(surface), run))``), so a run's samples do not
change when other surfaces or runs are added.
"""

from __future__ import annotations

import itertools
import json
import logging
import os
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from feeler._validation import check_int, check_real
from feeler.errors import ParameterError
from feeler.signals import LabelSegment, Recording, write_wav
from feeler.synth.presets import GIGUERE2009_SURFACES, SurfacePreset, get_preset
from feeler.synth.rod import RodParameters, as_generator, rig_rod, simulate_rod, stretch_bounds

__all__ = [
    "run_seed",
    "synth_rod_dataset",
    "synth_rod_out_and_back",
    "synth_rod_recording",
    "synth_rod_sequence",
    "write_rod_dataset",
]

logger = logging.getLogger(__name__)

CHANNELS = ("accel",)


def _seed_info(rng: Any) -> dict[str, Any]:
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool):
        return {"seed": int(rng)}
    ss = rng if isinstance(rng, np.random.SeedSequence) else getattr(
        getattr(rng, "bit_generator", None), "seed_seq", None)
    if isinstance(ss, np.random.SeedSequence):
        entropy = ss.entropy
        return {
            "seed": int(entropy) if isinstance(entropy, int) else None,
            "spawn_key": [int(k) for k in ss.spawn_key],
        }
    return {"seed": None}


def synth_rod_recording(
    surface: str | SurfacePreset,
    duration_s: float,
    *,
    rng: np.random.Generator | np.random.SeedSequence | int,
    run_id: str | None = None,
    difficulty: float = 1.0,
    rate_hz: float = 4000.0,
    speed_mps: float = 0.7,
    bits: int | None = 8,
    rod: RodParameters | None = None,
    rod_model: str = "physical",
) -> Recording:
    """One synthetic run of the rod sensor over one surface.

    Parameters
    ----------
    surface : str or SurfacePreset
        Surface name (see :data:`ROD_PRESETS`) or its parameters; its name is the label.
    duration_s : float
        Length, s.
    rng : numpy.random.Generator, SeedSequence or int
        Randomness; an int or SeedSequence seeds a new Generator.
    run_id : str, optional
        Default ``"<surface>/run"``.
    difficulty, rate_hz, speed_mps, bits, rod, rod_model
        As for :func:`feeler.synth.rod_signal`.

    Returns
    -------
    Recording
        One channel ``"accel"`` of full-scale fractions, labelled ``surface``; ``metadata``
        holds the parameters the run used (``preset``, ``rod``, ``speed_mps``, ...) and the
        seed.
    """
    preset = get_preset(surface, rod_model)
    duration_s = check_real("duration_s", duration_s, low=0, low_open=True)
    rate_hz = check_real("rate_hz", rate_hz, low=0, low_open=True)
    speed_mps = check_real("speed_mps", speed_mps, low=0, low_open=True)
    difficulty = check_real("difficulty", difficulty, low=0)
    n = int(round(duration_s * rate_hz))
    if n < 1:
        raise ParameterError(f"duration_s={duration_s} is shorter than one sample at {rate_hz} Hz")
    x, info = simulate_rod(
        [(preset, n)], rate_hz=rate_hz, speed_mps=speed_mps, rng=as_generator(rng),
        difficulty=difficulty, bits=bits, rod=rod or rig_rod("hand", rod_model), rod_model=rod_model,
    )
    rid = run_id or f"{preset.name}/run"
    meta = {
        "generator": "feeler.synth",
        "rod_model": rod_model,
        "surface": preset.name,
        "difficulty": difficulty,
        "bits": bits,
        "preset": info["presets"][0],
        "rod": info["rod"],
        "speed_mps": info["speed_mps"],
        "offset_mps2": info["offset_mps2"],
        **_seed_info(rng),
    }
    return Recording(
        samples=x[np.newaxis, :], rate_hz=rate_hz, channels=CHANNELS, label=preset.name,
        run_id=rid, source=f"synth:{rid}", metadata=meta,
    )


def run_seed(seed: int, surface: str, run: int) -> np.random.SeedSequence:
    """The seed of one run of a synthetic dataset: stable per (seed, surface, run)."""
    return np.random.SeedSequence(int(seed), spawn_key=(zlib.crc32(surface.encode()), int(run)))


def _check_dataset_args(
    seconds_per_class: Any, runs_per_class: Any, surfaces: Sequence[str], seed: Any,
    rod_model: str = "physical",
) -> tuple[float, int, tuple[str, ...]]:
    secs = check_real("seconds_per_class", seconds_per_class, low=0, low_open=True)
    check_int("runs_per_class", runs_per_class, low=1)
    check_int("seed", seed, low=0)
    if isinstance(surfaces, str):
        surfaces = (surfaces,)
    names = tuple(surfaces)
    if not names:
        raise ParameterError("surfaces must name at least one surface, got none")
    for name in names:
        get_preset(name, rod_model)  # raises, listing the valid names
    if len(set(names)) != len(names):
        raise ParameterError(f"surfaces must not repeat, got {list(names)}")
    return secs, int(runs_per_class), names


def synth_rod_dataset(
    *,
    seconds_per_class: float = 60.0,
    runs_per_class: int = 4,
    surfaces: Sequence[str] = GIGUERE2009_SURFACES,
    seed: int = 0,
    difficulty: float = 1.0,
    rate_hz: float = 4000.0,
    speed_mps: float = 0.7,
    bits: int | None = 8,
    rod: RodParameters | None = None,
    rod_model: str = "physical",
) -> list[Recording]:
    """A labelled rod-sensor dataset: ``runs_per_class`` runs of every surface.

    Each run lasts ``seconds_per_class / runs_per_class`` and draws its own parameters (see
    ``difficulty``); run ids are ``"<surface>/runNN"``. ``rod`` and ``rod_model`` are those of
    :func:`feeler.synth.rod_signal`.

    Returns
    -------
    list of Recording
        Surfaces in the order given, runs in order.

    Raises
    ------
    ParameterError
        For non-positive seconds, ``runs_per_class < 1``, a negative seed or an unknown surface.
    """
    secs, runs, names = _check_dataset_args(seconds_per_class, runs_per_class, surfaces, seed,
                                            rod_model)
    recs = []
    for name in names:
        for run in range(runs):
            rec = synth_rod_recording(
                name, secs / runs, rng=run_seed(seed, name, run), run_id=f"{name}/run{run:02d}",
                difficulty=difficulty, rate_hz=rate_hz, speed_mps=speed_mps, bits=bits, rod=rod,
                rod_model=rod_model,
            )
            recs.append(rec)
        logger.debug("synthesised %d runs of %s", runs, name)
    return recs


def write_rod_dataset(
    out_dir: str | os.PathLike,
    *,
    seconds_per_class: float = 60.0,
    runs_per_class: int = 4,
    seed: int = 0,
    difficulty: float = 1.0,
    surfaces: Sequence[str] = GIGUERE2009_SURFACES,
    rod_model: str = "physical",
    speeds_mps: Sequence[float] | None = None,
) -> Path:
    """Write a synthetic dataset as ``<out_dir>/<surface>/runNN.wav`` (unsigned 8-bit WAV).

    The samples are 8-bit levels already, so the files hold them exactly. A ``manifest.json``
    beside the class folders records the arguments and each run's parameters.

    With ``speeds_mps``, every surface is dragged at every speed and each pair is a class of
    its own, ``<surface>@<speed>mps`` (``carpet@0.30mps``): the ten surfaces at two speeds
    make a 20-class set in which a class's neighbours are the same floor at another speed
    (its spectrum moved, not changed) — a stress test for a classifier's many-class fit.
    Without it every run is dragged at 0.7 m/s.

    Returns
    -------
    Path
        ``out_dir``.
    """
    _check_dataset_args(seconds_per_class, runs_per_class, surfaces, seed, rod_model)
    if speeds_mps is not None:
        speeds = [check_real("speeds_mps", v, low=0, low_open=True) for v in speeds_mps]
        if not speeds or len(set(speeds)) != len(speeds):
            raise ParameterError(f"speeds_mps must be distinct speeds, got {list(speeds_mps)}")
    out = Path(out_dir)
    recs = []
    for speed in [0.7] if speeds_mps is None else speeds:
        for rec in synth_rod_dataset(
            seconds_per_class=seconds_per_class, runs_per_class=runs_per_class,
            surfaces=surfaces, seed=seed, difficulty=difficulty, rod_model=rod_model,
            speed_mps=speed,
        ):
            if speeds_mps is not None:
                surface, run = rec.run_id.split("/")
                name = f"{surface}@{speed:.2f}mps"
                rec = rec.replace(label=name, segments=(), run_id=f"{name}/{run}")
            recs.append(rec)
    manifest: dict[str, Any] = {
        "generator": "feeler.synth.write_rod_dataset",
        "seconds_per_class": float(seconds_per_class),
        "runs_per_class": int(runs_per_class),
        "seed": int(seed),
        "difficulty": float(difficulty),
        "rod_model": rod_model,
        "speeds_mps": None if speeds_mps is None else [float(v) for v in speeds],
        "rate_hz": recs[0].rate_hz,
        "runs": {},
    }
    for rec in recs:
        path = out / f"{rec.run_id}.wav"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_wav(path, rec, dtype="uint8")
        manifest["runs"][rec.run_id] = dict(rec.metadata)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1, default=float))
    logger.info("wrote %d synthetic runs to %s", len(recs), out)
    return out


def synth_rod_sequence(
    surfaces_and_durations: Sequence[tuple[str | SurfacePreset, float]],
    *,
    rng: np.random.Generator | np.random.SeedSequence | int,
    run_id: str = "sequence",
    difficulty: float = 1.0,
    rate_hz: float = 4000.0,
    speed_mps: float = 0.7,
    bits: int | None = 8,
    rod: RodParameters | None = None,
    rod_model: str = "physical",
) -> Recording:
    """One continuous drive that crosses from one surface to the next.

    The rod, its speed process and its sensor are shared by the whole drive; each stretch has
    its own surface profile and parameters. Useful to test transition detection.

    Parameters
    ----------
    surfaces_and_durations : sequence of (surface, duration_s)
        Surfaces in driving order and the time spent on each.
    rng, run_id, difficulty, rate_hz, speed_mps, bits, rod, rod_model
        As for :func:`synth_rod_recording`.

    Returns
    -------
    Recording
        One ``"accel"`` channel with one :class:`~feeler.signals.LabelSegment` per stretch.

    Examples
    --------
    >>> rec = synth_rod_sequence([("grass", 0.5), ("paving", 0.25)], rng=0)
    >>> [(s.label, s.end_s) for s in rec.segments]
    [('grass', 0.5), ('paving', 0.75)]
    """
    return _drive(surfaces_and_durations, None, rng=rng, run_id=run_id, difficulty=difficulty,
                  rate_hz=rate_hz, speed_mps=speed_mps, bits=bits, rod=rod, rod_model=rod_model)


def _drive(items, back_s: float | None, *, rng, run_id, difficulty, rate_hz, speed_mps, bits,
           rod, rod_model) -> Recording:
    """:func:`synth_rod_sequence` (``back_s`` None) or :func:`synth_rod_out_and_back`."""
    segments, labels, bounds = _sequence_segments(items, rate_hz, rod_model)
    n_back = 0
    if back_s is not None:
        back_s = check_real("back_s", back_s, low=0, low_open=True)
        n_back = int(round(back_s * rate_hz))
        if n_back < 1:
            raise ParameterError(
                f"back_s={back_s:g} s is shorter than one sample at {rate_hz:g} Hz")
    speed_mps = check_real("speed_mps", speed_mps, low=0, low_open=True)
    difficulty = check_real("difficulty", difficulty, low=0)
    x, info = simulate_rod(
        segments, rate_hz=rate_hz, speed_mps=speed_mps, rng=as_generator(rng),
        difficulty=difficulty, bits=bits, rod=rod or rig_rod("hand", rod_model),
        rod_model=rod_model, back=n_back,
    )
    segs = [LabelSegment(a / rate_hz, b / rate_hz, lab)
            for a, b, lab in zip(bounds[:-1], bounds[1:], labels, strict=True)]
    extra: dict[str, Any] = {}
    if n_back:  # the way back: a segment per surface under the tip
        seg, turn = np.asarray(info.pop("back_segments")), bounds[-1]
        segs += [LabelSegment(float(turn + a) / rate_hz, float(turn + b) / rate_hz,
                              labels[int(seg[a])])
                 for a, b in itertools.pairwise(stretch_bounds(seg))]
        extra["turn_s"] = turn / rate_hz
    meta = {
        "generator": "feeler.synth", "rod_model": rod_model, "difficulty": difficulty,
        "bits": bits, "presets": info["presets"], "rod": info["rod"], "speed_mps": info["speed_mps"],
        "offset_mps2": info["offset_mps2"], **extra, **_seed_info(rng),
    }
    return Recording(
        samples=x[np.newaxis, :], rate_hz=rate_hz, channels=CHANNELS, segments=tuple(segs),
        run_id=run_id, source=f"synth:{run_id}", metadata=meta,
    )

def _sequence_segments(items: Sequence[tuple[str | SurfacePreset, float]], rate_hz: float,
                       rod_model: str):
    """Checked ``(preset, n_samples)`` segments, their labels and sample bounds."""
    items = list(items)
    if not items:
        raise ParameterError("surfaces_and_durations must hold at least one (surface, seconds)")
    rate_hz = check_real("rate_hz", rate_hz, low=0, low_open=True)
    segments, labels, bounds = [], [], [0]
    for i, item in enumerate(items):
        try:
            surface, seconds = item
        except (TypeError, ValueError):
            raise ParameterError(
                f"item {i} must be a (surface, duration_s) pair, got {item!r}"
            ) from None
        preset = get_preset(surface, rod_model)
        seconds = check_real(f"duration_s of item {i}", seconds, low=0, low_open=True)
        bounds.append(int(round(bounds[-1] + seconds * rate_hz)))
        count = bounds[-1] - bounds[-2]
        if count < 1:
            raise ParameterError(f"item {i} ({preset.name}) is shorter than one sample")
        segments.append((preset, count))
        labels.append(preset.name)
    return segments, labels, bounds


def synth_rod_out_and_back(
    outbound: Sequence[tuple[str | SurfacePreset, float]],
    back_s: float,
    *,
    rng: np.random.Generator | np.random.SeedSequence | int,
    run_id: str = "out-and-back",
    difficulty: float = 1.0,
    rate_hz: float = 4000.0,
    speed_mps: float = 0.7,
    bits: int | None = 8,
    rod: RodParameters | None = None,
    rod_model: str = "physical",
) -> Recording:
    """A drive over surfaces, a turn on the spot, and ``back_s`` seconds back along the same line.

    The outbound stretches are those of :func:`synth_rod_sequence`; on the way back the tip
    retraces the ground it crossed, in reverse (:func:`feeler.synth.rod.simulate_rod`,
    ``back``), so it meets the same patches, joints and grains it was trained on, and crosses the
    surface boundaries where they really are: the return's label segments come from where the
    tip is, not from the clock. Past the outbound start it runs onto more of the first surface.

    Parameters
    ----------
    outbound : sequence of (surface, duration_s)
        Surfaces in driving order and the time spent on each before the turn.
    back_s : float
        Seconds driven back after the turn (> 0).
    rng, run_id, difficulty, rate_hz, speed_mps, bits, rod, rod_model
        As for :func:`synth_rod_recording`.

    Returns
    -------
    Recording
        One ``"accel"`` channel; one :class:`~feeler.signals.LabelSegment` per outbound stretch,
        then one per surface met on the way back. ``metadata["turn_s"]`` is the time of the turn.

    Examples
    --------
    >>> rec = synth_rod_out_and_back([("grass", 0.5), ("paving", 0.5)], 0.75, rng=0)
    >>> [s.label for s in rec.segments]
    ['grass', 'paving', 'paving', 'grass']
    """
    return _drive(outbound, back_s, rng=rng, run_id=run_id, difficulty=difficulty,
                  rate_hz=rate_hz, speed_mps=speed_mps, bits=bits, rod=rod, rod_model=rod_model)
