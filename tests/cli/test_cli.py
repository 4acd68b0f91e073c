"""The ``feeler`` command, called through ``main(argv)`` as the console script does."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from feeler.cli import main
from feeler.signals import Recording, write_wav

MINI = Path(__file__).resolve().parents[1] / "data" / "borealtc-mini"


@pytest.fixture(scope="module")
def tiny_folder(tmp_path_factory) -> Path:
    """Two terrains, three runs each: quiet and loud noise at 400 Hz."""
    root = tmp_path_factory.mktemp("tiny")
    rng = np.random.default_rng(1)
    for label, scale in (("quiet", 0.05), ("loud", 0.4)):
        (root / label).mkdir()
        for i in range(3):
            rec = Recording(np.clip(rng.normal(0, scale, 400 * 6), -1, 0.99), 400.0, label=label)
            write_wav(root / label / f"run{i}.wav", rec)
    return root


def test_evaluate_json_contract_on_borealtc(tmp_path, capsys):
    out = tmp_path / "eval.json"
    rc = main(
        [
            "evaluate",
            "--data",
            str(MINI),
            "--window-s",
            "1.7",
            "--splits",
            "2",
            "--protocol",
            "runs",
            "--json",
            str(out),
            "--no-progress",
            "--jobs",
            "1",
        ]
    )
    assert rc == 0
    d = json.loads(out.read_text())
    for key in (
        "accuracy_mean",
        "accuracy_std",
        "classes",
        "confusion_percent",
        "protocol",
        "window_s",
        "n_windows",
        "n_runs",
    ):
        assert key in d
    assert d["protocol"] == "runs"
    assert d["window_s"] == pytest.approx(1.7)
    assert d["classes"] == ["ASPHALT", "FLOORING", "ICE", "SANDY_LOAM", "SNOW"]
    assert d["n_runs"] == 10
    assert d["n_windows"] == 10 * (3000 // 170)
    pct = np.array(d["confusion_percent"])
    assert pct.shape == (5, 5)
    np.testing.assert_allclose(pct.sum(axis=1), 100.0, atol=1e-3)
    assert d["accuracy_mean"] > 0.3  # five terrains: chance is 0.2
    printed = capsys.readouterr().out
    assert "split by run" in printed
    # the per-split truth: each split's test and training accuracy, the worst one printed
    splits = d["split_accuracies"]
    assert [s["split"] for s in splits] == [0, 1]
    assert [s["test"] for s in splits] == d["accuracies"] == pytest.approx(d["accuracies"])
    assert [s["train"] for s in splits] == d["train_accuracies"]
    assert d["accuracy_worst"] == min(d["accuracies"])
    assert d["members_refit"] == d["members_dropped"] == 0  # the MLP has no vote
    worst = int(np.argmin(d["accuracies"]))
    assert f"worst split {worst + 1}: {100 * d['accuracy_worst']:.2f} %" in printed


def test_evaluate_paper_protocol_separates_easy_data(tiny_folder, tmp_path):
    out = tmp_path / "e.json"
    rc = main(
        [
            "evaluate",
            "--data",
            str(tiny_folder),
            "--window-s",
            "0.5",
            "--splits",
            "3",
            "--protocol",
            "paper",
            "--json",
            str(out),
            "--no-progress",
            "--jobs",
            "1",
        ]
    )
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["protocol"] == "paper"
    assert d["accuracy_mean"] > 0.95
    assert d["n_windows"] == 2 * 3 * 12


def test_features_csv_columns(tmp_path):
    out = tmp_path / "f.csv"
    rc = main(
        [
            "features",
            "--data",
            str(MINI),
            "--window-s",
            "1.7",
            "--channels",
            "az,wz",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    with out.open() as fh:
        rows = list(csv.reader(fh))
    names = [
        "mean",
        "variance",
        "skewness",
        "kurtosis",
        "moment5",
        "crossings",
        "total_variation",
        "upper_spectrum",
    ]
    assert rows[0] == [
        "run_id",
        "label",
        "start_s",
        *[f"{c}__{n}" for c in ("az", "wz") for n in names],
    ]
    assert len(rows) == 1 + 10 * 17
    assert rows[1][:3] == ["ASPHALT/01", "ASPHALT", "0.000000"]
    # az at rest is gravity: the mean column of az holds about 9.8 m/s².
    assert float(rows[1][3]) == pytest.approx(9.8, abs=0.5)


def test_train_then_classify(tiny_folder, tmp_path):
    model = tmp_path / "m.skops"
    assert (
        main(["train", "--data", str(tiny_folder), "--window-s", "0.5", "--out", str(model)]) == 0
    )
    rng = np.random.default_rng(7)
    rec = Recording(np.clip(rng.normal(0, 0.4, 400 * 3), -1, 0.99), 400.0)
    wav = tmp_path / "new.wav"
    write_wav(wav, rec)
    pred = tmp_path / "pred.csv"
    assert main(["classify", str(model), str(wav), "--out", str(pred)]) == 0
    with pred.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6
    assert [r["label"] for r in rows] == ["loud"] * 6
    assert float(rows[0]["p_loud"]) > 0.9


def test_classify_refuses_other_rate(tiny_folder, tmp_path, capsys):
    model = tmp_path / "m.skops"
    main(["train", "--data", str(tiny_folder), "--window-s", "0.5", "--out", str(model)])
    wav = tmp_path / "fast.wav"
    write_wav(wav, Recording(np.zeros(8000), 8000.0))
    assert main(["classify", str(model), str(wav)]) == 2
    assert "8000 Hz, the model expects 400 Hz" in capsys.readouterr().err


def test_dataset_info_json(tmp_path, capsys):
    out = tmp_path / "info.json"
    assert main(["dataset", "info", str(MINI), "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["n_runs"] == 10
    assert d["classes"]["ICE"] == {"runs": 2, "seconds": pytest.approx(60.0)}
    assert "SANDY_LOAM" in capsys.readouterr().out


def test_dataset_convert_to_npz_round_trip(tmp_path):
    out = tmp_path / "npz"
    assert main(["dataset", "convert", str(MINI), "--out", str(out), "--channels", "az"]) == 0
    files = sorted(out.rglob("*.npz"))
    assert len(files) == 10
    from feeler.signals import load_dataset

    ds = load_dataset(out)
    assert ds.classes == ["ASPHALT", "FLOORING", "ICE", "SANDY_LOAM", "SNOW"]
    assert ds.channels == ("az",)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["evaluate", "--data", str(MINI), "--window-s", "100"], "longer than the recording"),
        (
            ["evaluate", "--data", str(MINI), "--window-s", "1", "--channels", "nope"],
            "unknown BorealTC channel",
        ),
        (["evaluate", "--data", "/no/such/place", "--window-s", "1"], "no such file or folder"),
        (["evaluate", "--data", str(MINI), "--window-s", "-1"], "window_s must be a finite number > 0"),
        (
            ["evaluate", "--data", str(MINI), "--window-s", "1", "--model", "bogus"],
            "unknown model 'bogus'",
        ),
        (["classify", "/no/model.skops", "x.wav"], "no such model file"),
    ],
)
def test_bad_input_exits_2_with_a_clear_message(argv, message, capsys):
    assert main([*argv, *(["--no-progress"] if argv[0] == "evaluate" else [])]) == 2
    assert message in capsys.readouterr().err


def test_dataset_synth_writes_a_readable_folder(tmp_path):
    out = tmp_path / "rod"
    rc = main(["dataset", "synth", "--preset", "giguere2009", "--out", str(out),
               "--seconds-per-class", "4", "--runs-per-class", "2", "--seed", "3"])
    assert rc == 0
    from feeler.signals import load_dataset

    ds = load_dataset(out)
    assert len(ds.classes) == 10 and "tiled_linoleum" in ds.classes
    assert ds.rate_hz == 4000.0
    assert ds.summary()["classes"]["grass"] == {"runs": 2, "seconds": pytest.approx(4.0)}


def test_dataset_synth_speeds_make_one_class_per_surface_and_speed(tmp_path, capsys):
    from feeler.signals import load_dataset

    out = tmp_path / "rod20"
    argv = ["dataset", "synth", "--preset", "giguere2009", "--seconds-per-class", "2",
            "--runs-per-class", "1", "--seed", "1"]
    assert main([*argv, "--out", str(out), "--speeds", "0.3,0.7"]) == 0
    ds = load_dataset(out)
    assert len(ds.classes) == 20 and {"carpet@0.30mps", "carpet@0.70mps"} <= set(ds.classes)
    assert json.loads((out / "manifest.json").read_text())["speeds_mps"] == [0.3, 0.7]
    by = {r.label: r.samples for r in ds.recordings}
    # the same floor at 0.7 m/s moves its spectrum up: more of the power above 500 Hz
    def high_share(x):
        P = np.abs(np.fft.rfft(x - x.mean())) ** 2
        return P[len(P) // 4:].sum() / P.sum()

    assert high_share(by["carpet@0.70mps"][0]) > high_share(by["carpet@0.30mps"][0])
    for bad in ("0.3,fast", "0.3,0.3", "0,0.5"):
        assert main([*argv, "--out", str(tmp_path / "bad"), "--speeds", bad]) == 2
        assert "speeds" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_dataset_synth_rod_model_selects_the_generator(tmp_path, capsys):
    from feeler.signals import load_dataset

    argv = ["dataset", "synth", "--preset", "giguere2009", "--seconds-per-class", "2",
            "--runs-per-class", "1", "--seed", "1"]
    data = {}
    for model in ("physical", "calibrated"):
        assert main([*argv, "--out", str(tmp_path / model), "--rod-model", model]) == 0
        manifest = json.loads((tmp_path / model / "manifest.json").read_text())
        assert json.dumps(manifest).count(model) >= 1
        data[model] = load_dataset(tmp_path / model).recordings[0].samples
    assert not np.array_equal(data["physical"], data["calibrated"])
    assert main([*argv, "--out", str(tmp_path / "bad"), "--rod-model", "magic"]) == 2
    assert "rod_model" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_reproduce_giguere2009_on_real_recordings(tmp_path, capsys):
    out = tmp_path / "rb"
    argv = ["reproduce", "giguere2009", "--data", str(MINI), "--quick", "--windows-s", "1.7",
            "--splits", "2", "--out", str(out), "--no-progress", "--jobs", "1"]
    assert main(argv) == 0
    out = out / "giguere2009"  # one folder per paper, as for 'all'
    res = json.loads((out / "results.json").read_text())
    assert set(res["table1"]) == {"1.7s/paper", "1.7s/runs"}
    assert res["table1"]["1.7s/runs"]["classes"] == ["ASPHALT", "FLOORING", "ICE", "SANDY_LOAM", "SNOW"]
    assert "contour" not in res  # no grass/paving classes: no contour experiment
    assert f"recordings from `{MINI}`" in (out / "report.md").read_text()
    assert "paper8 1.7s/runs" in capsys.readouterr().out


def test_feelers_own_warnings_are_one_line(capsys, monkeypatch):
    import importlib

    cli_main = importlib.import_module("feeler.cli.main")
    from feeler.errors import DataWarning

    seen = []
    monkeypatch.setattr(cli_main, "_PYTHON_SHOWWARNING", lambda *a: seen.append(a[1]))
    cli_main._show_warning(DataWarning("x.wav: a chunk was skipped"), DataWarning, "io.py", 1)
    assert capsys.readouterr().err == "feeler: warning: x.wav: a chunk was skipped\n"
    cli_main._show_warning(UserWarning("other"), UserWarning, "f.py", 3)
    assert seen == [UserWarning] and capsys.readouterr().err == ""
