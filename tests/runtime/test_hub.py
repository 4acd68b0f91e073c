"""The result hub over real loopback sockets."""

from __future__ import annotations

import os
import pickle
import threading
import time
from pathlib import Path

import msgpack
import numpy as np
import pytest
import zmq

from feeler.errors import FeelerError, ParameterError
from feeler.runtime.hub import (
    Hub,
    HubClient,
    HubConfig,
    HubEndpoints,
    HubTimeout,
    Subscriber,
    encode,
)

from .test_odometry import integrate


@pytest.fixture
def hub():
    h = Hub()
    stop = threading.Event()
    t = threading.Thread(target=h.serve, args=(stop.is_set,), kwargs={"poll_ms": 10})
    t.start()
    yield h
    stop.set()
    t.join(timeout=5)
    assert not t.is_alive()
    h.close()


def result_data(k: int) -> dict:
    """A well-formed result of window ``k`` (200 samples at 2 kHz)."""
    return {"worker": "classifier", "kind": "nb", "classes": ["a", "b"],
            "loglik": [float(-k), -1.0], "label": "a", "start_sample": 200 * k,
            "end_sample": 200 * (k + 1), "start_s": 0.1 * k, "end_s": 0.1 * (k + 1),
            "sample_time_ns": 1, "published_ns": 2, "compute_us": 3.0, "seq": k}


def wait_for(cond, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError("condition not met in time")
        time.sleep(0.005)


def test_listens_on_private_ipc_sockets_by_default_and_refuses_other_hosts_unless_asked():
    with Hub() as h:
        paths = [Path(ep.removeprefix("ipc://")) for ep in h.endpoints.as_dict().values()]
        assert all(ep.startswith("ipc://") for ep in h.endpoints.as_dict().values())
        d = paths[0].parent
        assert {p.parent for p in paths} == {d} and all(p.is_socket() for p in paths)
        assert d.stat().st_mode & 0o777 == 0o700 and d.stat().st_uid == os.getuid()
    assert not d.exists()  # the hub removed its directory
    with Hub(HubConfig(host="127.0.0.1")) as h:
        assert all(ep.startswith("tcp://127.0.0.1:") for ep in h.endpoints.as_dict().values())
    with pytest.raises(ParameterError, match="allow_remote"):
        HubConfig(host="0.0.0.0")
    with pytest.raises(ParameterError, match="not a loopback"):
        HubConfig(host="192.0.2.7")
    with pytest.raises(ParameterError, match="CURVE key directory"):
        HubConfig(host="0.0.0.0", allow_remote=True)
    assert HubConfig(host="0.0.0.0", allow_remote=True, keys="k").allow_remote
    assert HubConfig(host="::1").host == "::1"
    with pytest.raises(ParameterError, match="query_port"):
        HubConfig(query_port=70000)


def test_odometry_is_composed_in_se2_per_consumer(hub, rng):
    deltas = [tuple(d) for d in rng.uniform([-0.02, -0.005, -0.3], [0.05, 0.005, 0.3], (300, 3))]
    with HubClient(hub.endpoints) as base, HubClient(hub.endpoints) as loc:
        for d in deltas[:120]:
            base.send_odometry(*d)
        wait_for(lambda: hub.odometry.updates == 120)
        a1 = loc.odometry_since("filter")
        for d in deltas[120:200]:
            base.send_odometry(*d)
        wait_for(lambda: hub.odometry.updates == 200)
        a2 = loc.odometry_since("filter")
        for d in deltas[200:]:
            base.send_odometry(*d)
        wait_for(lambda: hub.odometry.updates == 300)
        a3 = loc.odometry_since("filter")
        other = loc.odometry_since("logger")
    np.testing.assert_allclose(a1, integrate(deltas[:120]), atol=1e-12)
    np.testing.assert_allclose(a2, integrate(deltas[120:200]), atol=1e-12)
    np.testing.assert_allclose(a3, integrate(deltas[200:]), atol=1e-12)
    np.testing.assert_allclose(other, integrate(deltas), atol=1e-12)
    assert not np.allclose(a2, np.sum(deltas[120:200], axis=0), atol=1e-3)  # not a plain sum


def test_observations_are_the_latest_and_are_republished(hub):
    with HubClient(hub.endpoints) as c, Subscriber(hub.endpoints, ("result",)) as sub:
        assert c.latest("result") is None
        time.sleep(0.2)  # a SUB socket joins late (the slow-joiner of PUB/SUB)
        for k in range(3):
            c.publish("result", result_data(k))
        c.publish("status", {"ok": True})
        wait_for(lambda: hub.received.get("result") == 3)
        assert c.latest("result")["data"]["end_sample"] == 600
        got = [sub.recv(timeout_s=2.0) for _ in range(3)]
        assert [m["data"]["end_sample"] for _, m in got] == [200, 400, 600]
        assert {t for t, _ in got} == {"result"}
        assert sub.recv(timeout_s=0.05) is None  # "status" is not subscribed


def test_malformed_messages_are_counted_and_dropped(hub):
    ctx = zmq.Context()
    push = ctx.socket(zmq.PUSH)
    push.setsockopt(zmq.LINGER, 0)
    push.connect(hub.endpoints.input)
    bad = [
        b"\xc1 not msgpack",
        pickle.dumps({"v": 1, "topic": "result", "data": {}}),
        msgpack.packb([1, 2, 3]),
        msgpack.packb({"v": 2, "topic": "result", "data": {}}),
        encode({"topic": "Bad Topic!", "data": {}}),
        encode({"topic": "result", "data": [1, 2]}),
        encode({"topic": "odometry", "data": {"dx_m": float("nan"), "dy_m": 0, "dtheta_rad": 0}}),
        encode({"topic": "odometry", "data": {"dx_m": 1.0, "dy_m": 0.0}}),
        encode({"topic": "odometry", "data": {"dx_m": True, "dy_m": 0.0, "dtheta_rad": 0.0}}),
    ]
    for raw in bad:
        push.send(raw)
    push.send_multipart([b"two", b"frames"])
    push.send(encode({"topic": "odometry", "data": {"dx_m": 1.0, "dy_m": 0.0, "dtheta_rad": 0.0}}))
    wait_for(lambda: hub.bad_messages == len(bad) + 1 and hub.odometry.updates == 1)
    req = ctx.socket(zmq.REQ)
    req.setsockopt(zmq.RCVTIMEO, 2000)
    req.setsockopt(zmq.LINGER, 0)
    req.connect(hub.endpoints.query)
    req.send(b"garbage")
    reply = msgpack.unpackb(req.recv())
    assert reply["ok"] is False and "not msgpack" in reply["error"]
    ctx.destroy(linger=0)
    with HubClient(hub.endpoints) as c:
        with pytest.raises(FeelerError, match="unknown op"):
            c.request("shutdown")
        with pytest.raises(FeelerError, match="consumer"):
            c.request("odometry")
        stats = c.stats()
    assert stats["bad_messages"] == len(bad) + 4
    assert stats["received"] == {"odometry": 1}
    np.testing.assert_allclose(hub.odometry.total, [1.0, 0.0, 0.0])


def test_a_request_to_no_hub_times_out_and_the_client_recovers():
    with Hub() as h:
        endpoints = h.endpoints
    with HubClient(endpoints, timeout_s=0.2) as c:
        t0 = time.monotonic()
        with pytest.raises(HubTimeout, match="no reply"):
            c.request("ping")
        assert time.monotonic() - t0 < 5.0
        with pytest.raises(HubTimeout):
            c.request("ping")  # the stuck REQ socket was replaced, not left in a bad state


def test_closing_frees_the_ports():
    with Hub(HubConfig(host="127.0.0.1")) as h:
        port = int(h.endpoints.query.rsplit(":", 1)[1])
    with Hub(HubConfig(host="127.0.0.1", query_port=port)) as again:
        assert again.endpoints.query.endswith(f":{port}")


def test_with_curve_keys_only_peers_holding_an_authorised_key_are_answered(tmp_path):
    from feeler.runtime.access import make_keys

    keys = make_keys(tmp_path / "keys")
    assert keys.stat().st_mode & 0o777 == 0o700
    with pytest.raises(ParameterError, match="never overwritten"):
        make_keys(keys)
    h = Hub(HubConfig(host="127.0.0.1", keys=str(keys)))
    stop = threading.Event()
    t = threading.Thread(target=h.serve, args=(stop.is_set,), kwargs={"poll_ms": 10})
    t.start()
    try:
        ep = h.endpoints
        assert ep.server_key and ep.keys == str(keys)
        with HubClient(ep, timeout_s=2.0) as c:  # the authorised client key: answered
            assert c.request("ping")["ok"]
            c.send_odometry(0.1, 0.0, 0.0)
            wait_for(lambda: h.odometry.updates == 1)
        plain = HubEndpoints(ep.query, ep.input, ep.publish)  # no keys: not even a handshake
        with HubClient(plain, timeout_s=0.5) as c:
            with pytest.raises(HubTimeout):
                c.request("ping")
            c.send_odometry(0.1, 0.0, 0.0)
        other = make_keys(tmp_path / "other")  # a valid key pair the hub does not know
        stranger = HubEndpoints(ep.query, ep.input, ep.publish, server_key=ep.server_key,
                                keys=str(other))
        with HubClient(stranger, timeout_s=0.5) as c:
            with pytest.raises(HubTimeout):
                c.request("ping")
        time.sleep(0.2)
        assert h.odometry.updates == 1  # nothing from the unauthenticated peers got in
    finally:
        stop.set()
        t.join(5)
        h.close()
