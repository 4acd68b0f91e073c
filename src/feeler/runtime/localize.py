"""The localisation worker: a filter fed by the hub's integrated odometry and latest results.

CrunchBot (TAROS 2011, §2.3–2.4) runs its localisation as an inference step every 0.1 s: it
asks the result server for the odometry since its previous step (the server integrates the
base's differential motions in SE(2), :class:`~feeler.runtime.odometry.OdometryIntegrator`)
and for the latest classifier output, then predicts and updates its belief.
:class:`LocalizationWorker` does that with any filter of :data:`feeler.localization.FILTERS`:

1. ``predict`` with :meth:`HubClient.odometry_since` (its own consumer name, so other
   consumers of the odometry do not disturb it);
2. ``update`` with the observation ``observe(result, contact)`` makes from the newest
   ``result`` message (class log-likelihoods) and the newest ``contact`` message (radial
   contact distances, when a source of them publishes), each used once: a result already
   used, or the same classifier window again, adds nothing;
3. push a ``pose`` message to the hub:

``{"worker", "filter", "mean", "cov", "motion", "observed", "observations", "result_seq",
"end_s", "seq", "compute_us", "published_ns"}``

``mean`` is ``[x_m, y_m, theta_rad]``, ``cov`` the 3 × 3 covariance (row lists), ``motion``
the odometry increment of this step, ``observed`` whether this step had a new observation and
``observations`` how many it has used so far.

The observation is built by the caller (``observe``), because what it is depends on the robot
(the whisker layout, the texture names); the worker only moves messages and the filter.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from feeler.errors import ParameterError
from feeler.localization import LocalizationFilter
from feeler.runtime.hub import HubClient, HubTimeout
from feeler.runtime.worker import run_every

__all__ = ["LocalizationWorker"]

logger = logging.getLogger(__name__)

Observe = Callable[[dict[str, Any], dict[str, Any] | None], Any]


class LocalizationWorker:
    """Run a started localisation filter on the hub's odometry and results (one per process).

    Parameters
    ----------
    filter : LocalizationFilter
        Already :meth:`~LocalizationFilter.reset`.
    observe : callable
        ``observe(result_data, contact_data_or_None) -> observation`` for ``filter.update``;
        it may return None to skip the update.
    client : HubClient
    name : str, default="localizer"
        The worker's name, also its odometry consumer name at the hub.
    result_topic, contact_topic : str
        Topics of the classifier's results and of the contact distances.

    Attributes
    ----------
    published : int
        Pose messages pushed.
    observations : int
        Observations used.
    last : dict or None
        The most recent pose message.
    """

    def __init__(self, filter: LocalizationFilter, observe: Observe, client: HubClient, *,
                 name: str = "localizer", result_topic: str = "result",
                 contact_topic: str = "contact") -> None:
        if not isinstance(filter, LocalizationFilter):
            raise ParameterError(
                f"filter must be a LocalizationFilter, got {type(filter).__name__}")
        if not callable(observe):
            raise ParameterError(f"observe must be callable, got {type(observe).__name__}")
        self.filter, self.observe, self.client, self.name = filter, observe, client, name
        self.result_topic, self.contact_topic = result_topic, contact_topic
        self.published = 0
        self.observations = 0
        self.last: dict[str, Any] | None = None
        self._used_window: tuple | None = None
        self._used_contact: tuple | None = None
        self.client.odometry_since(name)  # start this consumer's accumulator now

    def _new(self, topic: str, used: tuple | None, key: Callable[[dict], tuple]
             ) -> tuple[dict | None, tuple | None]:
        msg = self.client.latest(topic)
        data = msg.get("data") if msg else None
        if not isinstance(data, dict):
            return None, used
        k = key(data)
        return (None, used) if k == used else (data, k)

    def step(self) -> dict[str, Any]:
        """One inference step: predict, update if something new arrived, publish the belief."""
        motion = self.client.odometry_since(self.name)
        t0 = time.perf_counter_ns()
        self.filter.predict(motion)
        compute_ns = time.perf_counter_ns() - t0
        # a window is identified by the samples it covers (a restarted classifier restarts seq)
        result, self._used_window = self._new(
            self.result_topic, self._used_window,
            lambda d: (d.get("worker"), d.get("start_sample"), d.get("end_sample")))
        observed = False
        if result is not None:
            contact, self._used_contact = self._new(
                self.contact_topic, self._used_contact,
                lambda d: (d.get("worker"), d.get("seq"), d.get("time_ns")))
            t0 = time.perf_counter_ns()
            obs = self.observe(result, contact)
            if obs is not None:
                self.filter.update(obs)
                self.observations += 1
                observed = True
            compute_ns += time.perf_counter_ns() - t0
        t0 = time.perf_counter_ns()
        mean, cov = self.filter.estimate()
        compute_ns += time.perf_counter_ns() - t0
        msg = {
            "worker": self.name, "filter": self.filter.name,
            "mean": [float(v) for v in mean],
            "cov": [[float(v) for v in row] for row in np.asarray(cov)],
            "motion": [float(v) for v in motion], "observed": observed,
            "observations": self.observations,
            "result_seq": result.get("seq") if result is not None else None,
            "end_s": result.get("end_s") if result is not None else None,
            "seq": self.published, "compute_us": compute_ns * 1e-3, "pid": os.getpid(),
        }
        msg["published_ns"] = time.monotonic_ns()
        self.client.publish("pose", msg)
        self.published += 1
        self.last = msg
        return msg

    def run(self, period_s: float, should_stop: Callable[[], bool]) -> int:
        """Step every ``period_s`` until ``should_stop()``; returns the poses published.

        A hub that stops answering raises :class:`~feeler.runtime.hub.HubTimeout` (the
        supervisor restarts the worker), unless the run is stopping.
        """

        def step() -> bool:
            try:
                self.step()
            except HubTimeout:
                if should_stop():  # the hub stopped first at the end of the run
                    return False
                raise
            return True

        run_every(period_s, step, should_stop)
        return self.published

    def close(self) -> None:
        self.client.close()
