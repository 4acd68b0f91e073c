"""Benchmark the paper-8 features: feeler against a naive per-window loop and tsfresh.

For 200-sample and 4000-sample windows of one channel, measured side by side in one run:

1. **feeler batched** -- one ``FeatureExtractor(features="paper8").transform`` call on a batch;
2. **feeler one at a time** -- ``transform(X[i:i + 1])`` in a Python loop;
3. **naive loop** -- per window, the eight features from ``numpy`` / ``scipy.stats`` calls;
4. **tsfresh** -- ``tsfresh.extract_features`` with a custom ``default_fc_parameters`` dict
   (``n_jobs=0``, progress bar off: one process).

Every figure is microseconds per window. Each method is timed ``--repeats`` times (default 7)
with :func:`time.perf_counter`, the methods taking turns round-robin so that background load
falls on all of them alike, and the **best** (smallest) time is reported, as ``timeit`` does:
the least disturbed run is the best estimate of the cost; the median is kept in the JSON too.
The batch sizes differ per method (the loops and tsfresh are slow), so that the run stays short;
what is compared is the cost per window.

The extractor is fitted once on the batched windows, so its 20 crossing levels exist; the naive
loop and tsfresh count crossings of the same 20 levels.

The benchmark also guards correctness: feeler's values must agree with the naive loop (all eight
features), the batched call with the one-at-a-time calls, and tsfresh where the definitions
coincide (see *tsfresh equivalents*); a disagreement raises ``AssertionError``.

tsfresh equivalents
-------------------
=================  ============================================================================
feeler feature     tsfresh calculator
=================  ============================================================================
mean               ``mean`` -- same definition, asserted.
variance           ``variance`` (``np.var``, biased) -- same definition, asserted.
skewness           ``skewness`` -- ``pandas.Series.skew``, the bias-adjusted G1 estimator, not
                   feeler's biased :math:`m_3/m_2^{3/2}`; reported, and reported again after
                   converting feeler's value with :math:`G_1 = g_1\\sqrt{W(W-1)}/(W-2)`.
kurtosis           ``kurtosis`` -- ``pandas.Series.kurtosis``, the bias-adjusted G2 estimator;
                   reported, and after :math:`G_2 = ((W+1)g_2 + 6)(W-1)/((W-2)(W-3))`.
moment5            none: tsfresh has no fifth moment; nothing is computed for it.
crossings          ``number_crossing_m`` for each of the 20 levels ``m``, summed afterwards.
                   tsfresh tests ``x > m``, feeler ``x >= m``; the counts coincide unless a
                   sample equals a level, so they are asserted on the windows where none does.
total_variation    ``absolute_sum_of_changes`` -- same definition, asserted.
upper_spectrum     ``fft_coefficient`` with ``attr="abs"`` for every coefficient ``k`` from
                   :math:`\\lfloor(\\lfloor W/2\\rfloor+1)/2\\rfloor` to :math:`\\lfloor W/2\\rfloor`
                   (the same upper half of the ``rfft`` bins: 51 for W=200, 1001 for W=4000),
                   summed and divided by W afterwards -- asserted. tsfresh has no single
                   calculator for a band sum (``fft_aggregated`` and ``spkt_welch_density``
                   give other quantities); this is the closest it offers.
=================  ============================================================================

Building tsfresh's long-format ``DataFrame`` from the window array, and summing its crossing and
spectrum columns, are not part of its timed figure (the frame build is reported apart).

Data: seeded synthetic windows resembling rod accelerometer data sampled at 4 kHz -- Gaussian
noise plus sparse impulses (about 20 per second) ringing at the rod's resonance (300 Hz,
10 ms decay), with a roughness gain and a small offset drawn per window.

Usage
-----
::

    python benchmarks/features.py            # full run, writes benchmarks/results/features.{md,json}
    python benchmarks/features.py --quick    # smoke run, prints only (unless --out is given)

Output: a markdown table of µs/window and of the ratios tsfresh / feeler batched,
naive / feeler batched and one-at-a-time / batched, the machine (platform, CPU, cores, library
versions, ``threadpoolctl`` thread pools), and whether the target holds: feeler batched at least
50x faster than tsfresh per window. The exit status is 0 when it holds for every window length,
1 when it does not (the results are written either way), 2 when tsfresh is missing.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import scipy.signal
import scipy.stats

from feeler.features import PAPER8_NAMES, FeatureExtractor

# Run as a file, not as a package: put this folder on sys.path so that the shared helpers in
# benchmarks/_common.py import from any working directory.
sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.features")

TARGET_TSFRESH_RATIO = 50.0  # feeler batched must be at least this many times faster per window
FS_HZ = 4000.0  # sampling rate of the synthetic rod data


@dataclass(frozen=True)
class Case:
    """One window length and the number of windows each method is timed on."""

    n_samples: int
    n_batch: int
    n_loop: int
    n_tsfresh: int


def _cases(quick: bool) -> tuple[Case, ...]:
    if quick:
        return (Case(200, 200, 50, 20), Case(4000, 50, 20, 10))
    return (Case(200, 2000, 1000, 1000), Case(4000, 500, 250, 200))


# --------------------------------------------------------------------------------------------
# data


def rod_like_windows(rng: np.random.Generator, n_windows: int, n_samples: int) -> np.ndarray:
    """Synthetic rod accelerometer windows, shape ``(n_windows, n_samples)``, in g.

    Gaussian noise (0.1 g times a per-window roughness gain) plus sparse impulses (rate
    20 /s at :data:`FS_HZ`) filtered by a two-pole resonator at 300 Hz with a 10 ms decay,
    plus a per-window offset of about 0.05 g.
    """
    gain = rng.lognormal(mean=0.0, sigma=0.5, size=(n_windows, 1))
    offset = rng.normal(0.0, 0.05, size=(n_windows, 1))
    noise = 0.1 * gain * rng.normal(size=(n_windows, n_samples))
    hits = rng.random((n_windows, n_samples)) < 20.0 / FS_HZ
    kicks = np.where(hits, gain * rng.normal(0.0, 1.0, size=(n_windows, n_samples)), 0.0)
    r = np.exp(-1.0 / (0.010 * FS_HZ))
    w = 2.0 * np.pi * 300.0 / FS_HZ
    ring = scipy.signal.lfilter([1.0], [1.0, -2.0 * r * np.cos(w), r * r], kicks, axis=-1)
    return offset + noise + ring


# --------------------------------------------------------------------------------------------
# the baselines


def naive_paper8(x: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """The eight features of one window ``x`` (1-D), the obvious way; shape ``(8,)``."""
    n = x.size
    std = np.std(x)
    crossings = 0
    for level in thresholds:
        crossings += np.count_nonzero(np.diff(x >= level))
    amp = np.abs(np.fft.rfft(x)) / n
    return np.array(
        [
            np.mean(x),
            np.var(x),
            scipy.stats.skew(x),
            scipy.stats.kurtosis(x),
            scipy.stats.moment(x, order=5) / std**5,
            crossings,
            np.sum(np.abs(np.diff(x))),
            np.sum(amp[amp.size // 2 :]),
        ]
    )


def naive_loop(X: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """:func:`naive_paper8` over the rows of ``X``, shape ``(n_windows, 8)``."""
    out = np.empty((X.shape[0], 8))
    for i in range(X.shape[0]):
        out[i] = naive_paper8(X[i], thresholds)
    return out


def one_at_a_time(fx: FeatureExtractor, X: np.ndarray) -> np.ndarray:
    """``fx.transform`` called on one window at a time, shape ``(n_windows, 8)``."""
    out = np.empty((X.shape[0], len(PAPER8_NAMES)))
    for i in range(X.shape[0]):
        out[i] = fx.transform(X[i : i + 1])[0]
    return out


def upper_bins(n_samples: int) -> range:
    """The ``rfft`` bins summed by feeler's ``upper_spectrum`` for windows of ``n_samples``."""
    n_bins = n_samples // 2 + 1
    return range(n_bins // 2, n_bins)


def tsfresh_parameters(thresholds: np.ndarray, n_samples: int) -> dict:
    """tsfresh ``default_fc_parameters`` for the paper-8 equivalents (no fifth moment)."""
    return {
        "mean": None,
        "variance": None,
        "skewness": None,
        "kurtosis": None,
        "number_crossing_m": [{"m": float(m)} for m in thresholds],
        "absolute_sum_of_changes": None,
        "fft_coefficient": [{"coeff": k, "attr": "abs"} for k in upper_bins(n_samples)],
    }


def tsfresh_frame(X: np.ndarray):
    """Windows ``(n_windows, n_samples)`` as tsfresh's long format ``id, time, value``."""
    import pandas as pd

    n_windows, n_samples = X.shape
    return pd.DataFrame(
        {
            "id": np.repeat(np.arange(n_windows), n_samples),
            "time": np.tile(np.arange(n_samples), n_windows),
            "value": X.ravel(),
        }
    )


def tsfresh_extract(frame, parameters: dict):
    """``tsfresh.extract_features`` in one process, rows sorted by window id."""
    from tsfresh import extract_features

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        F = extract_features(
            frame,
            column_id="id",
            column_sort="time",
            column_value="value",
            default_fc_parameters=parameters,
            n_jobs=0,
            disable_progressbar=True,
        )
    return F.sort_index()


def tsfresh_as_paper8(F, n_samples: int) -> np.ndarray:
    """tsfresh's columns folded into feeler's eight, shape ``(n_windows, 8)``; moment5 is NaN."""
    cols = F.columns
    crossing = [c for c in cols if c.startswith("value__number_crossing_m__")]
    fft = [c for c in cols if c.startswith("value__fft_coefficient__")]
    if len(fft) != len(upper_bins(n_samples)):
        raise RuntimeError(f"expected {len(upper_bins(n_samples))} fft columns, got {len(fft)}")
    return np.column_stack(
        [
            F["value__mean"].to_numpy(),
            F["value__variance"].to_numpy(),
            F["value__skewness"].to_numpy(),
            F["value__kurtosis"].to_numpy(),
            np.full(len(F), np.nan),
            F[crossing].to_numpy().sum(axis=1),
            F["value__absolute_sum_of_changes"].to_numpy(),
            F[fft].to_numpy().sum(axis=1) / n_samples,
        ]
    )


# --------------------------------------------------------------------------------------------
# timing and checks


def time_interleaved(
    fns: dict[str, Callable[[], object]], repeats: int
) -> tuple[dict[str, list[float]], dict[str, object]]:
    """Time each of ``fns`` ``repeats`` times, round-robin; wall times (s) and last results.

    Interleaving the methods (a, b, c, a, b, c, ...) rather than running each one's repeats in
    a row exposes every method to the same background load over the run.
    """
    times: dict[str, list[float]] = {name: [] for name in fns}
    results: dict[str, object] = {}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            results[name] = fn()
            times[name].append(time.perf_counter() - t0)
    return times, results


def _per_window_us(times: list[float], n_windows: int) -> dict:
    return {
        "best_us": min(times) / n_windows * 1e6,
        "median_us": statistics.median(times) / n_windows * 1e6,
        "n_windows": n_windows,
        "repeats": len(times),
    }


def pandas_g1(skew: np.ndarray, n: int) -> np.ndarray:
    """Biased skewness ``g1`` converted to the adjusted ``G1`` of ``pandas.Series.skew``."""
    return skew * np.sqrt(n * (n - 1.0)) / (n - 2.0)


def pandas_g2(kurt: np.ndarray, n: int) -> np.ndarray:
    """Biased excess kurtosis ``g2`` converted to the adjusted ``G2`` of pandas."""
    return ((n + 1.0) * kurt + 6.0) * (n - 1.0) / ((n - 2.0) * (n - 3.0))


def _max_rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def check_agreement(
    feeler_batch: np.ndarray,
    feeler_single: np.ndarray,
    naive: np.ndarray,
    ts: np.ndarray,
    X: np.ndarray,
    thresholds: np.ndarray,
) -> dict:
    """Assert the agreements that must hold; return the figures reported in the output.

    ``feeler_batch`` covers at least as many windows (the first rows of ``X``) as the others.
    """
    n = X.shape[1]
    ref = feeler_batch[: naive.shape[0]]
    np.testing.assert_allclose(naive, ref, rtol=1e-9, atol=1e-12, err_msg="naive vs feeler")
    np.testing.assert_allclose(
        feeler_single,
        feeler_batch[: feeler_single.shape[0]],
        rtol=1e-12,
        atol=1e-15,
        err_msg="feeler one-at-a-time vs batched",
    )
    f = feeler_batch[: ts.shape[0]]
    idx = {name: i for i, name in enumerate(PAPER8_NAMES)}
    for name in ("mean", "variance", "total_variation", "upper_spectrum"):
        j = idx[name]
        np.testing.assert_allclose(
            ts[:, j], f[:, j], rtol=1e-9, atol=1e-12, err_msg=f"tsfresh vs feeler: {name}"
        )
    # tsfresh counts x > m, feeler x >= m: equal unless a sample sits exactly on a level.
    on_level = np.isin(X[: ts.shape[0]], thresholds).any(axis=1)
    j = idx["crossings"]
    np.testing.assert_array_equal(
        ts[~on_level, j], f[~on_level, j], err_msg="tsfresh vs feeler: crossings"
    )
    js, jk = idx["skewness"], idx["kurtosis"]
    return {
        "naive_vs_feeler_max_rel": {
            name: _max_rel(naive[:, i], ref[:, i]) for name, i in idx.items()
        },
        "tsfresh_vs_feeler_max_rel": {
            name: _max_rel(ts[:, idx[name]], f[:, idx[name]])
            for name in ("mean", "variance", "crossings", "total_variation", "upper_spectrum")
        },
        "crossings_windows_excluded": int(on_level.sum()),
        "skewness_max_abs_diff": float(np.max(np.abs(ts[:, js] - f[:, js]))),
        "kurtosis_max_abs_diff": float(np.max(np.abs(ts[:, jk] - f[:, jk]))),
        "skewness_max_rel_after_g1": _max_rel(pandas_g1(f[:, js], n), ts[:, js]),
        "kurtosis_max_rel_after_g2": _max_rel(pandas_g2(f[:, jk], n), ts[:, jk]),
        "windows_compared": {"naive": naive.shape[0], "tsfresh": ts.shape[0]},
    }


def run_case(case: Case, rng: np.random.Generator, repeats: int) -> dict:
    """Time the four methods on one window length and check that they agree."""
    X = rod_like_windows(rng, case.n_batch, case.n_samples)
    fx = FeatureExtractor(features="paper8").fit(X)
    thresholds = fx.thresholds_[0]
    X_loop, X_ts = X[: case.n_loop], X[: case.n_tsfresh]
    params = tsfresh_parameters(thresholds, case.n_samples)

    frame = tsfresh_frame(X_ts)
    logger.info(
        "W=%d: timing %d repeats of feeler batched (%d windows), feeler one at a time and the "
        "naive loop (%d), tsfresh (%d)",
        case.n_samples,
        repeats,
        case.n_batch,
        case.n_loop,
        case.n_tsfresh,
    )
    t, out = time_interleaved(
        {
            "feeler_batched": lambda: fx.transform(X),
            "feeler_one_at_a_time": lambda: one_at_a_time(fx, X_loop),
            "naive_loop": lambda: naive_loop(X_loop, thresholds),
            "tsfresh": lambda: tsfresh_extract(frame, params),
            "tsfresh_frame_build": lambda: tsfresh_frame(X_ts),
        },
        repeats,
    )
    F_batch, F_single, F_naive = (
        out["feeler_batched"],
        out["feeler_one_at_a_time"],
        out["naive_loop"],
    )
    F_ts = out["tsfresh"]

    agreement = check_agreement(
        F_batch, F_single, F_naive, tsfresh_as_paper8(F_ts, case.n_samples), X, thresholds
    )
    timings = {
        "feeler_batched": _per_window_us(t["feeler_batched"], case.n_batch),
        "feeler_one_at_a_time": _per_window_us(t["feeler_one_at_a_time"], case.n_loop),
        "naive_loop": _per_window_us(t["naive_loop"], case.n_loop),
        "tsfresh": _per_window_us(t["tsfresh"], case.n_tsfresh),
        "tsfresh_frame_build": _per_window_us(t["tsfresh_frame_build"], case.n_tsfresh),
    }
    base = timings["feeler_batched"]["best_us"]
    ratios = {
        "tsfresh / feeler batched": timings["tsfresh"]["best_us"] / base,
        "naive / feeler batched": timings["naive_loop"]["best_us"] / base,
        "one-at-a-time / batched": timings["feeler_one_at_a_time"]["best_us"] / base,
    }
    return {
        "case": asdict(case),
        "timings": timings,
        "ratios": ratios,
        "target_met": ratios["tsfresh / feeler batched"] >= TARGET_TSFRESH_RATIO,
        "tsfresh_columns": int(F_ts.shape[1]),
        "tsfresh_fft_bins": len(upper_bins(case.n_samples)),
        "agreement": agreement,
    }


# --------------------------------------------------------------------------------------------
# machine and report


def extra_versions() -> dict[str, str]:
    """pandas's and (if installed) tsfresh's versions, for :func:`_common.machine_info`."""
    import pandas as pd

    versions = {"pandas": pd.__version__}
    try:
        import tsfresh

        versions["tsfresh"] = tsfresh.__version__
    except ImportError:
        pass
    return versions


def render_markdown(report: dict) -> str:
    """The results as a markdown document (the same text is printed and written)."""
    cases = report["cases"]
    head = " | ".join(f"W={c['case']['n_samples']} µs/window | windows" for c in cases)
    rule = "|---" + "|---:|---:" * len(cases) + "|"
    rep = report["settings"]
    lines = [
        "# Paper-8 features: feeler vs a naive loop vs tsfresh",
        "",
        f"Command: `{report['command']}`  ",
        f"Date (UTC): {report['date_utc']}; whole run {rep['wall_time_s']} s",
        "",
        f"Each figure is the **best of {rep['repeats']}** runs with `time.perf_counter`, "
        "divided by the windows in the run; the methods' runs are interleaved round-robin; "
        "1 channel. Medians are in `features.json`.",
        "",
        "## µs per window",
        "",
        f"| method | {head} |",
        rule,
    ]
    rows = [
        ("feeler batched (one `transform`)", "feeler_batched"),
        ("feeler one at a time (`transform(X[i:i+1])`)", "feeler_one_at_a_time"),
        ("naive loop (numpy / scipy.stats)", "naive_loop"),
        ("tsfresh `extract_features` (n_jobs=0)", "tsfresh"),
        ("tsfresh long-format DataFrame build (not in the row above)", "tsfresh_frame_build"),
    ]
    for label, key in rows:
        cells = " | ".join(
            f"{c['timings'][key]['best_us']:.1f} | {c['timings'][key]['n_windows']}" for c in cases
        )
        lines.append(f"| {label} | {cells} |")
    lines += [
        "",
        "## Ratios (per window, best times)",
        "",
        "| ratio | " + " | ".join(f"W={c['case']['n_samples']}" for c in cases) + " |",
        "|---" + "|---:" * len(cases) + "|",
    ]
    for name in cases[0]["ratios"]:
        lines.append(f"| {name} | " + " | ".join(f"{c['ratios'][name]:.1f}×" for c in cases) + " |")
    lines += [
        "",
        f"## Target: feeler batched ≥ {TARGET_TSFRESH_RATIO:.0f}× faster than tsfresh",
        "",
    ]
    for c in cases:
        verdict = "met" if c["target_met"] else "**missed**"
        lines.append(
            f"- W={c['case']['n_samples']}: {c['ratios']['tsfresh / feeler batched']:.1f}× — "
            f"{verdict}"
        )
    lines += [
        "",
        "## Agreement (asserted unless marked *reported*)",
        "",
        "| check | " + " | ".join(f"W={c['case']['n_samples']}" for c in cases) + " |",
        "|---" + "|---:" * len(cases) + "|",
    ]
    agreement_rows = [
        (
            "naive vs feeler, worst max rel. diff over the 8 features",
            lambda a: f"{max(a['naive_vs_feeler_max_rel'].values()):.1e}",
        ),
        (
            "tsfresh vs feeler max rel. diff: mean, variance, total variation, upper spectrum",
            lambda a: "{:.1e}".format(
                max(
                    a["tsfresh_vs_feeler_max_rel"][k]
                    for k in ("mean", "variance", "total_variation", "upper_spectrum")
                )
            ),
        ),
        (
            "tsfresh vs feeler crossings: max rel. diff (windows with a sample on a level excluded)",
            lambda a: (
                f"{a['tsfresh_vs_feeler_max_rel']['crossings']:.1e} "
                f"({a['crossings_windows_excluded']} excl.)"
            ),
        ),
        (
            "*reported* skewness, max abs diff (pandas G1 vs biased g1)",
            lambda a: f"{a['skewness_max_abs_diff']:.2e}",
        ),
        (
            "*reported* skewness after converting g1 → G1, max rel. diff",
            lambda a: f"{a['skewness_max_rel_after_g1']:.1e}",
        ),
        (
            "*reported* kurtosis, max abs diff (pandas G2 vs biased g2)",
            lambda a: f"{a['kurtosis_max_abs_diff']:.2e}",
        ),
        (
            "*reported* kurtosis after converting g2 → G2, max rel. diff",
            lambda a: f"{a['kurtosis_max_rel_after_g2']:.1e}",
        ),
        (
            "windows compared (naive / tsfresh)",
            lambda a: f"{a['windows_compared']['naive']} / {a['windows_compared']['tsfresh']}",
        ),
    ]
    for label, fmt in agreement_rows:
        lines.append(f"| {label} | " + " | ".join(fmt(c["agreement"]) for c in cases) + " |")
    lines += [
        "",
        "tsfresh has no fifth moment: `moment5` is computed by feeler and the naive loop only. "
        'tsfresh\'s upper spectrum is `fft_coefficient` (`attr="abs"`) for each upper-half '
        "rfft bin ("
        + ", ".join(f"{c['tsfresh_fft_bins']} bins for W={c['case']['n_samples']}" for c in cases)
        + "), summed and divided by W outside the timed call; its crossings are "
        "`number_crossing_m` at the 20 fitted levels, summed. See the module docstring of "
        "`benchmarks/features.py` for the full mapping.",
        "",
        "## Machine",
        "",
    ]
    lines += _common.machine_lines(
        report["machine"],
        load_note=" (the run itself adds about 1; a busy machine inflates every figure)",
    )
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# CLI


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; 0 if the tsfresh target holds, 1 if not, 2 if tsfresh is missing."""
    parser = argparse.ArgumentParser(
        prog="benchmarks/features.py",
        description="µs per window for the paper-8 features: feeler vs a naive loop vs tsfresh.",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small batches and 2 repeats: a smoke run; writes files only if --out is given",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="directory for features.md and features.json (default: benchmarks/results, "
        "none with --quick)",
    )
    parser.add_argument("--repeats", type=int, default=None, help="timed runs per method (7)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the synthetic windows")
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)

    if args.repeats is not None and args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    try:
        import tsfresh  # noqa: F401
    except ImportError:
        print(
            'tsfresh is not installed; install the bench extra: pip install -e ".[test,bench]"',
            file=sys.stderr,
        )
        return 2

    repeats = args.repeats or (2 if args.quick else 7)
    out = _common.results_dir(args.out, args.quick)

    cases = _cases(args.quick)
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(args.seed).spawn(len(cases))]
    load_start = _common.load_average()
    t0 = time.perf_counter()
    results = [run_case(c, rng, repeats) for c, rng in zip(cases, rngs, strict=True)]
    report = {
        "command": _common.command(__file__, args_list),
        "date_utc": _common.utc_now(),
        "settings": {
            "repeats": repeats,
            "statistic": "best (minimum) of the repeats, per window",
            "seed": args.seed,
            "quick": args.quick,
            "target_tsfresh_ratio": TARGET_TSFRESH_RATIO,
            "wall_time_s": None,
        },
        "machine": _common.machine_info(extra_versions(), threadpools=True),
        "cases": results,
    }
    _common.publish(report, render_markdown, stem="features", out=out, load_start=load_start,
                    t0=t0)
    if not all(c["target_met"] for c in results):
        logger.warning(
            "target missed: feeler batched is not %.0fx faster than tsfresh for every length",
            TARGET_TSFRESH_RATIO,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
