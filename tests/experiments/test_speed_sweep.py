"""The speed sweep: train at one speed, test at every speed on held-out runs."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.experiments.speed_sweep import SpeedSweepConfig, run_speed_sweep


def test_a_small_sweep_gives_a_matrix_and_levels_that_fall_with_speed():
    cfg = SpeedSweepConfig(speeds_mps=(0.1, 0.4), surfaces=("grass", "paving"),
                           seconds_per_class=6.0, runs_per_class=3, n_splits=1)
    calls = []
    rec = run_speed_sweep(cfg, progress=calls.append)
    acc = np.array(rec.numbers["accuracy"])
    assert acc.shape == (2, 2) and len(calls) == 2
    assert rec.numbers["same_speed"] == pytest.approx(np.diag(acc).tolist())
    assert min(rec.numbers["same_speed"]) >= 0.9  # grass and paving are easy at any speed
    rms = rec.numbers["signal_rms"]
    assert rms["0.1"]["paving"] < rms["0.4"]["paving"]
    assert rec.experiment == "speed_sweep" and rec.provenance.seed == 0
    assert set(rec.numbers["per_class_same_speed"]["0.1"]) == {"grass", "paving"}


@pytest.mark.parametrize(("changes", "message"), [
    ({"speeds_mps": ()}, "speeds_mps must hold at least one speed"),
    ({"speeds_mps": (0.1, -0.2)}, "speeds_mps must be a finite number > 0"),
    ({"runs_per_class": 1}, "runs_per_class must be"),
    ({"test_runs": 4}, "test_runs must be"),
    ({"rig": "cart"}, "unknown rig 'cart'"),
    ({"seconds_per_class": 2.0}, "shorter than window_s=1"),
])
def test_bad_configs_are_refused(changes, message):
    with pytest.raises(ParameterError, match=message):
        SpeedSweepConfig(**changes)
