"""`feeler results` on a tiny set of experiments in a temporary checkout: staleness, reruns of
only what is stale, several at a time, and on a Dask cluster on loopback."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest

from feeler.cli import main
from feeler.reproduce import published
from feeler.reproduce.published import Published
from feeler.reproduce.rerun import run_entries, stale_entries

#: A stand-in experiment: sleeps a little, then writes its record with the provenance a real
#: one has (its commit, the hash of its code, its wall time); ``fail`` makes it exit 3.
SCRIPT = """\
import json, sys, time
from feeler.experiments.checkout import file_sha256, git_commit
t0 = time.perf_counter()
if "fail" in sys.argv:
    sys.exit("broken on purpose")
time.sleep(0.2)
prov = {{"command": "python {name}.py", "git_commit": git_commit("."),
         "code": {{"{name}.py": file_sha256("{name}.py")}},
         "wall_time_s": round(time.perf_counter() - t0, 2), "created": time.time_ns()}}
with open("out/{name}.json", "w") as fh:
    json.dump({{"value": {value}, "provenance": prov}}, fh)
"""


def _git(root: Path, *args: str) -> None:
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


def _entry(name: str, *extra: str) -> Published:
    return Published(f"out/{name}.json", (f"{name}.py", *extra), None, minutes=0.01,
                     benchmark=True)


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    """A git checkout with two stand-in experiments, registered as the only records."""
    (tmp_path / "out").mkdir()
    for name, value in (("a", 1), ("b", 2)):
        (tmp_path / f"{name}.py").write_text(SCRIPT.format(name=name, value=value))
    (tmp_path / "README.md").write_text("no result blocks\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "commit", "-qm", "x")
    entries = (_entry("a"), _entry("b"))
    monkeypatch.setattr(published, "PUBLISHED", entries)
    monkeypatch.setattr(published, "BENCHMARKS", ())
    return tmp_path


def _results(root: Path, *args: str) -> int:
    return main(["results", "--root", str(root), "--no-readme", *args])


def test_stale_records_are_named_and_only_they_are_rerun(checkout, capsys):
    assert _results(checkout, "--stale") == 0
    out = capsys.readouterr().out
    assert "out/a.json  (no record)" in out and "out/b.json  (no record)" in out
    assert _results(checkout, "--check") == 1
    assert _results(checkout, "--rerun-stale", "--jobs", "2") == 0
    err = capsys.readouterr().err
    assert "[2/2] done" in err and "2 records in" in err
    assert _results(checkout, "--check") == 0 and capsys.readouterr().err == ""
    first_a = json.loads((checkout / "out" / "a.json").read_text())
    assert first_a["value"] == 1 and first_a["provenance"]["wall_time_s"] >= 0.2
    assert _results(checkout, "--list") == 0
    assert "out/a.json  [no README block, ~0.01 min; last run 0 s]" in capsys.readouterr().out

    (checkout / "b.py").write_text((checkout / "b.py").read_text().replace(
        '"value": 2', '"value": 20'))
    _git(checkout, "commit", "-qam", "b changes")
    assert _results(checkout, "--check") == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "out/b.json: stale (1 file(s) changed since: b.py)" in lines[0]
    assert "rerun: feeler results --only bench/out/b" in lines[0]
    assert _results(checkout, "--rerun-stale") == 0
    assert "[1/1] done out/b.json" in capsys.readouterr().err
    assert json.loads((checkout / "out" / "b.json").read_text())["value"] == 20
    assert json.loads((checkout / "out" / "a.json").read_text()) == first_a  # not rerun
    assert _results(checkout, "--check") == 0

    (checkout / "a.py").write_text("# uncommitted\n" + (checkout / "a.py").read_text())
    assert _results(checkout, "--rerun-stale", "--only", "a") == 0  # the code changed
    assert stale_entries(published.PUBLISHED, checkout)[0][1].startswith(
        "made from a tree with uncommitted changes")


def test_entries_run_side_by_side_and_a_failure_is_reported(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    for name in "abc":
        (tmp_path / f"{name}.py").write_text(SCRIPT.format(name=name, value=0))
    lines = []
    t0 = time.perf_counter()
    got = run_entries([_entry("a"), _entry("b"), _entry("c", "fail")], tmp_path, jobs=3,
                      say=lines.append)
    assert time.perf_counter() - t0 < 60
    by = {o.path: o for o in got}
    assert by["out/a.json"].returncode == 0 and by["out/b.json"].returncode == 0
    assert by["out/c.json"].returncode == 1 and "broken on purpose" in by["out/c.json"].stderr_tail
    assert sum(line.startswith("start ") for line in lines) == 3
    assert any("FAILED out/c.json" in line for line in lines)
    assert not (tmp_path / "out" / "c.json").exists()


def test_a_failed_record_fails_the_command(checkout, monkeypatch, capsys):
    monkeypatch.setattr(published, "PUBLISHED", (_entry("a", "fail"),))
    assert _results(checkout) == 2
    assert "1 record(s) failed: out/a.json" in capsys.readouterr().err


def test_records_run_on_a_local_dask_cluster(checkout, capsys):
    assert _results(checkout, "--dask-local", "2") == 0
    err = capsys.readouterr().err
    assert "Dask scheduler tcp://127.0.0.1:" in err and "[2/2] done" in err
    assert _results(checkout, "--check") == 0  # written by the workers, in the checkout


def test_bad_options_are_refused(checkout, tmp_path, monkeypatch, capsys):
    assert _results(checkout, "--jobs", "0") == 2
    assert "--jobs 0: expected at least 1" in capsys.readouterr().err
    assert _results(checkout, "--only", "nothing-like-it") == 2
    monkeypatch.delenv("FEELER_ROOT", raising=False)
    monkeypatch.chdir(tmp_path.parent)
    assert main(["results", "--check"]) == 2
    assert "not inside a feeler checkout" in capsys.readouterr().err


def test_every_registered_record_lists_its_command(capsys):
    assert main(["results", "--list"]) == 0
    out = capsys.readouterr().out
    for e in (*published.PUBLISHED, *published.BENCHMARKS):
        assert e.path in out and e.shown in out
    assert "python benchmarks/accuracy.py --splits 25" in out
