"""``feeler sim transition`` through a parser built here (the command is not hooked up yet)."""

from __future__ import annotations

import argparse
import json

import pytest

from feeler.cli.transition import register_transition
from feeler.errors import ParameterError


def _parse(argv):
    p = argparse.ArgumentParser()
    sub = p.add_subparsers()
    register_transition(sub)
    return p.parse_args(["transition", *argv])


def test_json_contract(tmp_path):
    out = tmp_path / "t.json"
    args = _parse(["--pair", "computer_room,carpet", "--train-s", "10", "--trials", "2",
                   "--seed", "3", "--json", str(out), "--no-progress"])
    assert args.func(args) == 0
    data = json.loads(out.read_text())
    for key in ("successes", "failures", "early_false", "success_rate"):
        assert key in data
    assert data["successes"] + data["failures"] == 2 == data["n_trials"]
    assert data["success_rate"] == data["successes"] / 2
    assert data["method"] == "windowless" and data["pair"] == ["computer_room", "carpet"]
    assert data["paper_success_rate"] == 1.0
    assert len(data["trials"]) == 2


def test_method_and_seed_are_passed(tmp_path):
    out = tmp_path / "g.json"
    args = _parse(["--pair", "computer_room,carpet", "--train-s", "10", "--trials", "1",
                   "--method", "gmm", "--seed", "5", "--json", str(out), "--no-progress"])
    args.func(args)
    data = json.loads(out.read_text())
    assert data["method"] == "gmm" and data["config"]["seed"] == 5
    assert data["paper_success_rate"] == 1.0
    assert data["config"]["return_path"] == "retrace" and data["config"]["refit"] is True


def test_return_path_and_refit_are_passed(tmp_path):
    out = tmp_path / "f.json"
    args = _parse(["--pair", "computer_room,carpet", "--train-s", "10", "--trials", "1",
                   "--return-path", "fresh", "--no-refit", "--json", str(out), "--no-progress"])
    args.func(args)
    data = json.loads(out.read_text())
    assert data["config"]["return_path"] == "fresh" and data["config"]["refit"] is False
    assert data["trials"][0]["crossing_s"] == 5.0  # by the clock on fresh ground


def test_bad_inputs():
    with pytest.raises(SystemExit):
        _parse(["--pair", "carpet", "--train-s", "10"])
    with pytest.raises(SystemExit):
        _parse(["--pair", "carpet,wood", "--train-s", "10", "--method", "hmm"])
    args = _parse(["--pair", "carpet,lava", "--train-s", "10", "--no-progress"])
    with pytest.raises(ParameterError, match=r"valid: .*computer_room"):
        args.func(args)
