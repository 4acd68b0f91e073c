"""A small report builder: one list of blocks rendered to Markdown and to self-contained HTML."""

from __future__ import annotations

import base64
import html
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Report"]


@dataclass
class Report:
    """Headings, paragraphs, tables and figures, written as ``report.md`` and ``report.html``.

    Figures are PNG files in the report folder; the HTML embeds them so it can be mailed alone.
    """

    title: str
    out_dir: Path
    blocks: list[tuple[str, Any]] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(("h", (level, text)))

    def paragraph(self, text: str) -> None:
        self.blocks.append(("p", text))

    def table(self, headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        self.blocks.append(
            ("table", ([str(h) for h in headers], [[_cell(c) for c in r] for r in rows]))
        )

    def figure(self, filename: str, caption: str) -> None:
        self.blocks.append(("img", (filename, caption)))

    def to_markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for kind, b in self.blocks:
            if kind == "h":
                out += [f"{'#' * b[0]} {b[1]}", ""]
            elif kind == "p":
                out += [b, ""]
            elif kind == "table":
                headers, rows = b
                out.append("| " + " | ".join(headers) + " |")
                out.append("|" + "|".join("---" for _ in headers) + "|")
                out += ["| " + " | ".join(r) + " |" for r in rows]
                out.append("")
            elif kind == "img":
                out += [f"![{b[1]}]({b[0]})", "", f"*{b[1]}*", ""]
        return "\n".join(out)

    def to_html(self) -> str:
        body = [f"<h1>{html.escape(self.title)}</h1>"]
        for kind, b in self.blocks:
            if kind == "h":
                body.append(f"<h{b[0]}>{_inline(b[1])}</h{b[0]}>")
            elif kind == "p":
                body.append(f"<p>{_inline(b)}</p>")
            elif kind == "table":
                headers, rows = b
                head = "".join(f"<th>{_inline(h)}</th>" for h in headers)
                trs = "".join(
                    "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in rows
                )
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{trs}</tbody></table>")
            elif kind == "img":
                src = self.out_dir / b[0]
                data = base64.b64encode(src.read_bytes()).decode() if src.exists() else ""
                body.append(
                    f'<figure><img alt="{html.escape(b[1])}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{_inline(b[1])}</figcaption></figure>"
                )
        style = (
            "body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.45}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em;"
            "text-align:right}th{background:#eee}img{max-width:100%}figcaption{font-style:italic}"
            "code{background:#f3f3f3;padding:0 .2em}"
        )
        return (
            f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(self.title)}"
            f"</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n"
        )

    def write(self, results: dict[str, Any]) -> dict[str, Path]:
        """Write ``report.md``, ``report.html`` and ``results.json`` into ``out_dir``."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        paths = {
            "md": self.out_dir / "report.md",
            "html": self.out_dir / "report.html",
            "json": self.out_dir / "results.json",
        }
        paths["md"].write_text(self.to_markdown())
        paths["html"].write_text(self.to_html())
        paths["json"].write_text(json.dumps(results, indent=2, default=_json_default) + "\n")
        return paths


def _cell(c: Any) -> str:
    if isinstance(c, float | np.floating):
        return "—" if not np.isfinite(c) else f"{c:.1f}"
    return str(c)


def _inline(text: str) -> str:
    """Escape HTML and render **bold**, *italic* and `code`."""
    t = html.escape(str(text))
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)
    return re.sub(r"\*([^*]+)\*", r"<i>\1</i>", t)


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, os.PathLike):
        return os.fspath(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")
