"""Surface presets, the registry and the difficulty knob."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.synth import (
    CONFUSIONS,
    GIGUERE2009_SURFACES,
    INDOOR,
    OUTDOOR,
    ROD_PRESETS,
    SurfacePreset,
    effective_preset,
)
from feeler.synth.presets import MAX_PULL, blend_presets, perturb_preset

PAPER_NAMES = (
    "grass", "paving", "large_gravel", "dirt_small_gravel", "computer_room", "carpet", "wood",
    "untiled_linoleum", "terrazzo", "tiled_linoleum",
)


def test_the_ten_paper_surfaces_are_registered_outdoor_first():
    assert GIGUERE2009_SURFACES == PAPER_NAMES
    assert OUTDOOR == PAPER_NAMES[:4]
    assert OUTDOOR + INDOOR == GIGUERE2009_SURFACES
    assert sorted(ROD_PRESETS.names()) == sorted(PAPER_NAMES)
    for name in PAPER_NAMES:
        preset = ROD_PRESETS.get(name)
        assert preset.name == name
        assert preset.outdoor == (name in OUTDOOR)


def test_unknown_surface_error_lists_the_valid_names():
    with pytest.raises(ParameterError, match=r"unknown rod surface 'gras'; valid names: .*grass"):
        ROD_PRESETS.get("gras")


def test_presets_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ROD_PRESETS.get("grass").roughness_rms_m = 1.0  # type: ignore[misc]


def test_the_confusion_table_is_read_only():
    with pytest.raises(TypeError):
        CONFUSIONS["grass"] = (("paving", 0.5),)  # type: ignore[index]
    with pytest.raises(TypeError):
        del CONFUSIONS["carpet"]  # type: ignore[attr-defined]
    assert "grass" not in CONFUSIONS and CONFUSIONS["carpet"] == (("dirt_small_gravel", 0.15),)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("crack_spacing_m", -1, "crack_spacing_m must be a finite number > 0, got -1"),
        ("roughness_rms_m", 0.0, "roughness_rms_m must be a finite number > 0, got 0.0"),
        ("crack_depth_m", -1e-3, r"crack_depth_m must be a finite number >= 0, got -0.001"),
        ("restitution", 1.0, r"restitution must be a finite number >= 0 and < 1, got 1\.0"),
        ("hurst", 2.0, r"hurst must be a finite number > 0 and <= 1\.5, got 2\.0"),
        ("compliance_hz", float("inf"), "compliance_hz must be a finite number > 0, got inf"),
        ("contact_hz", "fast", "contact_hz must be a finite number > 0, got 'fast'"),
    ],
)
def test_invalid_parameters_raise_parameter_error(field, value, message):
    with pytest.raises(ParameterError, match=message):
        SurfacePreset("x", **{field: value})


def test_empty_name_is_refused():
    with pytest.raises(ParameterError, match="name must be a non-empty string"):
        SurfacePreset("")


def test_blend_is_geometric_for_positive_and_linear_for_other_fields():
    a = SurfacePreset("a", roughness_rms_m=1e-6, crack_depth_m=0.0, restitution=0.0)
    b = SurfacePreset("b", roughness_rms_m=1e-4, crack_depth_m=2e-3, restitution=0.4)
    m = blend_presets(a, ((b, 0.5),))
    assert m.name == "a"
    assert m.roughness_rms_m == pytest.approx(1e-5)
    assert m.crack_depth_m == pytest.approx(1e-3)
    assert m.restitution == pytest.approx(0.2)
    with pytest.raises(ParameterError, match="partner weights"):
        blend_presets(a, ((b, 1.5),))


def test_difficulty_zero_is_the_base_preset_even_with_an_rng():
    for name in PAPER_NAMES:
        base = ROD_PRESETS.get(name)
        eff = effective_preset(name, difficulty=0.0, rng=np.random.default_rng(0),
                               model="calibrated")
        assert eff == dataclasses.replace(base, patchiness=0.0)


def _log_distance(p: SurfacePreset, q: SurfacePreset) -> float:
    keys = ("roughness_rms_m", "texture_pitch_m", "compliance_hz", "contact_hz")
    d = sum(np.log(getattr(p, k) / getattr(q, k)) ** 2 for k in keys)
    d += sum((getattr(p, k) - getattr(q, k)) ** 2 / 1e-12 for k in ("texture_amp_m",))
    return float(np.sqrt(d))


def test_difficulty_pulls_confusable_surfaces_together():
    partner = ROD_PRESETS.get("untiled_linoleum")
    dists = [
        _log_distance(effective_preset("wood", difficulty=d, model="calibrated"), partner)
        for d in (0.0, 1.0, 3.0)
    ]
    assert dists[0] > dists[1] > dists[2] > 0  # closer, never identical
    # surfaces without partners are not pulled
    assert "grass" not in CONFUSIONS
    g = effective_preset("grass", difficulty=3.0, model="calibrated")
    assert g.roughness_rms_m == ROD_PRESETS.get("grass").roughness_rms_m


def test_pull_weights_are_capped():
    eff = effective_preset("terrazzo", difficulty=1000.0, model="calibrated")
    base = ROD_PRESETS.get("terrazzo")
    parts = [(ROD_PRESETS.get(n), w) for n, w in CONFUSIONS["terrazzo"]]
    total = sum(w for _, w in parts)
    capped = blend_presets(base, tuple((p, w * MAX_PULL / total) for p, w in parts))
    assert eff.roughness_rms_m == pytest.approx(capped.roughness_rms_m)


def test_every_confusion_partner_is_a_registered_surface():
    for name, partners in CONFUSIONS.items():
        assert name in ROD_PRESETS
        for partner, weight in partners:
            assert partner in ROD_PRESETS and partner != name
            assert 0 < weight < MAX_PULL


def test_run_to_run_perturbation_depends_on_the_rng_and_scales_with_difficulty():
    base = ROD_PRESETS.get("paving")
    a = perturb_preset(base, np.random.default_rng(1), 1.0)
    b = perturb_preset(base, np.random.default_rng(2), 1.0)
    a_again = perturb_preset(base, np.random.default_rng(1), 1.0)
    assert a == a_again
    assert a != b
    small = perturb_preset(base, np.random.default_rng(1), 0.1)
    assert abs(np.log(small.roughness_rms_m / base.roughness_rms_m)) == pytest.approx(
        0.1 * abs(np.log(a.roughness_rms_m / base.roughness_rms_m))
    )
    assert perturb_preset(base, np.random.default_rng(1), 0.0) is base


def test_negative_difficulty_is_refused():
    with pytest.raises(ParameterError, match="difficulty must be a finite number >= 0, got -1"):
        effective_preset("grass", difficulty=-1, model="calibrated")
