"""The hub in its own process, fuzzed: no message can stop it, grow it or crash a client.

The hub runs as a real child process (the supervisor's ``hub_main``) on private ``ipc://``
sockets; hypothesis sends it random msgpack values of every type, well-formed messages with
hostile values, oversized and multi-frame messages, on the input and the query sockets. After
every batch a well-formed client must still be answered, and at the end the hub's memory must
not have grown by more than 50 MB and ``bad_messages`` must count what was refused.
"""

from __future__ import annotations

import math
import os
import time

import msgpack
import pytest
import zmq
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from feeler.runtime.hub import MAX_CONSUMERS, MAX_TOPICS, HubClient, encode
from feeler.runtime.schema import MAX_MESSAGE_BYTES
from feeler.runtime.supervisor import Supervisor

SENT = {"input": 0, "query": 0}

leaves = (st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1)
          | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=40)
          | st.binary(max_size=40))
values = st.recursive(leaves, lambda kids: st.lists(kids, max_size=5)
                      | st.dictionaries(st.text(max_size=8) | st.integers(-9, 9), kids, max_size=5),
                      max_leaves=20)
topics = st.sampled_from(["odometry", "result", "pose", "contact", "source", "event"]) | \
    st.text(max_size=12)
huge = st.sampled_from([1e308, -1e308, 1e30, math.pi + 1e-9, 2.0, float("inf"), float("nan")])


@st.composite
def hostile_message(draw) -> bytes:
    kind = draw(st.sampled_from(["raw", "value", "message", "odometry", "result"] * 4 + ["big"]))
    if kind == "raw":
        return draw(st.binary(max_size=64))
    if kind == "value":
        return msgpack.packb(draw(values), use_bin_type=True)
    if kind == "message":
        return encode({"topic": draw(topics), "data": draw(values)})
    if kind == "odometry":
        keys = ("dx_m", "dy_m", "dtheta_rad")
        return encode({"topic": "odometry",
                       "data": {k: draw(huge | st.floats(-0.1, 0.1) | values) for k in keys}})
    if kind == "result":
        return encode({"topic": "result", "data": draw(st.fixed_dictionaries(
            {"label": st.text(max_size=5) | st.binary(max_size=5)},
            optional={"classes": values, "loglik": values, "published_ns": values}))})
    return encode({"topic": "event", "data": {"kind": "x", "blob": "y" * draw(
        st.integers(MAX_MESSAGE_BYTES - 100, 2 * MAX_MESSAGE_BYTES))}})


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


@pytest.fixture(scope="module")
def hub_process():
    with Supervisor() as sup:
        endpoints = sup.start_hub()
        ctx = zmq.Context()
        push = ctx.socket(zmq.PUSH)
        dealer = ctx.socket(zmq.DEALER)
        for s in (push, dealer):
            s.setsockopt(zmq.LINGER, 0)
            s.setsockopt(zmq.SNDHWM, 100_000)
        push.connect(endpoints["input"])
        dealer.connect(endpoints["query"])
        client = HubClient(endpoints, timeout_s=5.0)
        client.request("ping")
        yield sup, push, dealer, client, _rss_mb(sup.process("hub").pid)
        client.close()
        ctx.destroy(linger=0)


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(batch=st.lists(hostile_message(), min_size=40, max_size=80), as_query=st.booleans())
def test_no_message_stops_the_hub_and_well_formed_clients_are_answered(hub_process, batch,
                                                                       as_query):
    sup, push, dealer, client, _ = hub_process
    for raw in batch:
        if as_query:
            dealer.send(raw)
        else:
            push.send(raw)
    SENT["query" if as_query else "input"] += len(batch)
    SENT["all"] = SENT.get("all", 0) + len(batch)
    push.send_multipart([b"a", b"b", b"c"])  # a multi-frame input
    assert client.request("ping")["ok"]
    assert sup.process("hub").is_alive()
    while dealer.poll(0):  # the replies to hostile queries: error replies, never silence
        dealer.recv_multipart()


def test_after_the_fuzz_the_hub_is_bounded_and_counted_every_refusal(hub_process):
    sup, push, dealer, client, rss0 = hub_process
    cap0 = client.stats()["bad_by_kind"]["cap"]
    # the state a peer could grow: topics, consumers, the size of the stats reply
    for k in range(3 * MAX_TOPICS):
        push.send(encode({"topic": f"t{k}", "data": {"blob": ["x" * 1000] * 60}}))
    for k in range(2000):
        dealer.send(encode({"op": "odometry", "consumer": f"c{k}"}))
    big = dealer.context.socket(zmq.DEALER)  # the hub drops a peer that sends > the cap
    big.setsockopt(zmq.LINGER, 0)
    big.connect(sup.endpoints["query"])
    for name in ("a" * 600_000, "b" * 600_000):  # too long to be a name, too big to be a query
        big.send(encode({"op": "odometry", "consumer": name}))
    big.send(encode({"op": "odometry", "consumer": "d" * 30_000}))  # fits, but not a name

    def handled(stats) -> int:
        mine = [t for t in stats["received"] if t.startswith("t") and t[1:].isdigit()]
        return len(mine) + stats["bad_by_kind"]["cap"] - cap0

    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        stats = client.stats()
        if "c1999" in stats["consumers"] and handled(stats) == 3 * MAX_TOPICS:
            break
        time.sleep(0.05)
    stats = client.stats()
    assert len(stats["consumers"]) == MAX_CONSUMERS  # the least recently used were evicted
    assert "c1999" in stats["consumers"] and "c0" not in stats["consumers"]
    assert handled(stats) == 3 * MAX_TOPICS
    assert len(stats["received"]) <= MAX_TOPICS  # the rest were refused
    assert stats["bad_by_kind"]["cap"] - cap0 >= 2 * MAX_TOPICS
    assert stats["bad_by_kind"]["query"] >= 1  # the 30,000-character consumer name
    big.close()
    assert stats["bad_messages"] >= 100 + MAX_TOPICS  # the fuzz and the capped topics
    assert stats["bad_messages"] == sum(stats["bad_by_kind"].values())
    assert len(encode({"ok": True, "stats": stats})) < MAX_MESSAGE_BYTES
    assert client.request("ping")["ok"] and sup.process("hub").is_alive()
    assert _rss_mb(sup.process("hub").pid) - rss0 < 50.0
    assert os.path.exists(sup.endpoints["query"].removeprefix("ipc://"))
    assert SENT["all"] >= 4000  # hypothesis sent thousands of hostile messages
