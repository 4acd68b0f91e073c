"""Contact distance from peak deflection (CrunchBot, TAROS 2011, §3.1 and Fig. 5).

:func:`distance_experiment` fits the paper's line and feeler's beam-mechanics model per whisker
on the paper's training protocol and scores both on held-out contacts; :func:`run` is the same
as a config → record experiment (``feeler whisker distance``). :func:`contact_sets` and
:func:`score_model` are its two halves (:mod:`feeler.experiments.distance_laws` trains on one
whisker law and tests on another).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.models import RadialDistanceRegressor, tip_or_shaft
from feeler.models.radial import peak_deflection
from feeler.synth import draw_whisker, synth_contact_set
from feeler.synth.whisker import TRAINING_DISTANCES_MM, WHISKER_LAWS

__all__ = [
    "PAPER_STD_ERROR_MM",
    "TEST_DISTANCES_MM",
    "DistanceConfig",
    "contact_sets",
    "distance_experiment",
    "run",
    "score_model",
]

#: The paper's standard errors of the radial distance, mm (per whisker and combined).
PAPER_STD_ERROR_MM = MappingProxyType(
    {"1": 5.68, "2": 2.78, "3": 1.82, "4": 4.37, "combined": 4.98})
#: Held-out contact distances: 80–140 mm, 5 mm apart (the 60 mm range tested).
TEST_DISTANCES_MM = tuple(float(d) for d in range(80, 141, 5))


def contact_sets(
    *,
    n_whiskers: int = 4,
    seed: int = 0,
    test_distances_mm: Sequence[float] = TEST_DISTANCES_MM,
    test_repeats: int = 3,
    whisker_law: str = "cantilever",
    sweep_rad: float = 0.05,
) -> dict[str, np.ndarray]:
    """The training and held-out contacts of the distance experiment, as peak deflections.

    The whiskers and every random draw depend on ``seed`` only, not on ``whisker_law``: two
    laws give the same whiskers, positions, sweeps and noise.

    Returns
    -------
    dict
        ``f_train, r_train, whisker_train`` (n_train,) and ``f_test, r_test, whisker_test``
        (n_test,): peak deflections (full scale), true distances (mm), whisker index.
    """
    check_int("n_whiskers", n_whiskers, low=1)
    check_choice("whisker_law", whisker_law, WHISKER_LAWS)
    g_w, g_train, g_test = np.random.default_rng(seed).spawn(3)
    whiskers = [draw_whisker(g) for g in g_w.spawn(n_whiskers)]
    kw = {"law": whisker_law, "sweep_rad": sweep_rad}
    Xtr, rtr, wtr = synth_contact_set(rng=g_train, whiskers=whiskers, repeats=5, **kw)
    Xte, rte, wte = synth_contact_set(
        rng=g_test, whiskers=whiskers, distances_mm=test_distances_mm, repeats=test_repeats,
        **kw,
    )
    return {"f_train": peak_deflection(Xtr), "r_train": rtr, "whisker_train": wtr,
            "f_test": peak_deflection(Xte), "r_test": rte, "whisker_test": wte}


def score_model(model: str, train: dict, test: dict, *, n_whiskers: int,
                tip_zone_mm: float = 20.0) -> dict[str, Any]:
    """Fit ``model`` per whisker (and once to all) on ``train``; score it on ``test``.

    ``train`` and ``test`` are :func:`contact_sets` results (``test`` may come from another
    whisker law). Returns ``std_error_mm``, ``train_std_error_mm``, ``tip_shaft_accuracy``
    (see :func:`distance_experiment`), ``mae_mm`` (mean ``|r̂ - r|`` of the per-whisker fits),
    ``combined_mae_mm`` (of the one fit to all whiskers), ``pred`` and ``curves`` on
    ``f_grid`` when ``train`` holds one.
    """
    ftr, rtr, wtr = train["f_train"], train["r_train"], train["whisker_train"]
    fte, rte, wte = test["f_test"], test["r_test"], test["whisker_test"]
    se, train_se, curves = {}, {}, []
    pred = np.empty_like(rte)
    for k in range(n_whiskers):
        m = RadialDistanceRegressor(model).fit(ftr[wtr == k, None], rtr[wtr == k])
        pred[wte == k] = m.predict(fte[wte == k, None])
        se[str(k + 1)] = float(np.sqrt(np.mean((pred[wte == k] - rte[wte == k]) ** 2)))
        train_se[str(k + 1)] = m.std_error_
        if "f_grid" in train:
            curves.append(m.predict(train["f_grid"][:, None]))
    one = RadialDistanceRegressor(model).fit(ftr[:, None], rtr)
    pred_one = one.predict(fte[:, None])
    se["combined"] = float(np.sqrt(np.mean((pred_one - rte) ** 2)))
    se["pooled"] = float(np.sqrt(np.mean((pred - rte) ** 2)))
    train_se["combined"] = one.std_error_
    true_tip = tip_or_shaft(rte, tip_zone_mm=tip_zone_mm)
    tip_acc = float(np.mean(tip_or_shaft(pred, tip_zone_mm=tip_zone_mm) == true_tip))
    return {
        "std_error_mm": se, "train_std_error_mm": train_se, "tip_shaft_accuracy": tip_acc,
        "mae_mm": float(np.mean(np.abs(pred - rte))),
        "combined_mae_mm": float(np.mean(np.abs(pred_one - rte))),
        "pred": pred, "curves": curves,
    }


def distance_experiment(
    *,
    n_whiskers: int = 4,
    seed: int = 0,
    test_distances_mm: Sequence[float] = TEST_DISTANCES_MM,
    test_repeats: int = 3,
    tip_zone_mm: float = 20.0,
    whisker_law: str = "cantilever",
    sweep_rad: float = 0.05,
) -> dict[str, Any]:
    """Fit the line and the mechanics model per whisker; score them on held-out contacts.

    Training follows CrunchBot §3.1: 5 contacts at each of 90, 100, …, 140 mm per whisker.
    Held-out contacts of the same whiskers are drawn anew at ``test_distances_mm``. The
    contacts follow ``whisker_law`` (:data:`~feeler.synth.whisker.WHISKER_LAWS`), each whisk
    sweeping about ``sweep_rad`` past first contact.

    Returns
    -------
    dict
        ``models[<line|mechanics>]["std_error_mm"]``: per whisker (``"1"`` … ``"N"``) the RMS
        error of ``r`` on its held-out contacts (its own fit), ``"combined"`` that of **one**
        fit to all whiskers' training contacts (as one table entry of the paper, whose combined
        error exceeds every per-whisker one), ``"pooled"`` the RMS over all whiskers of the
        per-whisker fits; ``"train_std_error_mm"`` the residual standard errors of the fits;
        ``"tip_shaft_accuracy"``. ``fig5``: peak deflections, distances and fitted curves.
    """
    data = contact_sets(n_whiskers=n_whiskers, seed=seed, test_distances_mm=test_distances_mm,
                        test_repeats=test_repeats, whisker_law=whisker_law,
                        sweep_rad=sweep_rad)
    ftr, fte = data["f_train"], data["f_test"]
    out: dict[str, Any] = {
        "n_whiskers": n_whiskers, "seed": seed,
        "training_distances_mm": list(TRAINING_DISTANCES_MM),
        "test_distances_mm": [float(d) for d in test_distances_mm],
        "n_train": int(data["r_train"].size), "n_test": int(data["r_test"].size),
        "whisker_law": whisker_law, "models": {},
    }
    f_grid = np.linspace(0.9 * min(ftr.min(), fte.min()), 1.05 * max(ftr.max(), fte.max()), 100)
    curves: dict[str, list] = {}
    for model in ("line", "mechanics"):
        s = score_model(model, {**data, "f_grid": f_grid}, data, n_whiskers=n_whiskers,
                        tip_zone_mm=tip_zone_mm)
        curves[model] = s["curves"]
        out["models"][model] = {k: s[k] for k in
                                ("std_error_mm", "train_std_error_mm", "tip_shaft_accuracy")}
    out["fig5"] = {
        "f1_train": ftr, "r_train": data["r_train"], "whisker_train": data["whisker_train"],
        "f_grid": f_grid, "curves": curves, "f1_test": fte, "r_test": data["r_test"],
        "whisker_test": data["whisker_test"],
    }
    return out


@dataclass(frozen=True)
class DistanceConfig:
    """``feeler whisker distance``: ``n_whiskers`` object whiskers, one ``model`` reported.

    ``whisker_law`` makes the contacts (``cantilever`` or ``elastica``), each whisk sweeping
    about ``sweep_rad`` past first contact (0 < sweep <= 0.3 rad).
    """

    n_whiskers: int = 4
    seed: int = 0
    model: str = "line"
    whisker_law: str = "cantilever"
    sweep_rad: float = 0.05

    def __post_init__(self) -> None:
        check_int("n_whiskers", self.n_whiskers, low=1)
        check_int("seed", self.seed, low=0)
        check_choice("model", self.model, ("line", "mechanics"))
        check_choice("whisker_law", self.whisker_law, WHISKER_LAWS)
        check_real("sweep_rad", self.sweep_rad, low=0, low_open=True, high=0.3)


def run(config: DistanceConfig, *, command: str | None = None,
        progress: Any = None) -> ExperimentRecord:
    """The distance experiment for one model, as a record.

    ``numbers``: ``model``, ``std_error_mm`` (per whisker and ``combined``, mm), ``combined``,
    ``train_std_error_mm``, ``tip_shaft_accuracy`` (a fraction), ``n_whiskers``, ``n_train``,
    ``n_test``, ``seed``, ``whisker_law``, ``sweep_rad``, ``paper_std_error_mm``.
    """
    res = distance_experiment(n_whiskers=config.n_whiskers, seed=config.seed,
                              whisker_law=config.whisker_law, sweep_rad=config.sweep_rad)
    m = res["models"][config.model]
    numbers = {
        "model": config.model,
        "std_error_mm": m["std_error_mm"],
        "combined": m["std_error_mm"]["combined"],
        "train_std_error_mm": m["train_std_error_mm"],
        "tip_shaft_accuracy": m["tip_shaft_accuracy"],
        "n_whiskers": res["n_whiskers"],
        "n_train": res["n_train"],
        "n_test": res["n_test"],
        "seed": config.seed,
        "whisker_law": config.whisker_law,
        "sweep_rad": config.sweep_rad,
        "paper_std_error_mm": dict(PAPER_STD_ERROR_MM),
    }
    return ExperimentRecord(
        "distance", config, numbers, provenance(config.seed, command=command),
        figures={"fig5": res["fig5"]},
        description=(
            "Radial contact distance from peak deflection: RMS error (mm) on held-out contacts "
            "per whisker and for one fit to all whiskers (combined); tip_shaft_accuracy is a "
            "fraction."
        ),
    )
