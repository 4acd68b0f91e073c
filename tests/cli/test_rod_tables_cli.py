"""``feeler sim table1`` and ``feeler sim speed-sweep``, called through ``main(argv)``."""

from __future__ import annotations

import json

import pytest

from feeler.cli import main
from feeler.cli.rod_tables import parse_seeds, parse_speeds
from feeler.errors import ParameterError

TINY_T1 = ["--seconds-per-class", "16", "--runs-per-class", "4", "--splits", "1",
           "--no-progress"]
TINY_SWEEP = ["--seconds-per-class", "6", "--runs-per-class", "3", "--splits", "1",
              "--no-progress"]


def test_table1_writes_a_record_per_seed_and_prints_the_table(tmp_path, capsys):
    out = tmp_path / "t1.json"
    assert main(["sim", "table1", "--seeds", "0-1", *TINY_T1, "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["experiment"] == "table1_seeds" and d["config"]["seeds"] == [0, 1]
    assert [s["seed"] for s in d["per_seed"]] == [0, 1]
    assert set(d["summary"]) == {"paper", "runs"} and len(d["summary"]["runs"]["gain"]) == 2
    assert d["provenance"]["command"].startswith("feeler sim table1 --seeds 0-1")
    assert d["provenance"]["seed"] is None
    text = capsys.readouterr().out
    lines = text.splitlines()
    row0 = next(ln for ln in lines if ln.split()[:1] == ["0"])
    first = d["per_seed"][0]["cells"]["1s/paper"]["accuracy_mean"]
    assert row0.split()[1] == f"{100 * first:.1f}"
    assert any(ln.startswith("paper ") and "90.0" in ln and "94.6" in ln for ln in lines)
    verdict = "for every seed" if d["summary"]["runs"]["longer_wins_every_seed"] else "NOT"
    assert any(ln.startswith("runs: 4 s beats 1 s") and verdict in ln for ln in lines)


def test_speed_sweep_json_on_stdout_and_the_matrix_on_stderr(capsys):
    assert main(["sim", "speed-sweep", "--speeds", "0.2,0.5", *TINY_SWEEP, "--json", "-"]) == 0
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert d["experiment"] == "speed_sweep" and d["speeds_mps"] == [0.2, 0.5]
    assert len(d["accuracy"]) == 2 and all(len(r) == 2 for r in d["accuracy"])
    assert d["config"]["runs_per_class"] == 3 and d["config"]["rig"] == "robot"
    rows = [ln.split() for ln in cap.err.splitlines() if ln.strip().startswith("0.5 m/s")]
    assert rows and rows[0][2:] == [f"{100 * a:.1f}" for a in d["accuracy"][1]]


@pytest.mark.parametrize(("argv", "message"), [
    (["sim", "table1", "--seeds", "a"], "--seeds: expected integers >= 0"),
    (["sim", "table1", "--seeds", "3-1"], "--seeds: expected integers >= 0"),
    (["sim", "table1", "--seeds=-1"], "--seeds: expected integers >= 0"),
    (["sim", "table1", "--seeds", "0-2,1"], "--seeds: each seed once"),
    (["sim", "table1", "--splits", "0"], "n_splits must be"),
    (["sim", "table1", "--seconds-per-class", "8"], "shorter than the longest window"),
    (["sim", "speed-sweep", "--speeds", "0.1,fast"], "--speeds: expected drag speeds"),
    (["sim", "speed-sweep", "--speeds", "0.1,0"], "speeds_mps must be a finite number > 0"),
    (["sim", "speed-sweep", "--test-runs", "4"], "test_runs must be"),
])
def test_bad_input_is_one_error_line_and_exit_2(argv, message, capsys, tmp_path):
    out = tmp_path / "never.json"
    assert main([*argv, "--no-progress", "--json", str(out)]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("feeler: error:")]
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_seed_and_speed_lists():
    assert parse_seeds("0-4") == (0, 1, 2, 3, 4)
    assert parse_seeds("0,1, 2") == (0, 1, 2)
    assert parse_seeds("5,0-2") == (5, 0, 1, 2)
    assert parse_speeds("0.15, 0.7") == (0.15, 0.7)
    with pytest.raises(ParameterError, match="got ''"):
        parse_seeds("")
    with pytest.raises(ParameterError, match="got ','"):
        parse_speeds(",")
