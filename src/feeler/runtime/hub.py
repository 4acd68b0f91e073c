"""The result hub: a pyzmq service for results, odometry and queries (CrunchBot's Pyro server).

Three sockets:

- ``input`` (PULL): workers push class log-likelihoods, the base pushes differential odometry,
  anyone may push a message of another topic;
- ``publish`` (PUB): every accepted input is re-published under its topic, for recorders,
  status lines and other subscribers;
- ``query`` (ROUTER, for REQ or DEALER clients): ``odometry`` (the motion since *this*
  consumer's previous request, composed in SE(2) by
  :class:`~feeler.runtime.odometry.OdometryIntegrator`), ``latest`` (the newest message of a
  topic: observations are simply the latest), ``stats`` and ``ping``.

Where it listens (:class:`HubConfig`): by default on ``ipc://`` sockets in a directory only
the user who started it can enter (mode 0700, under ``$XDG_RUNTIME_DIR`` or the temporary
directory), so no other user of the machine can connect; ``host`` puts it on TCP instead: a
loopback address (any local user can then connect), or another address only with
``allow_remote`` and a CURVE key directory (:mod:`feeler.runtime.access`): every peer must then
hold a key the directory authorises.

Every message is a msgpack map with a version field, ``{"v": 1, "topic": ..., "data": {...}}``
(never pickle), validated against its topic's schema (:mod:`feeler.runtime.schema`: types,
finiteness, physical bounds) before it touches state. A message that does not decode, has
another version, breaks its schema or would grow a table past its cap is counted in
``bad_messages`` (and per kind in ``bad_by_kind``), logged at WARNING at most once per kind
every :data:`WARN_EVERY_S`, and dropped; a bad query gets an error reply. Nothing a peer sends
can stop the hub, and its state is bounded: at most :data:`MAX_TOPICS` topics, at most
:data:`MAX_CONSUMERS` odometry consumers (the least recently used is evicted), messages of at
most :data:`~feeler.runtime.schema.MAX_MESSAGE_BYTES`; the stats reply always fits.
"""

from __future__ import annotations

import ipaddress
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import msgpack
import numpy as np
import zmq

from feeler.errors import FeelerError, ParameterError
from feeler.runtime.access import client_security, server_security
from feeler.runtime.odometry import OdometryIntegrator
from feeler.runtime.schema import BAD_KINDS, MAX_MESSAGE_BYTES, BadMessage, check_message

__all__ = [
    "MAX_CONSUMERS",
    "MAX_TOPICS",
    "PROTOCOL_VERSION",
    "BadMessage",
    "Hub",
    "HubClient",
    "HubConfig",
    "HubEndpoints",
    "HubTimeout",
    "Subscriber",
    "decode",
    "encode",
    "runtime_dir",
]

logger = logging.getLogger(__name__)

PROTOCOL_VERSION = 1
MAX_TOPICS = 32
"""Most topics the hub keeps a latest message of (further topics are refused)."""
MAX_CONSUMERS = 64
"""Most odometry consumers tracked; a new one evicts the least recently used."""
MAX_CONSUMER_NAME = 64
"""Longest consumer name, characters."""
WARN_EVERY_S = 10.0
"""A kind of bad message is logged at WARNING at most once per this many seconds."""
_ODOMETRY_KEYS = ("dx_m", "dy_m", "dtheta_rad")
_NAMES = ("query", "input", "publish")


class HubTimeout(FeelerError):
    """The hub did not answer a request in time."""


def encode(obj: dict[str, Any]) -> bytes:
    """msgpack bytes of a message map (adds the version field)."""
    return msgpack.packb({"v": PROTOCOL_VERSION, **obj}, use_bin_type=True)


def decode(raw: bytes) -> dict[str, Any]:
    """A message map from msgpack bytes; :class:`BadMessage` if it is not a version-1 map."""
    if len(raw) > MAX_MESSAGE_BYTES:
        raise BadMessage("size", f"message of {len(raw)} bytes exceeds {MAX_MESSAGE_BYTES}")
    try:
        msg = msgpack.unpackb(raw, raw=False, strict_map_key=True, use_list=True)
    except Exception as exc:  # msgpack raises several types for garbage
        raise BadMessage("decode", f"not msgpack ({type(exc).__name__})") from None
    if not isinstance(msg, dict):
        raise BadMessage("decode", f"expected a map, got {type(msg).__name__}")
    if msg.get("v") != PROTOCOL_VERSION:
        raise BadMessage("version", f"expected version {PROTOCOL_VERSION}, got "
                         f"{str(msg.get('v'))[:40]!r}")
    return msg


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def runtime_dir() -> Path:
    """Where private run directories go: ``$XDG_RUNTIME_DIR`` if it is a directory owned by
    this user with mode 0700, else the temporary directory."""
    xdg = os.environ.get("XDG_RUNTIME_DIR")
    if xdg:
        try:
            st = os.stat(xdg)
            if st.st_uid == os.getuid() and st.st_mode & 0o077 == 0:
                return Path(xdg)
        except OSError:
            pass
    return Path(tempfile.gettempdir())


@dataclass(frozen=True)
class HubEndpoints:
    """The hub's three addresses (``ipc://path`` or ``tcp://host:port``); when it
    authenticates, the server's public CURVE key and the key directory clients use."""

    query: str
    input: str
    publish: str
    server_key: str | None = None
    keys: str | None = None

    def as_dict(self) -> dict[str, str]:
        d = {"query": self.query, "input": self.input, "publish": self.publish}
        if self.server_key is not None:
            d.update(server_key=self.server_key, keys=self.keys)
        return d


@dataclass(frozen=True)
class HubConfig:
    """Where the hub listens.

    Parameters
    ----------
    host : str, optional
        None (the default): ``ipc://`` sockets in ``ipc_dir``. Otherwise TCP on this
        address: a loopback address, or any other only with ``allow_remote=True`` and
        ``keys``.
    ipc_dir : str, optional
        A directory for the ``ipc://`` sockets; default a new one (mode 0700) under
        :func:`runtime_dir`, removed by :meth:`Hub.close`.
    allow_remote : bool, default=False
    keys : str, optional
        A CURVE key directory (:func:`feeler.runtime.access.make_keys`); required for a
        non-loopback host: every peer then authenticates.
    query_port, input_port, publish_port : int, default=0
        TCP ports; 0 picks a free port.
    """

    host: str | None = None
    ipc_dir: str | None = None
    allow_remote: bool = False
    keys: str | None = None
    query_port: int = 0
    input_port: int = 0
    publish_port: int = 0

    def __post_init__(self) -> None:
        if self.host is not None:
            if not isinstance(self.host, str) or not self.host:
                raise ParameterError(f"host must be an address, got {self.host!r}")
            if not _is_loopback(self.host):
                if not self.allow_remote:
                    raise ParameterError(
                        f"host {self.host!r} is not a loopback address; binding the hub to "
                        "other interfaces exposes it to the network: pass allow_remote=True "
                        "(--allow-remote) and a CURVE key directory (--keys) to do so")
                if self.keys is None:
                    raise ParameterError(
                        f"host {self.host!r} is not a loopback address: the hub then needs a "
                        "CURVE key directory (--keys DIR, made by 'feeler live --make-keys DIR') so "
                        "that only peers holding a key can connect")
        for k in ("query_port", "input_port", "publish_port"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 65535:
                raise ParameterError(f"{k} must be an integer in 0..65535, got {v!r}")

    def pinned(self, endpoints: dict) -> HubConfig:
        """This configuration bound to the addresses a hub made from it got (a restarted hub
        listens where clients already connect)."""
        if self.host is None:
            return replace(self, ipc_dir=str(Path(endpoints["query"][len("ipc://"):]).parent))
        ports = {f"{n}_port": int(endpoints[n].rsplit(":", 1)[1]) for n in _NAMES}
        return replace(self, **ports)


def _bind(sock: zmq.Socket, host: str, port: int) -> str:
    h = f"[{host}]" if ":" in host else host
    if port:
        sock.bind(f"tcp://{h}:{port}")
    else:
        port = sock.bind_to_random_port(f"tcp://{h}")
    return f"tcp://{h}:{port}"


def _bind_ipc(sock: zmq.Socket, directory: Path, name: str) -> str:
    path = directory / name
    if path.is_socket():  # left by a hub that died: ours to reuse (the directory is private)
        path.unlink()
    sock.bind(f"ipc://{path}")
    return f"ipc://{path}"


class _Warnings:
    """Log a kind of bad message at WARNING at most once every ``every_s`` seconds."""

    def __init__(self, every_s: float = WARN_EVERY_S) -> None:
        self.every_s = every_s
        self._last: dict[str, float] = {}
        self._quiet: dict[str, int] = {}

    def __call__(self, kind: str, detail: str) -> None:
        now = time.monotonic()
        if now - self._last.get(kind, -self.every_s) >= self.every_s:
            more = self._quiet.pop(kind, 0)
            logger.warning("hub dropped a bad message (%s): %s%s", kind, detail,
                           f" ({more} more of this kind since the last warning)" if more else "")
            self._last[kind] = now
        else:
            self._quiet[kind] = self._quiet.get(kind, 0) + 1


class Hub:
    """The hub's sockets and state; :meth:`serve` runs it (in its own process or thread).

    Parameters
    ----------
    config : HubConfig, optional
    seed : dict, optional
        Counters to start from (``bad_messages``, ``bad_by_kind``, ``received``,
        ``restarts``): a restarted hub carries on its predecessor's.

    Attributes
    ----------
    endpoints : HubEndpoints
    bad_messages : int
    bad_by_kind : dict of str to int
    received : dict of str to int
        Accepted input messages per topic.
    odometry : OdometryIntegrator
    restarts : int
        How many hubs came before this one in the run.
    """

    def __init__(self, config: HubConfig | None = None, *, seed: dict | None = None) -> None:
        cfg = config or HubConfig()
        self.config = cfg
        self._own_dir: Path | None = None
        self._auth = None
        self._ctx = zmq.Context()
        try:
            self._open(cfg)
        except BaseException:
            self.close()
            raise
        self._poller = zmq.Poller()
        self._poller.register(self._query, zmq.POLLIN)
        self._poller.register(self._input, zmq.POLLIN)
        self.bad_messages = 0
        self.bad_by_kind = dict.fromkeys(BAD_KINDS, 0)
        self.received: dict[str, int] = {}
        self.restarts = 0
        if seed:
            self._seed(seed)
        self.odometry = OdometryIntegrator(max_consumers=MAX_CONSUMERS)
        self._latest: dict[str, dict[str, Any]] = {}
        self._warn = _Warnings()
        self._closed = False
        self.started_ns = time.monotonic_ns()

    def _open(self, cfg: HubConfig) -> None:
        self._query = self._ctx.socket(zmq.ROUTER)
        self._input = self._ctx.socket(zmq.PULL)
        self._pub = self._ctx.socket(zmq.PUB)
        server_key, self._auth = server_security(self._ctx, (self._query, self._input,
                                                              self._pub), cfg)
        for sock in (self._query, self._input, self._pub):
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.MAXMSGSIZE, MAX_MESSAGE_BYTES)
        self._input.setsockopt(zmq.RCVHWM, 1000)
        self._pub.setsockopt(zmq.SNDHWM, 10_000)
        socks = (self._query, self._input, self._pub)
        if cfg.host is None:
            if cfg.ipc_dir is None:
                self._own_dir = Path(tempfile.mkdtemp(prefix="feeler-hub-", dir=runtime_dir()))
            d = self._own_dir or Path(cfg.ipc_dir)
            addr = [_bind_ipc(sock, d, name) for sock, name in zip(socks, _NAMES, strict=True)]
        else:
            addr = [_bind(sock, cfg.host, getattr(cfg, f"{name}_port"))
                    for sock, name in zip(socks, _NAMES, strict=True)]
        self.endpoints = HubEndpoints(*addr, server_key=server_key,
                                      keys=cfg.keys if server_key else None)

    def _seed(self, seed: dict) -> None:
        def count(v: Any) -> int:
            return v if isinstance(v, int) and not isinstance(v, bool) and v >= 0 else 0

        self.bad_messages = count(seed.get("bad_messages"))
        kinds = seed.get("bad_by_kind") if isinstance(seed.get("bad_by_kind"), dict) else {}
        self.bad_by_kind.update({k: count(kinds.get(k)) for k in BAD_KINDS})
        got = seed.get("received") if isinstance(seed.get("received"), dict) else {}
        self.received = {k: count(v) for k, v in list(got.items())[:MAX_TOPICS]
                         if isinstance(k, str)}
        self.restarts = count(seed.get("restarts"))

    # -- handling ----------------------------------------------------------------------------

    def _bad(self, exc: BadMessage) -> None:
        self.bad_messages += 1
        self.bad_by_kind[exc.kind] += 1
        self._warn(exc.kind, exc.detail)

    def handle_input(self, raw: bytes) -> None:
        """Accept (store, integrate, re-publish) or count and drop one input message."""
        try:
            msg = decode(raw)
            topic, data = check_message(msg)
            if topic not in self._latest and len(self._latest) >= MAX_TOPICS:
                raise BadMessage("cap", f"topic {topic!r} refused: the hub already keeps "
                                 f"{MAX_TOPICS} topics")
        except BadMessage as exc:
            self._bad(exc)
            return
        if topic == "odometry":
            self.odometry.add(np.array([data[k] for k in _ODOMETRY_KEYS], dtype=float))
        self._latest[topic] = msg
        self.received[topic] = self.received.get(topic, 0) + 1
        self._pub.send_multipart([topic.encode(), raw], copy=False)

    def stats(self) -> dict[str, Any]:
        """Counters; bounded in size by the caps (it always fits one message)."""
        return {"bad_messages": self.bad_messages, "bad_by_kind": dict(self.bad_by_kind),
                "received": dict(self.received), "odometry_updates": self.odometry.updates,
                "consumers": self.odometry.consumers, "restarts": self.restarts,
                "uptime_s": (time.monotonic_ns() - self.started_ns) * 1e-9}

    def handle_query(self, raw: bytes) -> bytes:
        """The reply to one query."""
        try:
            msg = decode(raw)
            op = msg.get("op")
            if op == "ping":
                return encode({"ok": True})
            if op == "odometry":
                consumer = msg.get("consumer")
                if (not isinstance(consumer, str) or not consumer
                        or len(consumer) > MAX_CONSUMER_NAME):
                    raise BadMessage("query", f"odometry needs a consumer name of 1 to "
                                     f"{MAX_CONSUMER_NAME} characters, got "
                                     f"{str(consumer)[:40]!r}")
                motion = self.odometry.take(consumer)
                return encode({"ok": True, "motion": motion.tolist(),
                               "updates": self.odometry.updates})
            if op == "latest":
                topic = msg.get("topic")
                if not isinstance(topic, str):
                    raise BadMessage("query", f"latest needs a topic, got {str(topic)[:40]!r}")
                return encode({"ok": True, "message": self._latest.get(topic)})
            if op == "stats":
                return encode({"ok": True, "stats": self.stats()})
            raise BadMessage("query", f"unknown op {str(op)[:40]!r}; valid: ping, odometry, "
                             "latest, stats")
        except BadMessage as exc:
            self._bad(exc)
            return encode({"ok": False, "error": str(exc)})

    def poll_once(self, timeout_ms: int = 50) -> int:
        """Handle what arrived within ``timeout_ms``; returns the messages handled."""
        n = 0
        for sock, _ in self._poller.poll(timeout_ms):
            if sock is self._input:
                while n < 10_000:
                    try:
                        frames = self._input.recv_multipart(zmq.NOBLOCK)
                    except zmq.Again:
                        break
                    n += 1
                    if len(frames) != 1:
                        self._bad(BadMessage("frames", f"input of {len(frames)} frames"))
                        continue
                    self.handle_input(frames[0])
            else:
                while n < 10_000:
                    try:
                        frames = self._query.recv_multipart(zmq.NOBLOCK)
                    except zmq.Again:
                        break
                    n += 1
                    # REQ peers send [identity, b"", body]; DEALER peers [identity, body]
                    if len(frames) == 3 and frames[1] == b"":
                        head, body = frames[:2], frames[2]
                    elif len(frames) == 2:
                        head, body = frames[:1], frames[1]
                    else:
                        self._bad(BadMessage("frames", f"query of {len(frames)} frames"))
                        continue
                    try:
                        self._query.send_multipart([*head, self.handle_query(body)],
                                                   zmq.NOBLOCK)
                    except zmq.Again:  # a peer that does not read its replies: drop them
                        pass
        return n

    def serve(self, should_stop: Callable[[], bool], *, poll_ms: int = 50) -> None:
        """Run until ``should_stop()`` is true (checked at least every ``poll_ms``)."""
        while not should_stop():
            self.poll_once(poll_ms)

    def close(self) -> None:
        if not getattr(self, "_closed", False):
            self._closed = True
            if self._auth is not None:
                self._auth.stop()
            self._ctx.destroy(linger=0)
            if self._own_dir is not None:
                shutil.rmtree(self._own_dir, ignore_errors=True)

    def __enter__(self) -> Hub:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class HubClient:
    """Push messages to a hub and query it (one per thread; sockets are not thread-safe).

    Parameters
    ----------
    endpoints : HubEndpoints or dict
    timeout_s : float, default=2.0
        How long a query waits for its reply before :class:`HubTimeout`.
    """

    def __init__(self, endpoints: HubEndpoints | dict, *, timeout_s: float = 2.0) -> None:
        ep = endpoints if isinstance(endpoints, HubEndpoints) else HubEndpoints(**endpoints)
        self.endpoints = ep
        self.timeout_ms = int(1000 * timeout_s)
        self.dropped = 0
        self._ctx = zmq.Context()
        self._push = self._ctx.socket(zmq.PUSH)
        client_security(self._push, ep)
        self._push.setsockopt(zmq.LINGER, 500)
        self._push.setsockopt(zmq.SNDHWM, 10_000)
        self._push.connect(ep.input)
        self._req = self._new_req()

    def _new_req(self) -> zmq.Socket:
        s = self._ctx.socket(zmq.REQ)
        client_security(s, self.endpoints)
        s.setsockopt(zmq.LINGER, 0)
        s.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        s.setsockopt(zmq.SNDTIMEO, self.timeout_ms)
        s.connect(self.endpoints.query)
        return s

    def publish(self, topic: str, data: dict[str, Any], **extra: Any) -> bool:
        """Push ``{"topic": topic, "data": data, **extra}`` to the hub (no reply).

        Never blocks: with the hub gone and the queue full the message is dropped, counted in
        :attr:`dropped`, and False returned.
        """
        try:
            self._push.send(encode({"topic": topic, "data": data, **extra}), zmq.NOBLOCK)
        except zmq.Again:
            self.dropped += 1
            return False
        return True

    def send_odometry(self, dx_m: float, dy_m: float, dtheta_rad: float, **extra: Any) -> None:
        """Push one differential motion (in the base's frame at its previous report)."""
        self.publish("odometry", {"dx_m": float(dx_m), "dy_m": float(dy_m),
                                  "dtheta_rad": float(dtheta_rad), **extra})

    def request(self, op: str, **fields: Any) -> dict[str, Any]:
        """One query; the reply map. Raises HubTimeout, or FeelerError on an error reply."""
        try:
            self._req.send(encode({"op": op, **fields}))
            reply = decode(self._req.recv())
        except zmq.Again:
            self._req.close()
            self._req = self._new_req()  # a REQ socket that missed its reply is stuck
            raise HubTimeout(
                f"no reply from the hub at {self.endpoints.query} within "
                f"{self.timeout_ms} ms (op {op!r})") from None
        if not reply.get("ok"):
            raise FeelerError(f"hub refused {op!r}: {reply.get('error')}")
        return reply

    def odometry_since(self, consumer: str) -> np.ndarray:
        """``[dx_m, dy_m, dtheta_rad]`` since ``consumer``'s previous request."""
        return np.array(self.request("odometry", consumer=consumer)["motion"], dtype=float)

    def latest(self, topic: str) -> dict[str, Any] | None:
        """The newest message of ``topic`` the hub accepted, or None."""
        return self.request("latest", topic=topic)["message"]

    def stats(self) -> dict[str, Any]:
        return self.request("stats")["stats"]

    def close(self) -> None:
        self._ctx.destroy(linger=500)

    def __enter__(self) -> HubClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Subscriber:
    """Receive the hub's re-published messages of some topics.

    Parameters
    ----------
    endpoints : HubEndpoints or dict
    topics : sequence of str, optional
        Default every topic.
    """

    def __init__(self, endpoints: HubEndpoints | dict, topics: tuple[str, ...] = ()) -> None:
        ep = endpoints if isinstance(endpoints, HubEndpoints) else HubEndpoints(**endpoints)
        self.bad = 0
        self._ctx = zmq.Context()
        self._sub = self._ctx.socket(zmq.SUB)
        client_security(self._sub, ep)
        self._sub.setsockopt(zmq.LINGER, 0)
        self._sub.setsockopt(zmq.RCVHWM, 100_000)
        for t in topics or ("",):
            self._sub.setsockopt(zmq.SUBSCRIBE, t.encode())
        self._sub.connect(ep.publish)

    def recv(self, timeout_s: float = 0.1) -> tuple[str, dict[str, Any]] | None:
        """The next valid ``(topic, message)``, or None after ``timeout_s``.

        Messages are checked against their topic's schema (as the hub checks its input);
        one that fails is counted in :attr:`bad` and skipped.
        """
        deadline = time.monotonic() + timeout_s
        while self._sub.poll(max(0, int(1000 * (deadline - time.monotonic())))):
            frames = self._sub.recv_multipart()
            try:
                if len(frames) != 2:
                    raise BadMessage("frames", f"{len(frames)} frames")
                msg = decode(frames[1])
                topic, _ = check_message(msg)
            except BadMessage as exc:
                self.bad += 1
                logger.debug("subscriber dropped a bad message: %s", exc)
                continue
            return topic, msg
        return None

    def close(self) -> None:
        self._ctx.destroy(linger=0)

    def __enter__(self) -> Subscriber:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
