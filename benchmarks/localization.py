"""Benchmark CrunchBot's tactile localisation filters against the speed goals.

Measured side by side in one run on the default arena (``make_arena(rng=default_rng(seed))``,
:data:`~feeler.body.CRUNCHBOT_LAYOUT`, tables at 2 cm × 2 cm × 64 headings):

1. **foveal step** -- ``FovealFilter.predict`` + ``update`` (11 × 11 × 11 = 1331 cells, 6
   observations: 2 floor + 4 object whiskers), and its core ``fovea_posterior`` alone;
2. **per-cell Python loops** of the same maths, two of each: the **whole step** (the
   prediction by ``propagate_gaussian``, then for each of the 1331 cells the egocentric pose,
   the prior's quadratic form and the six observation terms from the tables, then the
   update's fit: normalisation, mode, spread about the mode, and the quantisation covariance
   from the prior alone weighted per cell) -- compared with the foveal step, the ratio the
   ≥ 500× per cell-observation goal names -- and the **posterior alone** (the loop stopped
   after the per-cell log posterior), compared with ``fovea_posterior``. Each in two styles:
   *PythonRobotics style* (its histogram filter's ``calc_gaussian_observation_pdf``: a
   ``scipy.stats.norm.pdf`` call per cell and contact, numpy scalars, ``np.exp`` and
   ``np.outer`` per cell) -- the baseline the goal names -- and a *lean loop* (``math`` on
   Python floats, the fastest plain Python we could write), reported beside it. All four are
   checked equal to feeler's (log posterior per cell; the step's mode and covariance). The
   goal's observation (at a free pose drawn with the seed) reports no contact; the step and
   its whole-step loops are timed again beside a wall (two object whiskers touching), where
   the contact terms' Gaussians are evaluated;
3. **particle filter**, 1000 particles, ``predict`` + ``update`` per step;
4. **histogram filter** over the whole arena, 2 cm × 2 cm × 64 headings (about 1 M cells),
   ``predict`` + ``update`` per step, and ``estimate`` alone.

Every figure is the best of ``--repeats`` timed runs (the median is kept in the JSON), the
methods taking turns round-robin. Goals: foveal step ≤ 0.5 ms, ≥ 500× the loop per
cell-observation, particle step ≤ 1 ms, histogram step ≤ 20 ms.

Usage
-----
::

    python benchmarks/localization.py           # writes benchmarks/results/localization.{md,json}
    python benchmarks/localization.py --quick   # smoke run, prints only (unless --out is given)

Exit status 0 when every goal holds, 1 when one does not (results are written either way).
"""

from __future__ import annotations

import argparse
import logging
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import norm

from feeler.body import CRUNCHBOT_LAYOUT, TactileObservation, wrap_angle
from feeler.localization import (
    LikelihoodTables,
    MotionNoise,
    fovea_posterior,
    make_filter,
    propagate_gaussian,
)
from feeler.world.arena import make_arena

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.localization")

GOALS = {"foveal_step_ms": 0.5, "ratio_per_cell_observation": 500.0, "particle_step_ms": 1.0,
         "grid_step_ms": 20.0}


def observation(tables: LikelihoodTables, pose: np.ndarray, rng) -> TactileObservation:
    """The observation the tables predict at ``pose``, with 5 mm distance noise."""
    tex, d = tables.expected(pose[None])
    ll = np.full((2, len(tables.textures)), -40.0)
    ll[np.arange(2), np.maximum(tex[0], 0)] = 0.0
    return TactileObservation(ll, d[0] + rng.normal(0, 0.005, 4), tables.textures)


def _lean_cells(tables, enc, mean, pinv, fovea, const, keep):
    """Lean per-cell loop: log prior × likelihood per cell, and with ``keep`` each cell's
    pose, offset from ``mean`` and prior quadratic form (what the fit needs)."""
    x0, y0 = tables.origin_xy_m
    cell, n_k = tables.cell_m, tables.n_headings
    code, contact, dist, prior = tables.code, tables.contact, tables.distance_m, tables.log_prior
    lut, wpar, g = enc.code_lut, enc.wpar.tolist(), enc.gpar.tolist()
    mx, my, mt = (float(v) for v in mean)
    out, cells = [], []
    for u in fovea.us.tolist():
        for v in fovea.vs.tolist():
            for ph in fovea.phis.tolist():
                dx = math.cos(mt) * u - math.sin(mt) * v
                dy = math.sin(mt) * u + math.cos(mt) * v
                d = (dx, dy, ph)
                q = sum(d[i] * pinv[i][j] * d[j] for i in range(3) for j in range(3))
                ix = math.floor((mx + dx - x0) / cell)
                iy = math.floor((my + dy - y0) / cell)
                k = math.floor((mt + ph + math.pi) * n_k / (2 * math.pi) + 0.5) % n_k
                total = -0.5 * q + float(prior[iy, ix])
                total += float(lut[code[k, iy, ix]])  # the two floor whiskers
                mask = int(contact[k, iy, ix])
                for w in range(4):  # the four object whiskers
                    if (mask >> w) & 1:
                        if wpar[w][0] > 0.5:
                            z = wpar[w][1] - float(dist[k, iy, ix, w])
                            total += g[0] + math.log(g[1] * math.exp(-z * z * g[3]) + g[2])
                        else:
                            total += wpar[w][2]
                    else:
                        total += wpar[w][3]
                out.append(total - const)
                if keep:
                    cells.append(((mx + dx, my + dy, mt + ph), d, q))
    return out, cells


def _lean_spread(weights, vectors, about):
    """``Σ w (x - about)(x - about)ᵀ / Σ w`` over Python tuples, as a 3 × 3 list."""
    total = sum(weights)
    s = [[0.0] * 3 for _ in range(3)]
    for w, x in zip(weights, vectors, strict=True):
        d = [x[0] - about[0], x[1] - about[1], x[2] - about[2]]
        for i in range(3):
            for j in range(3):
                s[i][j] += w * d[i] * d[j]
    return [[s[i][j] / total for j in range(3)] for i in range(3)]


def loop_fovea(tables, enc, mean, cov, fovea) -> list[float]:
    """The plain per-cell loop: log posterior at each of the fovea's cells."""
    const = 0.5 * (3 * math.log(2 * math.pi) + np.linalg.slogdet(cov)[1])
    return _lean_cells(tables, enc, mean, np.linalg.inv(cov).tolist(), fovea, const, False)[0]


def loop_step(tables, enc, mean, cov, delta, motion, fovea):
    """The plain per-cell loop of a whole foveal step: prediction, log posterior per cell,
    normalisation, mode, spread about the mode and the quantisation covariance (the prior
    alone on the grid). Returns ``(log posterior list, mode, cov)``."""
    mean, cov = propagate_gaussian(mean, cov, delta, motion)
    const = 0.5 * (3 * math.log(2 * math.pi) + np.linalg.slogdet(cov)[1])
    logp, cells = _lean_cells(tables, enc, mean, np.linalg.inv(cov).tolist(), fovea, const, True)
    best = max(range(len(logp)), key=logp.__getitem__)
    top = logp[best]
    mode = cells[best][0]
    spread = _lean_spread([math.exp(lp - top) for lp in logp], [c[0] for c in cells], mode)
    q0 = min(c[2] for c in cells)
    grid = _lean_spread([math.exp(-0.5 * (c[2] - q0)) for c in cells], [c[1] for c in cells],
                        (0.0, 0.0, 0.0))
    missed = cov - np.array(grid)
    vals, vecs = np.linalg.eigh(0.5 * (missed + missed.T))
    new = np.array(spread) + (vecs * np.maximum(vals, 0.0)) @ vecs.T
    return logp, np.array([mode[0], mode[1], wrap_angle(mode[2])]), 0.5 * (new + new.T)


def _robotics_cells(tables, enc, mean, pinv, fovea, const, keep):
    """PythonRobotics-style per-cell loop: numpy scalars and ``scipy.stats.norm.pdf`` per
    term; with ``keep`` each cell's pose, offset and prior quadratic form too."""
    x0, y0 = tables.origin_xy_m
    sigma = enc.sigma_m
    m = tables.model
    length = tables.layout.whisker_length_m
    out, cells = [], []
    for u in fovea.us:
        for v in fovea.vs:
            for ph in fovea.phis:
                d = np.array([np.cos(mean[2]) * u - np.sin(mean[2]) * v,
                              np.sin(mean[2]) * u + np.cos(mean[2]) * v, ph])
                q = d @ pinv @ d
                total = -0.5 * q
                ix = int(np.floor((mean[0] + d[0] - x0) / tables.cell_m))
                iy = int(np.floor((mean[1] + d[1] - y0) / tables.cell_m))
                k = int(np.floor((mean[2] + ph + np.pi) / tables.heading_bin_rad + 0.5))
                k %= tables.n_headings
                total += tables.log_prior[iy, ix]
                for w in range(2):
                    t = tables.texture[k, iy, ix, w]
                    total += enc.lut[w, t if t >= 0 else -1]
                for w in range(4):
                    de, do = tables.distance_m[k, iy, ix, w], enc.wpar[w, 1]
                    has = enc.wpar[w, 0] > 0.5
                    if np.isnan(de):
                        total += enc.wpar[w, 3]
                    elif not has:
                        total += np.log(m.p_miss)
                    else:
                        pdf = norm.pdf(do - de, 0.0, sigma)
                        total += np.log((1 - m.p_miss) * ((1 - m.p_outlier) * pdf
                                                          + m.p_outlier / length))
                out.append(float(total - const))
                if keep:
                    cells.append((mean + d, d, q))
    return out, cells


def robotics_fovea(tables, enc, mean, cov, fovea) -> list[float]:
    """The PythonRobotics-style loop: log posterior at each of the fovea's cells."""
    const = 0.5 * (3 * np.log(2 * np.pi) + np.linalg.slogdet(cov)[1])
    return _robotics_cells(tables, enc, mean, np.linalg.inv(cov), fovea, const, False)[0]


def robotics_step(tables, enc, mean, cov, delta, motion, fovea):
    """The PythonRobotics-style loop of a whole foveal step (see :func:`loop_step`): numpy
    scalars, ``np.exp`` per weight and ``np.outer`` per cell, normalised like its histogram
    filter's ``normalize_probability``."""
    mean, cov = propagate_gaussian(mean, cov, delta, motion)
    const = 0.5 * (3 * np.log(2 * np.pi) + np.linalg.slogdet(cov)[1])
    logp, cells = _robotics_cells(tables, enc, mean, np.linalg.inv(cov), fovea, const, True)
    best = int(np.argmax(logp))
    mode = cells[best][0]
    w = [np.exp(lp - logp[best]) for lp in logp]
    total = sum(w)
    spread = np.zeros((3, 3))
    for wi, (x, _, _) in zip(w, cells, strict=True):
        spread += wi / total * np.outer(x - mode, x - mode)
    q0 = min(c[2] for c in cells)
    wp = [np.exp(-0.5 * (c[2] - q0)) for c in cells]
    total = sum(wp)
    grid = np.zeros((3, 3))
    for wi, (_, d, _) in zip(wp, cells, strict=True):
        grid += wi / total * np.outer(d, d)
    missed = cov - grid
    vals, vecs = np.linalg.eigh(0.5 * (missed + missed.T))
    new = spread + (vecs * np.maximum(vals, 0.0)) @ vecs.T
    return logp, np.array([mode[0], mode[1], wrap_angle(mode[2])]), 0.5 * (new + new.T)


def timed(fns: dict, repeats: int) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, (fn, n) in fns.items():
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            times[k].append((time.perf_counter() - t0) / n)
    return times


def contact_use(tables, enc, poses) -> dict:
    """How much of the contact model an observation exercises on a fovea: the terms pairing a
    reported contact with an expected one are the only ones with a Gaussian."""
    k, iy, ix, _ = tables.index(poses)
    bits = tables.contact[k, iy, ix].astype(int)
    reported = np.flatnonzero(enc.wpar[:, 0] > 0.5)
    return {"contacts_reported": int(reported.size),
            "object_terms": int(poses.shape[0] * tables.layout.n_object),
            "matched_contact_terms": int(sum(((bits >> w) & 1).sum() for w in reported))}


def check_step(fov, obs, delta, motion) -> dict:
    """The whole-step loops give the filter's step (log posterior, mode, covariance)."""
    tables, enc = fov.tables, fov.tables.encode(obs)
    mean, cov = fov.estimate()
    fov.predict(delta).update(obs)
    step_mean, step_cov = fov.estimate()
    step_logpost = fov.last_logpost_.ravel()
    fov.mean_, fov.cov_ = mean, cov
    agreement = {}
    for name, fn in (("lean", loop_step), ("robotics", robotics_step)):
        lp, mode, c = fn(tables, enc, mean, cov, delta, motion, fov.fovea)
        lp = np.array(lp)
        ok = np.isfinite(lp)
        np.testing.assert_array_equal(ok, np.isfinite(step_logpost))
        np.testing.assert_allclose(step_logpost[ok], lp[ok], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(step_mean, mode, rtol=0, atol=1e-12)
        np.testing.assert_allclose(step_cov, c, rtol=1e-9, atol=1e-15)
        agreement[name] = {
            "logpost_max_abs_diff": float(np.abs(step_logpost[ok] - lp[ok]).max()),
            "mode_max_abs_diff": float(np.abs(step_mean - mode).max()),
            "cov_max_rel_diff": float((np.abs(step_cov - c) / np.abs(c).max()).max()),
        }
    return agreement


def run(repeats: int, seed: int, steps: int) -> dict:
    rng = np.random.default_rng(seed)
    arena = make_arena(rng=np.random.default_rng(seed))
    t0 = time.perf_counter()
    tables = LikelihoodTables.from_arena(arena, CRUNCHBOT_LAYOUT, cell_m=0.02, n_headings=64)
    build_s = time.perf_counter() - t0
    motion = MotionNoise()
    truth = tables.sample_free(1, rng)[0]
    obs = observation(tables, truth, rng)
    delta = np.array([0.01, 0.0, 0.01])
    start_cov = np.diag([0.05, 0.05, 0.1]) ** 2
    fov = make_filter("foveal", tables, motion).reset(seed, pose=truth, cov=start_cov)
    pf = make_filter("particle", tables, motion, n_particles=1000).reset(seed, pose=truth)
    grid = make_filter("grid", tables, motion).reset(seed)
    enc = tables.encode(obs)
    mean, cov = fov.estimate()
    # agreement, posterior alone: the loops and the compiled fovea give the same log posterior
    ref = np.array(loop_fovea(tables, enc, mean, cov, fov.fovea))
    got, poses = fovea_posterior(mean, cov, tables, enc, fov.fovea)
    finite = np.isfinite(ref)
    np.testing.assert_allclose(got.ravel()[finite], ref[finite], rtol=1e-9, atol=1e-9)
    ref2 = np.array(robotics_fovea(tables, enc, mean, cov, fov.fovea))
    np.testing.assert_allclose(ref2[finite], ref[finite], rtol=1e-6, atol=1e-6)
    agreement = check_step(fov, obs, delta, motion)
    # the same step beside a wall: the first sampled free pose where at least two object
    # whiskers touch, so that the contact terms (Gaussian + outlier mixture) are evaluated
    cand = tables.sample_free(4000, np.random.default_rng(seed + 1))
    touching = np.isfinite(tables.expected(cand)[1]).sum(axis=1) >= 2
    wall_pose = cand[int(np.argmax(touching))]
    wall_obs = observation(tables, wall_pose, rng)
    fov_wall = make_filter("foveal", tables, motion).reset(seed, pose=wall_pose, cov=start_cov)
    wall_enc = tables.encode(wall_obs)
    wall_mean, wall_cov = fov_wall.estimate()
    agreement_wall = check_step(fov_wall, wall_obs, delta, motion)
    use = {"open": contact_use(tables, enc, poses),
           "wall": contact_use(tables, wall_enc,
                               fovea_posterior(wall_mean, wall_cov, tables, wall_enc,
                                               fov_wall.fovea)[1])}

    def fov_step(f, o, m, c):
        def step():
            f.predict(delta)
            f.update(o)
            f.mean_, f.cov_ = m, c  # stay put: every step evaluates the same fovea
        return step

    fns = {
        "foveal_step": (fov_step(fov, obs, mean, cov), steps),
        "fovea_posterior": (lambda: fovea_posterior(mean, cov, tables, enc, fov.fovea), steps),
        "python_loop": (lambda: loop_fovea(tables, enc, mean, cov, fov.fovea), 2),
        "robotics_loop": (lambda: robotics_fovea(tables, enc, mean, cov, fov.fovea), 1),
        "python_step_loop": (
            lambda: loop_step(tables, enc, mean, cov, delta, motion, fov.fovea), 2),
        "robotics_step_loop": (
            lambda: robotics_step(tables, enc, mean, cov, delta, motion, fov.fovea), 1),
        "foveal_step_wall": (fov_step(fov_wall, wall_obs, wall_mean, wall_cov), steps),
        "python_step_loop_wall": (lambda: loop_step(tables, wall_enc, wall_mean, wall_cov, delta,
                                                    motion, fov_wall.fovea), 2),
        "robotics_step_loop_wall": (lambda: robotics_step(
            tables, wall_enc, wall_mean, wall_cov, delta, motion, fov_wall.fovea), 1),
        "particle_step": (lambda: (pf.predict(delta), pf.update(obs)), steps),
        "grid_step": (lambda: (grid.predict(delta), grid.update(obs)), max(3, steps // 50)),
        "grid_estimate": (grid.estimate, max(3, steps // 50)),
    }
    times = timed(fns, repeats)
    res = {k: {"best_ms": min(v) * 1e3, "median_ms": statistics.median(v) * 1e3}
           for k, v in times.items()}
    n_cell_obs = fov.fovea.n_cells**3 * 6
    best = {k: v["best_ms"] for k, v in res.items()}
    ratio_step = best["robotics_step_loop"] / best["foveal_step"]
    return {
        "tables": {"shape": list(tables.shape), "cell_m": tables.cell_m, "build_s": build_s,
                   "free_fraction": float(tables.free.mean())},
        "timings_ms": res,
        "cell_observations_per_step": n_cell_obs,
        "contact_terms": use,
        "wall_pose": wall_pose.tolist(),
        "ns_per_cell_observation": {k: best[k] * 1e6 / n_cell_obs
                                    for k in ("foveal_step", "fovea_posterior", "python_loop",
                                              "robotics_loop", "python_step_loop",
                                              "robotics_step_loop", "foveal_step_wall",
                                              "python_step_loop_wall",
                                              "robotics_step_loop_wall")},
        "ratios": {
            "step": {"robotics": ratio_step,
                     "lean": best["python_step_loop"] / best["foveal_step"]},
            "posterior": {"robotics": best["robotics_loop"] / best["fovea_posterior"],
                          "lean": best["python_loop"] / best["fovea_posterior"]},
            "step_wall": {"robotics": best["robotics_step_loop_wall"] / best["foveal_step_wall"],
                          "lean": best["python_step_loop_wall"] / best["foveal_step_wall"]},
        },
        "agreement_with_foveal_step": agreement,
        "agreement_with_foveal_step_wall": agreement_wall,
        "goals": {
            "foveal_step_ms": [best["foveal_step"], best["foveal_step"] <= GOALS["foveal_step_ms"]],
            "ratio_per_cell_observation": [ratio_step,
                                           ratio_step >= GOALS["ratio_per_cell_observation"]],
            "particle_step_ms": [best["particle_step"],
                                 best["particle_step"] <= GOALS["particle_step_ms"]],
            "grid_step_ms": [best["grid_step"], best["grid_step"] <= GOALS["grid_step_ms"]],
        },
    }


def render_markdown(report: dict) -> str:
    r, s = report["results"], report["settings"]
    t = r["timings_ms"]
    lines = [
        "# Tactile localisation filters: time per step",
        "",
        f"Command: `{report['command']}`  ",
        f"Date (UTC): {report['date_utc']}; whole run {s['wall_time_s']} s",
        "",
        f"Tables {' × '.join(map(str, r['tables']['shape']))} (headings × y × x, "
        f"{r['tables']['cell_m'] * 100:g} cm cells), built in {r['tables']['build_s']:.2f} s. "
        f"Each figure is the **best of {s['repeats']}** runs (`time.perf_counter`); medians in "
        "`localization.json`.",
        "",
        "| what | best, ms | median, ms |",
        "|---|---:|---:|",
    ]
    labels = {
        "foveal_step": "foveal step, feeler (predict + update, 1331 cells, 6 observations)",
        "robotics_step_loop": "whole step as a per-cell Python loop, PythonRobotics style",
        "python_step_loop": "whole step as a per-cell Python loop, lean",
        "fovea_posterior": "fovea posterior alone, feeler (compiled)",
        "robotics_loop": "posterior alone as a per-cell Python loop, PythonRobotics style",
        "python_loop": "posterior alone as a per-cell Python loop, lean",
        "foveal_step_wall": "foveal step beside a wall, feeler",
        "robotics_step_loop_wall": "whole step beside a wall, PythonRobotics-style loop",
        "python_step_loop_wall": "whole step beside a wall, lean loop",
        "particle_step": "particle filter step, 1000 particles",
        "grid_step": "histogram filter step, 2 cm × 64 headings",
        "grid_estimate": "histogram filter estimate",
    }
    for k, label in labels.items():
        lines.append(f"| {label} | {t[k]['best_ms']:.3f} | {t[k]['median_ms']:.3f} |")
    ns, q, use = r["ns_per_cell_observation"], r["ratios"], r["contact_terms"]
    agree = [*r["agreement_with_foveal_step"].values(),
             *r["agreement_with_foveal_step_wall"].values()]
    lines += [
        "",
        "What each ratio compares (per cell-observation, "
        f"{r['cell_observations_per_step']} per foveal step):",
        "",
        "- **whole step vs whole-step loop** (the goal): feeler's `FovealFilter.predict` + "
        "`update` against a plain Python loop doing the same step's maths -- the prediction "
        "(`propagate_gaussian`), then per cell the prior's quadratic form and the six "
        "observation terms, then the normalisation, the mode, the spread about the mode and "
        "the quantisation covariance (the prior alone on the grid, weighted per cell). "
        f"PythonRobotics style ({ns['robotics_step_loop']:.0f} ns; numpy scalars, "
        "`scipy.stats.norm.pdf` per contact term, `np.exp` and `np.outer` per cell): "
        f"**{q['step']['robotics']:.0f}×**; lean loop ({ns['python_step_loop']:.0f} ns; "
        f"`math` on Python floats): {q['step']['lean']:.0f}×. feeler's step: "
        f"{ns['foveal_step']:.1f} ns.",
        "- **posterior vs posterior loop**: `fovea_posterior` (compiled) against the same "
        "loops stopped after the per-cell log posterior: PythonRobotics style "
        f"({ns['robotics_loop']:.0f} ns) {q['posterior']['robotics']:.0f}×, lean "
        f"({ns['python_loop']:.0f} ns) {q['posterior']['lean']:.0f}×; feeler "
        f"{ns['fovea_posterior']:.1f} ns.",
        "- **the same beside a wall** (not the goal; the contact model at work): the whole "
        f"step at {', '.join(f'{v:.2f}' for v in r['wall_pose'])} (x_m, y_m, θ_rad), where "
        f"{use['wall']['contacts_reported']} object whiskers report a contact: PythonRobotics "
        f"style ({ns['robotics_step_loop_wall']:.0f} ns) {q['step_wall']['robotics']:.0f}×, "
        f"lean ({ns['python_step_loop_wall']:.0f} ns) {q['step_wall']['lean']:.0f}×; feeler "
        f"{ns['foveal_step_wall']:.1f} ns.",
        "",
        "Only the object-whisker terms pairing a reported contact with an expected one have a "
        "Gaussian (`norm.pdf` in the PythonRobotics-style loop, exp + log in the others): of "
        f"the step's {use['open']['object_terms']} object-whisker terms, "
        f"{use['open']['matched_contact_terms']} in the goal's observation (it reports "
        f"{use['open']['contacts_reported']} contacts) and "
        f"{use['wall']['matched_contact_terms']} beside the wall.",
        "",
        "The loops' results are checked against feeler's before timing: the whole-step loops "
        "give the filter's mode (largest difference "
        f"{max(a['mode_max_abs_diff'] for a in agree):.1g}), its covariance "
        f"({max(a['cov_max_rel_diff'] for a in agree):.1g} of its largest entry) and "
        "its log posterior per cell (largest difference "
        f"{max(a['logpost_max_abs_diff'] for a in agree):.1g}), in both places.",
        "",
        "## Goals",
        "",
    ]
    units = {"foveal_step_ms": "ms", "ratio_per_cell_observation": "×", "particle_step_ms": "ms",
             "grid_step_ms": "ms"}
    for k, (value, ok) in r["goals"].items():
        cmp = "≥" if k.startswith("ratio") else "≤"
        lines.append(f"- {k}: {value:.3g} {units[k]} (goal {cmp} {GOALS[k]:g}) — "
                     f"{'met' if ok else '**missed**'}")
    lines += ["", "## Machine", ""]
    lines += _common.machine_lines(report["machine"], " (the machine is shared: a high load "
                                   "slows every figure)")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; 0 if every goal holds, 1 if not."""
    parser = argparse.ArgumentParser(prog="benchmarks/localization.py",
                                     description="Time per step of the localisation filters.")
    parser.add_argument("--quick", action="store_true",
                        help="few steps and 2 repeats; writes files only if --out is given")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for localization.md/.json (default benchmarks/results)")
    parser.add_argument("--repeats", type=int, default=None, help="timed runs per method (7)")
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
    _common.publish(report, render_markdown, stem="localization", out=out,
                    load_start=load_start, t0=t0)
    missed = [k for k, (_, ok) in results["goals"].items() if not ok]
    if missed:
        logger.warning("goals missed: %s", ", ".join(missed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
