"""Benchmark the live runtime: the sample ring, the hub's round trip, a worker's window.

Measured side by side in one run:

1. **Ring throughput** — one writer process writes ``--slots`` two-channel float32 slots in
   blocks of 64 as fast as it can; two reader processes read everything with
   ``read_new``. Figure: wall time from the first write until the slower reader has every
   slot, in **ns per slot** (goal ≤ 300 ns), with the samples lost (must be 0: the ring holds
   the whole run, since an unpaced writer sharing 2 cores with its readers would lap them).
2. **Reader latency** — the writer paced like a 2 kHz whisker (20 slots every 10 ms); a reader
   polls every 0.2 ms; latency = the reader's clock when a block arrives minus the writer's
   commit stamp (µs, p50/p99).
3. **Request/reply round trip on loopback** — feeler's hub (``HubClient.request("ping")``,
   msgpack, ROUTER) beside a raw pyzmq REQ/REP echo and a Pyro5 proxy call, each server in
   its own process (goal for the hub ≤ 100 µs).
4. **Worker cost per window** — the lean single-window scorer
   (:func:`feeler.runtime.lean.compile_window_scorer`) beside scikit-learn's call on one window:
   stationary naive Bayes on a 200-sample 2-channel whisker window (goal ≤ 20 µs) and the
   paper's MLP on a 1 s (4000-sample) rod window (goal ≤ 100 µs).

Best of ``--repeats`` (medians in the JSON). Usage::

    python benchmarks/runtime.py            # writes benchmarks/results/runtime.{md,json}
    python benchmarks/runtime.py --quick    # smoke run, prints only

Exit status 0 when every goal holds, 1 otherwise (results are written either way), 2 when
Pyro5 is missing (``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import argparse
import logging
import multiprocessing as mp
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import zmq
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.runtime")

GOALS = {"ring_ns_per_slot": 300.0, "hub_rtt_us": 100.0, "nb_window_us": 20.0,
         "mlp_window_us": 100.0, "feeler_window_us": 100.0}
BLOCK = 64
N_CH = 2


# -- 1, 2: the ring --------------------------------------------------------------------------


def _ring_writer(q, go, slots, paced):
    from feeler.runtime.ring import RingWriter

    block = np.ones((N_CH, 20 if paced else BLOCK), dtype=np.float32)
    # the ring holds the whole run: the figure is the readers' and writer's copying, with no
    # sample lost (an unpaced writer on 2 cores otherwise laps readers that share its cores)
    with RingWriter(N_CH, max(slots, 1 << 16), rate_hz=2000.0) as w:
        q.put(w.name)
        go.wait()
        q.put(time.perf_counter_ns())
        n = 0
        next_t = time.monotonic()
        while n < slots:
            w.write(block)
            n += block.shape[1]
            if paced:
                next_t += 0.01
                time.sleep(max(0.0, next_t - time.monotonic()))
        time.sleep(0.5)


def _ring_reader(name, ready, out, slots, poll_s):
    from feeler.runtime.ring import RingReader

    r = RingReader(name, start="oldest", stale_s=30.0)
    ready.put(True)  # attached: the writer may start (and may finish before we read)
    got, lat = 0, []
    while got + r.lost_samples < slots:
        ch = r.read_new()
        n = ch.samples.shape[1]
        if n:
            got += n
            if poll_s:
                lat.append((time.monotonic_ns() - ch.time_ns) / 1e3)
        elif poll_s:
            time.sleep(poll_s)
    out.put({"t_end": time.perf_counter_ns(), "lost": r.lost_samples, "lat_us": lat})
    r.close()


def ring_run(slots: int, paced: bool) -> dict:
    ctx = mp.get_context("fork")
    q, ready, out, go = ctx.Queue(), ctx.Queue(), ctx.Queue(), ctx.Event()
    w = ctx.Process(target=_ring_writer, args=(q, go, slots, paced))
    w.start()
    name = q.get(timeout=30)
    readers = [ctx.Process(target=_ring_reader,
                           args=(name, ready, out, slots, 2e-4 if paced else 0))
               for _ in range(2)]
    for p in readers:
        p.start()
    for _ in readers:  # on a loaded machine a child's imports can outlast a fast writer
        ready.get(timeout=60)
    go.set()
    t0 = q.get(timeout=30)
    res = [out.get(timeout=120) for _ in readers]
    for p in [*readers, w]:
        p.join(timeout=30)
    t_end = max(r["t_end"] for r in res)
    return {"ns_per_slot": (t_end - t0) / slots, "lost": sum(r["lost"] for r in res),
            "lat_us": [v for r in res for v in r["lat_us"]]}


# -- 3: round trips --------------------------------------------------------------------------


def _hub_server(q, stop):
    from feeler.runtime.hub import Hub, HubConfig

    with Hub(HubConfig(host="127.0.0.1")) as h:  # TCP loopback, as the echo servers
        q.put(h.endpoints.as_dict())
        h.serve(stop.is_set, poll_ms=20)


def _zmq_server(q, stop):
    ctx = zmq.Context()
    s = ctx.socket(zmq.REP)
    port = s.bind_to_random_port("tcp://127.0.0.1")
    q.put(f"tcp://127.0.0.1:{port}")
    while not stop.is_set():
        if s.poll(20):
            s.send(s.recv())
    ctx.destroy(linger=0)


class Echo:
    def ping(self):
        return True


def _pyro_server(q, stop):
    import Pyro5.api

    exposed = Pyro5.api.expose(Echo)
    daemon = Pyro5.api.Daemon(host="127.0.0.1")
    uri = daemon.register(exposed)
    q.put(str(uri))
    daemon.requestLoop(lambda: not stop.is_set())
    daemon.close()


def round_trips(calls: int, repeats: int) -> dict:
    import Pyro5.api

    from feeler.runtime.hub import HubClient

    ctx = mp.get_context("fork")
    stop = ctx.Event()
    servers, addrs = [], {}
    for key, target in (("hub", _hub_server), ("pyzmq", _zmq_server), ("pyro5", _pyro_server)):
        q = ctx.Queue()
        p = ctx.Process(target=target, args=(q, stop))
        p.start()
        servers.append(p)
        addrs[key] = q.get(timeout=30)
    hub = HubClient(addrs["hub"])
    zc = zmq.Context()
    req = zc.socket(zmq.REQ)
    req.setsockopt(zmq.LINGER, 0)
    req.connect(addrs["pyzmq"])
    proxy = Pyro5.api.Proxy(addrs["pyro5"])
    proxy._pyroBind()

    def zmq_ping():
        req.send(b"ping")
        req.recv()

    fns = {"hub": lambda: hub.request("ping"), "pyzmq": zmq_ping, "pyro5": proxy.ping}
    for f in fns.values():
        for _ in range(50):
            f()
    times = {k: [] for k in fns}
    for _ in range(repeats):
        for k, f in fns.items():
            t0 = time.perf_counter()
            for _ in range(calls):
                f()
            times[k].append((time.perf_counter() - t0) / calls * 1e6)
    proxy._pyroRelease()
    hub.close()
    zc.destroy(linger=0)
    stop.set()
    for p in servers:
        p.join(timeout=10)
        if p.is_alive():
            p.kill()
    return {k: {"best_us": min(v), "median_us": statistics.median(v)} for k, v in times.items()}


# -- 4: worker cost --------------------------------------------------------------------------


def worker_costs(calls: int, repeats: int, seed: int) -> dict:
    from feeler.models import StationaryNaiveBayes, make_model
    from feeler.runtime.lean import compile_window_scorer
    from feeler.signals import make_windows
    from feeler.synth import synth_rod_dataset, synth_whisker_texture_dataset

    wh = make_windows(synth_whisker_texture_dataset(seconds_per_class=6.0, runs_per_class=2,
                                                    seed=seed), window_s=0.1)
    rod = make_windows(synth_rod_dataset(seconds_per_class=10.0, runs_per_class=2,
                                         surfaces=("grass", "carpet", "wood", "paving"),
                                         seed=seed), window_s=1.0)
    nb = StationaryNaiveBayes().fit(wh.X, wh.y)
    mlp = make_model("mlp", channels=rod.channels, random_state=seed).fit(rod.X, rod.y)
    feeler = make_model("feeler", channels=rod.channels, random_state=seed).fit(rod.X, rod.y)
    nb_lean, _ = compile_window_scorer(nb)
    mlp_lean, _ = compile_window_scorer(mlp)
    feeler_lean, kind = compile_window_scorer(feeler)
    assert kind == "feeler"
    xw = np.ascontiguousarray(wh.X[5], dtype=np.float32)  # as the ring hands it over
    xr = np.ascontiguousarray(rod.X[5], dtype=np.float32)
    np.testing.assert_allclose(nb_lean(xw), nb.predict_log_likelihood(xw[None])[0], rtol=1e-9)
    np.testing.assert_allclose(mlp_lean(xr), mlp.predict_log_proba(xr[None])[0], atol=1e-9)
    np.testing.assert_allclose(np.exp(feeler_lean(xr)), feeler.predict_proba(xr[None])[0],
                               atol=1e-12)
    fns = {
        "nb_lean": lambda: nb_lean(xw),
        "nb_sklearn": lambda: nb.predict_log_likelihood(xw[None]),
        "mlp_lean": lambda: mlp_lean(xr),
        "mlp_sklearn": lambda: mlp.predict_log_proba(xr[None]),
        "mlp_features_only": lambda: mlp.steps[0][1].transform(xr[None]),
        "feeler_lean": lambda: feeler_lean(xr),
        "feeler_sklearn": lambda: feeler.predict_proba(xr[None]),
        "feeler_features_only": lambda: feeler.steps[0][1].transform(xr[None]),
    }
    times = {k: [] for k in fns}
    with threadpool_limits(limits=1):
        for f in fns.values():
            f()
        for _ in range(repeats):
            for k, f in fns.items():
                t0 = time.perf_counter()
                for _ in range(calls):
                    f()
                times[k].append((time.perf_counter() - t0) / calls * 1e6)
    return {k: {"best_us": min(v), "median_us": statistics.median(v)} for k, v in times.items()}


# -- report ----------------------------------------------------------------------------------


def render(report: dict) -> str:
    r, s = report["results"], report["settings"]
    ring, lat, rt, wk = r["ring"], r["latency"], r["round_trip"], r["worker"]
    ok = r["goals_met"]
    mark = lambda k: "met" if ok[k] else "**missed**"  # noqa: E731
    lines = [
        "# Live runtime: ring, hub round trip, worker window", "",
        f"Command: `{report['command']}`  ",
        f"Date (UTC): {report['date_utc']}; whole run {s['wall_time_s']} s", "",
        "## Sample ring (one writer, two reader processes)", "",
        "| figure | value | goal |", "|---|---:|---:|",
        f"| ns per 2-channel float32 slot, blocks of {BLOCK}, {s['slots']:,} slots, best of "
        f"{s['ring_repeats']} | {ring['best_ns']:.1f} | ≤ {GOALS['ring_ns_per_slot']:.0f} "
        f"({mark('ring')}) |",
        f"| median ns per slot | {ring['median_ns']:.1f} | |",
        f"| samples lost by the readers | {ring['lost']} | 0 |",
        f"| reader latency p50 / p99, µs (2 kHz, 20-slot blocks, 0.2 ms poll) | "
        f"{lat['p50_us']:.0f} / {lat['p99_us']:.0f} | |", "",
        f"## Request/reply round trip on loopback ({s['calls']} calls, best of {s['repeats']})",
        "", "| method | µs per call (best) | median | ratio to feeler hub |",
        "|---|---:|---:|---:|",
    ]
    base = rt["hub"]["best_us"]
    for k, label in (("hub", "feeler hub (`HubClient.request('ping')`, msgpack, ROUTER)"),
                     ("pyzmq", "raw pyzmq REQ/REP echo"), ("pyro5", "Pyro5 proxy call")):
        lines.append(f"| {label} | {rt[k]['best_us']:.1f} | {rt[k]['median_us']:.1f} | "
                     f"{rt[k]['best_us'] / base:.2f}× |")
    lines += ["", f"Hub goal ≤ {GOALS['hub_rtt_us']:.0f} µs: {mark('hub')}.", "",
              "## Worker cost per window (one window per call, one BLAS thread)", "",
              "| window | lean path µs | scikit-learn µs | goal |", "|---|---:|---:|---:|",
              f"| whisker, 200 samples × 2 ch, naive Bayes log-likelihood | "
              f"{wk['nb_lean']['best_us']:.1f} | {wk['nb_sklearn']['best_us']:.1f} | ≤ "
              f"{GOALS['nb_window_us']:.0f} ({mark('nb')}) |",
              f"| rod, 1 s = 4000 samples, paper-8 MLP log posterior | "
              f"{wk['mlp_lean']['best_us']:.1f} | {wk['mlp_sklearn']['best_us']:.1f} | ≤ "
              f"{GOALS['mlp_window_us']:.0f} ({mark('mlp')}) |",
              f"| rod, `FeatureExtractor.transform` alone | | "
              f"{wk['mlp_features_only']['best_us']:.1f} | |",
              f"| rod, 1 s = 4000 samples, feeler model log posterior | "
              f"{wk['feeler_lean']['best_us']:.1f} | {wk['feeler_sklearn']['best_us']:.1f} | ≤ "
              f"{GOALS['feeler_window_us']:.0f} ({mark('feeler')}) |",
              f"| rod, its features (`MultibandFeatures.transform`, multiband + multiscale) "
              f"alone | | {wk['feeler_features_only']['best_us']:.1f} | |", "",
              "## Machine", ""]
    lines += _common.machine_lines(report["machine"])
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/runtime.py", description=__doc__.split(
        "\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    try:
        import Pyro5
    except ImportError:
        logger.error("Pyro5 is not installed: pip install -e '.[bench]'")
        return 2
    repeats = args.repeats or (2 if args.quick else 5)
    slots = 200_000 if args.quick else 2_000_000
    calls = 200 if args.quick else 2000
    out = _common.results_dir(args.out, args.quick)
    load_start, t0 = _common.load_average(), time.perf_counter()
    rings = [ring_run(slots, paced=False) for _ in range(repeats)]
    paced = ring_run(4000 if args.quick else 20_000, paced=True)
    rt = round_trips(calls, repeats)
    wk = worker_costs(calls, repeats, args.seed)
    ns = [x["ns_per_slot"] for x in rings]
    results = {
        "ring": {"best_ns": min(ns), "median_ns": statistics.median(ns),
                 "lost": sum(x["lost"] for x in rings)},
        "latency": {"p50_us": float(np.percentile(paced["lat_us"], 50)),
                    "p99_us": float(np.percentile(paced["lat_us"], 99)),
                    "n": len(paced["lat_us"])},
        "round_trip": rt, "worker": wk,
    }
    results["goals_met"] = {
        "ring": min(ns) <= GOALS["ring_ns_per_slot"] and results["ring"]["lost"] == 0,
        "hub": rt["hub"]["best_us"] <= GOALS["hub_rtt_us"],
        "nb": wk["nb_lean"]["best_us"] <= GOALS["nb_window_us"],
        "mlp": wk["mlp_lean"]["best_us"] <= GOALS["mlp_window_us"],
        "feeler": wk["feeler_lean"]["best_us"] <= GOALS["feeler_window_us"],
    }
    report = {
        "command": _common.command(__file__, args_list), "date_utc": _common.utc_now(),
        "settings": {"repeats": repeats, "ring_repeats": repeats, "slots": slots,
                     "calls": calls, "seed": args.seed, "goals": GOALS, "wall_time_s": None},
        "machine": _common.machine_info({"pyzmq": zmq.__version__,
                                         "Pyro5": Pyro5.__version__}),
        "results": results,
    }
    _common.publish(report, render, stem="runtime", out=out, load_start=load_start, t0=t0)
    return 0 if all(results["goals_met"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
