"""Records and provenance."""

from __future__ import annotations

import dataclasses
import json
import subprocess

import numpy as np
import pytest

from feeler import __version__
from feeler.experiments import ExperimentRecord, git_commit, jsonable, provenance


@dataclasses.dataclass(frozen=True)
class _Cfg:
    n: int = 3
    xs: tuple[float, ...] = (1.0, 2.0)


def test_provenance_has_every_field_and_the_checkout_commit():
    p = provenance(7, command="feeler test")
    d = p.to_dict()
    assert set(d) == {
        "command", "git_commit", "feeler_version", "created_utc", "seed", "python", "platform",
        "cpu", "code", "wall_time_s",
    }
    assert d["cpu"] and d["wall_time_s"] is None  # made outside a feeler command
    assert d["seed"] == 7 and d["command"] == "feeler test" and d["feeler_version"] == __version__
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:
        assert d["git_commit"].split("-")[0] == head.stdout.strip()
    assert d["created_utc"].endswith("+00:00")


def test_git_commit_outside_a_checkout_is_none(tmp_path, monkeypatch):
    assert git_commit(tmp_path) is None
    monkeypatch.delenv("FEELER_ROOT", raising=False)
    monkeypatch.chdir(tmp_path)
    assert git_commit() is None  # found from the working directory: not a checkout


def test_a_command_records_its_wall_time():
    import time

    from feeler.experiments import command_line

    with command_line("feeler demo"):
        time.sleep(0.15)
        d = provenance(0).to_dict()
    assert d["command"] == "feeler demo" and 0.1 <= d["wall_time_s"] < 5


def test_git_commit_marks_a_dirty_tree(tmp_path):
    def git(*a):
        subprocess.run(["git", "-C", str(tmp_path), *a], check=True, capture_output=True)

    git("init", "-q")
    (tmp_path / "f.txt").write_text("a")
    git("add", "f.txt")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x")
    clean = git_commit(tmp_path)
    assert len(clean) == 40 and not clean.endswith("-dirty")
    (tmp_path / "f.txt").write_text("b")
    assert git_commit(tmp_path) == clean + "-dirty"


def test_record_to_dict_is_json_and_read_only():
    rec = ExperimentRecord(
        "demo", _Cfg(), {"accuracy": np.float64(0.5), "bad": float("nan")},
        provenance(1, command="c"), figures={"x": np.arange(3)},
    )
    d = rec.to_dict(figures=True)
    json.dumps(d)
    assert d["config"] == {"n": 3, "xs": [1.0, 2.0]}
    assert d["accuracy"] == 0.5 and d["bad"] is None
    assert list(d)[:2] == ["experiment", "description"] and d["provenance"]["seed"] == 1
    assert d["figures"]["x"] == [0, 1, 2]
    assert "figures" not in rec.to_dict()
    with pytest.raises(TypeError):
        rec.numbers["accuracy"] = 1.0  # type: ignore[index]


def test_jsonable_refuses_what_json_cannot_hold():
    with pytest.raises(TypeError, match="set"):
        jsonable({1, 2})


def test_rewritten_records_do_not_make_the_tree_dirty(tmp_path):
    def git(*a):
        subprocess.run(["git", "-C", str(tmp_path), *a], check=True, capture_output=True)

    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "r.json").write_text("{}")
    (tmp_path / "benchmarks" / "results").mkdir(parents=True)
    (tmp_path / "benchmarks" / "results" / "b.json").write_text("{}")
    (tmp_path / "code.py").write_text("x = 1")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x")
    (tmp_path / "docs" / "results" / "r.json").write_text('{"a": 1}')
    (tmp_path / "benchmarks" / "results" / "b.json").write_text('{"b": 1}')
    assert not git_commit(tmp_path).endswith("-dirty")
    (tmp_path / "code.py").write_text("x = 2")
    assert git_commit(tmp_path).endswith("-dirty")
