"""Synthetic recordings, datasets, WAV folders and terrain sequences."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.signals import Recording, load_folder, make_windows, read_wav, write_wav
from feeler.synth import (
    GIGUERE2009_SURFACES,
    rig_rod,
    run_seed,
    synth_rod_dataset,
    synth_rod_out_and_back,
    synth_rod_recording,
    synth_rod_sequence,
    write_rod_dataset,
)


def test_recording_has_the_rod_channel_label_rate_and_metadata():
    rec = synth_rod_recording("wood", 1.5, rng=4, run_id="wood/a")
    assert isinstance(rec, Recording)
    assert rec.channels == ("accel",)
    assert rec.label == "wood"
    assert rec.rate_hz == 4000.0
    assert rec.n_samples == 6000
    assert rec.run_id == "wood/a"
    meta = rec.metadata
    assert meta["seed"] == 4
    assert meta["surface"] == "wood"
    assert meta["preset"]["name"] == "wood"
    assert meta["rod"]["full_scale_mps2"] > 0
    json.dumps(meta)  # plain data, no numpy objects


def test_recording_seed_info_from_a_generator():
    rec = synth_rod_recording("grass", 0.2, rng=np.random.default_rng(np.random.SeedSequence(9)))
    assert rec.metadata["seed"] == 9
    assert rec.metadata["spawn_key"] == []


def test_run_parameters_vary_between_runs_only_with_difficulty():
    p = [synth_rod_recording("paving", 0.1, rng=s).metadata["preset"] for s in (1, 2)]
    assert p[0]["roughness_rms_m"] != p[1]["roughness_rms_m"]
    q = [
        synth_rod_recording("paving", 0.1, rng=s, difficulty=0.0).metadata["preset"]
        for s in (1, 2)
    ]
    assert q[0] == q[1]


def test_dataset_runs_ids_and_determinism():
    recs = synth_rod_dataset(seconds_per_class=1.0, runs_per_class=2,
                             surfaces=("grass", "paving"), seed=3)
    assert [r.run_id for r in recs] == ["grass/run00", "grass/run01", "paving/run00",
                                        "paving/run01"]
    assert all(r.duration_s == pytest.approx(0.5) for r in recs)
    again = synth_rod_dataset(seconds_per_class=1.0, runs_per_class=2,
                              surfaces=("grass", "paving"), seed=3)
    for a, b in zip(recs, again, strict=True):
        np.testing.assert_array_equal(a.samples, b.samples)
    other = synth_rod_dataset(seconds_per_class=1.0, runs_per_class=2,
                              surfaces=("grass", "paving"), seed=4)
    assert not np.array_equal(recs[2].samples, other[2].samples)
    assert not np.array_equal(recs[2].samples, recs[3].samples)  # runs differ


def test_a_runs_samples_do_not_depend_on_the_other_surfaces():
    alone = synth_rod_dataset(seconds_per_class=0.5, runs_per_class=1, surfaces=("carpet",))
    mixed = synth_rod_dataset(seconds_per_class=0.5, runs_per_class=1,
                              surfaces=("wood", "carpet"))
    np.testing.assert_array_equal(alone[0].samples, mixed[1].samples)
    rec = synth_rod_recording("carpet", 0.5, rng=run_seed(0, "carpet", 0))
    np.testing.assert_array_equal(rec.samples, alone[0].samples)


def test_default_dataset_has_the_ten_paper_surfaces():
    recs = synth_rod_dataset(seconds_per_class=0.2, runs_per_class=1)
    assert tuple(r.label for r in recs) == GIGUERE2009_SURFACES
    windows = make_windows(recs, window_s=0.1)
    assert windows.X.shape == (20, 1, 400)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(seconds_per_class=0), "seconds_per_class must be a finite number > 0, got 0"),
        (dict(seconds_per_class=-5.0), "seconds_per_class must be a finite number > 0, got -5.0"),
        (dict(runs_per_class=0), "runs_per_class must be an integer >= 1, got 0"),
        (dict(runs_per_class=1.5), "runs_per_class must be an integer >= 1, got 1.5"),
        (dict(seed=-1), "seed must be an integer >= 0, got -1"),
        (dict(surfaces=()), "surfaces must name at least one surface"),
        (dict(surfaces=("grass", "grass")), "surfaces must not repeat"),
        (dict(surfaces=("grass", "asphalt")),
         r"unknown rod surface 'asphalt'; valid names: carpet, computer_room, .*wood"),
    ],
)
def test_dataset_arguments_are_checked(tmp_path, kwargs, message):
    with pytest.raises(ParameterError, match=message):
        synth_rod_dataset(**kwargs)
    with pytest.raises(ParameterError, match=message):
        write_rod_dataset(tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()  # refused before writing anything


def test_uint8_wav_round_trip_is_exact(tmp_path):
    rec = synth_rod_recording("paving", 0.5, rng=1)
    path = write_wav(tmp_path / "p.wav", rec, dtype="uint8")
    back = read_wav(path)
    assert back.rate_hz == 4000.0
    assert back.metadata["dtype"] == "uint8"
    np.testing.assert_array_equal(back.samples, rec.samples)


def test_write_rod_dataset_writes_a_loadable_folder(tmp_path):
    out = write_rod_dataset(tmp_path / "rod", seconds_per_class=0.5, runs_per_class=2,
                            surfaces=("grass", "tiled_linoleum"), seed=2)
    assert out == tmp_path / "rod"
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.wav"))
    assert files == ["grass/run00.wav", "grass/run01.wav", "tiled_linoleum/run00.wav",
                     "tiled_linoleum/run01.wav"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["seed"] == 2 and set(manifest["runs"]) == {f[:-4] for f in files}
    ds = load_folder(out)
    assert ds.classes == ["grass", "tiled_linoleum"]
    memory = synth_rod_dataset(seconds_per_class=0.5, runs_per_class=2,
                               surfaces=("grass", "tiled_linoleum"), seed=2)
    by_id = {r.run_id: r for r in ds}
    for rec in memory:
        np.testing.assert_array_equal(by_id[rec.run_id].samples, rec.samples)


def test_sequence_has_one_label_segment_per_surface():
    rec = synth_rod_sequence([("grass", 1.0), ("paving", 1.0), ("grass", 0.5)], rng=5)
    assert rec.n_samples == 10_000
    assert [(s.label, s.start_s, s.end_s) for s in rec.segments] == [
        ("grass", 0.0, 1.0), ("paving", 1.0, 2.0), ("grass", 2.0, 2.5)]
    assert rec.labels == ["grass", "paving"]
    x = rec.samples[0]
    grass, paving = x[:4000], x[4000:8000]
    assert paving.std() > 2 * grass.std()  # the character changes at the boundary
    again = synth_rod_sequence([("grass", 1.0), ("paving", 1.0), ("grass", 0.5)], rng=5)
    np.testing.assert_array_equal(again.samples, rec.samples)


def test_sequence_arguments_are_checked():
    with pytest.raises(ParameterError, match="at least one"):
        synth_rod_sequence([], rng=0)
    with pytest.raises(ParameterError, match="item 1 must be a"):
        synth_rod_sequence([("grass", 1.0), "paving"], rng=0)  # type: ignore[list-item]
    with pytest.raises(ParameterError, match="duration_s of item 0 must be a finite number > 0, got 0"):
        synth_rod_sequence([("grass", 0)], rng=0)
    with pytest.raises(ParameterError, match="unknown rod surface 'ice'"):
        synth_rod_sequence([("ice", 1.0)], rng=0)


def test_a_surface_met_twice_in_a_drive_keeps_its_parameters():
    rec = synth_rod_sequence([("wood", 0.2), ("carpet", 0.2), ("wood", 0.2)], rng=8)
    first, carpet, second = rec.metadata["presets"]
    assert first == second
    assert carpet["name"] == "carpet"
    x = rec.samples[0]
    assert not np.array_equal(x[:800], x[1600:2400])  # but its own stretch of ground


def _joint_times(x: np.ndarray, rate_hz: float) -> np.ndarray:
    """Times of the tile-joint impacts: one per cluster of peaks above half the largest."""
    big = np.flatnonzero(np.abs(x) > 0.5 * np.abs(x).max()) / rate_hz
    return big[np.concatenate(([True], np.diff(big) > 0.2))]


def test_out_and_back_retraces_the_ground_in_reverse():
    kw = dict(speed_mps=0.15, rod=rig_rod("robot"), bits=None)
    rec = synth_rod_out_and_back([("computer_room", 8.0)], 8.0, rng=5, **kw)
    rate, n = rec.rate_hz, 32_000
    out, back = _joint_times(rec.samples[0, :n], rate), _joint_times(rec.samples[0, n:], rate)
    # 1.2 m of raised floor: the joints met on the way out are met again, mirrored about the
    # turn (the speed wanders by 2 %, so within 0.1 s), and no others.
    assert out.size >= 1 and back.size == out.size
    np.testing.assert_allclose(np.sort(8.0 - back), out, atol=0.1)
    # a drive on over fresh ground of the same floor meets its joints elsewhere
    on = synth_rod_sequence([("computer_room", 8.0), ("computer_room", 8.0)], rng=5, **kw)
    fresh = _joint_times(on.samples[0, n:], rate)
    assert not (fresh.size == out.size and np.allclose(np.sort(8.0 - fresh), out, atol=0.1))


def test_out_and_back_labels_follow_the_tip():
    kw = dict(speed_mps=0.15, rod=rig_rod("robot"))
    rec = synth_rod_out_and_back([("carpet", 2.0), ("wood", 1.0)], 4.0, rng=2, **kw)
    labels = [s.label for s in rec.segments]
    assert labels == ["carpet", "wood", "wood", "carpet"]
    turn = rec.metadata["turn_s"]
    assert turn == 3.0 and rec.segments[2].start_s == 3.0 and rec.segments[-1].end_s == 7.0
    # back on carpet after about the outbound second on wood (the speed wanders by 2 %)
    assert abs(rec.segments[3].start_s - turn - 1.0) < 0.05
    assert rec.n_samples == 28_000
    # the outbound part is the sequence's own drive (same streams) up to the turn
    seq = synth_rod_sequence([("carpet", 2.0), ("wood", 1.0)], rng=2, **kw)
    assert rec.metadata["presets"] == seq.metadata["presets"]
    with pytest.raises(ParameterError, match="back_s must be"):
        synth_rod_out_and_back([("carpet", 1.0)], 0.0, rng=0)
