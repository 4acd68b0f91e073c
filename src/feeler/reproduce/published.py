"""Every number the README publishes, and the command that makes it.

:data:`PUBLISHED` lists one entry per JSON record under ``docs/results/``: the ``feeler``
command line that writes it (with its provenance) and the README block it feeds;
:data:`BENCHMARKS` one per benchmark record under ``benchmarks/results/`` (a script of
``benchmarks/``). ``feeler results`` (``make results``) runs them and re-renders the README's
blocks (:mod:`feeler.reproduce.readme`); a test re-renders the blocks from the committed
records and fails when the README shows a number its record does not.

Paths are relative to the root of the checkout (``feeler results --root``, ``$FEELER_ROOT``
or found from the working directory: :func:`feeler.experiments.checkout.repository_root`).
The real-data entries read BorealTC (CC0; LaRocque et al., IROS 2024) from
``$FEELER_BOREALTC``, by default ``../shared/data/borealtc`` beside the checkout, and are
skipped when it is absent. No experiment reads another's record: they may run in any order.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass

__all__ = ["BENCHMARKS", "BOREALTC", "BOREALTC_ENV", "PUBLISHED", "Published", "select"]

#: The environment variable naming the BorealTC folder (relative to the checkout's root).
BOREALTC_ENV = "FEELER_BOREALTC"

#: Where the BorealTC recordings are read from, relative to the checkout's root.
BOREALTC = os.environ.get(BOREALTC_ENV) or "../shared/data/borealtc"

_METHODS = ("windowless", "windowless-linear", "windowless-knn", "windowless-hmm", "gmm",
            "kmeans", "hmm", "window")
_IMU = "wx,wy,wz,ax,ay,az"
_IMU_PRO = _IMU + ",curL,curR,velL,velR"


@dataclass(frozen=True)
class Published:
    """One published record.

    Attributes
    ----------
    path : str
        The JSON it writes, relative to the checkout (``docs/results/...``).
    argv : tuple of str
        The ``feeler`` arguments that write it (``--json path`` included), or for a
        benchmark the script and its arguments (``benchmarks/runtime.py``).
    block : str or None
        The README block its numbers appear in (``None``: none).
    needs : str or None
        A data folder it reads (skipped when missing).
    minutes : float
        About how long it runs on two cores.
    benchmark : bool
        A script of ``benchmarks/`` run with Python, rather than a ``feeler`` command.
    """

    path: str
    argv: tuple[str, ...]
    block: str | None
    needs: str | None = None
    minutes: float = 0.1
    benchmark: bool = False

    @property
    def name(self) -> str:
        """``clustering/synthetic-textured_gmm``; ``bench/runtime`` for a benchmark."""
        if self.benchmark:
            return "bench/" + self.path.removeprefix("benchmarks/results/").removesuffix(".json")
        return self.path.removeprefix("docs/results/").removesuffix(".json")

    @property
    def shown(self) -> str:
        """The command as a user types it (``feeler …`` or ``python benchmarks/….py …``)."""
        import shlex

        return ("python " if self.benchmark else "feeler ") + shlex.join(self.argv)

    def command(self, python: str = sys.executable) -> list[str]:
        """The process to run, from the checkout's root."""
        return [python, *self.argv] if self.benchmark else [python, "-m", "feeler", *self.argv]


def _clustering() -> list[Published]:
    out = []
    for data in ("synthetic-textured", "synthetic-switching"):
        for m in _METHODS:
            path = f"docs/results/clustering/{data}_{m}.json"
            out.append(Published(path, ("cluster", "--data", data, "--method", m, "--repeats",
                                        "5", "--json", path), "clustering", minutes=0.2))
    for tag, extra in (("all", ()), ("ice_snow", ("--classes", "ICE,SNOW"))):
        for m in _METHODS:
            path = f"docs/results/clustering/borealtc_{tag}_{m}.json"
            out.append(Published(
                path, ("cluster", "--data", BOREALTC, "--window-s", "1.7", *extra, "--method",
                       m, "--repeats", "5", "--give-runs", "--json", path),
                "clustering", needs=BOREALTC, minutes=0.8))
    return out


def _borealtc() -> list[Published]:
    out = []
    for tag, channels in (("imu", _IMU), ("imu_pro", _IMU_PRO)):
        for features in ("paper8", "rich"):
            for protocol in ("runs", "paper"):
                path = f"docs/results/borealtc/{tag}_{features}_{protocol}.json"
                out.append(Published(
                    path, ("evaluate", "--data", BOREALTC, "--channels", channels, "--window-s",
                           "1.7", "--protocol", protocol, "--splits", "25", "--features",
                           features, "--json", path),
                    "borealtc", needs=BOREALTC, minutes=1.5))
    return out


def _localization() -> list[Published]:
    base = ("sim", "localize", "--seconds", "300", "--seed", "0", "--no-progress")
    coarse = ("--cell-m", "0.04", "--n-headings", "32")  # the grid filter: a sweep in minutes
    rows: list[tuple[str, str, str, int, tuple[str, ...]]] = [
        *(("fast", "tracked", f, 5, ()) for f in ("foveal", "multi", "particle", "ekf",
                                                   "odometry")),
        ("fast", "tracked", "grid", 5, coarse),
        ("fast", "global", "grid", 20, (*coarse, "--jobs", "2")),
        ("fast", "global", "particle", 20, ("--jobs", "2")),
        ("fast", "global", "foveal", 5, ()), ("fast", "global", "multi", 5, ()),
        ("fast", "kidnapped", "particle", 20, ("--jobs", "2")),
        ("fast", "kidnapped", "grid", 5, coarse),
        ("fast", "kidnapped", "foveal", 5, ()), ("fast", "kidnapped", "multi", 5, ()),
        *(("full", "tracked", f, 3, ()) for f in ("foveal", "multi", "particle")),
        ("full", "global", "grid", 3, coarse),
    ]
    out = []
    for obs, start, f, runs, extra in rows:
        path = f"docs/results/localization/{obs}_{start}_{f}.json"
        out.append(Published(path, (*base, "--filter", f, "--start", start, "--runs", str(runs),
                                    "--observations", obs, *extra, "--json", path),
                             "localization", minutes=0.8))
    path = "docs/results/localization/fast_tracked_foveal_fixed.json"
    out.append(Published(path, (*base, "--filter", "foveal", "--fovea-sigmas", "0", "--start",
                                "tracked", "--runs", "5", "--observations", "fast", "--json",
                                path), "localization", minutes=0.5))
    return out


def _slam() -> list[Published]:
    base = ("sim", "slam", "--seconds", "600", "--particles", "100", "--seed", "0", "--jobs",
            "2", "--no-progress")
    out = []
    # measured at a load of 10-13 on two cores: 22, 12.5 and 5 min
    for obs, known, runs, minutes in (("fast", "obstacles", 20, 22.0),
                                      ("full", "obstacles", 5, 12.5), ("fast", "walls", 5, 5.0)):
        path = f"docs/results/slam/{obs}_{known}.json"
        out.append(Published(path, (*base, "--runs", str(runs), "--observations", obs,
                                    "--known", known, "--json", path), "slam", minutes=minutes))
    return out


#: Every published record, in the order ``feeler results`` runs them.
PUBLISHED: tuple[Published, ...] = (
    *_clustering(),
    Published("docs/results/table2/table2.json",
              ("sim", "table2", "--trials", "20", "--json", "docs/results/table2/table2.json"),
              "table2", minutes=4.0),
    *(Published(f"docs/results/table2/windowless_{name}.json",
                ("sim", "table2", "--trials", "20", "--methods", "windowless", *flags, "--json",
                 f"docs/results/table2/windowless_{name}.json"), "table2_ablation", minutes=1.5)
      for name, flags in (("no_refit", ("--no-refit",)),
                          ("fresh_no_refit", ("--return-path", "fresh", "--no-refit")))),
    Published("docs/results/switching/switching.json",
              ("sim", "switching", "--no-progress", "--json",
               "docs/results/switching/switching.json"), "switching", minutes=15.0),
    Published("docs/results/table1/table1.json",
              ("sim", "table1", "--seeds", "0-4", "--seconds-per-class", "160", "--splits", "5",
               "--no-progress", "--json", "docs/results/table1/table1.json"),
              "table1", minutes=3.0),
    Published("docs/results/speed_sweep/speed_sweep.json",
              ("sim", "speed-sweep", "--speeds", "0.1,0.2,0.3,0.4,0.5", "--seconds-per-class",
               "80", "--splits", "6", "--no-progress", "--json",
               "docs/results/speed_sweep/speed_sweep.json"),
              "speed_sweep", minutes=2.0),
    Published("docs/results/contour/contour1000.json",
              ("sim", "contour", "--loops", "1000", "--json",
               "docs/results/contour/contour1000.json", "--out", "docs/results/contour",
               "--no-progress"),
              "contour", minutes=4.0),
    Published("docs/results/distance/line.json",
              ("whisker", "distance", "--model", "line", "--json",
               "docs/results/distance/line.json"), "distance"),
    Published("docs/results/distance/mechanics.json",
              ("whisker", "distance", "--model", "mechanics", "--json",
               "docs/results/distance/mechanics.json"), "distance"),
    Published("docs/results/distance/cross_law.json",
              ("whisker", "distance", "--cross-law", "--json",
               "docs/results/distance/cross_law.json"), "distance_laws"),
    *_borealtc(),
    *_localization(),
    *_slam(),
    Published("docs/results/live/s.json",
              ("live", "--source", "synthetic", "--robot", "pty", "--seconds", "10", "--quiet",
               "--json", "docs/results/live/s.json"), "live", minutes=0.3),
    Published("docs/results/live/s-particle.json",
              ("live", "--source", "synthetic", "--robot", "pty", "--seconds", "10",
               "--localize", "particle", "--quiet", "--json", "docs/results/live/s-particle.json"),
              "live", minutes=0.4),
)


def _bench(stem: str, minutes: float, block: str | None = None, *args: str,
           needs: str | None = None) -> Published:
    return Published(f"benchmarks/results/{stem}.json", (f"benchmarks/{stem}.py", *args), block,
                     needs=needs, minutes=minutes, benchmark=True)


#: Every benchmark record (``benchmarks/results/``), slowest last; ``minutes`` is the wall time
#: of the committed run on two cores. ``features`` needs ``pip install -e '.[bench]'``.
BENCHMARKS: tuple[Published, ...] = (
    _bench("synth", 0.1),
    _bench("localization", 0.2, "localization_speed"),
    _bench("naive_bayes", 0.2),
    _bench("create2_stream", 0.5),
    _bench("features", 0.3),
    _bench("contour", 1.8),
    _bench("runtime", 2.0, "runtime_speed"),
    _bench("live_safety", 3.2),
    _bench("mcap_fuzz", 5.0),
    _bench("cell_spread", 12.0, needs=BOREALTC),
    _bench("family_candidates", 15.3, needs=BOREALTC),
    _bench("accuracy", 44.0, "accuracy", "--splits", "25", needs=BOREALTC),
)


def select(patterns: list[str] | None = None, *, benchmarks: bool = False) -> list[Published]:
    """The entries whose name or block contains one of ``patterns`` (every experiment when
    None), from :data:`PUBLISHED` and, with ``benchmarks``, :data:`BENCHMARKS` too."""
    pool = [*PUBLISHED, *BENCHMARKS] if benchmarks else list(PUBLISHED)
    if not patterns:
        return pool
    return [p for p in pool if any(q in p.name or q == p.block for q in patterns)]
