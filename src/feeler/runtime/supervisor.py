"""The supervisor: the hub, the source and the workers as processes, kept running and stopped.

:class:`Supervisor` starts each part in its own process (``forkserver``: children fork from a
clean single-threaded server process, so nothing of the parent's sockets or threads is
inherited), learns the hub's endpoints and the ring's name from them, restarts a worker that
dies and a hub that dies (:attr:`Supervisor.restarts`, :attr:`Supervisor.hub_restarts`; the
new hub binds the same endpoints and is seeded with the old one's counters) and, on
:meth:`Supervisor.stop` (and on leaving its ``with`` block), asks every child to stop, waits,
terminates what is left and discards the ring's segment if its writer could not unlink it.

Every child runs under :func:`~feeler.runtime.child.run_child` with a
:class:`~feeler.runtime.child.ChildContext`: it ignores SIGINT (a Ctrl-C in the terminal
reaches the whole process group, and the parent orders the shutdown), stops cleanly on SIGTERM,
stops within :attr:`~feeler.runtime.child.ChildContext.exit_grace_s` of the parent's death
(the lifeline pipe) and reports why it gave up in one line (:meth:`Supervisor.failure`). A
child that keeps dying (more than ``max_restarts`` restarts within ``restart_window_s``) stays
down, and :meth:`Supervisor.check` names it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import multiprocessing
import shutil
import tempfile
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from feeler.errors import FeelerError, ParameterError
from feeler.runtime.child import ChildContext, run_child
from feeler.runtime.hub import Hub, HubClient, HubConfig, runtime_dir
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


def _source_status(src, w: RingWriter) -> dict[str, Any]:
    return {"samples": w.written, "dropped": int(getattr(src, "dropped", 0)),
            "bad_frames": int(getattr(src, "bad_frames", 0)),
            "overflows": int(getattr(src, "overflows", 0))}


def source_main(spec: SourceSpec, endpoints: dict | None, ctx: ChildContext) -> None:
    """Process entry: open the source, create the ring, write it until told to stop.

    When the stream ends (a replayed file), the source reports ``{"final": True}`` to the hub
    and keeps the ring (and its heartbeat) until told to stop, so readers can finish. The ring
    is unlinked however this process ends short of SIGKILL (then its owner discards it).
    """
    src = open_source(spec)  # an error here is the start-up reply (run_child reports it)
    cap = max(2, math.ceil(spec.capacity_s * src.rate_hz))
    client = HubClient(endpoints) if endpoints else None
    try:
        with RingWriter(len(src.channels), cap, dtype=src.dtype, rate_hz=src.rate_hz) as w:
            ctx.on_parent_death(w.unlink)
            ctx.send({"ring": w.name, "channels": list(src.channels), "rate_hz": src.rate_hz,
                      "capacity": cap, "dtype": src.dtype})
            next_status = time.monotonic()
            while not ctx.should_stop():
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
            while not ctx.should_stop():  # the stream ended: keep the ring readable until stopped
                w.heartbeat()
                time.sleep(0.05)
    finally:
        src.close()
        if client is not None:
            client.close()


def worker_main(cfg: WorkerConfig, ctx: ChildContext) -> None:
    """Process entry: a classifier worker until told to stop or its ring's writer is gone."""
    try:
        worker = ClassifierWorker.from_config(cfg)
    except ParameterError:
        if ctx.should_stop():  # the run ended while this worker was starting: nothing to do
            return
        raise
    try:
        worker.run(cfg.period_s, ctx.should_stop, paced=cfg.paced)
    finally:
        worker.close()


def hub_main(config: HubConfig, seed: dict | None, ctx: ChildContext) -> None:
    """Process entry: serve the hub until told to stop (``seed``: a dead hub's counters)."""
    with Hub(config, seed=seed) as hub:
        ctx.send(hub.endpoints.as_dict())
        hub.serve(ctx.should_stop)


# -- the supervisor --------------------------------------------------------------------------


@dataclass
class _Child:
    name: str
    target: Callable
    args: tuple
    restart: bool
    process: Any = None
    conn: Any = None
    restarts: int = 0
    error: str | None = None
    gave_up: bool = False
    deaths: deque = field(default_factory=deque)


class Supervisor:
    """Run the hub, a source, workers (and any other process) and keep them alive.

    Parameters
    ----------
    start_timeout_s : float, default=60.0
        How long a child may take to report that it started.
    max_restarts : int, default=5
        A restartable child that dies more often than this within ``restart_window_s``
        stays down (it keeps dying: the run cannot go on).
    restart_window_s : float, default=30.0
    exit_grace_s : float, default=0.5
        How long a child may take to stop once its parent died.

    Attributes
    ----------
    endpoints : dict or None
        The hub's endpoints, once started.
    ring : dict or None
        What the source reported: ``ring`` (name), ``channels``, ``rate_hz``, ``capacity``.
    hub_seed : dict or None
        Counters a restarted hub starts from (the owner updates them from the hub's stats).
    """

    def __init__(self, *, start_timeout_s: float = 60.0, max_restarts: int = 5,
                 restart_window_s: float = 30.0, exit_grace_s: float = 0.5) -> None:
        self._ctx = multiprocessing.get_context("forkserver")
        # children fork from a clean server that has imported the runtime once (a restart
        # then takes milliseconds, not the seconds of importing scikit-learn again)
        self._ctx.set_forkserver_preload(["feeler.runtime._forkserver"])
        self._stop = self._ctx.Event()
        # the lifeline: children watch the read end; the write end closes when we die
        self._lifeline_r, self._lifeline_w = self._ctx.Pipe(duplex=False)
        self._children: dict[str, _Child] = {}
        self.start_timeout_s = start_timeout_s
        self.max_restarts = max_restarts
        self.restart_window_s = restart_window_s
        self.exit_grace_s = exit_grace_s
        self.endpoints: dict | None = None
        self.ring: dict | None = None
        self.hub_seed: dict | None = None
        self._hub_config: HubConfig | None = None
        self._ipc_dir: str | None = None
        self.stopping = False

    @property
    def restarts(self) -> int:
        """Restarts of every child but the hub."""
        return sum(c.restarts for c in self._children.values() if c.name != "hub")

    @property
    def hub_restarts(self) -> int:
        c = self._children.get("hub")
        return c.restarts if c is not None else 0

    def _spawn(self, child: _Child) -> None:
        reader, writer = self._ctx.Pipe(duplex=False)
        ctx = ChildContext(self._stop, self._lifeline_r, writer, exit_grace_s=self.exit_grace_s)
        p = self._ctx.Process(target=run_child, args=(child.target, child.args, ctx),
                              name=f"feeler-{child.name}", daemon=True)
        p.start()
        writer.close()
        if child.conn is not None:
            child.conn.close()
        child.process, child.conn = p, reader

    def start(self, name: str, target: Callable, args: tuple = (), *,
              restart: bool = False) -> multiprocessing.process.BaseProcess:
        """Start ``target(*args, ctx)`` as child ``name`` (restarted if it dies and
        ``restart``); ``ctx`` is its :class:`~feeler.runtime.child.ChildContext`."""
        if name in self._children:
            raise ParameterError(f"a child named {name!r} is already running")
        child = _Child(name, target, tuple(args), restart)
        self._children[name] = child
        self._spawn(child)
        return child.process

    def _reply(self, child: _Child) -> dict:
        """The first message of a child just spawned (its start-up reply)."""
        deadline = time.monotonic() + self.start_timeout_s
        while not child.conn.poll(0.05):
            if not child.process.is_alive() and not child.conn.poll(0.05):
                raise FeelerError(f"{child.name} exited while starting (exit code "
                                  f"{child.process.exitcode})")
            if time.monotonic() > deadline:
                raise FeelerError(f"{child.name} did not start within "
                                  f"{self.start_timeout_s:g} s")
        try:
            msg = child.conn.recv()
        except EOFError:
            child.process.join(1.0)
            raise FeelerError(f"{child.name} exited while starting (exit code "
                              f"{child.process.exitcode})") from None
        if "error" in msg:
            child.error = msg["error"]
            raise ParameterError(f"{child.name} failed to start: {msg['error']}")
        return msg

    def start_reporting(self, name: str, target: Callable, args: tuple = (), *,
                        restart: bool = False) -> dict:
        """Start a child that replies once it is ready (``ctx.send``); returns the reply.
        ParameterError with the child's reason if it fails to start."""
        self.start(name, target, args, restart=restart)
        return self._reply(self._children[name])

    def start_hub(self, config: HubConfig | None = None) -> dict:
        """Start the hub; returns (and keeps) its endpoints. A hub that dies is restarted on
        the same endpoints. Its private ``ipc://`` directory (the default) belongs to the
        supervisor, which removes it on :meth:`stop`."""
        cfg = config or HubConfig()
        if cfg.host is None and cfg.ipc_dir is None:
            self._ipc_dir = tempfile.mkdtemp(prefix="feeler-hub-", dir=runtime_dir())
            cfg = dataclasses.replace(cfg, ipc_dir=self._ipc_dir)
        self.endpoints = self.start_reporting("hub", hub_main, (cfg, None), restart=True)
        self._hub_config = cfg.pinned(self.endpoints)
        return self.endpoints

    def start_source(self, spec: SourceSpec) -> dict:
        """Start the source (after the hub, to report to it); returns the ring's description."""
        self.ring = self.start_reporting("source", source_main, (spec, self.endpoints))
        return self.ring

    def start_worker(self, name: str, model_path: str, *, period_s: float = 0.1,
                     stale_s: float = 1.0, smooth_switch_rate: float | None = None,
                     paced: bool = True) -> multiprocessing.process.BaseProcess:
        """Start a classifier worker on the ring; restarted if it dies."""
        if self.ring is None or self.endpoints is None:
            raise ParameterError("start the hub and the source before a worker")
        cfg = WorkerConfig(ring=self.ring["ring"], endpoints=self.endpoints,
                           model_path=str(model_path), period_s=period_s, name=name,
                           stale_s=stale_s, smooth_switch_rate=smooth_switch_rate, paced=paced)
        return self.start(name, worker_main, (cfg,), restart=True)

    def process(self, name: str) -> multiprocessing.process.BaseProcess:
        return self._children[name].process

    def failure(self, name: str) -> str:
        """Why child ``name`` is down: its own last word, or its exit status."""
        c = self._children[name]
        self._drain(c)
        if c.error:
            return c.error
        code = c.process.exitcode if c.process is not None else None
        if code is not None and code < 0:
            return f"killed by signal {-code}"
        return f"exited with status {code}"

    def _drain(self, c: _Child) -> None:
        if c.gave_up:  # its reason is final
            return
        with contextlib.suppress(EOFError, OSError):
            while c.conn is not None and c.conn.poll(0):
                msg = c.conn.recv()
                if isinstance(msg, dict) and "error" in msg:
                    c.error = str(msg["error"])

    def _keeps_dying(self, c: _Child) -> bool:
        now = time.monotonic()
        c.deaths.append(now)
        while c.deaths and c.deaths[0] < now - self.restart_window_s:
            c.deaths.popleft()
        return len(c.deaths) > self.max_restarts

    def _restart(self, c: _Child) -> bool:
        """Start ``c`` again; False if it cannot be (it stays down, :meth:`failure` says why)."""
        why = self.failure(c.name)
        if self._keeps_dying(c):
            c.error = (f"{c.name} keeps dying ({len(c.deaths)} times within "
                       f"{self.restart_window_s:g} s; last: {why})")
            return False
        logger.warning("%s died (%s); restarting it", c.name, why)
        c.restarts += 1
        c.error = None
        c.process.close()
        if c.name == "hub":
            c.args = (self._hub_config, {**(self.hub_seed or {}), "restarts": c.restarts})
            self._spawn(c)
            try:
                self._reply(c)
            except FeelerError as exc:
                c.error = f"the hub died ({why}) and could not be restarted: {exc}"
                return False
            return True
        self._spawn(c)
        return True

    def check(self) -> list[str]:
        """Restart dead restartable children; returns the names of children that are down
        and stay down (exited on their own, kept dying, or not restartable)."""
        down = []
        for c in self._children.values():
            if c.gave_up:
                down.append(c.name)
                continue
            self._drain(c)
            p = c.process
            if p is None or p.is_alive():
                continue
            if (c.restart and not c.gave_up and not self.stopping
                    and p.exitcode not in (0, None)):
                if self._restart(c):
                    continue
                c.gave_up = True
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
            if c.conn is not None:
                c.conn.close()
                c.conn = None
        if self.ring is not None:
            with contextlib.suppress(OSError):
                if discard_segment(self.ring["ring"]):
                    logger.warning("ring %s was left behind by its writer; removed",
                                   self.ring["ring"])
        for end in (self._lifeline_w, self._lifeline_r):
            end.close()
        if self._ipc_dir is not None:
            shutil.rmtree(self._ipc_dir, ignore_errors=True)

    def __enter__(self) -> Supervisor:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
