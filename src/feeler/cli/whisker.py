"""``feeler whisker distance``: CrunchBot's contact-distance experiment on synthetic whiskers."""

from __future__ import annotations

import argparse
import sys

from feeler.cli.common import add_command, dump_json

_MODELS = ("line", "mechanics")


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(sub, "whisker", "whisker experiments (CrunchBot, TAROS 2011)",
                    examples=["whisker distance --whiskers 4"])
    wsub = p.add_subparsers(dest="whisker_command", required=True, metavar="{distance}")
    d = add_command(
        wsub,
        "distance",
        "fit contact distance from peak deflection and score it on held-out contacts",
        outputs="  --json: model, std_error_mm ({whisker number or 'combined': mm}), combined, "
        "train_std_error_mm,\n  tip_shaft_accuracy (a fraction), n_whiskers, n_train, n_test, "
        "seed, whisker_law, sweep_rad,\n  paper_std_error_mm\n"
        "  --cross-law --json: cells ({model: {train law: {test law: {mae_mm, "
        "combined_mae_mm,\n  std_error_mm, train_std_error_mm, tip_shaft_accuracy}}}}), "
        "mae_by_distance_mm, test_distances_mm,\n  peak_ratio_by_distance, lost_contacts, "
        "laws, n_whiskers, n_train, n_test, seed, sweep_rad",
        examples=["whisker distance", "whisker distance --model mechanics --json distance.json",
                  "whisker distance --whisker-law elastica",
                  "whisker distance --cross-law --sweep-rad 0.12"],
        details="Train per whisker on 5 contacts at each of 90..140 mm (the paper's "
        "protocol), test on new contacts at 80..140 mm; print the standard error per whisker "
        "and combined (one fit to all whiskers). --cross-law trains both models on each "
        "whisker law (cantilever, elastica) and tests them on each.",
    )
    d.add_argument("--whiskers", type=int, default=4, help="object whiskers (default 4)")
    d.add_argument("--seed", type=int, default=0, help="random seed")
    d.add_argument("--model", default="line", choices=_MODELS,
                   help="line (the paper) or mechanics")
    d.add_argument("--whisker-law", default="cantilever", metavar="LAW",
                   help="how contacts bend the whisker: cantilever (small deflection, the "
                   "default) or elastica (large deflection, sliding contact)")
    d.add_argument("--sweep-rad", type=float, default=0.05,
                   help="sweep of a whisk past first contact, rad (default 0.05)")
    d.add_argument("--cross-law", action="store_true",
                   help="train on each whisker law and test on each (both models)")
    d.add_argument(
        "--json", default=None, metavar="OUT", help="write the results as JSON ('-': stdout)"
    )
    d.set_defaults(func=cmd_distance, output_files=("json",))


def cmd_distance(args: argparse.Namespace) -> int:
    if args.cross_law:
        return _cross_law(args)
    from feeler.experiments.distance import PAPER_STD_ERROR_MM, DistanceConfig, run

    rec = run(DistanceConfig(n_whiskers=args.whiskers, seed=args.seed, model=args.model,
                             whisker_law=args.whisker_law, sweep_rad=args.sweep_rad))
    res = rec.numbers
    se = res["std_error_mm"]
    out = sys.stderr if args.json == "-" else sys.stdout
    law = "" if args.whisker_law == "cantilever" else f", {args.whisker_law} whiskers"
    print(
        f"{args.model}: standard error of r on {res['n_test']} held-out contacts "
        f"({res['n_whiskers']} whiskers, trained on {res['n_train']}{law})", file=out
    )
    for k in range(res["n_whiskers"]):
        paper = PAPER_STD_ERROR_MM.get(str(k + 1))
        ref = f"   (paper {paper:.2f})" if paper is not None else ""
        print(f"  whisker {k + 1}: {se[str(k + 1)]:6.2f} mm{ref}", file=out)
    print(f"  combined : {se['combined']:6.2f} mm   (paper {PAPER_STD_ERROR_MM['combined']:.2f})",
          file=out)
    print(f"  tip/shaft accuracy {100 * res['tip_shaft_accuracy']:.1f} %", file=out)
    dump_json(rec.to_dict(), args.json)
    return 0


def _cross_law(args: argparse.Namespace) -> int:
    from feeler.errors import ParameterError
    from feeler.experiments.distance_laws import CrossLawConfig, run

    if args.whisker_law != "cantilever":
        raise ParameterError(
            f"--cross-law uses both whisker laws; drop --whisker-law {args.whisker_law}")
    rec = run(CrossLawConfig(n_whiskers=args.whiskers, seed=args.seed,
                             sweep_rad=args.sweep_rad))
    res = rec.numbers
    out = sys.stderr if args.json == "-" else sys.stdout
    laws = res["laws"]
    print(f"mean |r̂ - r| (mm) on {res['n_test']} held-out contacts, each whisker's own fit "
          f"[one fit to all: RMS]; sweep {res['sweep_rad']:g} rad", file=out)
    print(f"  {'model, trained on':<24}" + "".join(f"{'test ' + b:>22}" for b in laws),
          file=out)
    for m, by_train in res["cells"].items():
        for a in laws:
            cells = "".join(
                f"{by_train[a][b]['mae_mm']:>10.2f} [{by_train[a][b]['std_error_mm']['combined']:6.2f}]"
                + " " * 3 for b in laws)
            print(f"  {m + ', ' + a:<24}{cells}", file=out)
    lost = res["lost_contacts"]
    print(f"  elastica contacts lost off the tip: {100 * lost['train']:.1f} % of training, "
          f"{100 * lost['test']:.1f} % of test", file=out)
    dump_json(rec.to_dict(), args.json)
    return 0
