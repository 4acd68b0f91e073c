"""``feeler sim transition``: learn two surfaces unlabelled, then detect the way back (Table II)."""

from __future__ import annotations

import argparse
import sys

from feeler.cli.common import add_command, dump_json, progress
from feeler.cli.names import PAPER_TABLE2_TRAIN_S, defaults_of, names_of

METHODS = names_of("feeler.experiments.transition:METHODS")
RETURN_PATHS = names_of("feeler.experiments.transition:RETURN_PATHS")

__all__ = ["cmd_table2", "cmd_transition", "register_table2", "register_transition"]


def _pair(text: str) -> tuple[str, ...]:
    parts = tuple(t.strip() for t in text.split(",") if t.strip())
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected two surfaces A,B, got {text!r}")
    return parts


def _add_return_options(t: argparse.ArgumentParser) -> None:
    t.add_argument("--return-path", choices=RETURN_PATHS, default="retrace",
                   help="ground of the return drive: retrace (back along the robot's own line, "
                   "over the training ground in reverse; default) or fresh (new ground of the "
                   "same surfaces, crossing at S/2 by the clock)")
    t.add_argument("--no-refit", dest="refit", action="store_false",
                   help="windowless: keep the Gaussians the objective left instead of refitting "
                   "them by maximum likelihood to its split before the return drive")


def register_transition(sim_subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``transition`` command to the ``feeler sim`` sub-commands."""
    defaults = defaults_of("feeler.experiments.transition:TransitionConfig")
    t = add_command(
        sim_subparsers,
        "transition",
        "learn-then-detect transition experiment (Giguère & Dudek 2009, Table II)",
        outputs="  --json: successes, failures, early_false, missed, n_trials, success_rate "
        "(a fraction),\n  seconds, pair, train_s, method, paper_success_rate, config, trials "
        "(one record per trial),\n  feeler_version",
        examples=["sim transition --pair carpet,computer_room --train-s 40 --trials 20",
                  "sim transition --pair terrazzo,tiled_linoleum --train-s 80 --json t.json"],
        details="Drive straight at 0.15 m/s over surface A then B (crossing in the middle "
        "of the training time), train a two-Gaussian model on the unlabelled, time-ordered "
        "window features (paper-8 → standardise → PCA 2) by the windowless method (its "
        "Gaussians then refitted to its split) or EM, turn 180° and drive back over the same "
        "ground from B; stop at the first change of class after at least ten "
        "consistent classifications. A trial succeeds when the stop is just past the real "
        "crossing; a stop before it is an early false detection.",
    )
    t.add_argument("--pair", type=_pair, required=True, metavar="A,B",
                   help="surfaces: A (trained first, target of the return) and B; the paper: "
                   + "; ".join(f"{a},{b} ({train_s:g} s)"
                               for (a, b), train_s in PAPER_TABLE2_TRAIN_S.items()))
    t.add_argument("--train-s", type=float, required=True, metavar="S",
                   help="training drive, s (the crossing is at S/2)")
    t.add_argument("--trials", type=int, default=20, help="trials (default 20)")
    t.add_argument("--method", choices=METHODS, default="windowless",
                   help="two-class model: the windowless objective for two Gaussians, logistic or "
                   "nearest-prototype posteriors, or EM for two Gaussians (default windowless)")
    t.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    t.add_argument("--window-s", type=float, default=defaults.window_s,
                   help=f"window, s (default {defaults.window_s:g})")
    t.add_argument("--hop-s", type=float, default=defaults.hop_s,
                   help=f"hop between windows, s (default {defaults.hop_s:g})")
    t.add_argument("--tolerance", type=int, default=defaults.tolerance,
                   help="windows after the first all-A window still counted as a success "
                   f"(default {defaults.tolerance})")
    t.add_argument("--confirm", type=int, default=defaults.confirm,
                   help="consecutive windows of the other class needed to stop (default "
                   f"{defaults.confirm}; >1 is a debouncing variant, not the paper's rule)")
    t.add_argument("--speed", type=float, default=defaults.speed_mps,
                   help=f"drive speed, m/s (default {defaults.speed_mps:g})")
    _add_return_options(t)
    t.add_argument("--json", default=None, metavar="OUT",
                   help="write the results as JSON ('-': stdout)")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=cmd_transition, output_files=("json",))
    return t


def cmd_transition(args: argparse.Namespace) -> int:
    from feeler.experiments.transition import PAPER_TABLE2, TransitionConfig, run_transition

    cfg = TransitionConfig(
        pair=tuple(args.pair), train_s=args.train_s, n_trials=args.trials, method=args.method,
        seed=args.seed, window_s=args.window_s, hop_s=args.hop_s, tolerance=args.tolerance,
        speed_mps=args.speed, confirm=args.confirm, return_path=args.return_path,
        refit=args.refit,
    )
    with progress(cfg.n_trials, "trials", enabled=not args.no_progress) as tick:
        rec = run_transition(cfg, progress=tick)
    res = rec.numbers
    paper = PAPER_TABLE2.get(cfg.pair)
    ref = "" if res["paper_success_rate"] is None else (
        f" (paper: {paper['successes']}/{paper['trials']} = {100 * paper['success_rate']:.0f} %)")
    print(f"{cfg.pair[0]} → {cfg.pair[1]}, {cfg.train_s:g} s, {cfg.method}: "
          f"{res['successes']}/{res['n_trials']} = {100 * res['success_rate']:.0f} %{ref}; "
          f"early false {res['early_false']}, missed {res['missed']}; "
          f"{res['seconds']:.1f} s", file=sys.stderr if args.json == "-" else sys.stdout)
    dump_json(rec.to_dict(), args.json)
    return 0


def register_table2(sim_subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``table2`` command (the paper's three pairs × models) to ``feeler sim``."""
    defaults = defaults_of("feeler.experiments.transition:Table2Config")
    t = add_command(
        sim_subparsers,
        "table2",
        "Table II of the rod paper: the three surface pairs × the learning methods",
        details="Runs `sim transition` for each pair of the paper's Table II at its training "
        "time (terrazzo/tiled linoleum 40 s, untiled/tiled linoleum 30 s, computer room/carpet "
        "10 s) with each method.",
        outputs="  --json: rows (pair, train_s, method, successes, failures, early_false, missed,"
        "\n  n_trials, success_rate (a fraction), seconds, paper_success_rate), config, "
        "provenance",
        examples=["sim table2 --trials 20 --json table2.json"],
    )
    t.add_argument("--trials", type=int, default=defaults.n_trials, help="trials per row")
    t.add_argument("--methods", default=",".join(defaults.methods),
                   help=f"comma-separated methods (of {', '.join(METHODS)})")
    t.add_argument("--seed", type=int, default=defaults.seed, help="root seed")
    _add_return_options(t)
    t.add_argument("--json", default=None, metavar="OUT",
                   help="write the results as JSON ('-': stdout)")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=cmd_table2, output_files=("json",))
    return t


def cmd_table2(args: argparse.Namespace) -> int:
    from feeler.experiments.transition import PAPER_TABLE2, Table2Config, run_table2

    methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    cfg = Table2Config(n_trials=args.trials, seed=args.seed, methods=methods,
                       return_path=args.return_path, refit=args.refit)
    total = len(PAPER_TABLE2) * len(methods) * cfg.n_trials
    with progress(total, "trials", enabled=not args.no_progress) as tick:
        rec = run_table2(cfg, progress=tick)
    out = sys.stderr if args.json == "-" else sys.stdout
    for r in rec.numbers["rows"]:
        print(f"{' / '.join(r['pair'])}, {r['train_s']:g} s, {r['method']}: "
              f"{r['successes']}/{r['n_trials']} = {100 * r['success_rate']:.0f} % (paper "
              f"{100 * r['paper_success_rate']:.0f} %); early false {r['early_false']}, "
              f"missed {r['missed']}", file=out)
    dump_json(rec.to_dict(), args.json)
    return 0
