"""The classifier worker: the latest window from the ring, every period, scored and published.

CrunchBot (TAROS 2011, §2.4) classifies the latest 200 samples of each floor whisker every
100 ms; the rod's classifier takes the trained model's window (1 s in the paper). A worker
reads ``model.window_s × model.rate_hz`` samples from the ring with
:meth:`~feeler.runtime.ring.RingReader.latest` on a fixed schedule, scores them with the lean
single-window path (:func:`~feeler.runtime.lean.compile_window_scorer`) and pushes a
``result`` message to the hub:

``{"worker", "kind", "classes", "loglik", "label", "start_sample", "end_sample", "start_s",
"end_s", "sample_time_ns", "published_ns", "compute_us", "seq"}``, plus ``"smoothed"`` and
``"smoothed_label"`` when the worker smooths (``smooth_switch_rate``).

``start_s``/``end_s`` are sensor time (samples / rate); ``sample_time_ns`` is the writer's
monotonic stamp of the newest sample's block and ``published_ns`` the worker's monotonic clock
when it pushed the result (both ``CLOCK_MONOTONIC``, one clock for every process of a machine),
so ``published_ns - sample_time_ns`` is the sample-to-result latency.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from feeler._validation import check_real
from feeler.errors import DataError
from feeler.models import CausalSmoother, TrainedModel, load_model
from feeler.runtime.hub import HubClient
from feeler.runtime.lean import compile_window_scorer
from feeler.runtime.ring import RingReader, WriterGone

__all__ = ["ClassifierWorker", "WorkerConfig"]

logger = logging.getLogger(__name__)


def run_every(period_s: float, step: Callable[[], bool], should_stop: Callable[[], bool]
              ) -> None:
    """Call ``step()`` every ``period_s`` until ``should_stop()`` or ``step()`` returns False.

    The schedule is fixed (no drift); after a stall the next call comes a full period later,
    never in a burst of catch-up calls.
    """
    next_t = time.monotonic() + period_s
    while not should_stop():
        wait = next_t - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        if not step():
            return
        now = time.monotonic()
        next_t += period_s
        if next_t < now:
            next_t = now + period_s


@dataclass(frozen=True)
class WorkerConfig:
    """What a classifier worker reads, scores and where it publishes.

    Parameters
    ----------
    ring : str
        Name of the sample ring.
    endpoints : dict
        The hub's endpoints (:meth:`~feeler.runtime.hub.HubEndpoints.as_dict`).
    model_path : str
        A ``.skops`` model file (:func:`feeler.models.save_model`).
    period_s : float, default=0.1
        Time between classifications.
    name : str, default="classifier"
    stale_s : float, default=1.0
        A writer quiet this long is taken for dead (the worker then stops).
    smooth_switch_rate : float, optional
        Smooth the results causally along the run (:class:`~feeler.models.CausalSmoother`):
        the probability of a terrain change between two classifications. None: no smoothing.
    paced : bool, default=True
        Score the latest window every ``period_s`` of wall-clock time. False (a file replayed
        as fast as possible): score every window of the stream in turn, one every
        ``period_s`` of *sensor* time, as fast as they arrive.
    """

    ring: str
    endpoints: dict
    model_path: str
    period_s: float = 0.1
    name: str = "classifier"
    stale_s: float = 1.0
    smooth_switch_rate: float | None = None
    paced: bool = True

    def __post_init__(self) -> None:
        check_real("period_s", self.period_s, low=0, low_open=True)
        check_real("stale_s", self.stale_s, low=0, low_open=True)
        if self.smooth_switch_rate is not None:
            check_real("smooth_switch_rate", self.smooth_switch_rate, low=0, high=1,
                       low_open=True, high_open=True)


class ClassifierWorker:
    """Score the latest window of a ring with a trained model (one process runs one).

    Parameters
    ----------
    model : TrainedModel
    reader : RingReader
    client : HubClient, optional
        Where results go; None keeps them in :attr:`last`.
    name : str
    smooth_switch_rate : float, optional
        With it every result also carries ``smoothed`` (the causally filtered class
        probabilities, :class:`~feeler.models.CausalSmoother` over the softmax of ``loglik``,
        uniform class prior) and ``smoothed_label``; ``loglik`` and ``label`` stay per window.

    Attributes
    ----------
    window : int
        Samples per window (``round(model.window_s * model.rate_hz)``).
    published : int
    last : dict or None
        The most recent result.
    """

    def __init__(self, model: TrainedModel, reader: RingReader, client: HubClient | None = None,
                 *, name: str = "classifier", smooth_switch_rate: float | None = None) -> None:
        self.model = model
        self.window = reader.check_window(round(model.window_s * model.rate_hz))
        if reader.n_channels != len(model.channels):
            raise DataError(
                f"model expects {len(model.channels)} channel(s) {model.channels}, ring "
                f"{reader.name!r} has {reader.n_channels}")
        if reader.rate_hz and abs(reader.rate_hz - model.rate_hz) > 1e-6 * model.rate_hz:
            raise DataError(f"model was trained at {model.rate_hz:g} Hz, ring {reader.name!r} "
                            f"runs at {reader.rate_hz:g} Hz")
        self.reader, self.client, self.name = reader, client, name
        self.score, self.kind = compile_window_scorer(model.estimator)
        self.score(np.zeros((reader.n_channels, self.window), dtype=reader.dtype))  # compile now
        self.classes = [str(c) for c in model.classes]
        self.smoother = (None if smooth_switch_rate is None
                         else CausalSmoother(len(self.classes), smooth_switch_rate))
        self.published = 0
        self.last: dict | None = None
        self._last_end = -1
        self._next_end = self.window

    def step(self) -> dict | None:
        """Score the newest window if new samples arrived since the previous step."""
        chunk = self.reader.latest(self.window)
        if chunk is None or chunk.end == self._last_end:
            return None
        self._last_end = chunk.end
        return self._score(chunk)

    def step_next(self, hop: int) -> dict | None:
        """Score the next window in turn (windows end at ``window + k hop``), once written.

        A window the writer overwrote before it could be read is skipped (the next one
        that is intact is scored).
        """
        chunk = self.reader.read_range(self._next_end - self.window, self._next_end)
        if chunk is None:
            oldest = self.reader.written - self.reader.capacity
            if self._next_end - self.window >= oldest:
                return None  # not written yet
            k = -(-(oldest + self.window - self._next_end) // hop)
            self._next_end += k * hop
            return None
        self._next_end += hop
        return self._score(chunk)

    def _score(self, chunk) -> dict:
        t0 = time.perf_counter_ns()
        ll = self.score(chunk.samples)
        compute_us = (time.perf_counter_ns() - t0) * 1e-3
        rate = self.model.rate_hz
        result = {
            "worker": self.name, "kind": self.kind, "classes": self.classes,
            "loglik": [float(v) for v in ll], "label": self.classes[int(np.argmax(ll))],
            "start_sample": chunk.start, "end_sample": chunk.end,
            "start_s": chunk.start / rate, "end_s": chunk.end / rate,
            "sample_time_ns": chunk.time_ns, "compute_us": compute_us, "seq": self.published,
            "pid": os.getpid(),
        }
        if self.smoother is not None:
            p = np.exp(ll - np.max(ll))
            alpha = self.smoother.update(p / p.sum())
            result["smoothed"] = [float(v) for v in alpha]
            result["smoothed_label"] = self.classes[int(np.argmax(alpha))]
        result["published_ns"] = time.monotonic_ns()
        if self.client is not None:
            self.client.publish("result", result)
        self.published += 1
        self.last = result
        return result

    def run(self, period_s: float, should_stop: Callable[[], bool], *,
            paced: bool = True) -> int:
        """Step every ``period_s`` until ``should_stop()`` or the writer is gone; returns the
        results published. Unpaced: score every window in turn, one per ``period_s`` of
        sensor time, as soon as it is written."""
        hop = max(1, round(period_s * self.model.rate_hz))

        def step() -> bool:
            try:
                if paced:
                    self.step()
                else:
                    while self.step_next(hop) is not None and not should_stop():
                        pass
            except WriterGone:
                logger.info("worker %s: the ring's writer is gone; stopping", self.name)
                return False
            return True

        run_every(period_s if paced else 0.002, step, should_stop)
        return self.published

    @classmethod
    def from_config(cls, cfg: WorkerConfig) -> ClassifierWorker:
        model = load_model(cfg.model_path)
        reader = RingReader(cfg.ring, stale_s=cfg.stale_s)
        return cls(model, reader, HubClient(cfg.endpoints), name=cfg.name,
                   smooth_switch_rate=cfg.smooth_switch_rate)

    def close(self) -> None:
        self.reader.close()
        if self.client is not None:
            self.client.close()
