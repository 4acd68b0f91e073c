"""Candidates for ``--model feeler``: classifiers and extra features on the multiband features.

Whole runs held out (the ``runs`` protocol's splits and per-split model seeds, as
:func:`feeler.evaluation.evaluate` draws them), on the four data sets of
``benchmarks/accuracy.py``; seed 1 selects, seed 2 confirms. The multiband features do not
depend on the training windows, so they are computed once per data set.

    python benchmarks/family_candidates.py      # writes benchmarks/results/family_candidates.{md,json}
    python benchmarks/family_candidates.py --only final: vote, --out /tmp/fc   # the votes only
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier, VotingClassifier
from sklearn.feature_selection import SelectPercentile, f_classif
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from threadpoolctl import threadpool_limits

import _common
from accuracy import BOREALTC, _specs
from feeler.evaluation.evaluate import _split_seeds, seeded
from feeler.evaluation.splits import RunSplit
from feeler.features import MultibandFeatures
from feeler.models.family import feeler_model
from feeler.models.selection import TopFeatures
from feeler.signals import load_dataset, make_windows


def _trees(**kw):
    return HistGradientBoostingClassifier(**{"max_iter": 40, "learning_rate": 0.25,
                                             "max_leaf_nodes": 15, "max_bins": 63,
                                             "early_stopping": False, **kw})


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


def _linear():
    return make_pipeline(StandardScaler(), LogisticRegression(C=0.3, max_iter=300))


def _vote(trees, linear) -> VotingClassifier:
    """A soft vote (mean probability) of ``trees`` and ``linear``, as the final model's."""
    return VotingClassifier([("trees", trees), ("linear", linear)], voting="soft")


def _as_float32(X):
    return np.asarray(X, dtype=np.float32)


def _linear32(k: int | None = None):
    """Standardise in float64, then logistic regression on float32 (half the memory traffic);
    on the ``k`` features with the largest ANOVA F if given."""
    steps = [] if k is None else [TopFeatures(k)]
    return make_pipeline(*steps, StandardScaler(), FunctionTransformer(_as_float32),
                         LogisticRegression(C=0.3, max_iter=300))


def _trees_on_top(k: int, **kw):
    """The trees (30 % of the features per split) on the ``k`` features with the largest
    ANOVA F (all if fewer)."""
    return make_pipeline(TopFeatures(k), _trees(max_features=0.3, **kw))


def _trees_on_best(percent: int, **kw):
    """The trees (30 % per split) on the ``percent`` % of features with the largest ANOVA F."""
    return make_pipeline(SelectPercentile(f_classif, percentile=percent),
                         _trees(max_features=0.3, **kw))


_T30 = {"max_iter": 30, "learning_rate": 0.3}
_T20 = {"max_iter": 20, "learning_rate": 0.35}
CANDIDATES = {  # name -> (extra features, classifier)
    "trees (previous model)": (None, _trees()),
    "trees, 20 rounds": (None, _trees(**_T20)),
    "trees, 30 % features per split": (None, _trees(max_features=0.3)),
    "logistic regression alone": (None, _linear()),
    "vote trees 30 % + logistic (previous final)": (None, _vote(_trees(max_features=0.3),
                                                               _linear())),
    "vote, logistic on float32": (None, _vote(_trees(max_features=0.3), _linear32())),
    "vote, trees 30 rounds": (None, _vote(_trees(max_features=0.3, **_T30), _linear())),
    "vote, trees 20 rounds": (None, _vote(_trees(max_features=0.3, **_T20), _linear())),
    "vote, trees on the best 50 % (F test)": (None, _vote(_trees_on_best(50), _linear())),
    "vote, trees on the best 25 % (F test)": (None, _vote(_trees_on_best(25), _linear())),
    "vote, trees on the best 112, logistic on float32": (
        None, _vote(_trees_on_top(112), _linear32())),
    "vote, trees on the best 112 30 rounds, logistic on float32": (
        None, _vote(_trees_on_top(112, **_T30), _linear32())),
    "vote, trees on the best 112, logistic on float32 on the best 224": (
        None, _vote(_trees_on_top(112), _linear32(224))),
    "vote, trees on the best 112 30 rounds, logistic on float32 on the best 224": (
        None, _vote(_trees_on_top(112, **_T30), _linear32(224))),
    "vote, trees on the best 96, logistic on float32 on the best 224": (
        None, _vote(_trees_on_top(96), _linear32(224))),
    "vote, trees on the best 80, logistic on float32 on the best 224": (
        None, _vote(_trees_on_top(80), _linear32(224))),
    "final: trees on the best 80 30 rounds, logistic on float32 on the best 224": (None, FINAL),
    "vote, trees on the best 80, logistic on float32 on the best 168": (
        None, _vote(_trees_on_top(80), _linear32(168))),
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
        for c in s.get("candidates", CANDIDATES):
            rs = [r for r in report["rows"] if r["candidate"] == c and r["seed"] == seed]
            cells = [f"{100 * r['accuracy_mean']:.1f} ± {100 * r['accuracy_std']:.1f}" for r in rs]
            mean = 100 * np.mean([r["accuracy_mean"] for r in rs])
            lines.append(f"| {c} | " + " | ".join(cells) + f" | {mean:.1f} |")
        lines.append("")
    lines += ["## Cost", "", "Classifier fit + predict seconds per split (mean over splits and "
              "seeds), on precomputed features.", "",
              "| candidate | " + " | ".join(names) + " |", "| --- |" + " --- |" * len(names)]
    for c in s.get("candidates", CANDIDATES):
        cells = [np.mean([r["fit_predict_s_mean"] for r in report["rows"]
                          if r["candidate"] == c and r["data"] == d]) for d in names]
        lines.append(f"| {c} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")
    lines += ["", "## Machine", "", *_common.machine_lines(report["machine"])]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--splits", type=int, default=5)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    p.add_argument("--borealtc", type=Path, default=BOREALTC)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--only", nargs="+", default=None, metavar="TEXT",
                   help="only the candidates whose names contain one of these texts")
    args = p.parse_args(argv)
    names = [c for c in CANDIDATES
             if args.only is None or any(t in c for t in args.only)]
    if not names:
        p.error(f"--only {args.only} matches no candidate of {list(CANDIDATES)}")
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
                for c in names:
                    kind, est = CANDIDATES[c]
                    r = _score(extra[kind], w.y, w.groups, est, seed, args.splits)
                    rows.append({"data": spec.name, "candidate": c, "seed": seed, **r})
    report = {"settings": {"command": cmd, "n_splits": args.splits, "seeds": args.seeds,
                           "candidates": names,
                           "date_utc": _common.utc_now()},
              "rows": rows, "machine": _common.machine_info()}
    _common.publish(report, render_markdown, stem="family_candidates",
                    out=_common.results_dir(args.out, False), load_start=load_start, t0=t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
