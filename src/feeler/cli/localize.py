"""``feeler sim localize``: the whiskered robot localises itself on its arena by feel."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from feeler._files import check_output_dir, check_output_file, write_json
from feeler.cli.common import add_command, progress
from feeler.cli.names import defaults_of, names_of

if TYPE_CHECKING:
    from feeler.experiments.localization import LocalizationConfig

OBSERVATIONS = names_of("feeler.experiments.localization:OBSERVATIONS")
STARTS = names_of("feeler.experiments.localization:STARTS")

__all__ = ["cmd_localize", "register_localize"]

FILTER_NAMES = ("foveal", "grid", "particle", "multi", "ekf", "odometry")


def register_localize(sim_subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``localize`` command to the ``feeler sim`` sub-commands."""
    d = defaults_of("feeler.experiments.localization:LocalizationConfig")
    p = add_command(
        sim_subparsers,
        "localize",
        "tactile localisation of the whiskered robot on its tiled arena (TAROS 2011)",
        details="CrunchBot explores a 2.5 m arena of vinyl, smooth and rough carpet tiles "
        "with body whisks; a filter estimates its pose from odometry, the floor whiskers' "
        "texture log-likelihoods and the object whiskers' contact distances.",
        outputs="  --json: filter, start, runs, seconds, median_error_m, p90_error_m, "
        "final_error_m (one per run),\n  heading_median_error_rad, converged_fraction (final "
        "error < 0.15 m, a fraction), ms_per_step,\n  odometry_median_error_m, "
        "odometry_final_error_m, config, provenance; with --record, recording (path, steps,\n"
        "  median_error_m of the replayed first run)\n  --record: MCAP for Foxglove (topics in "
        "docs/cli.md)",
        examples=[
            "sim localize --filter particle --runs 5 --seconds 300 --start tracked "
            "--json particle.json",
            "sim localize --filter grid --start global --runs 20 --json grid-global.json "
            "--out figures/",
            "sim localize --filter particle --runs 1 --seconds 60 --json p.json "
            "--record particle.mcap",
        ],
    )
    p.add_argument("--filter", required=True, metavar="|".join(FILTER_NAMES),
                   help="the localisation filter")
    p.add_argument("--runs", type=int, default=d.runs, help=f"runs (default {d.runs})")
    p.add_argument("--seconds", type=float, default=d.seconds,
                   help=f"length of each run, s (default {d.seconds:g})")
    p.add_argument("--start", default=d.start, metavar="|".join(STARTS),
                   help="tracked: belief 0.2 m from the truth; global: uniform over the arena; "
                   "kidnapped: tracked, and the robot is moved 1 m at half time")
    p.add_argument("--seed", type=int, default=d.seed, help="root seed (default 0)")
    p.add_argument("--observations", default=d.observations, metavar="|".join(OBSERVATIONS),
                   help="full: synthesised whisker signals through the trained classifier "
                   "and regressors; fast: ground truth + the chain's measured noise (default)")
    p.add_argument("--grid-size", type=int, default=d.grid_size,
                   help=f"cells per axis of the foveal grid (odd, default {d.grid_size})")
    p.add_argument("--fovea-sigmas", type=float, default=d.fovea_sigmas,
                   help="foveal/multi: the fovea spans this many prior standard deviations, at "
                   f"most the paper's size; 0 = the paper's fixed fovea (default {d.fovea_sigmas:g})")
    p.add_argument("--cell-m", type=float, default=d.cell_m,
                   help=f"cell of the likelihood tables, m (default {d.cell_m:g})")
    p.add_argument("--n-headings", type=int, default=d.n_headings,
                   help=f"heading bins of the likelihood tables (default {d.n_headings})")
    p.add_argument("--arena-seed", type=int, default=d.arena_seed,
                   help="seed of the arena layout (default 0)")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (default 1)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write trajectory, belief and error figures here")
    p.add_argument("--json", required=True, metavar="OUT", help="write the results as JSON")
    p.add_argument("--record", default=None, metavar="OUT.mcap",
                   help="also replay the first run into an MCAP file for Foxglove: the arena, "
                   "true and believed poses, whiskers and contacts, the particles or grid "
                   "belief, texture probabilities and events on Foxglove's schemas (layout: "
                   "docs/foxglove/feeler.json)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_localize, output_files=("json", "record"), output_dirs=("out",))
    return p


def _record(cfg: LocalizationConfig, path: Path) -> dict:
    """Replay the first run into ``path`` for Foxglove; what was written."""
    from feeler.body import CRUNCHBOT_LAYOUT
    from feeler.experiments.localization import build_setup, replay_first_run
    from feeler.foxglove.runs import LocalizationShow, recording

    meta = {"command": "feeler sim localize", "filter": cfg.filter, "start": cfg.start,
            "seed": str(cfg.seed), "arena_seed": str(cfg.arena_seed), "run": "1"}
    arena = build_setup(cfg).arena  # cached: the replay reuses it
    with recording(path, meta) as (rec, sink):
        show = LocalizationShow(sink, arena, CRUNCHBOT_LAYOUT, recorder=rec,
                                filter_name=cfg.filter)
        _, numbers = replay_first_run(cfg, show)
    return {"path": str(path), "steps": show.steps, "median_error_m": numbers["median_error_m"]}


def cmd_localize(args: argparse.Namespace) -> int:
    from feeler.experiments.localization import CONTRACT_KEYS, LocalizationConfig, run
    from feeler.experiments.record import jsonable

    json_path = check_output_file(args.json)
    record_path = None if args.record is None else check_output_file(args.record)
    out_dir = None if args.out is None else check_output_dir(args.out)
    cfg = LocalizationConfig(
        filter=args.filter, start=args.start, runs=args.runs, seconds=args.seconds,
        seed=args.seed, observations=args.observations, grid_size=args.grid_size,
        arena_seed=args.arena_seed, n_jobs=args.jobs, cell_m=args.cell_m,
        n_headings=args.n_headings, fovea_sigmas=args.fovea_sigmas,
    )
    with progress(cfg.runs, "runs", enabled=not args.no_progress) as tick:
        record = run(cfg, progress=tick)
    doc = record.to_dict()
    doc.update({k: jsonable(record.numbers[k]) for k in CONTRACT_KEYS})
    if out_dir is not None:
        from feeler.viz.localization import save_localization_figures

        doc["figures_written"] = [str(p) for p in save_localization_figures(record, out_dir)]
    if record_path is not None:
        doc["recording"] = _record(cfg, record_path)
    write_json(doc, json_path)
    n = record.numbers
    print(f"{cfg.filter}, {cfg.start}, {cfg.runs} × {cfg.seconds:g} s ({cfg.observations}): "
          f"median error {n['median_error_m']:.3f} m, converged {100 * n['converged_fraction']:.0f}"
          f" %, dead reckoning {n['odometry_median_error_m']:.3f} m; "
          f"{n['ms_per_step']:.2f} ms/step → {Path(json_path)}", file=sys.stderr)
    return 0
