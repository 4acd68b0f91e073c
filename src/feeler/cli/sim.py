"""``feeler sim contour``: a blind robot follows a paving track by feel (rod paper, §V)."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
import time
from pathlib import Path

from feeler import __version__
from feeler._files import check_output_file
from feeler.cli.common import add_command, dump_json, progress
from feeler.cli.localize import register_localize
from feeler.cli.names import defaults_of, names_of
from feeler.cli.rod_tables import register_rod_tables
from feeler.cli.slam import register_slam
from feeler.cli.switching import register_switching
from feeler.cli.transition import register_table2, register_transition
from feeler.errors import DataError, ParameterError

# numpy, the simulator, the classifier and matplotlib are imported by the commands that use
# them, so that building the parsers (every ``--help``) imports none of them.


def _csv(text: str) -> tuple[str, ...]:
    return tuple(t.strip() for t in text.split(",") if t.strip())


def _pose(text: str) -> tuple[float, float, float]:
    try:
        values = [float(t) for t in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected X,Y,THETA (m, m, rad), got {text!r}")
    return (values[0], values[1], values[2])


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(sub, "sim", "simulations with plots and metrics",
                    examples=["sim contour --loops 3 --json contour.json",
                              "sim transition --pair carpet,computer_room --train-s 40",
                              "sim table1 --seeds 0-4 --json table1.json"])
    sims = p.add_subparsers(dest="sim", required=True, metavar="SIMULATION")
    c = add_command(
        sims, "contour",
        "contour following on a paving track with two rod sensors (Giguère & Dudek 2009)",
        details="Drive a robot with two rod sensors around a paving track on grass. Its "
        "only sense of the track is the paper's classifier (8 features, MLP 20-20) on the "
        "sensors' latest windows; the sensors play back recorded test runs (or synthesise "
        "signal) of the terrain under them. Reports how often each sensor is on the track, "
        "the loops completed and whether the robot got lost (exit status 1 if it did).",
        outputs="  --out DIR: DIR/trajectory.png\n"
        "  --json: loops, target_loops, lost, lost_reason, left_on_track, right_on_track\n"
        "  (fractions of the time), sim_seconds, wall_seconds, realtime_factor, the setup\n"
        "  and more: every key in docs/cli.md",
        examples=["sim contour --loops 3 --out contour --json contour.json",
                  "sim contour --map track.yaml --start 1,2,0 --loops 1"],
    )
    c.add_argument("--map", default=None, metavar="FILE",
                   help="map file (YAML + PNG) of a paving loop on grass; default: the "
                   "generated track. Laps are then counted by winding angle")
    c.add_argument("--start", type=_pose, default=None, metavar="X,Y,THETA",
                   help="start pose on a --map (default: found on the loop)")
    c.add_argument("--loops", type=int, default=10, help="loops to drive (default 10)")
    c.add_argument("--max-sim-s", type=float, default=None,
                   help="simulated time limit, s (default: 60 s + 4 × loops × lap length / V)")
    c.add_argument("--seed", type=int, default=0, help="seeds data, classifier, track and run")
    c.add_argument("--sensor", default="playback", choices=names_of("feeler.experiments.contour:SENSORS"),
                   help="play back the held-out test runs (the paper's way) or synthesise")
    c.add_argument("--window-s", type=float, default=1.0, help="classifier window, s")
    c.add_argument("--decision-s", type=float, default=0.2, help="time between decisions, s")
    c.add_argument("--turn-rate", type=float, default=None, metavar="RAD_PER_S",
                   help="θ̇_TR (default "
                   f"{defaults_of('feeler.control:FollowerConfig').turn_rate_radps:g} rad/s)")
    c.add_argument("--seconds-per-class", type=float, default=300.0,
                   help="synthetic data per surface, s (default 300)")
    c.add_argument("--runs-per-class", type=int, default=6,
                   help="synthetic runs per surface (default 6; about 30 %% are held out)")
    c.add_argument("--surfaces", type=_csv, default=None, metavar="A,B,...",
                   help="surfaces to train on (default: the paper's ten)")
    c.add_argument("--difficulty", type=float, default=1.0, help="synthetic data difficulty")
    c.add_argument("--out", default=None, metavar="DIR", help="write trajectory.png here")
    c.add_argument("--json", default=None, metavar="OUT",
                   help="write the metrics as JSON ('-': stdout)")
    c.add_argument("--record", default=None, metavar="OUT.mcap",
                   help="record the run to MCAP for Foxglove: the track, the robot's pose, "
                   "its sensors on or off the track, the classifier's track probability and "
                   "the follower's states on Foxglove's schemas (docs/foxglove/feeler.json)")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.set_defaults(func=cmd_contour, output_files=("json", "record"), output_dirs=("out",))
    register_transition(sims)
    register_table2(sims)
    register_rod_tables(sims)
    register_switching(sims)
    register_localize(sims)
    register_slam(sims)


def _track(args: argparse.Namespace, track_terrain: str):
    import numpy as np

    from feeler.sim import RasterTrack
    from feeler.world import load_map, make_track

    if args.map is None:
        if args.start is not None:
            raise ParameterError("--start needs --map (the generated track has its own start)")
        return make_track(rng=np.random.default_rng(args.seed))
    world = load_map(args.map)
    terrain = world.terrain
    if track_terrain not in terrain.legend:
        raise DataError(f"{args.map}: a contour track must be {track_terrain!r} on grass; the "
                        f"map's terrains are {', '.join(terrain.legend)}")
    start = None if args.start is None else np.array(args.start)
    return RasterTrack.from_map(terrain, track_terrain=track_terrain, start_pose=start)


def cmd_contour(args: argparse.Namespace) -> int:
    from feeler.control import FollowerConfig, run_contour
    from feeler.experiments.contour import ContourExperimentConfig, build_setup
    from feeler.viz import save_figure
    from feeler.viz.trajectory import trajectory_figure

    t0 = time.perf_counter()
    follower = FollowerConfig() if args.turn_rate is None else FollowerConfig(
        turn_rate_radps=args.turn_rate)
    cfg = ContourExperimentConfig(
        loops=args.loops, seed=args.seed, seconds_per_class=args.seconds_per_class,
        runs_per_class=args.runs_per_class, difficulty=args.difficulty,
        surfaces=args.surfaces, window_s=args.window_s, decision_s=args.decision_s,
        sensor=args.sensor, follower=follower, max_sim_s=args.max_sim_s,
        figure_loops=min(10, args.loops),
    )
    track = _track(args, cfg.run.track_terrain)
    setup = build_setup(cfg, track=track)
    setup_s = time.perf_counter() - t0
    print(f"track {track.length_m:.0f} m; {setup.info['sensor']}; classifier on "
          f"{setup.info['train_windows']} windows of {len(setup.info['classes'])} surfaces "
          f"({setup_s:.0f} s)", file=sys.stderr)
    with (progress(cfg.loops, "loops", enabled=not args.no_progress) as tick,
          _contour_recording(args.record, setup, cfg) as show):
        result = run_contour(setup.track, setup.sensor, setup.classifier, setup.follower,
                             loops=cfg.loops, max_sim_s=cfg.max_sim_s, seed=cfg.seed,
                             progress=tick, config=cfg.run, on_step=show)
    out = result.to_dict()
    out.update(setup_seconds=round(setup_s, 2), map=args.map or "generated track",
               track_length_m=float(track.length_m), sensor=args.sensor,
               window_s=args.window_s, decision_s=args.decision_s,
               feeler_version=__version__, setup=setup.info)
    state = f"LOST ({result.lost_reason})" if result.lost else "not lost"
    print(f"{result.loops}/{cfg.loops} loops, {state}; left sensor on the track "
          f"{100 * result.left_on_track:.1f} %, right {100 * result.right_on_track:.1f} %; "
          f"{result.sim_seconds:.0f} s simulated in {result.wall_seconds:.1f} s "
          f"({result.realtime_factor:.0f}× real time)")
    if args.out is not None:
        path = Path(args.out) / "trajectory.png"
        # save_figure writes the PNG and its SVG twin atomically itself
        save_figure(trajectory_figure(setup.track, result, loops=cfg.figure_loops), path)
        out["figure"] = str(path)
    if args.record is not None:
        out["recording"] = {"path": str(args.record), "steps": show.steps}
    dump_json(out, args.json)
    return 0 if not result.lost else 1


@contextlib.contextmanager
def _contour_recording(path: str | None, setup, cfg):
    """A :class:`feeler.foxglove.runs.ContourShow` recording into ``path`` (None: nothing)."""
    if path is None:
        yield None
        return
    from feeler.foxglove.runs import ContourShow, recording
    from feeler.world import World

    check_output_file(path)
    mounts = {m.name: (m.x_m, m.y_m) for m in cfg.run.robot.mounts}
    meta = {"command": "feeler sim contour", "seed": str(cfg.seed), "loops": str(cfg.loops)}
    with recording(path, meta) as (_, sink):
        yield ContourShow(sink, World(terrain=setup.track.map), mounts,
                          tuple(setup.classifier.sensors), cfg.run.track_terrain)
