"""Table I, Fig. 4/5 and Fig. 6 of the rod paper: success rates, confusions, PCA sweeps.

Giguère & Dudek (ICRA 2009). :func:`table1` evaluates the paper's MLP on each window length
under the paper's protocol (random split of windows) and feeler's by-run protocol, with the
outdoor-only subset; :func:`pca_curves` is Fig. 6 (accuracy against principal dimensions kept);
:func:`phase_randomization` is the Fig. 3 argument; :func:`run_table1_seeds` repeats Table I
on synthetic rod data drawn with several seeds and asks whether the longer window wins for
every one. Each returns an :class:`~feeler.experiments.ExperimentRecord`. Accuracies are
fractions.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import DataError, ParameterError
from feeler.evaluation import evaluate, pca_sweep
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.features import kurtosis, skewness
from feeler.models import make_model
from feeler.signals import Dataset, Recording, make_windows
from feeler.synth import (
    GIGUERE2009_SURFACES,
    OUTDOOR,
    ROD_MODELS,
    phase_randomize,
    synth_rod_dataset,
)

__all__ = [
    "PAPER_TABLE1",
    "PCAConfig",
    "PhaseConfig",
    "Table1Config",
    "Table1SeedsConfig",
    "pca_curves",
    "phase_randomization",
    "run_table1_seeds",
    "table1",
]

#: Table I of the paper, all ten surfaces, paper protocol: accuracy (a fraction) per window, s.
PAPER_TABLE1 = {1.0: 0.900, 4.0: 0.946}

logger = logging.getLogger(__name__)


def _no_progress(desc: str, total: int):
    return lambda n=1: None


@dataclass(frozen=True)
class Table1Config:
    """Window lengths × protocols for one feature set (the paper: 1 s and 4 s, 25 splits)."""

    windows_s: tuple[float, ...] = (1.0, 4.0)
    n_splits: int = 25
    features: str = "paper8"
    protocols: tuple[str, ...] = ("paper", "runs")
    seed: int = 0

    def __post_init__(self) -> None:
        check_int("n_splits", self.n_splits, low=1)


def _evaluate_all(ds: Dataset, cfg: Table1Config, features: str, progress: Any,
                  protocols: Sequence[str]) -> dict[str, dict[str, Any]]:
    outdoor = [c for c in OUTDOOR if c in ds.classes]
    subsets = {"outdoor": outdoor} if outdoor and len(outdoor) < len(ds.classes) else {}
    out: dict[str, dict[str, Any]] = {}
    for w_s in cfg.windows_s:
        try:
            w = make_windows(ds, window_s=w_s)
        except DataError as exc:
            logger.warning("skipping %g s windows: %s", w_s, exc)
            continue
        for proto in protocols:
            model = make_model("mlp", features=features, channels=w.channels)
            tick = progress(f"{features} {w_s:g} s ({proto})", cfg.n_splits)
            res = evaluate(
                w,
                model,
                protocol=proto,
                n_splits=cfg.n_splits,
                seed=cfg.seed,
                subsets=subsets,
                progress=tick,
            )
            classes, pct = res.sorted_by_success()
            d = res.to_dict()
            d["sorted_classes"], d["sorted_confusion_percent"] = classes, np.round(pct, 3).tolist()
            out[f"{w_s:g}s/{proto}"] = d
    return out


def table1(config: Table1Config, dataset: Dataset, *, command: str | None = None,
           progress: Any = None) -> ExperimentRecord:
    """Success rate per window length and protocol: ``numbers["cells"]["<w>s/<protocol>"]``
    holds :meth:`~feeler.evaluation.EvaluationResult.to_dict` plus the classes sorted by
    success (``sorted_classes``, ``sorted_confusion_percent``); the outdoor-only rate is in
    ``subsets["outdoor"]`` when the data have outdoor and indoor surfaces."""
    cells = _evaluate_all(dataset, config, config.features, progress or _no_progress,
                          config.protocols)
    return ExperimentRecord(
        "table1", config, {"cells": cells, "data": dataset.summary()},
        provenance(config.seed, command=command),
        description="Table I: accuracy_mean is the fraction of held-out windows classified "
        "correctly, mean over the repeated splits; protocol paper splits windows at random, "
        "runs holds out whole runs.",
    )


@dataclass(frozen=True)
class Table1SeedsConfig:
    """Table I on synthetic rod data drawn with each of ``seeds``.

    Parameters
    ----------
    seeds : tuple of int
        Seeds (>= 0, distinct); seed *s* draws the data and seeds the splits and the models.
    seconds_per_class, runs_per_class : float, int
        Synthetic data per surface, s, and its runs (:func:`feeler.synth.synth_rod_dataset`).
    windows_s : tuple of float
        Window lengths, s, increasing (the paper: 1 s and 4 s); the gain compares the longest
        with the shortest.
    n_splits : int
        Repeated splits per window and protocol (the paper: 25).
    protocols : tuple of str
        ``"paper"`` (random split of windows) and/or ``"runs"`` (whole runs held out).
    surfaces : tuple of str
        Surfaces (default the paper's ten).
    rod_model : {"calibrated", "physical"}
        Synthetic surfaces (:data:`feeler.synth.ROD_MODELS`); the hand-held rod.
    difficulty : float
        Synthetic-data difficulty.
    """

    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    seconds_per_class: float = 160.0
    runs_per_class: int = 4
    windows_s: tuple[float, ...] = (1.0, 4.0)
    n_splits: int = 5
    protocols: tuple[str, ...] = ("paper", "runs")
    surfaces: tuple[str, ...] = GIGUERE2009_SURFACES
    rod_model: str = "physical"
    difficulty: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        if len(self.surfaces) < 2:
            raise ParameterError(f"surfaces must name at least two surfaces, got {self.surfaces}")
        seeds = tuple(check_int("seeds", s, low=0) for s in self.seeds)
        if not seeds:
            raise ParameterError("seeds must hold at least one seed, got none")
        if len(set(seeds)) != len(seeds):
            raise ParameterError(f"seeds must be distinct, got {list(seeds)}")
        object.__setattr__(self, "seeds", seeds)
        windows = tuple(check_real("windows_s", w, low=0, low_open=True) for w in self.windows_s)
        if len(windows) < 2 or any(b <= a for a, b in pairwise(windows)):
            raise ParameterError(
                f"windows_s must hold at least two increasing lengths, got {list(windows)}")
        object.__setattr__(self, "windows_s", windows)
        protocols = tuple(check_choice("protocol", p, ("paper", "runs")) for p in self.protocols)
        if not protocols or len(set(protocols)) != len(protocols):
            raise ParameterError(f"protocols must be distinct and not empty, got {protocols}")
        object.__setattr__(self, "protocols", protocols)
        check_real("seconds_per_class", self.seconds_per_class, low=0, low_open=True)
        check_int("runs_per_class", self.runs_per_class, low=2)
        check_int("n_splits", self.n_splits, low=1)
        check_real("difficulty", self.difficulty, low=0)
        check_choice("rod_model", self.rod_model, ROD_MODELS)
        run_s = self.seconds_per_class / self.runs_per_class
        if run_s < windows[-1]:
            raise ParameterError(
                f"runs of {run_s:g} s (seconds_per_class / runs_per_class) are shorter than "
                f"the longest window, {windows[-1]:g} s")


_SEED_CELL_KEYS = ("accuracy_mean", "accuracy_std", "per_class_percent", "n_windows", "n_runs")


def run_table1_seeds(config: Table1SeedsConfig, *, command: str | None = None,
                     progress: Any = None) -> ExperimentRecord:
    """Table I (the paper's MLP on the paper-8 features) for each seed of the data.

    Returns
    -------
    ExperimentRecord
        ``numbers``: ``windows_s``, ``protocols``; ``per_seed`` — one entry per seed:
        ``seed`` and ``cells`` (``{"<w>s/<protocol>": {accuracy_mean, accuracy_std,
        outdoor_accuracy_mean, per_class_percent, n_windows, n_runs}}``); ``summary`` — per
        protocol: ``accuracy_mean`` / ``accuracy_min`` / ``accuracy_max`` over the seeds per
        window (``{"<w>s": fraction}``), ``gain`` (longest − shortest window, per seed, in
        seed order), ``gain_mean``, ``gain_min`` and ``longer_wins_every_seed``;
        ``paper_accuracy`` (Table I of the paper, ``{"<w>s": fraction}``). ``progress(1)``
        after each split. The provenance has no single seed (``seed`` is None): the seeds
        are the config's.
    """
    if not isinstance(config, Table1SeedsConfig):
        raise ParameterError(
            f"config must be a Table1SeedsConfig, got {type(config).__name__}")
    tick = progress or (lambda n=1: None)
    per_seed = []
    for seed in config.seeds:
        recs = synth_rod_dataset(
            seconds_per_class=config.seconds_per_class, runs_per_class=config.runs_per_class,
            surfaces=config.surfaces, seed=seed, difficulty=config.difficulty,
            rod_model=config.rod_model)
        ds = Dataset(tuple(recs), f"<synthetic rod, seed {seed}>")
        t1 = Table1Config(windows_s=config.windows_s, n_splits=config.n_splits,
                          protocols=config.protocols, seed=seed)
        cells = table1(t1, ds, command="", progress=lambda desc, total: tick).numbers["cells"]
        missing = [f"{w:g}s/{p}" for w in config.windows_s for p in config.protocols
                   if f"{w:g}s/{p}" not in cells]
        if missing:
            raise DataError(f"seed {seed}: no windows for {', '.join(missing)}")
        per_seed.append({"seed": seed, "cells": {
            key: {**{k: d[k] for k in _SEED_CELL_KEYS},
                  "outdoor_accuracy_mean": d["subsets"].get("outdoor", {}).get("accuracy_mean")}
            for key, d in cells.items()}})
        logger.info("seed %d: %s", seed, {k: round(v["accuracy_mean"], 4)
                                          for k, v in cells.items()})
    short, long_ = config.windows_s[0], config.windows_s[-1]
    summary = {}
    for proto in config.protocols:
        acc = {f"{w:g}s": [s["cells"][f"{w:g}s/{proto}"]["accuracy_mean"] for s in per_seed]
               for w in config.windows_s}
        gain = [b - a for a, b in zip(acc[f"{short:g}s"], acc[f"{long_:g}s"], strict=True)]
        summary[proto] = {
            "accuracy_mean": {k: float(np.mean(v)) for k, v in acc.items()},
            "accuracy_min": {k: float(np.min(v)) for k, v in acc.items()},
            "accuracy_max": {k: float(np.max(v)) for k, v in acc.items()},
            "gain": gain,
            "gain_mean": float(np.mean(gain)),
            "gain_min": float(np.min(gain)),
            "longer_wins_every_seed": bool(min(gain) > 0),
        }
    numbers = {
        "windows_s": list(config.windows_s),
        "protocols": list(config.protocols),
        "per_seed": per_seed,
        "summary": summary,
        "paper_accuracy": {f"{w:g}s": a for w, a in PAPER_TABLE1.items()},
    }
    return ExperimentRecord(
        "table1_seeds", config, numbers, provenance(None, command=command),
        description=(
            "Table I per seed of the synthetic rod data: accuracy_mean is the fraction of "
            "held-out windows the paper's MLP (paper-8 features) classifies correctly, mean "
            "over the repeated splits; protocol paper splits windows at random, runs holds out "
            "whole runs; gain is the longest window's accuracy minus the shortest's, per seed."
        ),
    )


@dataclass(frozen=True)
class PCAConfig:
    """Fig. 6: dimensions 1 … ``max_dims`` (at most the features), both protocols."""

    window_s: float = 1.0
    n_splits: int = 8
    max_dims: int = 12
    seed: int = 0

    def __post_init__(self) -> None:
        check_int("n_splits", self.n_splits, low=1)
        check_int("max_dims", self.max_dims, low=1)


def pca_curves(config: PCAConfig, dataset: Dataset, *, command: str | None = None,
               progress: Any = None) -> ExperimentRecord:
    """Train and test accuracy against principal dimensions kept, per protocol."""
    progress = progress or _no_progress
    w = make_windows(dataset, window_s=config.window_s)
    dims = list(range(1, min(8 * len(dataset.channels), config.max_dims) + 1))
    curves = {}
    for proto in ("paper", "runs"):
        tick = progress(f"PCA sweep ({proto})", config.n_splits * len(dims))
        sweep = pca_sweep(w, lambda d: make_model("mlp", channels=w.channels, pca=d),
                          n_components=dims, protocol=proto, n_splits=config.n_splits,
                          seed=config.seed, progress=tick)
        curves[proto] = sweep.to_dict()
    return ExperimentRecord(
        "pca", config, {"curves": curves}, provenance(config.seed, command=command),
        description="Fig. 6: train and test accuracy (fractions) against the number of "
        "principal dimensions kept.",
    )


@dataclass(frozen=True)
class PhaseConfig:
    """Fig. 3: one 1 s signal of ``surface`` (default paving) against its phase-randomised copy."""

    surface: str | None = None
    seed: int = 0


def _fig3(ds: Dataset, rng: np.random.Generator, surface: str | None = None):
    name = surface or ("paving" if "paving" in ds.classes else ds.classes[0])
    rec: Recording = next(r for r in ds if name in r.labels)
    n = int(min(1.0, rec.duration_s) * rec.rate_hz)
    x = rec.samples[0, :n]
    xr = phase_randomize(x, rng=rng)
    stats = {
        "skewness": (float(skewness(x)), float(skewness(xr))),
        "kurtosis": (float(kurtosis(x)), float(kurtosis(xr))),
    }
    amp_diff = float(np.max(np.abs(np.abs(np.fft.rfft(x)) - np.abs(np.fft.rfft(xr)))))
    return (
        x,
        xr,
        rec.rate_hz,
        {"surface": name, "stats": stats, "max_amplitude_difference": amp_diff},
    )


def phase_randomization(config: PhaseConfig, dataset: Dataset, *,
                        command: str | None = None) -> ExperimentRecord:
    """Same amplitude spectrum, different histogram: the moments tell the two apart."""
    x, xr, rate, numbers = _fig3(dataset, np.random.default_rng(config.seed), config.surface)
    return ExperimentRecord(
        "phase", config, numbers, provenance(config.seed, command=command),
        figures={"x": x, "x_randomized": xr, "rate_hz": rate},
        description="Fig. 3: skewness and kurtosis of a recorded window and of a copy with "
        "randomised phases (same amplitude spectrum).",
    )
