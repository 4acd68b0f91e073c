"""Every command that writes: paths checked before any computation, parents created, writes
atomic, an interrupted command leaves nothing half written, OSError as one line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from feeler.cli import main
from feeler.signals import Recording, write_wav

MINI = str(Path(__file__).resolve().parents[1] / "data" / "borealtc-mini")

# Every writing command, with {out} where its output goes (a file, or a folder for the
# *_dir entries). The data paths are real, so a check made after loading would still fail
# only after the loading.
WRITERS = {
    "features": ["features", "--data", MINI, "--window-s", "1.7", "--out", "{out}"],
    "train": ["train", "--data", MINI, "--window-s", "1.7", "--out", "{out}"],
    "classify": ["classify", "{model}", "{wav}", "--out", "{out}"],
    "evaluate": ["evaluate", "--data", MINI, "--window-s", "1.7", "--splits", "1", "--jobs", "1",
                 "--no-progress", "--json", "{out}"],
    "cluster": ["cluster", "--data", "synthetic-switching", "--method", "kmeans",
                "--json", "{out}"],
    "dataset info": ["dataset", "info", MINI, "--json", "{out}"],
    "whisker distance": ["whisker", "distance", "--json", "{out}"],
    "sim contour json": ["sim", "contour", "--loops", "1", "--json", "{out}"],
    "sim transition": ["sim", "transition", "--pair", "carpet,computer_room", "--train-s", "40",
                       "--json", "{out}"],
}
DIR_WRITERS = {
    "dataset synth": ["dataset", "synth", "--preset", "giguere2009", "--seconds-per-class", "2",
                      "--runs-per-class", "1", "--out", "{out}"],
    "dataset convert": ["dataset", "convert", MINI, "--channels", "az", "--out", "{out}"],
    "reproduce": ["reproduce", "giguere2009", "--quick", "--out", "{out}"],
    "reproduce all": ["reproduce", "all", "--quick", "--out", "{out}"],
    "sim contour out": ["sim", "contour", "--loops", "1", "--out", "{out}"],
}


@pytest.fixture(scope="module")
def model_and_wav(tmp_path_factory) -> tuple[Path, Path]:
    """A model trained on two classes of 400 Hz noise, and a recording for it."""
    root = tmp_path_factory.mktemp("two")
    rng = np.random.default_rng(3)
    for label, scale in (("quiet", 0.05), ("loud", 0.4)):
        (root / "data" / label).mkdir(parents=True)
        for i in range(2):
            rec = Recording(np.clip(rng.normal(0, scale, 400 * 4), -1, 0.99), 400.0)
            write_wav(root / "data" / label / f"run{i}.wav", rec)
    model = root / "m.skops"
    assert main(["train", "--data", str(root / "data"), "--window-s", "0.5",
                 "--out", str(model)]) == 0
    wav = root / "new.wav"
    write_wav(wav, Recording(np.clip(rng.normal(0, 0.4, 800), -1, 0.99), 400.0))
    return model, wav


def _argv(template: list[str], out: Path, model_and_wav=None) -> list[str]:
    model, wav = model_and_wav if model_and_wav else ("m.skops", "x.wav")
    return [a.format(out=out, model=model, wav=wav) for a in template]


def _one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith("feeler: error:")]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("name", [*WRITERS, *DIR_WRITERS])
def test_a_file_where_a_folder_must_be_is_refused_before_any_work(name, tmp_path, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file")
    template = WRITERS.get(name) or DIR_WRITERS[name]
    out = blocker / "sub" / ("out" if name in DIR_WRITERS else "out.json")
    # A missing input as well: the output is checked first, so the error is about the output.
    argv = [a.replace(MINI, str(tmp_path / "no-data")) for a in _argv(template, out)]
    assert main(argv) == 2
    line = _one_error(capsys.readouterr().err)
    assert str(blocker) in line and "is a file" in line
    assert blocker.read_text() == "a file" and sorted(os.listdir(tmp_path)) == ["blocker"]


@pytest.mark.parametrize("name", list(WRITERS))
def test_a_folder_where_a_file_is_meant_is_refused(name, tmp_path, capsys):
    (tmp_path / "taken").mkdir()
    argv = [a.replace(MINI, str(tmp_path / "no-data"))
            for a in _argv(WRITERS[name], tmp_path / "taken")]
    assert main(argv) == 2
    assert "is a directory" in _one_error(capsys.readouterr().err)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("name", ["features", "dataset convert", "reproduce"])
def test_a_read_only_folder_is_refused(name, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        template = WRITERS.get(name) or DIR_WRITERS[name]
        assert main(_argv(template, ro / "out")) == 2
        assert "not writable" in _one_error(capsys.readouterr().err)
    finally:
        ro.chmod(0o700)


@pytest.mark.parametrize("name", ["features", "train", "classify", "dataset info", "cluster"])
def test_missing_folders_are_created(name, tmp_path, model_and_wav):
    out = tmp_path / "new" / "deeper" / "out.file"
    assert main(_argv(WRITERS[name], out, model_and_wav)) == 0
    assert out.is_file() and out.stat().st_size > 0
    assert os.listdir(out.parent) == ["out.file"]  # no temporary left beside it
    if name in ("dataset info", "cluster"):
        assert isinstance(json.loads(out.read_text()), dict)


def test_dataset_synth_and_convert_create_their_folders(tmp_path):
    out = tmp_path / "a" / "rod"
    assert main(_argv(DIR_WRITERS["dataset synth"], out)) == 0
    assert len(list(out.glob("*/run00.wav"))) == 10 and (out / "manifest.json").is_file()
    conv = tmp_path / "b" / "npz"
    assert main(["dataset", "convert", str(out), "--out", str(conv)]) == 0
    assert len(list(conv.glob("*/*.npz"))) == 10
    assert sorted(os.listdir(tmp_path / "b")) == ["npz"]  # the staging folder is gone


def _half_then_interrupt(real, after: int):
    """A writer that works ``after`` times, then writes half a file and is interrupted."""
    calls = []

    def writer(path, *args, **kwargs):
        calls.append(path)
        if len(calls) > after:
            Path(path).write_bytes(b"PK\x03\x04 half")
            raise KeyboardInterrupt
        return real(path, *args, **kwargs)

    return writer


def test_interrupted_convert_leaves_nothing(tmp_path, monkeypatch, capsys):
    import feeler.signals

    monkeypatch.setattr(feeler.signals, "write_npz",
                        _half_then_interrupt(feeler.signals.write_npz, after=3))
    out = tmp_path / "npz"
    assert main(["dataset", "convert", MINI, "--out", str(out)]) == 130
    assert capsys.readouterr().err == "feeler: interrupted\n"
    assert os.listdir(tmp_path) == []  # neither the folder nor its staging copy


def test_interrupted_convert_into_an_existing_folder_keeps_its_files(tmp_path, monkeypatch):
    import feeler.signals

    out = tmp_path / "npz"
    assert main(["dataset", "convert", MINI, "--channels", "az", "--out", str(out)]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*.npz")}
    monkeypatch.setattr(feeler.signals, "write_npz",
                        _half_then_interrupt(feeler.signals.write_npz, after=3))
    assert main(["dataset", "convert", MINI, "--out", str(out)]) == 130
    assert {p: p.read_bytes() for p in out.rglob("*.npz")} == before
    assert os.listdir(tmp_path) == ["npz"]


def test_interrupted_model_save_keeps_the_old_model(tmp_path, monkeypatch, model_and_wav):
    import feeler.models

    model = tmp_path / "m.skops"
    model.write_bytes(model_and_wav[0].read_bytes())
    monkeypatch.setattr(feeler.models, "save_model",
                        _half_then_interrupt(feeler.models.save_model, after=0))
    argv = ["train", "--data", MINI, "--channels", "az", "--window-s", "1.7", "--out", str(model)]
    assert main(argv) == 130
    assert model.read_bytes() == model_and_wav[0].read_bytes()
    assert os.listdir(tmp_path) == ["m.skops"]


@pytest.mark.parametrize("paper", ["giguere2009", "all"])
def test_failed_reproduce_removes_the_folder_it_made(paper, tmp_path, monkeypatch, capsys):
    from feeler.reproduce import giguere2009

    def run(out, **kwargs):
        (Path(out) / "confusion.png").write_bytes(b"\x89PNG half")
        raise KeyboardInterrupt

    monkeypatch.setattr(giguere2009, "run", run)
    out = tmp_path / "new" / "report"
    assert main(["reproduce", paper, "--quick", "--no-progress", "--out", str(out)]) == 130
    assert os.listdir(tmp_path) == []
    (tmp_path / "mine").mkdir()  # a folder the user made stays, and so do their files
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    assert main(["reproduce", paper, "--quick", "--no-progress",
                 "--out", str(tmp_path / "mine")]) == 130
    assert os.listdir(tmp_path / "mine") == ["notes.txt"]


def test_an_os_error_is_one_line_naming_the_path(monkeypatch, capsys):
    from feeler.cli import data

    def load(args):
        raise PermissionError(13, "Permission denied", "/srv/robot/run1.wav")

    monkeypatch.setattr(data, "load", load)
    assert main(["dataset", "info", MINI]) == 2
    assert _one_error(capsys.readouterr().err) == (
        "feeler: error: /srv/robot/run1.wav: Permission denied"
    )


_INTERRUPT_AT_IMPORT = """
import sys

class Interrupt:  # Ctrl-C while scikit-learn is being imported
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "sklearn":
            raise KeyboardInterrupt

import feeler.cli
assert "numpy" not in sys.modules, "importing feeler.cli must stay light"
sys.meta_path.insert(0, Interrupt())
# (its parser imports no scikit-learn: the command does, before it reads its data)
sys.exit(feeler.cli.main(["evaluate", "--data", "any", "--window-s", "1"]))
"""


def test_ctrl_c_during_the_imports_is_one_line():
    r = subprocess.run([sys.executable, "-c", _INTERRUPT_AT_IMPORT], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 130, r.stderr
    assert r.stderr == "feeler: interrupted\n"
