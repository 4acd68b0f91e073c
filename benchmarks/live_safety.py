"""Benchmark what keeps a live run safe: start-up time, the drive watchdog, a parent killed.

Measured side by side in one run:

1. **Start-up** — wall time of ``python -c pass`` (the interpreter alone), ``feeler --version``
   and ``feeler COMMAND --help`` for every command, each run ``--repeats`` times as a fresh
   process (best and median; goal ≤ 0.5 s for ``--version`` and every ``--help``).
2. **Drive watchdog** — a simulated Create 2 on a pseudo-terminal, the real serial driver with
   ``watchdog_s`` 0.5: drive, stop sending, and time, on the simulator's clock, from the last
   drive command it received to the zero-speed command the watchdog sent (goal ≤ deadline +
   one 15 ms stream period), ``--trials`` times.
3. **kill -9 of the parent** — ``feeler live --robot serial:PTY --behaviour explore`` on a
   simulated Create 2 owned by this script; once the robot drives, SIGKILL the ``feeler``
   process and time until none of its processes is left, its ring segment is gone and the
   robot has received a zero-speed command (goal: all within 2 s, and the robot's pose stops
   changing).

Usage::

    python benchmarks/live_safety.py            # writes benchmarks/results/live_safety.{md,json}
    python benchmarks/live_safety.py --quick    # smoke run, prints only

Exit status 0 when every goal holds, 1 otherwise (results are written either way).
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.live_safety")

COMMANDS = ("reproduce", "dataset", "features", "evaluate", "train", "classify", "sim",
            "whisker", "cluster", "live", "results")
STOP = bytes([145, 0, 0, 0, 0])
GOALS = {"start_s": 0.5, "watchdog_s": 0.5 + 0.015, "kill_cleanup_s": 2.0}
FEELER = [sys.executable, "-m", "feeler.cli.main"]


def _wall(cmd: list[str], repeats: int) -> dict:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
    return {"best_s": round(min(times), 3), "median_s": round(statistics.median(times), 3)}


def start_up(repeats: int) -> dict:
    out = {"python -c pass": _wall([sys.executable, "-c", "pass"], repeats),
           "feeler --version": _wall([*FEELER, "--version"], repeats)}
    for c in COMMANDS:
        out[f"feeler {c} --help"] = _wall([*FEELER, c, "--help"], repeats)
    return out


def watchdog(trials: int) -> dict:
    from feeler.robots import Create2Driver, SimulatedCreate2

    delays = []
    with SimulatedCreate2() as sim, Create2Driver(sim.port, watchdog_s=0.5) as robot:
        robot.wait_for_frames(2, timeout_s=10.0)
        for _ in range(trials):
            robot.drive(0.2, 0.0)
            deadline = time.monotonic() + 5.0
            while sim.commands()[-1][1] != STOP and time.monotonic() < deadline:
                time.sleep(0.001)
            cmds = sim.commands()
            assert cmds[-1][1] == STOP, "the watchdog did not stop the wheels"
            delays.append(cmds[-1][0] - cmds[-2][0])
            time.sleep(0.1)
    return {"trials": trials, "max_s": round(max(delays), 4),
            "median_s": round(statistics.median(delays), 4), "stops": robot.watchdog.stops}


def _descendants(pid: int) -> set[int]:
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parent.items() if pp == p} - out
        out |= kids
        todo.extend(kids)
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _rings() -> set[str]:
    return {p.name for p in Path("/dev/shm").glob("feeler_ring_*")}


def kill_parent(trials: int) -> dict:
    import numpy as np

    from feeler.robots import SimulatedCreate2

    runs = []
    for _ in range(trials):
        before = _rings()
        with SimulatedCreate2() as sim:
            proc = subprocess.Popen(
                [*FEELER, "live", "--robot", f"serial:{sim.port}", "--behaviour", "explore",
                 "--seconds", "120", "--quiet"], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                deadline = time.monotonic() + 180
                while sim._wheels_mm_s == [0, 0] and time.monotonic() < deadline:
                    time.sleep(0.01)
                time.sleep(1.0)
                kids = _descendants(proc.pid)
                # the run's own ring (its writer is one of the run's processes): others may be
                # running on a shared machine
                ring = {r for r in _rings() - before if int(r.split("_")[2]) in kids}
                t0 = time.monotonic()
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait()
                stop_at = gone_at = ring_at = None
                while time.monotonic() - t0 < 10 and None in (stop_at, gone_at, ring_at):
                    now = time.monotonic() - t0
                    if stop_at is None and STOP in [c for _, c in sim.commands()[-3:]]:
                        stop_at = now
                    if gone_at is None and not any(map(_alive, kids)):
                        gone_at = now
                    if ring_at is None and not (_rings() & ring):
                        ring_at = now
                    time.sleep(0.002)
                pose = sim.pose().copy()
                time.sleep(0.5)
                still = bool(np.allclose(sim.pose(), pose, atol=1e-12))
            finally:
                if proc.poll() is None:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
        runs.append({"processes": len(kids), "stop_s": stop_at, "processes_gone_s": gone_at,
                     "ring_gone_s": ring_at, "pose_still": still})
    return {"runs": runs}


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def kill_parent_pty(trials: int) -> dict:
    """kill -9 of ``feeler live --robot pty --behaviour explore``: the simulated Create 2 is
    feeler's own child (of the base process); what it received is read from its summary
    (``--robot-log``), written when it exits."""
    import json
    import tempfile

    runs = []
    for _ in range(trials):
        before = _rings()
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / "robot.json"
            proc = subprocess.Popen(
                [*FEELER, "live", "--robot", "pty", "--behaviour", "explore", "--seconds",
                 "120", "--quiet", "--robot-log", str(log)], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                deadline = time.monotonic() + 180
                sim = None
                while sim is None and time.monotonic() < deadline:
                    sim = next((k for k in _descendants(proc.pid)
                                if "feeler.robots._sim_main" in _cmdline(k)), None)
                    time.sleep(0.05)
                time.sleep(2.0)  # the base has put the robot on its way
                kids = _descendants(proc.pid)
                ring = {r for r in _rings() - before if int(r.split("_")[2]) in kids}
                t0, wall0 = time.monotonic(), time.time()
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait()
                gone_at = ring_at = None
                while time.monotonic() - t0 < 10 and None in (gone_at, ring_at):
                    now = time.monotonic() - t0
                    if gone_at is None and not any(map(_alive, kids)):
                        gone_at = now
                    if ring_at is None and not (_rings() & ring):
                        ring_at = now
                    time.sleep(0.002)
                summary = json.loads(log.read_text()) if log.exists() else None
            finally:
                if proc.poll() is None:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
        run = {"processes": len(kids), "simulator_child": sim in kids,
               "processes_gone_s": gone_at, "ring_gone_s": ring_at, "summary": log.name
               if summary else None, "drove": False, "stop_s": None, "pose_still": False}
        if summary:
            drives = summary["drives"]
            run["drove"] = any(d["wheels_mm_s"] != [0, 0] for d in drives
                               if d["wall_s"] < wall0)
            # the zero-speed command that followed the kill, and the pose from then on
            stop = next((d for d in drives if d["wall_s"] >= wall0
                         and d["wheels_mm_s"] == [0, 0]), None)
            if stop is not None:
                run["stop_s"] = round(stop["wall_s"] - wall0, 4)
                after = [d for d in drives if d["wall_s"] >= stop["wall_s"]]
                run["pose_still"] = (summary["wheels_mm_s"] == [0, 0]
                                     and all(d["wheels_mm_s"] == [0, 0] for d in after)
                                     and summary["pose"] == stop["pose"])
                run["still_for_s"] = round(summary["exit_wall_s"] - stop["wall_s"], 4)
            run["final_pose"] = summary["pose"]
            run["drives_after_kill"] = [d for d in drives if d["wall_s"] >= wall0 - 0.2]
            run["kill_wall_s"] = wall0
        runs.append(run)
    return {"runs": runs}


def render(report: dict) -> str:
    r = report["results"]
    lines = [
        "# Live safety: start-up, the drive watchdog, a parent killed", "",
        f"Command: `{report['command']}`  ", f"Date (UTC): {report['date_utc']}", "",
        "## Start-up (fresh process each time)", "",
        "| command | best | median | goal |", "|---|---:|---:|---:|"]
    for name, t in r["start_up"].items():
        goal = "" if name.startswith("python") else f"≤ {GOALS['start_s']} s"
        lines.append(f"| `{name}` | {t['best_s']:.3f} s | {t['median_s']:.3f} s | {goal} |")
    w = r["watchdog"]
    lines += ["", "## Drive watchdog (0.5 s, pty Create 2, simulator's clock)", "",
              f"Last drive command → zero-speed command: median {w['median_s']:.3f} s, "
              f"max {w['max_s']:.3f} s over {w['trials']} trials (goal ≤ "
              f"{GOALS['watchdog_s']:.3f} s: deadline + one stream period).", "",
              "## kill -9 of `feeler live --behaviour explore` (pty Create 2)", "",
              "| run | processes | robot got stop | processes gone | ring gone | pose still |",
              "|---:|---:|---:|---:|---:|---|"]
    for k, run in enumerate(r["kill_parent"]["runs"], 1):
        def s(v):
            return "never" if v is None else f"{v:.3f} s"
        lines.append(f"| {k} | {run['processes']} | {s(run['stop_s'])} | "
                     f"{s(run['processes_gone_s'])} | {s(run['ring_gone_s'])} | "
                     f"{'yes' if run['pose_still'] else 'no'} |")
    lines += ["", "## kill -9 of `feeler live --robot pty --behaviour explore` (its own "
              "simulated Create 2, a child of the base process; read from `--robot-log`)", "",
              "| run | processes | robot drove | zero-speed command | processes gone | "
              "ring gone | pose still (for) |", "|---:|---:|---|---:|---:|---:|---|"]
    for k, run in enumerate(r["kill_parent_pty"]["runs"], 1):
        def s(v):
            return "never" if v is None else f"{v:.3f} s"
        still = (f"yes ({run['still_for_s']:.3f} s, until it exited)" if run["pose_still"]
                 else "no")
        lines.append(f"| {k} | {run['processes']} | {'yes' if run['drove'] else 'no'} | "
                     f"{s(run['stop_s'])} | {s(run['processes_gone_s'])} | "
                     f"{s(run['ring_gone_s'])} | {still} |")
    lines += ["", "Goals met: " + ", ".join(f"{k} {'yes' if v else 'NO'}"
                                            for k, v in r["goals_met"].items()), "",
              "## Machine", ""]
    lines += _common.machine_lines(report["machine"])
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/live_safety.py",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=None)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    repeats = args.repeats or (2 if args.quick else 5)
    out = _common.results_dir(args.out, args.quick)
    load_start, t0 = _common.load_average(), time.perf_counter()
    results = {"start_up": start_up(repeats), "watchdog": watchdog(3 if args.quick else 10),
               "kill_parent": kill_parent(1 if args.quick else 3),
               "kill_parent_pty": kill_parent_pty(1 if args.quick else 3)}
    kp = results["kill_parent"]["runs"]
    results["goals_met"] = {
        "start_up": all(t["best_s"] <= GOALS["start_s"] for n, t in results["start_up"].items()
                        if n.startswith("feeler")),
        "watchdog": results["watchdog"]["max_s"] <= GOALS["watchdog_s"],
        "kill_parent": all(
            r["pose_still"] and all(r[k] is not None and r[k] <= GOALS["kill_cleanup_s"]
                                    for k in ("stop_s", "processes_gone_s", "ring_gone_s"))
            for r in kp),
        "kill_parent_pty": all(
            r["drove"] and r["pose_still"] and r["simulator_child"]
            and all(r[k] is not None and r[k] <= GOALS["kill_cleanup_s"]
                    for k in ("stop_s", "processes_gone_s", "ring_gone_s"))
            for r in results["kill_parent_pty"]["runs"]),
    }
    report = {
        "command": _common.command(__file__, args_list), "date_utc": _common.utc_now(),
        "settings": {"repeats": repeats, "goals": GOALS, "wall_time_s": None},
        "machine": _common.machine_info(), "results": results,
    }
    _common.publish(report, render, stem="live_safety", out=out, load_start=load_start, t0=t0)
    return 0 if all(results["goals_met"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
