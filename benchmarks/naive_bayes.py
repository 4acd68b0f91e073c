"""Benchmark CrunchBot's real-time texture classification: one window against the 100 ms budget.

CrunchBot (TAROS 2011, §2.4) classifies each floor whisker every 100 ms on its latest 200
samples (100 ms at 2 kHz, two deflection axes). Measured side by side in one run, microseconds
to classify **one** 200-sample, 2-channel window among 3 textures (``vinyl``, ``smooth_carpet``,
``rough_carpet``), called one window at a time as the robot does:

1. **StationaryNaiveBayes.predict_log_likelihood** -- the log-likelihood vector navigation
   consumes;
2. **StationaryNaiveBayes.predict** -- the label;
3. **GaussianNB on paper-8** -- ``FeatureExtractor("paper8") → StandardScaler → GaussianNB``;
4. **paper-8 MLP** -- feeler's ``mlp`` model (the rod paper's classifier);

and, for reference, the same four called once on a batch of windows (cost per window).

All models are fitted once on synthetic whisker data (``feeler.synth.whisker``). Each method is
timed ``--repeats`` times over ``--calls`` single-window calls, the methods taking turns
round-robin; the **best** repeat is reported (the median is kept in the JSON). Targets: every
call far below the 100 ms budget; the naive Bayes log-likelihood below **50 µs**.

Usage
-----
::

    python benchmarks/naive_bayes.py           # writes benchmarks/results/naive_bayes.{md,json}
    python benchmarks/naive_bayes.py --quick   # smoke run, prints only (unless --out is given)

Exit status 0 when the 50 µs target holds, 1 when it does not (results are written either way).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from sklearn.naive_bayes import GaussianNB
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

from feeler.features import FeatureExtractor
from feeler.models import StationaryNaiveBayes, make_model
from feeler.signals import make_windows
from feeler.synth import synth_whisker_texture_dataset

# Run as a file, not as a package: put this folder on sys.path so that the shared helpers in
# benchmarks/_common.py import from any working directory.
sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.naive_bayes")

BUDGET_US = 100_000.0  # CrunchBot classifies every 100 ms
TARGET_US = 50.0  # one naive Bayes window, well under the live budget
WINDOW_S = 0.1  # 200 samples at 2 kHz


def build(seed: int, seconds_per_class: float):
    """Fitted models and a batch of test windows ``(n, 2, 200)``."""
    train = synth_whisker_texture_dataset(seconds_per_class=seconds_per_class, seed=seed)
    test = synth_whisker_texture_dataset(seconds_per_class=seconds_per_class, seed=seed + 1)
    wtr, wte = make_windows(train, window_s=WINDOW_S), make_windows(test, window_s=WINDOW_S)
    with threadpool_limits(limits=1):
        nb = StationaryNaiveBayes().fit(wtr.X, wtr.y)
        gnb = Pipeline([
            ("features", FeatureExtractor("paper8", channels=list(wtr.channels))),
            ("scale", StandardScaler()),
            ("clf", GaussianNB()),
        ]).fit(wtr.X, wtr.y)
        mlp = make_model("mlp", channels=wtr.channels, random_state=seed).fit(wtr.X, wtr.y)
    return nb, gnb, mlp, wte


def _per_call_loop(fn: Callable, X: np.ndarray) -> Callable[[], None]:
    def loop() -> None:
        for i in range(X.shape[0]):
            fn(X[i : i + 1])

    return loop


def time_interleaved(fns: dict[str, Callable[[], object]], repeats: int) -> dict[str, list[float]]:
    """Wall time (s) of each of ``fns``, ``repeats`` times, round-robin."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return times


METHODS = (
    ("nb_loglik", "StationaryNaiveBayes `predict_log_likelihood`"),
    ("nb_predict", "StationaryNaiveBayes `predict`"),
    ("gnb_paper8", "GaussianNB on paper-8 features (`predict`)"),
    ("mlp_paper8", "paper-8 MLP (`predict`)"),
)


def run(calls: int, batch: int, repeats: int, seed: int, seconds_per_class: float) -> dict:
    nb, gnb, mlp, wte = build(seed, seconds_per_class)
    X = wte.X
    rng = np.random.default_rng(seed)
    Xc = X[rng.integers(0, len(X), calls)]
    Xb = X[rng.integers(0, len(X), batch)]
    fns = {"nb_loglik": nb.predict_log_likelihood, "nb_predict": nb.predict,
           "gnb_paper8": gnb.predict, "mlp_paper8": mlp.predict}
    # correctness guard: one-at-a-time equals batched; predict is the argmax of the likelihood
    ll = nb.predict_log_likelihood(Xc[:20])
    one = np.concatenate([nb.predict_log_likelihood(x[None]) for x in Xc[:20]])
    np.testing.assert_allclose(one, ll, rtol=1e-12)
    assert (nb.classes_[ll.argmax(1)] == nb.predict(Xc[:20])).all()
    accuracy = {k: float(np.mean(fns[k](X) == wte.y)) for k in ("nb_predict", "gnb_paper8",
                                                                  "mlp_paper8")}
    with threadpool_limits(limits=1):
        single = time_interleaved({k: _per_call_loop(f, Xc) for k, f in fns.items()}, repeats)
        batched = time_interleaved({k: (lambda f=f: f(Xb)) for k, f in fns.items()}, repeats)

    def stats(times: list[float], n: int) -> dict:
        return {"best_us": min(times) / n * 1e6, "median_us": statistics.median(times) / n * 1e6,
                "n_windows": n, "repeats": len(times)}

    timings = {k: {"single": stats(single[k], calls), "batched": stats(batched[k], batch)}
               for k in fns}
    base = timings["nb_loglik"]["single"]["best_us"]
    return {
        "window": {"samples": X.shape[2], "channels": X.shape[1], "classes": nb.classes_.tolist(),
                   "rate_hz": wte.rate_hz},
        "timings": timings,
        "ratios_to_nb_loglik_single": {k: timings[k]["single"]["best_us"] / base for k in fns},
        "budget_fraction_single": {k: timings[k]["single"]["best_us"] / BUDGET_US for k in fns},
        "test_accuracy_100ms": accuracy,
        "target_met": base < TARGET_US,
    }


def render_markdown(report: dict) -> str:
    r = report["results"]
    s = report["settings"]
    lines = [
        "# Real-time whisker texture classification: one 200-sample window",
        "",
        f"Command: `{report['command']}`  ",
        f"Date (UTC): {report['date_utc']}; whole run {s['wall_time_s']} s",
        "",
        f"One window: {r['window']['samples']} samples × {r['window']['channels']} channels "
        f"(100 ms at {r['window']['rate_hz']:g} Hz), {len(r['window']['classes'])} textures "
        f"({', '.join(r['window']['classes'])}). Each figure is the **best of {s['repeats']}** "
        f"runs (`time.perf_counter`) divided by the windows in the run; methods interleaved "
        "round-robin; one BLAS thread. Medians are in `naive_bayes.json`.",
        "",
        "| method | µs, one window per call | ratio to NB log-likelihood | share of the "
        "100 ms budget | µs/window, batched | test accuracy (100 ms) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for key, label in METHODS:
        t = r["timings"][key]
        acc = r["test_accuracy_100ms"].get(key, r["test_accuracy_100ms"]["nb_predict"]
                                           if key == "nb_loglik" else None)
        lines.append(
            f"| {label} | {t['single']['best_us']:.1f} | "
            f"{r['ratios_to_nb_loglik_single'][key]:.1f}× | "
            f"{100 * r['budget_fraction_single'][key]:.3f} % | {t['batched']['best_us']:.2f} | "
            f"{100 * acc:.1f} % |"
        )
    nb = r["timings"]["nb_loglik"]["single"]["best_us"]
    lines += [
        "",
        f"## Target: naive Bayes log-likelihood of one window < {TARGET_US:.0f} µs",
        "",
        f"- {nb:.1f} µs — {'met' if r['target_met'] else '**missed**'}; "
        f"{BUDGET_US / nb:,.0f}× inside the 100 ms between classifications.",
        "",
        f"Single-window calls: {s['calls']} per repeat; batched: {s['batch']} windows per call. "
        "Test accuracy: a held-out synthetic run of every texture (another seed), trained on "
        "one texture at a time.",
        "",
        "## Machine",
        "",
    ]
    lines += _common.machine_lines(report["machine"])
    lines.append(f"- BLAS: {report['machine']['blas_threads']}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; 0 if the 50 µs target holds, 1 if not."""
    parser = argparse.ArgumentParser(
        prog="benchmarks/naive_bayes.py",
        description="µs to classify one 200-sample 2-channel whisker window: stationary naive "
        "Bayes vs GaussianNB on paper-8 vs the paper-8 MLP.",
    )
    parser.add_argument("--quick", action="store_true",
                        help="few calls and 2 repeats; writes files only if --out is given")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for naive_bayes.md/.json (default benchmarks/results)")
    parser.add_argument("--repeats", type=int, default=None, help="timed runs per method (7)")
    parser.add_argument("--seed", type=int, default=0)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    if args.repeats is not None and args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    repeats = args.repeats or (2 if args.quick else 7)
    calls, batch = (100, 300) if args.quick else (1000, 3000)
    out = _common.results_dir(args.out, args.quick)
    load_start = _common.load_average()
    t0 = time.perf_counter()
    results = run(calls, batch, repeats, args.seed, seconds_per_class=20.0 if args.quick else 60.0)
    report = {
        "command": _common.command(__file__, args_list),
        "date_utc": _common.utc_now(),
        "settings": {"repeats": repeats, "calls": calls, "batch": batch, "seed": args.seed,
                     "statistic": "best (minimum) of the repeats, per window",
                     "budget_us": BUDGET_US, "target_us": TARGET_US,
                     "wall_time_s": None},
        "machine": {
            **_common.machine_info(),
            "blas_threads": "limited to 1 (threadpoolctl) while timing",
        },
        "results": results,
    }
    _common.publish(report, render_markdown, stem="naive_bayes", out=out, load_start=load_start,
                    t0=t0)
    if not results["target_met"]:
        logger.warning("target missed: one naive Bayes window takes >= %.0f µs", TARGET_US)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
