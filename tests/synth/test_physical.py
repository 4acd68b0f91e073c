"""The physical rod model: speed, joints per metre, determinism and the presets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.signal import find_peaks, welch

from feeler.errors import ParameterError
from feeler.synth import (
    GIGUERE2009_SURFACES,
    HAND_ROD,
    PHYSICAL_PRESETS,
    ROBOT_ROD,
    ROD_PRESETS,
    SurfacePreset,
    effective_preset,
    rig_rod,
    rod_signal,
    synth_rod_dataset,
)
from feeler.synth.physical import RESILIENT_FLOOR


def _signal(surface, speed, seconds=8.0, rod=ROBOT_ROD, seed=0):
    return rod_signal(surface, seconds, rng=seed, speed_mps=speed, rod=rod, rod_model="physical",
                      bits=None, difficulty=0.0)


def test_slower_drag_moves_the_texture_line_down_and_lowers_the_amplitude():
    # carpet loops at a 2.5 mm pitch: a spectral line at v / pitch
    peaks, rms = [], []
    for v in (0.1, 0.2):
        x = _signal("carpet", v)
        f, p = welch(x, fs=4000.0, nperseg=4096)
        band = (f > 10) & (f < 400)
        peaks.append(f[band][np.argmax(p[band])])
        rms.append(np.std(x))
    assert peaks[0] == pytest.approx(0.1 / 2.5e-3, rel=0.1)
    assert peaks[1] == pytest.approx(0.2 / 2.5e-3, rel=0.1)
    assert rms[0] < 0.7 * rms[1]


def test_slower_drag_puts_more_of_the_gravel_energy_below_200_hz():
    low = []
    for v in (0.15, 0.6):
        x = _signal("large_gravel", v, rod=HAND_ROD)
        f, p = welch(x, fs=4000.0, nperseg=1024)
        low.append(float(p[f < 200].sum() / p.sum()))
    assert low[0] > low[1] + 0.2


def test_joint_impacts_come_per_metre_not_per_second():
    # tiles without roughness: every impact is a joint, 1 / 0.305 per metre at any speed
    tiles = dataclasses.replace(PHYSICAL_PRESETS.get("tiled_linoleum"), roughness_rms_m=1e-9)
    per_metre = []
    for v in (0.2, 0.6):
        x = _signal(tiles, v, seconds=15.0, rod=HAND_ROD)
        a = np.abs(x - np.median(x))
        found, _ = find_peaks(a, height=0.3 * a.max(), distance=int(0.1 * 4000.0))
        per_metre.append(len(found) / (v * 15.0))
    assert per_metre[0] == pytest.approx(1 / 0.305, rel=0.2)
    assert per_metre[1] == pytest.approx(1 / 0.305, rel=0.2)


def test_same_seed_same_samples_and_the_models_differ():
    a = rod_signal("terrazzo", 0.5, rng=3, rod_model="physical")
    b = rod_signal("terrazzo", 0.5, rng=3, rod_model="physical")
    c = rod_signal("terrazzo", 0.5, rng=4, rod_model="physical")
    legacy = rod_signal("terrazzo", 0.5, rng=3, rod_model="calibrated")
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert not np.array_equal(a, legacy)
    recs = synth_rod_dataset(seconds_per_class=1.0, runs_per_class=1, surfaces=("wood",),
                             rod_model="physical")
    assert recs[0].metadata["rod_model"] == "physical"


def test_the_physical_presets_are_the_ten_surfaces_without_the_pull():
    assert sorted(PHYSICAL_PRESETS.names()) == sorted(GIGUERE2009_SURFACES)
    for name in GIGUERE2009_SURFACES:
        p = PHYSICAL_PRESETS.get(name)
        assert p.outdoor == ROD_PRESETS.get(name).outdoor
        # no pull towards confused surfaces: without run spread only patchiness scales
        eff = effective_preset(name, difficulty=1.0, model="physical")
        assert eff == dataclasses.replace(p, patchiness=p.patchiness)
    # the calibrated model pulls wood towards untiled linoleum
    assert effective_preset("wood", difficulty=1.0, model="calibrated") != ROD_PRESETS.get("wood")


def test_the_preset_functions_default_to_the_physical_model_as_every_experiment():
    from feeler.synth.presets import get_preset, preset_registry

    assert preset_registry() is PHYSICAL_PRESETS
    assert get_preset("wood") == PHYSICAL_PRESETS.get("wood")
    assert get_preset("wood") != get_preset("wood", "calibrated")
    p = PHYSICAL_PRESETS.get("wood")
    assert effective_preset("wood") == dataclasses.replace(p, patchiness=p.patchiness)


def test_the_linoleums_share_their_floor_and_differ_by_finish_and_joints():
    sheet, tiles = (PHYSICAL_PRESETS.get(n) for n in ("untiled_linoleum", "tiled_linoleum"))
    assert sheet.compliance_hz == tiles.compliance_hz == RESILIENT_FLOOR.compliance_hz
    assert sheet.crack_depth_m == 0 and tiles.crack_depth_m > 0
    assert tiles.roughness_rms_m < sheet.roughness_rms_m


def test_preset_and_model_validation():
    with pytest.raises(ParameterError, match="grain_step_m must be a finite number >= 0"):
        SurfacePreset("x", grain_step_m=-1e-6)
    with pytest.raises(ParameterError, match="grain_size_m must be a finite number > 0"):
        SurfacePreset("x", grain_size_m=0.0)
    with pytest.raises(ParameterError, match="unknown rod_model 'real'; valid: calibrated, physical"):
        rod_signal("wood", 0.1, rng=0, rod_model="real")
    with pytest.raises(ParameterError, match="unknown rig 'cart'"):
        rig_rod("cart", "physical")
    with pytest.raises(ParameterError, match="unknown rod surface 'gras'"):
        rod_signal("gras", 0.1, rng=0, rod_model="physical")
    assert rig_rod("robot", "physical") is ROBOT_ROD and rig_rod("hand", "physical") is HAND_ROD


def test_grain_adds_relief_and_leaves_surfaces_without_grain_unchanged():
    from feeler.synth import surface_profile

    smooth = SurfacePreset("s", roughness_rms_m=1e-7, patchiness=0.0)
    grainy = dataclasses.replace(smooth, grain_step_m=2e-6, grain_size_m=5e-3)
    h0 = surface_profile(smooth, 0.5, rng=np.random.default_rng(1))
    h1 = surface_profile(grainy, 0.5, rng=np.random.default_rng(1))
    assert np.std(h1 - h0) == pytest.approx(2e-6, rel=0.35)
    h0b = surface_profile(smooth, 0.5, rng=np.random.default_rng(1))
    assert np.array_equal(h0, h0b)
