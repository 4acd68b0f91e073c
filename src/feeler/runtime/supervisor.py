"""The supervisor: the hub, the source and the workers as processes, kept running and stopped.

:class:`Supervisor` starts each part in its own process (``forkserver``: children fork from a
clean single-threaded server process, so nothing of the parent's sockets or threads is
inherited), learns the hub's endpoints and the ring's name from them,
restarts a worker that dies (:attr:`Supervisor.restarts`) and, on :meth:`Supervisor.stop` (and
on leaving its ``with`` block), asks every child to stop, waits, terminates what is left and
discards the ring's segment if its writer could not unlink it. Children ignore SIGINT — a
Ctrl-C in the terminal reaches the whole process group, and the parent orders the shutdown —
and stop cleanly on SIGTERM.
"""

from __future__ import annotations

import contextlib
import logging
import math
import multiprocessing
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from feeler.errors import FeelerError, ParameterError
from feeler.runtime.hub import Hub, HubClient, HubConfig
from feeler.runtime.ring import RingWriter, discard_segment
from feeler.runtime.sources import RecordingSource, SerialSource, SoundcardSource
from feeler.runtime.worker import ClassifierWorker, WorkerConfig

__all__ = ["SourceSpec", "Supervisor", "open_source"]

logger = logging.getLogger(__name__)

_SOURCES = {"recording": RecordingSource, "soundcard": SoundcardSource, "serial": SerialSource}


@dataclass(frozen=True)
class SourceSpec:
    """How to open a source in its own process.

    Parameters
    ----------
    kind : {"recording", "soundcard", "serial"}
    options : dict
        Keyword arguments of :class:`RecordingSource` (with ``recording``),
        :class:`SoundcardSource` or :class:`SerialSource`.
    capacity_s : float, default=10.0
        Seconds of samples the ring holds.
    status_s : float, default=0.5
        How often the source reports its counters to the hub (topic ``source``).
    """

    kind: str
    options: dict = field(default_factory=dict)
    capacity_s: float = 10.0
    status_s: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in _SOURCES:
            raise ParameterError(f"unknown source kind {self.kind!r}; valid: {', '.join(_SOURCES)}")
        if not (isinstance(self.capacity_s, int | float) and self.capacity_s > 0):
            raise ParameterError(f"capacity_s must be > 0, got {self.capacity_s!r}")


def open_source(spec: SourceSpec):
    """The source ``spec`` describes, opened."""
    return _SOURCES[spec.kind](**spec.options)


# -- child processes -------------------------------------------------------------------------


def _child_stop_flag(stop) -> Callable[[], bool]:
    """Ignore SIGINT, stop on SIGTERM or when the shared ``stop`` event is set."""
    term = [False]
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda *_: term.__setitem__(0, True))
    return lambda: term[0] or stop.is_set()


def _source_status(src, w: RingWriter) -> dict[str, Any]:
    return {"samples": w.written, "dropped": int(getattr(src, "dropped", 0)),
            "bad_frames": int(getattr(src, "bad_frames", 0)),
            "overflows": int(getattr(src, "overflows", 0))}


def source_main(spec: SourceSpec, conn, stop, endpoints: dict | None) -> None:
    """Process entry: open the source, create the ring, write it until told to stop.

    When the stream ends (a replayed file), the source reports ``{"final": True}`` to the hub
    and keeps the ring (and its heartbeat) until told to stop, so readers can finish.
    """
    should_stop = _child_stop_flag(stop)
    try:
        src = open_source(spec)
    except Exception as exc:
        conn.send({"error": f"{type(exc).__name__}: {exc}"})
        return
    cap = max(2, math.ceil(spec.capacity_s * src.rate_hz))
    client = HubClient(endpoints) if endpoints else None
    try:
        with RingWriter(len(src.channels), cap, dtype=src.dtype, rate_hz=src.rate_hz) as w:
            conn.send({"ring": w.name, "channels": list(src.channels), "rate_hz": src.rate_hz,
                       "capacity": cap, "dtype": src.dtype})
            next_status = time.monotonic()
            while not should_stop():
                block = src.read()
                if block is None:
                    break
                if block.shape[1]:
                    w.write(block)
                else:
                    w.heartbeat()
                if client is not None and time.monotonic() >= next_status:
                    next_status += spec.status_s
                    client.publish("source", _source_status(src, w))
            if client is not None:
                client.publish("source", {**_source_status(src, w), "final": True})
            while not should_stop():  # the stream ended: keep the ring readable until stopped
                w.heartbeat()
                time.sleep(0.05)
    finally:
        src.close()
        if client is not None:
            client.close()


def worker_main(cfg: WorkerConfig, stop) -> None:
    """Process entry: a classifier worker until told to stop or its ring's writer is gone."""
    should_stop = _child_stop_flag(stop)
    try:
        worker = ClassifierWorker.from_config(cfg)
    except ParameterError:
        if should_stop():  # the run ended while this worker was starting: nothing to do
            return
        raise
    try:
        worker.run(cfg.period_s, should_stop)
    finally:
        worker.close()


def hub_main(config: HubConfig, conn, stop) -> None:
    """Process entry: serve the hub until told to stop."""
    should_stop = _child_stop_flag(stop)
    with Hub(config) as hub:
        conn.send(hub.endpoints.as_dict())
        hub.serve(should_stop)


# -- the supervisor --------------------------------------------------------------------------


@dataclass
class _Child:
    name: str
    target: Callable
    args: tuple
    restart: bool
    process: Any = None
    restarts: int = 0


class Supervisor:
    """Run the hub, a source, workers (and any other process) and keep the workers alive.

    Attributes
    ----------
    endpoints : dict or None
        The hub's endpoints, once started.
    ring : dict or None
        What the source reported: ``ring`` (name), ``channels``, ``rate_hz``, ``capacity``.
    restarts : int
        Worker restarts so far.
    """

    def __init__(self, *, start_timeout_s: float = 60.0) -> None:
        self._ctx = multiprocessing.get_context("forkserver")
        # children fork from a clean server that has imported the runtime once (a restart
        # then takes milliseconds, not the seconds of importing scikit-learn again)
        self._ctx.set_forkserver_preload(["feeler.runtime.supervisor"])
        self._stop = self._ctx.Event()
        self._children: dict[str, _Child] = {}
        self.start_timeout_s = start_timeout_s
        self.endpoints: dict | None = None
        self.ring: dict | None = None
        self.stopping = False

    @property
    def restarts(self) -> int:
        return sum(c.restarts for c in self._children.values())

    def _spawn(self, child: _Child) -> None:
        p = self._ctx.Process(target=child.target, args=child.args, name=f"feeler-{child.name}",
                              daemon=True)
        p.start()
        child.process = p

    def start(self, name: str, target: Callable, args: tuple = (), *,
              restart: bool = False) -> multiprocessing.process.BaseProcess:
        """Start ``target(*args, stop_event)`` as child ``name`` (restarted if it dies)."""
        if name in self._children:
            raise ParameterError(f"a child named {name!r} is already running")
        child = _Child(name, target, (*args, self._stop), restart)
        self._children[name] = child
        self._spawn(child)
        return child.process

    def _start_reporting(self, name: str, target: Callable, args: tuple) -> dict:
        parent, conn = self._ctx.Pipe(duplex=False)
        # the entries take (first, conn, stop, *rest)
        child = _Child(name, target, (args[0], conn, self._stop, *args[1:]), False)
        self._children[name] = child
        self._spawn(child)
        conn.close()
        if not parent.poll(self.start_timeout_s):
            raise FeelerError(f"{name} did not start within {self.start_timeout_s:g} s")
        try:
            msg = parent.recv()
        except EOFError:
            raise FeelerError(f"{name} exited while starting (exit code "
                              f"{child.process.exitcode})") from None
        finally:
            parent.close()
        if "error" in msg:
            raise ParameterError(f"{name} failed to start: {msg['error']}")
        return msg

    def start_hub(self, config: HubConfig | None = None) -> dict:
        """Start the hub; returns (and keeps) its endpoints."""
        self.endpoints = self._start_reporting("hub", hub_main, (config or HubConfig(),))
        return self.endpoints

    def start_source(self, spec: SourceSpec) -> dict:
        """Start the source (after the hub, to report to it); returns the ring's description."""
        self.ring = self._start_reporting("source", source_main, (spec, self.endpoints))
        return self.ring

    def start_worker(self, name: str, model_path: str, *, period_s: float = 0.1,
                     stale_s: float = 1.0, smooth_switch_rate: float | None = None
                     ) -> multiprocessing.process.BaseProcess:
        """Start a classifier worker on the ring; restarted if it dies."""
        if self.ring is None or self.endpoints is None:
            raise ParameterError("start the hub and the source before a worker")
        cfg = WorkerConfig(ring=self.ring["ring"], endpoints=self.endpoints,
                           model_path=str(model_path), period_s=period_s, name=name,
                           stale_s=stale_s, smooth_switch_rate=smooth_switch_rate)
        return self.start(name, worker_main, (cfg,), restart=True)

    def process(self, name: str) -> multiprocessing.process.BaseProcess:
        return self._children[name].process

    def check(self) -> list[str]:
        """Restart dead restartable children; returns the names of children that are down
        and stay down (exited on their own, or not restartable)."""
        down = []
        for c in self._children.values():
            p = c.process
            if p is None or p.is_alive():
                continue
            if c.restart and p.exitcode not in (0, None) and not self.stopping:
                logger.warning("%s died (exit code %s); restarting it", c.name, p.exitcode)
                c.restarts += 1
                p.close()
                self._spawn(c)
            else:
                down.append(c.name)
        return down

    def client(self, **kw) -> HubClient:
        if self.endpoints is None:
            raise ParameterError("the hub is not started")
        return HubClient(self.endpoints, **kw)

    def stop(self, timeout_s: float = 5.0) -> None:
        """Stop every child (event, then SIGTERM, then SIGKILL) and discard the ring."""
        self.stopping = True
        self._stop.set()
        order = [c for n, c in self._children.items() if n not in ("hub", "source")]
        order += [self._children[n] for n in ("source", "hub") if n in self._children]
        deadline = time.monotonic() + timeout_s
        for c in order:
            if c.process is not None:
                c.process.join(max(0.0, deadline - time.monotonic()))
        for c in order:
            p = c.process
            if p is not None and p.is_alive():
                logger.warning("%s did not stop in time; terminating it", c.name)
                p.terminate()
                p.join(1.0)
                if p.is_alive():
                    p.kill()
                    p.join(1.0)
        if self.ring is not None:
            with contextlib.suppress(OSError):
                if discard_segment(self.ring["ring"]):
                    logger.warning("ring %s was left behind by its writer; removed",
                                   self.ring["ring"])

    def __enter__(self) -> Supervisor:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
