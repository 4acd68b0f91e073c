"""Candidates for ``--model feeler``: the classifier's settings and the multiscale block.

Whole runs held out (the ``runs`` protocol's splits and per-split model seeds, as
:func:`feeler.evaluation.evaluate` draws them), on the data sets of ``benchmarks/accuracy.py``.
The candidates are compared on split seeds (``--split-seeds``, default 11 and 12) that the
reported comparison (``benchmarks/accuracy.py``, split seed 101) never uses; that script
refuses a split seed listed in this record. The multiband and multiscale features do not
depend on the training windows, so they are computed once per data set; the ``dilated``
block's biases do, so it is fitted on each split's training windows. aeon's MiniRocket
(``pip install -e ".[peers]"``) is a reference row on the same splits, not a candidate.

A second table checks stability: on :func:`feeler.synth.resonance_classes` (classes of very
uneven size) from 2 to 50 classes, 1 to 16 channels and windows of 170 to 4000 samples, the
lowest training accuracy over several model seeds. A candidate that ever fits its own
training windows at chance is not a candidate.

    python benchmarks/family_candidates.py      # writes benchmarks/results/family_candidates.{md,json}
    python benchmarks/family_candidates.py --only "L2 0.1" --out /tmp/fc
    python benchmarks/family_candidates.py --data rod-synth-4kHz --only dilated --no-stability
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from sklearn.base import clone
from threadpoolctl import threadpool_limits

import _common
from accuracy import BOREALTC, _specs
from feeler.errors import FitWarning
from feeler.evaluation.evaluate import _split_seeds, seeded
from feeler.evaluation.splits import RunSplit
from feeler.features import MultibandFeatures
from feeler.features.dilated import DilatedKernelFeatures
from feeler.features.multiscale import MIN_SAMPLES
from feeler.models import make_model
from feeler.models.family import DILATED as feeler_dilated
from feeler.models.family import feeler_model
from feeler.signals import load_dataset, make_windows
from feeler.synth import resonance_classes


def _vote(**kw):
    """The feeler model's vote (``GuardedVote``) with some of its settings changed."""
    return feeler_model(**kw).named_steps["clf"]


def _unguarded(**kw):
    """The vote without its guard: no member is refitted (``safer`` empty drops a trivial
    member instead, so give it every member's own settings back)."""
    vote = _vote(**kw)
    return vote.set_params(safer={name: {} for name, _ in vote.estimators})


#: The ``dilated`` block's settings of the candidates that add it (``DilatedKernelFeatures``
#: parameters; ``every_length``: also below 256 samples per window).
DILATED_SMALL = {"n_dilations": 8, "n_kernels": 4, "quantiles": (0.25, 0.5, 0.75)}
DILATED_RAW = dict(feeler_dilated)  # the feeler model's: 8 x 8 x 3, no difference
DILATED = {**DILATED_RAW, "diff": True}
DILATED_SMALL_RAW = {**DILATED_SMALL, "diff": False}
DILATED_WIDE_RAW = {**DILATED_RAW, "n_kernels": 16}

CANDIDATES = {  # name -> (features, classifier[, dilated block's settings])
    "previous model: no L2, multiband": ("multiband", _unguarded(l2_regularization=0.0)),
    "L2 0.1, multiband": ("multiband", _vote()),
    "L2 1.0, multiband": ("multiband", _vote(l2_regularization=1.0)),
    "L2 0.1, + multiscale": ("multiscale", _vote()),
    "L2 1.0, + multiscale": ("multiscale", _vote(l2_regularization=1.0)),
    "L2 0.1, trees on 160, logistic on 448, + multiscale": (
        "multiscale", _vote(tree_features=160, linear_features=448)),
    "+ multiscale + dilated 8x4x3": ("multiscale", _vote(), DILATED_SMALL),
    "+ multiscale + dilated 8x4x3, no diff": ("multiscale", _vote(), DILATED_SMALL_RAW),
    "+ multiscale + dilated 8x8x3": ("multiscale", _vote(), DILATED),
    "+ multiscale + dilated 8x8x3, no diff (this model)": ("multiscale", _vote(), DILATED_RAW),
    "+ multiscale + dilated 8x16x3, no diff": ("multiscale", _vote(), DILATED_WIDE_RAW),
    "+ multiscale + dilated 8x8x3, no diff, every window length": (
        "multiscale", _vote(), {**DILATED_RAW, "every_length": True}),
    "+ multiscale + dilated 8x8x3, trees on 160, logistic on 448": (
        "multiscale", _vote(tree_features=160, linear_features=448), DILATED),
    "minirocket (reference)": ("raw", None),
}

#: Reference rows: not feeler candidates, left out of the stability check.
REFERENCES = ("minirocket (reference)",)

#: Split seeds the candidates are compared on; ``benchmarks/accuracy.py`` refuses them.
SPLIT_SEEDS = (11, 12)

#: (classes, channels, samples per window, windows) of the stability check.
STRESS = ((2, 1, 4000, 200), (5, 16, 170, 400), (20, 1, 400, 600), (20, 4, 1000, 600),
          (50, 1, 400, 1000), (50, 8, 2000, 1000))


def _features(w, kind: str) -> np.ndarray:
    fx = MultibandFeatures(channels=list(w.channels),
                           multiscale="auto" if kind == "multiscale" else False)
    return fx.fit(w.X).transform(w.X)


def _with_dilated(F, W, tr, params, seed: int):
    """``F`` beside the ``dilated`` block's features of windows ``W``, fitted on ``W[tr]``:
    as the feeler model adds it, for windows of 256 samples or more (``every_length`` in
    ``params``: for all)."""
    if params is None:
        return F
    params = dict(params)
    if not params.pop("every_length", False) and W.shape[2] < MIN_SAMPLES:
        return F
    fx = DilatedKernelFeatures(**params, random_state=seed).fit(W[tr])
    return np.hstack([F, fx.transform(W)])


def _score(F, W, y, groups, est, seed: int, n_splits: int, dilated=None) -> dict:
    """Per-split accuracies of ``est`` on features ``F`` (``None``: raw windows ``W``), with
    the ``dilated`` block fitted on each split's training windows when ``dilated`` is set;
    the cost counts the block's fit and transform."""
    accs, train, costs, refit = [], [], [], 0
    splits = RunSplit(n_splits, test_size=0.3, random_state=seed).split(W, y, groups)
    for (tr, te), s in zip(splits, _split_seeds(seed, n_splits), strict=True):
        e = seeded(est, s)
        with threadpool_limits(limits=1), warnings.catch_warnings():
            warnings.simplefilter("ignore", FitWarning)
            t0 = time.perf_counter()
            G = W if F is None else _with_dilated(F, W, tr, dilated, s)
            pred = e.fit(G[tr], y[tr]).predict(G[te])
            costs.append(time.perf_counter() - t0)
            train.append(float(np.mean(e.predict(G[tr]) == y[tr])))
        accs.append(float(np.mean(pred == y[te])))
        refit += len(getattr(e, "members_refit_", ()))
    return {"accuracies": accs, "accuracy_mean": float(np.mean(accs)),
            "accuracy_std": float(np.std(accs)), "accuracy_worst": float(np.min(accs)),
            "train_accuracy_min": float(np.min(train)), "members_refit": refit,
            "fit_predict_s_mean": float(np.mean(costs))}


def _stability(names: list[str], model_seeds: int) -> list[dict]:
    rows = []
    for n_classes, n_channels, n_samples, n_windows in STRESS:
        X, y = resonance_classes(n_classes=n_classes, n_channels=n_channels,
                                 n_samples=n_samples, n_windows=n_windows, rng=n_classes)
        feats = {kind: MultibandFeatures(multiscale=kind == "multiscale").fit(X).transform(X)
                 if kind == "multiband" or n_samples >= 256 else None
                 for kind in ("multiband", "multiscale")}
        for c in names:
            kind, est, *dilated = CANDIDATES[c]
            F = feats[kind] if feats[kind] is not None else feats["multiband"]
            train, refit = [], 0
            for rs in range(model_seeds):
                e = seeded(est, rs)
                if dilated:
                    F = _with_dilated(feats[kind] if feats[kind] is not None
                                      else feats["multiband"], X, slice(None), dilated[0], rs)
                with threadpool_limits(limits=1), warnings.catch_warnings():
                    warnings.simplefilter("ignore", FitWarning)
                    train.append(float(np.mean(e.fit(F, y).predict(F) == y)))
                refit += len(e.members_refit_)
            rows.append({"classes": n_classes, "channels": n_channels, "samples": n_samples,
                         "windows": len(y), "candidate": c, "train_accuracy_min":
                         float(np.min(train)), "train_accuracies": train,
                         "members_refit": refit})
    return rows


def render_markdown(report: dict) -> str:
    s = report["settings"]
    names = list(dict.fromkeys(r["data"] for r in report["rows"]))
    lines = ["# Candidates for the feeler model", "", f"Command: `{s['command']}`", "",
             f"Protocol runs, {s['n_splits']} splits per split seed, split seeds "
             f"{s['split_seeds']} (the reported comparison, `benchmarks/accuracy.py`, uses "
             "none of them); per-window accuracy % (mean ± std over splits, worst split in "
             "brackets); classifier fit + predict on precomputed features, one core. "
             f"Date {s['date_utc']}, wall time {s['wall_time_s']} s.", ""]
    for seed in s["split_seeds"]:
        lines += [f"## Split seed {seed}", "", "| candidate | " + " | ".join(names) + " | mean |",
                  "| --- |" + " --- |" * (len(names) + 1)]
        for c in s["candidates"]:
            rs = {r["data"]: r for r in report["rows"] if r["candidate"] == c
                  and r["seed"] == seed}
            cells = [f"{100 * rs[d]['accuracy_mean']:.1f} ± {100 * rs[d]['accuracy_std']:.1f} "
                     f"({100 * rs[d]['accuracy_worst']:.0f})" if d in rs else "-" for d in names]
            mean = (f"{100 * np.mean([r['accuracy_mean'] for r in rs.values()]):.1f}"
                    if len(rs) == len(names) else "-")  # a reference row on some sets only
            lines.append(f"| {c} | " + " | ".join(cells) + f" | {mean} |")
        lines.append("")
    lines += ["## Lowest training accuracy on the data sets", "",
              "| candidate | " + " | ".join(names) + " |", "| --- |" + " --- |" * len(names)]
    for c in s["candidates"]:
        cells = [min((r["train_accuracy_min"] for r in report["rows"]
                      if r["candidate"] == c and r["data"] == d), default=None) for d in names]
        lines.append(f"| {c} | " + " | ".join("-" if v is None else f"{100 * v:.0f}"
                                              for v in cells) + " |")
    guarded = [c for c in s["candidates"] if c not in REFERENCES]
    lines += ["", "## Stability: lowest training accuracy % over model seeds", "",
              f"`resonance_classes` (Dirichlet(0.3) class sizes), {s['model_seeds']} model "
              "seeds each; members refitted by the guard in brackets.", "",
              "| classes × channels × samples (windows) | " + " | ".join(guarded) + " |",
              "| --- |" + " --- |" * len(guarded)]
    for cfg in dict.fromkeys((r["classes"], r["channels"], r["samples"], r["windows"])
                             for r in report["stability"]):
        rs = {r["candidate"]: r for r in report["stability"]
              if (r["classes"], r["channels"], r["samples"], r["windows"]) == cfg}
        lines.append(f"| {cfg[0]} × {cfg[1]} × {cfg[2]} ({cfg[3]}) | " + " | ".join(
            f"{100 * rs[c]['train_accuracy_min']:.0f} ({rs[c]['members_refit']})"
            for c in guarded) + " |")
    lines += ["", "## Cost", "", "Classifier fit + predict seconds per split (mean over splits and "
              "seeds), on precomputed features; with the dilated block, also its fit on the "
              "split's training windows and its transform of all windows; MiniRocket: its fit "
              "and predict on the raw windows.", "",
              "| candidate | " + " | ".join(names) + " |", "| --- |" + " --- |" * len(names)]
    for c in s["candidates"]:
        cells = [[r["fit_predict_s_mean"] for r in report["rows"]
                  if r["candidate"] == c and r["data"] == d] for d in names]
        lines.append(f"| {c} | " + " | ".join(f"{np.mean(v):.3f}" if v else "-"
                                              for v in cells) + " |")
    lines += ["", "## Machine", "", *_common.machine_lines(report["machine"])]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--splits", type=int, default=5)
    p.add_argument("--split-seeds", type=int, nargs="+", default=list(SPLIT_SEEDS))
    p.add_argument("--model-seeds", type=int, default=4,
                   help="model seeds per configuration of the stability check")
    p.add_argument("--borealtc", type=Path, default=BOREALTC)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--only", nargs="+", default=None, metavar="TEXT",
                   help="only the candidates whose names contain one of these texts")
    p.add_argument("--data", nargs="+", default=None, metavar="NAME",
                   help="only these data sets (default all)")
    p.add_argument("--reference-data", nargs="+", default=None, metavar="NAME",
                   help="the reference rows (MiniRocket) only on these data sets (default all)")
    p.add_argument("--no-stability", action="store_true", help="skip the stability check")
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
            if args.data is not None and spec.name not in args.data:
                continue
            ds = load_dataset(spec.path,
                              channels=None if spec.channels is None else list(spec.channels))
            w = make_windows(ds, window_s=spec.window_s)
            feats = {kind: _features(w, kind) for kind in ("multiband", "multiscale")}
            feats["raw"] = None
            for seed in args.split_seeds:
                for c in names:
                    if c in REFERENCES and args.reference_data is not None \
                            and spec.name not in args.reference_data:
                        continue
                    kind, est, *dilated = CANDIDATES[c]
                    est = make_model("minirocket") if est is None else clone(est)
                    r = _score(feats[kind], w.X, w.y, w.groups, est, seed, args.splits,
                               dilated[0] if dilated else None)
                    rows.append({"data": spec.name, "candidate": c, "seed": seed, **r})
                    print(f"{spec.name} seed {seed} {c}: {100 * r['accuracy_mean']:.1f}",
                          file=sys.stderr, flush=True)
    stability = [] if args.no_stability else _stability(
        [c for c in names if c not in REFERENCES], args.model_seeds)
    report = {"settings": {"command": cmd, "n_splits": args.splits,
                           "split_seeds": args.split_seeds, "model_seeds": args.model_seeds,
                           "candidates": names, "date_utc": _common.utc_now()},
              "rows": rows, "stability": stability, "machine": _common.machine_info()}
    _common.publish(report, render_markdown, stem="family_candidates",
                    out=_common.results_dir(args.out, False), load_start=load_start, t0=t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
