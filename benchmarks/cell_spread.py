"""How far the published cells that train an MLP move with the floating-point kernels.

``tests/test_published_cells.py`` reruns one cell of several published experiments and holds
it to its record. Where the cell trains scikit-learn's MLP, its number follows the rounding
of the BLAS kernels (the CPU's instruction set, the thread count), so the test needs a
tolerance; this script measures that spread, so that each tolerance is a recorded
measurement rather than a guess. Each cell runs in a fresh process under each of several
OpenBLAS settings: 1 and 2 threads, and the kernels of other CPU generations
(``OPENBLAS_CORETYPE``: SSE4.2 Nehalem and AVX Sandybridge, what older machines run, here
on this one; the default here is OpenBLAS's AVX2 Haswell kernels). Reported per
cell: the value under each setting, the record's value, the largest difference between
settings and from the record.

Cells:

- ``borealtc_mean`` -- BorealTC, IMU, paper-8 features, by-run protocol: the MLP's mean
  accuracy over the 25 splits (``docs/results/borealtc/imu_paper8_runs.json``), and its first
  split;
- ``table1_seed0`` -- Table I, synthetic rod seed 0, paper protocol, 5 splits: the mean
  accuracy at 1 s and at 4 s and their gain (``docs/results/table1/table1.json``);
- ``contour_classifier`` -- the contour experiment's classifier: held-out accuracy on the
  track's terrains (``docs/results/contour/contour1000.json``).

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/cell_spread.py [--cells NAME ...] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common

ROOT = Path(__file__).resolve().parents[1]

#: OpenBLAS settings each cell runs under (environment variables of its process).
SETTINGS = {
    "1 thread": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
    "2 threads": {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
    "Nehalem kernels": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                        "OPENBLAS_CORETYPE": "Nehalem"},
    "Sandybridge kernels": {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                            "OPENBLAS_CORETYPE": "Sandybridge"},
}


def _record(rel: str) -> dict:
    return json.loads((ROOT / "docs" / "results" / rel).read_text())


def borealtc_mean() -> dict:
    from feeler.evaluation import evaluate
    from feeler.models import make_model
    from feeler.signals import load_dataset, make_windows

    rec = _record("borealtc/imu_paper8_runs.json")
    ds = load_dataset(_common.borealtc(), channels=rec["channels"])
    w = make_windows(ds, window_s=rec["window_s"])
    res = evaluate(w, make_model("mlp", channels=w.channels), protocol="runs",
                   n_splits=rec["n_splits"], seed=rec["seed"])
    return {"mean": float(res.accuracies.mean()), "first_split": float(res.accuracies[0])}


def borealtc_mean_record() -> dict:
    rec = _record("borealtc/imu_paper8_runs.json")
    return {"mean": rec["accuracy_mean"], "first_split": rec["accuracies"][0]}


def table1_seed0() -> dict:
    from feeler.experiments.table1 import Table1SeedsConfig, run_table1_seeds

    cfg = _record("table1/table1.json")["config"]
    got = run_table1_seeds(Table1SeedsConfig(
        seeds=(0,), seconds_per_class=cfg["seconds_per_class"],
        runs_per_class=cfg["runs_per_class"], n_splits=cfg["n_splits"], protocols=("paper",)))
    cells = got.numbers["per_seed"][0]["cells"]
    a1, a4 = cells["1s/paper"]["accuracy_mean"], cells["4s/paper"]["accuracy_mean"]
    return {"1s": a1, "4s": a4, "gain": a4 - a1}


def table1_seed0_record() -> dict:
    cells = _record("table1/table1.json")["per_seed"][0]["cells"]
    a1, a4 = cells["1s/paper"]["accuracy_mean"], cells["4s/paper"]["accuracy_mean"]
    return {"1s": a1, "4s": a4, "gain": a4 - a1}


def contour_classifier() -> dict:
    from feeler.experiments.contour import ContourExperimentConfig, build_setup

    rec = _record("contour/contour1000.json")
    setup = build_setup(ContourExperimentConfig(seed=rec["seed"]))
    return {"held_out": setup.info["held_out_accuracy_track_terrains"]}


def contour_classifier_record() -> dict:
    return {"held_out": _record("contour/contour1000.json")["setup"][
        "held_out_accuracy_track_terrains"]}


CELLS = {"borealtc_mean": (borealtc_mean, borealtc_mean_record),
         "table1_seed0": (table1_seed0, table1_seed0_record),
         "contour_classifier": (contour_classifier, contour_classifier_record)}


def _child(cell: str, env: dict[str, str]) -> dict:
    """Run one cell in a fresh process under ``env``; its values and wall time."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--child", cell], cwd=ROOT,
                          env={**os.environ, **env}, capture_output=True, text=True, check=True)
    return {"values": json.loads(proc.stdout.strip().splitlines()[-1]),
            "seconds": round(time.perf_counter() - t0, 1)}


def _import_cells() -> None:
    """Import what the cells run, so that the record's code fingerprint lists it (the cells
    themselves run in child processes)."""
    import feeler.evaluation
    import feeler.experiments.contour
    import feeler.experiments.table1
    import feeler.models
    import feeler.signals  # noqa: F401


def measure(cells: list[str], settings: dict[str, dict[str, str]]) -> list[dict]:
    """Every cell under every setting, with the record and the spreads."""
    _import_cells()
    rows = []
    for cell in cells:
        runs = {name: _child(cell, env) for name, env in settings.items()}
        record = CELLS[cell][1]()
        spread, from_record = {}, {}
        for key in record:
            vals = [r["values"][key] for r in runs.values()]
            spread[key] = max(vals) - min(vals)
            from_record[key] = max(abs(v - record[key]) for v in vals)
        rows.append({"cell": cell, "runs": runs, "record": record,
                     "spread_between_settings": spread, "largest_difference_from_record":
                     from_record})
        print(f"{cell}: spread {spread}, from the record {from_record}", file=sys.stderr)
    return rows


def render(report: dict) -> str:
    lines = ["# Published cells under other floating-point kernels", "",
             f"Command: `{report['command']}`", "",
             "| cell | value | record | " + " | ".join(report["settings"]["names"]) +
             " | spread between settings | largest difference from the record |",
             "|---|---|---:|" + "---:|" * len(report["settings"]["names"]) + "---:|---:|"]
    for r in report["rows"]:
        for key, rec in r["record"].items():
            vals = [f"{100 * r['runs'][n]['values'][key]:.2f}"
                    for n in report["settings"]["names"]]
            lines.append(f"| {r['cell']} | {key} | {100 * rec:.2f} | " + " | ".join(vals)
                         + f" | {100 * r['spread_between_settings'][key]:.2f} | "
                         f"{100 * r['largest_difference_from_record'][key]:.2f} |")
    lines += ["", "Values in percent (accuracy) or percentage points (gain).", "",
              "## Machine", "", *_common.machine_lines(report["machine"]), ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cells", nargs="+", choices=sorted(CELLS), default=list(CELLS))
    p.add_argument("--quick", action="store_true",
                   help="the contour cell under two settings; write nothing")
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--child", choices=sorted(CELLS), default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child is not None:
        print(json.dumps(CELLS[args.child][0]()))
        return 0
    t0, load_start = time.perf_counter(), _common.load_average()
    cells = ["contour_classifier"] if args.quick else args.cells
    settings = dict(list(SETTINGS.items())[:2]) if args.quick else SETTINGS
    rows = measure(cells, settings)
    report = {
        "command": _common.command(__file__, sys.argv[1:] if argv is None else argv),
        "date_utc": _common.utc_now(),
        "settings": {"names": list(settings), "environments": settings, "cells": cells},
        "machine": _common.machine_info(threadpools=True),
        "rows": rows,
    }
    _common.publish(report, render, stem="cell_spread",
                    out=_common.results_dir(args.out, args.quick), load_start=load_start, t0=t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
