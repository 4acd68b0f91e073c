"""Candidates for ``--model feeler``: classifiers and extra features on the multiband features.

Whole runs held out (the ``runs`` protocol's splits and per-split model seeds, as
:func:`feeler.evaluation.evaluate` draws them), on the four data sets of
``benchmarks/accuracy.py``; seed 1 selects, seed 2 confirms. The multiband features do not
depend on the training windows, so they are computed once per data set.

    python benchmarks/family_candidates.py      # writes benchmarks/results/family_candidates.{md,json}
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

import _common
from accuracy import BOREALTC, _specs
from feeler.evaluation.evaluate import _split_seeds, seeded
from feeler.evaluation.splits import RunSplit
from feeler.features import MultibandFeatures
from feeler.models.family import feeler_model
from feeler.signals import load_dataset, make_windows


def _trees(**kw):
    return HistGradientBoostingClassifier(max_iter=40, learning_rate=0.25, max_leaf_nodes=15,
                                          max_bins=63, early_stopping=False, **kw)


def _gravity(w) -> np.ndarray:
    """Direction of the mean acceleration (the robot's attitude), none without ax, ay, az."""
    ch = list(w.channels)
    if not all(c in ch for c in ("ax", "ay", "az")):
        return np.zeros((len(w.X), 0))
    g = np.stack([w.X[:, ch.index(c)].mean(axis=-1) for c in ("ax", "ay", "az")], axis=1)
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def _running_mean(w, F: np.ndarray) -> np.ndarray:
    """Each window's features minus the mean over its run up to it (uses the run's past)."""
    out = np.empty_like(F)
    for r in np.unique(w.groups):
        ix = np.flatnonzero(w.groups == r)
        ix = ix[np.argsort(w.start_s[ix], kind="stable")]
        out[ix] = F[ix] - np.cumsum(F[ix], axis=0) / np.arange(1, len(ix) + 1)[:, None]
    return out


FINAL = feeler_model().named_steps["clf"]
CANDIDATES = {  # name -> (extra features, classifier)
    "trees (previous model)": (None, _trees()),
    "trees, 20 rounds": (None, _trees().set_params(max_iter=20, learning_rate=0.35)),
    "trees, 30 % features per split": (None, _trees(max_features=0.3)),
    "logistic regression alone": (None, make_pipeline(StandardScaler(),
                                                      LogisticRegression(C=0.3, max_iter=300))),
    "vote trees 30 % + logistic (final)": (None, FINAL),
    "final + gravity direction": ("gravity", FINAL),
    "final + minus run's running mean (run history)": ("running", FINAL),
}


def _score(F, y, groups, est, seed: int, n_splits: int) -> dict:
    accs, costs = [], []
    splits = RunSplit(n_splits, test_size=0.3, random_state=seed).split(F, y, groups)
    for (tr, te), s in zip(splits, _split_seeds(seed, n_splits), strict=True):
        e = seeded(est, s)
        with threadpool_limits(limits=1):
            t0 = time.perf_counter()
            pred = e.fit(F[tr], y[tr]).predict(F[te])
            costs.append(time.perf_counter() - t0)
        accs.append(float(np.mean(pred == y[te])))
    return {"accuracies": accs, "accuracy_mean": float(np.mean(accs)),
            "accuracy_std": float(np.std(accs)), "fit_predict_s_mean": float(np.mean(costs))}


def render_markdown(report: dict) -> str:
    s = report["settings"]
    names = list(dict.fromkeys(r["data"] for r in report["rows"]))
    lines = ["# Candidates for the feeler model", "", f"Command: `{s['command']}`", "",
             f"Protocol runs, {s['n_splits']} splits per seed, seeds {s['seeds']}; per-window "
             "accuracy % (mean ± std over splits); classifier fit + predict on precomputed "
             f"multiband features, one core. Date {s['date_utc']}, wall time "
             f"{s['wall_time_s']} s.", ""]
    for seed in s["seeds"]:
        lines += [f"## Seed {seed}", "", "| candidate | " + " | ".join(names) + " | mean |",
                  "| --- |" + " --- |" * (len(names) + 1)]
        for c in CANDIDATES:
            rs = [r for r in report["rows"] if r["candidate"] == c and r["seed"] == seed]
            cells = [f"{100 * r['accuracy_mean']:.1f} ± {100 * r['accuracy_std']:.1f}" for r in rs]
            mean = 100 * np.mean([r["accuracy_mean"] for r in rs])
            lines.append(f"| {c} | " + " | ".join(cells) + f" | {mean:.1f} |")
        lines.append("")
    lines += ["## Machine", "", *_common.machine_lines(report["machine"])]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--splits", type=int, default=5)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    p.add_argument("--borealtc", type=Path, default=BOREALTC)
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    t0, load_start = time.perf_counter(), _common.load_average()
    cmd = _common.command(__file__, sys.argv[1:] if argv is None else argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in _specs(args.borealtc, Path(tmp), quick=False):
            ds = load_dataset(spec.path,
                              channels=None if spec.channels is None else list(spec.channels))
            w = make_windows(ds, window_s=spec.window_s)
            F = MultibandFeatures(channels=list(w.channels)).fit(w.X).transform(w.X)
            extra = {None: F, "gravity": np.hstack([F, _gravity(w)]),
                     "running": np.hstack([F, _running_mean(w, F)])}
            for seed in args.seeds:
                for c, (kind, est) in CANDIDATES.items():
                    r = _score(extra[kind], w.y, w.groups, est, seed, args.splits)
                    rows.append({"data": spec.name, "candidate": c, "seed": seed, **r})
    report = {"settings": {"command": cmd, "n_splits": args.splits, "seeds": args.seeds,
                           "date_utc": _common.utc_now()},
              "rows": rows, "machine": _common.machine_info()}
    _common.publish(report, render_markdown, stem="family_candidates",
                    out=_common.results_dir(args.out, False), load_start=load_start, t0=t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
