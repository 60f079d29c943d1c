"""Reports as one self-contained HTML page, or as Markdown.

A report is a title and a list of :class:`Section`; a section holds, in order, paragraphs
(``str``), bullet lists (``list`` of ``str``), tables (:class:`Table`) and figures
(:class:`Figure`, a PNG). :func:`html_report` embeds the figures as base64 ``data:`` URIs
and its style sheet inline: the page opens in a browser with no network and no other file.
:func:`markdown_report` writes the same content as Markdown (figures as links to files a
caller has written, or left out).
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Table:
    """A table: ``header`` (column names), ``rows`` (lists of cells: text, or numbers shown
    with ``digits`` significant digits), an optional ``caption``."""

    header: list
    rows: list
    caption: str = ""
    digits: int = 4


@dataclass
class Figure:
    """A PNG image (``png``: its bytes) with a ``caption``; ``path``: where a Markdown report
    links it from (None: the Markdown report gives the caption only)."""

    png: bytes
    caption: str = ""
    path: str | None = None


@dataclass
class Section:
    """A heading and its content: ``str`` paragraphs, ``list`` of ``str`` (bullets),
    :class:`Table`, :class:`Figure`, in order."""

    title: str
    body: list = field(default_factory=list)


def cell_text(value, digits: int = 4) -> str:
    """A table cell as shown: numbers with ``digits`` significant digits, NaN as "-"."""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return "-" if math.isnan(v) else f"{v:.{digits}g}"
    return "" if value is None else str(value)


def _sections(sections) -> list[Section]:
    """Sections given as :class:`Section` or as (title, body) pairs."""
    return [s if isinstance(s, Section) else Section(s[0], list(s[1])) for s in sections]


_STYLE = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 70em; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; border-bottom: 2px solid #ccc; padding-bottom: .2em; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: .8em 0; font-size: .92em; }
caption { text-align: left; font-weight: 600; padding-bottom: .3em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; }
th { background: #f3f3f3; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #555; }
"""


def _html_table(t: Table) -> str:
    out = ["<table>"]
    if t.caption:
        out.append(f"<caption>{html.escape(t.caption)}</caption>")
    out.append("<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in t.header) + "</tr>")
    for row in t.rows:
        cells = []
        for v in row:
            num = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(
                v, (bool, np.bool_)
            )
            cls = ' class="num"' if num else ""
            cells.append(f"<td{cls}>{html.escape(cell_text(v, t.digits))}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def html_report(title: str, sections) -> str:
    """The report as one HTML page: no network, no other file (style inline, figures as
    base64 PNG).

    Args:
        title: The page's title and first heading.
        sections: :class:`Section` s or (title, body) pairs.

    Returns:
        The page's text."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_STYLE}</style>",
        "</head>",
        "<body>",
        f"<h1>{html.escape(title)}</h1>",
    ]
    for s in _sections(sections):
        parts.append(f"<h2>{html.escape(s.title)}</h2>")
        for item in s.body:
            if isinstance(item, Table):
                parts.append(_html_table(item))
            elif isinstance(item, Figure):
                data = base64.b64encode(item.png).decode("ascii")
                parts.append(
                    f'<figure><img alt="{html.escape(item.caption)}" '
                    f'src="data:image/png;base64,{data}">'
                    f"<figcaption>{html.escape(item.caption)}</figcaption></figure>"
                )
            elif isinstance(item, (list, tuple)):
                parts.append(
                    "<ul>" + "".join(f"<li>{html.escape(str(x))}</li>" for x in item) + "</ul>"
                )
            else:
                parts.append(f"<p>{html.escape(str(item))}</p>")
    parts += ["</body>", "</html>", ""]
    return "\n".join(parts)


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_report(title: str, sections) -> str:
    """The report as Markdown: tables as pipe tables, figures as image links to their
    ``path`` (a figure without one: its caption, in italics).

    Args:
        title: The first heading.
        sections: :class:`Section` s or (title, body) pairs.

    Returns:
        The Markdown text."""
    out = [f"# {title}", ""]
    for s in _sections(sections):
        out += [f"## {s.title}", ""]
        for item in s.body:
            if isinstance(item, Table):
                if item.caption:
                    out += [f"**{item.caption}**", ""]
                out.append("| " + " | ".join(_md_cell(str(h)) for h in item.header) + " |")
                out.append("|" + "|".join("---" for _ in item.header) + "|")
                out += [
                    "| " + " | ".join(_md_cell(cell_text(v, item.digits)) for v in row) + " |"
                    for row in item.rows
                ]
            elif isinstance(item, Figure):
                out.append(f"![{item.caption}]({item.path})" if item.path else f"*{item.caption}*")
            elif isinstance(item, (list, tuple)):
                out += [f"- {x}" for x in item]
            else:
                out.append(str(item))
            out.append("")
    return "\n".join(out)


def png_bytes(fig) -> bytes:
    """A matplotlib figure as PNG bytes (closed afterwards)."""
    import io

    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=fig.dpi, metadata={"Software": None})
    finally:
        plt.close(fig)
    return buf.getvalue()


__all__ = ["Figure", "Section", "Table", "cell_text", "html_report", "markdown_report", "png_bytes"]
