"""Helpers shared by the benchmark scripts in this folder.

The scripts are run as files (``python benchmarks/<name>.py``), not as a package; each puts
this folder on ``sys.path`` before ``import _common``, so the import works from any working
directory.

- :func:`machine_info` -- platform, CPU, cores, load average, library versions and, on request,
  the ``threadpoolctl`` thread pools, as a JSON-ready dict;
- :func:`machine_lines` -- that dict as the markdown bullet lines under ``## Machine``;
- :func:`command` -- how the script was run, for the ``Command:`` line of a report;
- :func:`results_dir` -- where the results go: ``--out``, else ``benchmarks/results`` unless
  ``--quick``;
- :func:`utc_now` -- the report's ``date_utc`` stamp;
- :func:`write_results` -- ``<stem>.md`` and ``<stem>.json`` in one directory.
- :func:`publish` -- the end of every benchmark: stamp, render, print, write, with the same
  ``provenance`` block as the records of ``docs/results/`` (command, commit, code fingerprint
  -- the script and this file included --, platform, CPU, wall time), so that
  ``feeler results --benchmarks`` lists, checks and reruns them.
"""

from __future__ import annotations

import datetime as dt
import json
import logging
import os
import platform
import shlex
import time
from collections.abc import Callable
from pathlib import Path

from feeler.experiments.record import cpu_model

__all__ = [
    "RESULTS_DIR",
    "borealtc",
    "command",
    "cpu_model",
    "load_average",
    "machine_info",
    "machine_lines",
    "publish",
    "results_dir",
    "utc_now",
    "write_results",
]

logger = logging.getLogger("benchmarks")

RESULTS_DIR = Path(__file__).resolve().parent / "results"



def borealtc() -> Path:
    """The BorealTC folder the benchmarks read by default: ``$FEELER_BOREALTC`` or
    ``../shared/data/borealtc``, relative to the checkout
    (:data:`feeler.reproduce.published.BOREALTC`)."""
    from feeler.reproduce import published

    return (Path(__file__).resolve().parents[1] / published.BOREALTC).resolve()


def load_average() -> float | None:
    """The 1-minute load average, rounded, where the OS reports one."""
    return round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None


def _threadpools() -> list[dict] | None:
    """The BLAS/OpenMP thread pools loaded so far, or ``None`` without ``threadpoolctl``."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    return [
        {k: p.get(k) for k in ("user_api", "internal_api", "num_threads", "version")}
        for p in threadpool_info()
    ]


def machine_info(
    extra_versions: dict[str, str] | None = None, *, threadpools: bool = False
) -> dict:
    """Platform, CPU, cores, library versions and the 1-minute load average.

    ``extra_versions`` are listed after feeler, numpy, scipy and scikit-learn. With
    ``threadpools``, the ``threadpoolctl`` thread pools are included (``None`` when
    threadpoolctl is not installed).
    """
    import numpy as np
    import scipy
    import sklearn

    import feeler

    info: dict = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "cpu": cpu_model(),
        "cores_logical": os.cpu_count(),
        "cores_usable": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "versions": {
            "feeler": getattr(feeler, "__version__", "unknown"),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "scikit-learn": sklearn.__version__,
            **(extra_versions or {}),
        },
    }
    if threadpools:
        info["threadpools"] = _threadpools()
    info["load_average_1min"] = load_average()
    return info


def machine_lines(machine: dict, load_note: str = "") -> list[str]:
    """The markdown lines under ``## Machine`` for a :func:`machine_info` dict.

    ``machine`` must also hold ``load_average_1min_start`` (the load before the run);
    ``load_note`` is appended to the load-average line. A thread-pool line is added when the
    dict has ``threadpools``.
    """
    m = machine
    lines = [
        f"- feeler commit: {m.get('git_commit', 'not recorded')}",
        f"- platform: {m['platform']}, Python {m['python']}",
        f"- CPU: {m['cpu']}; {m['cores_logical']} logical cores, {m['cores_usable']} usable",
        f"- 1-minute load average: {m['load_average_1min_start']} before the run, "
        f"{m['load_average_1min']} after it{load_note}",
        "- versions: " + ", ".join(f"{k} {v}" for k, v in m["versions"].items()),
    ]
    if "threadpools" in m:
        if m["threadpools"] is None:
            lines.append("- thread pools: threadpoolctl not installed")
        else:
            pools = "; ".join(
                f"{p['internal_api']} {p['version']} ({p['user_api']}, {p['num_threads']} threads)"
                for p in m["threadpools"]
            )
            lines.append(f"- thread pools (threadpoolctl): {pools or 'none loaded'}")
    return lines


def command(script_path: str | os.PathLike, argv: list[str]) -> str:
    """How the script was run: ``python benchmarks/<name>.py ARGS``, shell-quoted."""
    script = Path(script_path).resolve()
    try:
        shown = script.relative_to(script.parents[1])
    except (ValueError, IndexError):
        shown = script
    return shlex.join(["python", str(shown), *argv])


def results_dir(out: Path | None, quick: bool) -> Path | None:
    """``out`` if given, else ``benchmarks/results`` -- or ``None`` (write nothing) if quick."""
    if out is None and not quick:
        return RESULTS_DIR
    return out


def utc_now() -> str:
    """The current UTC time as ``YYYY-MM-DD HH:MM:SS``."""
    return dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M:%S")


def write_results(
    out_dir: Path,
    stem: str,
    text: str,
    report: dict,
    json_default: Callable[[object], object] | None = None,
) -> tuple[Path, Path]:
    """Write ``text`` to ``<out_dir>/<stem>.md`` and ``report`` to ``<stem>.json``.

    ``json_default`` is passed to :func:`json.dumps` as ``default``. Returns both paths.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / f"{stem}.md", out_dir / f"{stem}.json"
    md.write_text(text, encoding="utf-8")
    js.write_text(json.dumps(report, indent=2, default=json_default) + "\n", encoding="utf-8")
    logger.info("wrote %s and %s", md, js)
    return md, js


def publish(
    report: dict,
    render: Callable[[dict], str],
    *,
    stem: str,
    out: Path | None,
    load_start: float | None,
    t0: float,
    json_default: Callable[[object], object] | None = None,
    script: str | os.PathLike | None = None,
) -> str:
    """Stamp ``report`` with the load before the run, the wall time since ``t0``
    (``time.perf_counter``) and its ``provenance``, render it, print it and, when ``out`` is
    given, write it with :func:`write_results`. Returns the markdown.

    The provenance's command is the report's ``command`` (or ``settings.command``), its seed
    ``settings.seed`` when there is one; its code fingerprint covers the imported ``feeler``
    modules, ``script`` (the benchmark, default the running ``__main__``) and this file. A
    ``provenance`` the report has already (an experiment's) gives the seed and is replaced.
    """
    import __main__
    from feeler.experiments.record import provenance

    report["machine"]["load_average_1min_start"] = load_start
    wall = round(time.perf_counter() - t0, 1)
    report["settings"]["wall_time_s"] = wall
    script = script if script is not None else getattr(__main__, "__file__", None)
    cmd = report.get("command") or report["settings"].get("command") or ""
    seed = (report.get("provenance") or {}).get("seed", report["settings"].get("seed"))
    prov = provenance(seed if isinstance(seed, int) else None, command=cmd,
                      extra_code=tuple(p for p in (script, __file__) if p is not None)).to_dict()
    prov["wall_time_s"] = wall
    report["provenance"] = prov
    report["machine"]["git_commit"] = prov["git_commit"]
    text = render(report)
    print(text)
    if out is not None:
        write_results(out, stem, text, report, json_default=json_default)
    return text
