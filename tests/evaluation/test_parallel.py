"""Where the work runs: joblib locally, or a Dask LocalCluster on loopback."""

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.evaluation import compute_backend, evaluate, run_tasks
from feeler.models import MODELS
from feeler.signals import Recording, make_windows


def _windows():
    rng = np.random.default_rng(1)
    recs = [
        Recording(rng.normal(0, amp, 300), 100.0, label=c, run_id=f"{c}/{i}")
        for c, amp in (("a", 1.0), ("b", 1.4))
        for i in range(3)
    ]
    return make_windows(recs, window_s=0.5)


def test_dask_gives_exactly_the_serial_results():
    windows = _windows()
    model = MODELS.get("forest")(n_estimators=8)
    serial = evaluate(windows, model, n_splits=3, seed=2, protocol="paper")
    with compute_backend(dask_local=2) as where:
        assert where["backend"] == "dask"
        assert where["address"].startswith("tcp://127.0.0.1:")
        distributed = evaluate(windows, model, n_splits=3, seed=2, protocol="paper")
    assert len(set(serial.accuracies.tolist())) > 1  # the comparison is not of constants
    np.testing.assert_array_equal(distributed.accuracies, serial.accuracies)
    np.testing.assert_array_equal(distributed.train_accuracies, serial.train_accuracies)
    np.testing.assert_array_equal(distributed.confusion, serial.confusion)


def test_run_tasks_keeps_order_and_reports_progress():
    ticks = []
    with compute_backend(n_jobs=1) as where:
        assert where == {"backend": "loky", "address": None}
        out = run_tasks(pow, [(2, k) for k in range(6)], progress=ticks.append)
    assert out == [1, 2, 4, 8, 16, 32]
    assert ticks == [1] * 6


def test_backend_arguments():
    with pytest.raises(ParameterError, match=r"either dask .* or dask_local .*, not both"):
        with compute_backend(dask="tcp://127.0.0.1:1", dask_local=1):
            pass
    with pytest.raises(ParameterError, match="dask_local must be >= 1 worker, got 0"):
        with compute_backend(dask_local=0):
            pass
