"""The supervisor with real processes: a worker killed mid-run is restarted; clean shutdown."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.models import StationaryNaiveBayes, TrainedModel, save_model
from feeler.runtime.hub import Subscriber
from feeler.runtime.supervisor import SourceSpec, Supervisor
from feeler.signals import Recording

from .conftest import feeler_segments


def _save_model(path, rng):
    X = np.concatenate([rng.normal(0, 1, (20, 2, 200)), rng.normal(0, 3, (20, 2, 200))])
    y = np.repeat(["vinyl", "rough_carpet"], 20)
    nb = StationaryNaiveBayes(n_bins=16).fit(X, y)
    tm = TrainedModel(nb, window_s=0.1, rate_hz=2000.0, channels=("wx", "wy"),
                      classes=tuple(nb.classes_))
    return save_model(path, tm)


@pytest.fixture
def model_file(tmp_path, rng):
    return _save_model(tmp_path / "nb.skops", rng)


def results(sub, n, timeout_s=30.0):
    out, deadline = [], time.monotonic() + timeout_s
    while len(out) < n and time.monotonic() < deadline:
        m = sub.recv(timeout_s=0.5)
        if m is not None:
            out.append(m[1]["data"])
    return out


def test_a_killed_worker_is_restarted_and_everything_stops_cleanly(model_file, rng):
    rec = Recording(rng.normal(0, 1, (2, 4000)), 2000.0, channels=("wx", "wy"))
    spec = SourceSpec("recording", {"recording": rec, "loop": True, "block_s": 0.01},
                      capacity_s=2.0)
    with Supervisor() as sup:
        sup.start_hub()
        ring = sup.start_source(spec)
        assert ring["ring"] in feeler_segments() and ring["capacity"] == 4000
        sub = Subscriber(sup.endpoints, ("result",))
        sup.start_worker("classifier", model_file, period_s=0.05)
        before = results(sub, 3)
        assert len(before) == 3
        pid = sup.process("classifier").pid
        assert {r["pid"] for r in before} == {pid}
        os.kill(pid, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while sup.restarts == 0 and time.monotonic() < deadline:
            sup.check()
            time.sleep(0.05)
        assert sup.restarts == 1
        after = results(sub, 3)
        assert len(after) == 3 and {r["pid"] for r in after} == {sup.process("classifier").pid}
        assert after[-1]["end_sample"] > before[-1]["end_sample"]  # the run went on
        assert all(r["end_sample"] - r["start_sample"] == 200 for r in before + after)
        with sup.client() as c:
            assert c.stats()["bad_messages"] == 0
        sub.close()
        children = [sup.process(n) for n in ("hub", "source", "classifier")]
    assert all(not p.is_alive() for p in children)
    assert all(p.exitcode == 0 for p in children)  # stopped on request, not killed
    assert ring["ring"] not in feeler_segments()


def test_a_source_that_cannot_open_is_a_clear_error():
    spec = SourceSpec("serial", {"port": "/dev/does-not-exist", "n_channels": 1,
                                 "rate_hz": 100.0})
    with Supervisor() as sup, pytest.raises(ParameterError, match="cannot open serial port"):
        sup.start_source(spec)
    with pytest.raises(ParameterError, match="unknown source kind"):
        SourceSpec("camera")


# -- faults: a parent killed, a hub killed, a child that keeps dying ------------------------


def _boom(ctx):
    raise RuntimeError("boom")


def test_a_child_that_keeps_dying_stays_down_with_its_reason():
    with Supervisor(max_restarts=2, restart_window_s=30.0) as sup:
        sup.start("flaky", _boom, restart=True)
        deadline = time.monotonic() + 30
        down: list[str] = []
        while not down and time.monotonic() < deadline:
            down = sup.check()
            time.sleep(0.02)
        assert down == ["flaky"] and sup.restarts == 2
        assert sup.failure("flaky") == ("flaky keeps dying (3 times within 30 s; last: "
                                        "RuntimeError: boom)")
        assert sup.process("flaky").exitcode == 3  # reported, no traceback


def test_a_killed_hub_is_restarted_on_its_endpoints_with_its_counters():
    with Supervisor() as sup:
        endpoints = sup.start_hub()
        with sup.client(timeout_s=2.0) as c:
            c.publish("odometry", {"dx_m": 0.0, "dy_m": 0.0, "dtheta_rad": 1e308})
            c.send_odometry(0.01, 0.0, 0.0)
            deadline = time.monotonic() + 10
            while c.stats()["odometry_updates"] < 1 and time.monotonic() < deadline:
                time.sleep(0.01)
            sup.hub_seed = c.stats()
            assert sup.hub_seed["bad_messages"] == 1
            old = sup.process("hub").pid
            os.kill(old, signal.SIGKILL)
            while sup.hub_restarts == 0 and time.monotonic() < deadline:
                assert sup.check() == []
                time.sleep(0.02)
            assert sup.process("hub").pid != old and sup.endpoints == endpoints
            stats = c.stats()  # the same client, the same addresses: the new hub answers
        assert stats["restarts"] == 1 and stats["bad_messages"] == 1
        assert stats["received"] == {"odometry": 1}


def test_children_stop_within_a_second_of_the_parent_being_killed(model_file, alive):
    """The parent is a real process killed with SIGKILL: nothing can run in it afterwards."""
    import json
    import subprocess
    import sys

    script = f"""
import json, os, signal, sys
import numpy as np
from feeler.runtime.supervisor import SourceSpec, Supervisor
from feeler.signals import Recording
rec = Recording(np.zeros((2, 4000)), 2000.0, channels=("wx", "wy"))
sup = Supervisor()
sup.start_hub()
ring = sup.start_source(SourceSpec("recording", {{"recording": rec, "loop": True}},
                                   capacity_s=1.0))
sup.start_worker("classifier", {str(model_file)!r}, period_s=0.05)
pids = [sup.process(n).pid for n in ("hub", "source", "classifier")]
print(json.dumps({{"pids": pids, "ring": ring["ring"]}}), flush=True)
sys.stdin.read()
"""
    proc = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        info = json.loads(proc.stdout.readline())
        assert info["ring"] in feeler_segments() and all(map(alive, info["pids"]))
        time.sleep(0.5)  # running
        proc.kill()
        proc.wait(10)
        t0 = time.monotonic()
        while any(map(alive, info["pids"])) and time.monotonic() - t0 < 5:
            time.sleep(0.01)
        gone_after = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert not any(map(alive, info["pids"]))
    assert gone_after < 1.0
    err = proc.stderr.read()
    assert "Traceback" not in err
    t1 = time.monotonic()  # the source unlinked its ring on the way out
    while info["ring"] in feeler_segments() and time.monotonic() - t1 < 2:
        time.sleep(0.01)
    assert info["ring"] not in feeler_segments()



def test_a_hub_that_cannot_be_restarted_is_down_with_the_reason():
    import socket

    from feeler.runtime.hub import HubConfig

    with Supervisor() as sup:
        endpoints = sup.start_hub(HubConfig(host="127.0.0.1"))
        hub = sup.process("hub")
        os.kill(hub.pid, signal.SIGKILL)
        hub.join(10)
        squatter = socket.socket()  # someone takes the hub's port before it is restarted
        try:
            squatter.bind(("127.0.0.1", int(endpoints["query"].rsplit(":", 1)[1])))
            squatter.listen()
            assert sup.check() == ["hub"] and sup.hub_restarts == 1
            why = sup.failure("hub")
            assert why.startswith("the hub died (killed by signal 9) and could not be "
                                  "restarted: hub failed to start: ")
            assert "Address already in use" in why
            assert sup.check() == ["hub"]  # it stays down: no restart loop
        finally:
            squatter.close()


def test_importing_the_fork_server_preload_elsewhere_keeps_the_exit_status():
    import subprocess
    import sys

    code = "import feeler.runtime._forkserver, sys; sys.exit(3)"
    done = subprocess.run([sys.executable, "-c", code], timeout=60, check=False)
    assert done.returncode == 3  # not 0: the fast exit is the fork server's alone
