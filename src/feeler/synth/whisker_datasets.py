"""Whisker recordings and datasets as a robot makes them: drives over textures, contact sets.

:func:`texture_sequence_recording` drives one floor whisker over several textures in a row (the
CrunchBot paper's Fig. 4 trace); :func:`write_crunchbot2011_dataset` writes the synthetic
CrunchBot data — a texture dataset folder and a contact set — where ``--data`` finds it.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from feeler._files import atomic_write
from feeler._validation import check_choice, check_int
from feeler.errors import ParameterError
from feeler.signals import LabelSegment, Recording, write_npz
from feeler.synth.whisker import (
    RATE_HZ,
    WHISKER_LAWS,
    synth_contact_set,
    synth_whisker_texture_dataset,
    whisker_brush_recording,
)

__all__ = ["texture_sequence_recording", "write_crunchbot2011_dataset"]

logger = logging.getLogger(__name__)


def texture_sequence_recording(
    textures: Sequence[str],
    durations_s: Sequence[float],
    *,
    rng: np.random.Generator,
    whisker=None,
    tile_m: float | None = None,
    speed_mps: float = 0.2,
    run_id: str = "sequence",
) -> Recording:
    """One floor whisker driven over several textures in a row, with its label segments.

    The pieces are :func:`~feeler.synth.whisker_brush_recording` recordings joined end to end.
    With ``tile_m`` the piece starts on a tile border (the whisker catches on the step for up to
    a second) and meets another one every ``tile_m`` of travel.

    Parameters
    ----------
    textures : sequence of str
        Texture of each piece, e.g. ``("rough_carpet", "vinyl", "rough_carpet")``.
    durations_s : sequence of float
        Duration of each piece, s.
    rng : numpy.random.Generator
    whisker : WhiskerParameters, optional
    tile_m : float, optional
    speed_mps : float, default=0.2

    Returns
    -------
    Recording
        Channels ``("wx", "wy")`` at 2 kHz, one :class:`LabelSegment` per piece;
        ``metadata["border_times_s"]`` lists every tile border (s).
    """
    if len(textures) != len(durations_s) or not textures:
        raise ParameterError(
            f"textures and durations_s must be non-empty and of equal length, got "
            f"{len(textures)} and {len(durations_s)}"
        )
    pieces, segments, borders = [], [], []
    t0 = 0.0
    for i, (tex, g) in enumerate(zip(textures, rng.spawn(len(textures)), strict=True)):
        kw: dict[str, Any] = {}
        if tile_m is not None:
            kw = {"tile_m": tile_m, "first_border_m": tile_m if i == 0 else 0.0}
        rec = whisker_brush_recording(
            tex, durations_s[i], rng=g, whisker=whisker, speed_mps=speed_mps, **kw
        )
        pieces.append(rec.samples)
        segments.append(LabelSegment(t0, t0 + rec.duration_s, rec.label))
        borders += [t0 + b for b in rec.metadata["border_times_s"]]
        t0 += rec.duration_s
    return Recording(
        np.concatenate(pieces, axis=1), RATE_HZ, channels=("wx", "wy"), segments=segments,
        run_id=run_id,
        metadata={"sensor": "whisker", "speed_mps": speed_mps, "border_times_s": borders},
    )


def write_crunchbot2011_dataset(
    out_dir: str | Path,
    *,
    seconds_per_class: float = 60.0,
    runs_per_class: int = 4,
    seed: int = 0,
    n_whiskers: int = 4,
    whisker_law: str = "cantilever",
) -> Path:
    """Write the synthetic CrunchBot data: texture recordings and object contacts.

    The contacts follow ``whisker_law`` (:data:`~feeler.synth.whisker.WHISKER_LAWS`:
    ``cantilever`` or ``elastica``); the texture recordings do not depend on it.

    Layout::

        <out_dir>/textures/<texture>/runNN.npz   2 kHz, 16-bit levels, channels wx, wy (a
                                                 dataset folder:
                                                 ``load_dataset(<out_dir>/textures)``)
        <out_dir>/contacts.npz                   X (n, 2, n_samples) deflections (full scale),
                                                 r_mm (n,) true distances, whisker_id (n,),
                                                 rate_hz; the paper's training protocol
        <out_dir>/manifest.json

    Returns
    -------
    Path
        ``out_dir``.
    """
    check_choice("whisker_law", whisker_law, WHISKER_LAWS)
    check_int("n_whiskers", n_whiskers, low=1)
    out = Path(out_dir)
    recs = synth_whisker_texture_dataset(
        seconds_per_class=seconds_per_class, runs_per_class=runs_per_class, seed=seed
    )
    for rec in recs:
        path = out / "textures" / f"{rec.run_id}.npz"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_npz(path, rec)  # NPZ, not WAV: it keeps the channel names wx, wy
    X, r, wid = synth_contact_set(rng=np.random.default_rng(seed), n_whiskers=n_whiskers,
                                  law=whisker_law)
    np.savez_compressed(out / "contacts.npz", X=X, r_mm=r, whisker_id=wid,
                        rate_hz=np.float64(RATE_HZ))
    manifest = {
        "generator": "feeler.synth.write_crunchbot2011_dataset",
        "seconds_per_class": float(seconds_per_class), "runs_per_class": int(runs_per_class),
        "seed": int(seed), "n_whiskers": n_whiskers, "whisker_law": whisker_law,
        "rate_hz": RATE_HZ,
        "textures": sorted({rec.label for rec in recs}), "n_contacts": int(r.size),
    }
    with atomic_write(out / "manifest.json") as fh:
        fh.write(json.dumps(manifest, indent=1))
    logger.info("wrote %d texture runs and %d contacts to %s", len(recs), r.size, out)
    return out
