"""The ``physical`` rod model: the ten surfaces from physical parameters only.

Each surface of Giguère & Dudek (ICRA 2009) is described by what a rod tip meets on it — the
roughness spectrum of its finish, the grain of its aggregate, the joints or cracks between its
tiles or bricks (spacing, width, depth, the step between neighbours), stones, a periodic
texture, the compliance of the ground and the hardness of the contact — with no pull towards
the surfaces the paper confused (:data:`feeler.synth.presets.CONFUSIONS` is not used). Two
surfaces are alike only where their physics is: the two linoleums share their resilient
backing (the same compliance) and differ by their finish and by the joints of the tiles.

Because every part is a height profile in metres along the path (see
:func:`feeler.synth.profiles.surface_profile`) and the rod samples it at the drag speed
(:func:`feeler.synth.rod.simulate_rod`), speed acts as on a real rod: a slower drag moves the
energy of the same profile to lower frequencies (``f = v / λ``) and lowers its amplitude
(``a = (2π f)² h``), impacts at joints come once per joint, i.e. per metre, and ``difficulty``
only scales physical variability (the patchiness of the surface and the run-to-run spread of
its parameters, :data:`PHYSICAL_RUN_SIGMA`), never how alike two surfaces are.

The parameters are plausible magnitudes for these floors, not measurements (the paper gives
none); they were chosen so the paper's experiments land near its numbers (see the
reproduction report) from these physical differences alone.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from types import MappingProxyType

from feeler._registry import Registry
from feeler.synth.presets import SurfacePreset

__all__ = ["PHYSICAL_PRESETS", "PHYSICAL_RUN_SIGMA", "RESILIENT_FLOOR"]

#: A resilient floor covering (linoleum, vinyl composition) glued on a concrete slab: what the
#: two linoleums share — a soft contact and a compliant layer under the tip.
RESILIENT_FLOOR = SurfacePreset(
    "resilient_floor", roughness_rms_m=1.8e-6, roughness_corr_m=1.5e-3, hurst=0.8,
    compliance_hz=1500.0, contact_hz=1300.0, restitution=0.15, patchiness=0.1, patch_length_m=0.1,
)

_PRESETS = (
    # Grass on soil: long-wavelength unevenness of the soil (1.5 mm RMS over 3 cm), blades
    # and turf make the ground very soft (18 Hz) and the contact dead (no rebound).
    SurfacePreset(
        "grass", outdoor=True, roughness_rms_m=1.5e-3, roughness_corr_m=0.03, hurst=0.9,
        compliance_hz=18.0, contact_hz=60.0, restitution=0.0, patchiness=0.4, patch_length_m=0.1,
    ),
    # Concrete paving bricks (20 cm): a fine sandy top, 5 mm sand-filled joints 2 mm deep,
    # bricks 0.3 mm out of flush; hard concrete.
    SurfacePreset(
        "paving", outdoor=True, roughness_rms_m=0.6e-6, roughness_corr_m=3e-3, hurst=0.5,
        crack_spacing_m=0.2, crack_width_m=5e-3, crack_depth_m=2e-3, crack_jitter=0.1,
        step_rms_m=0.3e-3, contact_hz=2000.0,
        restitution=0.3, patchiness=0.3, patch_length_m=0.1,
    ),
    # Large gravel: a packed bed of 3 cm stones (45 per metre) standing 13 % of their size
    # proud; loose stones give a little.
    SurfacePreset(
        "large_gravel", outdoor=True, roughness_rms_m=2e-6, roughness_corr_m=5e-3,
        stone_density_per_m=45.0, stone_size_m=0.03, stone_size_sigma=0.35,
        stone_height_ratio=0.13, compliance_hz=120.0, contact_hz=350.0, restitution=0.25,
        patchiness=0.2, patch_length_m=0.1,
    ),
    # Packed dirt with small gravel: uneven soft ground (20 µm over 2 cm) with 5 mm pebbles.
    SurfacePreset(
        "dirt_small_gravel", outdoor=True, roughness_rms_m=20e-6, roughness_corr_m=0.02,
        hurst=0.8, stone_density_per_m=60.0, stone_size_m=5e-3, stone_size_sigma=0.4,
        stone_height_ratio=0.06, compliance_hz=110.0, contact_hz=350.0, restitution=0.1,
        patchiness=0.4, patch_length_m=0.1,
    ),
    # Raised computer-room floor: 60 cm panels with a high-pressure laminate top (smooth,
    # 0.5 µm), a 1 mm joint 0.5 mm deep and panels 0.1 mm out of flush.
    SurfacePreset(
        "computer_room", roughness_rms_m=0.5e-6, roughness_corr_m=2e-3, hurst=0.6,
        crack_spacing_m=0.6, crack_width_m=1e-3, crack_depth_m=0.5e-3, crack_jitter=0.01,
        step_rms_m=0.1e-3, contact_hz=2500.0, restitution=0.3, patchiness=0.1, patch_length_m=0.1,
    ),
    # Industrial loop carpet: loops at a 2.5 mm pitch (40 µm) on a soft pad.
    SurfacePreset(
        "carpet", roughness_rms_m=50e-6, roughness_corr_m=0.01, texture_pitch_m=2.5e-3,
        texture_amp_m=40e-6, texture_jitter=1.0, compliance_hz=80.0, contact_hz=400.0,
        restitution=0.0, patchiness=0.3, patch_length_m=0.1,
    ),
    # Varnished wood bench dragged along the grain: growth rings at 1.5 mm (0.5 µm) under a
    # hard varnish.
    SurfacePreset(
        "wood", roughness_rms_m=0.8e-6, roughness_corr_m=3e-3, hurst=0.7,
        texture_pitch_m=1.5e-3, texture_amp_m=0.6e-6, texture_jitter=0.8, contact_hz=1800.0,
        restitution=0.35, patchiness=0.1, patch_length_m=0.1,
    ),
    # Sheet linoleum: the resilient floor with its matte, slightly embossed finish.
    replace(RESILIENT_FLOOR, name="untiled_linoleum"),
    # Polished terrazzo: marble chips (6 mm) in a cement matrix that wears faster, so the chips
    # stand a little proud (1.5 µm RMS); a polished finish (0.4 µm); hard stone; divider
    # strips every 1.2 m (3 mm, 20 µm).
    SurfacePreset(
        "terrazzo", roughness_rms_m=0.3e-6, roughness_corr_m=2e-3, hurst=0.6,
        grain_size_m=6e-3, grain_step_m=1.0e-6, crack_spacing_m=1.2, crack_width_m=3e-3,
        crack_depth_m=20e-6, crack_jitter=0.05, contact_hz=3000.0, restitution=0.45,
        patchiness=0.1, patch_length_m=0.1,
    ),
    # Linoleum tiles (12 in): the same resilient floor with a harder, waxed finish (0.9 µm)
    # and a 0.5 mm joint 0.3 mm deep every 30.5 cm, tiles 10 µm out of flush.
    replace(
        RESILIENT_FLOOR, name="tiled_linoleum", roughness_rms_m=0.7e-6, contact_hz=1700.0,
        restitution=0.25, crack_spacing_m=0.305, crack_width_m=0.5e-3, crack_depth_m=0.3e-3,
        crack_jitter=0.01, step_rms_m=10e-6,
    ),
)

#: The physical rod surfaces, by name (the names of :data:`feeler.synth.ROD_PRESETS`).
PHYSICAL_PRESETS: Registry[SurfacePreset] = Registry("rod surface")
for _p in _PRESETS:
    PHYSICAL_PRESETS.add(_p.name, _p)
del _p

#: Log-normal spread of one run's parameters at difficulty 1: a run is another stretch of
#: the same floor (wear, dust, another batch of tiles), not another floor.
PHYSICAL_RUN_SIGMA: Mapping[str, float] = MappingProxyType({
    "roughness_rms_m": 0.03, "roughness_corr_m": 0.02, "crack_width_m": 0.03,
    "crack_depth_m": 0.03, "step_rms_m": 0.03, "stone_density_per_m": 0.03,
    "stone_height_ratio": 0.03, "texture_amp_m": 0.03, "grain_step_m": 0.03,
    "compliance_hz": 0.02, "contact_hz": 0.02,
})
