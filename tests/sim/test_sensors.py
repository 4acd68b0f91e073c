"""Playback and synthetic sensors: continuity, wrapping, independence, only the given runs."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from feeler.errors import DataError
from feeler.signals import LabelSegment, Recording
from feeler.sim import PlaybackSensor, SyntheticSensor, TerrainSensor


def _runs() -> list[Recording]:
    """Runs whose samples encode (run, index): 1000 * run + index, so slices are traceable."""
    out = []
    for i, (label, n) in enumerate([("paving", 50), ("grass", 30), ("paving", 20),
                                    ("grass", 40)]):
        out.append(Recording(1000.0 * i + np.arange(n), 100.0, label=label,
                             run_id=f"{label}/run{i:02d}"))
    return out


def test_consecutive_reads_are_contiguous_slices_of_the_test_runs():
    runs = _runs()
    sensor = PlaybackSensor(runs, random_start=False)
    stream = np.concatenate([runs[0].samples, runs[2].samples], axis=1)  # paving, in order
    got = np.concatenate([sensor.read("paving", k) for k in (7, 13, 1, 9)], axis=1)
    np.testing.assert_array_equal(got, stream[:, :30])
    assert sensor.sources["paving"] == [("paving/run00", 0, 50), ("paving/run02", 50, 20)]


def test_the_cursor_wraps_around():
    sensor = PlaybackSensor(_runs(), random_start=False)
    stream = sensor.stream("paving")
    first = sensor.read("paving", 65)
    second = sensor.read("paving", 10)  # 65..75 -> 65..69, 0..4
    np.testing.assert_array_equal(first, stream[:, :65])
    np.testing.assert_array_equal(second[0], np.concatenate([stream[0, 65:], stream[0, :5]]))
    assert sensor.cursor("paving") == 5
    long = sensor.read("paving", 150)  # more than twice the stream
    np.testing.assert_array_equal(long[0], stream[0, (5 + np.arange(150)) % 70])
    assert not long.flags.writeable


def test_cursors_of_terrains_are_independent():
    sensor = PlaybackSensor(_runs(), random_start=False)
    sensor.read("paving", 12)
    grass = sensor.read("grass", 5)
    np.testing.assert_array_equal(grass[0], 1000.0 + np.arange(5))
    assert sensor.cursor("paving") == 12 and sensor.cursor("grass") == 5


def test_only_the_given_runs_are_played():
    runs = _runs()
    sensor = PlaybackSensor(runs, run_ids=["paving/run02", "grass/run03"], random_start=False)
    played = sensor.read("paving", 100)[0]
    assert set(np.unique(played // 1000).tolist()) == {2.0}
    assert set(np.unique(sensor.read("grass", 100)[0] // 1000).tolist()) == {3.0}
    assert sensor.seconds() == {"paving": 0.2, "grass": 0.4}
    with pytest.raises(DataError, match="run_ids not in the recordings: nope"):
        PlaybackSensor(runs, run_ids=["nope"])


def test_label_segments_feed_their_own_streams():
    rec = Recording(np.arange(100.0), 100.0, run_id="mixed",
                    segments=(LabelSegment(0.0, 0.4, "grass"), LabelSegment(0.6, 1.0, "paving")))
    sensor = PlaybackSensor([rec], random_start=False)
    np.testing.assert_array_equal(sensor.stream("grass")[0], np.arange(40.0))
    np.testing.assert_array_equal(sensor.stream("paving")[0], np.arange(60.0, 100.0))


def test_unknown_terrain_is_a_clear_error():
    sensor = PlaybackSensor(_runs())
    with pytest.raises(DataError, match="no signal for terrain 'outside'; it has: grass, paving"):
        sensor.read("outside", 10)
    with pytest.raises(DataError, match="no recordings of terrain"):
        PlaybackSensor(_runs(), terrains=["vinyl"])


def test_random_start_is_seeded_and_copies_are_independent():
    sensor = PlaybackSensor(_runs())
    assert isinstance(sensor, TerrainSensor)
    sensor.reset(np.random.default_rng(5))
    start = sensor.cursor("paving")
    sensor.reset(np.random.default_rng(5))
    assert sensor.cursor("paving") == start
    twin = copy.copy(sensor)
    a = twin.read("paving", 10)
    assert sensor.cursor("paving") == start  # the original's cursor did not move
    assert np.shares_memory(twin.stream("paving"), sensor.stream("paving"))
    np.testing.assert_array_equal(a, sensor.read("paving", 10))


def test_synthetic_sensor_is_seeded_per_terrain():
    a, b = SyntheticSensor(stream_s=0.5), SyntheticSensor(stream_s=0.5)
    a.reset(np.random.default_rng(1))
    b.reset(np.random.default_rng(1))
    x = a.read("paving", 300)
    np.testing.assert_array_equal(x, b.read("paving", 300))
    assert x.shape == (1, 300) and a.stream("paving").shape == (1, 2000)
    assert not np.array_equal(a.read("grass", 300), x)
    b.reset(np.random.default_rng(2))
    assert not np.array_equal(b.read("paving", 300), x)
    # continuity: the next read follows on in the same stream
    np.testing.assert_array_equal(a.read("paving", 100), a.stream("paving")[:, 300:400])
    with pytest.raises(DataError, match="no signal for terrain 'lava'"):
        a.read("lava", 10)
