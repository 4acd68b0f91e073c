"""The Foxglove WebSocket server on loopback: a real WebSocket client (``websockets``) speaks
the Foxglove protocol to the SDK's server, checks the advertised channels and decodes a
message of every schema. Bounded in time; the server and the ``feeler live`` process are
gone afterwards."""

from __future__ import annotations

import base64
import contextlib
import json
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from feeler.foxglove import TOPICS, ServerSink, publish_belief, publish_event, publish_poses
from feeler.foxglove.publish import (
    publish_gaussians,
    publish_probabilities,
    publish_scene,
    publish_texture_map,
    publish_whiskers,
)
from feeler.world import make_arena

PROTOCOL = "foxglove.sdk.v1"  # the SDK server's subprotocol (formerly foxglove.websocket.v1)


def _connect(port: int, timeout_s: float = 10.0):
    from websockets.sync.client import connect

    return connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTOCOL], open_timeout=timeout_s,
                   close_timeout=2)


def _advertised(ws, want: set[str], timeout_s: float = 10.0) -> dict[str, dict]:
    """``topic -> channel`` from the server's advertise messages, until ``want`` are all in."""
    channels: dict[str, dict] = {}
    deadline = time.monotonic() + timeout_s
    while not want <= set(channels) and time.monotonic() < deadline:
        msg = ws.recv(timeout=max(0.01, deadline - time.monotonic()))
        if isinstance(msg, str):
            d = json.loads(msg)
            if d["op"] == "advertise":
                channels.update({c["topic"]: c for c in d["channels"]})
    return channels


def _subscribe(ws, channels: dict[str, dict]) -> dict[int, dict]:
    subs = {i: c for i, c in enumerate(channels.values(), start=1)}
    ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": i, "channelId": c["id"]} for i, c in subs.items()]}))
    return subs


def _receive(ws, subs: dict[int, dict], want: set[str], timeout_s: float, tick=None
             ) -> dict[str, list[bytes]]:
    """Message payloads by topic (binary opcode 1: subscription id, timestamp, payload)."""
    got: dict[str, list[bytes]] = {}
    deadline = time.monotonic() + timeout_s
    while not want <= set(got) and time.monotonic() < deadline:
        if tick is not None:
            tick()
        try:
            msg = ws.recv(timeout=0.1)
        except TimeoutError:
            continue
        if isinstance(msg, bytes) and msg[0] == 0x01:
            sub_id, _ts = struct.unpack_from("<IQ", msg, 1)
            got.setdefault(subs[sub_id]["topic"], []).append(msg[13:])
    return got


def _decoded(channel: dict, payload: bytes, decode):
    if channel["encoding"] == "json":
        return json.loads(payload)
    assert channel["encoding"] == "protobuf" and channel["schemaEncoding"] == "protobuf"
    base64.b64decode(channel["schema"])  # a FileDescriptorSet, as the protocol sends it
    return decode(channel["schemaName"], payload)


def _rings() -> set[str]:
    return {p.name for p in Path("/dev/shm").glob("feeler_ring_*")}


def _orphan_rings(before: set[str]) -> set[str]:
    """Ring segments made since ``before`` whose creator (``feeler_ring_<pid>_...``) is gone:
    left behind. Rings of processes still running (others' on a shared machine) are not."""
    def alive(name: str) -> bool:
        try:
            os.kill(int(name.split("_")[2]), 0)
        except ProcessLookupError:
            return False
        except (PermissionError, ValueError, IndexError):
            return True
        return True

    return {n for n in _rings() - before if not alive(n)}


def _port_free(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) != 0


def test_the_server_advertises_every_topic_and_sends_each_schema(decode):
    from feeler.sim.tactile import CRUNCHBOT_LAYOUT

    arena = make_arena(rng=np.random.default_rng(0))

    class Particles:
        particles_ = np.array([[1.0, 1.0, 0.0], [1.2, 0.8, 0.5]])
        weights_ = np.array([0.5, 0.5])

    class Grid:
        belief_ = np.ones((2, 3, 4), dtype=np.float32) / 24

        class tables:
            cell_m, origin_xy_m = 0.5, (0.0, 0.0)

    class Hypotheses:
        hypotheses_ = ((np.log(0.25), np.array([1.0, 1.0, 0.0]), np.diag([0.01, 0.04, 0.1])),
                       (np.log(0.75), np.array([2.0, 1.0, 1.0]), np.diag([0.04, 0.01, 0.1])))

    with ServerSink(0) as server:
        port = server.port
        assert port > 0 and server.host == "127.0.0.1"

        def tick():  # the same round of messages, until the client has one of each
            t = time.time_ns()
            publish_scene(server, arena.world, t)
            publish_poses(server, t, truth=(1.0, 1.0, 0.1), belief=(1.1, 0.9, 0.2))
            publish_whiskers(server, t, CRUNCHBOT_LAYOUT, distance_m=[np.nan, 0.1, np.nan,
                                                                       np.nan])
            publish_belief(server, t, Particles())
            publish_belief(server, t, Grid())
            publish_gaussians(server, t, Hypotheses())
            publish_probabilities(server, t, ["vinyl", "rough"], [0.0, -1.0])
            publish_event(server, t, "hello")
            publish_texture_map(server, t, np.full((2, 2, 3), 1 / 3), 0.5, ("a", "b", "c"))

        with _connect(port) as ws:
            channels = _advertised(ws, set(TOPICS))
            assert set(channels) == set(TOPICS)
            for topic, kind in TOPICS.items():
                want = "feeler.Probabilities" if kind == "json" else f"foxglove.{kind}"
                assert channels[topic]["schemaName"] == want
            subs = _subscribe(ws, channels)
            got = _receive(ws, subs, set(TOPICS), 15.0, tick)
        assert set(got) == set(TOPICS), f"no message on {set(TOPICS) - set(got)}"
        decoded = {t: _decoded(channels[t], got[t][0], decode) for t in TOPICS}
    assert decoded["/pose/truth"].pose.position.x == 1.0
    assert decoded["/pose/belief"].pose.position.x == 1.1
    assert {t.child_frame_id for t in decoded["/tf"].transforms} == {"robot", "belief"}
    assert len(np.frombuffer(decoded["/belief/particles"].data, "<f4")) == 10
    assert decoded["/belief/grid"].column_count == 4
    heavy = decoded["/belief/gaussians"].entities[0]
    assert heavy.texts[0].text.startswith("w 0.75") and heavy.spheres[0].pose.position.x == 2.0
    assert decoded["/texture/probabilities"]["label"] == "vinyl"
    assert decoded["/log"].message == "hello"
    assert any(e.id == "terrain/vinyl" for e in decoded["/scene"].entities)
    assert _port_free(port)  # stopped: nothing listens any more


def test_a_port_in_use_is_refused_with_a_clear_error():
    from feeler.errors import ParameterError

    with ServerSink(0) as server, pytest.raises(ParameterError,
                                                match=f"cannot serve Foxglove on 127.0.0.1:"
                                                      f"{server.port}"):
        ServerSink(server.port)
    with pytest.raises(ParameterError, match=r"port must be an integer 0\.\.65535"):
        ServerSink(70000)


@contextlib.contextmanager
def _live_process(argv: list[str]):
    """``feeler live ARGV`` in its own process; killed on the way out if still running."""
    proc = subprocess.Popen([sys.executable, "-m", "feeler.cli.main", "live", *argv],
                            stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def _printed_port(proc, timeout_s: float = 60.0) -> int | None:
    """The port of the ``Foxglove WebSocket: ws://127.0.0.1:PORT`` line on stderr."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            return None
        if line.startswith("Foxglove WebSocket: ws://127.0.0.1:"):
            return int(line.rsplit(":", 1)[1])
    return None


def test_feeler_live_serves_its_run_to_a_foxglove_client(tmp_path, decode):
    """``feeler live --localize particle --foxglove 0``: the client sees the arena, the
    belief, the whiskers and the texture probabilities; SIGINT ends the run cleanly (exit
    status 130, ``feeler: interrupted``, the summary written)."""
    rings_before = _rings()
    out = tmp_path / "s.json"
    want = {"/scene", "/tf", "/pose/belief", "/whiskers", "/texture/probabilities"}
    with _live_process(["--localize", "particle", "--seconds", "60", "--foxglove", "0",
                        "--quiet", "--json", str(out)]) as proc:
        port = _printed_port(proc)
        assert port is not None, "feeler live printed no Foxglove address"
        with _connect(port) as ws:
            channels = _advertised(ws, set(TOPICS))
            assert set(channels) == set(TOPICS)
            got = _receive(ws, _subscribe(ws, {t: channels[t] for t in want}), want, 60.0)
        proc.send_signal(signal.SIGINT)
        err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130 and err.strip().endswith("feeler: interrupted"), err
    assert set(got) == want, f"no message on {want - set(got)}"
    belief = _decoded(channels["/pose/belief"], got["/pose/belief"][-1], decode)
    assert belief.frame_id == "world" and np.isfinite(belief.pose.position.x)
    p = _decoded(channels["/texture/probabilities"], got["/texture/probabilities"][-1], decode)
    assert sum(p["probabilities"]) == pytest.approx(1.0)
    assert set(p["classes"]) == {"vinyl", "smooth_carpet", "rough_carpet"}
    scene = _decoded(channels["/scene"], got["/scene"][0], decode)
    assert {e.id for e in scene.entities} >= {"terrain/vinyl", "walls", "obstacles"}
    summary = json.loads(out.read_text())
    assert summary["localizations"] > 0 and summary["status"] == "interrupted"
    assert _port_free(port)
    assert not _orphan_rings(rings_before)
