"""The run behind ``feeler live``: its processes, the base's behaviours, the summary.

:func:`run_live` starts the supervisor's children (hub, source, classifier worker, and on
demand the robot base and a localisation worker), follows the hub's messages, records them and
keeps a :class:`_Tally` from which the summary is made at any moment, also after a failure.
"""

from __future__ import annotations

import argparse
import logging
import math
import signal
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from feeler._files import check_output_file
from feeler._validation import check_real
from feeler.cli.common import match_model
from feeler.cli.live import (
    ARENA_SEED,
    CONFIRM_RESULTS,
    LOCALIZE_PERIOD_S,
    TABLE_CELL_M,
    TABLE_HEADINGS,
    parse_kind,
)
from feeler.errors import FeelerError, ParameterError
from feeler.models import StationaryNaiveBayes, TrainedModel, load_model, save_model
from feeler.runtime.hub import HubClient, HubConfig, Subscriber
from feeler.runtime.record import SCHEMAS
from feeler.runtime.ring import RingReader, WriterGone
from feeler.runtime.supervisor import SourceSpec, Supervisor
from feeler.signals import Recording, make_windows, read_recording

logger = logging.getLogger(__name__)


def default_model(seed: int) -> TrainedModel:
    """CrunchBot's classifier on synthetic whisker textures: naive Bayes, 0.1 s windows."""
    from feeler.synth import synth_whisker_texture_dataset

    recs = synth_whisker_texture_dataset(seconds_per_class=6.0, runs_per_class=2, seed=seed)
    w = make_windows(recs, window_s=0.1)
    nb = StationaryNaiveBayes().fit(w.X, w.y)
    return TrainedModel(nb, window_s=0.1, rate_hz=w.rate_hz, channels=tuple(w.channels),
                        classes=tuple(str(c) for c in nb.classes_),
                        info={"trained": "feeler live default: synthetic whisker textures"})


def synthetic_recording(model: TrainedModel, seed: int, seconds_per_class: float = 3.0
                        ) -> Recording:
    """The model's sensor over each of its classes in turn (looped by the source)."""
    from feeler import synth
    from feeler.synth.whisker import CHANNELS as WHISKER_CHANNELS

    if tuple(model.channels) == WHISKER_CHANNELS:
        known = set(synth.WHISKER_TEXTURES.names())
        make = lambda c, k: synth.whisker_brush_recording(  # noqa: E731
            c, seconds_per_class, rng=synth.run_seed(seed, c, 100 + k))
    else:
        known = set(synth.ROD_PRESETS.names())
        make = lambda c, k: synth.synth_rod_recording(  # noqa: E731
            c, seconds_per_class, rng=synth.run_seed(seed, c, 100 + k),
            rate_hz=model.rate_hz)
    classes = [c for c in model.classes if c in known]
    if not classes:
        raise ParameterError(f"--source synthetic cannot synthesise the model's classes "
                             f"{list(model.classes)}; use a file or device source")
    parts = [make(c, k) for k, c in enumerate(classes)]
    x = np.concatenate([r.samples for r in parts], axis=1)
    return Recording(x, parts[0].rate_hz, channels=parts[0].channels, run_id="synthetic")


def source_spec(args: argparse.Namespace, model: TrainedModel) -> SourceSpec:
    kind, arg = parse_kind(args.source, ("synthetic", "file", "soundcard", "serial"), "source")
    cap = max(10.0, 4 * model.window_s)
    if kind == "synthetic":
        rec = synthetic_recording(model, args.seed)
        return SourceSpec("recording", {"recording": rec, "loop": True}, capacity_s=cap)
    if kind == "file":
        rec = read_recording(arg, topics=args.topics, resample_hz=args.resample_hz)
        rec = match_model(rec, model, arg, args.model or "feeler live's default model")
        if args.as_fast_as_possible:  # the ring holds the whole file: every window is scored
            cap = max(cap, rec.n_samples / rec.rate_hz + 1.0)
        return SourceSpec("recording", {"recording": rec, "loop": False,
                                        "realtime": not args.as_fast_as_possible},
                          capacity_s=cap)
    rate = args.rate_hz or model.rate_hz
    if kind == "soundcard":
        return SourceSpec("soundcard", {"rate_hz": rate, "n_channels": len(model.channels)},
                          capacity_s=cap)
    return SourceSpec("serial", {"port": arg, "n_channels": len(model.channels), "rate_hz": rate,
                                 "fmt": args.serial_format}, capacity_s=cap)


# -- the base: robot, odometry, behaviour (its own process) ----------------------------------


class BaseBehaviour:
    """What the base does each period, after reporting its odometry to the hub.

    - ``none``: nothing (the robot stays where it is);
    - ``explore``: drive ahead at ``speed_mps``; on a bump, back off for ``back_s`` at
      ``back_mps``, then turn on the spot at ``turn_radps`` for a random 0.3–1.2 s, then ahead
      again (CrunchBot's random exploration);
    - ``transition``: drive ahead at ``slow_mps`` and stop once :data:`CONFIRM_RESULTS`
      classifier results in a row name another terrain than the first (the rod paper's live
      experiment), publishing an ``event`` of kind ``transition``.

    Parameters
    ----------
    kind : {"none", "explore", "transition"}
    rng : numpy.random.Generator
        Draws the turn times.
    """

    speed_mps, slow_mps, back_mps, back_s, turn_radps = 0.15, 0.1, -0.1, 0.5, 1.0

    def __init__(self, kind: str, rng: np.random.Generator) -> None:
        if kind not in ("none", "explore", "transition"):
            raise ParameterError(f"unknown behaviour {kind!r}; valid: none, explore, transition")
        self.kind, self.rng = kind, rng
        self.backing_until = self.turning_until = -math.inf
        self.stopped = False
        self.bumps = 0
        self._last_seq: tuple | None = None
        self._first_label: str | None = None
        self._candidate: str | None = None
        self._run = 0

    def step(self, robot, hub: HubClient, now: float) -> None:
        """One period at time ``now`` (s, any monotonic clock)."""
        odo = robot.odometry()
        pose = [float(v) for v in odo.pose]
        hub.send_odometry(odo.dx_m, odo.dy_m, odo.dtheta_rad, pose=pose)
        if self.kind == "explore":
            self._explore(robot, now)
        elif self.kind == "transition" and not self.stopped:
            self._transition(robot, hub, pose)

    def _explore(self, robot, now: float) -> None:
        if robot.contacts().bumped and now >= self.backing_until:
            self.bumps += 1
            self.backing_until = now + self.back_s
            self.turning_until = self.backing_until + self.rng.uniform(0.3, 1.2)
        if now < self.backing_until:
            robot.drive(self.back_mps, 0.0)
        elif now < self.turning_until:
            robot.drive(0.0, self.turn_radps)
        else:
            robot.drive(self.speed_mps, 0.0)

    def _transition(self, robot, hub: HubClient, pose: list[float]) -> None:
        msg = hub.latest("result")
        data = msg["data"] if msg else None
        if data is not None and (data.get("pid"), data["seq"]) != self._last_seq:
            self._last_seq = (data.get("pid"), data["seq"])
            label = data["label"]
            if self._first_label is None:
                self._first_label = label
            self._run = self._run + 1 if label == self._candidate else 1
            self._candidate = label
            if label != self._first_label and self._run >= CONFIRM_RESULTS:
                robot.stop()
                self.stopped = True
                hub.publish("event", {"kind": "transition", "from": self._first_label,
                                      "to": label, "end_s": data["end_s"], "pose": pose})
                return
        robot.drive(self.slow_mps, 0.0)


def base_main(kind: str, port: str, endpoints: dict, behaviour: str, seed: int,
              period_s: float, watchdog_s: float, robot_log: str | None, ctx) -> None:
    """Process entry: open the robot, push its odometry to the hub, run the behaviour.

    Fail-safe: the driver's watchdog stops the wheels when this loop stalls for
    ``watchdog_s``; the wheels are stopped the moment the parent dies (the lifeline), while
    the hub is unreachable, and whenever this process leaves its loop; a robot that fails
    (its port, its stream) ends the process with the reason reported to the parent.
    """
    from feeler.robots import Brake, Create2Driver, KinematicRobot, SimulatedCreate2Process
    from feeler.runtime.hub import HubTimeout

    sim = SimulatedCreate2Process(seed=seed, record=robot_log) if kind == "pty" else None
    try:
        device = (KinematicRobot() if kind == "sim"
                  else Create2Driver(sim.port if sim else port, watchdog_s=watchdog_s))
        with device, HubClient(endpoints) as hub:
            # the parent died: stop the wheels from the lifeline's thread, and for good (a
            # step of the loop below half done cannot set them moving again)
            robot = Brake(device)
            ctx.on_parent_death(robot.engage)
            ctx.send({"robot": kind})
            base = BaseBehaviour(behaviour, np.random.default_rng(seed))
            while not ctx.should_stop():
                time.sleep(period_s)
                robot.check()
                try:
                    base.step(robot, hub, time.monotonic())
                except HubTimeout as exc:  # the hub is gone (restarting?): stand still
                    robot.stop()
                    logger.warning("base: %s; wheels stopped until it answers", exc)
            robot.stop()
    finally:
        if sim is not None:
            sim.close()


# -- localisation (its own process) ---------------------------------------------------------


def live_layout():
    """The live whiskered body: the stream's one floor whisker (CrunchBot's left one) and the
    four object whiskers of :data:`~feeler.body.CRUNCHBOT_LAYOUT`."""
    from feeler.body import CRUNCHBOT_LAYOUT, WhiskerLayout

    lay = CRUNCHBOT_LAYOUT
    return WhiskerLayout(floor_xy_m=lay.floor_xy_m[:1], object_base_xy_m=lay.object_base_xy_m,
                         object_angle_rad=lay.object_angle_rad,
                         whisker_length_m=lay.whisker_length_m, body_radius_m=lay.body_radius_m)


def live_arena():
    from feeler.world import make_arena

    return make_arena(rng=np.random.default_rng(ARENA_SEED))


def check_filter_name(name: str) -> None:
    from feeler.localization import FILTERS

    if name not in FILTERS:
        raise ParameterError(f"unknown --localize filter {name!r}; valid: "
                             f"{', '.join(FILTERS.names())}")


def check_localize(name: str, model: TrainedModel) -> None:
    """ParameterError unless ``name`` is a filter and the model classifies the arena's textures."""
    check_filter_name(name)
    textures = tuple(live_arena().world.terrain.legend)
    if sorted(model.classes) != sorted(textures):
        raise ParameterError(f"--localize needs a model of the arena's textures {textures}; "
                             f"the model classifies {tuple(model.classes)}")


def make_observe(n_object: int, distance_sigma_m: float = 0.005):
    """``observe(result, contact)`` for :class:`~feeler.runtime.localize.LocalizationWorker`:
    the result's log-likelihoods as the floor whisker's row; contact distances (``None`` = no
    contact) when a ``contact`` message of the right length came with it."""
    from feeler.body import TactileObservation

    def observe(result: dict, contact: dict | None):
        d = np.full(n_object, np.nan)
        got = contact.get("distance_m") if contact else None
        if isinstance(got, list) and len(got) == n_object:
            d = np.array([np.nan if v is None else float(v) for v in got])
        elif got is not None:
            logger.warning("contact message with %r instead of %d distances; ignored", got,
                           n_object)
        return TactileObservation(np.asarray(result["loglik"], dtype=float)[None, :], d,
                                  tuple(result["classes"]), distance_sigma_m=distance_sigma_m,
                                  time_s=float(result["end_s"]))

    return observe


def localize_main(name: str, endpoints: dict, seed: int, period_s: float, ctx) -> None:
    """Process entry: build the arena's tables and the filter, run the localisation worker."""
    from feeler.localization import FILTERS, LikelihoodTables, MotionNoise, make_filter
    from feeler.runtime.localize import LocalizationWorker

    should_stop = ctx.should_stop
    arena = live_arena()
    layout = live_layout()
    tables = LikelihoodTables.from_arena(arena, layout, cell_m=TABLE_CELL_M,
                                         n_headings=TABLE_HEADINGS)
    observe = make_observe(layout.n_object)

    def started():
        filt = make_filter(name, tables, MotionNoise())
        if FILTERS.get(name).global_start:
            return filt.reset(seed)
        s = arena.size_m  # a local filter starts from the moments of the uniform distribution
        return filt.reset(seed, pose=np.array([s / 2, s / 2, 0.0]),
                          cov=np.diag([s * s / 12, s * s / 12, math.pi**2 / 3]))

    # a throw-away filter takes the compile time of the first steps (numba), so that the
    # first real step is on time
    textures = tuple(arena.world.terrain.legend)
    started().predict(np.zeros(3)).update(observe(
        {"loglik": [0.0] * len(textures), "classes": textures, "end_s": 0.0}, None)).estimate()
    if should_stop():
        return
    worker = LocalizationWorker(started(), observe, HubClient(endpoints), name="localizer")
    try:
        worker.run(period_s, should_stop)
    finally:
        worker.close()


# -- the run ---------------------------------------------------------------------------------


class _StopRequest:
    """SIGINT/SIGTERM set a flag, handled between messages (never mid-write)."""

    def __init__(self) -> None:
        self.requested = False
        self._old: dict[int, Any] = {}

    def __enter__(self) -> _StopRequest:
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._set)
        return self

    def _set(self, *_):
        self.requested = True

    def __exit__(self, *exc) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)


def _status(t: float, samples: int, n: int, rate: float, label: str, drops: int,
            restarts: int) -> str:
    return (f"live {t:6.1f} s  samples {samples:>9}  results {n:>5} ({rate:4.1f} Hz)  "
            f"class {label:<14}  dropped {drops}  restarts {restarts}")


class _Tally:
    """What the run has seen so far; :meth:`summary` at any moment (also after a failure)."""

    def __init__(self) -> None:
        self.latencies: list[float] = []
        self.n_results = self.samples = self.source_dropped = 0
        self.n_poses = self.pose_first = self.pose_last = 0
        self.pub_first = self.pub_last = 0
        self.t_start: float | None = None
        self.t_end: float | None = None
        self.label = "-"
        self.sup: Supervisor | None = None
        self.reader: RingReader | None = None
        self.stats: dict[str, Any] = {}
        self.bad_seen = 0  # messages the run's own subscriber refused

    def summary(self, status: str = "ok", error: str | None = None) -> dict[str, Any]:
        lat = self.latencies

        def pct(q: float) -> float | None:
            return round(float(np.percentile(lat, q)), 3) if lat else None

        end = self.t_end if self.t_end is not None else time.monotonic()
        reader, sup = self.reader, self.sup
        lost = reader.lost_samples if reader is not None else 0
        return {
            "seconds": round(end - self.t_start, 3) if self.t_start is not None else 0.0,
            "samples": self.samples,
            "classifications": self.n_results,
            # results per second while classifying: the intervals between the first and the
            # last result, on the worker's clock (when each was published)
            "classification_rate_hz": _rate(self.n_results, self.pub_first, self.pub_last),
            "latency_ms_p50": pct(50),
            "latency_ms_p99": pct(99),
            "overruns": reader.overruns if reader is not None else 0,
            "dropped_samples": lost + self.source_dropped,
            "worker_restarts": sup.restarts if sup is not None else 0,
            "hub_restarts": sup.hub_restarts if sup is not None else 0,
            "bad_messages": int(self.stats.get("bad_messages", 0)) + self.bad_seen,
            "localizations": self.n_poses,
            "localization_rate_hz": _rate(self.n_poses, self.pose_first, self.pose_last),
            "status": status,
            "error": error,
        }


def _check_args(args: argparse.Namespace) -> tuple[str | None, str, HubConfig]:
    if not (isinstance(args.seconds, int | float) and math.isfinite(args.seconds)
            and args.seconds > 0):
        raise ParameterError(f"--seconds must be > 0, got {args.seconds}")
    check_real("watchdog_s", args.watchdog_s, low=0, low_open=True)
    if args.smooth_switch_rate is not None:
        check_real("smooth_switch_rate", args.smooth_switch_rate, low=0, high=1, low_open=True,
                   high_open=True)
    robot_kind, robot_port = parse_kind(args.robot, ("sim", "pty", "serial"), "robot")
    if args.behaviour != "none" and robot_kind is None:
        raise ParameterError(f"--behaviour {args.behaviour} needs a --robot")
    parse_kind(args.source, ("synthetic", "file", "soundcard", "serial"), "source")
    if args.localize is not None:
        check_filter_name(args.localize)
    hub_cfg = HubConfig(host=args.host, allow_remote=args.allow_remote,
                        keys=None if args.keys is None else str(args.keys))
    if args.robot_log is not None and robot_kind != "pty":
        raise ParameterError("--robot-log is the simulated Create 2's summary: it needs "
                             f"--robot pty, got --robot {args.robot}")
    for out in (args.record, args.json, args.robot_log):
        if out is not None:
            check_output_file(out)
    return robot_kind, robot_port, hub_cfg


def run_live(args: argparse.Namespace, tally: _Tally | None = None) -> dict[str, Any]:
    """Run ``feeler live``; returns the summary (the keys of :data:`SUMMARY_KEYS`).

    Raises FeelerError (one line) when a part of the run fails, KeyboardInterrupt on SIGINT or
    SIGTERM during start-up; ``tally`` then still holds what the run saw.
    """
    tally = tally if tally is not None else _Tally()
    robot_kind, robot_port, hub_cfg = _check_args(args)
    tmp = tempfile.TemporaryDirectory(prefix="feeler-live-")
    with tmp, _StopRequest() as stop, Supervisor() as sup:
        tally.sup = sup

        def started() -> None:
            if stop.requested:
                raise KeyboardInterrupt

        if args.model is None:
            model = default_model(args.seed)
            model_path = save_model(Path(tmp.name) / "default.skops", model)
        else:
            model, model_path = load_model(args.model), args.model
        if args.localize is not None:
            check_localize(args.localize, model)
        spec = source_spec(args, model)
        started()
        endpoints = sup.start_hub(hub_cfg)
        sub = Subscriber(endpoints)  # before the source: its first messages are not missed
        rec = None
        try:
            ring = sup.start_source(spec)
            started()
            tally.reader = reader = RingReader(ring["ring"], stale_s=2.0, start="oldest")
            sup.start_worker("classifier", str(model_path), period_s=args.period_s,
                             smooth_switch_rate=args.smooth_switch_rate,
                             paced=not args.as_fast_as_possible)
            if robot_kind is not None:
                sup.start_reporting("base", base_main, (
                    robot_kind, robot_port, endpoints, args.behaviour, args.seed, 0.05,
                    args.watchdog_s, None if args.robot_log is None else str(args.robot_log)))
                started()
            if args.localize is not None:
                sup.start("localizer", localize_main, (args.localize, endpoints, args.seed,
                                                       LOCALIZE_PERIOD_S), restart=True)
            from feeler.foxglove.live import open_live_output  # the recording, Foxglove

            rec = open_live_output(args.record, args.foxglove,
                                   {"command": " ".join(sys.argv),
                                    "model": str(args.model or "default")},
                                   arena_seed=ARENA_SEED if args.localize is not None else None)
            if rec is not None and rec.server is not None:
                print(f"Foxglove WebSocket: ws://127.0.0.1:{rec.server.port}", file=sys.stderr,
                      flush=True)
            _loop(args, sup, sub, reader, ring, rec, stop, tally, model)
            return tally.summary("interrupted" if stop.requested else "ok")
        finally:
            tally.t_end = tally.t_end or time.monotonic()
            sub.close()
            if tally.reader is not None:
                tally.reader.close()
            if rec is not None:
                rec.close()


def _rate(n: int, first_ns: int, last_ns: int) -> float:
    """Messages per second between the first and the last of ``n`` (their publish stamps)."""
    if n < 2 or last_ns <= first_ns:
        return 0.0
    return round((n - 1) / ((last_ns - first_ns) * 1e-9), 3)


_WHO = {"base": "the robot base", "source": "the source", "hub": "the hub",
        "classifier": "the classifier worker", "localizer": "the localisation worker"}


def _check_children(sup: Supervisor) -> None:
    """FeelerError naming the first part of the run that is down for good."""
    for name in sup.check():
        raise FeelerError(f"{_WHO.get(name, name)} stopped: {sup.failure(name)}")


def _poll_stats(client: HubClient, sup: Supervisor, tally: _Tally) -> None:
    try:
        tally.stats = client.stats()
    except FeelerError:  # a hub that is down is the supervisor's to restart: try later
        return
    sup.hub_seed = tally.stats


def _take(topic: str, data: dict, tally: _Tally) -> None:
    """Count one message of the hub's (validated by the subscriber)."""
    if topic == "result":
        tally.pub_last = data["published_ns"]
        if tally.n_results == 0:
            tally.pub_first = tally.pub_last
        tally.n_results += 1
        tally.label = data["label"]
        tally.latencies.append((data["published_ns"] - data["sample_time_ns"]) * 1e-6)
    elif topic == "pose":
        tally.pose_last = data["published_ns"]
        if tally.n_poses == 0:
            tally.pose_first = tally.pose_last
        tally.n_poses += 1


def _loop(args, sup, sub, reader, ring, rec, stop, tally: _Tally, model) -> None:
    rate_hz, channels = ring["rate_hz"], ring["channels"]
    localizing = args.localize is not None
    seen = {"result": False, "pose": not localizing}  # every worker has published once
    wait_until = time.monotonic() + 60.0  # first result: the workers have started
    next_status = next_stats = 0.0
    tty = sys.stderr.isatty()
    ended_at = None
    final_samples = None
    window = round(model.window_s * model.rate_hz)
    hop = max(1, round(args.period_s * model.rate_hz))
    last_end = 0
    with sup.client(timeout_s=0.5) as stats_client:
        while not stop.requested:
            now = time.monotonic()
            if tally.t_start is not None and now - tally.t_start >= args.seconds:
                break
            if tally.t_start is None and now > wait_until and ended_at is None:
                who = "classifier" if not seen["result"] else "localisation"
                raise FeelerError(f"the {who} worker published nothing within 60 s")
            try:
                chunk = reader.read_new()
            except WriterGone:
                raise FeelerError(f"the source stopped writing ring {ring['ring']}") from None
            if chunk is not None and chunk.samples.shape[1]:
                tally.samples += chunk.samples.shape[1]
                if rec is not None:
                    rec.write("/samples", {"start_sample": chunk.start, "rate_hz": rate_hz,
                                           "channels": channels,
                                           "samples": chunk.samples.tolist()}, time.time_ns())
            while (m := sub.recv(timeout_s=0.005)) is not None:
                topic, msg = m
                data = msg["data"]
                if topic in seen and tally.t_start is None:
                    seen[topic] = True
                    if all(seen.values()):  # the timed run starts once every worker publishes
                        tally.t_start = time.monotonic()
                if tally.t_start is not None and topic in ("result", "pose"):
                    _take(topic, data, tally)
                    if topic == "result":
                        last_end = max(last_end, data["end_sample"])
                elif topic == "source":
                    tally.source_dropped = data["dropped"]
                    if data.get("final"):
                        ended_at = time.monotonic()
                        final_samples = data["samples"]
                if rec is not None and f"/{topic}" in SCHEMAS:
                    rec.write(f"/{topic}", data, time.time_ns())
            tally.bad_seen = sub.bad
            _check_children(sup)
            if now >= next_stats:
                next_stats = now + 1.0
                _poll_stats(stats_client, sup, tally)
            if ended_at is not None and reader.cursor == reader.written:  # a file has ended
                waited = now - ended_at
                if args.as_fast_as_possible:  # every window of the file has been scored
                    if last_end + hop > final_samples or final_samples < window:
                        break
                    if waited > 30.0:
                        raise FeelerError(f"the classifier scored the file up to sample "
                                          f"{last_end} of {final_samples} within 30 s")
                elif (tally.t_start is not None and waited > 2 * args.period_s) or waited > 30:
                    break
            if not args.quiet and now >= next_status and tally.t_start is not None:
                next_status = now + (0.5 if tty else 2.0)
                el = max(0.0, now - tally.t_start)
                line = _status(el, tally.samples, tally.n_results,
                               tally.n_results / el if el > 0 else 0.0, tally.label,
                               reader.lost_samples + tally.source_dropped, sup.restarts)
                print(("\r" + line) if tty else line, end="" if tty else "\n",
                      file=sys.stderr, flush=True)
        tally.t_end = time.monotonic()
        if tty and not args.quiet:
            print(file=sys.stderr)
        stats_client.timeout_ms = 2000
        _poll_stats(stats_client, sup, tally)


