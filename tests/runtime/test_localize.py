"""The localisation worker against a real hub: integrated odometry in, pose beliefs out."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.localization import LikelihoodTables, MotionNoise, make_filter
from feeler.runtime.hub import Hub, HubClient, Subscriber
from feeler.runtime.localize import LocalizationWorker
from feeler.sim.tactile import CRUNCHBOT_LAYOUT, TactileObservation
from feeler.world import make_arena

TEXTURES = ("vinyl", "smooth_carpet", "rough_carpet")


@pytest.fixture(scope="module")
def tables():
    arena = make_arena(rng=np.random.default_rng(0))
    return LikelihoodTables.from_arena(arena, CRUNCHBOT_LAYOUT, cell_m=0.1, n_headings=8)


@pytest.fixture
def hub():
    h = Hub()
    stop = threading.Event()
    t = threading.Thread(target=h.serve, args=(stop.is_set,), kwargs={"poll_ms": 10})
    t.start()
    try:
        yield h
    finally:
        stop.set()
        t.join(5)
        h.close()


def wait_for(cond, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < deadline, "the hub never got the message"
        time.sleep(0.005)


def send_odometry(client, hub, motions):
    n = hub.odometry.updates + len(motions)
    for m in motions:
        client.send_odometry(*m)
    wait_for(lambda: hub.odometry.updates == n)


def publish(client, hub, topic, data):
    n = hub.received.get(topic, 0) + 1
    client.publish(topic, data)
    wait_for(lambda: hub.received.get(topic, 0) == n)


def result(start, loglik=(0.0, -30.0, -30.0)):
    return {"worker": "classifier", "classes": list(TEXTURES), "loglik": list(loglik),
            "label": TEXTURES[int(np.argmax(loglik))], "start_sample": start,
            "end_sample": start + 200, "start_s": start / 2000.0,
            "end_s": (start + 200) / 2000.0, "sample_time_ns": 1, "published_ns": 2,
            "seq": start}


def observe_two_floor(res, contact):
    ll = np.asarray(res["loglik"], dtype=float)
    d = np.full(4, np.nan)
    if contact is not None:
        d = np.array([np.nan if v is None else v for v in contact["distance_m"]])
    return TactileObservation(np.stack([ll, ll]), d, tuple(res["classes"]))


def test_each_step_gets_the_motion_since_its_previous_step_composed_in_se2(hub, tables):
    filt = make_filter("odometry", tables, MotionNoise())
    start = np.array([0.5, 0.5, 0.0])
    filt.reset(0, pose=start)
    with HubClient(hub.endpoints) as c, HubClient(hub.endpoints) as other:
        w = LocalizationWorker(filt, lambda r, k: None, c, name="loc")
        # 1 m ahead, a quarter turn, 1 m ahead: (+1, +1, +π/2), not the component sum (2, 0)
        send_odometry(c, hub, [(1.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2), (1.0, 0.0, 0.0)])
        other.odometry_since("someone-else")  # another consumer takes its own share only
        msg = w.step()
        np.testing.assert_allclose(msg["motion"], [1.0, 1.0, math.pi / 2], atol=1e-12)
        np.testing.assert_allclose(msg["mean"], [1.5, 1.5, math.pi / 2], atol=1e-9)
        assert w.step()["motion"] == [0.0, 0.0, 0.0]  # nothing since: no motion twice
        send_odometry(c, hub, [(0.25, 0.0, 0.0)])
        np.testing.assert_allclose(w.step()["mean"], [1.5, 1.75, math.pi / 2], atol=1e-9)
        assert w.published == 3 and w.observations == 0
        # in the frame of its previous request (after the quarter turn): 0.25 m straight on
        np.testing.assert_allclose(other.odometry_since("someone-else"), [0.25, 0.0, 0.0],
                                   atol=1e-12)


def test_each_result_is_used_once_and_contacts_come_with_it(hub, tables):
    seen = []

    def observe(res, contact):
        seen.append((res["start_sample"], contact))
        return observe_two_floor(res, contact)

    filt = make_filter("particle", tables, MotionNoise(), n_particles=200)
    filt.reset(1)
    with HubClient(hub.endpoints) as c, Subscriber(hub.endpoints, ("pose",)) as sub:
        w = LocalizationWorker(filt, observe, c)
        assert w.step()["observed"] is False  # no result yet
        publish(c, hub, "result", result(0))
        assert w.step()["observed"] is True
        assert w.step()["observed"] is False  # the same window again: not a new observation
        publish(c, hub, "contact", {"worker": "contacts", "seq": 0,
                                    "distance_m": [None, 0.05, None, None]})
        publish(c, hub, "result", result(200))
        msg = w.step()
        assert msg["observed"] and msg["observations"] == 2 and msg["result_seq"] == 200
        assert seen == [(0, None), (200, {"worker": "contacts", "seq": 0,
                                          "distance_m": [None, 0.05, None, None]})]
        publish(c, hub, "result", result(400))
        w.step()
        assert seen[-1] == (400, None)  # a contact is used once too
        got = [sub.recv(timeout_s=2.0) for _ in range(w.published)]
    assert [m[1]["data"]["seq"] for m in got] == list(range(w.published))
    cov = np.array(got[-1][1]["data"]["cov"])
    assert cov.shape == (3, 3) and np.allclose(cov, cov.T)
    assert np.all(np.linalg.eigvalsh(cov) >= -1e-12)


def test_texture_evidence_moves_a_global_belief_onto_that_texture(hub, tables):
    filt = make_filter("particle", tables, MotionNoise(), n_particles=2000)
    filt.reset(2)

    def on_vinyl():
        tex, _ = tables.expected(filt.particles_)
        return float(filt.weights_ @ np.all(tex == 0, axis=1))

    before = on_vinyl()
    with HubClient(hub.endpoints) as c:
        w = LocalizationWorker(filt, observe_two_floor, c)
        for k in range(5):
            publish(c, hub, "result", result(200 * k, loglik=(0.0, -40.0, -40.0)))
            w.step()
    assert w.observations == 5
    assert before < 0.6 and on_vinyl() > 0.9


def test_bad_arguments_are_refused(hub, tables):
    with HubClient(hub.endpoints) as c:
        with pytest.raises(ParameterError, match="LocalizationFilter"):
            LocalizationWorker(object(), lambda r, k: None, c)
        with pytest.raises(ParameterError, match="callable"):
            LocalizationWorker(make_filter("odometry", tables), "observe", c)
