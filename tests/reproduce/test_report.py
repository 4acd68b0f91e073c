"""The report builder: one list of blocks, Markdown and self-contained HTML."""

from __future__ import annotations

import base64
import json

import numpy as np

from feeler.reproduce.report import Report

PNG_1PX = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="
)


def make_report(tmp_path) -> Report:
    (tmp_path / "fig.png").write_bytes(PNG_1PX)
    rep = Report("Title <x>", tmp_path)
    rep.heading("Table I")
    rep.paragraph("**bold** and `code` & more")
    rep.table(["a", "b"], [["grass", 99.94], ["wood", float("nan")]])
    rep.figure("fig.png", "a caption")
    return rep


def test_markdown_has_every_block_in_order(tmp_path):
    md = make_report(tmp_path).to_markdown()
    lines = md.splitlines()
    assert lines[0] == "# Title <x>"
    assert "## Table I" in lines
    assert "| a | b |" in lines
    assert "| grass | 99.9 |" in lines  # floats to one decimal
    assert "| wood | — |" in lines  # NaN shown as a dash
    assert md.index("## Table I") < md.index("| a | b |") < md.index("![a caption](fig.png)")


def test_html_escapes_text_and_embeds_figures(tmp_path):
    html = make_report(tmp_path).to_html()
    assert "<h1>Title &lt;x&gt;</h1>" in html
    assert "<b>bold</b>" in html and "<code>code</code>" in html and "&amp; more" in html
    assert "<td>grass</td><td>99.9</td>" in html
    assert "data:image/png;base64," + base64.b64encode(PNG_1PX).decode() in html


def test_write_creates_the_three_files(tmp_path):
    rep = make_report(tmp_path)
    paths = rep.write({"x": np.float64(1.5), "arr": np.arange(3)})
    assert paths["md"].read_text().startswith("# Title")
    assert paths["html"].read_text().startswith("<!DOCTYPE html>")
    assert json.loads(paths["json"].read_text()) == {"x": 1.5, "arr": [0, 1, 2]}
