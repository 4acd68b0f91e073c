"""``feeler live`` end to end: real processes, loopback sockets, MCAP files."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from feeler.cli.live import SUMMARY_KEYS
from feeler.cli.main import main
from feeler.signals.mcap import read_mcap


def rings() -> set[str]:
    """Rings left behind: their writer (pid in the name) is gone. A ring with a live writer is
    a running process's, perhaps another test run's on this shared machine; the tests check
    their own runs' processes are gone before they look."""
    return {p.name for p in Path("/dev/shm").glob("feeler_ring_*")
            if not Path(f"/proc/{p.name.split('_')[2]}").exists()}


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--source", "camera"], "unknown source 'camera'"),
        (["--source", "serial:"], "unknown source"),
        (["--source", "serial:/dev/does-not-exist", "--seconds", "1"], "cannot open serial"),
        (["--source", "file:/no/such/run.wav"], "/no/such/run.wav"),
        (["--robot", "roomba"], "unknown robot 'roomba'"),
        (["--behaviour", "explore"], "needs a --robot"),
        (["--host", "0.0.0.0"], "allow_remote"),
        (["--seconds", "-1"], "--seconds must be > 0"),
        (["--localize", "kalman"], "unknown --localize filter 'kalman'"),
        (["--smooth-switch-rate", "1.5"], "smooth_switch_rate"),
    ],
)
def test_bad_input_is_a_clear_error_with_exit_status_2(argv, message, capsys):
    before = rings()
    assert main(["live", *argv]) == 2
    assert message in capsys.readouterr().err
    assert rings() <= before and not multiprocessing.active_children()


def test_a_short_run_on_the_kinematic_robot_records_and_summarises(tmp_path, capsys):
    before = rings()
    out, rec = tmp_path / "s.json", tmp_path / "run.mcap"
    code = main(["live", "--robot", "sim", "--behaviour", "transition", "--seconds", "5",
                 "--smooth-switch-rate", "0.05", "--json", str(out), "--record", str(rec)])
    assert code == 0
    s = json.loads(out.read_text())
    assert tuple(s) == (*SUMMARY_KEYS, "provenance") and s["provenance"]["seed"] == 0
    assert s["overruns"] == 0 and s["dropped_samples"] == 0 and s["bad_messages"] == 0
    assert s["classifications"] >= 10 and s["samples"] >= 2000
    assert 0 < s["latency_ms_p50"] <= s["latency_ms_p99"]
    assert "results" in capsys.readouterr().err  # the status line
    with open(rec, "rb") as fh:
        summary = make_reader(fh).get_summary()
    counts = {summary.channels[i].topic: n
              for i, n in summary.statistics.channel_message_counts.items()}
    assert counts["/result"] >= s["classifications"] and counts["/odometry"] > 0
    with open(rec, "rb") as fh:  # the synthetic textures change every 3 s: the robot stopped
        reader = make_reader(fh)
        events = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/event"])]
        odo = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/odometry"])]
    with open(rec, "rb") as fh:  # smoothed beside the per-window result, a distribution
        res = [json.loads(m.data) for _, _, m in make_reader(fh).iter_messages(topics=["/result"])]
    assert all(r["smoothed_label"] in r["classes"] for r in res)
    assert all(abs(sum(r["smoothed"]) - 1.0) < 1e-9 for r in res)
    assert len(events) == 1 and events[0]["kind"] == "transition"
    assert events[0]["from"] != events[0]["to"]
    assert odo[-1]["dx_m"] == 0.0 and events[0]["pose"][0] > 0.05  # drove, then stopped
    recording = read_mcap(rec)
    assert recording.channels == ("wx", "wy") and recording.rate_hz == 2000.0
    assert recording.n_samples >= s["samples"]
    assert rings() <= before and not multiprocessing.active_children()


def test_a_file_replayed_as_fast_as_possible_arrives_whole(tmp_path):
    from feeler.signals import write_npz
    from feeler.synth import whisker_brush_recording

    # 12 s: longer than the 10 s ring of a paced run
    path = write_npz(tmp_path / "vinyl.npz", whisker_brush_recording("vinyl", 12.0, rng=1))
    out = tmp_path / "s.json"
    assert main(["live", "--source", f"file:{path}", "--as-fast-as-possible", "--quiet",
                 "--json", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["samples"] == 24000 and s["dropped_samples"] == 0 and s["overruns"] == 0
    # every 0.1 s window of the 12 s file, one per --period-s of sensor time: 120
    assert s["classifications"] == 120 and s["status"] == "ok"


def test_ctrl_c_while_recording_is_one_line_exit_130_and_a_complete_recording(tmp_path):
    """SIGINT to the whole process group, as a terminal's Ctrl-C sends it."""
    before = rings()
    rec, out = tmp_path / "run.mcap", tmp_path / "s.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "feeler.cli.main", "live", "--robot", "pty", "--seconds", "60",
         "--behaviour", "explore", "--record", str(rec), "--json", str(out)],
        stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"},
        start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        line = ""
        while "results" not in line and time.monotonic() < deadline:
            line = proc.stderr.readline()
            if not line and proc.poll() is not None:
                break
        assert "results" in line, "the run never got going"
        os.killpg(proc.pid, signal.SIGINT)
        rest = proc.communicate(timeout=60)[1]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, rest
    assert rest.strip().splitlines()[-1] == "feeler: interrupted"
    assert "Traceback" not in rest and "Exception" not in rest, rest
    s = json.loads(out.read_text())
    assert s["classifications"] > 0 and s["seconds"] < 60 and s["status"] == "interrupted"
    recording = read_mcap(rec)  # the summary and footer were written: a complete file
    assert recording.n_samples > 0
    assert not list(tmp_path.glob(".run.mcap.*.part"))
    assert rings() <= before


# -- the base's behaviours, on the pty robot through the real driver -------------------------


@pytest.fixture
def pty_base():
    """A simulated Create 2 on a pseudo-terminal, the serial driver on it, and a hub."""
    import threading

    from feeler.robots import Create2Driver, SimulatedCreate2
    from feeler.runtime.hub import Hub, HubClient

    hub = Hub()
    stop = threading.Event()
    t = threading.Thread(target=hub.serve, args=(stop.is_set,), kwargs={"poll_ms": 10})
    t.start()
    try:
        with SimulatedCreate2() as sim, Create2Driver(sim.port) as robot, \
                HubClient(hub.endpoints) as client:
            assert robot.wait_for_frames(2, timeout_s=10.0)
            yield sim, robot, hub, client
    finally:
        stop.set()
        t.join(5)
        hub.close()


def _result(seq: int, label: str) -> dict:
    """A well-formed classifier result of window ``seq`` naming ``label``."""
    return {"worker": "classifier", "kind": "nb", "classes": ["rough_carpet", "vinyl"],
            "loglik": [-1.0, -2.0], "label": label, "start_sample": 200 * seq,
            "end_sample": 200 * seq + 200, "start_s": 0.1 * seq, "end_s": 0.1 * seq + 0.1,
            "sample_time_ns": 1, "published_ns": 2, "compute_us": 1.0, "seq": seq, "pid": 1}


def _until(cond, timeout_s=10.0):
    deadline = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.005)


def _wheels(sim, n_before):
    """(left, right) mm/s of the newest Drive Direct command, once one came after n_before."""
    _until(lambda: len(sim.commands()) > n_before)
    cmd = sim.commands()[-1][1]
    assert cmd[0] == 145  # Drive Direct
    return (int.from_bytes(cmd[3:5], "big", signed=True),
            int.from_bytes(cmd[1:3], "big", signed=True))  # right wheel first on the wire


def test_explore_backs_off_and_turns_on_a_bump(pty_base):
    import numpy as np

    from feeler.cli.live_run import BaseBehaviour

    sim, robot, hub, client = pty_base
    base = BaseBehaviour("explore", np.random.default_rng(0))

    def step(now):
        n = len(sim.commands())
        base.step(robot, client, now)
        return _wheels(sim, n)

    assert step(0.0) == (150, 150)  # ahead
    sim.set_contacts(bump_left=True)
    _until(lambda: robot.contacts().bumped)
    assert step(1.0) == (-100, -100) and base.bumps == 1  # back off
    sim.set_contacts()
    _until(lambda: not robot.contacts().bumped)
    assert step(1.4) == (-100, -100)  # for back_s
    left, right = step(1.6)  # then turn on the spot, counter-clockwise
    assert left == -right and right == round(1000 * 1.0 * 0.235 / 2)
    assert base.turning_until > 1.6
    assert step(base.turning_until + 0.01) == (150, 150)  # and ahead again
    assert base.bumps == 1
    _until(lambda: hub.odometry.updates == 5)  # every step reported the odometry


def test_transition_stops_the_robot_at_the_confirmed_terrain_change(pty_base):
    import numpy as np

    from feeler.cli.live import CONFIRM_RESULTS
    from feeler.cli.live_run import BaseBehaviour

    sim, robot, hub, client = pty_base
    base = BaseBehaviour("transition", np.random.default_rng(0))
    labels = ["vinyl", "vinyl", "rough_carpet", "vinyl"] + ["rough_carpet"] * CONFIRM_RESULTS
    wheels = []
    for seq, label in enumerate(labels):
        n = hub.received.get("result", 0)
        client.publish("result", _result(seq, label))
        _until(lambda n=n: hub.received.get("result", 0) == n + 1)
        n_cmd = len(sim.commands())
        base.step(robot, client, 0.1 * seq)
        wheels.append(_wheels(sim, n_cmd))
    assert wheels[:-1] == [(100, 100)] * (len(labels) - 1)  # drove on, one stray result too
    assert wheels[-1] == (0, 0) and base.stopped  # Drive Direct 0, 0: stopped
    _until(lambda: hub.received.get("event", 0) == 1)
    event = client.latest("event")["data"]
    assert event["kind"] == "transition" and (event["from"], event["to"]) == (
        "vinyl", "rough_carpet")
    n_cmd = len(sim.commands())
    base.step(robot, client, 10.0)  # once stopped, it stays stopped: no further command
    time.sleep(0.1)
    assert len(sim.commands()) == n_cmd


# -- localisation and the recorded run read back as a dataset --------------------------------


@pytest.fixture(scope="module")
def localized_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("localized")
    out, rec = tmp / "s.json", tmp / "run.mcap"
    before = rings()
    code = main(["live", "--robot", "pty", "--behaviour", "explore", "--localize", "particle",
                 "--seconds", "3", "--quiet", "--json", str(out), "--record", str(rec)])
    assert code == 0
    assert rings() <= before and not multiprocessing.active_children()
    return json.loads(out.read_text()), rec


def test_localize_publishes_pose_beliefs_fed_by_odometry_and_results(localized_run):
    import numpy as np

    s, rec = localized_run
    assert tuple(s) == (*SUMMARY_KEYS, "provenance") and s["worker_restarts"] == 0 and s["bad_messages"] == 0
    assert s["localizations"] >= 10 and s["localization_rate_hz"] > 0
    with open(rec, "rb") as fh:
        reader = make_reader(fh)
        poses = [(m.log_time, json.loads(m.data))
                 for _, _, m in reader.iter_messages(topics=["/pose"])]
        odo = [(m.log_time, json.loads(m.data))
               for _, _, m in reader.iter_messages(topics=["/odometry"])]
    t_first = poses[1][0]
    poses = [p for _, p in poses]
    assert len(poses) >= s["localizations"] and poses[0]["filter"] == "particle"
    assert sum(p["observed"] for p in poses) >= 5  # the classifier's results were used
    assert poses[-1]["observations"] == sum(p["observed"] for p in poses)
    for p in poses:
        cov = np.array(p["cov"])
        assert len(p["mean"]) == 3 and np.isfinite(p["mean"]).all()
        assert np.allclose(cov, cov.T) and np.linalg.eigvalsh(cov).min() > -1e-9
    # after the second step, the steps' motions add up (in SE(2)) to the odometry the base
    # reported (recorded as it arrived: up to a report or two at either end)
    from feeler.runtime.odometry import compose

    def chain(ms):
        acc = np.zeros(3)
        for m in ms:
            acc = compose(acc, np.asarray(m, dtype=float))
        return acc

    steps = chain(p["motion"] for p in poses[2:])
    base = chain([o["dx_m"], o["dy_m"], o["dtheta_rad"]] for t, o in odo if t > t_first)
    assert np.linalg.norm(base[:2]) > 0.05  # the robot did drive
    assert np.linalg.norm(steps[:2] - base[:2]) < 0.05


def test_a_recorded_run_reads_back_with_dataset_info_and_convert(localized_run, tmp_path,
                                                                 capsys):
    from feeler.signals import read_npz, read_recording

    s, rec = localized_run
    info = tmp_path / "info.json"
    assert main(["dataset", "info", str(rec), "--json", str(info)]) == 0
    assert "2000 Hz, channels wx, wy" in capsys.readouterr().out
    summary = json.loads(info.read_text())
    assert summary["n_runs"] == 1 and summary["channels"] == ["wx", "wy"]
    assert summary["total_s"] * 2000 >= s["samples"]
    out = tmp_path / "npz"
    assert main(["dataset", "convert", str(rec), "--out", str(out)]) == 0
    (npz,) = out.glob("*/*.npz")
    back, orig = read_npz(npz), read_recording(rec)
    assert back.n_samples == orig.n_samples and back.channels == ("wx", "wy")
    assert (back.samples == orig.samples).all() and orig.metadata["format"] == "mcap"


def test_a_run_on_tcp_with_curve_keys_authenticates_every_part(tmp_path, capsys):
    keys = tmp_path / "keys"
    assert main(["live", "--make-keys", str(keys)]) == 0
    assert {p.name for p in keys.iterdir()} == {"server.key", "server.key_secret", "client.key",
                                               "client.key_secret", "authorized"}
    out = tmp_path / "s.json"
    assert main(["live", "--host", "127.0.0.1", "--keys", str(keys), "--robot", "sim",
                 "--seconds", "2", "--quiet", "--json", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["classifications"] >= 10 and s["bad_messages"] == 0 and s["status"] == "ok"
    assert main(["live", "--host", "0.0.0.0", "--allow-remote"]) == 2
    assert "CURVE key directory (--keys DIR" in capsys.readouterr().err


def _chunk_ends(path) -> list[int]:
    """The byte offsets where each chunk of an MCAP file ends."""
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    ends = []
    with open(path, "rb") as fh:
        for record in StreamReader(fh, emit_chunks=True).records:
            if isinstance(record, Chunk):
                ends.append(fh.tell())
    return ends


def test_a_recording_cut_short_is_read_up_to_its_last_chunk_with_one_warning(
        localized_run, tmp_path, capsys):
    """A live recording cut at several offsets (as a crash or a full disk leaves it): ``dataset
    info`` and ``classify`` read every sample up to the last complete chunk, say once what
    was lost, and refuse only a file with no complete chunk."""
    import numpy as np

    from feeler.models import StationaryNaiveBayes, TrainedModel, save_model
    from feeler.signals import read_recording

    _, rec = localized_run
    base = rec.read_bytes()
    full = read_recording(rec)
    ends = _chunk_ends(rec)
    assert len(ends) >= 3  # a chunk a second of a 3 s run
    rng = np.random.default_rng(0)
    X = np.concatenate([rng.normal(0, 1, (10, 2, 200)), rng.normal(0, 3, (10, 2, 200))])
    nb = StationaryNaiveBayes(n_bins=8).fit(X, np.repeat(["vinyl", "rough_carpet"], 10))
    model = save_model(tmp_path / "nb.skops", TrainedModel(
        nb, window_s=0.1, rate_hz=2000.0, channels=("wx", "wy"), classes=tuple(nb.classes_)))
    for cut in (ends[1] + 7, (ends[1] + ends[2]) // 2, ends[2], len(base) - 3):
        part = tmp_path / f"cut{cut}.mcap"
        part.write_bytes(base[:cut])
        info = tmp_path / f"cut{cut}.json"
        assert main(["dataset", "info", str(part), "--json", str(info)]) == 0
        err = capsys.readouterr().err
        assert err.count("feeler: warning:") == 1 and "cut short" in err, err
        kept = read_recording(part)
        assert kept.metadata["truncated"] is True
        if cut <= ends[-1]:  # cut inside the data: lost what follows the last whole chunk
            last = max(e for e in ends if e <= cut)
            lost = kept.metadata["lost_bytes"]  # (the chunk's message index follows it)
            assert 0 <= lost <= cut - last and f"lost: the {lost} bytes after it" in err
        # every sample up to the last complete chunk, as written
        np.testing.assert_array_equal(kept.samples, full.samples[:, :kept.n_samples])
        complete = sum(e <= cut for e in ends)
        assert 0 < kept.n_samples <= full.n_samples
        assert (kept.n_samples == full.n_samples) == (complete == len(ends))
        assert abs(json.loads(info.read_text())["total_s"] - kept.n_samples / 2000) <= 1e-3
        pred = tmp_path / f"cut{cut}.csv"
        capsys.readouterr()
        assert main(["classify", str(model), str(part), "--out", str(pred)]) == 0
        assert capsys.readouterr().err.count("feeler: warning:") == 1
        assert len(pred.read_text().splitlines()) == 1 + kept.n_samples // 200
    short = tmp_path / "nochunk.mcap"
    short.write_bytes(base[:ends[0] - 5])  # inside the first chunk: nothing to read
    assert main(["dataset", "info", str(short)]) == 2
    assert "nochunk.mcap: not a readable MCAP file" in capsys.readouterr().err
