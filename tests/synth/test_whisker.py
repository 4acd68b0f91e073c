"""The CrunchBot whisker model: sensor format, determinism, texture statistics, beam contacts."""

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.models import StationaryNaiveBayes, peak_deflection
from feeler.signals import make_windows
from feeler.synth import (
    CRUNCHBOT_TEXTURES,
    WHISKER_TEXTURES,
    WhiskerParameters,
    base_moment_nmm,
    beam_compliance_mm_per_n,
    synth_contact_set,
    synth_whisker_texture_dataset,
    whisker_brush_recording,
    whisker_contact,
)


def test_recording_format_and_quantisation():
    rec = whisker_brush_recording("rough_carpet", 0.5, rng=1)
    assert rec.rate_hz == 2000.0
    assert rec.channels == ("wx", "wy")
    assert rec.samples.shape == (2, 1000)
    assert rec.segments[0].label == "rough_carpet"
    levels = rec.samples * 2**15
    np.testing.assert_array_equal(levels, np.round(levels))
    assert np.all(np.abs(rec.samples) <= 1.0)


def test_same_seed_same_samples():
    a = whisker_brush_recording("vinyl", 0.3, rng=np.random.default_rng(7))
    b = whisker_brush_recording("vinyl", 0.3, rng=np.random.default_rng(7))
    c = whisker_brush_recording("vinyl", 0.3, rng=np.random.default_rng(8))
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)
    x1, r1, _ = synth_contact_set(rng=np.random.default_rng(3), n_whiskers=2, repeats=1)
    x2, r2, _ = synth_contact_set(rng=np.random.default_rng(3), n_whiskers=2, repeats=1)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(r1, r2)


def test_textures_registered():
    assert set(CRUNCHBOT_TEXTURES) <= set(WHISKER_TEXTURES)
    with pytest.raises(ParameterError, match="unknown whisker texture 'grass'"):
        whisker_brush_recording("grass", 1.0, rng=0)


def test_rougher_textures_deflect_more_and_faster_brushing_catches_more():
    sd = {t: whisker_brush_recording(t, 2.0, rng=0).samples.std(axis=1) for t in CRUNCHBOT_TEXTURES}
    assert sd["vinyl"][1] < sd["smooth_carpet"][1] < sd["rough_carpet"][1]
    slow = whisker_brush_recording("rough_carpet", 2.0, rng=0, speed_mps=0.05).samples
    fast = whisker_brush_recording("rough_carpet", 2.0, rng=0, speed_mps=0.4).samples
    assert np.abs(np.diff(fast[1])).mean() > 1.5 * np.abs(np.diff(slow[1])).mean()


def test_tile_border_catches_deflect_strongly():
    plain = whisker_brush_recording("vinyl", 4.0, rng=2)
    tiled = whisker_brush_recording("vinyl", 4.0, rng=2, tile_m=0.5, first_border_m=0.2)
    # 0.8 m travelled at 0.2 m/s: steps at 0.2 m and 0.7 m, that is 1.0 s and 3.5 s
    np.testing.assert_allclose(tiled.metadata["border_times_s"], [1.0, 3.5])
    i = 2000 + 300  # 150 ms after the first step: caught and held (for at least 0.2 s)
    assert tiled.samples[0, i] > plain.samples[0, i] + 0.2
    np.testing.assert_array_equal(tiled.samples[:, :1900], plain.samples[:, :1900])


def test_textures_separable_by_naive_bayes_on_100ms_windows():
    train = synth_whisker_texture_dataset(seconds_per_class=12.0, runs_per_class=2, seed=0)
    test = synth_whisker_texture_dataset(seconds_per_class=6.0, runs_per_class=2, seed=1)
    a, b = make_windows(train, window_s=0.1), make_windows(test, window_s=0.1)
    acc = {}
    for name, ch in (("one", [0]), ("both", [0, 1])):
        nb = StationaryNaiveBayes().fit(a.X[:, ch], a.y)
        acc[name] = (nb.predict(b.X[:, ch]) == b.y).mean()
    assert acc["both"] > 0.7
    assert acc["both"] > acc["one"]


def test_beam_mechanics():
    w = WhiskerParameters()
    # The tapered whisker is more compliant than a uniform beam of its base diameter.
    ei = w.youngs_modulus_gpa * 1e3 * np.pi * w.diameter_mm(0.0) ** 4 / 64
    assert beam_compliance_mm_per_n(100.0, w) > 100.0**3 / (3 * ei)
    uniform = WhiskerParameters(tip_diameter_mm=1.45)
    np.testing.assert_allclose(beam_compliance_mm_per_n(100.0, uniform),
                               100.0**3 / (3 * 3e3 * np.pi * 1.45**4 / 64), rtol=1e-4)
    m = base_moment_nmm(np.array([30.0, 60.0, 90.0, 120.0, 140.0]), 0.05, w)
    assert np.all(np.diff(m) < 0)
    with pytest.raises(ParameterError, match=r"r_mm must be in \(0, 140.0\]"):
        beam_compliance_mm_per_n(150.0)


def test_contact_peak_falls_with_distance():
    rng = np.random.default_rng(4)
    c = np.stack([whisker_contact(r, rng=g, position_jitter_mm=0.0)
                  for r, g in zip([60, 90, 120, 140], rng.spawn(4), strict=True)])
    assert c.shape == (4, 2, 2400)
    assert np.all(np.diff(peak_deflection(c)) < 0)
    X, r, wid = synth_contact_set(rng=rng, n_whiskers=3, repeats=5)
    assert X.shape[0] == r.size == wid.size == 3 * 6 * 5
    assert np.ptp(r) == 50.0 and np.unique(wid).tolist() == [0, 1, 2]
