"""``feeler live``: classify a sensor stream in real time, optionally on a robot, and record it.

This module holds the command's options and its exit statuses; the run itself (its processes,
the base's behaviours, the summary) is :mod:`feeler.cli.live_run`, imported when the command
runs, so that ``feeler live --help`` starts in a fraction of a second.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from feeler.cli.common import add_bag_options, add_command
from feeler.errors import FeelerError, ParameterError

SUMMARY_KEYS = ("seconds", "samples", "classifications", "classification_rate_hz",
                "latency_ms_p50", "latency_ms_p99", "overruns", "dropped_samples",
                "worker_restarts", "hub_restarts", "bad_messages", "localizations",
                "localization_rate_hz", "status", "error")
SOURCES = "synthetic, file:PATH, soundcard, serial:PORT"
ROBOTS = "sim, pty, serial:PORT"
CONFIRM_RESULTS = 3  # transition: consecutive results of a new terrain before stopping
LOCALIZE_PERIOD_S = 0.1  # the pose belief is published at 10 Hz
ARENA_SEED = 0  # the arena the filter localises on: make_arena(rng=default_rng(0))
TABLE_CELL_M, TABLE_HEADINGS = 0.02, 64


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub, "live", "classify a sensor stream in real time (ring, workers, hub, robot)",
        details="Run the live runtime: a source writes a shared-memory ring, a classifier "
        "worker scores the latest window every period and publishes class log-likelihoods to "
        "a result hub (pyzmq on 127.0.0.1) that also integrates the robot's odometry; "
        "--localize adds a localisation worker. Prints a status line on stderr and a JSON "
        "summary at the end. Without --model, a small stationary naive Bayes is trained on "
        "synthetic whisker textures at start-up (vinyl, smooth_carpet, rough_carpet; 0.1 s "
        "windows at 2 kHz).",
        outputs="  JSON: " + ", ".join(SUMMARY_KEYS) + "\n  --record: MCAP with /samples, "
        "/result, /odometry, /pose, /contact, /source, /event\n  and the Foxglove topics "
        "(/scene, /tf, /pose/belief, /belief/gaussians, /whiskers,\n  /texture/probabilities, "
        "/log)",
        examples=["live --source synthetic --robot pty --seconds 10 --json s.json",
                  "live --robot pty --behaviour explore --localize particle --record run.mcap"
                  " && feeler dataset info run.mcap"],
    )
    p.add_argument("--source", default="synthetic",
                   help=f"where samples come from: {SOURCES} (default synthetic: the model's "
                   "sensor — rod or whisker — synthesised at its real rate)")
    p.add_argument("--model", type=Path, default=None,
                   help="a .skops model (feeler train); default: train a small whisker "
                   "naive Bayes on synthetic data at start-up")
    p.add_argument("--robot", default=None, help=f"drive a robot: {ROBOTS} (pty: a simulated "
                   "Create 2 on a pseudo-terminal, driven through the real serial driver)")
    p.add_argument("--behaviour", choices=("none", "explore", "transition"), default="none",
                   help="explore: drive, back off and turn on a bump; transition: drive on "
                   f"and stop once {CONFIRM_RESULTS} results in a row name another terrain "
                   "than the first (needs --robot)")
    p.add_argument("--localize", default=None, metavar="FILTER",
                   help="run a localisation filter (foveal, grid, particle, multi, ekf, "
                   "odometry) as a worker: odometry integrated by the hub since its previous "
                   "step, the classifier's latest texture log-likelihoods (and contact "
                   "distances on topic 'contact' when published) on the CrunchBot arena "
                   f"make_arena(seed {ARENA_SEED}); publishes the pose belief at "
                   f"{1 / LOCALIZE_PERIOD_S:g} Hz (topic 'pose'). Needs a model of the "
                   "arena's textures (the default model is)")
    p.add_argument("--seconds", type=float, default=10.0, help="run time, s (default 10)")
    p.add_argument("--period-s", type=float, default=0.1,
                   help="time between classifications, s (default 0.1)")
    p.add_argument("--smooth-switch-rate", type=float, default=None, metavar="R",
                   help="smooth the classifications causally along the run (an HMM forward "
                   "filter): R is the probability of a terrain change between two "
                   "classifications, e.g. 0.01 at 10 Hz for a change every 10 s; results then "
                   "also carry 'smoothed' and 'smoothed_label' (default: off)")
    p.add_argument("--record", type=Path, default=None, metavar="OUT.mcap",
                   help="record raw samples, results and odometry to MCAP (opens in Foxglove)")
    p.add_argument("--foxglove", type=int, nargs="?", const=8765, default=None, metavar="PORT",
                   help="serve the run over the Foxglove WebSocket protocol on 127.0.0.1:PORT "
                   "(default 8765; 0: a free port, printed on stderr): the channels of "
                   "--record's Foxglove topics (layout: docs/foxglove/feeler.json)")
    p.add_argument("--json", type=Path, default=None, metavar="OUT",
                   help="write the summary JSON here (default: standard output)")
    p.add_argument("--as-fast-as-possible", action="store_true",
                   help="file sources: replay without pacing and score every window of the "
                   "file (one per --period-s of sensor time; the ring then holds the whole "
                   "file)")
    p.add_argument("--rate-hz", type=float, default=None,
                   help="soundcard/serial sources: the device's sample rate")
    p.add_argument("--serial-format", choices=("line", "binary"), default="line",
                   help="serial sources: text lines of numbers or binary frames")
    add_bag_options(p, labels=False)  # file sources that are ROS bags: --topic SOURCE:=NAME
    p.add_argument("--robot-log", type=Path, default=None, metavar="OUT.json",
                   help="with --robot pty: the simulated Create 2 writes its JSON summary here "
                   "when it exits, whatever ended the run (final pose and wheel speeds, the "
                   "last drive and stop commands it received with their wall-clock times)")
    p.add_argument("--watchdog-s", type=float, default=0.5, metavar="S",
                   help="Create 2 robots: stop the wheels when no drive command came for S "
                   "seconds (default 0.5)")
    p.add_argument("--host", default=None,
                   help="put the hub on TCP at this address (default: ipc:// sockets in a "
                   "private 0700 directory, which only your user can connect to; a loopback "
                   "address is reachable by every local user)")
    p.add_argument("--allow-remote", action="store_true",
                   help="allow a non-loopback --host (needs --keys: peers authenticate with "
                   "CURVE keys)")
    p.add_argument("--keys", type=Path, default=None, metavar="DIR",
                   help="CURVE key directory of a remote hub (made by --make-keys)")
    p.add_argument("--make-keys", type=Path, default=None, metavar="DIR",
                   help="create a CURVE key directory (server and client key pairs, the client "
                   "authorised) and exit")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the default model, the synthetic source, the robot and the "
                   "filter")
    p.add_argument("--quiet", action="store_true", help="no status line")
    p.set_defaults(func=cmd_live)


# -- inputs ----------------------------------------------------------------------------------


def parse_kind(text: str | None, valid: tuple[str, ...], what: str) -> tuple[str | None, str]:
    """``("serial", "/dev/ttyUSB0")`` from ``serial:/dev/ttyUSB0``; ParameterError if unknown."""
    if text is None:
        return None, ""
    kind, _, arg = text.partition(":")
    ok = kind in valid and (bool(arg) == (kind in ("file", "serial")))
    if not ok:
        opts = SOURCES if what == "source" else ROBOTS
        raise ParameterError(f"unknown {what} {text!r}; valid: {opts}")
    return kind, arg


def cmd_live(args: argparse.Namespace) -> int:
    """Run (or, with ``--make-keys``, make a key directory), then write the summary whatever
    happened: after a failure it holds the reason (``status`` "error", ``error``) and the
    error propagates as one line (exit 2); after SIGINT or SIGTERM ``status`` is
    "interrupted" and the exit status 130."""
    from feeler.cli.live_run import _Tally, run_live
    from feeler.cli.main import EXIT_INTERRUPTED

    if args.make_keys is not None:
        from feeler.runtime.access import make_keys

        print(make_keys(args.make_keys))
        return 0
    tally = _Tally()
    try:
        summary = run_live(args, tally)
    except FeelerError as exc:
        if tally.sup is not None:  # the run had started: its summary says why it ended
            _write_summary(args, tally.summary("error", str(exc)))
        raise
    except KeyboardInterrupt:
        if tally.sup is not None:
            _write_summary(args, tally.summary("interrupted"))
        raise
    _write_summary(args, summary)
    if summary["status"] == "interrupted":
        print("feeler: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _write_summary(args: argparse.Namespace, summary: dict[str, Any]) -> None:
    from feeler._files import write_json

    if args.json is not None:
        from feeler.experiments.record import with_provenance

        write_json(with_provenance(summary, args.seed), args.json)
    else:
        print(json.dumps(summary, indent=2))
