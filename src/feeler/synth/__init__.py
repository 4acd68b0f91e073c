"""Physics-based synthetic signals: surface profiles and the rod-tip accelerometer.

The generator follows the sensor of Giguère & Dudek, "Surface identification using simple
contact dynamics for mobile robots" (ICRA 2009): a rod dragged at about 0.7 m/s over ten
surfaces, a single-axis accelerometer at its tip sampled at 4 kHz with 8 bits. Modules:

``presets``
    :class:`SurfacePreset`, the registry :data:`ROD_PRESETS` and the ``difficulty`` knob.
``profiles``
    Height profiles along the path (roughness, tiles, stones, texture, tip geometry).
``rod``
    Drag speed, contact/flight dynamics and the whole chain: :func:`rod_signal`.
``sensor``
    Filters, the (drifting) rod resonance and the ADC quantiser.
``datasets``
    :class:`~feeler.signals.Recording` objects, datasets and WAV folders.
``surrogates``
    :func:`phase_randomize` for the paper's Fig. 3 argument.
"""

from feeler.synth.datasets import (
    run_seed,
    synth_rod_dataset,
    synth_rod_recording,
    synth_rod_sequence,
    write_rod_dataset,
)
from feeler.synth.presets import (
    CONFUSIONS,
    GIGUERE2009_SURFACES,
    INDOOR,
    OUTDOOR,
    ROD_PRESETS,
    SurfacePreset,
    effective_preset,
)
from feeler.synth.profiles import surface_profile, tip_envelope
from feeler.synth.rod import RodParameters, ballistic_contact, rod_signal
from feeler.synth.sensor import quantize
from feeler.synth.surrogates import phase_randomize

__all__ = [
    "CONFUSIONS",
    "GIGUERE2009_SURFACES",
    "INDOOR",
    "OUTDOOR",
    "ROD_PRESETS",
    "RodParameters",
    "SurfacePreset",
    "ballistic_contact",
    "effective_preset",
    "phase_randomize",
    "quantize",
    "rod_signal",
    "run_seed",
    "surface_profile",
    "synth_rod_dataset",
    "synth_rod_recording",
    "synth_rod_sequence",
    "tip_envelope",
    "write_rod_dataset",
]
