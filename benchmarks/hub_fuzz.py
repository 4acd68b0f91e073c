"""The hub fuzzed at the issue's scale: 10,000 hypothesis-generated messages plus the known cases.

Not a speed benchmark: a count. The hub runs as a real child process (the supervisor's
``hub_main``) on private ``ipc://`` sockets, as in ``feeler live``. Hypothesis draws batches of
hostile messages with the test suite's own generator (``hostile_message`` of
``tests/runtime/test_hub_fuzz.py``: random msgpack values of every type, raw bytes,
well-formed messages with hostile values, non-finite and huge odometry, spoofed results,
frames over the size cap), sent alternately to the input and the query sockets until at
least ``--messages`` have gone. After every batch a well-formed client pings the hub and must
be answered. Then the known cases of the issue: two odometry increments of 1e308 rad, a
spoofed result without ``published_ns``, a bytes value on a recorded topic, 20,000 distinct
odometry consumers, three times the topic cap of 60 KB topics, 300 topics of 900 KB and two
consumer names of 600 KB (over the message cap: the transport drops them and the peer, so they
are not in ``bad_messages``), a multi-frame input.

Recorded: messages sent (hypothesis and known cases), pings answered / sent, the hub alive at
the end, its resident memory before and after (growth; goal < 50 MB), ``bad_messages`` and its
kinds, and the stats reply's size (it must fit the message cap).

Usage::

    python benchmarks/hub_fuzz.py             # writes benchmarks/results/hub_fuzz.{md,json}
    python benchmarks/hub_fuzz.py --quick     # 1,000 messages, prints only

Exit status 0 when every goal holds, 1 otherwise (results are written either way).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
# the suite's message generator (tests/runtime/test_hub_fuzz.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "runtime"))
import _common

logger = logging.getLogger("benchmarks.hub_fuzz")

GOALS = {"messages": 10_000, "rss_growth_mb": 50.0}


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError(f"no VmRSS for process {pid}")


def _known_cases(push, dealer, encode, max_topics: int) -> int:
    """The faults the issue found, sent as they were found; how many messages."""
    odo = {"topic": "odometry", "data": {"dx_m": 0, "dy_m": 0, "dtheta_rad": 1e308}}
    msgs = [encode(odo), encode(odo),
            encode({"topic": "result", "data": {"label": "x"}}),
            encode({"topic": "result", "data": {"label": b"x", "classes": [b"a"]}})]
    for m in msgs:
        push.send(m)
    n = len(msgs)
    for k in range(20_000):
        dealer.send(encode({"op": "odometry", "consumer": f"consumer-{k}"}))
    n += 20_000
    for k in range(3 * max_topics):  # more topics than the cap, each just under the size cap
        push.send(encode({"topic": f"t{k}", "data": {"blob": ["x" * 1000] * 60}}))
    n += 3 * max_topics
    time.sleep(1.0)  # (the transport drops a peer whose message exceeds the cap: these last)
    blob = "x" * 900_000
    for k in range(300):
        push.send(encode({"topic": f"big{k}", "data": {"blob": blob}}))
    n += 300
    for name in ("a" * 600_000, "b" * 600_000):
        dealer.send(encode({"op": "odometry", "consumer": name}))
    push.send_multipart([b"a", b"b", b"c"])
    return n + 3


def run(n_messages: int, seed: int) -> dict:
    import zmq
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed
    from hypothesis import strategies as st
    from test_hub_fuzz import hostile_message

    from feeler.runtime.hub import MAX_TOPICS, HubClient, encode
    from feeler.runtime.schema import MAX_MESSAGE_BYTES
    from feeler.runtime.supervisor import Supervisor

    counts = {"hypothesis_messages": 0, "batches": 0, "pings": 0, "answered": 0,
              "input": 0, "query": 0}
    with Supervisor() as sup:
        endpoints = sup.start_hub()
        ctx = zmq.Context()
        push, dealer = ctx.socket(zmq.PUSH), ctx.socket(zmq.DEALER)
        for s in (push, dealer):
            s.setsockopt(zmq.LINGER, 0)
            s.setsockopt(zmq.SNDHWM, 100_000)
        push.connect(endpoints["input"])
        dealer.connect(endpoints["query"])
        client = HubClient(endpoints, timeout_s=5.0)
        client.request("ping")
        hub_pid = sup.process("hub").pid
        rss0 = _rss_mb(hub_pid)
        bad0 = client.stats()["bad_messages"]
        t0 = time.perf_counter()

        def ping() -> None:
            counts["pings"] += 1
            try:
                counts["answered"] += bool(client.request("ping")["ok"])
            except Exception as exc:  # a ping lost is what is counted
                logger.warning("ping not answered: %s", exc)

        def send(batch, as_query):
            if counts["hypothesis_messages"] >= n_messages:
                return
            sock = dealer if as_query else push
            for raw in batch:
                sock.send(raw)
            counts["query" if as_query else "input"] += len(batch)
            counts["hypothesis_messages"] += len(batch)
            counts["batches"] += 1
            ping()
            while dealer.poll(0):
                dealer.recv_multipart()

        fuzz = given(batch=st.lists(hostile_message(), min_size=50, max_size=50),
                     as_query=st.booleans())(send)
        fuzz = settings(max_examples=2 * n_messages // 50, deadline=None, database=None,
                        phases=[Phase.generate], suppress_health_check=list(HealthCheck))(fuzz)
        k = 0
        while counts["hypothesis_messages"] < n_messages:  # reproducible: seeded per round
            hseed(seed + k)(fuzz)()
            k += 1
        fuzz_s = time.perf_counter() - t0
        known = _known_cases(push, dealer, encode, MAX_TOPICS)
        deadline = time.monotonic() + 120
        stats = client.stats()
        while time.monotonic() < deadline and "consumer-19999" not in stats["consumers"]:
            time.sleep(0.1)
            stats = client.stats()
        ping()
        while dealer.poll(0):
            dealer.recv_multipart()
        time.sleep(0.5)
        stats = client.stats()
        out = {
            **counts, "known_case_messages": known, "fuzz_seconds": round(fuzz_s, 1),
            "hub_alive": sup.process("hub").is_alive(),
            "hub_restarts": 0 if sup.process("hub").pid == hub_pid else 1,
            "rss_mb_before": round(rss0, 1), "rss_mb_after": round(_rss_mb(hub_pid), 1),
            "bad_messages": stats["bad_messages"] - bad0,
            "bad_by_kind": stats["bad_by_kind"], "consumers": len(stats["consumers"]),
            "topics": len(stats["received"]),
            "stats_reply_bytes": len(encode({"ok": True, "stats": stats})),
            "message_cap_bytes": MAX_MESSAGE_BYTES,
        }
        out["rss_growth_mb"] = round(out["rss_mb_after"] - out["rss_mb_before"], 1)
        client.close()
        ctx.destroy(linger=0)
    return out


def render(report: dict) -> str:
    r = report["results"]
    lines = [
        "# The hub fuzzed: hypothesis messages and the issue's known cases", "",
        f"Command: `{report['command']}`  ", f"Date (UTC): {report['date_utc']}", "",
        "| what | value | goal |", "|---|---:|---|",
        f"| hypothesis messages sent (input / query) | {r['hypothesis_messages']:,} "
        f"({r['input']:,} / {r['query']:,}) | ≥ {GOALS['messages']:,} |",
        f"| known-case messages sent | {r['known_case_messages']:,} | |",
        f"| well-formed pings answered | {r['answered']} / {r['pings']} | all |",
        f"| hub alive at the end, restarts | {'yes' if r['hub_alive'] else 'NO'}, "
        f"{r['hub_restarts']} | alive, 0 |",
        f"| hub resident memory before → after | {r['rss_mb_before']} → {r['rss_mb_after']} MB "
        f"(growth {r['rss_growth_mb']} MB) | growth < {GOALS['rss_growth_mb']:g} MB |",
        f"| `bad_messages` counted | {r['bad_messages']:,} | counts the refusals |",
        f"| refusals by kind | {', '.join(f'{k} {v:,}' for k, v in r['bad_by_kind'].items())} "
        "| |",
        f"| consumers, topics kept | {r['consumers']}, {r['topics']} | capped |",
        f"| stats reply | {r['stats_reply_bytes']:,} bytes | < {r['message_cap_bytes']:,} |",
        "", "Goals met: " + ", ".join(f"{k} {'yes' if v else 'NO'}"
                                      for k, v in r["goals_met"].items()),
        "", "## Machine", ""]
    lines += _common.machine_lines(report["machine"])
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/hub_fuzz.py",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--messages", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    n = args.messages or (1000 if args.quick else GOALS["messages"])
    out = _common.results_dir(args.out, args.quick)
    load_start, t0 = _common.load_average(), time.perf_counter()
    results = run(n, args.seed)
    results["goals_met"] = {
        "messages": results["hypothesis_messages"] >= GOALS["messages"],
        "hub_alive": results["hub_alive"] and results["hub_restarts"] == 0,
        "every_client_answered": results["answered"] == results["pings"],
        "memory": results["rss_growth_mb"] < GOALS["rss_growth_mb"],
        "bad_messages_counted": results["bad_messages"] > 0
        and results["bad_messages"] == sum(results["bad_by_kind"].values()),
        "stats_fit": results["stats_reply_bytes"] < results["message_cap_bytes"],
    }
    report = {
        "command": _common.command(__file__, args_list), "date_utc": _common.utc_now(),
        "settings": {"messages": n, "seed": args.seed, "goals": GOALS, "wall_time_s": None},
        "machine": _common.machine_info(), "results": results,
    }
    _common.publish(report, render, stem="hub_fuzz", out=out, load_start=load_start, t0=t0)
    return 0 if all(results["goals_met"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
