"""Process entry of the simulated Create 2: ``python -m feeler.robots._sim_main``.

:class:`~feeler.robots.create2_sim.SimulatedCreate2Process` runs this module in a child
process. It is a module of its own because ``feeler.robots`` imports
:mod:`feeler.robots.create2_sim`: running that one with ``-m`` would execute it a second time
(Python warns that it is "found in sys.modules").
"""

from __future__ import annotations

import argparse
import os
import signal
import threading
import time

import numpy as np

from feeler.robots import create2 as oi
from feeler.robots.create2_sim import FAULT_KINDS, FaultRates, SimulatedCreate2

__all__ = ["main"]

DRIVES_KEPT = 50  # the last drive and stop commands received, in the summary

def main(argv: list[str] | None = None) -> int:
    """Run a simulated Create 2 until SIGINT/SIGTERM or until standard input closes.

    The first line written to standard output is the port to open. With ``--record PATH``
    a JSON summary is written on exit: the final pose, encoder counts and wheel speeds, the
    frames sent and their faults, the wall-clock time of the exit (``exit_wall_s``) and the
    last :data:`DRIVES_KEPT` drive and stop commands received (``drives``: simulated and
    wall-clock time, the wheel speeds each left, the pose each found).
    """
    from feeler._files import write_json

    parser = argparse.ArgumentParser(prog="python -m feeler.robots._sim_main")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--period-s", type=float, default=oi.STREAM_PERIOD_S)
    parser.add_argument("--speedup", type=float, default=1.0,
                        help="simulated seconds per wall-clock second")
    for kind in FAULT_KINDS:
        parser.add_argument(f"--{kind}", type=float, default=0.0, help=f"{kind} rate per frame")
    parser.add_argument("--record", default=None, help="write a JSON summary here on exit")
    args = parser.parse_args(argv)
    faults = FaultRates(args.garble, args.truncate, args.duplicate)
    done = threading.Event()

    def _stop(*_):
        done.set()

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)

    def _watch_stdin():  # the parent went away: stop
        try:
            while os.read(0, 1024):
                pass
        except OSError:
            pass
        done.set()

    with SimulatedCreate2(rng=np.random.default_rng(args.seed), faults=faults,
                          period_s=args.period_s, speedup=args.speedup) as robot:
        os.write(1, (robot.port + "\n").encode())
        threading.Thread(target=_watch_stdin, daemon=True).start()
        while not done.wait(0.1):
            pass
        frames = robot.sent_frames()
        summary = {
            "pose": robot.pose().tolist(),
            "encoder_counts": list(robot.encoder_counts()),
            "time_s": robot.time_s,
            "frames_sent": len(frames),
            "faults": {k: sum(f.fault == k for f in frames) for k in FAULT_KINDS},
            "frames": [{"time_s": f.time_s, "values": {str(i): v for i, v in f.values.items()},
                        "fault": f.fault} for f in frames],
            "wheels_mm_s": list(robot.wheels_mm_s),
            "exit_wall_s": time.time(),
            "drives": [{"time_s": d.time_s, "wall_s": d.wall_s,
                        "wheels_mm_s": list(d.wheels_mm_s), "pose": list(d.pose)}
                       for d in robot.drives()[-DRIVES_KEPT:]],
        }
    if args.record:
        write_json(summary, args.record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
