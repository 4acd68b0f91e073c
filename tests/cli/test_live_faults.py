"""``feeler live`` under faults, as a user (or an attacker on the same machine) would cause them.

Real processes, the private ``ipc://`` sockets of a real run, the simulated Create 2 on a real
pseudo-terminal driven through the real serial driver. Each test is bounded in time and leaves
no process, socket or shared-memory segment behind.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import zmq

from feeler.cli.main import main
from feeler.robots import SimulatedCreate2
from feeler.runtime.hub import HubClient, HubEndpoints, HubTimeout, encode
from feeler.signals.mcap import read_mcap

STOP = bytes([145, 0, 0, 0, 0])  # Drive Direct 0, 0


def all_rings() -> set[str]:
    return {p.name for p in Path("/dev/shm").glob("feeler_ring_*")}


def rings() -> set[str]:
    """Rings left behind: their writer (pid in the name) is gone. A ring with a live writer is
    a running process's, perhaps another test run's on this shared machine; the tests check
    their own runs' processes are gone before they look."""
    return {p.name for p in Path("/dev/shm").glob("feeler_ring_*")
            if not Path(f"/proc/{p.name.split('_')[2]}").exists()}


def descendants(pid: int) -> dict[int, str]:
    """``{pid: command name}`` of every process below ``pid``."""
    parent: dict[int, int] = {}
    names: dict[int, str] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            names[int(d.name)] = stat[stat.index("(") + 1:stat.rindex(")")]
            parent[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, frontier = {}, [pid]
    while frontier:
        p = frontier.pop()
        for c, pp in parent.items():
            if pp == p and c not in out:
                out[c] = names[c]
                frontier.append(c)
    return out


@pytest.fixture
def env(tmp_path):
    """A private runtime directory (where the hub's sockets go) and temporary directory."""
    run = tmp_path / "run"
    run.mkdir(mode=0o700)
    return {**os.environ, "PYTHONUNBUFFERED": "1", "XDG_RUNTIME_DIR": str(run),
            "TMPDIR": str(tmp_path)}


def _start(argv: list[str], env: dict) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "feeler.cli.main", "live", *argv],
                            stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)


def _running(proc: subprocess.Popen, timeout_s: float = 120.0) -> None:
    """Wait for the first status line (the run has started)."""
    deadline = time.monotonic() + timeout_s
    line = ""
    while "results" not in line and time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            break
    assert "results" in line, f"the run never got going: {line!r}"
    threading.Thread(target=proc.stderr.read, daemon=True).start()  # keep the pipe drained


def _until(cond, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.005)


def _stats(c: HubClient) -> dict:
    """The hub's stats, or {} while it does not answer (a request sent to a hub that was
    killed is lost with it)."""
    try:
        return c.stats()
    except HubTimeout:
        return {}


def _reap(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _kill_parent(proc: subprocess.Popen, kids: dict, alive) -> None:
    """SIGKILL ``feeler live`` and require every process of its tree gone within 2 s."""
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    t0 = time.monotonic()
    while any(map(alive, kids)) and time.monotonic() - t0 < 5:
        time.sleep(0.01)
    gone_s = time.monotonic() - t0
    left = {p: n for p, n in kids.items() if alive(p)}
    assert not left and gone_s < 2.0, f"still running after {gone_s:.2f} s: {left}"


def test_kill_9_of_the_parent_stops_every_process_the_ring_and_the_wheels(tmp_path, env, alive,
                                                                         capsys):
    """The issue's first fault: ``kill -9`` of ``feeler live`` while the robot explores."""
    before = all_rings()
    rec, out = tmp_path / "run.mcap", tmp_path / "s.json"
    with SimulatedCreate2() as sim:
        proc = _start(["--robot", f"serial:{sim.port}", "--behaviour", "explore", "--seconds",
                       "60", "--record", str(rec), "--json", str(out)], env)
        try:
            _running(proc)
            _until(lambda: sim._wheels_mm_s != [0, 0])  # driving
            kids = descendants(proc.pid)
            names = {"feeler-hub", "feeler-source", "feeler-classifier", "feeler-base"}
            assert {n[:15] for n in names} <= set(kids.values())  # (15 characters at most)
            new_rings = {r for r in all_rings() - before
                         if int(r.split("_")[2]) in kids}  # the run's own
            assert len(new_rings) == 1
            time.sleep(1.5)  # a chunk or more recorded
            _kill_parent(proc, kids, alive)
            _until(lambda: not (all_rings() & new_rings), 2.0)
            # the base's last words reached the robot: zero wheel speeds, and it stands still
            assert sim.commands()[-1][1] in (STOP, bytes([173]), bytes([150, 0]))
            assert STOP in [c for _, c in sim.commands()[-3:]]
            pose = sim.pose().copy()
            time.sleep(0.3)
            np.testing.assert_allclose(sim.pose(), pose, atol=1e-12)
        finally:
            _reap(proc)
    assert not out.exists()  # nobody could write the summary: the parent was killed
    (part,) = tmp_path.glob(".run.mcap.*.part")
    # the file the crash left reads as it is, up to its last complete chunk, with a warning
    info = tmp_path / "info.json"
    assert main(["dataset", "info", str(part), "--json", str(info)]) == 0
    err = capsys.readouterr().err
    assert err.count("feeler: warning:") == 1 and "cut short" in err
    assert json.loads(info.read_text())["total_s"] >= 1.0  # >= 1 s kept
    recording = read_mcap(part.rename(tmp_path / "crashed.mcap"), partial=True)
    assert recording.metadata["truncated"] and recording.n_samples >= 2000


def test_kill_9_of_the_parent_on_its_own_pty_robot_stops_it_for_good(tmp_path, env, alive):
    """The goal as the issue words it: ``--behaviour explore --robot pty`` (feeler's own
    simulated Create 2, a child of the base process), observed through its summary."""
    before = all_rings()
    log = tmp_path / "robot.json"
    proc = _start(["--robot", "pty", "--behaviour", "explore", "--seconds", "60",
                   "--robot-log", str(log)], env)
    try:
        _running(proc)
        time.sleep(1.0)  # driving
        kids = descendants(proc.pid)
        assert any("_sim_main" in Path(f"/proc/{k}/cmdline").read_bytes().decode(errors="replace")
                   for k in kids)  # the simulator is the run's own
        wall0 = time.time()
        _kill_parent(proc, kids, alive)
        _until(lambda: all_rings() <= before, 2.0)
    finally:
        _reap(proc)
    summary = json.loads(log.read_text())  # written by the simulator as it exited
    drives = summary["drives"]
    assert any(d["wheels_mm_s"] != [0, 0] for d in drives if d["wall_s"] < wall0)  # it drove
    stop = next(d for d in drives if d["wall_s"] >= wall0 and d["wheels_mm_s"] == [0, 0])
    assert stop["wall_s"] - wall0 < 2.0
    # nothing set it moving again, and it did not move from the stop to its exit
    assert all(d["wheels_mm_s"] == [0, 0] for d in drives if d["wall_s"] >= stop["wall_s"])
    assert summary["wheels_mm_s"] == [0, 0] and summary["pose"] == stop["pose"]
    assert summary["exit_wall_s"] >= stop["wall_s"]


def _hub_endpoints(env: dict) -> HubEndpoints:
    (d,) = Path(env["XDG_RUNTIME_DIR"]).glob("feeler-hub-*")
    assert d.stat().st_mode & 0o777 == 0o700
    return HubEndpoints(*(f"ipc://{d / n}" for n in ("query", "input", "publish")))


def test_spoofed_messages_and_a_killed_hub_do_not_stop_the_run(tmp_path, env):
    """The issue's hostile messages on the run's own sockets, then ``kill -9`` of its hub."""
    rec, out = tmp_path / "run.mcap", tmp_path / "s.json"
    proc = _start(["--robot", "sim", "--behaviour", "explore", "--seconds", "10", "--quiet",
                   "--record", str(rec), "--json", str(out)], env)
    ctx = zmq.Context()
    try:
        deadline = time.monotonic() + 120
        while not list(Path(env["XDG_RUNTIME_DIR"]).glob("feeler-hub-*/publish")):
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.05)
        ep = _hub_endpoints(env)
        with HubClient(ep, timeout_s=1.0) as c:
            _until(lambda: c.stats()["received"].get("result", 0) > 0, 120)
            push = ctx.socket(zmq.PUSH)
            dealer = ctx.socket(zmq.DEALER)
            for s in (push, dealer):
                s.setsockopt(zmq.LINGER, 0)
            push.connect(ep.input)
            dealer.connect(ep.query)
            hostile = [
                {"topic": "odometry", "data": {"dx_m": 0, "dy_m": 0, "dtheta_rad": 1e308}},
                {"topic": "odometry", "data": {"dx_m": 0, "dy_m": 0, "dtheta_rad": 1e308}},
                {"topic": "result", "data": {"label": "x"}},
                {"topic": "event", "data": {"kind": b"bytes on a recorded topic"}},
                {"topic": "contact", "data": {"distance_m": [b"\x00"]}},
                {"topic": "pose", "data": {"mean": [float("nan")] * 3}},
            ]
            for m in hostile:
                push.send(encode(m))
            for k in range(3000):
                dealer.send(encode({"op": "odometry", "consumer": f"spoof{k}"}))
            for name in ("a" * 30_000, "b" * 30_000):
                dealer.send(encode({"op": "odometry", "consumer": name}))
            _until(lambda: c.stats()["bad_messages"] >= len(hostile) + 2)
            stats = c.stats()
            assert len(stats["consumers"]) <= 64 and stats["restarts"] == 0
            time.sleep(1.5)  # the run polls the hub's counters every second
            (hub,) = [p for p, n in descendants(proc.pid).items() if n == "feeler-hub"]
            os.kill(hub, signal.SIGKILL)
            # the supervisor restarts it on the same sockets, with the counters it had
            _until(lambda: _stats(c).get("restarts") == 1, 20)
            assert c.stats()["bad_messages"] >= len(hostile) + 2
            n = c.stats()["received"].get("result", 0)
            _until(lambda: c.stats()["received"].get("result", 0) > n + 5, 10)  # going on
        rest = proc.communicate(timeout=120)[1]
    finally:
        ctx.destroy(linger=0)
        _reap(proc)
    assert proc.returncode == 0, rest
    s = json.loads(out.read_text())
    assert s["status"] == "ok" and s["error"] is None
    assert s["hub_restarts"] == 1 and s["bad_messages"] >= len(hostile) + 2
    assert s["classifications"] >= 50
    recording = read_mcap(rec)  # complete, and every recorded message is plain JSON
    assert recording.n_samples > 0 and "truncated" not in recording.metadata
    assert "Traceback" not in rest
    assert not list(Path(env["XDG_RUNTIME_DIR"]).iterdir())  # the sockets' directory is gone


def test_an_unopenable_robot_port_is_one_line_exit_2_and_a_summary(tmp_path, capsys):
    before = rings()
    out = tmp_path / "l.json"
    code = main(["live", "--source", "synthetic", "--robot", "serial:/dev/ttyNOPE",
                 "--behaviour", "explore", "--seconds", "3", "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines == [lines[-1]] and lines[-1].startswith("feeler: error: base failed to start:")
    assert "'/dev/ttyNOPE' cannot be opened" in lines[-1]
    s = json.loads(out.read_text())
    assert s["status"] == "error" and "/dev/ttyNOPE" in s["error"]
    assert rings() <= before and not multiprocessing.active_children()


def test_a_robot_that_stops_answering_ends_the_run_with_its_reason(tmp_path, capsys):
    out = tmp_path / "l.json"
    with SimulatedCreate2() as sim:
        def go_quiet():  # once the base drives, the robot's stream stops (a pulled cable)
            deadline = time.monotonic() + 120
            while sim._wheels_mm_s == [0, 0] and time.monotonic() < deadline:
                time.sleep(0.01)
            sim._paused = True

        t = threading.Thread(target=go_quiet, daemon=True)
        t.start()
        code = main(["live", "--robot", f"serial:{sim.port}", "--behaviour", "explore",
                     "--seconds", "60", "--quiet", "--json", str(out)])
        t.join(5)
        err = capsys.readouterr().err
        assert code == 2, err
        assert err.strip().splitlines()[-1].startswith(
            "feeler: error: the robot base stopped: robot on ")
        assert "stopped answering: no stream frame for" in err
        s = json.loads(out.read_text())
        assert s["status"] == "error" and "stopped answering" in s["error"]
        assert s["seconds"] < 30
        assert sim._wheels_mm_s == [0, 0]  # the base stopped the wheels on its way out
    assert not multiprocessing.active_children()


def test_sigterm_is_interrupted_exit_130_with_the_summary(tmp_path, env):
    out = tmp_path / "s.json"
    proc = _start(["--seconds", "60", "--json", str(out)], env)
    try:
        _running(proc)
        proc.send_signal(signal.SIGTERM)
        proc.wait(60)
    finally:
        _reap(proc)
    assert proc.returncode == 130
    s = json.loads(out.read_text())
    assert s["status"] == "interrupted" and s["classifications"] > 0


def test_a_worker_that_keeps_dying_ends_the_run_with_its_reason(tmp_path, capsys,
                                                              monkeypatch):
    """The model file vanishes once ``feeler live`` has read it: every classifier worker
    started on it fails, and the run ends once the worker keeps dying."""
    import feeler.cli.live_run as live_run
    from feeler.models import StationaryNaiveBayes, TrainedModel, save_model

    before = rings()
    rng = np.random.default_rng(0)
    X = np.concatenate([rng.normal(0, 1, (10, 2, 200)), rng.normal(0, 3, (10, 2, 200))])
    nb = StationaryNaiveBayes(n_bins=8).fit(X, np.repeat(["vinyl", "rough_carpet"], 10))
    model = save_model(tmp_path / "nb.skops", TrainedModel(
        nb, window_s=0.1, rate_hz=2000.0, channels=("wx", "wy"),
        classes=tuple(nb.classes_)))

    def load_then_vanish(path):
        tm = load_model(path)
        Path(path).unlink()
        return tm

    load_model = live_run.load_model
    monkeypatch.setattr(live_run, "load_model", load_then_vanish)
    out = tmp_path / "s.json"
    code = main(["live", "--model", str(model), "--seconds", "20", "--quiet",
                 "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("feeler: error: the classifier worker stopped: classifier keeps "
                           "dying (6 times within 30 s; last: "), last
    assert "nb.skops" in last
    s = json.loads(out.read_text())
    assert s["status"] == "error" and "keeps dying" in s["error"]
    assert s["worker_restarts"] == 5 and s["classifications"] == 0
    assert rings() <= before and not multiprocessing.active_children()
