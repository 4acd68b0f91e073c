"""Surface height profiles along the rod's path.

A profile is a 1-D array of heights in metres, sampled every ``spacing_m`` metres of distance
travelled. It is the sum of independent parts, each drawn from its own random generator:

* random roughness with a von Kármán-like power spectrum (:func:`roughness_profile`),
* tiles or bricks with a groove between them and a height offset each (:func:`tile_profile`),
* stones of random size, of which the surface is the upper envelope (:func:`stone_profile`),
* a quasi-periodic, narrow-band texture such as carpet loops or wood grain
  (:func:`texture_profile`).

The rod tip does not see features smaller than its own radius: :func:`tip_envelope` gives the
height of a ball of that radius resting on the profile. Reference: Giguère & Dudek,
"Surface identification using simple contact dynamics for mobile robots", ICRA 2009.
"""

from __future__ import annotations

import numpy as np
from scipy import fft as sfft
from scipy import ndimage, signal

from feeler._validation import check_real
from feeler.errors import ParameterError
from feeler.synth.presets import SurfacePreset, get_preset

#: Relative spread of the grain lengths (aggregate is irregular).
_GRAIN_JITTER = 0.6

__all__ = [
    "patch_envelope",
    "roughness_bands",
    "roughness_profile",
    "stone_profile",
    "surface_profile",
    "texture_profile",
    "tile_profile",
    "tip_envelope",
]


def roughness_profile(
    n: int,
    *,
    spacing_m: float,
    rms_m: float,
    corr_m: float,
    hurst: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Random roughness: white noise shaped to a von Kármán power spectrum.

    The one-sided spectrum is

    .. math:: S(k) \\propto \\left(1 + (k \\, \\ell)^2\\right)^{-(H + 1/2)},

    with ``k`` the spatial frequency in cycles per metre, ``ℓ = corr_m`` and ``H = hurst``:
    flat for wavelengths longer than ``ℓ``, a self-affine power law ``k^-(1+2H)`` below. The
    white noise is filtered in the frequency domain and the result scaled to an RMS of
    exactly ``rms_m`` (zero mean).

    Parameters
    ----------
    n : int
        Number of samples.
    spacing_m : float
        Distance between samples, m.
    rms_m, corr_m : float
        RMS height and correlation length, m.
    hurst : float
        Hurst exponent.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray, shape (n,)
        Heights in m.

    Examples
    --------
    >>> h = roughness_profile(1000, spacing_m=1e-4, rms_m=1e-5, corr_m=1e-3, hurst=0.7,
    ...                       rng=np.random.default_rng(0))
    >>> round(float(np.sqrt(np.mean(h**2))) * 1e5, 9)
    1.0
    """
    coarse, fine = roughness_bands(
        n, spacing_m=spacing_m, rms_m=rms_m, corr_m=corr_m, hurst=hurst, split_m=0.0, rng=rng
    )
    return coarse + fine


def roughness_bands(
    n: int,
    *,
    spacing_m: float,
    rms_m: float,
    corr_m: float,
    hurst: float,
    split_m: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`roughness_profile` split into wavelengths above and below ``split_m``.

    Returns
    -------
    coarse, fine : ndarray, shape (n,)
        Their sum is the roughness profile (RMS ``rms_m``); ``fine`` holds the wavelengths
        shorter than ``split_m``; with ``split_m <= 0`` it is all zeros.
    """
    if n < 2:
        raise ParameterError(f"n must be >= 2, got {n}")
    m = sfft.next_fast_len(n, real=True)
    k = np.fft.rfftfreq(m, d=spacing_m)
    shape = (1.0 + (k * corr_m) ** 2) ** (-(hurst + 0.5) / 2.0)
    shape[0] = 0.0
    spec = sfft.rfft(rng.standard_normal(m)) * shape
    h = sfft.irfft(spec, n=m)[:n]
    mean = h.mean()
    rms = np.sqrt(np.mean((h - mean) ** 2))
    scale = rms_m / rms if rms > 0 else 1.0
    if split_m <= 0:
        return (h - mean) * scale, np.zeros(n)
    fine_spec = np.where(k > 1.0 / split_m, spec, 0.0)
    fine = sfft.irfft(fine_spec, n=m)[:n]
    fine -= fine.mean()
    coarse = h - mean - fine
    return coarse * scale, fine * scale


def tile_profile(
    n: int,
    *,
    spacing_m: float,
    tile_m: float,
    width_m: float,
    depth_m: float,
    jitter: float,
    step_rms_m: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Tiles or bricks of random length and height with a rectangular groove between them.

    Tile lengths are ``tile_m * (1 + jitter * U(-1, 1))``; the first joint falls at a uniform
    random offset. Each tile sits at a height ``N(0, step_rms_m²)``; a joint is a groove of
    width ``width_m`` whose bottom lies ``depth_m`` below the lower of its two tiles.

    Returns
    -------
    ndarray, shape (n,)
        Heights in m.
    """
    if not 0 <= jitter < 1:
        raise ParameterError(f"jitter must be in [0, 1), got {jitter}")
    length = n * spacing_m
    n_tiles = int(np.ceil(length / (tile_m * (1.0 - jitter)))) + 2
    lengths = tile_m * (1.0 + jitter * rng.uniform(-1.0, 1.0, n_tiles))
    joints = -rng.uniform(0.0, tile_m) + np.concatenate(([0.0], np.cumsum(lengths)))
    levels = rng.standard_normal(len(joints) + 1) * step_rms_m  # tile i ends at joints[i]
    x = np.arange(n) * spacing_m
    idx = np.searchsorted(joints, x)  # joints[idx - 1] < x <= joints[idx]
    h = levels[idx]
    if width_m > 0 and depth_m > 0:
        right_nearer = joints[idx] - x < x - joints[idx - 1]
        j = np.where(right_nearer, idx, idx - 1)  # nearest joint, between tiles j and j + 1
        bottom = np.minimum(levels[j], levels[j + 1]) - depth_m
        h = np.where(np.abs(x - joints[j]) < width_m / 2.0, bottom, h)
    return h


def stone_profile(
    n: int,
    *,
    spacing_m: float,
    density_per_m: float,
    size_m: float,
    size_sigma: float,
    height_ratio: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Stones on flat ground: the upper envelope of elliptical caps.

    Stone centres are a Poisson process of rate ``density_per_m``; diameters ``D`` are
    log-normal with median ``size_m`` and spread ``size_sigma``; each stone stands
    ``height_ratio * D * U(0.5, 1)`` above the ground (it is partly buried) with the cap
    ``z(x) = h_s sqrt(1 - (2 (x - c) / D)^2)``. The surface is ``max(0, max_s z_s(x))``.

    Returns
    -------
    ndarray, shape (n,)
        Heights in m (>= 0).
    """
    h = np.zeros(n)
    length = n * spacing_m
    count = int(rng.poisson(density_per_m * length))
    if count == 0 or height_ratio == 0:
        return h
    centre = rng.uniform(0.0, length, count)
    diam = size_m * np.exp(size_sigma * rng.standard_normal(count))
    top = height_ratio * diam * rng.uniform(0.5, 1.0, count)
    half = np.maximum(1, np.round(diam / 2.0 / spacing_m).astype(int))
    first = np.round(centre / spacing_m).astype(int) - half
    span = 2 * half + 1
    owner = np.repeat(np.arange(count), span)
    offset = np.arange(int(span.sum())) - np.repeat(np.cumsum(span) - span, span)
    idx = first[owner] + offset
    u = (offset - half[owner]) / (half[owner] + 0.5)
    z = top[owner] * np.sqrt(np.clip(1.0 - u**2, 0.0, None))
    keep = (idx >= 0) & (idx < n)
    np.maximum.at(h, idx[keep], z[keep])
    return h


def texture_profile(
    n: int,
    *,
    spacing_m: float,
    pitch_m: float,
    amp_m: float,
    jitter: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """A quasi-periodic texture (carpet loops, wood grain): narrow-band Gaussian noise.

    ``t(x) = amp_m √2 Re[z(x) exp(2πi x / pitch_m)]`` where the complex envelope ``z`` is a
    stationary complex AR(1) process with ``E|z|² = 1`` and correlation length
    ``L = 2 pitch_m / jitter²`` (the same Lorentzian line as a phase diffusing by ``jitter²``
    rad² per pitch). The spectrum is a line at ``1 / pitch_m`` cycles per metre (``speed /
    pitch`` Hz in time) of relative half-width ``jitter² / (4π)``; the RMS height is ``amp_m``.

    Returns
    -------
    ndarray, shape (n,)
        Heights in m.
    """
    corr = 2.0 * pitch_m / max(jitter, 1e-6) ** 2
    a = np.exp(-spacing_m / corr)
    w = (rng.standard_normal(n + 1) + 1j * rng.standard_normal(n + 1)) / np.sqrt(2.0)
    z, _ = signal.lfilter([np.sqrt(1.0 - a * a)], [1.0, -a], w[1:], zi=[a * w[0]])
    phase = 2.0 * np.pi * np.arange(n) * spacing_m / pitch_m + rng.uniform(0.0, 2.0 * np.pi)
    return amp_m * np.sqrt(2.0) * np.real(z * np.exp(1j * phase))


def patch_envelope(
    n: int, *, spacing_m: float, sigma: float, corr_m: float, rng: np.random.Generator
) -> np.ndarray:
    """A log-normal amplitude envelope: surfaces are not the same everywhere.

    ``m(x) = exp(sigma u(x) - sigma²/2)`` with ``u`` a stationary unit-variance AR(1) process
    of correlation length ``corr_m``, so ``E[m] = 1``. Worn patches, denser gravel, a rougher
    board: this makes short windows of one surface differ more than long ones.

    Returns
    -------
    ndarray, shape (n,)
        Positive factors.
    """
    if sigma <= 0:
        return np.ones(n)
    a = np.exp(-spacing_m / corr_m)
    w = rng.standard_normal(n + 1)
    u, _ = signal.lfilter([np.sqrt(1.0 - a * a)], [1.0, -a], w[1:], zi=[a * w[0]])
    return np.exp(sigma * u - 0.5 * sigma**2)


def surface_profile(
    preset: str | SurfacePreset,
    length_m: float,
    *,
    spacing_m: float = 1e-4,
    rng: np.random.Generator,
    model: str = "physical",
) -> np.ndarray:
    """The height profile of a surface along a straight path.

    ``h(x) = max(tiles(x), m₃(x) stones(x)) + m₁(x) coarse(x) + m₂(x) fine(x)
    + m₃(x) (texture(x) + grain(x))``
    where ``coarse + fine`` is the roughness split at ``fine_wavelength_m``
    (:func:`roughness_bands`) and ``m₁, m₂, m₃`` are independent patch envelopes
    (:func:`patch_envelope`), so both the level and the spectral balance of a surface wander
    along the path; ``grain`` is a :func:`tile_profile` of grains of about ``grain_size_m``
    (length jitter 0.6) at RMS relief ``grain_step_m`` without grooves. Each part is drawn
    from its own child of ``rng`` (spawned in the order roughness, tiles, stones, texture,
    envelopes, and then grain if the surface has one).

    Parameters
    ----------
    preset : str or SurfacePreset
        A registered surface name or its parameters.
    length_m : float
        Path length, m (> 0).
    spacing_m : float
        Distance between samples, m (> 0). It should be well below the rod tip radius.
    rng : numpy.random.Generator
    model : {"calibrated", "physical"}
        Whose registry a surface name is looked up in (:data:`~feeler.synth.presets.ROD_MODELS`).

    Returns
    -------
    ndarray, shape (ceil(length_m / spacing_m) + 1,)
        Heights in m; sample ``i`` lies at ``i * spacing_m``.

    Examples
    --------
    >>> h = surface_profile("paving", 1.0, spacing_m=1e-3, rng=np.random.default_rng(0))
    >>> h.shape
    (1001,)
    """
    p = get_preset(preset, model)
    length_m = check_real("length_m", length_m, low=0, low_open=True)
    spacing_m = check_real("spacing_m", spacing_m, low=0, low_open=True)
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    n = int(np.ceil(length_m / spacing_m - 1e-9)) + 1
    r_rough, r_tile, r_stone, r_tex, r_patch = rng.spawn(5)
    env_coarse, env_fine, env_feature = (
        patch_envelope(n, spacing_m=spacing_m, sigma=p.patchiness, corr_m=p.patch_length_m,
                       rng=r)
        for r in r_patch.spawn(3)
    )
    coarse, fine = roughness_bands(
        n, spacing_m=spacing_m, rms_m=p.roughness_rms_m, corr_m=p.roughness_corr_m,
        hurst=p.hurst, split_m=p.fine_wavelength_m, rng=r_rough,
    )
    h = env_coarse * coarse + env_fine * fine
    base = np.zeros(n)
    if p.step_rms_m > 0 or (p.crack_depth_m > 0 and p.crack_width_m > 0):
        base = tile_profile(
            n, spacing_m=spacing_m, tile_m=p.crack_spacing_m, width_m=p.crack_width_m,
            depth_m=p.crack_depth_m, jitter=p.crack_jitter, step_rms_m=p.step_rms_m,
            rng=r_tile,
        )
    if p.stone_density_per_m > 0 and p.stone_height_ratio > 0:
        base = np.maximum(base, env_feature * stone_profile(
            n, spacing_m=spacing_m, density_per_m=p.stone_density_per_m,
            size_m=p.stone_size_m, size_sigma=p.stone_size_sigma,
            height_ratio=p.stone_height_ratio, rng=r_stone,
        ))
    h += base
    if p.texture_amp_m > 0:
        h += env_feature * texture_profile(
            n, spacing_m=spacing_m, pitch_m=p.texture_pitch_m, amp_m=p.texture_amp_m,
            jitter=p.texture_jitter, rng=r_tex,
        )
    if p.grain_step_m > 0:  # its generator is spawned only here: surfaces without grain
        (r_grain,) = rng.spawn(1)  # draw what they drew before grain existed
        h += env_feature * tile_profile(
            n, spacing_m=spacing_m, tile_m=p.grain_size_m, width_m=0.0, depth_m=0.0,
            jitter=_GRAIN_JITTER, step_rms_m=p.grain_step_m, rng=r_grain,
        )
    return h


def tip_envelope(h: np.ndarray, *, spacing_m: float, tip_radius_m: float) -> np.ndarray:
    """Height of the lowest point of a ball of radius ``tip_radius_m`` resting on ``h``.

    A morphological dilation with a spherical cap:
    ``e(x) = max_{|u| <= r} [h(x + u) + sqrt(r² - u²) - r]``. Grooves narrower than the tip are
    only partly entered: a groove of width ``w < 2r`` lets the tip down by
    ``r - sqrt(r² - w²/4)``.

    Parameters
    ----------
    h : ndarray, shape (n,)
        Heights, m.
    spacing_m, tip_radius_m : float
        Sample spacing and tip radius, m.

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> h = np.zeros(101); h[45:56] = -1.0  # a deep groove 1.1 mm wide, 0.1 mm spacing
    >>> e = tip_envelope(h, spacing_m=1e-4, tip_radius_m=2e-3)
    >>> bool(-1e-4 < e[50] < -5e-5)  # resting on the edges: r - sqrt(r² - (0.6 mm)²) = 92 µm
    True
    """
    half = int(np.floor(tip_radius_m / spacing_m))
    if half < 1:
        return np.asarray(h, dtype=float).copy()
    u = np.arange(-half, half + 1) * spacing_m
    cap = np.sqrt(np.clip(tip_radius_m**2 - u**2, 0.0, None)) - tip_radius_m
    return ndimage.grey_dilation(np.asarray(h, dtype=float), structure=cap, mode="nearest")
