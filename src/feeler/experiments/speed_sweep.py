"""Speed sweep: accuracy of the paper's classifier against drag speed, within and across speeds.

Giguère & Dudek (ICRA 2009) classify at about 0.7 m/s (Table I, by hand) and run their robot at
0.15 m/s (Table II). On the rod the speed changes the signal itself — the same profile dragged
slower puts its energy at lower frequencies and lower amplitude and meets its joints less
often per second — so a classifier trained at one speed need not work at another. For every
speed in ``speeds_mps`` a synthetic dataset of all surfaces is driven at that speed (the same
surfaces, runs seeded alike); on each split, whole runs of every class are held out, the paper's
MLP (paper-8 features) is trained on the other runs at speed *a* and tested on the held-out runs
at every speed *b*. The held-out runs are other stretches of floor than the training runs at
every speed, so the diagonal is the by-run accuracy at one speed and the off-diagonal cells
measure what a change of speed costs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import ParameterError
from feeler.evaluation import seeded
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.models import make_model
from feeler.signals import make_windows
from feeler.synth import GIGUERE2009_SURFACES, ROD_MODELS, rig_rod, synth_rod_dataset

__all__ = ["SpeedSweepConfig", "run_speed_sweep"]


@dataclass(frozen=True)
class SpeedSweepConfig:
    """Speeds × held-out runs.

    Parameters
    ----------
    speeds_mps : tuple of float
        Drag speeds, m/s (> 0).
    surfaces : tuple of str
        Surfaces (names of the rod model's presets).
    seconds_per_class, runs_per_class : float, int
        Synthetic data per speed and surface (``runs_per_class >= 2``: one run at least is held
        out).
    window_s : float
        Window length, s.
    n_splits : int
        Repeated splits of the runs.
    test_runs : int
        Runs per class held out on each split (fewer than ``runs_per_class``).
    rig : {"hand", "robot"}
        How the rod is carried (:func:`feeler.synth.rig_rod`); a robot holds its speed.
    rod_model : {"calibrated", "physical"}
        Synthetic surfaces (:data:`feeler.synth.ROD_MODELS`).
    difficulty : float
        Synthetic-data difficulty.
    seed : int
        Seeds the data (the same at every speed) and the splits and models.
    """

    speeds_mps: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5)
    surfaces: tuple[str, ...] = GIGUERE2009_SURFACES
    seconds_per_class: float = 40.0
    runs_per_class: int = 4
    window_s: float = 1.0
    n_splits: int = 3
    test_runs: int = 1
    rig: str = "robot"
    rod_model: str = "physical"
    difficulty: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        speeds = tuple(self.speeds_mps)
        if not speeds:
            raise ParameterError("speeds_mps must hold at least one speed, got none")
        object.__setattr__(self, "speeds_mps", tuple(
            check_real("speeds_mps", v, low=0, low_open=True) for v in speeds))
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        if len(self.surfaces) < 2:
            raise ParameterError(f"surfaces must name at least two surfaces, got {self.surfaces}")
        check_real("seconds_per_class", self.seconds_per_class, low=0, low_open=True)
        check_real("window_s", self.window_s, low=0, low_open=True)
        check_real("difficulty", self.difficulty, low=0)
        check_int("runs_per_class", self.runs_per_class, low=2)
        check_int("test_runs", self.test_runs, low=1, high=self.runs_per_class - 1)
        check_int("n_splits", self.n_splits, low=1)
        check_int("seed", self.seed, low=0)
        check_choice("rig", self.rig, ("hand", "robot"))
        check_choice("rod_model", self.rod_model, ROD_MODELS)
        run_s = self.seconds_per_class / self.runs_per_class
        if run_s < self.window_s:
            raise ParameterError(
                f"runs of {run_s:g} s (seconds_per_class / runs_per_class) are shorter than "
                f"window_s={self.window_s:g}")


def _run_index(groups: np.ndarray) -> np.ndarray:
    """Run number of each window from its run id ``"<surface>/runNN"``."""
    return np.array([int(g.rsplit("run", 1)[1]) for g in groups])


def run_speed_sweep(config: SpeedSweepConfig, *, command: str | None = None,
                    progress: Callable[[int], Any] | None = None) -> ExperimentRecord:
    """Train at each speed, test at every speed on held-out runs.

    Returns
    -------
    ExperimentRecord
        ``numbers``: ``speeds_mps``; ``accuracy`` and ``accuracy_std`` (``[train][test]``,
        fractions, mean and spread over the splits); ``same_speed`` (the diagonal);
        ``per_class_same_speed`` (``{speed: {surface: percent}}``); ``signal_rms``
        (``{speed: {surface: RMS full-scale fraction}}``, how the level falls with speed).
        ``progress(1)`` after each (split, training speed).
    """
    if not isinstance(config, SpeedSweepConfig):
        raise ParameterError(f"config must be a SpeedSweepConfig, got {type(config).__name__}")
    tick = progress or (lambda n=1: None)
    rod = rig_rod(config.rig, config.rod_model)
    data = []
    rms: dict[str, dict[str, float]] = {}
    for v in config.speeds_mps:
        recs = synth_rod_dataset(
            seconds_per_class=config.seconds_per_class, runs_per_class=config.runs_per_class,
            surfaces=config.surfaces, seed=config.seed, difficulty=config.difficulty,
            speed_mps=v, rod=rod, rod_model=config.rod_model,
        )
        rms[f"{v:g}"] = {
            s: float(np.sqrt(np.mean(np.concatenate(
                [r.samples[0] - r.samples[0].mean() for r in recs if r.label == s]) ** 2)))
            for s in config.surfaces
        }
        w = make_windows(recs, window_s=config.window_s)
        data.append((w, _run_index(w.groups)))
    classes = sorted(config.surfaces)
    n = len(config.speeds_mps)
    acc = np.zeros((config.n_splits, n, n))
    hits = np.zeros((n, len(classes)))
    counts = np.zeros((n, len(classes)))
    rng = np.random.default_rng(config.seed)
    for k in range(config.n_splits):
        held = {s: rng.permutation(config.runs_per_class)[: config.test_runs]
                for s in classes}
        state = int(rng.integers(2**31 - 1))
        masks = [np.array([r in held[c] for c, r in zip(w.y, runs, strict=True)])
                 for w, runs in data]
        for a, (wa, _) in enumerate(data):
            model = seeded(make_model("mlp", channels=wa.channels), state)
            model.fit(wa.X[~masks[a]], wa.y[~masks[a]])
            for b, (wb, _) in enumerate(data):
                pred = model.predict(wb.X[masks[b]])
                ok = pred == wb.y[masks[b]]
                acc[k, a, b] = float(ok.mean())
                if a == b:
                    for i, c in enumerate(classes):
                        m = wb.y[masks[b]] == c
                        hits[a, i] += ok[m].sum()
                        counts[a, i] += m.sum()
            tick(1)
    mean = acc.mean(axis=0)
    speeds = [f"{v:g}" for v in config.speeds_mps]
    numbers = {
        "speeds_mps": list(config.speeds_mps),
        "accuracy": mean.tolist(),
        "accuracy_std": acc.std(axis=0).tolist(),
        "same_speed": np.diag(mean).tolist(),
        "per_class_same_speed": {
            s: {c: float(100 * hits[i, j] / max(counts[i, j], 1)) for j, c in enumerate(classes)}
            for i, s in enumerate(speeds)
        },
        "signal_rms": rms,
    }
    return ExperimentRecord(
        "speed_sweep", config, numbers, provenance(config.seed, command=command),
        description=(
            "Accuracy (fraction of held-out windows classified correctly) of the paper's MLP "
            "trained at one drag speed (rows) and tested at another (columns), on runs held "
            "out of training; signal_rms: RMS of the rod signal per speed and surface "
            "(full-scale fractions)."
        ),
    )
