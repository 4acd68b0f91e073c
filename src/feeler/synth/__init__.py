"""Physics-based synthetic signals: surface profiles and the rod-tip accelerometer.

The generator follows the sensor of Giguère & Dudek, "Surface identification using simple
contact dynamics for mobile robots" (ICRA 2009): a rod dragged at about 0.7 m/s over ten
surfaces, a single-axis accelerometer at its tip sampled at 4 kHz with 8 bits. Modules:

``presets``
    :class:`SurfacePreset`, the registry :data:`ROD_PRESETS` and the ``difficulty`` knob.
``physical``
    The ``physical`` rod model: :data:`PHYSICAL_PRESETS`, surfaces from physical parameters
    only (select with ``rod_model="physical"``).
``profiles``
    Height profiles along the path (roughness, tiles, stones, texture, tip geometry).
``rod``
    Drag speed, contact/flight dynamics and the whole chain: :func:`rod_signal`.
``sensor``
    Filters, the (drifting) rod resonance and the ADC quantiser.
``datasets``
    :class:`~feeler.signals.Recording` objects, datasets and WAV folders.
``sequences``
    Time-ordered feature sequences that switch between terrain states (clustering).
``surrogates``
    :func:`phase_randomize` for the paper's Fig. 3 argument.
``stress``
    :func:`resonance_classes`, many classes of very uneven size: a classifier stress set.
``whisker``, ``whisker_presets``, ``whisker_elastica``
    CrunchBot's whiskers (TAROS 2011): floor brushing over :data:`WHISKER_TEXTURES` and
    body-whisk object contacts from a tapered cantilever or a large-deflection elastica
    (:data:`WHISKER_LAWS`).
"""

from feeler.synth.datasets import (
    run_seed,
    synth_rod_dataset,
    synth_rod_out_and_back,
    synth_rod_recording,
    synth_rod_sequence,
    write_rod_dataset,
)
from feeler.synth.physical import PHYSICAL_PRESETS
from feeler.synth.presets import (
    CONFUSIONS,
    GIGUERE2009_SURFACES,
    INDOOR,
    OUTDOOR,
    ROD_MODELS,
    ROD_PRESETS,
    SurfacePreset,
    effective_preset,
)
from feeler.synth.profiles import surface_profile, tip_envelope
from feeler.synth.rod import (
    HAND_ROD,
    RIGS,
    ROBOT_ROD,
    RodParameters,
    ballistic_contact,
    rig_rod,
    rod_signal,
)
from feeler.synth.sensor import quantize
from feeler.synth.sequences import (
    SWITCHING,
    SYNTHETIC_SEQUENCES,
    TEXTURED,
    switching_data,
    switching_sequence,
)
from feeler.synth.stress import resonance_classes
from feeler.synth.surrogates import phase_randomize
from feeler.synth.whisker import (
    WHISKER_LAWS,
    base_moment_nmm,
    beam_compliance_mm_per_n,
    synth_contact_set,
    synth_whisker_texture_dataset,
    whisker_brush_recording,
    whisker_brush_signal,
    whisker_contact,
)
from feeler.synth.whisker_datasets import texture_sequence_recording, write_crunchbot2011_dataset
from feeler.synth.whisker_elastica import (
    elastica_base_moment_nmm,
    elastica_contact,
    solve_elastica,
)
from feeler.synth.whisker_presets import (
    CRUNCHBOT_TEXTURES,
    WHISKER_TEXTURES,
    WhiskerParameters,
    WhiskerTexture,
    draw_whisker,
)

__all__ = [
    "CONFUSIONS",
    "CRUNCHBOT_TEXTURES",
    "GIGUERE2009_SURFACES",
    "HAND_ROD",
    "INDOOR",
    "OUTDOOR",
    "PHYSICAL_PRESETS",
    "RIGS",
    "ROBOT_ROD",
    "ROD_MODELS",
    "ROD_PRESETS",
    "SWITCHING",
    "SYNTHETIC_SEQUENCES",
    "TEXTURED",
    "WHISKER_LAWS",
    "WHISKER_TEXTURES",
    "RodParameters",
    "SurfacePreset",
    "WhiskerParameters",
    "WhiskerTexture",
    "ballistic_contact",
    "base_moment_nmm",
    "beam_compliance_mm_per_n",
    "draw_whisker",
    "effective_preset",
    "elastica_base_moment_nmm",
    "elastica_contact",
    "phase_randomize",
    "quantize",
    "resonance_classes",
    "rig_rod",
    "rod_signal",
    "run_seed",
    "solve_elastica",
    "surface_profile",
    "switching_data",
    "switching_sequence",
    "synth_contact_set",
    "synth_rod_dataset",
    "synth_rod_out_and_back",
    "synth_rod_recording",
    "synth_rod_sequence",
    "synth_whisker_texture_dataset",
    "texture_sequence_recording",
    "tip_envelope",
    "whisker_brush_recording",
    "whisker_brush_signal",
    "whisker_contact",
    "write_crunchbot2011_dataset",
    "write_rod_dataset",
]
