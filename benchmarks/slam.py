"""Benchmark tactile SLAM's filter step against its speed goal.

Measured side by side in one run on the default arena (``make_arena(rng=default_rng(seed))``,
:data:`~feeler.sim.tactile.CRUNCHBOT_LAYOUT`, contact tables at 2 cm × 2 cm × 64 headings):
``SlamFilter.predict`` + ``update`` (each particle carries a texture posterior over the 25
tiles) with 100 and 1000 particles, and beside it the known-map ``ParticleFilter`` step with
the same counts. The observation is what the tables predict at a free pose beside a wall (two
object whiskers touching, both floor whiskers reading a texture), so the contact terms, the
map update and the resampling all run. Every figure is the best of ``--repeats`` timed runs
(the median is kept in the JSON), the filters taking turns round-robin.

Goal (issue 22): 100 particles ≤ 5 ms per step.

Usage
-----
::

    python benchmarks/slam.py           # writes benchmarks/results/slam.{md,json}
    python benchmarks/slam.py --quick   # smoke run, prints only (unless --out is given)

Exit status 0 when the goal holds, 1 when it does not (results are written either way).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from feeler.localization import LikelihoodTables, MotionNoise, ParticleFilter, SlamFilter
from feeler.sim.tactile import CRUNCHBOT_LAYOUT
from feeler.world.arena import make_arena

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common
from localization import observation, timed

logger = logging.getLogger("benchmarks.slam")

GOALS = {"slam_step_ms_100": 5.0}


def run(repeats: int, seed: int, steps: int) -> dict:
    rng = np.random.default_rng(seed)
    arena = make_arena(rng=np.random.default_rng(seed))
    tables = LikelihoodTables.from_arena(arena, CRUNCHBOT_LAYOUT, cell_m=0.02, n_headings=64)
    motion = MotionNoise()
    cand = tables.sample_free(4000, np.random.default_rng(seed + 1))
    touching = np.isfinite(tables.expected(cand)[1]).sum(axis=1) >= 2
    pose = cand[int(np.argmax(touching))]
    obs = observation(tables, pose, rng)
    delta = np.array([0.01, 0.0, 0.01])
    cov = np.diag([0.05, 0.05, 0.1]) ** 2
    filters = {}
    for n in (100, 1000):
        filters[f"slam_{n}"] = SlamFilter(tables, motion, n_particles=n).reset(seed, pose=pose,
                                                                              cov=cov)
        filters[f"particle_{n}"] = ParticleFilter(tables, motion, n_particles=n).reset(
            seed, pose=pose, cov=cov)

    def step(f):
        def go():
            f.predict(delta)
            f.update(obs)
        return go

    for f in filters.values():  # compile and warm up
        step(f)()
    times = timed({k: (step(f), steps) for k, f in filters.items()}, repeats)
    res = {k: {"best_ms": min(v) * 1e3, "median_ms": statistics.median(v) * 1e3}
           for k, v in times.items()}
    best = res["slam_100"]["best_ms"]
    return {
        "pose": pose.tolist(), "contacts_reported": int(np.isfinite(obs.distance_m).sum()),
        "tiles": int(filters["slam_100"].n_tiles), "timings_ms": res,
        "ratios": {f"slam_over_particle_{n}": res[f"slam_{n}"]["best_ms"]
                   / res[f"particle_{n}"]["best_ms"] for n in (100, 1000)},
        "goals": {"slam_step_ms_100": (best, best <= GOALS["slam_step_ms_100"])},
    }


def render_markdown(report: dict) -> str:
    r = report["results"]
    t, s = r["timings_ms"], report["settings"]
    lines = [
        "# Tactile SLAM filter step", "",
        f"Command: `{report['command']}` ({report['date_utc']} UTC). Best of {s['repeats']} "
        f"runs of {s['steps']} steps each (median in the JSON); the arena of seed {s['seed']}, "
        f"{r['tiles']} tiles, contact tables 2 cm × 64 headings; the observation at "
        f"{', '.join(f'{v:.2f}' for v in r['pose'])} (x_m, y_m, θ_rad) with "
        f"{r['contacts_reported']} contacts and both floor whiskers reading.", "",
        "| particles | SLAM step (ms) | known-map particle step (ms) | ratio |",
        "|---|---|---|---|",
    ]
    for n in (100, 1000):
        lines.append(f"| {n} | {t[f'slam_{n}']['best_ms']:.3f} | "
                     f"{t[f'particle_{n}']['best_ms']:.3f} | "
                     f"{r['ratios'][f'slam_over_particle_{n}']:.2f} |")
    lines += ["", "## Goals", ""]
    for k, (value, ok) in r["goals"].items():
        lines.append(f"- {k}: {value:.3g} ms (goal ≤ {GOALS[k]:g}) — "
                     f"{'met' if ok else '**missed**'}")
    lines += ["", "## Machine", ""]
    lines += _common.machine_lines(report["machine"], " (the machine is shared: a high load "
                                   "slows every figure)")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; 0 if the goal holds, 1 if not."""
    parser = argparse.ArgumentParser(prog="benchmarks/slam.py",
                                     description="Time per step of the tactile SLAM filter.")
    parser.add_argument("--quick", action="store_true",
                        help="few steps and 2 repeats; writes files only if --out is given")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for slam.md/.json (default benchmarks/results)")
    parser.add_argument("--repeats", type=int, default=None, help="timed runs per filter (7)")
    parser.add_argument("--seed", type=int, default=0)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    if args.repeats is not None and args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    repeats = args.repeats or (2 if args.quick else 7)
    steps = 20 if args.quick else 200
    out = _common.results_dir(args.out, args.quick)
    load_start = _common.load_average()
    t0 = time.perf_counter()
    results = run(repeats, args.seed, steps)
    report = {
        "command": _common.command(__file__, args_list),
        "date_utc": _common.utc_now(),
        "settings": {"repeats": repeats, "steps": steps, "seed": args.seed,
                     "statistic": "best (minimum) of the repeats, per step", "goals": GOALS,
                     "wall_time_s": None},
        "machine": _common.machine_info(),
        "results": results,
    }
    _common.publish(report, render_markdown, stem="slam", out=out, load_start=load_start, t0=t0)
    missed = [k for k, (_, ok) in results["goals"].items() if not ok]
    if missed:
        logger.warning("goals missed: %s", ", ".join(missed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
