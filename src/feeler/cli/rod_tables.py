"""``feeler sim table1`` (Table I over seeds) and ``feeler sim speed-sweep`` (the rod's speed)."""

from __future__ import annotations

import argparse
import re
import sys

from feeler.cli.common import add_command, dump_json, progress
from feeler.cli.names import defaults_of
from feeler.errors import ParameterError

__all__ = ["cmd_speed_sweep", "cmd_table1", "parse_seeds", "parse_speeds", "register_rod_tables"]

_RANGE = re.compile(r"^(\d+)(?:-(\d+))?$")


def parse_seeds(text: str) -> tuple[int, ...]:
    """Seeds from ``"0-4"``, ``"0,1,2"`` or a mix (``"0-2,7"``), in the order given.

    Raises
    ------
    ParameterError
        For anything but integers >= 0 and increasing ranges ``A-B``, or a repeated seed.
    """
    seeds: list[int] = []
    parts = [t.strip() for t in text.split(",")]
    for part in parts:
        m = _RANGE.match(part)
        if m is None or (m[2] is not None and int(m[2]) < int(m[1])):
            raise ParameterError(
                f"--seeds: expected integers >= 0 and ranges A-B with A <= B, comma separated "
                f"(0-4 or 0,1,2), got {text!r}")
        lo = int(m[1])
        seeds.extend(range(lo, (lo if m[2] is None else int(m[2])) + 1))
    if len(set(seeds)) != len(seeds):
        raise ParameterError(f"--seeds: each seed once, got {text!r}")
    return tuple(seeds)


def parse_speeds(text: str) -> tuple[float, ...]:
    """Speeds, m/s, from ``"0.1,0.2,0.4"`` (finite and > 0 is checked by the config).

    Raises
    ------
    ParameterError
        For an empty list or an entry that is not a number.
    """
    parts = [t.strip() for t in text.split(",")]
    try:
        speeds = tuple(float(t) for t in parts)
    except ValueError:
        speeds = ()
    if not speeds:
        raise ParameterError(
            f"--speeds: expected drag speeds in m/s, comma separated (0.1,0.2,0.4), got {text!r}")
    return speeds


def register_rod_tables(sim_subparsers: argparse._SubParsersAction) -> None:
    """Add ``table1`` and ``speed-sweep`` to the ``feeler sim`` sub-commands."""
    d = defaults_of("feeler.experiments.table1:Table1SeedsConfig")
    t = add_command(
        sim_subparsers,
        "table1",
        "Table I of the rod paper over seeds of the synthetic data: 1 s against 4 s windows",
        details="For each seed, synthesise the ten surfaces with the hand-held rod, then "
        "score the paper's MLP (paper-8 features) on 1 s and on 4 s windows under the "
        "paper's protocol (random 70/30 split of windows) and by run (whole runs held out), "
        "over repeated splits. Prints one row per seed, the mean, the paper's figures and "
        "whether the 4 s windows beat the 1 s ones for every seed.",
        outputs="  --json: windows_s, protocols, per_seed (seed, cells: <w>s/<protocol> → "
        "accuracy_mean,\n  accuracy_std, outdoor_accuracy_mean, per_class_percent, n_windows, "
        "n_runs), summary\n  (per protocol: accuracy_mean/min/max per window, gain, gain_mean, "
        "gain_min,\n  longer_wins_every_seed), paper_accuracy, config, provenance",
        examples=["sim table1 --seeds 0-4 --json table1.json",
                  "sim table1 --seeds 0,1,2 --seconds-per-class 80 --splits 3"],
    )
    t.add_argument("--seeds", default="0-4", metavar="SEEDS",
                   help="seeds of the data, splits and models: a range 0-4, a list 0,1,2 or "
                   "both (default 0-4)")
    t.add_argument("--seconds-per-class", type=float, default=d.seconds_per_class,
                   help=f"synthetic data per surface, s (default {d.seconds_per_class:g})")
    t.add_argument("--runs-per-class", type=int, default=d.runs_per_class,
                   help=f"runs per surface (default {d.runs_per_class})")
    t.add_argument("--splits", type=int, default=d.n_splits,
                   help=f"repeated splits per window and protocol (default {d.n_splits}; the "
                   "paper: 25)")
    t.add_argument("--json", default=None, metavar="OUT",
                   help="write the record as JSON ('-': stdout)")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=cmd_table1, output_files=("json",))

    s = defaults_of("feeler.experiments.speed_sweep:SpeedSweepConfig")
    p = add_command(
        sim_subparsers,
        "speed-sweep",
        "the rod's classifier trained at one drag speed and tested at another",
        details="For each speed, synthesise the ten surfaces with the robot's rod at that "
        "speed (the same floors at every speed). On each split whole runs of every surface "
        "are held out; the paper's MLP (paper-8 features) is trained on the other runs at "
        "one speed and tested on the held-out runs at every speed. Prints the accuracy "
        "matrix: training speed in rows, test speed in columns.",
        outputs="  --json: speeds_mps, accuracy and accuracy_std ([train][test], fractions), "
        "same_speed,\n  per_class_same_speed (speed → surface → percent), signal_rms "
        "(speed → surface →\n  full-scale fraction), config, provenance",
        examples=["sim speed-sweep --json speed.json",
                  "sim speed-sweep --speeds 0.15,0.7 --splits 5"],
    )
    p.add_argument("--speeds", default=",".join(f"{v:g}" for v in s.speeds_mps),
                   metavar="V1,V2,...", help="drag speeds, m/s, comma separated (default "
                   f"{','.join(f'{v:g}' for v in s.speeds_mps)})")
    p.add_argument("--splits", type=int, default=s.n_splits,
                   help=f"repeated splits of the runs (default {s.n_splits})")
    p.add_argument("--seconds-per-class", type=float, default=s.seconds_per_class,
                   help=f"synthetic data per surface and speed, s (default "
                   f"{s.seconds_per_class:g})")
    p.add_argument("--runs-per-class", type=int, default=s.runs_per_class,
                   help=f"runs per surface (default {s.runs_per_class})")
    p.add_argument("--test-runs", type=int, default=s.test_runs,
                   help=f"runs per surface held out on each split (default {s.test_runs})")
    p.add_argument("--window-s", type=float, default=s.window_s,
                   help=f"window, s (default {s.window_s:g})")
    p.add_argument("--rig", choices=("hand", "robot"), default=s.rig,
                   help=f"how the rod is carried; a robot holds its speed (default {s.rig})")
    p.add_argument("--seed", type=int, default=s.seed, help="root seed (default 0)")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="write the record as JSON ('-': stdout)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_speed_sweep, output_files=("json",))


def _pct(x: float) -> str:
    return f"{100 * x:.1f}"


def cmd_table1(args: argparse.Namespace) -> int:
    from feeler.experiments.table1 import Table1SeedsConfig, run_table1_seeds

    cfg = Table1SeedsConfig(seeds=parse_seeds(args.seeds),
                            seconds_per_class=args.seconds_per_class,
                            runs_per_class=args.runs_per_class, n_splits=args.splits)
    total = len(cfg.seeds) * len(cfg.windows_s) * len(cfg.protocols) * cfg.n_splits
    with progress(total, "splits", enabled=not args.no_progress) as tick:
        rec = run_table1_seeds(cfg, progress=tick)
    out = sys.stderr if args.json == "-" else sys.stdout
    res = rec.numbers
    cols = [(f"{w:g}s", proto) for proto in cfg.protocols for w in (cfg.windows_s[0],
                                                                    cfg.windows_s[-1])]
    print(f"Table I, accuracy % (mean of {cfg.n_splits} splits); paper: random split of "
          "windows, runs: whole runs held out", file=out)
    print("seed  " + "".join(f"{f'{w[:-1]} s {p}':>12}" for w, p in cols), file=out)
    for row in res["per_seed"]:
        print(f"{row['seed']:>4}  " + "".join(
            f"{_pct(row['cells'][f'{w}/{p}']['accuracy_mean']):>12}" for w, p in cols), file=out)
    print("mean  " + "".join(f"{_pct(res['summary'][p]['accuracy_mean'][w]):>12}"
                             for w, p in cols), file=out)
    paper = res["paper_accuracy"]
    print("paper " + "".join(f"{_pct(paper[w]) if p == 'paper' and w in paper else '':>12}"
                             for w, p in cols).rstrip(), file=out)
    short, long_ = f"{cfg.windows_s[0]:g} s", f"{cfg.windows_s[-1]:g} s"
    for proto, sm in res["summary"].items():
        verdict = "for every seed" if sm["longer_wins_every_seed"] else "NOT for every seed"
        print(f"{proto}: {long_} beats {short} {verdict} (gain {100 * sm['gain_mean']:+.1f} "
              f"points on average, smallest {100 * sm['gain_min']:+.1f})", file=out)
    dump_json(rec.to_dict(), args.json)
    return 0


def cmd_speed_sweep(args: argparse.Namespace) -> int:
    from feeler.experiments.speed_sweep import SpeedSweepConfig, run_speed_sweep

    cfg = SpeedSweepConfig(speeds_mps=parse_speeds(args.speeds), n_splits=args.splits,
                           seconds_per_class=args.seconds_per_class,
                           runs_per_class=args.runs_per_class, test_runs=args.test_runs,
                           window_s=args.window_s, rig=args.rig, seed=args.seed)
    with progress(cfg.n_splits * len(cfg.speeds_mps), "models",
                  enabled=not args.no_progress) as tick:
        rec = run_speed_sweep(cfg, progress=tick)
    out = sys.stderr if args.json == "-" else sys.stdout
    speeds = [f"{v:g} m/s" for v in cfg.speeds_mps]
    width = max(9, *(len(v) for v in speeds))
    print(f"accuracy %, {cfg.n_splits} splits; trained at (rows), tested at (columns)", file=out)
    print(f"{'':>{width}}  " + "  ".join(f"{v:>{width}}" for v in speeds), file=out)
    for v, row in zip(speeds, rec.numbers["accuracy"], strict=True):
        print(f"{v:>{width}}  " + "  ".join(f"{_pct(a):>{width}}" for a in row), file=out)
    dump_json(rec.to_dict(), args.json)
    return 0
