"""Cost of ``--model feeler`` beside MiniRocket: fit + predict on the same BorealTC run splits.

The goal: feeler's fit + predict at most a tenth of MiniRocket's on BorealTC (IMU; IMU + wheel
service; 1.7 s windows). Both models are fitted on the same ``runs`` splits, one fit at a time
on one thread, after a warm-up fit of each (numba's compilation stays out of the timings);
each split's time is the best of ``--repeats`` fits. Prints a table; writes nothing.

    python benchmarks/feeler_cost.py                 # 2 splits, 1 repeat
    python benchmarks/feeler_cost.py --splits 3 --repeats 2
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from threadpoolctl import threadpool_limits

from accuracy import BOREALTC, warm_up
from feeler.evaluation.evaluate import _split_seeds, _splits, seeded
from feeler.experiments.realdata import DataSpec
from feeler.models import make_model
from feeler.signals import BOREALTC_IMU_CHANNELS, BOREALTC_PRO_CHANNELS, load_dataset, make_windows

MODELS = (("feeler", "multiband"), ("minirocket", "paper8"))


def _time(est, X, y, train, test, repeats: int) -> tuple[float, float, float]:
    """Best fit and predict seconds over ``repeats``, and the test accuracy."""
    fit_s = predict_s = np.inf
    for _ in range(repeats):
        e = est()
        with threadpool_limits(limits=1):
            t0 = time.perf_counter()
            e.fit(X[train], y[train])
            t1 = time.perf_counter()
            pred = e.predict(X[test])
            t2 = time.perf_counter()
        fit_s, predict_s = min(fit_s, t1 - t0), min(predict_s, t2 - t1)
    return fit_s, predict_s, float(np.mean(pred == y[test]))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--splits", type=int, default=2)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--borealtc", type=Path, default=BOREALTC)
    args = p.parse_args(argv)
    imu, pro = BOREALTC_IMU_CHANNELS, BOREALTC_PRO_CHANNELS
    specs = (DataSpec("borealtc-imu", str(args.borealtc), 1.7, imu),
             DataSpec("borealtc-imu+wheel", str(args.borealtc), 1.7, imu + pro))
    warm_up(specs[0], [(m, "-" if m == "minirocket" else f) for m, f in MODELS])
    print("| data | model | fit s | predict s | predict µs/window | accuracy % | "
          "fit + predict / MiniRocket's |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for spec in specs:
        w = make_windows(load_dataset(spec.path, channels=list(spec.channels)),
                         window_s=spec.window_s)
        splits = _splits(w, "runs", args.splits, 0.3, args.seed)
        seeds = _split_seeds(args.seed, len(splits))
        rows = {}
        for model, features in MODELS:
            base = make_model(model, features=features, channels=w.channels)
            t = [_time(lambda b=base, s=s: seeded(b, s), w.X, w.y, tr, te, args.repeats)
                 for (tr, te), s in zip(splits, seeds, strict=True)]
            n_test = np.mean([len(te) for _, te in splits])
            rows[model] = np.mean(t, axis=0), n_test
        total_mr = sum(rows["minirocket"][0][:2])
        for model, ((fit_s, predict_s, acc), n_test) in rows.items():
            print(f"| {spec.name} | {model} | {fit_s:.3f} | {predict_s:.3f} | "
                  f"{1e6 * predict_s / n_test:.0f} | {100 * acc:.1f} | "
                  f"{(fit_s + predict_s) / total_mr:.3f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
