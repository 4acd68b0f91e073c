"""Synthetic whisker deflection: floor brushing and object contacts (CrunchBot, TAROS 2011).

The sensor is CrunchBot's: two axes of base deflection (``wx`` along the drag or whisk,
``wy`` across), sampled at **2 kHz** with **16 bits**, in full-scale units ``[-1, 1)``.

*Floor brushing* (§2.4): the deflection is a sum of sliding drag, stick-slip (a slow build-up
and a sudden release), fibres catching and releasing the tip, the floor's roughness, all
scaled by a slowly varying contact pressure and filtered by the whisker's first bending mode
(ringing after every release); on a tiled floor the tip catches on the step between tiles and
deflects strongly for up to a second.

*Object contact* (§3.1): during a body whisk the robot turns at ``π/24`` rad/s toward the
object and back. A quasi-static tapered cantilever pushed at ``r`` from the follicle by a sweep
angle ``φ(t)`` past first contact has base moment ``M = r² φ / C(r)`` with the compliance
``C(r) = ∫_0^r (r - s)² / (E I(s)) ds`` and ``I(s) = π d(s)⁴ / 64``; the Hall sensor reads the
base rotation, proportional to ``M``. That is the ``cantilever`` whisker law (the default);
the ``elastica`` law (:mod:`feeler.synth.whisker_elastica`) gives the same base moment from a
large-deflection rod whose frictionless contact slides along it and can slip off the tip.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import ParameterError
from feeler.signals import Recording
from feeler.synth.datasets import run_seed
from feeler.synth.rod import as_generator, lognormal_process
from feeler.synth.sensor import lowpass, quantize, resonator
from feeler.synth.whisker_elastica import elastica_whisk_moment_nmm
from feeler.synth.whisker_presets import (
    CRUNCHBOT_TEXTURES,
    WHISKER_TEXTURES,
    WhiskerParameters,
    WhiskerTexture,
    draw_whisker,
)

__all__ = [
    "CHANNELS",
    "RATE_HZ",
    "WHISKER_LAWS",
    "WHISK_RATE_RADPS",
    "base_moment_nmm",
    "beam_compliance_mm_per_n",
    "synth_contact_set",
    "synth_whisker_texture_dataset",
    "whisker_brush_recording",
    "whisker_brush_signal",
    "whisker_contact",
]

CHANNELS = ("wx", "wy")
RATE_HZ = 2000.0
BITS = 16
#: Body-whisk rotation rate, rad/s (CrunchBot §3).
WHISK_RATE_RADPS = math.pi / 24
#: The paper's training distances: 10 mm apart over the 50 mm nearest the tip, mm.
TRAINING_DISTANCES_MM = (90.0, 100.0, 110.0, 120.0, 130.0, 140.0)
#: How an object contact's sweep becomes a base moment: the small-deflection tapered cantilever
#: (:func:`base_moment_nmm`) or the large-deflection elastica with a sliding contact
#: (:func:`feeler.synth.whisker_elastica.elastica_whisk_moment_nmm`).
WHISKER_LAWS = ("cantilever", "elastica")




# -- beam mechanics -------------------------------------------------------------------------


def beam_compliance_mm_per_n(r_mm, whisker: WhiskerParameters | None = None) -> np.ndarray:
    """Deflection per unit force at a point load ``r_mm`` from the follicle, mm/N.

    ``C(r) = ∫_0^r (r - s)² / (E I(s)) ds`` (Euler–Bernoulli, clamped at the follicle),
    ``I(s) = π d(s)⁴ / 64``, integrated with the trapezoid rule on 257 points.

    Parameters
    ----------
    r_mm : float or array-like, shape (n,)
        Contact distances, ``0 < r <= outside_mm``.
    whisker : WhiskerParameters, optional

    Returns
    -------
    ndarray, shape of ``r_mm``
    """
    w = whisker or WhiskerParameters()
    r = np.asarray(r_mm, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r <= 0) or np.any(r > w.outside_mm):
        raise ParameterError(
            f"r_mm must be in (0, {w.outside_mm}] mm (the whisker outside the follicle), "
            f"got {r_mm!r}"
        )
    s = r[..., None] * np.linspace(0.0, 1.0, 257)
    ei = w.youngs_modulus_gpa * 1e3 * math.pi * w.diameter_mm(s) ** 4 / 64.0  # N mm²
    return np.trapezoid((r[..., None] - s) ** 2 / ei, s, axis=-1)


def base_moment_nmm(r_mm, phi_rad, whisker: WhiskerParameters | None = None) -> np.ndarray:
    """Base moment of a whisker pushed at ``r_mm`` by a sweep ``phi_rad`` past contact, N·mm.

    ``M = F r`` with ``F = r φ / C(r)`` (the contact point is displaced by ``r φ``): about
    ``3 E I φ / r`` for a uniform beam, falling faster for the tapered whisker.
    """
    r = np.asarray(r_mm, dtype=float)
    return r * r * np.asarray(phi_rad, dtype=float) / beam_compliance_mm_per_n(r, whisker)


# -- object contact ---------------------------------------------------------------------------


def whisker_contact(
    r_mm: float,
    *,
    rng: np.random.Generator,
    whisker: WhiskerParameters | None = None,
    sweep_rad: float = 0.05,
    sweep_jitter: float = 0.05,
    position_jitter_mm: float = 1.0,
    duration_s: float = 1.2,
    onset_s: float = 0.1,
    rate_hz: float = RATE_HZ,
    bits: int | None = BITS,
    law: str = "cantilever",
) -> np.ndarray:
    """The deflection time course of one body-whisk contact, shape ``(2, n)``.

    The robot turns toward the object at :data:`WHISK_RATE_RADPS` until the whisker has swept
    ``sweep_rad`` (log-normally jittered by ``sweep_jitter``) past first contact at
    ``onset_s``, then turns back; the contact point lands ``N(r_mm, position_jitter_mm)``
    from the follicle. Quasi-static moment (:func:`base_moment_nmm`, or the elastica's, which
    drops to 0 for the rest of the whisk once the contact slips off the tip) over the
    whisker's first mode, rotated by its mounting angle into ``(wx, wy)``, plus sensor noise,
    then quantised.

    Parameters
    ----------
    r_mm : float
        Radial distance of the contact from the follicle, mm.
    rng : numpy.random.Generator
    whisker : WhiskerParameters, optional
        Default: the nominal whisker.
    law : {"cantilever", "elastica"}, default="cantilever"
        Whisker law (:data:`WHISKER_LAWS`); the random draws do not depend on it.

    Returns
    -------
    ndarray, shape (2, round(duration_s * rate_hz))
        ``wx, wy`` in full-scale units.
    """
    w = whisker or WhiskerParameters()
    check_choice("whisker_law", law, WHISKER_LAWS)
    rate = check_real("rate_hz", rate_hz, low=0, low_open=True)
    n = int(round(check_real("duration_s", duration_s, low=0, low_open=True) * rate))
    sweep = check_real("sweep_rad", sweep_rad, low=0, low_open=True)
    g_sweep, g_pos, g_angle, g_noise = rng.spawn(4)
    r = float(np.clip(r_mm + position_jitter_mm * g_pos.standard_normal(), 1.0, w.outside_mm))
    beam_compliance_mm_per_n(r_mm, w)  # validates r_mm
    peak = sweep * math.exp(sweep_jitter * g_sweep.standard_normal())
    t = np.arange(n) / rate - check_real("onset_s", onset_s, low=0)
    t_turn = peak / WHISK_RATE_RADPS
    phi = np.where(t < t_turn, WHISK_RATE_RADPS * t, peak - WHISK_RATE_RADPS * (t - t_turn))
    phi = np.clip(phi, 0.0, None)
    if law == "cantilever":
        m = w.gain * base_moment_nmm(r, phi, w) / w.full_scale_nmm
    else:
        m = w.gain * elastica_whisk_moment_nmm(r, phi, w) / w.full_scale_nmm
    m = resonator(m, w.natural_hz, w.damping, rate)
    angle = w.mount_angle_rad + 0.03 * g_angle.standard_normal()
    out = np.stack([m * math.cos(angle), m * math.sin(angle)])
    out += w.noise_rms * g_noise.standard_normal(out.shape)
    return quantize(out, bits)


def synth_contact_set(
    *,
    rng: np.random.Generator,
    n_whiskers: int = 4,
    distances_mm: Sequence[float] = TRAINING_DISTANCES_MM,
    repeats: int = 5,
    whiskers: Sequence[WhiskerParameters] | None = None,
    **contact_kw,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contacts following CrunchBot's training protocol (§3.1).

    ``repeats`` contacts at each of ``distances_mm`` (default 90–140 mm, 10 mm apart: the
    50 mm nearest the tip) for each whisker.

    Parameters
    ----------
    rng : numpy.random.Generator
    n_whiskers : int, default=4
        Whiskers drawn with :func:`draw_whisker` when ``whiskers`` is not given.
    whiskers : sequence of WhiskerParameters, optional
        Use these whiskers (to draw held-out contacts of the same whiskers).
    **contact_kw
        Passed to :func:`whisker_contact` (``law``, ``sweep_rad`` ...).

    Returns
    -------
    X : ndarray, shape (n_contacts, 2, n_samples)
    r_mm : ndarray, shape (n_contacts,)
        True (nominal) distances.
    whisker_id : ndarray of int, shape (n_contacts,)
    """
    g_whiskers, g_contacts = rng.spawn(2)
    if whiskers is None:
        n_whiskers = check_int("n_whiskers", n_whiskers, low=1)
        whiskers = [draw_whisker(g) for g in g_whiskers.spawn(n_whiskers)]
    repeats = check_int("repeats", repeats, low=1)
    d = np.asarray(distances_mm, dtype=float).ravel()
    if d.size == 0:
        raise ParameterError("distances_mm must hold at least one distance, got none")
    r = np.tile(np.repeat(d, repeats), len(whiskers))
    wid = np.repeat(np.arange(len(whiskers)), d.size * repeats)
    gens = g_contacts.spawn(r.size)
    X = np.stack([
        whisker_contact(ri, rng=g, whisker=whiskers[k], **contact_kw)
        for ri, k, g in zip(r, wid, gens, strict=True)
    ])
    return X, r, wid


# -- floor brushing ---------------------------------------------------------------------------


def _stick_slip(n: int, tex: WhiskerTexture, speed: float, rate: float, rng) -> np.ndarray:
    """Sawtooth: linear build-up at ``slip_rate · speed`` to a random threshold, sudden release."""
    build = tex.slip_rate * speed / rate  # full scales per sample
    mean_len = tex.slip_threshold * tex.slip_release / build
    n_cycles = int(n / max(mean_len, 1.0) * 1.5) + 4
    amp = tex.slip_threshold * np.exp(tex.slip_sigma * rng.standard_normal(n_cycles))
    lens = np.maximum(np.round(amp * tex.slip_release / build), 1).astype(int)
    while lens.sum() < n:  # rare: draw more cycles
        lens = np.concatenate([lens, lens])
        amp = np.concatenate([amp, amp[::-1]])
    starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
    k = np.repeat(np.arange(lens.size), lens)[:n]
    pos = np.arange(n) - starts[k]
    low = amp[k] * (1.0 - tex.slip_release)
    return low + pos * build


def _fibres(n: int, tex: WhiskerTexture, speed: float, rate: float, rng) -> np.ndarray:
    """Fibre catches: a ramp over ``fibre_catch_m`` of travel, released at once; shape (2, n)."""
    g_n, g_t, g_a, g_s = rng.spawn(4)
    count = g_n.poisson(tex.fibre_rate_per_m * speed * n / rate)
    out = np.zeros((2, n))
    if count == 0:
        return out
    t = g_t.integers(0, n, count)
    a = tex.fibre_amp * np.exp(tex.fibre_sigma * g_a.standard_normal(count))
    side = g_s.choice([-1.0, 1.0], count)
    kernel_len = max(2, int(round(tex.fibre_catch_m / speed * rate)))
    kernel = np.linspace(1.0 / kernel_len, 1.0, kernel_len)
    for ax, weight in ((0, 1.0 - tex.lateral), (1, tex.lateral)):
        impulses = np.zeros(n)
        np.add.at(impulses, t, a * weight * (side if ax == 1 else 1.0))
        out[ax] = np.convolve(impulses, kernel)[:n]
    return out


def _borders(n: int, speed: float, rate: float, tile_m: float, first_m: float, rng):
    """Catches on tile steps: a strong deflection held for 0.2–1 s, then released."""
    out = np.zeros((2, n))
    times = []
    travel = speed * n / rate
    x = first_m
    while x < travel:
        i0 = int(round(x / speed * rate))
        hold = int(rng.uniform(0.2, 1.0) * rate)
        a = 0.5 * math.exp(0.3 * rng.standard_normal())
        rise = int(0.03 * rate)
        prof = np.concatenate([np.linspace(0, 1, rise), np.ones(hold)])[: n - i0]
        out[0, i0 : i0 + prof.size] += a * prof
        out[1, i0 : i0 + prof.size] += 0.3 * a * rng.choice([-1.0, 1.0]) * prof
        times.append(i0 / rate)
        x += tile_m
    return out, times


def whisker_brush_signal(
    texture: str | WhiskerTexture,
    n_samples: int,
    *,
    rng: np.random.Generator,
    speed_mps: float = 0.2,
    whisker: WhiskerParameters | None = None,
    rate_hz: float = RATE_HZ,
    pressure_sigma: float = 0.12,
    pressure_corr_s: float = 0.3,
    tile_m: float | None = None,
    first_border_m: float = 0.25,
) -> tuple[np.ndarray, list[float]]:
    """Unquantised brushing deflection ``(2, n_samples)`` and the tile-border times (s).

    ``wx = p(t) (drag + stick-slip + fibres_x + roughness_x) + borders``, ``wy`` likewise with
    the lateral shares; ``p(t)`` is a log-normal contact-pressure process (``pressure_sigma``,
    correlation ``pressure_corr_s``); the sum goes through the whisker's first mode. Drag grows
    with ``(speed / 0.2)^0.3``; stick-slip cycles and fibre catches come ``∝ speed``; the
    roughness bandwidth is ``speed / roughness_corr_m``.
    """
    tex = WHISKER_TEXTURES.get(texture) if isinstance(texture, str) else texture
    w = whisker or WhiskerParameters()
    v = check_real("speed_mps", speed_mps, low=0, low_open=True)
    rate = check_real("rate_hz", rate_hz, low=0, low_open=True)
    n = int(n_samples)
    if n < 1:
        raise ParameterError(f"n_samples must be >= 1, got {n_samples!r}")
    g_ss, g_fib, g_rough, g_p, g_b, g_noise = rng.spawn(6)
    wx = tex.drag * (v / 0.2) ** 0.3 + _stick_slip(n, tex, v, rate, g_ss)
    fib = _fibres(n, tex, v, rate, g_fib)
    rough = g_rough.standard_normal((2, n))
    cut = min(v / tex.roughness_corr_m, 0.45 * rate)
    rough = np.stack([lowpass(rough[i], cut, rate) for i in range(2)])
    rough *= tex.roughness_rms / np.maximum(rough.std(axis=1, keepdims=True), 1e-12)
    rough *= np.array([[math.sqrt(1 - tex.lateral)], [math.sqrt(tex.lateral)]])
    p = lognormal_process(n, rate_hz=rate, sigma=pressure_sigma, corr_s=pressure_corr_s, rng=g_p)
    x = p * (np.stack([wx, np.zeros(n)]) + fib + rough)
    times: list[float] = []
    if tile_m is not None:
        tile = check_real("tile_m", tile_m, low=0, low_open=True)
        border, times = _borders(n, v, rate, tile, first_border_m, g_b)
        x += border
    x = w.gain * np.stack([resonator(x[i], w.natural_hz, w.damping, rate) for i in range(2)])
    x += w.noise_rms * g_noise.standard_normal(x.shape)
    return x, times


def whisker_brush_recording(
    texture: str | WhiskerTexture,
    duration_s: float,
    *,
    rng: np.random.Generator | np.random.SeedSequence | int,
    speed_mps: float = 0.2,
    run_id: str | None = None,
    bits: int | None = BITS,
    **signal_kw,
) -> Recording:
    """A floor whisker brushing one texture: a 2 kHz, 16-bit, two-axis Recording.

    Parameters
    ----------
    texture : str or WhiskerTexture
        ``vinyl``, ``smooth_carpet``, ``rough_carpet`` (:data:`WHISKER_TEXTURES`) or your own;
        its name is the label.
    duration_s : float
    rng : Generator, SeedSequence or int
    speed_mps : float, default=0.2
    **signal_kw
        Passed to :func:`whisker_brush_signal` (``whisker``, ``tile_m`` ...).

    Returns
    -------
    Recording
        Channels ``("wx", "wy")``, 2000 Hz, label the texture; ``metadata["border_times_s"]``.
    """
    tex = WHISKER_TEXTURES.get(texture) if isinstance(texture, str) else texture
    rate = float(signal_kw.pop("rate_hz", RATE_HZ))
    n = int(round(check_real("duration_s", duration_s, low=0, low_open=True) * rate))
    x, times = whisker_brush_signal(
        tex, n, rng=as_generator(rng), speed_mps=speed_mps, rate_hz=rate, **signal_kw
    )
    return Recording(
        quantize(x, bits), rate, channels=CHANNELS, label=tex.name,
        run_id=run_id or f"{tex.name}/run",
        metadata={"sensor": "whisker", "speed_mps": float(speed_mps), "bits": bits,
                  "border_times_s": times},
    )


def synth_whisker_texture_dataset(
    *,
    textures: Sequence[str] = CRUNCHBOT_TEXTURES,
    seconds_per_class: float = 30.0,
    runs_per_class: int = 3,
    seed: int = 0,
    speed_mps: float = 0.2,
    whisker: WhiskerParameters | None = None,
) -> list[Recording]:
    """``runs_per_class`` recordings of every texture, one texture at a time (as trained in §2.4).

    Run ``k`` of texture ``T`` is seeded by :func:`feeler.synth.run_seed` ``(seed, T, k)``.
    """
    secs = check_real("seconds_per_class", seconds_per_class, low=0, low_open=True)
    check_int("runs_per_class", runs_per_class, low=1)
    return [
        whisker_brush_recording(
            name, secs / runs_per_class, rng=run_seed(seed, name, k), speed_mps=speed_mps,
            run_id=f"{name}/run{k:02d}", whisker=whisker,
        )
        for name in textures
        for k in range(runs_per_class)
    ]
