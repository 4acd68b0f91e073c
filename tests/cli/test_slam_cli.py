"""``feeler sim slam``: the JSON contract, the recording and bad input."""

from __future__ import annotations

import json

import pytest

from feeler.cli.main import main
from feeler.experiments.slam import CONTRACT_KEYS

ARGS = ["sim", "slam", "--runs", "1", "--seconds", "12", "--particles", "20", "--cell-m",
        "0.05", "--n-headings", "16", "--no-progress"]


def test_a_tiny_run_writes_the_contract_and_a_recording_with_the_learned_map(tmp_path):
    from mcap.reader import make_reader

    out, rec = tmp_path / "slam.json", tmp_path / "slam.mcap"
    assert main([*ARGS, "--known", "walls", "--seed", "3", "--json", str(out), "--record",
                 str(rec)]) == 0
    doc = json.loads(out.read_text())
    for k in CONTRACT_KEYS:
        assert k in doc, k
    assert doc["known"] == "walls" and doc["runs"] == 1 and doc["particles"] == 20
    assert doc["provenance"]["seed"] == 3
    assert doc["recording"]["steps"] == 120
    assert doc["recording"]["map_accuracy"] == doc["map_accuracy"][0]  # the same first run
    with open(rec, "rb") as fh:
        topics = {c.topic for _, c, _ in make_reader(fh).iter_messages()}
    assert {"/map/learned", "/belief/particles", "/pose/belief", "/scene"} <= topics


@pytest.mark.parametrize(("extra", "message"), [
    (["--known", "everything"], "unknown known"),
    (["--particles", "0"], "particles must be"),
    (["--particles", "-3"], "particles must be"),
    (["--observations", "slow"], "unknown observations"),
    (["--seconds", "2"], "seconds must be"),
])
def test_bad_input_exits_2_naming_the_parameter(tmp_path, capsys, extra, message):
    out = tmp_path / "x.json"
    assert main([*ARGS, *extra, "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("feeler: error:") and message in err and "Traceback" not in err
    assert not out.exists()
