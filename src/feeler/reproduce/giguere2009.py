"""Reproduce the classification experiments of Giguère & Dudek (ICRA 2009).

Table I (success rates with 1 s and 4 s windows, all surfaces and outdoor only), the confusion
matrices of Fig. 4 and 5, the PCA curve of Fig. 6, a signal panel like Fig. 2 and the phase
randomisation argument of Fig. 3 — on the built-in synthetic rod data or on your recordings.

Every number is produced under two protocols, and the report says which is which:

* ``paper`` — random 70/30 split of windows, 25 repeats, as the paper did. Windows of one run
  land on both sides, which flatters every classifier.
* ``runs`` — 70/30 split of whole runs per class, 25 repeats; feeler's honest default.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from feeler import __version__, viz
from feeler._validation import check_choice
from feeler.errors import ParameterError
from feeler.experiments.clustering import ClusteringTableConfig, run_table
from feeler.experiments.contour import ContourExperimentConfig
from feeler.experiments.speed_sweep import SpeedSweepConfig, run_speed_sweep
from feeler.experiments.table1 import (
    PCAConfig,
    PhaseConfig,
    Table1Config,
    pca_curves,
    phase_randomization,
    table1,
)
from feeler.experiments.transition import TABLE2_METHODS, Table2Config, run_table2
from feeler.reproduce.contour import add_contour_section, run_contour_experiment
from feeler.reproduce.progress import Progress, no_progress
from feeler.reproduce.report import Report
from feeler.reproduce.shortfalls import add_shortfalls_section
from feeler.reproduce.targets_rod import PCA, PER_CLASS, TABLE1, TABLE2, giguere2009_targets
from feeler.signals import Dataset, load_dataset
from feeler.synth import ROD_MODELS, synth_rod_dataset

__all__ = ["PAPER", "Giguere2009Config", "run"]

logger = logging.getLogger(__name__)

#: The paper's figures (Table I, Fig. 4 and 5), in percent.
def _read_only(d: Any) -> Any:
    if isinstance(d, dict):
        return MappingProxyType({k: _read_only(v) for k, v in d.items()})
    return d


PAPER = _read_only({
    "table1": {
        "1.0": {"all": "90.0", "outdoor": "98.85"},
        "4.0": {"all": "94.6", "outdoor": "99.96"},
    },
    "per_class_1s": {
        "grass": 100.0,
        "paving": 99.9,
        "large_gravel": 99.3,
        "dirt_small_gravel": 94.5,
        "computer_room": 93.6,
        "carpet": 92.1,
        "wood": 84.6,
        "untiled_linoleum": 80.1,
        "terrazzo": 79.2,
        "tiled_linoleum": 70.0,
    },
    "per_class_4s_note": "every class improves at 4 s: tiled linoleum 78.5, all others >= 86.5",
    "pca_note": "no significant gain beyond 6 principal dimensions",
})



@dataclass(frozen=True)
class Giguere2009Config:
    """Settings of the reproduction.

    Attributes
    ----------
    windows_s : tuple of float
        Window lengths of Table I (the paper: 1 s and 4 s).
    n_splits : int
        Repeats per protocol (the paper: 25).
    pca_splits : int
        Repeats per dimension in the PCA sweep.
    seconds_per_class, runs_per_class, difficulty : synthetic data size and difficulty.
    rod_model : {"calibrated", "physical"}
        The synthetic rod surfaces of Table I's data and of Table II
        (:data:`feeler.synth.ROD_MODELS`); Table II runs on the robot rig under ``physical``.
    speed_seconds_per_class, speed_splits : size of the speed sweep (always ``physical``).
    beyond_features : str
        The richer feature set compared with the paper's eight.
    seed : int
    """

    windows_s: tuple[float, ...] = (1.0, 4.0)
    n_splits: int = 25
    pca_splits: int = 8
    seconds_per_class: float = 120.0
    runs_per_class: int = 4
    difficulty: float = 1.0
    beyond_features: str = "rich"
    seed: int = 0
    contour_loops: int = 300
    contour_seconds_per_class: float = 300.0
    contour_runs_per_class: int = 6
    contour_surfaces: tuple[str, ...] | None = None
    table2_trials: int = 10
    clustering_quick: bool = False
    rod_model: str = "physical"
    speed_seconds_per_class: float = 40.0
    speed_splits: int = 3

    def __post_init__(self) -> None:
        check_choice("rod_model", self.rod_model, ROD_MODELS)
        if not self.windows_s or min(self.windows_s) <= 0:
            raise ParameterError(f"windows_s must be positive lengths, got {self.windows_s}")
        for name in ("n_splits", "pca_splits", "runs_per_class", "contour_loops", "table2_trials",
                     "speed_splits"):
            if int(getattr(self, name)) < 1:
                raise ParameterError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.seconds_per_class <= 0:
            raise ParameterError(f"seconds_per_class must be > 0, got {self.seconds_per_class}")

    @classmethod
    def quick(cls, **changes: Any) -> Giguere2009Config:
        """A small configuration for a smoke run in well under a minute."""
        return replace(
            cls(
                n_splits=4,
                pca_splits=2,
                seconds_per_class=48.0,
                runs_per_class=3,
                contour_loops=2,
                contour_seconds_per_class=40.0,
                contour_runs_per_class=4,
                contour_surfaces=("grass", "paving"),
                table2_trials=2,
                clustering_quick=True,
                speed_seconds_per_class=8.0,
                speed_splits=1,
            ),
            **changes,
        )


def _load(
    data: str | Path | None,
    data_format: str,
    channels: Sequence[str] | None,
    cfg: Giguere2009Config,
) -> tuple[Dataset, str]:
    if data is None:
        recs = synth_rod_dataset(
            seconds_per_class=cfg.seconds_per_class,
            runs_per_class=cfg.runs_per_class,
            seed=cfg.seed,
            difficulty=cfg.difficulty,
            rod_model=cfg.rod_model,
        )
        desc = (
            f"built-in synthetic rod data (feeler.synth, {cfg.rod_model} rod model, seed "
            f"{cfg.seed}, difficulty {cfg.difficulty:g}): {cfg.runs_per_class} runs × "
            f"{cfg.seconds_per_class / cfg.runs_per_class:g} s per surface, 4 kHz, 8 bit"
        )
        return Dataset(tuple(recs), "<synthetic giguere2009>"), desc
    ds = load_dataset(data, format=data_format, channels=channels)
    return ds, f"recordings from `{data}`"


def _fig2_traces(ds: Dataset, length_s: float = 0.5) -> dict[str, np.ndarray]:
    wanted = ["grass", "paving", "tiled_linoleum", "carpet"]
    names = [c for c in wanted if c in ds.classes] or ds.classes[:4]
    traces = {}
    for name in names:
        rec = next(r for r in ds if name in r.labels)
        seg = next(s for s in rec.segments if s.label == name)
        n = int(length_s * rec.rate_hz)
        i0 = int(seg.start_s * rec.rate_hz) + n
        traces[name] = rec.samples[0, i0 : i0 + n]
    return traces


def run(
    out_dir: str | Path,
    *,
    data: str | Path | None = None,
    data_format: str = "auto",
    channels: Sequence[str] | None = None,
    config: Giguere2009Config | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Run the experiments and write ``report.md``, ``report.html``, figures and ``results.json``.

    Parameters
    ----------
    out_dir : path
        Report folder (created).
    data : path, optional
        A dataset folder (or BorealTC); default: the built-in synthetic rod data.
    config : Giguere2009Config, optional
    progress : callable, optional
        ``progress(description, total)`` returns a function called with 1 per finished unit.

    Returns
    -------
    dict
        What ``results.json`` holds.
    """
    cfg = config or Giguere2009Config()
    progress = progress or no_progress
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ds, data_desc = _load(data, data_format, channels, cfg)
    logger.info("data: %s", ds.summary())
    results: dict[str, Any] = {
        "paper": PAPER,
        "config": asdict(cfg),
        "data": ds.summary(),
        "data_description": data_desc,
        "feeler_version": __version__,
    }
    for key, features in (("table1", "paper8"), ("beyond", cfg.beyond_features)):
        t1 = Table1Config(windows_s=tuple(cfg.windows_s), n_splits=cfg.n_splits,
                          features=features, seed=cfg.seed)
        results[key] = table1(t1, ds, progress=progress).numbers["cells"]
    pca_cfg = PCAConfig(window_s=cfg.windows_s[0], n_splits=cfg.pca_splits, seed=cfg.seed)
    results["pca"] = pca_curves(pca_cfg, ds, progress=progress).numbers["curves"]

    if data is None or {"grass", "paving"} <= set(ds.classes):
        ccfg = ContourExperimentConfig(
            loops=cfg.contour_loops,
            seed=cfg.seed,
            seconds_per_class=cfg.contour_seconds_per_class,
            runs_per_class=cfg.contour_runs_per_class,
            surfaces=cfg.contour_surfaces,
            figure_loops=min(10, cfg.contour_loops),
        )
        results["contour"] = run_contour_experiment(
            out, config=ccfg, progress=progress, recordings=None if data is None else ds.recordings
        )
    else:
        logger.info("no grass and paving classes in %s: contour following skipped", data)

    tick = progress("clustering: methods × data sets", 1)
    results["clustering"] = run_table(
        ClusteringTableConfig(seed=cfg.seed, quick=cfg.clustering_quick,
                              data_window_s=cfg.windows_s[0]),
        dataset=None if data is None else ds,
    ).numbers["rows"]
    tick(1)
    if data is None:
        n_rows = 3 * len(TABLE2_METHODS)
        tick = progress("Table II (learn, then detect the transition)", n_rows * cfg.table2_trials)
        results["table2"] = run_table2(
            Table2Config(n_trials=cfg.table2_trials, seed=cfg.seed, methods=TABLE2_METHODS,
                         rod_model=cfg.rod_model,
                         rig="robot" if cfg.rod_model == "physical" else "hand"),
            progress=tick,
        ).numbers["rows"]
        scfg = SpeedSweepConfig(seconds_per_class=cfg.speed_seconds_per_class,
                                n_splits=cfg.speed_splits, seed=cfg.seed)
        tick = progress("speed sweep (train at one speed, test at another)",
                        scfg.n_splits * len(scfg.speeds_mps))
        results["speed_sweep"] = dict(run_speed_sweep(scfg, progress=tick).numbers)

    phase = phase_randomization(PhaseConfig(seed=cfg.seed), ds)
    x, xr, rate = (phase.figures[k] for k in ("x", "x_randomized", "rate_hz"))
    results["phase_randomization"] = dict(phase.numbers)
    results["seconds"] = round(time.perf_counter() - t0, 1)
    _figures(out, results, ds, x, xr, rate)
    _report(out, results, cfg).write(results)
    return results


def _figures(
    out: Path, results: dict, ds: Dataset, x: np.ndarray, xr: np.ndarray, rate: float
) -> None:
    panels = []
    for key, d in results["table1"].items():
        w_s, proto = key.split("/")
        title = f"{w_s} windows, {'random split of windows (paper)' if proto == 'paper' else 'split by run'}"
        panels.append((title, d["sorted_classes"], np.asarray(d["sorted_confusion_percent"])))
    first = results["table1"].get(next(iter(results["table1"]), ""), {})
    viz.save_figure(viz.confusion_figure(panels, class_order=first.get("sorted_classes")),
                    out / "confusion.png")
    sweeps = {
        ("paper protocol" if k == "paper" else "by run"): v for k, v in results["pca"].items()
    }
    viz.save_figure(viz.pca_sweep_figure(sweeps), out / "pca.png")
    viz.save_figure(viz.signal_panel_figure(_fig2_traces(ds), ds.rate_hz), out / "signals.png")
    stats = results["phase_randomization"]["stats"]
    viz.save_figure(viz.phase_randomization_figure(x, xr, rate, stats=stats), out / "phase.png")


def _pct(d: dict | None, key: str = "accuracy_mean") -> str:
    if d is None:
        return "—"
    if key == "accuracy_mean":
        return f"{100 * d['accuracy_mean']:.1f} ± {100 * d['accuracy_std']:.1f}"
    sub = d["subsets"].get(key)
    return (
        "—"
        if sub is None
        else f"{100 * sub['accuracy_mean']:.1f} ± {100 * sub['accuracy_std']:.1f}"
    )


def _report(out: Path, res: dict, cfg: Giguere2009Config) -> Report:
    rep = Report("Giguère & Dudek (ICRA 2009) — surface identification with a rod sensor", out)
    rep.paragraph(
        f"Data: {res['data_description']}. {res['data']['n_runs']} runs, "
        f"{res['data']['total_s']:.0f} s, {len(res['data']['classes'])} classes, "
        f"{res['data']['rate_hz']:g} Hz. Classifier: the paper's — 8 features per window → "
        "standardise → MLP with two hidden layers of 20 (scikit-learn, L-BFGS). "
        f"{cfg.n_splits} repeated 70/30 splits per cell. feeler {res['feeler_version']}, "
        f"{res['seconds']:.0f} s."
    )
    rep.paragraph(
        "**Protocols.** *paper*: random split of windows, as the paper did (windows of one run "
        "on both sides — optimistic). *by run*: whole runs held out, class by class — what to "
        "expect on a new drive. Both are shown everywhere."
    )
    rep.heading(TABLE1)
    rows = []
    for w_s in cfg.windows_s:
        key = f"{w_s:g}"
        paper = PAPER["table1"].get(f"{w_s:.1f}", {})
        t = res["table1"]
        rows.append(
            [
                f"{w_s:g} s",
                "all surfaces",
                paper.get("all", "—"),
                _pct(t.get(f"{key}s/paper")),
                _pct(t.get(f"{key}s/runs")),
            ]
        )
        rows.append(
            [
                f"{w_s:g} s",
                "outdoor only (trained on all)",
                paper.get("outdoor", "—"),
                _pct(t.get(f"{key}s/paper"), "outdoor"),
                _pct(t.get(f"{key}s/runs"), "outdoor"),
            ]
        )
    rep.table(["window", "test set", "paper", "feeler, paper protocol", "feeler, by run"], rows)
    rep.paragraph(
        "**Read this table with care.** The synthetic surfaces are described by physical "
        "parameters only (`feeler.synth.physical`: roughness, grain, joints, stones, "
        "compliance, hardness), with no pull towards the paper's confusions; their magnitudes "
        "are plausible, not measured. The by-run column and the real-data section (BorealTC, "
        "in the README) are the tests."
    )
    rep.heading("Beyond the paper: richer features")
    rows = []
    for w_s in cfg.windows_s:
        key = f"{w_s:g}s"
        rows.append(
            [
                f"{w_s:g} s",
                _pct(res["table1"].get(f"{key}/paper")),
                _pct(res["beyond"].get(f"{key}/paper")),
                _pct(res["table1"].get(f"{key}/runs")),
                _pct(res["beyond"].get(f"{key}/runs")),
            ]
        )
    rep.table(
        [
            "window",
            "paper8, paper protocol",
            f"{cfg.beyond_features}, paper protocol",
            "paper8, by run",
            f"{cfg.beyond_features}, by run",
        ],
        rows,
    )
    rep.paragraph(
        f"`{cfg.beyond_features}`: the paper's eight plus band log-powers, quantiles, "
        "roughness and spectral shape per channel (see `feeler.features`)."
    )
    rep.heading(PER_CLASS)
    first = res["table1"].get(f"{cfg.windows_s[0]:g}s/paper")
    if first is not None:
        rows = [
            [c, PAPER["per_class_1s"].get(c, "—"), first["per_class_percent"][c]]
            for c in first["sorted_classes"]
        ]
        runs = res["table1"].get(f"{cfg.windows_s[0]:g}s/runs")
        if runs is not None:
            rows = [[*r, runs["per_class_percent"][r[0]]] for r in rows]
        rep.table(
            [
                "surface",
                "paper (1 s)",
                f"feeler {cfg.windows_s[0]:g} s, paper protocol",
                f"feeler {cfg.windows_s[0]:g} s, by run",
            ][: len(rows[0])],
            rows,
        )
    rep.figure(
        "confusion.png",
        "Confusion matrices in whole percent (rows: true surface; columns: prediction); every "
        "panel in the class order of the first, sorted by its success.",
    )
    rep.heading(PCA)
    rep.figure(
        "pca.png",
        "Training and testing classification rate against the number of "
        f"principal dimensions kept ({cfg.windows_s[0]:g} s windows). Paper: "
        + PAPER["pca_note"]
        + ".",
    )
    if "contour" in res:
        add_contour_section(rep, res["contour"])
        rep.paragraph(
            f"This report drives {res['contour']['config']['loops']} loops to keep `make run` "
            "short; the paper's claim (> 1000 loops) is checked with "
            "`feeler sim contour --loops 1000 --json contour.json` (about 4 minutes)."
        )
    if "clustering" in res:
        rep.heading("Unsupervised terrain learning — windowless method and competitors")
        rep.paragraph(
            "Accuracy under the best label permutation / adjusted Rand index on time-ordered "
            "sequences: two fast-switching synthetic sequences (stays of about 20 samples) — "
            "`synthetic-switching`, two Gaussian states with a noisy nuisance feature, and "
            "`synthetic-textured`, where one terrain's samples come in two kinds (with and "
            "without an impact, the second level with the other terrain) — the rod simulator "
            "alternating the paper's surface pairs (0.5 s windows, paper-8 → PCA 2) and, for a "
            "dataset given with `--data`, its runs interleaved class by class. "
            "`windowless-linear` and `windowless-knn` train a logistic and a nearest-prototype "
            "classifier by the same objective; `windowless-hmm` starts a Gaussian HMM at the "
            "windowless states and refines it by Baum–Welch. `feeler cluster --data … --method …` "
            "runs one cell."
        )
        methods = sorted({r["method"] for r in res["clustering"]})
        by = {(r["data"], r["method"]): r for r in res["clustering"]}
        def cell(r):
            return ("failed" if r["accuracy"] is None
                    else f"{r['accuracy']:.3f} / {r['ari']:.2f}")

        rows = [[d, *(cell(by[d, m]) for m in methods)]
                for d in dict.fromkeys(r["data"] for r in res["clustering"])]
        rep.table(["data", *methods], rows)
        failed = [r for r in res["clustering"] if r["accuracy"] is None]
        if failed:
            rep.paragraph("Failed cells: " + "; ".join(
                f"{r['method']} on {r['data']}: {r['error']}" for r in failed) + ".")
        rep.paragraph(
            "The windowless objective beats the methods that pool samples (EM-GMM, k-means) on "
            "fast-switching data. On `synthetic-switching` — exactly a Gaussian HMM — the HMM, "
            "which also decodes each sample with its neighbours, is best. On "
            "`synthetic-textured` the likelihood (EM, HMM) prefers the split into kinds of "
            "sample, and only the windowless objective, which asks for the states the sequence "
            "stays in, finds the terrains. The HMM started at the windowless states has both "
            "strengths."
        )
    if "table2" in res:
        rep.heading(TABLE2)
        rep.paragraph(
            "The robot drives straight at 0.15 m/s over two surfaces for the training time "
            "(crossing half-way), keeps 2 principal components of the paper-8 features, fits two "
            "Gaussians without labels by the windowless objective, then refits them by maximum "
            "likelihood to the split it found (`windowless-linear`: a logistic separator by the "
            "same objective; `gmm`: EM), turns 180° and drives back along its own line, over "
            "the training ground in reverse, and stops when it detects the transition "
            "(success: just past it, after at least ten consistent classifications). "
            f"{cfg.table2_trials} trials per row (the paper: 20); "
            "`feeler sim transition --pair A,B --train-s S --trials 20` runs one row."
        )
        rows = [
            [
                " / ".join(r["pair"]),
                f"{r['train_s']:g} s",
                r["method"],
                f"{r['successes']}/{r['n_trials']} = {100 * r['success_rate']:.0f} %",
                r["early_false"],
                r["missed"],
                f"{100 * r['paper_success_rate']:.0f} %" if r["method"] == "windowless" else "—",
            ]
            for r in res["table2"]
        ]
        rep.table(
            ["surfaces", "training", "model", "success", "early false", "missed", "paper"], rows
        )
        rep.paragraph(
            "The trials run on the robot rig (`feeler.synth.ROBOT_ROD`: a smaller rod at "
            "constant speed, the sound-card gain set for 0.15 m/s). Failures are mostly early "
            "false detections, as in the paper: one window of the starting surface that looks "
            "like the other one is enough to stop."
        )
    if "speed_sweep" in res:
        _speed_section(rep, res["speed_sweep"])
    add_shortfalls_section(rep, giguere2009_targets(res, PAPER, windows_s=tuple(cfg.windows_s)))
    rep.heading("Fig. 2 — signals")
    rep.figure("signals.png", "Rod-tip acceleration over several surfaces (0.5 s each).")
    rep.heading("Fig. 3 — phase randomisation")
    pr = res["phase_randomization"]
    s = pr["stats"]
    rep.paragraph(
        f"A 1 s {pr['surface']} signal and a copy with randomised phases have the same amplitude "
        f"spectrum (largest difference {pr['max_amplitude_difference']:.1e}) but different "
        f"histograms: kurtosis {s['kurtosis'][0]:.2f} vs {s['kurtosis'][1]:.2f}, skewness "
        f"{s['skewness'][0]:.2f} vs {s['skewness'][1]:.2f}. Spectral features alone cannot tell "
        "them apart; the time-domain moments can."
    )
    rep.figure(
        "phase.png",
        "Recorded and phase-randomised signal: time series, amplitude spectra, histograms.",
    )
    return rep


def _speed_section(rep: Report, sw: dict) -> None:
    """Beyond the paper: the speed sweep (:mod:`feeler.experiments.speed_sweep`)."""
    rep.heading("Beyond the paper: drag speed")
    rep.paragraph(
        "The robot rod of the physical model (constant speed, fixed sound-card gain) over the "
        "ten surfaces at each speed; the paper's MLP is trained on some runs at one speed "
        "(rows) and tested on held-out runs at every speed (columns). Slower, the same floor "
        "gives a weaker signal at lower frequencies and fewer joints per second, so a model "
        "trained at one speed loses accuracy at another. `feeler.experiments.speed_sweep`."
    )
    speeds = [f"{v:g}" for v in sw["speeds_mps"]]
    rows = [[f"{v} m/s", *(f"{100 * a:.1f}" for a in row)]
            for v, row in zip(speeds, sw["accuracy"], strict=True)]
    rep.table(["trained at (rows), tested at", *(f"{v} m/s" for v in speeds)], rows)
