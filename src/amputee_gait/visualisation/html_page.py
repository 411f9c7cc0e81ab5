"""The pieces of the HTML reports (``reproduce``'s and a geometry study's): style, figure blocks, tables.

A report is one page beside its figures (relative links, nothing fetched from
the network, so it opens offline). :data:`IMAGES_LOADED_SCRIPT` records on the
page's body how many of its figures loaded, for the browser tests and readers.
"""

from __future__ import annotations

import html
from pathlib import Path

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 1em 0; } td, th { border: 1px solid #ccc; padding: 4px 10px; }
td:not(:first-child) { text-align: right; } img { max-width: 100%; display: block; margin: 0.5em 0; }
.caption { color: #555; font-size: 0.9em; } iframe { width: 100%; height: 560px; border: 1px solid #ccc; }
"""

IMAGES_LOADED_SCRIPT = """<script>
// For tests and for readers: how many of the figures actually loaded.
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const loaded = images.filter((image) => image.complete && image.naturalWidth > 0).length;
  document.body.dataset.imagesLoaded = loaded + "/" + images.length;
});
</script>"""


def figure_block(title: str, paths: list[Path], out_dir: Path, caption: str = "") -> str:
    """A titled section showing the PNGs among ``paths`` (linked relative to the page's folder ``out_dir``)."""
    images = "".join(
        f'<img src="{html.escape(str(p.relative_to(out_dir)))}" alt="{html.escape(title)}">' for p in paths
        if p.suffix == ".png"
    )
    note = f"<p class=caption>{html.escape(caption)}</p>" if caption else ""
    return f"<section><h2>{html.escape(title)}</h2>{images}{note}</section>"


def html_table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    """A table of text cells (escaped)."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
