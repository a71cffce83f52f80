"""A tiny document model rendered to Markdown and to self-contained HTML.

Blocks: headings, paragraphs, tables, images (embedded in the HTML as data
URIs, linked by file name in the Markdown), and preformatted text.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Doc:
    """An ordered list of blocks."""

    blocks: list[tuple] = field(default_factory=list)

    def h(self, level: int, text: str) -> None:
        """A heading of ``level`` (1-3)."""
        self.blocks.append(("h", level, text))

    def p(self, text: str) -> None:
        """A paragraph (Markdown inline code and links are kept as they are)."""
        self.blocks.append(("p", text))

    def bullets(self, items: Sequence[str]) -> None:
        """A bulleted list."""
        self.blocks.append(("ul", list(items)))

    def table(
        self, header: Sequence[str], rows: Sequence[Sequence[str]], numeric: bool = True
    ) -> None:
        """A table of strings (``numeric``: cells after the first are right-aligned)."""
        self.blocks.append(("table", list(header), [list(r) for r in rows], numeric))

    def image(self, name: str, caption: str) -> None:
        """An image file in the report folder, with a caption."""
        self.blocks.append(("img", name, caption))

    def pre(self, text: str) -> None:
        """Preformatted text."""
        self.blocks.append(("pre", text))

    # -- rendering ---------------------------------------------------------------
    def markdown(self) -> str:
        """The document as Markdown."""
        out: list[str] = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(b[1])
            elif kind == "ul":
                out.append("\n".join(f"- {item}" for item in b[1]))
            elif kind == "table":
                header, rows = b[1], b[2]
                lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
                lines += ["| " + " | ".join(r) + " |" for r in rows]
                out.append("\n".join(lines))
            elif kind == "img":
                out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*")
            elif kind == "pre":
                out.append("```\n" + b[1] + "\n```")
        return "\n\n".join(out) + "\n"

    def html(self, folder: Path, title: str) -> str:
        """The document as one self-contained HTML page (images embedded)."""
        body: list[str] = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                body.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
            elif kind == "p":
                body.append(f"<p>{_inline(b[1])}</p>")
            elif kind == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in b[1]) + "</ul>")
            elif kind == "table":
                head = "".join(f"<th>{_inline(c)}</th>" for c in b[1])
                rows = "".join(
                    "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in b[2]
                )
                cls = "" if b[3] else ' class="text"'
                body.append(
                    f"<table{cls}><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
                )
            elif kind == "img":
                data = base64.b64encode((folder / b[1]).read_bytes()).decode("ascii")
                cap = html.escape(b[2])
                body.append(
                    f'<figure><img alt="{cap}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{cap}</figcaption></figure>"
                )
            elif kind == "pre":
                body.append(f"<pre>{html.escape(b[1])}</pre>")
        style = (
            "body{font-family:system-ui,sans-serif;max-width:72em;margin:2em auto;padding:0 1em;"
            "color:#222}table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
            "th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:right}"
            "th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}"
            "table.text td,table.text th{text-align:left}"
            "img{max-width:100%}figure{margin:1em 0}figcaption{font-style:italic;color:#555}"
            "code,pre{background:#f6f6f6}pre{padding:0.6em;overflow-x:auto}"
        )
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title><style>{style}</style></head><body>\n"
            + "\n".join(body)
            + "\n</body></html>\n"
        )


_CODE = re.compile(r"`([^`]+)`")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")


def _inline(text: str) -> str:
    out = html.escape(text, quote=False)
    out = _CODE.sub(lambda m: f"<code>{m.group(1)}</code>", out)
    out = _BOLD.sub(lambda m: f"<strong>{m.group(1)}</strong>", out)
    return _LINK.sub(lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>', out)


def pct(v: Any) -> str:
    """A share as a percentage with one decimal (``93.1 %``), or ``–`` for none."""
    return "–" if v is None else f"{100 * float(v):.1f} %"


def counted(n: int, one: str, many: str) -> str:
    """``n`` and the noun that agrees with it: ``1 false success``, ``2 false successes``."""
    return f"{n} {one if n == 1 else many}"


def printed_gap(a: float, b: float) -> float:
    """``a − b`` as a reader subtracts them from the page: each rounded to one decimal first.

    (8.96 and 10.04 print as 9.0 and 10.0, a gap of 1.0, not 1.1.)
    """
    return round(a, 1) - round(b, 1)
