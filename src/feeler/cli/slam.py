"""``feeler sim slam``: the whiskered robot learns its arena's floor map by feel while it
localises (tactile SLAM)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from feeler._files import check_output_file, write_json
from feeler.cli.common import add_command, progress
from feeler.cli.names import defaults_of, names_of

OBSERVATIONS = names_of("feeler.experiments.localization:OBSERVATIONS")
KNOWN = names_of("feeler.localization.slam:KNOWN")

__all__ = ["cmd_slam", "register_slam"]


def register_slam(sim_subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``slam`` command to the ``feeler sim`` sub-commands."""
    d = defaults_of("feeler.experiments.slam:SlamConfig")
    p = add_command(
        sim_subparsers,
        "slam",
        "tactile SLAM: the whiskered robot learns the tile textures while it localises",
        details="CrunchBot explores the 2.5 m arena of sim localize with body whisks, from "
        "the same tracked start, but does not know the tiles' textures: a Rao-Blackwellised "
        "particle filter learns a texture posterior per 0.5 m tile in every particle from the "
        "floor whiskers and weighs the particles by how well their own map predicts each "
        "reading and by the object whiskers' contacts with the known walls (and obstacles). "
        "The known-map particle filter runs beside it on the same stream.",
        outputs="  --json: runs, seconds, particles, known, observations, map_accuracy (one per "
        "run: free tiles\n  whose most probable texture is right), map_accuracy_median, "
        "map_accuracy_crossed (free tiles\n  the floor whiskers crossed), "
        "map_accuracy_crossed_median, map_log_loss, map_log_loss_median,\n  median_error_m, "
        "final_error_m, odometry_median_error_m, odometry_final_error_m,\n  "
        "better_than_odometry_fraction, known_map_median_error_m, ms_per_step,\n  "
        "map_accuracy_over_time (times_s, median), config, provenance; with --record, "
        "recording\n  --record: MCAP for Foxglove (topics in docs/cli.md)",
        examples=[
            "sim slam --runs 20 --seconds 600 --particles 100 --json slam.json --jobs 2",
            "sim slam --runs 5 --seconds 600 --observations full --json slam-full.json",
            "sim slam --runs 1 --seconds 60 --known walls --json s.json --record slam.mcap",
        ],
    )
    p.add_argument("--runs", type=int, default=d.runs, help=f"runs (default {d.runs})")
    p.add_argument("--seconds", type=float, default=d.seconds,
                   help=f"length of each run, s, >= 10 (default {d.seconds:g})")
    p.add_argument("--particles", type=int, default=d.particles,
                   help=f"particles of the SLAM filter (default {d.particles})")
    p.add_argument("--seed", type=int, default=d.seed, help="root seed (default 0)")
    p.add_argument("--observations", default=d.observations, metavar="|".join(OBSERVATIONS),
                   help="full: synthesised whisker signals through the trained classifier "
                   "and regressors; fast: ground truth + the chain's measured noise (default)")
    p.add_argument("--known", default=d.known, metavar="|".join(KNOWN),
                   help="obstacles: walls and obstacles known (default); walls: only the outer "
                   "walls (a contact with an obstacle is then scored as a false contact)")
    p.add_argument("--cell-m", type=float, default=d.cell_m,
                   help=f"cell of the contact tables, m (default {d.cell_m:g})")
    p.add_argument("--n-headings", type=int, default=d.n_headings,
                   help=f"heading bins of the contact tables (default {d.n_headings})")
    p.add_argument("--arena-seed", type=int, default=d.arena_seed,
                   help="seed of the arena layout (default 0)")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (default 1)")
    p.add_argument("--json", required=True, metavar="OUT", help="write the results as JSON")
    p.add_argument("--record", default=None, metavar="OUT.mcap",
                   help="also replay the first run into an MCAP file for Foxglove: the arena, "
                   "true and believed poses, whiskers, the particles and the learned map")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_slam, output_files=("json", "record"))
    return p


def _record(cfg, path: Path) -> dict:
    """Replay the first run into ``path`` for Foxglove; what was written."""
    from feeler.body.whiskers import CRUNCHBOT_LAYOUT
    from feeler.experiments.slam import replay_first_run, slam_setup
    from feeler.foxglove.runs import SlamShow, recording

    meta = {"command": "feeler sim slam", "known": cfg.known, "seed": str(cfg.seed),
            "arena_seed": str(cfg.arena_seed), "run": "1"}
    arena = slam_setup(cfg).base.arena  # cached: the replay reuses it
    with recording(path, meta) as (rec, sink):
        show = SlamShow(sink, arena, CRUNCHBOT_LAYOUT, recorder=rec)
        _, numbers = replay_first_run(cfg, show)
    return {"path": str(path), "steps": show.steps, "median_error_m": numbers["median_error_m"],
            "map_accuracy": numbers["map_accuracy"][0]}


def cmd_slam(args: argparse.Namespace) -> int:
    from feeler.experiments.record import jsonable
    from feeler.experiments.slam import CONTRACT_KEYS, SlamConfig, run

    json_path = check_output_file(args.json)
    record_path = None if args.record is None else check_output_file(args.record)
    cfg = SlamConfig(runs=args.runs, seconds=args.seconds, particles=args.particles,
                     seed=args.seed, observations=args.observations, known=args.known,
                     arena_seed=args.arena_seed, cell_m=args.cell_m,
                     n_headings=args.n_headings, n_jobs=args.jobs)
    with progress(cfg.runs, "runs", enabled=not args.no_progress) as tick:
        record = run(cfg, progress=tick)
    doc = record.to_dict()
    doc.update({k: jsonable(record.numbers[k]) for k in CONTRACT_KEYS})
    if record_path is not None:
        doc["recording"] = _record(cfg, record_path)
    write_json(doc, json_path)
    n = record.numbers
    print(f"slam ({cfg.known} known), {cfg.runs} × {cfg.seconds:g} s ({cfg.observations}): map "
          f"accuracy {n['map_accuracy_median']:.2f} (crossed tiles "
          f"{n['map_accuracy_crossed_median']:.2f}), median error {n['median_error_m']:.3f} m "
          f"(known map {n['known_map_median_error_m']:.3f} m, dead reckoning "
          f"{n['odometry_median_error_m']:.3f} m); {n['ms_per_step']:.2f} ms/step → "
          f"{Path(json_path)}", file=sys.stderr)
    return 0
