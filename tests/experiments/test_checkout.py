"""The checkout's root, its commit and the code fingerprint that makes a record stale."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from feeler.errors import ParameterError
from feeler.experiments.checkout import (
    code_fingerprint,
    file_sha256,
    repository_root,
    staleness,
)
from feeler.experiments.record import provenance

ROOT = Path(__file__).resolve().parents[2]


def _checkout(tmp_path: Path) -> Path:
    (tmp_path / "src" / "feeler").mkdir(parents=True)
    (tmp_path / "src" / "feeler" / "__init__.py").write_text("")
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'feeler'\n")
    return tmp_path


def test_the_root_is_found_from_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.delenv("FEELER_ROOT", raising=False)
    root = _checkout(tmp_path / "repo")
    (root / "docs" / "deep").mkdir(parents=True)
    assert repository_root(root / "docs" / "deep") == root.resolve()
    assert repository_root(tmp_path) is None
    monkeypatch.chdir(root / "docs")
    assert repository_root() == root.resolve()


def test_the_root_can_be_configured(tmp_path, monkeypatch):
    root = _checkout(tmp_path / "repo")
    monkeypatch.setenv("FEELER_ROOT", str(root))
    assert repository_root(tmp_path) == root.resolve()  # the variable wins over the directory
    monkeypatch.setenv("FEELER_ROOT", str(tmp_path / "nowhere"))
    with pytest.raises(ParameterError, match=r"FEELER_ROOT=.*nowhere.*src/feeler"):
        repository_root()


def test_the_fingerprint_hashes_every_imported_feeler_file():
    import feeler.features.multiband  # noqa: F401

    code = code_fingerprint(root=ROOT)
    assert list(code) == sorted(code)
    path = "src/feeler/features/multiband.py"
    assert code[path] == hashlib.sha256((ROOT / path).read_bytes()).hexdigest()
    assert all(k.startswith("src/feeler/") and k.endswith(".py") for k in code)
    extra = code_fingerprint([ROOT / "benchmarks" / "_common.py"], root=ROOT)
    assert extra["benchmarks/_common.py"] == file_sha256(ROOT / "benchmarks" / "_common.py")


def test_the_fingerprint_of_a_fresh_command_is_what_it_imports():
    # run twice in fresh processes: the same modules, the same map; and only what it imports
    script = ("import json, sys; import feeler.features.multiband; "
              "from feeler.experiments.checkout import code_fingerprint; "
              "print(json.dumps(code_fingerprint()))")
    runs = [json.loads(subprocess.run([sys.executable, "-c", script], cwd=ROOT, check=True,
                                      capture_output=True, text=True).stdout) for _ in range(2)]
    assert runs[0] == runs[1]
    assert "src/feeler/features/multiband.py" in runs[0]
    assert "src/feeler/sim/contour.py" not in runs[0] and "src/feeler/cli/main.py" not in runs[0]


def test_a_record_is_stale_when_its_code_changes(tmp_path):
    (tmp_path / "src" / "feeler").mkdir(parents=True)
    mod = tmp_path / "src" / "feeler" / "m.py"
    mod.write_text("x = 1\n")
    prov = {"git_commit": "a" * 40, "code": {"src/feeler/m.py": file_sha256(mod)}}
    assert staleness(prov, tmp_path) is None
    mod.write_text("x = 2\n")
    assert "src/feeler/m.py" in staleness(prov, tmp_path)
    mod.unlink()
    assert "1 file(s) changed" in staleness(prov, tmp_path)


@pytest.mark.parametrize(("prov", "why"), [
    (None, "no provenance"),
    ({"git_commit": None, "code": {"x": "y"}}, "no commit"),
    ({"git_commit": "unknown", "code": {"x": "y"}}, "no commit"),
    ({"git_commit": "a" * 40 + "-dirty", "code": {}}, "uncommitted"),
    ({"git_commit": "a" * 40}, "no code fingerprint"),
])
def test_records_without_a_clean_commit_or_a_fingerprint_are_stale(tmp_path, prov, why):
    assert why in staleness(prov, tmp_path)


def test_a_fresh_provenance_holds_for_its_checkout(monkeypatch):
    import feeler.models.windowless  # noqa: F401

    monkeypatch.chdir(ROOT)
    d = provenance(0, command="feeler demo").to_dict()
    assert "src/feeler/models/windowless.py" in d["code"]
    # stale only for the commit's sake when the working tree has uncommitted changes
    why = staleness(d, ROOT)
    assert why is None or "uncommitted" in why
    assert staleness({**d, "git_commit": "a" * 40}, ROOT) is None
