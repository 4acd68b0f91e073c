"""Accuracy and cost of feeler's models beside MiniRocket, whole runs held out.

Models × feeler sets × data sets under ``--protocol runs`` with the same split seeds for every
model (:mod:`feeler.experiments.realdata`): BorealTC (IMU; IMU + wheel service; 1.7 s windows),
the synthetic rod (4 kHz, 1 s and 4 s), the synthetic whisker set (2 kHz, 0.5 s) and the
many-class stress set (the rod's ten surfaces at 0.3 and 0.7 m/s, 20 classes, 1 s). Then
feeler's model with causal smoothing on the BorealTC sets (smoothed accuracy and switch
latency apart).

The split seed (``--split-seed``, default 101) must be one that no selection saw: the script
refuses a seed listed in ``split_seeds`` of ``benchmarks/results/family_candidates.json``
or among that script's default split seeds, where the feeler model's settings were chosen.

    python benchmarks/accuracy.py                      # writes benchmarks/results/accuracy.{md,json}
    python benchmarks/accuracy.py --splits 25          # 25 splits (about 5x longer)
    python benchmarks/accuracy.py --quick              # the BorealTC test extract, 2 splits, prints only
    python benchmarks/accuracy.py --splits 3 --data whisker-synth-2kHz --data rod-synth-20-classes \
        --out /tmp/acc                                 # some data sets only (not the record)

Fits run ``--jobs`` splits at a time (default 1: one fit at a time, each on one core, after a
warm-up fit of every model on a few windows, so that numba's first-call compilation --
MiniRocket's kernels -- stays out of the timed fits; with ``--jobs 2`` each worker process
compiles again on its first split).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import joblib
import numpy as np

import _common
from feeler.cli import main as feeler_main
from feeler.experiments.realdata import DataSpec, RealDataConfig, run
from feeler.models import make_model, peer_available
from feeler.signals import BOREALTC_IMU_CHANNELS, BOREALTC_PRO_CHANNELS, load_dataset, make_windows

BOREALTC = _common.borealtc()
MINI = Path(__file__).resolve().parents[1] / "tests" / "data" / "borealtc-mini"
MODELS = (("feeler", "multiband"), ("minirocket", "-"), ("mlp", "rich"), ("forest", "multiband"))


def _specs(borealtc: Path, synth_dir: Path, quick: bool) -> tuple[DataSpec, ...]:
    imu, pro = BOREALTC_IMU_CHANNELS, BOREALTC_PRO_CHANNELS
    specs = [
        DataSpec("borealtc-imu", str(borealtc), 1.7, imu),
        DataSpec("borealtc-imu+wheel", str(borealtc), 1.7, imu + pro),
    ]
    if not quick:
        for preset, name, seconds in (("giguere2009", "rod", "60"), ("crunchbot2011", "whisker", "30")):
            feeler_main(["dataset", "synth", "--preset", preset, "--out", str(synth_dir / name),
                         "--seconds-per-class", seconds, "--runs-per-class", "6", "--seed", "0"])
        feeler_main(["dataset", "synth", "--preset", "giguere2009", "--out",
                     str(synth_dir / "rod20"), "--seconds-per-class", "60",
                     "--runs-per-class", "6", "--speeds", "0.3,0.7", "--seed", "0"])
        specs += [DataSpec("rod-synth-4kHz", str(synth_dir / "rod"), 1.0),
                  DataSpec("rod-synth-4kHz-4s", str(synth_dir / "rod"), 4.0),
                  DataSpec("whisker-synth-2kHz", str(synth_dir / "whisker"), 0.5),
                  DataSpec("rod-synth-20-classes", str(synth_dir / "rod20"), 1.0)]
    return tuple(specs)


CANDIDATES_RECORD = Path(__file__).resolve().parent / "results" / "family_candidates.json"


def selection_seeds() -> list[int]:
    """The split seeds any selection of the feeler model's settings used: those of the
    candidates' record (the settings of the model it chose) and the candidates script's
    defaults (the ones the current settings are chosen on)."""
    from family_candidates import SPLIT_SEEDS

    seeds = set(SPLIT_SEEDS)
    if CANDIDATES_RECORD.is_file():
        settings = json.loads(CANDIDATES_RECORD.read_text())["settings"]
        seeds |= {int(v) for v in settings.get("split_seeds", settings.get("seeds", []))}
    return sorted(seeds)


def warm_up(spec: DataSpec, models) -> None:
    """Fit every model once on a few windows of ``spec`` (first-call compilation, caches)."""
    ds = load_dataset(spec.path, channels=None if spec.channels is None else list(spec.channels))
    w = make_windows(ds, window_s=spec.window_s)
    idx = np.concatenate([np.flatnonzero(w.y == c)[:8] for c in np.unique(w.y)])
    small = w.subset(idx)
    for model, features in models:
        est = make_model(model, features="paper8" if features == "-" else features,
                         channels=small.channels)
        est.fit(small.X, small.y)
        est.predict(small.X)


def render_markdown(report: dict) -> str:
    s = report["settings"]
    lines = [
        "# Accuracy by run: feeler's models beside MiniRocket", "",
        f"Command: `{s['command']}`", "",
        f"Protocol runs (whole runs held out, {100 * s['test_size']:.0f} % of each class's runs), "
        f"{s['n_splits']} splits, split seed {s['split_seed']} (the feeler model's settings "
        f"were chosen on split seeds {s['selection_split_seeds']}), the same splits for every "
        "model; "
        "per-window accuracy before smoothing; fit: one fit on one core; predict per test "
        f"window. Wall time {s['wall_time_s']} s.", "",
        "| data | model | features | accuracy % | worst split % | lowest training % | "
        "fit s | predict µs/window |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in report["rows"]:
        lines.append(
            f"| {r['data']} | {r['model']} | {r['features']} | "
            f"{100 * r['accuracy_mean']:.1f} ± {100 * r['accuracy_std']:.1f} | "
            f"{100 * min(r['accuracies']):.1f} | {100 * r['train_accuracy_min']:.1f} | "
            f"{r['fit_seconds_mean']:.2f} | {r['predict_us_per_window']:.0f} |"
        )
    lines += ["", "## Causal smoothing (feeler model)", "",
              "| data | per-window % | smoothed % | switch rate | latency (windows) | "
              "latency unsmoothed | changes | missed |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in report["smoothing_rows"]:
        m = r["smoothing"]
        lat = m["switch_latency_windows"]
        raw = m["switch_latency_windows_unsmoothed"]
        lines.append(
            f"| {r['data']} | {100 * r['accuracy_mean']:.1f} ± {100 * r['accuracy_std']:.1f} | "
            f"{100 * m['smoothed_accuracy_mean']:.1f} ± {100 * m['smoothed_accuracy_std']:.1f} | "
            f"{m['switch_rate_mean']:.3f} | {'-' if lat is None else f'{lat:.2f}'} | "
            f"{'-' if raw is None else f'{raw:.2f}'} | {m['switch_changes']} | "
            f"{m['switch_missed']} |"
        )
    lines += ["", "## Machine", "", *_common.machine_lines(report["machine"])]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--splits", type=int, default=5)
    p.add_argument("--split-seed", type=int, default=101,
                   help="seed of the splits; refused if the candidates' record used it")
    p.add_argument("--borealtc", type=Path, default=BOREALTC)
    p.add_argument("--quick", action="store_true", help="BorealTC test extract, 2 splits")
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--jobs", type=int, default=1, help="splits fitted at a time (default 1)")
    p.add_argument("--data", action="append", default=None, metavar="NAME",
                   help="only this data set (repeatable; default all); the smoothing rows need "
                        "the BorealTC sets")
    args = p.parse_args(argv)
    used = selection_seeds()
    if args.split_seed in used:
        p.error(f"--split-seed {args.split_seed} chose the feeler model's settings "
                f"(split_seeds {used} in {CANDIDATES_RECORD}); report on another seed")
    t0, load_start = time.perf_counter(), _common.load_average()
    cmd = _common.command(__file__, sys.argv[1:] if argv is None else argv)
    models = MODELS if peer_available("minirocket") else tuple(
        m for m in MODELS if m[0] != "minirocket"
    )
    borealtc = MINI if args.quick else args.borealtc
    splits = 2 if args.quick else args.splits
    with tempfile.TemporaryDirectory() as tmp, joblib.parallel_config(n_jobs=args.jobs):
        specs = _specs(borealtc, Path(tmp), args.quick)
        if args.data is not None:
            unknown = sorted(set(args.data) - {s.name for s in specs})
            if unknown:
                p.error(f"--data {unknown[0]!r} is not one of {[s.name for s in specs]}")
            specs = tuple(s for s in specs if s.name in args.data)
        warm_up(specs[0], models)
        table = run(RealDataConfig(specs, models=models, n_splits=splits, seed=args.split_seed),
                    command=cmd, progress=lambda label: print(label, file=sys.stderr, flush=True))
        boreal = tuple(s for s in specs if s.name.startswith("borealtc"))
        smooth = run(RealDataConfig(boreal, models=(("feeler", "multiband"),),
                                    n_splits=splits, seed=args.split_seed, smooth="causal"),
                     command=cmd) if boreal else None
    report = {
        "settings": {"command": cmd, "n_splits": splits, "split_seed": args.split_seed,
                     "selection_split_seeds": used, "test_size": 0.3,
                     "n_jobs": args.jobs, "warm_up": True, "date_utc": _common.utc_now()},
        "rows": list(table.numbers["rows"]),
        "smoothing_rows": [] if smooth is None else list(smooth.numbers["rows"]),
        "provenance": table.provenance.to_dict(),
        "machine": _common.machine_info(),
    }
    out = _common.results_dir(args.out, args.quick)
    _common.publish(report, render_markdown, stem="accuracy", out=out, load_start=load_start,
                    t0=t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
