"""The pieces of the report's HTML page: images inlined as data URIs, and the Markdown the report
writes (tables, headings, lists, paragraphs) turned into HTML."""

from __future__ import annotations

import base64
import html
from pathlib import Path


def inline_png(p: Path) -> str:
    """An <img> carrying the PNG itself, so the page works when mailed or moved alone."""
    return f'<img src="data:image/png;base64,{base64.b64encode(Path(p).read_bytes()).decode()}">'


def markdown_html(text: str) -> str:
    """The Markdown the report writes — tables, headings, bullet lists, paragraphs — as HTML."""
    out, table = [], []

    def flush() -> None:
        if table:
            rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in table if not set(ln.strip()) <= set("|-")]
            out.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in rows[0]) + "</tr>" + "".join(
                "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows[1:]) + "</table>")
            table.clear()

    for ln in text.splitlines():
        if ln.startswith("|"):
            table.append(ln)
            continue
        flush()
        if ln.startswith("#"):
            level = min(6, len(ln) - len(ln.lstrip("#")) + 1)
            out.append(f"<h{level}>{html.escape(ln.lstrip('#').strip())}</h{level}>")
        elif ln.startswith("- "):
            out.append(f"<li>{html.escape(ln[2:])}</li>")
        elif ln.strip():
            out.append(f"<p>{html.escape(ln)}</p>")
    flush()
    return "".join(out)
