"""The pyserial Create 2 driver against the simulated Create 2 over a real pseudo-terminal."""

from __future__ import annotations

import json
import math
import os
import threading
import time

import numpy as np
import pytest

from feeler.errors import FeelerError, ParameterError
from feeler.robots import Create2Driver, FaultRates, SimulatedCreate2, SimulatedCreate2Process
from feeler.robots.create2 import metres_per_count
from feeler.sim.kinematics import wrap_angle

K = metres_per_count()
DEADLINE_S = 10.0  # generous bound for a loaded machine; the tests end long before


def _open_fds() -> set[str]:
    return set(os.listdir("/proc/self/fd"))


def _until(condition, timeout_s: float = DEADLINE_S) -> None:
    """Poll until ``condition()`` holds; fail after ``timeout_s``."""
    end = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > end:
            pytest.fail(f"condition not met within {timeout_s} s")
        time.sleep(0.002)


def _settle(sim: SimulatedCreate2, robot: Create2Driver) -> None:
    """After a stop: wait until the driver has decoded the counts the simulator now reports."""
    counts = sim.encoder_counts()
    _until(lambda: robot.latest().get(43) == counts[0] and robot.latest().get(44) == counts[1])


def _stopped(sim: SimulatedCreate2, robot: Create2Driver) -> None:
    """After a stop: wait until the simulator has taken the stop (its counts stay put over a
    few stream periods) and the driver has decoded those counts."""
    def still() -> bool:
        a = sim.encoder_counts()
        time.sleep(0.05)
        return sim.encoder_counts() == a

    _until(still)
    _settle(sim, robot)


def _drive_until(sim, robot, v, w, done):
    robot.drive(v, w)
    _until(lambda: done(sim.pose()))
    robot.stop()
    _stopped(sim, robot)
    _until(lambda: sim.commands()[-1][1][0] == 145 and sim.commands()[-1][1][1:] == bytes(4))
    _settle(sim, robot)


@pytest.mark.parametrize(("counts", "v"), [((32600, 32600), 0.3), ((-32600, -32600), -0.3)])
def test_straight_line_odometry_matches_the_simulated_body(counts, v):
    """Across the 16-bit wrap-around, forwards and backwards."""
    with SimulatedCreate2(encoder_counts=counts, speedup=2.0) as sim, Create2Driver(sim.port) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        assert sim.mode == "safe"
        _drive_until(sim, robot, v, 0.0, lambda p: abs(p[0]) >= 0.12)
        truth = sim.pose()
        odo = robot.odometry()
        left, right = sim.encoder_counts()
        assert np.sign(left) != np.sign(counts[0]) and left == right  # the counters wrapped
    assert abs(truth[0]) >= 0.12 and np.sign(truth[0]) == np.sign(v)
    np.testing.assert_allclose(odo.pose, truth, atol=2 * K)
    assert odo.dx_m == pytest.approx(truth[0], abs=2 * K)
    assert abs(odo.dy_m) < 1e-9 and abs(odo.dtheta_rad) < 1e-9


def test_a_square_closes_on_the_simulators_truth():
    legs = []
    with SimulatedCreate2(speedup=4.0) as sim, Create2Driver(sim.port) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        robot.odometry()
        start = sim.pose()
        for corner in range(4):
            p0 = sim.pose()
            _drive_until(sim, robot, 0.4, 0.0,
                         lambda p, p0=p0: math.hypot(*(p[:2] - p0[:2])) >= 0.1)
            heading = wrap_angle((corner + 1) * math.pi / 2)
            _drive_until(sim, robot, 0.0, 3.0,
                         lambda p, h=heading: abs(wrap_angle(p[2] - h)) < 0.05
                         or wrap_angle(p[2] - h) > 0)
            legs.append(robot.odometry())
        truth = sim.pose()
    pose = legs[-1].pose
    # the driver's pose is the simulator's to within the encoders' resolution
    np.testing.assert_allclose(pose[:2], truth[:2], atol=0.002)
    assert abs(wrap_angle(pose[2] - truth[2])) < 4 * K / 0.235
    # each corner is about a quarter turn, and the square about closes (a loaded machine
    # stops a little late: the legs may overshoot, never fall short)
    for leg in legs:
        assert math.pi / 2 - 0.1 < leg.dtheta_rad < math.pi / 2 + 0.3
        assert 0.098 < math.hypot(leg.dx_m, leg.dy_m) < 0.16
    assert math.hypot(*(truth[:2] - start[:2])) < 0.12


def test_bumps_and_wheel_drops_are_reported():
    with SimulatedCreate2() as sim, Create2Driver(sim.port) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        assert not robot.contacts().bumped
        sim.set_contacts(bump_left=True)
        _until(lambda: robot.contacts().bumped)
        c = robot.contacts()
        assert (c.bump_left, c.bump_right, c.wheel_dropped) == (True, False, False)
        # Safe mode: a wheel drop stops the wheels and the OI falls back to Passive
        robot.drive(0.2, 0.0)
        _until(lambda: abs(sim.pose()[0]) > 0.005)
        sim.set_contacts(wheel_drop_right=True)
        _until(lambda: robot.contacts().wheel_drop_right and robot.latest()[35] == 1)
        assert sim.mode == "passive"
        x = sim.pose()[0]
        assert robot.wait_for_frames(3, timeout_s=DEADLINE_S)
        assert sim.pose()[0] == x  # no longer moving


def test_garbled_truncated_and_duplicated_bytes_give_no_rogue_readings():
    """Every frame the driver decodes is one the simulated robot sent, in order."""
    faults = FaultRates(garble=0.1, truncate=0.1, duplicate=0.1)
    with SimulatedCreate2(rng=np.random.default_rng(7), faults=faults, speedup=4.0) as sim, \
            Create2Driver(sim.port, keep_frames=100_000) as robot:
        robot.drive(0.3, 0.5)  # the counts change every frame, so frames differ
        assert robot.wait_for_frames(60, timeout_s=DEADLINE_S)
        sim.inject("garble", 5)
        assert robot.wait_for_frames(20, timeout_s=DEADLINE_S)
        robot.stop()
    received = robot.received_frames()
    sent = sim.sent_frames()
    values = [f.values for f in sent]
    j = 0
    for frame in received:  # an ordered match (a duplicated frame may arrive twice)
        while j < len(values) and values[j] != frame:
            j += 1
        assert j < len(values), f"rogue frame {frame}"
    faulted = sum(f.fault is not None for f in sent)
    stats = robot.stats()
    assert faulted >= 10 and stats["frames"] == len(received) >= 60
    assert stats["bad_checksums"] >= 1 and stats["resyncs"] >= 1
    assert len(received) < len(sent)  # some were dropped, not passed on
    intact = sum(f.fault is None for f in sent)
    assert len(received) >= 0.6 * intact  # and most intact ones got through


def test_shutdown_leaves_no_threads_fds_or_port():
    fds, threads = _open_fds(), threading.active_count()
    with SimulatedCreate2() as sim, Create2Driver(sim.port) as robot:
        port = sim.port
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        robot.drive(0.1, 0.0)
        assert threading.active_count() == threads + 3  # sim, reader, drive watchdog
    assert robot._thread.is_alive() is False and sim._thread.is_alive() is False
    assert robot.watchdog._thread.is_alive() is False
    # the driver's last words: wheels stopped, stream paused, OI stopped
    tail = [c for _, c in sim.commands()[-3:]]
    assert tail == [bytes([145, 0, 0, 0, 0]), bytes([150, 0]), bytes([173])]
    assert sim.mode == "off"
    assert threading.active_count() == threads
    assert _open_fds() == fds
    assert not os.path.exists(port)
    robot.close()  # closing twice is harmless
    sim.close()


def test_the_robot_disappearing_is_reported_not_hung():
    sim = SimulatedCreate2()
    robot = Create2Driver(sim.port)
    try:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        sim.close()
        _until(lambda: not robot._thread.is_alive())
        assert robot.error is not None
        assert robot.wait_for_frames(1, timeout_s=0.2) is False
    finally:
        robot.close()
        sim.close()


def test_a_port_that_does_not_exist_is_a_clear_error():
    with pytest.raises(ParameterError, match="/dev/does-not-exist"):
        Create2Driver("/dev/does-not-exist")
    with pytest.raises(ParameterError, match="mode"):
        Create2Driver("/dev/does-not-exist", mode="turbo")
    with pytest.raises(ParameterError, match="43"):
        Create2Driver("/dev/does-not-exist", packet_ids=[7, 22])


def test_wheel_speeds_outside_the_oi_range_are_refused_or_scaled():
    with SimulatedCreate2() as sim, Create2Driver(sim.port) as robot:
        with pytest.raises(ParameterError, match="left_mps"):
            robot.drive_wheels(0.6, 0.0)
        left, right = robot.drive(0.5, 2.0)  # scaled to keep the curvature
        assert max(abs(left), abs(right)) == pytest.approx(0.5)
        assert (right - left) / 0.235 / ((left + right) / 2) == pytest.approx(4.0)
        _until(lambda: sim.commands()[-1][1][0] == 145)
        cmd = sim.commands()[-1][1]
        assert int.from_bytes(cmd[1:3], "big", signed=True) == 500  # right wheel first
        assert int.from_bytes(cmd[3:5], "big", signed=True) == round(1000 * left)


def test_a_simulator_in_its_own_process(tmp_path):
    record = tmp_path / "sim.json"
    with SimulatedCreate2Process(seed=3, speedup=2.0, record=record) as proc:
        pid = proc.pid
        with Create2Driver(proc.port) as robot:
            assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
            robot.drive(0.3, 0.0)
            _until(lambda: robot.latest().get(43, 0) > 0.05 / K)
            robot.stop()
            assert robot.wait_for_frames(10, timeout_s=DEADLINE_S)
            pose = robot.odometry().pose
    assert proc.process.returncode == 0
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # exited and reaped
    summary = json.loads(record.read_text())
    assert summary["frames_sent"] > 10
    np.testing.assert_allclose(pose[:2], summary["pose"][:2], atol=2 * K)


# -- fail-safe: the drive watchdog, a failing callback, a silent robot -----------------------

STOP = bytes([145, 0, 0, 0, 0])


def test_the_watchdog_stops_the_wheels_when_commands_stop_and_not_before():
    with SimulatedCreate2() as sim, Create2Driver(sim.port, watchdog_s=0.3) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        for _ in range(8):  # commands every 0.1 s keep it driving (0.8 s > the deadline)
            robot.drive(0.2, 0.0)
            time.sleep(0.1)
        assert robot.watchdog.stops == 0
        assert STOP not in [c for _, c in sim.commands()]
        t_last = sim.commands()[-1][0]
        _until(lambda: sim.commands()[-1][1] == STOP)
        t_stop = sim.commands()[-1][0]
        assert robot.watchdog.stops == 1
        # the simulator's clock: the stop came one deadline after the last command (within
        # a 15 ms stream period and the simulator's read loop), and the body stands still
        assert 0.3 - 0.02 <= t_stop - t_last <= 0.3 + 0.015 + 0.1
        robot.heartbeat()  # a heartbeat with the wheels stopped commands nothing
        pose = sim.pose().copy()
        time.sleep(0.2)
        np.testing.assert_allclose(sim.pose(), pose, atol=1e-9)
        assert robot.watchdog.stops == 1


def test_heartbeats_keep_the_last_command_alive():
    with SimulatedCreate2() as sim, Create2Driver(sim.port, watchdog_s=0.2) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        robot.drive(0.1, 0.0)
        for _ in range(6):
            time.sleep(0.1)
            robot.heartbeat()
        assert robot.watchdog.stops == 0 and STOP not in [c for _, c in sim.commands()]
    assert sim.commands()[-3][1] == STOP  # closing stops the wheels


def test_a_raising_on_frame_callback_sets_error_and_stops_the_wheels():
    calls = []

    def on_frame(values):
        calls.append(values)
        if len(calls) == 20:
            raise RuntimeError("callback bug")

    with SimulatedCreate2() as sim, Create2Driver(sim.port, on_frame=on_frame,
                                                  watchdog_s=None) as robot:
        robot.drive(0.1, 0.0)
        _until(lambda: robot.error is not None)
        assert isinstance(robot.error, RuntimeError) and "callback bug" in str(robot.error)
        _until(lambda: not robot._thread.is_alive())
        # the stop was written before the reader ended; the simulator reads it a moment later
        _until(lambda: sim.commands()[-1][1] == STOP)
        with pytest.raises(FeelerError, match="RuntimeError: callback bug"):
            robot.check()


def test_a_robot_that_stops_streaming_fails_check():
    with SimulatedCreate2() as sim, Create2Driver(sim.port, silent_s=0.3) as robot:
        assert robot.wait_for_frames(2, timeout_s=DEADLINE_S)
        robot.check()  # streaming: fine
        sim._paused = True  # the robot goes quiet (as a flat battery or a pulled cable would)
        time.sleep(0.5)
        with pytest.raises(FeelerError, match="stopped answering: no stream frame for"):
            robot.check()
