"""Surface presets for the rod sensor and the ``difficulty`` knob.

A :class:`SurfacePreset` holds the physical parameters of one terrain: the roughness spectrum of
its height profile, the cracks between its tiles or bricks, its stones, a periodic texture
(carpet loops, wood grain) and the compliance and hardness of the ground under the rod tip.
The ten surfaces of Giguère & Dudek (ICRA 2009) are registered in :data:`ROD_PRESETS`.

``difficulty`` (0 = separable, 1 = the paper's problem, larger = harder) does three things,
all in :func:`effective_preset`:

* it pulls each surface towards the surfaces the paper found it confused with (wood ↔ untiled
  linoleum, carpet ↔ dirt with small gravel, terrazzo ↔ the linoleums, ...) by
  ``weight * difficulty`` (capped at :data:`MAX_PULL`);
* it scales the surface's non-stationarity (``patchiness``), so short windows of one run
  differ more from each other (longer windows average this out);
* it draws run-to-run variation: every run (a separate recording session) gets its own
  log-normally perturbed parameters with spread ``sigma * difficulty``.

The rod's own variation (run-to-run and within a run, see :func:`feeler.synth.rod.simulate_rod`)
scales with it as well. At 0 every run of a surface has the same parameters and stationary
statistics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from feeler._registry import Registry
from feeler._validation import check_choice, check_real
from feeler.errors import ParameterError

__all__ = [
    "CONFUSIONS",
    "GIGUERE2009_SURFACES",
    "INDOOR",
    "MAX_PULL",
    "OUTDOOR",
    "ROD_MODELS",
    "ROD_PRESETS",
    "SurfacePreset",
    "blend_presets",
    "effective_preset",
    "get_preset",
    "perturb_preset",
    "preset_registry",
]

#: The rod models: ``calibrated`` — presets tuned towards the paper's Table I with the
#: ``difficulty`` pull between the surfaces it confused; ``physical`` — presets from physical
#: parameters only (:mod:`feeler.synth.physical`).
ROD_MODELS = ("calibrated", "physical")

#: Largest total weight given to a surface's confusion partners.
MAX_PULL = 0.45

# Parameters that must be > 0 (blended geometrically) and >= 0 (blended linearly).
_POSITIVE = (
    "roughness_rms_m", "roughness_corr_m", "crack_spacing_m", "stone_size_m",
    "texture_pitch_m", "compliance_hz", "contact_hz", "patch_length_m", "fine_wavelength_m",
    "grain_size_m",
)
_NON_NEGATIVE = (
    "crack_width_m", "crack_depth_m", "step_rms_m", "stone_density_per_m", "stone_size_sigma",
    "stone_height_ratio", "texture_amp_m", "texture_jitter", "patchiness", "grain_step_m",
)
_FRACTIONS = ("crack_jitter", "restitution")  # in [0, 1)


@dataclass(frozen=True)
class SurfacePreset:
    """Physical parameters of one terrain's surface, as seen by a rod tip.

    All lengths in metres, frequencies in Hz. A feature is absent when its amplitude is zero
    (``crack_depth_m = 0`` and ``step_rms_m = 0``: no tiles; ``stone_density_per_m = 0``: no
    stones; ``texture_amp_m = 0``: no texture).

    Parameters
    ----------
    name : str
        The terrain label.
    outdoor : bool
        Whether the paper counts it among the outdoor surfaces.
    roughness_rms_m : float
        RMS height of the random roughness, > 0.
    roughness_corr_m : float
        Correlation length: the roughness spectrum is flat for wavelengths above it and falls as
        a power law below it, > 0.
    hurst : float
        Hurst exponent ``H`` in (0, 1.5]; the spectrum falls as ``k^-(1 + 2H)``.
    crack_spacing_m : float
        Mean tile or brick length along the path, > 0.
    crack_width_m, crack_depth_m : float
        Width and depth of the groove between two tiles, >= 0.
    crack_jitter : float
        Relative random variation of the tile length, in [0, 1).
    step_rms_m : float
        RMS height offset of one tile against its neighbours (bricks that are not flush), >= 0.
    stone_density_per_m : float
        Mean number of stones per metre of path (Poisson), >= 0.
    stone_size_m : float
        Median stone diameter (log-normal), > 0.
    stone_size_sigma : float
        Log-normal spread of the stone diameter, >= 0.
    stone_height_ratio : float
        Height of a stone above the ground as a fraction of its diameter, >= 0.
    texture_pitch_m : float
        Pitch of a periodic texture (carpet loops, wood grain), > 0.
    texture_amp_m : float
        RMS height of the periodic texture, >= 0.
    texture_jitter : float
        Irregularity of the texture: its spectral line has a relative half-width
        ``texture_jitter² / (4π)`` (a phase diffusing by ``texture_jitter²`` rad² per pitch),
        >= 0.
    compliance_hz : float
        Cut-off of the ground compliance: the contact height is the profile low-passed by a
        second-order filter at this frequency (soft ground: grass, carpet). At or above the
        simulation's Nyquist frequency the ground is rigid. > 0.
    contact_hz : float
        Bandwidth of the tip–ground contact: impacts are low-passed at this frequency (a soft
        contact spreads the shock), > 0.
    restitution : float
        Coefficient of restitution of a landing, in [0, 1).
    patchiness : float
        Spatial non-stationarity (worn patches, denser gravel, a rougher board): the coarse
        roughness, the fine roughness and the stones and texture are each scaled by an
        independent log-normal envelope ``exp(patchiness u(x) - patchiness²/2)`` (``u`` a unit
        Gaussian process), >= 0. Multiplied by ``difficulty`` in :func:`effective_preset`.
    patch_length_m : float
        Correlation length of those envelopes, > 0.
    fine_wavelength_m : float
        Wavelength that separates the coarse from the fine roughness; with independent
        envelopes the spectral balance wanders along the path as well as the level, > 0.
    grain_size_m : float
        Mean length along the path of one grain of the surface's aggregate (the marble chips
        of terrazzo, the sand of a concrete brick), > 0.
    grain_step_m : float
        RMS relief of one grain against its neighbours (chips stand proud of a matrix that
        wears faster), >= 0; 0: no grain.

    Raises
    ------
    ParameterError
        If a parameter is outside its range, e.g. ``"crack_spacing_m must be > 0, got -1"``.
    """

    name: str
    outdoor: bool = False
    roughness_rms_m: float = 10e-6
    roughness_corr_m: float = 5e-3
    hurst: float = 0.7
    crack_spacing_m: float = 0.3
    crack_width_m: float = 0.0
    crack_depth_m: float = 0.0
    crack_jitter: float = 0.05
    step_rms_m: float = 0.0
    stone_density_per_m: float = 0.0
    stone_size_m: float = 0.01
    stone_size_sigma: float = 0.3
    stone_height_ratio: float = 0.3
    texture_pitch_m: float = 3e-3
    texture_amp_m: float = 0.0
    texture_jitter: float = 0.3
    compliance_hz: float = 1e5
    contact_hz: float = 2000.0
    restitution: float = 0.2
    patchiness: float = 0.4
    patch_length_m: float = 0.3
    fine_wavelength_m: float = 1.5e-3
    grain_size_m: float = 5e-3
    grain_step_m: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"name must be a non-empty string, got {self.name!r}")
        for key in _POSITIVE:
            check_real(key, getattr(self, key), low=0, low_open=True)
        for key in _NON_NEGATIVE:
            check_real(key, getattr(self, key), low=0)
        for key in _FRACTIONS:
            check_real(key, getattr(self, key), low=0, high=1, high_open=True)
        check_real("hurst", self.hurst, low=0, high=1.5, low_open=True)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a plain dict (for metadata and JSON)."""
        return asdict(self)


#: The rod-sensor surface presets, by name.
ROD_PRESETS: Registry[SurfacePreset] = Registry("rod surface")

#: The paper's four outdoor surfaces.
OUTDOOR = ("grass", "paving", "large_gravel", "dirt_small_gravel")
#: The paper's six indoor surfaces.
INDOOR = (
    "computer_room", "carpet", "wood", "untiled_linoleum", "terrazzo", "tiled_linoleum",
)
#: All ten surfaces of Giguère & Dudek (ICRA 2009), outdoor first.
GIGUERE2009_SURFACES = OUTDOOR + INDOOR

_PRESETS = (
    # Soil under grass: long-wavelength unevenness, very soft ground, no rebound.
    SurfacePreset(
        "grass", outdoor=True, roughness_rms_m=1.5e-3, roughness_corr_m=0.03, hurst=0.9,
        compliance_hz=18.0, contact_hz=60.0, restitution=0.0,
    ),
    # Concrete paving bricks: sandy rough top, wide sand-filled joints, bricks not flush.
    SurfacePreset(
        "paving", outdoor=True, roughness_rms_m=0.6e-6, roughness_corr_m=3e-3, hurst=0.5,
        crack_spacing_m=0.2, crack_width_m=5e-3, crack_depth_m=2e-3, crack_jitter=0.1,
        step_rms_m=0.3e-3, contact_hz=2000.0, restitution=0.3, patchiness=0.3,
    ),
    # Large gravel: a packed bed of 2-4 cm stones; loose stones give a little.
    SurfacePreset(
        "large_gravel", outdoor=True, roughness_rms_m=2e-6, roughness_corr_m=5e-3,
        stone_density_per_m=45.0, stone_size_m=0.03, stone_size_sigma=0.35,
        stone_height_ratio=0.13, compliance_hz=120.0, contact_hz=350.0, restitution=0.25,
        patchiness=0.2,
    ),
    # Packed dirt with small gravel: soft-ish ground with small stones on it.
    SurfacePreset(
        "dirt_small_gravel", outdoor=True, roughness_rms_m=20e-6, roughness_corr_m=0.02,
        hurst=0.8, stone_density_per_m=60.0, stone_size_m=5e-3, stone_size_sigma=0.4,
        stone_height_ratio=0.06, compliance_hz=110.0, contact_hz=350.0, restitution=0.1,
    ),
    # Raised computer-room floor: smooth 60 cm panels with a 1 mm joint.
    SurfacePreset(
        "computer_room", roughness_rms_m=0.5e-6, roughness_corr_m=2e-3, hurst=0.6,
        crack_spacing_m=0.6, crack_width_m=1e-3, crack_depth_m=0.5e-3, crack_jitter=0.01,
        step_rms_m=0.1e-3, contact_hz=2500.0, restitution=0.3, patchiness=0.25,
    ),
    # Industrial loop carpet: loops at a 2.5 mm pitch on a soft pad.
    SurfacePreset(
        "carpet", roughness_rms_m=50e-6, roughness_corr_m=0.01, texture_pitch_m=2.5e-3,
        texture_amp_m=40e-6, texture_jitter=1.0, compliance_hz=80.0, contact_hz=400.0,
        restitution=0.0, patchiness=0.3,
    ),
    # Varnished wood bench, dragged along the grain.
    SurfacePreset(
        "wood", roughness_rms_m=0.6e-6, roughness_corr_m=3e-3, hurst=0.7,
        texture_pitch_m=1.5e-3, texture_amp_m=0.5e-6, texture_jitter=0.8, contact_hz=1800.0,
        restitution=0.35,
    ),
    # Sheet linoleum: smooth, slightly soft.
    SurfacePreset(
        "untiled_linoleum", roughness_rms_m=1.0e-6, roughness_corr_m=4e-3, hurst=0.7,
        compliance_hz=1500.0, contact_hz=1500.0, restitution=0.2, patchiness=0.25,
    ),
    # Polished terrazzo: hard, fine aggregate.
    SurfacePreset(
        "terrazzo", roughness_rms_m=0.6e-6, roughness_corr_m=3e-3, hurst=0.6,
        contact_hz=2000.0, restitution=0.4, patchiness=0.3,
    ),
    # Linoleum tiles (12 in): like the sheet, with a narrow crack per tile.
    SurfacePreset(
        "tiled_linoleum", roughness_rms_m=1.0e-6, roughness_corr_m=4e-3, hurst=0.7,
        crack_spacing_m=0.305, crack_width_m=0.4e-3, crack_depth_m=0.3e-3, crack_jitter=0.01,
        step_rms_m=5e-6, compliance_hz=1500.0, contact_hz=1500.0, restitution=0.2, patchiness=0.25,
    ),
)
for _p in _PRESETS:
    ROD_PRESETS.add(_p.name, _p)
del _p

#: Who each surface is pulled towards as ``difficulty`` grows: ``name -> ((partner, weight),)``.
#: Weights follow the paper's 1 s confusion matrix (Table I).
CONFUSIONS: Mapping[str, tuple[tuple[str, float], ...]] = MappingProxyType({
    "dirt_small_gravel": (("carpet", 0.08),),
    "computer_room": (("tiled_linoleum", 0.10),),
    "carpet": (("dirt_small_gravel", 0.15),),
    "wood": (("untiled_linoleum", 0.05),),
    "untiled_linoleum": (("wood", 0.05), ("tiled_linoleum", 0.03)),
    "terrazzo": (("untiled_linoleum", 0.04), ("tiled_linoleum", 0.06)),
    "tiled_linoleum": (("untiled_linoleum", 0.08), ("terrazzo", 0.05)),
})

# Log-normal spread of one run's parameters at difficulty 1 (run-to-run variation).
_RUN_SIGMA: Mapping[str, float] = MappingProxyType({
    "roughness_rms_m": 0.05, "roughness_corr_m": 0.03, "hurst": 0.02,
    "crack_spacing_m": 0.02, "crack_width_m": 0.05, "crack_depth_m": 0.05, "step_rms_m": 0.05,
    "stone_density_per_m": 0.05, "stone_size_m": 0.03, "stone_height_ratio": 0.05,
    "texture_pitch_m": 0.02, "texture_amp_m": 0.05,
    "compliance_hz": 0.05, "contact_hz": 0.03, "restitution": 0.03,
})


def preset_registry(model: str = "physical") -> Registry[SurfacePreset]:
    """The surface presets of a rod model: :data:`ROD_PRESETS` or the physical ones.

    Parameters
    ----------
    model : {"calibrated", "physical"}
        See :data:`ROD_MODELS`; default ``"physical"``, as every experiment and synthetic
        dataset of feeler.
    """
    check_choice("rod_model", model, ROD_MODELS)
    if model == "physical":
        from feeler.synth.physical import PHYSICAL_PRESETS  # it imports this module

        return PHYSICAL_PRESETS
    return ROD_PRESETS


def get_preset(surface: str | SurfacePreset, model: str = "physical") -> SurfacePreset:
    """Return ``surface`` itself or the preset of that name in the rod ``model``'s registry
    (default ``"physical"``, as every experiment)."""
    if isinstance(surface, SurfacePreset):
        return surface
    return preset_registry(model).get(surface)


def blend_presets(
    base: SurfacePreset, partners: tuple[tuple[SurfacePreset, float], ...]
) -> SurfacePreset:
    """Move ``base`` towards weighted partners; keeps ``base``'s name and ``outdoor``.

    Strictly positive parameters are interpolated geometrically,
    ``p = exp((1 - Σw) log p_base + Σ w_i log p_i)``; the others linearly.

    Examples
    --------
    >>> a = SurfacePreset("a", roughness_rms_m=1e-6)
    >>> b = SurfacePreset("b", roughness_rms_m=100e-6)
    >>> round(blend_presets(a, ((b, 0.5),)).roughness_rms_m * 1e6, 6)
    10.0
    """
    total = sum(w for _, w in partners)
    if not 0 <= total <= 1:
        raise ParameterError(f"partner weights must sum to a value in [0, 1], got {total}")
    changes: dict[str, float] = {}
    for f in fields(SurfacePreset):
        if f.name in ("name", "outdoor"):
            continue
        vals = [getattr(base, f.name)] + [getattr(p, f.name) for p, _ in partners]
        ws = [1.0 - total] + [w for _, w in partners]
        if f.name in _POSITIVE or f.name == "hurst":
            changes[f.name] = float(np.exp(sum(w * np.log(v) for v, w in zip(vals, ws, strict=True))))
        else:
            changes[f.name] = float(sum(w * v for v, w in zip(vals, ws, strict=True)))
    return replace(base, **changes)


def perturb_preset(
    preset: SurfacePreset, rng: np.random.Generator, scale: float,
    sigmas: Mapping[str, float] | None = None,
) -> SurfacePreset:
    """One run's parameters: each multiplied by ``exp(scale * sigma * N(0, 1))``.

    ``sigma`` is a per-parameter spread (``sigmas``, default ``_RUN_SIGMA``); fractions are
    clipped back into range.
    """
    if scale <= 0:
        return preset
    sigmas = _RUN_SIGMA if sigmas is None else sigmas
    keys = sorted(sigmas)
    z = rng.standard_normal(len(keys))
    changes: dict[str, float] = {}
    for key, zi in zip(keys, z, strict=True):
        v = getattr(preset, key) * math.exp(scale * sigmas[key] * zi)
        if key in _FRACTIONS:
            v = min(v, 0.95)
        if key == "hurst":
            v = min(v, 1.5)
        changes[key] = v
    return replace(preset, **changes)


def effective_preset(
    surface: str | SurfacePreset, *, difficulty: float = 1.0, rng: np.random.Generator | None = None,
    model: str = "physical",
) -> SurfacePreset:
    """The parameters one run actually uses at a given ``difficulty``.

    Parameters
    ----------
    surface : str or SurfacePreset
        A registered name or a preset. Under the ``calibrated`` model a preset whose name is in
        :data:`CONFUSIONS` is pulled towards its partners' registered presets.
    difficulty : float
        >= 0. Partner weights are ``weight * difficulty`` (their sum capped at
        :data:`MAX_PULL`; ``calibrated`` model only); ``patchiness`` is multiplied by it;
        run-to-run spread is ``sigma * difficulty``.
    rng : numpy.random.Generator, optional
        Draws the run-to-run variation; without it only the pull is applied.
    model : {"calibrated", "physical"}
        The rod model (:data:`ROD_MODELS`, default ``"physical"`` as every experiment).
        ``physical`` has no pull: surfaces are alike only
        where their physical parameters are, and a run's spread is that of
        :data:`feeler.synth.physical.PHYSICAL_RUN_SIGMA`.
    """
    check_real("difficulty", difficulty, low=0)
    preset = get_preset(surface, model)
    if model == "physical":
        from feeler.synth.physical import PHYSICAL_RUN_SIGMA

        preset = replace(preset, patchiness=preset.patchiness * float(difficulty))
        if rng is not None:
            preset = perturb_preset(preset, rng, float(difficulty), PHYSICAL_RUN_SIGMA)
        return preset
    pulls = [(ROD_PRESETS.get(n), w * difficulty) for n, w in CONFUSIONS.get(preset.name, ())]
    total = sum(w for _, w in pulls)
    if total > MAX_PULL:
        pulls = [(p, w * MAX_PULL / total) for p, w in pulls]
    if pulls and total > 0:
        preset = blend_presets(preset, tuple(pulls))
    preset = replace(preset, patchiness=preset.patchiness * float(difficulty))
    if rng is not None:
        preset = perturb_preset(preset, rng, float(difficulty))
    return preset
