"""Every number the README publishes, and the command that makes it.

:data:`PUBLISHED` lists one entry per JSON record under ``docs/results/``: the ``feeler``
command line that writes it (with its provenance) and the README block it feeds.
``feeler results`` (``make results``) runs them and re-renders the README's blocks
(:mod:`feeler.reproduce.readme`); a test re-renders the blocks from the committed records and
fails when the README shows a number its record does not.

Paths are relative to the checkout; the real-data entries read BorealTC from
``../shared/data/borealtc`` (CC0; LaRocque et al., IROS 2024) and are skipped when it is absent.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BOREALTC", "PUBLISHED", "Published", "select"]

#: Where the BorealTC recordings sit beside a checkout.
BOREALTC = "../shared/data/borealtc"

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
        The ``feeler`` arguments that write it (``--json path`` included).
    block : str
        The README block its numbers appear in.
    needs : str or None
        A data folder it reads (skipped when missing).
    minutes : float
        About how long it runs on two cores.
    """

    path: str
    argv: tuple[str, ...]
    block: str
    needs: str | None = None
    minutes: float = 0.1

    @property
    def name(self) -> str:
        return self.path.removeprefix("docs/results/").removesuffix(".json")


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


def select(patterns: list[str] | None = None) -> list[Published]:
    """The entries whose name or block contains one of ``patterns`` (all when None)."""
    if not patterns:
        return list(PUBLISHED)
    return [p for p in PUBLISHED if any(q in p.name or q == p.block for q in patterns)]
