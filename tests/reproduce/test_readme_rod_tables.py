"""The README blocks of Table I over seeds and of the speed sweep, from their records."""

from __future__ import annotations

import json
from pathlib import Path

from feeler.reproduce.readme import speed_sweep, table1

ROOT = Path(__file__).resolve().parents[2]


def _copy(tmp_path: Path, rel: str, change=None) -> dict:
    d = json.loads((ROOT / rel).read_text())
    if change is not None:
        change(d)
    (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / rel).write_text(json.dumps(d))
    return d


def test_table1_block_has_a_row_per_seed_and_says_when_the_longer_window_loses(tmp_path):
    def lose(d):
        d["summary"]["runs"]["longer_wins_every_seed"] = False
        d["summary"]["runs"]["gain_min"] = -0.012

    d = _copy(tmp_path, "docs/results/table1/table1.json", lose)
    text = table1(tmp_path)
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and ln[2].isdigit()]
    assert [int(r.split("|")[1]) for r in rows] == d["config"]["seeds"]
    assert "| min |" in text and "-1.2 |" in text
    assert "paper protocol: yes; by run: **no**" in text
    assert table1(tmp_path / "nowhere").startswith("(no record")


def test_speed_sweep_block_is_the_matrix_with_the_diagonal_in_bold(tmp_path):
    d = _copy(tmp_path, "docs/results/speed_sweep/speed_sweep.json")
    lines = speed_sweep(tmp_path).splitlines()
    n = len(d["speeds_mps"])
    body = lines[2:2 + n]
    for i, ln in enumerate(body):
        cells = [c.strip() for c in ln.strip("|").split("|")][1:]
        assert cells[i] == f"**{100 * d['accuracy'][i][i]:.1f}**"
        assert sum(c.startswith("**") for c in cells) == 1
