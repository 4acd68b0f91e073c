"""The README's result blocks, rendered from the committed records in ``docs/results/``.

A block sits between ``<!-- results:NAME -->`` and ``<!-- /results:NAME -->`` in
``README.md``; :func:`render_readme` replaces each block's body by :data:`RENDERERS` ``[NAME]``
applied to the records. :func:`stale_blocks` names the blocks whose text differs from what
the records give — the test that keeps README numbers honest.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["RENDERERS", "render_readme", "stale_blocks"]

_BLOCK = re.compile(r"(<!-- results:(?P<name>[\w-]+) -->)(?P<body>.*?)(<!-- /results:(?P=name) -->)",
                    re.DOTALL)

_METHOD_LABELS = {
    "windowless": "windowless",
    "windowless-linear": "windowless-linear (logistic)",
    "windowless-knn": "windowless-knn (nearest prototypes)",
    "windowless-hmm": "windowless-hmm (HMM started at the windowless states)",
    "gmm": "EM-GMM",
    "kmeans": "k-means",
    "hmm": "Gaussian HMM (EM)",
    "window": "window-based",
}


def _load(root: Path, rel: str) -> dict[str, Any] | None:
    p = root / rel
    return json.loads(p.read_text()) if p.is_file() else None


def _pct(mean: float, std: float | None = None, digits: int = 1) -> str:
    s = f"{100 * mean:.{digits}f}"
    if std is not None and round(100 * std, digits) > 0:
        s += f" ± {100 * std:.{digits}f}"
    return s


def _bold_best(cells: list[str], values: list[float | None]) -> list[str]:
    finite = [v for v in values if v is not None]
    if not finite:
        return cells
    best = max(round(v, 3) for v in finite)
    return [f"**{c}**" if v is not None and round(v, 3) == best else c
            for c, v in zip(cells, values, strict=True)]


def clustering(root: Path) -> str:
    sets = [("synthetic-textured", "synthetic-textured"),
            ("synthetic-switching", "synthetic-switching"),
            ("borealtc_all", "BorealTC, 5 terrains"), ("borealtc_ice_snow", "BorealTC, ICE/SNOW")]
    cols: list[list[str]] = []
    vals: list[list[float | None]] = []
    for tag, _ in sets:
        c, v = [], []
        for m in _METHOD_LABELS:
            d = _load(root, f"docs/results/clustering/{tag}_{m}.json")
            c.append("—" if d is None else _pct(d["accuracy"], d.get("accuracy_std")))
            v.append(None if d is None else d["accuracy"])
        cols.append(_bold_best(c, v))
        vals.append(v)
    lines = ["| method | " + " | ".join(label for _, label in sets) + " |",
             "|---|" + "---:|" * len(sets)]
    for i, m in enumerate(_METHOD_LABELS):
        lines.append(f"| {_METHOD_LABELS[m]} | " + " | ".join(col[i] for col in cols) + " |")
    return "\n".join(lines)


def borealtc(root: Path) -> str:
    lines = ["| channels | features | by run (honest) | random split of windows (paper protocol) |",
             "|---|---|---:|---:|"]
    for tag, label in (("imu", "IMU (`wx,wy,wz,ax,ay,az`)"),
                       ("imu_pro", "IMU + wheel service (`+curL,curR,velL,velR`)")):
        rows = []
        for feat in ("paper8", "rich"):
            cells, means = [], []
            for proto in ("runs", "paper"):
                d = _load(root, f"docs/results/borealtc/{tag}_{feat}_{proto}.json")
                cells.append("—" if d is None else
                             _pct(d["accuracy_mean"], d["accuracy_std"]) + " %")
                means.append(None if d is None else d["accuracy_mean"])
            rows.append((feat, cells, means))
        for j in range(2):
            best = _bold_best([r[1][j] for r in rows], [r[2][j] for r in rows])
            for r, b in zip(rows, best, strict=True):
                r[1][j] = b
        for feat, cells, _ in rows:
            lines.append(f"| {label} | `{feat}` | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def table2(root: Path) -> str:
    d = _load(root, "docs/results/table2/table2.json")
    if d is None:
        return "(no record: run `make results`)"
    lines = ["| surfaces | training | method | success | early false | missed | paper |",
             "|---|---:|---|---:|---:|---:|---:|"]
    for r in d["rows"]:
        lines.append(
            f"| {' / '.join(r['pair'])} | {r['train_s']:g} s | {r['method']} | "
            f"{r['successes']}/{r['n_trials']} = {100 * r['success_rate']:.0f} % | "
            f"{r['early_false']} | {r['missed']} | {100 * r['paper_success_rate']:.0f} % |")
    return "\n".join(lines)


def table2_ablation(root: Path) -> str:
    """The windowless rows of Table II with the refit and the retraced return taken away."""
    runs = [("retraced, refitted (Table II above)", "table2.json"),
            ("retraced, not refitted", "windowless_no_refit.json"),
            ("fresh ground, not refitted", "windowless_fresh_no_refit.json")]
    recs = [(label, _load(root, f"docs/results/table2/{name}")) for label, name in runs]
    if any(d is None for _, d in recs):
        return "(no record: run `make results`)"
    pairs = [r["pair"] for r in recs[0][1]["rows"] if r["method"] == "windowless"]
    lines = ["| windowless: return, Gaussians | " + " | ".join(
        f"{' / '.join(p)}" for p in pairs) + " |", "|---|" + "---:|" * len(pairs)]
    for label, d in recs:
        rows = {tuple(r["pair"]): r for r in d["rows"] if r["method"] == "windowless"}
        lines.append(f"| {label} | " + " | ".join(
            f"{100 * rows[tuple(p)]['success_rate']:.0f} %" for p in pairs) + " |")
    lines.append("| paper | " + " | ".join(
        f"{100 * r['paper_success_rate']:.0f} %" for r in recs[0][1]["rows"]
        if r["method"] == "windowless") + " |")
    return "\n".join(lines)


_PROTOCOL_LABELS = {"paper": "paper protocol", "runs": "by run"}


def table1(root: Path) -> str:
    d = _load(root, "docs/results/table1/table1.json")
    if d is None:
        return "(no record: run `make results`)"
    short, long_ = (f"{w:g}s" for w in (d["windows_s"][0], d["windows_s"][-1]))
    ws, wl = short[:-1] + " s", long_[:-1] + " s"
    head, rule = ["seed"], ["---:"]
    for proto in d["protocols"]:
        label = _PROTOCOL_LABELS.get(proto, proto)
        head += [f"{ws}, {label}", f"{wl}, {label}", f"{wl} − {ws}"]
        rule += ["---:"] * 3
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(rule) + "|"]
    for i, row in enumerate(d["per_seed"]):
        cells = [str(row["seed"])]
        for proto in d["protocols"]:
            c = row["cells"]
            cells += [_pct(c[f"{short}/{proto}"]["accuracy_mean"]),
                      _pct(c[f"{long_}/{proto}"]["accuracy_mean"]),
                      f"{100 * d['summary'][proto]['gain'][i]:+.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    for name, key in (("mean", "accuracy_mean"), ("min", "accuracy_min")):
        cells = [name]
        for proto in d["protocols"]:
            sm = d["summary"][proto]
            gain = sm["gain_mean"] if key == "accuracy_mean" else sm["gain_min"]
            cells += [_pct(sm[key][short]), _pct(sm[key][long_]), f"{100 * gain:+.1f}"]
        lines.append("| " + " | ".join(f"**{c}**" if name == "mean" else c for c in cells) + " |")
    paper = d["paper_accuracy"]
    if short in paper and long_ in paper:
        cells = ["paper"]
        for proto in d["protocols"]:
            cells += ([_pct(paper[short]), _pct(paper[long_]),
                       f"{100 * (paper[long_] - paper[short]):+.1f}"] if proto == "paper"
                      else ["—"] * 3)
        lines.append("| " + " | ".join(cells) + " |")
    verdicts = [f"{_PROTOCOL_LABELS.get(p, p)}: "
                f"{'yes' if d['summary'][p]['longer_wins_every_seed'] else '**no**'}"
                for p in d["protocols"]]
    cfg = d["config"]
    lines += ["", f"Accuracy %, mean of {cfg['n_splits']} splits per cell, "
              f"{cfg['seconds_per_class']:g} s per surface in {cfg['runs_per_class']} runs; "
              f"the min row is the lowest over the seeds (the gain's: the smallest gain). "
              f"{wl} beats {ws} for every seed — {'; '.join(verdicts)}."]
    return "\n".join(lines)


def speed_sweep(root: Path) -> str:
    d = _load(root, "docs/results/speed_sweep/speed_sweep.json")
    if d is None:
        return "(no record: run `make results`)"
    speeds = [f"{v:g} m/s" for v in d["speeds_mps"]]
    lines = ["| trained at ↓, tested at → | " + " | ".join(speeds) + " |",
             "|---|" + "---:|" * len(speeds)]
    for i, (v, row) in enumerate(zip(speeds, d["accuracy"], strict=True)):
        cells = [f"**{_pct(a)}**" if i == j else _pct(a) for j, a in enumerate(row)]
        lines.append(f"| {v} | " + " | ".join(cells) + " |")
    cfg = d["config"]
    lines += ["", f"Accuracy %, mean of {cfg['n_splits']} splits, {cfg['test_runs']} of "
              f"{cfg['runs_per_class']} runs per surface held out, {cfg['seconds_per_class']:g} s "
              f"per surface and speed, {cfg['window_s']:g} s windows, the {cfg['rig']} rig; "
              "bold: tested at the training speed."]
    return "\n".join(lines)


def contour(root: Path) -> str:
    d = _load(root, "docs/results/contour/contour1000.json")
    if d is None:
        return "(no record: run `make results`)"
    ccw = d.get("setup", {}).get("track_direction", "counter-clockwise") == "counter-clockwise"
    inner, outer = ("left", "right") if ccw else ("right", "left")
    lost = f"lost ({d['lost_reason']})" if d["lost"] else "never lost"
    return (
        f"{d['loops']} loops, {lost}; the {inner} sensor (inside of most curves) on the track "
        f"{100 * d[f'{inner}_on_track']:.1f} % of the time, the {outer} one (outside) "
        f"{100 * d[f'{outer}_on_track']:.1f} %; {d['realtime_factor']:.0f}× real time"
    )


def distance(root: Path) -> str:
    line = _load(root, "docs/results/distance/line.json")
    mech = _load(root, "docs/results/distance/mechanics.json")
    if line is None or mech is None:
        return "(no record: run `make results`)"
    return (f"{line['combined']:.2f} mm with the paper's line and {mech['combined']:.2f} mm "
            f"with the beam-mechanics model (combined standard error on held-out contacts; "
            f"the paper: {line['paper_std_error_mm']['combined']:.2f} mm)")


def distance_laws(root: Path) -> str:
    d = _load(root, "docs/results/distance/cross_law.json")
    if d is None:
        return "(no record: run `make results`)"
    laws = d["laws"]
    lines = ["", f"| model, trained on | {' | '.join(f'tested on {t}' for t in laws)} |",
             "|---|" + "---:|" * len(laws)]
    for model, by_train in d["cells"].items():
        for train in laws:
            cells = [f"{by_train[train][test]['mae_mm']:.2f}" for test in laws]
            lines.append(f"| {model}, {train} | {' | '.join(cells)} |")
    near = [r for r, mm in zip(d["peak_ratio_by_distance"], d["test_distances_mm"], strict=True)
            if mm <= 130.0]
    lines += ["", f"Mean absolute error, mm, on {d['n_test']} held-out contacts (each whisker's "
              f"own fit), sweep {d['sweep_rad']} rad. Up to 130 mm the elastica's peak is within "
              f"{100 * (1 - min(near)):.1f} % of the cantilever's; "
              f"{100 * d['lost_contacts']['train']:.1f} % of the elastica's training contacts "
              f"and {100 * d['lost_contacts']['test']:.1f} % of its test contacts slip off the "
              "tip.", ""]
    return "\n".join(lines)


def localization(root: Path) -> str:
    import statistics

    def rec(obs: str, start: str, f: str) -> dict[str, Any] | None:
        return _load(root, f"docs/results/localization/{obs}_{start}_{f}.json")

    def track(d: dict[str, Any] | None) -> str:
        if d is None:
            return "—"
        return f"{d['median_error_m']:.3f} / {statistics.median(d['final_error_m']):.3f}"

    def conv(d: dict[str, Any] | None) -> str:
        return "—" if d is None else (f"{100 * d['converged_fraction']:.0f} % "
                                      f"({d['runs']} runs)")

    lines = ["| filter | tracked: median / final (fast) | tracked: median / final (full) | "
             "global: converged (fast) | kidnapped: converged (fast) |",
             "|---|---:|---:|---:|---:|"]
    odo = rec("fast", "tracked", "odometry")
    odo_full = rec("full", "tracked", "particle")
    if odo is not None:
        full = "—" if odo_full is None else (
            f"{odo_full['odometry_median_error_m']:.3f} / "
            f"{statistics.median(odo_full['odometry_final_error_m']):.3f}")
        lines.append(f"| dead reckoning | {odo['odometry_median_error_m']:.3f} / "
                     f"{statistics.median(odo['odometry_final_error_m']):.3f} | {full} | — | — |")
    for f, label in (("foveal", "foveal (fovea scaled to 3 prior σ)"),
                     ("foveal_fixed", "foveal, the paper's fixed fovea"), ("multi", "multi"),
                     ("particle", "particle"), ("grid", "grid (4 cm × 32 headings)"),
                     ("ekf", "ekf")):
        lines.append(f"| {label} | {track(rec('fast', 'tracked', f))} | "
                     f"{track(rec('full', 'tracked', f))} | {conv(rec('fast', 'global', f))} | "
                     f"{conv(rec('fast', 'kidnapped', f))} |")
    return "\n".join(lines)


def slam(root: Path) -> str:
    import statistics

    lines = ["| observations, known | runs × s | map accuracy: free / crossed tiles | map log "
             "loss (nats) | median error (m) | known map (m) | dead reckoning (m) | final < "
             "dead reckoning | lost (final > 0.15 m) |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    recs = {}
    for obs, known in (("fast", "obstacles"), ("full", "obstacles"), ("fast", "walls")):
        d = _load(root, f"docs/results/slam/{obs}_{known}.json")
        if d is None:
            continue
        recs[obs, known] = d
        lines.append(
            f"| {obs}, {'walls + obstacles' if known == 'obstacles' else 'walls only'} | "
            f"{d['runs']} × {d['seconds']:g} | {d['map_accuracy_median']:.2f} / "
            f"{d['map_accuracy_crossed_median']:.2f} | {d['map_log_loss_median']:.2f} | "
            f"{d['median_error_m']:.3f} | {d['known_map_median_error_m']:.3f} | "
            f"{d['odometry_median_error_m']:.3f} | "
            f"{100 * d['better_than_odometry_fraction']:.0f} % | "
            f"{sum(e > 0.15 for e in d['final_error_m'])} of {d['runs']} |")
    if not recs:
        return "(no record: run `feeler results --only slam`)"
    notes = []
    fast, full = recs.get(("fast", "obstacles")), recs.get(("full", "obstacles"))
    if fast is not None and full is not None:
        k = full["runs"]
        same = statistics.median(fast["map_accuracy"][:k])
        notes.append(f"On the same {k} seeds the full chain's median map accuracy is "
                     f"{full['map_accuracy_median']:.2f} against the fast mode's {same:.2f} "
                     f"(difference {full['map_accuracy_median'] - same:+.2f}).")
    for (obs, known), d in recs.items():
        worse = [(e, o) for e, o in zip(d["final_error_m"], d["odometry_final_error_m"],
                                        strict=True) if e >= o]
        if worse:
            notes.append(f"{obs}, {known} known: dead reckoning ends closer in "
                         f"{len(worse)} run(s) (SLAM / dead reckoning final: "
                         + ", ".join(f"{e:.3f} / {o:.3f} m" for e, o in worse) + ").")
    b = _load(root, "benchmarks/results/slam.json")
    if b is not None:
        t = b["results"]["timings_ms"]
        value, ok = b["results"]["goals"]["slam_step_ms_100"]
        notes.append(f"SLAM step, 100 particles: {value:.2f} ms (goal ≤ "
                     f"{b['settings']['goals']['slam_step_ms_100']:g} ms, "
                     f"{'met' if ok else '**missed**'}; 1000 particles "
                     f"{t['slam_1000']['best_ms']:.2f} ms; `python benchmarks/slam.py`, load "
                     f"{b['machine'].get('load_average_1min_start') or 0:.1f}).")
    return "\n".join(lines) + ("\n\n" + " ".join(notes) if notes else "")


_DATA_LABELS = {
    "borealtc-imu": "BorealTC IMU, 1.7 s",
    "borealtc-imu+wheel": "BorealTC IMU + wheel, 1.7 s",
    "rod-synth-4kHz": "synthetic rod, 4 kHz, 1 s",
    "rod-synth-4kHz-4s": "synthetic rod, 4 kHz, 4 s",
    "whisker-synth-2kHz": "synthetic whisker, 2 kHz, 0.5 s",
    "rod-synth-20-classes": "synthetic rod, 10 surfaces × 2 speeds (20 classes), 1 s",
}


def accuracy(root: Path) -> str:
    d = _load(root, "benchmarks/results/accuracy.json")
    if d is None:
        return "(no record: run `python benchmarks/accuracy.py`)"
    st = d.get("settings", {})
    seed = st.get("split_seed", st.get("seed"))
    chosen = st.get("selection_split_seeds")
    lines = [f"`{st.get('command', 'python benchmarks/accuracy.py')}`: {st.get('n_splits')} "
             f"splits, split seed {seed}"
             + (f" (the feeler model's settings were chosen on split seeds {chosen})."
                if chosen else "."), "",
             "| data | model | features | accuracy % | worst split % | fit s | "
             "predict µs/window |",
             "|---|---|---|---:|---:|---:|---:|"]
    last = None
    for r in d["rows"]:
        label = _DATA_LABELS.get(r["data"], r["data"]) if r["data"] != last else ""
        last = r["data"]
        lines.append(f"| {label} | {r['model']} | {r.get('features') or '–'} | "
                     f"{_pct(r['accuracy_mean'], r['accuracy_std'])} | "
                     f"{100 * min(r['accuracies']):.1f} | "
                     f"{r['fit_seconds_mean']:.1f} | {r['predict_us_per_window']:.0f} |")
    test_size = float(st.get("test_size", 0.3))
    lines += ["", "| data | feeler − MiniRocket, points | splits feeler wins | fit time, "
              "feeler / MiniRocket | predict time per window, feeler / MiniRocket | "
              f"fit + predict of {100 * test_size:.0f} % of the windows, feeler / MiniRocket |",
              "|---|---:|---:|---:|---:|---:|"]
    by = {(r["data"], r["model"]): r for r in d["rows"]}

    def cost(r):  # one split's fit, then predicting its share of held-out windows, s
        return r["fit_seconds_mean"] + 1e-6 * r["predict_us_per_window"] * test_size * r[
            "n_windows"]

    for data in dict.fromkeys(r["data"] for r in d["rows"]):
        f, m = by.get((data, "feeler")), by.get((data, "minirocket"))
        if f is None or m is None:
            continue
        wins = sum(a > b for a, b in zip(f["accuracies"], m["accuracies"], strict=True))
        lines.append(
            f"| {_DATA_LABELS.get(data, data)} | "
            f"{100 * (f['accuracy_mean'] - m['accuracy_mean']):+.1f} | "
            f"{wins} of {len(f['accuracies'])} | "
            f"1/{m['fit_seconds_mean'] / f['fit_seconds_mean']:.1f} | "
            f"1/{m['predict_us_per_window'] / f['predict_us_per_window']:.1f} | "
            f"1/{cost(m) / cost(f):.1f} |")
    lines += ["", "| data (feeler model) | per window % | smoothed % | switch latency, windows "
              "(unsmoothed) |", "|---|---:|---:|---:|"]
    for r in d.get("smoothing_rows", []):
        sm = r["smoothing"]
        lines.append(
            f"| {_DATA_LABELS.get(r['data'], r['data'])} | "
            f"{_pct(r['accuracy_mean'], r['accuracy_std'])} | "
            f"{_pct(sm['smoothed_accuracy_mean'], sm['smoothed_accuracy_std'])} | "
            f"{sm['switch_latency_windows']:.2f} ({sm['switch_latency_windows_unsmoothed']:.2f});"
            f" {sm['switch_changes']} changes, {sm['switch_missed']} missed |")
    return "\n".join(lines)


_SWITCHING_LABELS = {
    "windowless": "windowless",
    "windowless-hmm": "windowless-hmm",
    "windowless-hmm:transitions": "w-hmm, transitions only",
    "windowless-hmm:full": "w-hmm, full Baum–Welch",
    "gmm": "EM-GMM",
    "hmm": "Gaussian HMM",
    "window": "window-based",
}


def switching(root: Path) -> str:
    """The switching benchmark: every pair of the rod's surfaces, each method and the ceiling."""
    d = _load(root, "docs/results/switching/switching.json")
    if d is None:
        return "(no record: run `make results`)"
    vs = d["variants"]
    rec = d["recommended"]
    lines = ["| pair | supervised ceiling | " + " | ".join(
        _SWITCHING_LABELS.get(v, v) for v in vs) + " |", "|---|---:|" + "---:|" * len(vs)]
    for p in d["pairs"]:
        acc = [p["accuracy"][v] for v in vs]
        cells = _bold_best(["—" if a is None else _pct(a) for a in acc], acc)
        lines.append(f"| {' / '.join(p['pair'])} | {_pct(p['ceiling'])} | "
                     + " | ".join(cells) + " |")
    means = [d["mean_accuracy"][v] for v in vs]
    lines.append("| **mean** | " + _pct(d["mean_ceiling"]) + " | " + " | ".join(
        _bold_best([_pct(a) for a in means], means)) + " |")
    for w, row in d["by_window"].items():
        lines.append(f"| mean, {w} s windows | {_pct(row['ceiling'])} | "
                     + " | ".join(_pct(row[v]) for v in vs) + " |")
    g = d["goals"]
    cfg = d["config"]
    low = g["below_0.6_with_ceiling_0.9"]
    lines += ["", f"Accuracy %, best label permutation, mean of {len(cfg['seeds'])} seeds "
              f"({', '.join(str(s) for s in cfg['seeds'])}) × {len(cfg['windows_s'])} window "
              f"lengths ({', '.join(f'{w:g}' for w in cfg['windows_s'])} s); {cfg['n_stays']} "
              f"stays of {cfg['stay_s'][0]:g}–{cfg['stay_s'][1]:g} s per drive; bold: best "
              f"method of the row. Goals for `{rec}`: beats EM-GMM and the HMM on "
              f"{100 * g['recommended_beats_gmm_and_hmm']:.0f} % of pairs (goal ≥ 80 %); "
              f"windowless-hmm ≥ windowless on {100 * g['hmm_refinement_keeps_windowless']:.0f} "
              f"% (goal ≥ 80 %); below 60 % where the ceiling is ≥ 90 %: "
              + (", ".join(" / ".join(p) for p in low) if low else "none") + "."]
    return "\n".join(lines)


def localization_speed(root: Path) -> str:
    d = _load(root, "benchmarks/results/localization.json")
    if d is None:
        return "(no record: run `python benchmarks/localization.py`)"
    r, goal = d["results"], d["settings"]["goals"]
    t = r["timings_ms"]
    ok = {k: "met" if v[1] else "**missed**" for k, v in r["goals"].items()}
    return "\n".join([
        "| step | time | goal |", "|---|---:|---:|",
        f"| foveal step (1331 cells, 6 observations) | {1e3 * t['foveal_step']['best_ms']:.0f} µs "
        f"| ≤ {1e3 * goal['foveal_step_ms']:g} µs ({ok['foveal_step_ms']}) |",
        f"| foveal step vs a per-cell Python loop of the whole step (PythonRobotics style) | "
        f"{r['ratios']['step']['robotics']:.0f}× faster (lean Python loop: "
        f"{r['ratios']['step']['lean']:.0f}×) | ≥ {goal['ratio_per_cell_observation']:g}× "
        f"({ok['ratio_per_cell_observation']}) |",
        f"| particle filter step, 1000 particles | {t['particle_step']['best_ms']:.2f} ms | "
        f"≤ {goal['particle_step_ms']:g} ms ({ok['particle_step_ms']}) |",
        f"| histogram filter step, 2 cm × 64 headings | {t['grid_step']['best_ms']:.1f} ms | "
        f"≤ {goal['grid_step_ms']:g} ms ({ok['grid_step_ms']}) |",
    ])


def runtime_speed(root: Path) -> str:
    d = _load(root, "benchmarks/results/runtime.json")
    if d is None:
        return "(no record: run `python benchmarks/runtime.py`)"
    r, goal = d["results"], d["settings"]["goals"]
    ok = {k: "met" if v else "**missed**" for k, v in r["goals_met"].items()}
    rt, wk = r["round_trip"], r["worker"]
    return "\n".join([
        "| figure | measured | goal |", "|---|---:|---:|",
        f"| ring, one writer and two reader processes | {r['ring']['best_ns']:.0f} ns per slot, "
        f"{r['ring']['lost']} lost | ≤ {goal['ring_ns_per_slot']:g} ns, none lost "
        f"({ok['ring']}) |",
        f"| hub request/reply round trip (raw pyzmq REQ/REP; Pyro5 proxy) | "
        f"{rt['hub']['best_us']:.0f} µs ({rt['pyzmq']['best_us']:.0f}; "
        f"{rt['pyro5']['best_us']:.0f}) | ≤ {goal['hub_rtt_us']:g} µs ({ok['hub']}) |",
        f"| whisker window, naive Bayes (scikit-learn) | {wk['nb_lean']['best_us']:.1f} µs "
        f"({wk['nb_sklearn']['best_us']:.0f}) | ≤ {goal['nb_window_us']:g} µs ({ok['nb']}) |",
        f"| 1 s rod window, the paper's MLP (scikit-learn) | {wk['mlp_lean']['best_us']:.0f} µs "
        f"({wk['mlp_sklearn']['best_us']:.0f}) | ≤ {goal['mlp_window_us']:g} µs ({ok['mlp']}) |",
        *([f"| 1 s rod window, the feeler model (scikit-learn) | "
           f"{wk['feeler_lean']['best_us']:.0f} µs ({wk['feeler_sklearn']['best_us']:.0f}) | "
           f"≤ {goal['feeler_window_us']:g} µs ({ok['feeler']}) |"] if "feeler_lean" in wk else []),
    ])


def live(root: Path) -> str:
    lines = ["| run | classifications | rate | latency p50 / p99 | localizations | overruns, "
             "dropped, restarts, bad messages |", "|---|---:|---:|---:|---:|---:|"]
    for rel, label in (("s.json", "synthetic → pty robot"),
                       ("s-particle.json", "+ `--localize particle`")):
        d = _load(root, f"docs/results/live/{rel}")
        if d is None:
            continue
        loc = (f"{d['localizations']} at {d['localization_rate_hz']:.1f} Hz"
               if d.get("localizations") else "—")
        lines.append(
            f"| {label} | {d['classifications']} | {d['classification_rate_hz']:.1f} Hz | "
            f"{d['latency_ms_p50']:.1f} / {d['latency_ms_p99']:.1f} ms | {loc} | "
            f"{d['overruns']}, {d['dropped_samples']}, {d['worker_restarts']}, "
            f"{d['bad_messages']} |")
    return "\n".join(lines)


#: Block name → renderer of its body from the checkout root.
RENDERERS: dict[str, Callable[[Path], str]] = {
    "clustering": clustering,
    "borealtc": borealtc,
    "table1": table1,
    "table2": table2,
    "table2_ablation": table2_ablation,
    "speed_sweep": speed_sweep,
    "contour": contour,
    "distance": distance,
    "distance_laws": distance_laws,
    "live": live,
    "runtime_speed": runtime_speed,
    "localization_speed": localization_speed,
    "localization": localization,
    "slam": slam,
    "accuracy": accuracy,
    "switching": switching,
}


def _body(name: str, old: str, root: Path) -> str:
    text = RENDERERS[name](root)
    inline = "\n" not in old.strip("\n") and "\n" not in text
    return text if inline and not old.startswith("\n") else f"\n{text}\n"


def render_readme(text: str, root: str | Path) -> str:
    """``text`` (a README) with every known result block re-rendered from ``root``'s records."""
    root = Path(root)

    def sub(m: re.Match) -> str:
        name = m["name"]
        if name not in RENDERERS:
            return m[0]
        return m[1] + _body(name, m["body"], root) + m[4]

    return _BLOCK.sub(sub, text)


def stale_blocks(text: str, root: str | Path) -> list[str]:
    """Names of the result blocks in ``text`` whose body differs from their records."""
    root = Path(root)
    return [m["name"] for m in _BLOCK.finditer(text)
            if m["name"] in RENDERERS and m["body"] != _body(m["name"], m["body"], root)]
