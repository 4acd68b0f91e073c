"""Table II: learn two surfaces without labels, then detect the transition on the way back.

Giguère & Dudek (ICRA 2009, §V; the method from RSS 2008 / AuRo 26, 2009). A robot drives
straight at 0.15 m/s for the training time ``S`` over two surfaces, A then B; the rod signal
is windowed, the paper-8 features are standardised and reduced to 2 PCA components, and a
two-Gaussian mixture is trained *without labels* by the windowless method on the time-ordered
features. The robot then turns 180° and drives back: it starts on B, classifies each new window
and stops when it detects the transition back to A.

Reading of the paper used here (it only says "drives straight over two surfaces for a set
time"): the crossing is in the **middle** of the training drive, so the robot spends ``S/2``
on A and ``S/2`` on B; after the turn it drives back over B, then onto A (``extra_s`` more
seconds so a late trigger can be seen). The whole trial is one continuous drive at
``speed_mps``, so the rod, its speed process and each surface's run parameters are shared by
training and return; the turn itself takes no time. ``return_path`` says what ground the
return meets:

- ``"retrace"`` (default): the robot turns on the spot and drives back along its own line, so
  the rod tip retraces the training ground in reverse -- the same patches and joints -- and
  reaches A where the boundary really is (:func:`feeler.synth.synth_rod_out_and_back`);
- ``"fresh"``: the return meets new ground of the same two surfaces and crosses at ``S/2``
  by the clock, ``[(A, S/2), (B, S/2), (B, S/2), (A, extra_s)]`` in one
  :func:`feeler.synth.synth_rod_sequence` (a robot that drives back beside its track).

Decision rule (:func:`detect_transition`): the classifier is pointwise, so classifying each new
window as it completes is the same as classifying the windows in order. The robot first needs
``min_consistent`` (10) consecutive identical labels — that label is the surface it is on;
a change before that only restarts the count. The first window afterwards with another label
triggers the stop. :func:`classify_outcome`: the first return window that holds any sample of
A is the crossing window ``c`` and ``f`` the first window entirely on A; a trigger at
``c <= j <= f + tolerance`` is a success, a trigger before ``c`` (on a window of pure B) an
early false detection, no trigger or a later one a miss.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from sklearn.decomposition import PCA
from sklearn.preprocessing import StandardScaler

from feeler._validation import check_bool, check_choice, check_int, check_real
from feeler.control.transition import OUTCOMES, classify_outcome, detect_transition
from feeler.errors import ParameterError
from feeler.evaluation import run_tasks
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.features import FeatureExtractor
from feeler.models import POINTWISE_CLUSTERERS, make_clusterer
from feeler.signals.windows import frame
from feeler.synth import (
    ROD_MODELS,
    ROD_PRESETS,
    rig_rod,
    synth_rod_out_and_back,
    synth_rod_sequence,
)

__all__ = [
    "METHODS",
    "PAPER_TABLE2",
    "RETURN_PATHS",
    "TABLE2_METHODS",
    "Table2Config",
    "TransitionConfig",
    "run_table2",
    "run_transition",
    "run_transition_trial",
    "run_transition_trials",
]

#: Two-class models the robot can learn with: every clusterer whose posteriors are per
#: window (so it can classify online); the report's Table II runs three of them.
METHODS = POINTWISE_CLUSTERERS
TABLE2_METHODS = ("windowless", "windowless-linear", "gmm")
#: What ground the return drive meets (see the module docstring).
RETURN_PATHS = ("retrace", "fresh")

#: The paper's Table II: pair -> training time (s), successes, trials (read-only).
PAPER_TABLE2 = MappingProxyType({
    ("terrazzo", "tiled_linoleum"): MappingProxyType(
        {"train_s": 40.0, "successes": 10, "trials": 20, "success_rate": 0.50}),
    ("untiled_linoleum", "tiled_linoleum"): MappingProxyType(
        {"train_s": 30.0, "successes": 15, "trials": 20, "success_rate": 0.75}),
    ("computer_room", "carpet"): MappingProxyType(
        {"train_s": 10.0, "successes": 20, "trials": 20, "success_rate": 1.00}),
})


def _surface_names() -> list[str]:
    return list(ROD_PRESETS.names())


@dataclass(frozen=True)
class TransitionConfig:
    """One row of Table II.

    Parameters
    ----------
    pair : (str, str)
        Surfaces A (trained on first, the target of the return drive) and B (where the return
        drive starts); names of :data:`feeler.synth.ROD_PRESETS`.
    train_s : float
        Training drive, s; the crossing is at ``train_s / 2``.
    speed_mps : float
        Drive speed, m/s (the paper: 0.15).
    window_s, hop_s : float
        Window length and hop, s; windows must fit ``min_consistent`` times in the return
        stretch of B (``train_s / 2``).
    method : {"windowless", "windowless-linear", "windowless-knn", "gmm"}
        Two-class model: the windowless objective (two Gaussians; logistic; nearest
        prototypes) or sklearn's EM for two Gaussians.
    n_trials : int
    seed : int
        Root seed; trial ``i`` uses child ``i`` of ``np.random.default_rng(seed).spawn``.
    tolerance : int
        Windows after the first window entirely on A that still count as "just past" (with
        1 s windows and 0.25 s hops, ``tolerance=2`` accepts a stop up to 1.5 s after the
        crossing, i.e. 0.23 m at 0.15 m/s).
    min_consistent : int
        Consistent classifications needed before a trigger (the paper: 10).
    confirm : int
        Consecutive windows of another class needed to stop (default 1, the plain reading;
        larger values are a debouncing variant, not the paper's). The success window is
        widened by ``confirm - 1`` so the same physical stop counts the same.
    extra_s : float
        Seconds of A simulated after the return crossing.
    difficulty : float
        Synthetic-data difficulty (:func:`feeler.synth.rod_signal`).
    n_restarts : int
        Restarts of the windowless optimiser / EM initialisations.
    rod_model : {"calibrated", "physical"}
        Synthetic surfaces (:data:`feeler.synth.ROD_MODELS`).
    rig : {"hand", "robot"}
        The rod and how it is carried (:func:`feeler.synth.rig_rod`); the paper's Table II ran
        on a robot.
    return_path : {"retrace", "fresh"}
        The ground of the return drive (module docstring).
    refit : bool
        For ``method="windowless"``: refit the two Gaussians by maximum likelihood to the
        split the windowless objective found before the return drive
        (:class:`~feeler.models.WindowlessClustering` ``refit``; default True). The objective
        fixes the split but not the Gaussians' shapes, and the return drive classifies
        windows the training never saw.
    """

    pair: tuple[str, str] = ("computer_room", "carpet")
    train_s: float = 10.0
    speed_mps: float = 0.15
    window_s: float = 1.0
    hop_s: float = 0.25
    method: str = "windowless"
    n_trials: int = 20
    seed: int = 0
    tolerance: int = 2
    min_consistent: int = 10
    confirm: int = 1
    extra_s: float = 4.0
    difficulty: float = 1.0
    n_restarts: int = 3
    rod_model: str = "physical"
    rig: str = "robot"
    return_path: str = "retrace"
    refit: bool = True

    def __post_init__(self) -> None:
        check_choice("rod_model", self.rod_model, ROD_MODELS)
        check_choice("rig", self.rig, ("hand", "robot"))
        check_choice("return_path", self.return_path, RETURN_PATHS)
        check_bool("refit", self.refit)
        pair = self.pair
        if isinstance(pair, str):
            pair = tuple(t.strip() for t in pair.split(","))
        try:
            pair = tuple(pair)
        except TypeError:
            pair = ()
        valid = _surface_names()
        if len(pair) != 2 or not all(isinstance(s, str) for s in pair):
            raise ParameterError(
                f"pair must be two surface names A,B; got {self.pair!r}; valid: {', '.join(valid)}"
            )
        unknown = [s for s in pair if s not in valid]
        if unknown:
            raise ParameterError(
                f"unknown surface(s) {', '.join(map(repr, unknown))}; valid: {', '.join(valid)}"
            )
        if pair[0] == pair[1]:
            raise ParameterError(f"pair needs two different surfaces, got {pair[0]!r} twice")
        object.__setattr__(self, "pair", pair)
        for name in ("train_s", "speed_mps", "window_s", "hop_s", "extra_s"):
            object.__setattr__(
                self, name, check_real(name, getattr(self, name), low=0, low_open=True))
        object.__setattr__(self, "difficulty", check_real("difficulty", self.difficulty, low=0))
        for name in ("n_trials", "min_consistent", "confirm", "n_restarts"):
            object.__setattr__(self, name, check_int(name, getattr(self, name), low=1))
        for name in ("seed", "tolerance"):
            object.__setattr__(self, name, check_int(name, getattr(self, name), low=0))
        if self.method not in METHODS:
            raise ParameterError(
                f"method must be one of {', '.join(METHODS)} (clusterers with per-window "
                f"posteriors), got {self.method!r}")
        half = self.train_s / 2
        n_return_b = _n_windows(half, self.window_s, self.hop_s)
        if n_return_b < self.min_consistent + 1:
            raise ParameterError(
                f"train_s={self.train_s:g} s gives {max(n_return_b, 0)} return windows on the "
                f"starting surface with window_s={self.window_s:g}, hop_s={self.hop_s:g}; need "
                f"more than min_consistent={self.min_consistent} (longer train_s or shorter hop)"
            )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["pair"] = list(self.pair)
        return d


def _n_windows(seconds: float, window_s: float, hop_s: float) -> int:
    """Windows entirely inside ``seconds`` of signal."""
    return int(math.floor((seconds - window_s) / hop_s + 1e-9)) + 1 if seconds >= window_s else 0


# -- one trial -----------------------------------------------------------------------------


def _windows(x: np.ndarray, start: int, stop: int, n_win: int, n_hop: int) -> np.ndarray:
    return frame(np.ascontiguousarray(x[start:stop]), frame_length=n_win, hop_length=n_hop)


def _fit_model(Z: np.ndarray, method: str, n_restarts: int, seed: int, refit: bool = False):
    starts = {"n_init": n_restarts} if method == "gmm" else {"n_restarts": n_restarts}
    if method == "windowless":
        starts["refit"] = refit
    return make_clusterer(method, 2, random_state=seed, **starts).fit(Z)


def run_transition_trial(config: TransitionConfig, rng: np.random.Generator) -> dict[str, Any]:
    """One training drive, turn and return drive; see the module docstring.

    Returns a dict with ``outcome``, ``trigger`` / ``crossing`` / ``last_ok`` (return-window
    indices: the stop, the first window touching A, the last window still a success),
    ``trigger_s`` (return-drive time at the end of the trigger window, s), ``crossing_s`` (the
    return-drive time at which the tip is back on A, s: ``train_s / 2`` with
    ``return_path="fresh"``), ``labels`` (return labels up to the stop) and ``seconds`` (wall
    time).
    """
    t0 = time.perf_counter()
    a, b = config.pair
    half = config.train_s / 2
    r_sig, r_model = rng.spawn(2)
    rate = 4000.0
    common = dict(rng=r_sig, speed_mps=config.speed_mps, difficulty=config.difficulty,
                  rate_hz=rate, run_id=f"{a}>{b}>{a}", rod=rig_rod(config.rig, config.rod_model),
                  rod_model=config.rod_model)
    if config.return_path == "retrace":
        rec = synth_rod_out_and_back([(a, half), (b, half)], half + config.extra_s, **common)
        # the return-drive sample where the tip is back on A (after the two outbound stretches)
        back_on_a = next(s for s in rec.segments[2:] if s.label == a)
        crossing_n = int(round((back_on_a.start_s - rec.metadata["turn_s"]) * rate))
    else:
        rec = synth_rod_sequence([(a, half), (b, half), (b, half), (a, config.extra_s)], **common)
        crossing_n = int(round(half * rate))
    x = rec.samples[0]
    n_win = int(round(config.window_s * rate))
    n_hop = int(round(config.hop_s * rate))
    n_train = int(round(config.train_s * rate))
    W_train = _windows(x, 0, n_train, n_win, n_hop)
    W_ret = _windows(x, n_train, x.shape[0], n_win, n_hop)
    fx = FeatureExtractor("paper8").fit(W_train)
    scaler = StandardScaler().fit(fx.transform(W_train))
    pca = PCA(n_components=2, random_state=0)
    Z_train = pca.fit_transform(scaler.transform(fx.transform(W_train)))
    seed = int(r_model.integers(2**31 - 1))
    model = _fit_model(Z_train, config.method, config.n_restarts, seed, config.refit)
    # Real time: each window is classified on its own as it completes (a pointwise model), so
    # classifying them in order and stopping at the trigger is the same computation.
    Z_ret = pca.transform(scaler.transform(fx.transform(W_ret)))
    labels = model.predict_proba(Z_ret).argmax(axis=1)
    trigger = detect_transition(labels, min_consistent=config.min_consistent,
                                confirm=config.confirm)
    starts = np.arange(W_ret.shape[0]) * n_hop
    crossing = int(np.argmax(starts + n_win > crossing_n))
    full = int(np.argmax(starts >= crossing_n))
    last = full + config.tolerance + config.confirm - 1
    outcome = classify_outcome(trigger, crossing, last)
    end_s = (starts + n_win) / rate
    train_labels = model.predict_proba(Z_train).argmax(axis=1)
    return {
        "outcome": outcome,
        "trigger": trigger,
        "crossing": crossing,
        "last_ok": last,
        "trigger_s": None if trigger is None else float(end_s[trigger]),
        "crossing_s": crossing_n / rate,
        "labels": labels[: len(labels) if trigger is None else trigger + 1].tolist(),
        "train_labels": train_labels.tolist(),
        "seed": seed,
        "seconds": time.perf_counter() - t0,
    }


def run_transition_trials(
    config: TransitionConfig, *, progress: Callable[[int], Any] | None = None
) -> dict[str, Any]:
    """``config.n_trials`` trials, each on fresh signal seeded from ``config.seed``.

    Returns
    -------
    dict
        ``successes``, ``failures`` (= ``early_false + missed``), ``early_false``, ``missed``,
        ``n_trials``, ``success_rate``, ``seconds``, ``config`` and ``trials`` (one dict of
        :func:`run_transition_trial` per trial). ``progress(1)`` is called after each trial.
        Trials run in parallel under the joblib backend in force
        (:func:`feeler.evaluation.compute_backend`); the numbers do not depend on it.
    """
    if not isinstance(config, TransitionConfig):
        raise ParameterError(f"config must be a TransitionConfig, got {type(config).__name__}")
    t0 = time.perf_counter()
    rngs = np.random.default_rng(config.seed).spawn(config.n_trials)
    # independent trials, each on its own seed: in parallel under the joblib backend in force
    trials = run_tasks(run_transition_trial, [(config, r) for r in rngs], progress=progress)
    for i, trial in enumerate(trials):
        trial["trial"] = i
    counts = {o: sum(t["outcome"] == o for t in trials) for o in OUTCOMES}
    n = len(trials)
    return {
        "pair": list(config.pair),
        "train_s": config.train_s,
        "method": config.method,
        "n_trials": n,
        "successes": counts["success"],
        "failures": n - counts["success"],
        "early_false": counts["early_false"],
        "missed": counts["missed"],
        "success_rate": counts["success"] / n,
        "seconds": time.perf_counter() - t0,
        "config": config.to_dict(),
        "trials": trials,
    }


def run_transition(config: TransitionConfig, *, command: str | None = None,
                   progress: Callable[[int], Any] | None = None) -> ExperimentRecord:
    """One row of Table II as a record (``feeler sim transition``).

    ``numbers``: ``successes``, ``failures``, ``early_false``, ``missed``, ``n_trials``,
    ``success_rate`` (a fraction), ``seconds``, ``pair``, ``train_s``, ``method``,
    ``paper_success_rate`` (None unless the pair and training time are the paper's) and
    ``trials`` (one dict per trial).
    """
    res = run_transition_trials(config, progress=progress)
    paper = PAPER_TABLE2.get(config.pair)
    same = paper is not None and paper["train_s"] == config.train_s
    numbers = {k: res[k] for k in ("successes", "failures", "early_false", "missed", "n_trials",
                                   "success_rate", "seconds", "pair", "train_s", "method")}
    numbers["paper_success_rate"] = paper["success_rate"] if same else None
    numbers["trials"] = res["trials"]
    return ExperimentRecord(
        "transition", config, numbers, provenance(config.seed, command=command),
        description=(
            "Learn two surfaces without labels on a straight drive, turn, and stop at the "
            "detected transition. success_rate: fraction of trials that stopped just past the "
            "true crossing; early_false: stops before it; missed: no or late stop."
        ),
    )


@dataclass(frozen=True)
class Table2Config:
    """The paper's three pairs (:data:`PAPER_TABLE2`) × ``methods``, ``n_trials`` each.

    ``hop_s``, ``speed_mps``, ``rod_model``, ``rig``, ``return_path`` and ``refit`` go to
    every :class:`TransitionConfig`.
    """

    n_trials: int = 20
    seed: int = 0
    methods: tuple[str, ...] = TABLE2_METHODS
    hop_s: float = 0.25
    speed_mps: float = 0.15
    rod_model: str = "physical"
    rig: str = "robot"
    return_path: str = "retrace"
    refit: bool = True

    def __post_init__(self) -> None:
        check_choice("rod_model", self.rod_model, ROD_MODELS)
        check_choice("rig", self.rig, ("hand", "robot"))
        check_choice("return_path", self.return_path, RETURN_PATHS)
        check_bool("refit", self.refit)
        check_int("n_trials", self.n_trials, low=1)
        check_int("seed", self.seed, low=0)
        for m in self.methods:
            if m not in METHODS:
                raise ParameterError(f"methods: {m!r} is not one of {', '.join(METHODS)}")


def run_table2(config: Table2Config, *, command: str | None = None,
               progress: Callable[[int], Any] | None = None) -> ExperimentRecord:
    """Table II: ``numbers["rows"]``, one per (pair, method), as :func:`run_transition` numbers
    without the trials, plus ``paper_success_rate`` and ``outcomes`` (each trial's, in order;
    trial ``i`` is seeded alike whatever ``n_trials`` is). ``progress(1)`` after each trial."""
    rows = []
    for (a, b), paper in PAPER_TABLE2.items():
        for method in config.methods:
            cfg = TransitionConfig(pair=(a, b), train_s=paper["train_s"], method=method,
                                   n_trials=config.n_trials, seed=config.seed,
                                   hop_s=config.hop_s, speed_mps=config.speed_mps,
                                   rod_model=config.rod_model, rig=config.rig,
                                   return_path=config.return_path, refit=config.refit)
            res = run_transition_trials(cfg, progress=progress)
            rows.append({
                **{k: res[k] for k in ("pair", "train_s", "method", "successes", "failures",
                                       "early_false", "missed", "n_trials", "success_rate",
                                       "seconds")},
                "paper_success_rate": paper["success_rate"],
                "outcomes": [t["outcome"] for t in res["trials"]],
            })
    return ExperimentRecord(
        "table2", config, {"rows": rows}, provenance(config.seed, command=command),
        description=(
            "Table II on the synthetic rod: per surface pair and model, success_rate is the "
            "fraction of trials that stopped just past the true transition."
        ),
    )
