"""The brake: once engaged (from any thread), no drive command sets the wheels moving."""

from __future__ import annotations

import threading

from feeler.robots import Brake, KinematicRobot


class _Recorder(KinematicRobot):
    def __init__(self) -> None:
        super().__init__()
        self.sent: list[tuple[float, float]] = []

    def drive_wheels(self, left_mps: float, right_mps: float) -> None:
        self.sent.append((left_mps, right_mps))
        super().drive_wheels(left_mps, right_mps)


def test_an_engaged_brake_turns_every_drive_into_a_stop():
    with _Recorder() as robot:
        braked = Brake(robot)
        braked.drive(0.2, 0.0)
        assert robot.sent[-1] == (0.2, 0.2) and not braked.engaged
        braked.engage()
        assert braked.engaged and robot.sent[-1] == (0.0, 0.0)
        assert braked.drive(0.3, 1.0) == (0.0, 0.0)
        braked.drive_wheels(0.1, 0.1)
        assert robot.sent[-2:] == [(0.0, 0.0), (0.0, 0.0)]
        assert braked.odometry() is not None  # everything else passes through


def test_a_brake_engaged_from_another_thread_wins_over_a_driving_loop():
    with _Recorder() as robot:
        braked = Brake(robot)
        go = threading.Event()

        def loop():
            while not go.is_set() or len(robot.sent) < 2000:
                braked.drive(0.2, 0.0)

        t = threading.Thread(target=loop)
        t.start()
        while len(robot.sent) < 100:
            pass
        braked.engage()
        n = len(robot.sent)
        go.set()
        t.join(10)
        # the stop the brake sent, and after it nothing but stops
        after = robot.sent[n - 1:]
        assert after[0] == (0.0, 0.0) and set(after) == {(0.0, 0.0)}
